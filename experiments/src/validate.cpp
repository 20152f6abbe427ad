#include "validate.hpp"

#include <fmt/format.h>
#include <sched.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "bb/engine/simulation.hpp"
#include "cli/checks.hpp"
#include "flume.hpp"
#include "io/error.hpp"

namespace bb::exp {

namespace {
// The value as a double, or why it is not one.
bool parse_number(const std::string& s, double& v) {
    size_t used = 0;
    try {
        v = std::stod(s, &used);
    } catch (const std::exception&) {
        return false;
    }
    return used == s.size();
}

std::string g(double v) { return fmt::format("{:.4g}", v); }
}  // namespace

CLI::Validator finite_positive() {
    return CLI::Validator(
        [](std::string& s) -> std::string {
            double v = 0;
            if (!parse_number(s, v)) return "'" + s + "' is not a number";
            if (!std::isfinite(v)) return "must be a finite number, got " + s;
            if (!(v > 0)) return "must be > 0, got " + s;
            return {};
        },
        "> 0");
}

CLI::Validator whole_number(long lo, long hi) {
    return CLI::Validator(
        [lo, hi](std::string& s) -> std::string {
            double v = 0;
            const std::string range =
                hi - lo == 2 ? std::to_string(lo) + ", " + std::to_string(lo + 1) + " or " +
                                   std::to_string(hi)
                : hi == INT32_MAX
                    ? "a whole number >= " + std::to_string(lo)
                    : "a whole number from " + std::to_string(lo) + " to " + std::to_string(hi);
            if (!parse_number(s, v) || v != std::floor(v) || v < double(lo) || v > double(hi))
                return "must be " + range + ", got " + s;
            return {};
        },
        "integer");
}

void add_run_options(CLI::App* cmd, RunOptions& o) {
    cmd->add_option("--choice", o.choices,
                    "a scene choice name=value, repeatable (experiments/CHOICES.md; e.g. "
                    "gate_speed=1, m1_min=layer, rolling=none, r2_layout=aligned)");
    cmd->add_option("--fidelity", o.fidelity,
                    "fidelity profile: paper, fast, quick, or smoke (a test profile); see "
                    "experiments/fidelity.json");
    cmd->add_option("--threads", o.threads, "OpenMP threads (default: all cores)")
        ->check(whole_number(0, 4096));
    cmd->add_option("--dt", o.dt, "override the time step (s); recorded in the results")
        ->check(finite_positive());
    cmd->add_option("--young-modulus", o.young,
                    "override the particle Young's modulus (Pa); wall moduli scale with it")
        ->check(finite_positive());
    cmd->add_flag("--force-dt", o.force_dt, "run even if dt exceeds the Rayleigh limit");
    cmd->add_option("--max-time", o.max_time, "override the profile's simulated horizon (s)")
        ->check(finite_positive());
    cmd->add_flag("!--no-shared-approach", o.share_approach,
                  "run a baffle case from the release even if its free twin saved the shared "
                  "approach, and save none from a free case (the results are the same bit for "
                  "bit; sharing saves the approach's compute)");
    cmd->add_flag("!--no-early-stop", o.early_stop,
                  "run to the horizon instead of stopping once the flow has left or stopped");
    cmd->add_option("--periods", o.periods,
                    "override the simulated width in 0.1 m baffle periods (1, 2 or 3)")
        ->check(whole_number(1, 3));
    cmd->add_option("--skin", o.skin,
                    "override the Verlet skin (smallest-particle diameters, at most 1)")
        ->check(finite_positive());
    cmd->add_option("--sample-interval", o.sample_interval,
                    "override the probe sampling interval (s)")
        ->check(finite_positive());
    cmd->add_option("--young-floor", o.young_floor,
                    "override the lowest softened modulus (Pa) of a softened profile")
        ->check(finite_positive());
    cmd->add_option("--seed", o.seed, "packing seed (another realisation of the same case)")
        ->check(whole_number(1, INT32_MAX));
    cmd->add_option_function<double>(
           "--checkpoint-every", [&o](double minutes) { o.checkpoint_interval = 60 * minutes; },
           "save the run's whole state every MIN minutes of wall clock into results/CASE.resume, "
           "from which a killed run resumes (default 10; 0: never)")
        ->check(bb::cli::non_negative());  // CLI11's own check let nan through
    cmd->add_option("--out", o.out_dir, "results folder (default: results)")
        ->check(bb::cli::folder(false));
    cmd->add_option("--cache", o.cache_dir, "settled-packing cache folder (default: cache)")
        ->check(bb::cli::folder(false));
}

double dt_over_rayleigh(const Case& c, const Fidelity& f) {
    int mp, mf, mb;
    const engine::MaterialTable mt = table1_materials(f.young_factor(), f.young_floor, mp, mf, mb);
    return f.time_step() / engine::rayleigh_time(0.5 * c.min_diameter(), mt.material(mp));
}

void check_run(const Case& c, const Fidelity& f, const RunOptions& o) {
    const double dt = f.time_step();
    if (!(std::isfinite(dt) && dt > 0))
        throw UserError(c.name + ": the time step is " + g(dt) + " s (Young's modulus factor " +
                        g(f.young_factor()) + "): give a finite --dt or --young-modulus");
    if (f.max_time < dt)
        throw UserError(c.name + ": the horizon " + g(f.max_time) +
                        " s is shorter than one time step (" + g(dt) +
                        " s): nothing would be simulated; lengthen --max-time or shorten --dt");
    const double limit = engine::SimulationConfig{}.max_dt_over_rayleigh;
    const double ratio = dt_over_rayleigh(c, f);
    if (ratio > limit && !f.force_dt)
        throw UserError(c.name + ": dt " + g(dt) + " s is " + g(ratio) +
                        " x the Rayleigh time of the smallest sphere (limit " + g(limit) +
                        "): shorten --dt, or pass --force-dt to run anyway");
    if (f.run_skin_diameters() > kMaxSkinDiameters)
        throw UserError(c.name + ": a Verlet skin of " + g(f.run_skin_diameters()) +
                        " diameters lists far more pairs than it saves rebuilds (at most " +
                        g(kMaxSkinDiameters) + "; the profiles use 0.1 to 0.4): lower --skin");
    // A sampling interval past the horizon overflowed the step count between samples, which
    // then sampled every step (--sample-interval 1e20).
    if (!(f.sample_interval > 0) || f.sample_interval > f.max_time)
        throw UserError(c.name + ": a sampling interval of " + g(f.sample_interval) +
                        " s is longer than the horizon " + g(f.max_time) +
                        " s (or not > 0): give a --sample-interval of at most --max-time");
    if (o.snapshot_interval > 0) {
        // 7 doubles a sphere a snapshot (position, velocity, radius), kept until the end.
        const double n_snap = std::floor(f.max_time / std::max(o.snapshot_interval, dt)) + 1;
        const double bytes = n_snap * static_cast<double>(particle_count(c, f)) * 7 * 8;
        const double mem = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGESIZE));
        if (bytes > 0.5 * mem)
            throw UserError(c.name + ": " + g(n_snap) + " snapshots would take " + g(bytes / 1e9) +
                            " GB, more than half of this machine's " + g(mem / 1e9) +
                            " GB: lengthen --snapshots");
    }
}

int available_cores() {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
    return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

int threads_per_job(int jobs, int threads, int cores) {
    if (jobs < 1) throw UserError("--jobs must be >= 1, got " + std::to_string(jobs));
    const int t = threads > 0 ? threads : std::max(1, cores / jobs);
    if (static_cast<long>(jobs) * t > cores)
        throw UserError(std::to_string(jobs) + " job(s) x " + std::to_string(t) + " thread(s) = " +
                        std::to_string(jobs * t) + " threads on " + std::to_string(cores) +
                        " core(s): an oversubscribed run can be tens of times slower; lower "
                        "--jobs or --threads-per-job so that their product is at most " +
                        std::to_string(cores));
    return t;
}

}  // namespace bb::exp
