#pragma once
// Run options checked before anything runs (issue 15, items 6-10): command-line values with
// one-line messages, and the checks of a run's settings that need no packing (a run of at least
// one step, Δt against the Rayleigh limit naming --force-dt, a bounded Verlet skin, snapshots that
// fit in memory), and the oversubscription rule of a sweep.
#include <CLI/CLI.hpp>
#include <string>

#include "catalog.hpp"
#include "fidelity.hpp"
#include "run.hpp"

namespace bb::exp {

// Command-line checks, each refusing with one short line (CLI11's own print the whole double
// range, or "not in range 1 to 3" for 2.5).
CLI::Validator finite_positive();               // a number > 0 and finite (inf and nan refused)
CLI::Validator whole_number(long lo, long hi);  // an integer in [lo, hi]
// (folders: bb::cli::folder in cli/checks.hpp)

// The options every case-running command shares (run, packing, sweep), with those checks.
void add_run_options(CLI::App* cmd, RunOptions& o);

// The largest Verlet skin accepted, in smallest-particle diameters. A skin s lists every pair
// closer than (1 + s) d: in a packing of volume fraction 0.6 each particle lists about
// 0.6 ((2 (1 + s))³ - 1) neighbours, 38 at s = 1 against 4 at s = 0 (3x the 13 listed at the
// trade study's largest skin, 0.4); past s = 1 the list grows as (1 + s)³ while rebuilds are
// already rarer than one in hundreds of steps, so a larger skin only costs. `--skin inf` listed
// every pair (1.3 GB, 170x slower).
inline constexpr double kMaxSkinDiameters = 1.0;

// Checks of one run that need no packing; throws bb::UserError naming the option to change.
// - Δt finite and > 0, and at least one step to the horizon (a zero-step run wrote NaNs);
// - Δt / T_R of the smallest sphere at most the engine's limit unless --force-dt;
// - the skin at most kMaxSkinDiameters;
// - snapshots (every snapshot_interval) within half the machine's memory.
void check_run(const Case& c, const Fidelity& f, const RunOptions& o);

// Δt / T_R of the case's smallest sphere at this fidelity (what the engine checks at step 1).
double dt_over_rayleigh(const Case& c, const Fidelity& f);

// Cores this process may run on (its CPU affinity: taskset, cgroups, Slurm).
int available_cores();

// The threads each of `jobs` parallel cases gets: `threads_per_job` when > 0, else
// cores / jobs. Throws bb::UserError when jobs x threads exceeds the cores (a sweep never
// oversubscribes: two threads on one free core ran 65x slower than one).
int threads_per_job(int jobs, int threads_per_job, int cores);

}  // namespace bb::exp
