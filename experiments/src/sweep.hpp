#pragma once
// `bafflebench sweep`: a set of cases, each run as a child `bafflebench run` (or a Slurm array
// task), skipping those whose results are complete and current; a killed sweep resumes where it
// stopped. Before it starts anything it checks every case's settings (validate.hpp), refuses to
// oversubscribe the cores, and prints its plan and estimate (estimate.hpp); `--dry-run` stops
// there. At the end it prints each case's estimated against its actual wall time.
#include <string>
#include <vector>

#include "estimate.hpp"
#include "run.hpp"

namespace bb::exp {

struct SweepOptions {
    RunOptions run;                       // run.threads is ignored: threads_per_job says
    std::vector<std::string> set;         // quick | full | case names
    int jobs = 1;                         // cases at once
    int threads_per_job = 0;              // 0: cores / jobs
    bool dry_run = false;                 // print the plan and the estimate, run nothing
    double max_hours = kDefaultMaxHours;  // per case (estimate.hpp)
    bool max_hours_given = false;         // passed on to the children
    bool slurm = false;
    std::string partition, time_limit = "24:00:00";
};

// One case of the plan.
struct PlannedCase {
    const Case* c = nullptr;
    Estimate estimate;
    std::string status;  // "to run", "current (skipped)", "running elsewhere", "done", "FAILED ..."
    double wall = 0;     // actual, s (0 when not run here)
    std::string resume;  // "resumes at t = ... s" when a checkpoint of the run is there
    // Why a case with a results file runs again: "rerun: made with other parameters", or the
    // reader's reason for setting the file aside (corrupt, wrong case, ...); "" for no file.
    std::string rerun;
};

struct SweepPlan {
    std::vector<Case> cases;
    std::vector<PlannedCase> entries;  // one per case, in the order they run (costliest first)
    int jobs = 1, threads = 1, cores = 1;
    double total_particle_steps = 0;
    double makespan_s = 0;  // estimated wall time of the whole sweep (greedy over the jobs)
};

// A summary attribute of a results file, NaN when it has none or cannot be read.
double summary_value(const std::string& path, const char* key);

// Checks and estimates; throws bb::UserError naming the first case whose settings cannot run.
SweepPlan plan_sweep(const SweepOptions& o);
// Whether free and baffle twins share their approach in this sweep (approach.hpp): then a free
// case runs before its baffle twin, which waits for it.
bool shares_approach(const RunOptions& o, const Fidelity& f);
std::string plan_text(const SweepPlan& p, const Fidelity& f);
// Runs the plan (or submits it with --slurm); throws when a case failed or was running elsewhere.
void run_sweep(const SweepOptions& o);

}  // namespace bb::exp
