#include "sweep.hpp"

#include <fmt/format.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include "approach.hpp"
#include "flume.hpp"
#include "io/error.hpp"
#include "process.hpp"
#include "results_file.hpp"
#include "resume.hpp"
#include "slurm.hpp"
#include "tradeoff.hpp"
#include "validate.hpp"

namespace bb::exp {

namespace {
constexpr const char* kToRun = "to run";
constexpr const char* kCurrent = "current (skipped)";
constexpr const char* kElsewhere = "running elsewhere";

std::string str(const char* f, double v) { return fmt::format(fmt::runtime(f), v); }
}  // namespace

bool shares_approach(const RunOptions& o, const Fidelity& f) {
    return o.share_approach && !why_not_shared(f, o.snapshot_interval);
}

double summary_value(const std::string& path, const char* key) {
    const results::Opened r = results::open(path);
    return r.ok() ? r.file->metric(key) : std::nan("");
}

SweepPlan plan_sweep(const SweepOptions& o) {
    SweepPlan p;
    p.cases = case_set(o.set);
    p.jobs = o.jobs;
    p.cores = available_cores();
    // On Slurm the cores are the cluster's; here a sweep never oversubscribes this machine.
    p.threads = o.slurm ? (o.threads_per_job > 0 ? o.threads_per_job : 2)
                        : threads_per_job(o.jobs, o.threads_per_job, p.cores);
    RunOptions ro = o.run;
    ro.threads = p.threads;
    const Fidelity f = fidelity_for(ro);
    const Measurements m(ro.out_dir);
    for (const auto& c : p.cases) {
        PlannedCase e;
        e.c = &c;
        const std::string res = result_path(ro.out_dir, c.name);
        if (result_is_current(res, c, f)) {
            e.status = kCurrent;
        } else {
            // Every case is checked before any starts: a bad option fails the sweep up front.
            check_run(c, f, ro);
            e.estimate = estimate_run(c, f, ro, m);
            check_cost(c, e.estimate, o.max_hours);
            e.status = RunLock::held_elsewhere(res) ? kElsewhere : kToRun;
            // The estimate stays the whole run's: an upper bound for one that resumes.
            e.resume = resume_note(ro.out_dir, c, f);
            const results::Opened o = results::open(res, c.name);
            if (o.ok())
                e.rerun = "rerun: its result was made with other parameters";
            else if (results::set_aside(o.state))
                e.rerun = "rerun: its result " + res + " is set aside (" +
                          results::state_name(o.state) + ": " + o.detail + ")";
        }
        p.entries.push_back(e);
    }
    // Costliest first; with the shared approach a free run starts before its baffle twin (the
    // twin waits for the approach it saves), so it counts the cost of both.
    std::map<std::string, double> to_run;
    for (const auto& e : p.entries)
        if (e.status == kToRun) to_run[e.c->name] = e.estimate.wall_s;
    const bool share = shares_approach(ro, f);
    if (share) {
        std::string source;
        const double ta = m.approach_time(source);
        for (auto& e : p.entries)
            if (e.status == kToRun && e.c->baffles() && to_run.count(e.c->twin()))
                credit_shared_approach(e.estimate, ta, source);
        for (const auto& e : p.entries)
            if (e.status == kToRun) to_run[e.c->name] = e.estimate.wall_s;
    }
    auto chain = [&](const PlannedCase& e) {
        if (e.status != kToRun) return -1.0;
        const auto twin = to_run.find(e.c->twin());
        return e.estimate.wall_s +
               (share && !e.c->baffles() && twin != to_run.end() ? twin->second : 0);
    };
    std::stable_sort(
        p.entries.begin(), p.entries.end(),
        [&](const PlannedCase& a, const PlannedCase& b) { return chain(a) > chain(b); });
    std::vector<double> costs;
    for (const auto& e : p.entries)
        if (e.status == kToRun) {
            costs.push_back(e.estimate.wall_s);
            p.total_particle_steps += e.estimate.particle_steps + e.estimate.packing_particle_steps;
        }
    p.makespan_s = makespan(costs, p.jobs);
    return p;
}

std::string plan_text(const SweepPlan& p, const Fidelity& f) {
    size_t n_run = 0, n_cur = 0, n_else = 0;
    std::map<std::string, int> rates;  // rate source -> cases estimated with it
    std::string rows;
    for (const auto& e : p.entries) {
        n_cur += e.status == kCurrent;
        n_else += e.status == kElsewhere;
        if (e.status != kToRun) continue;
        const Estimate& s = e.estimate;
        ++n_run;
        ++rates[s.rate.source];
        char b[512];
        std::snprintf(b, sizeof b,
                      "  %2zu. %-22s %6ld spheres  T %4.2f s of %.3g  %9.3g particle-steps  ~%s "
                      "(T: %s)%s%s\n",
                      n_run, e.c->name.c_str(), s.particles, s.run_time, s.horizon,
                      s.particle_steps + s.packing_particle_steps, human_time(s.wall_s).c_str(),
                      s.run_time_source.c_str(), e.resume.empty() ? "" : "; ", e.resume.c_str());
        rows += b;
        if (!e.rerun.empty()) rows += "      " + e.rerun + "\n";
    }
    std::string out = "sweep: " + std::to_string(p.cases.size()) + " cases, " +
                      std::to_string(n_run) + " to run (" + std::to_string(n_cur) + " current" +
                      (n_else ? ", " + std::to_string(n_else) + " running elsewhere" : "") +
                      "), fidelity " + f.name + " (" + profile_measurement(f) + ")\n";
    out += "  " + std::to_string(p.jobs) + " job(s) x " + std::to_string(p.threads) +
           " thread(s) on " + std::to_string(p.cores) + " core(s); expected " +
           str("{:.3g}", p.total_particle_steps) + " particle-steps, ~" + human_time(p.makespan_s) +
           " in all\n";
    for (const auto& [source, n] : rates)
        out += "  rate for " + std::to_string(n) + " case(s): " + source + "\n";
    size_t n_shared = 0;
    double saved = 0;
    std::string approach_source;
    for (const auto& e : p.entries)
        if (e.status == kToRun && e.estimate.approach_particle_steps > 0) {
            ++n_shared;
            saved += e.estimate.approach_particle_steps;
            approach_source = e.estimate.approach_source;
        }
    if (n_shared)
        out += "  shared approach: " + std::to_string(n_shared) +
               " baffle case(s) start from their free twin's, " + str("{:.3g}", saved) +
               " particle-steps fewer (approach time from " + approach_source + ")\n";
    if (n_run)
        out +=
            "  in this order (T: expected particle-weighted run time of the horizon; "
            "particle-steps include settling a packing that is not cached):\n" +
            rows;
    return out;
}

namespace {
std::vector<std::string> child_command(const PlannedCase& e, const SweepOptions& o, int threads) {
    RunOptions child = o.run;
    child.threads = threads;
    std::vector<std::string> args = run_command_line(e.c->name, child);
    if (o.max_hours_given) args.insert(args.end(), {"--max-hours", str("{:.17g}", o.max_hours)});
    return args;
}

void run_here(SweepPlan& p, const SweepOptions& o, const Fidelity& f) {
    std::vector<PlannedCase*> todo;
    for (auto& e : p.entries)
        if (e.status == kToRun) todo.push_back(&e);
    // Runs share the settled packing of their size distribution: prepare each once, with all
    // cores, before cases run in parallel.
    if (p.jobs > 1)
        for (PlannedCase* e : todo) settled_packing(*e->c, f, o.run.cache_dir, 0, false);
    std::map<pid_t, PlannedCase*> running;
    std::map<PlannedCase*, std::chrono::steady_clock::time_point> started;
    // A baffle case whose free twin is still to run or running waits for it: the twin saves the
    // shared approach the baffle run starts from (approach.hpp).
    std::set<std::string> free_pending;
    if (shares_approach(o.run, f))
        for (PlannedCase* e : todo)
            if (!e->c->baffles()) free_pending.insert(e->c->name);
    auto next_ready = [&]() -> PlannedCase* {
        for (PlannedCase* e : todo)
            if (!started.count(e) && !(e->c->baffles() && free_pending.count(e->c->twin())))
                return e;
        return nullptr;
    };
    size_t launched = 0;
    while (launched < todo.size() || !running.empty()) {
        while (static_cast<int>(running.size()) < p.jobs) {
            PlannedCase* e = next_ready();
            if (!e) break;
            ++launched;
            const std::string log =
                (std::filesystem::path(o.run.out_dir) / (e->c->name + ".log")).string();
            running[spawn_logged(child_command(*e, o, p.threads), log, e->c->name)] = e;
            started[e] = std::chrono::steady_clock::now();
            std::printf("  started %s (log %s)\n", e->c->name.c_str(), log.c_str());
            std::fflush(stdout);
        }
        int st = 0;
        const pid_t pid = wait_child(st);
        if (pid < 0) break;
        PlannedCase* e = running.at(pid);
        running.erase(pid);
        free_pending.erase(e->c->name);
        e->wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - started[e]).count();
        const bool ok = WIFEXITED(st) && WEXITSTATUS(st) == 0;
        const bool busy = WIFEXITED(st) && WEXITSTATUS(st) == kLogBusy;
        e->status = ok ? "done" : busy ? kElsewhere : "FAILED (see log)";
        std::printf("  %s %s in %.0f s\n",
                    ok     ? "finished"
                    : busy ? "skipped (running elsewhere)"
                           : "FAILED",
                    e->c->name.c_str(), e->wall);
        std::fflush(stdout);
    }
}

void print_table(const SweepPlan& p, const std::string& out_dir) {
    std::printf("\n%-22s %-18s %10s %10s %10s %10s %8s\n", "case", "status", "est. (s)", "wall (s)",
                "F_R1 (N)", "runup R1", "N_Fr");
    for (const auto& e : p.entries) {
        const std::string path = result_path(out_dir, e.c->name);
        const bool planned = e.status != kCurrent;
        std::printf("%-22s %-18s %10s %10s %10.1f %10.3f %8.2f\n", e.c->name.c_str(),
                    e.status.c_str(), planned ? str("{:.0f}", e.estimate.wall_s).c_str() : "-",
                    e.wall > 0 ? str("{:.0f}", e.wall).c_str() : "-",
                    summary_value(path, "F_R1_peak"), summary_value(path, "runup_R1_max"),
                    summary_value(path, "N_Fr"));
    }
}

void submit(const SweepPlan& p, const SweepOptions& o, const Fidelity& f) {
    std::vector<std::string> names;
    for (const auto& e : p.entries)
        if (e.status == kToRun) names.push_back(e.c->name);
    if (names.empty()) {
        std::printf("nothing to submit: every result is current or running elsewhere\n");
        return;
    }
    // Tasks of one size distribution share a settled packing: make each once here, so that
    // array tasks never build the same cache file at the same time.
    for (const auto& e : p.entries)
        if (e.status == kToRun) settled_packing(*e.c, f, o.run.cache_dir, 0, true);
    const SlurmPlan plan =
        write_slurm_scripts(names, self_exe(), o.run.fidelity, o.run.out_dir, o.run.cache_dir,
                            p.threads, o.partition, o.time_limit, shares_approach(o.run, f));
    const std::string ids = submit_slurm(plan);
    std::printf("submitted Slurm array + finish job: %s (scripts and logs in %s)\n", ids.c_str(),
                plan.dir.c_str());
}
}  // namespace

void run_sweep(const SweepOptions& o) {
    SweepPlan p = plan_sweep(o);
    RunOptions ro = o.run;
    ro.threads = p.threads;
    const Fidelity f = fidelity_for(ro);
    std::printf("%s", plan_text(p, f).c_str());
    std::fflush(stdout);
    if (o.dry_run) {
        std::printf("dry run: nothing started\n");
        return;
    }
    if (o.slurm) return submit(p, o, f);
    run_here(p, o, f);
    print_table(p, o.run.out_dir);
    int failed = 0, elsewhere = 0;
    for (const auto& e : p.entries) {
        failed += e.status.rfind("FAILED", 0) == 0;
        elsewhere += e.status == kElsewhere;
    }
    if (failed)
        throw UserError(std::to_string(failed) + " case(s) failed; their logs are in " +
                        o.run.out_dir);
    if (elsewhere)
        throw UserError(std::to_string(elsewhere) +
                        " case(s) are being run by another process (their run lock is held): "
                        "rerun this sweep when that one ends");
}

}  // namespace bb::exp
