// `bafflebench tradeoff`: the rungs of the ladder file run as child processes, then collected.
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include "estimate.hpp"
#include "flume.hpp"
#include "io/error.hpp"
#include "process.hpp"
#include "resume.hpp"
#include "tradeoff.hpp"
#include "validate.hpp"

namespace bb::exp {

namespace {

// A (case, rung) pair without a current result.
struct Job {
    const Case* c;
    const Rung* r;
    RunOptions o;
    Estimate e;  // with the measured rate of its profile (estimate.hpp)
    std::string packing;
};

// A case's rungs: those named with --rung, else the case's list in the ladder file, narrowed to
// the --ladder ones.
std::vector<const Rung*> rungs_of(const Ladders& L, const TradeRequest& to, const Case* c) {
    std::vector<const Rung*> out;
    for (const Rung* r : L.rungs_for(c->name))
        if ((to.rungs.empty() || std::count(to.rungs.begin(), to.rungs.end(), r->name)) &&
            (to.ladders.empty() || std::count(to.ladders.begin(), to.ladders.end(), r->ladder)))
            out.push_back(r);
    return out;
}

// The queue: (case, rung) pairs without a current result, costliest first.
std::vector<Job> trade_queue(const Ladders& L, const TradeRequest& to,
                             const std::vector<const Case*>& cases) {
    std::vector<Job> queue;
    for (const Case* c : cases)
        for (const Rung* r : rungs_of(L, to, c)) {
            RunOptions o =
                rung_options(*r, *c, to.out, to.cache, to.threads, L.max_time_for(c->name));
            const Fidelity f = fidelity_for(o);
            const std::string path = result_path(o.out_dir, c->name);
            if (result_is_current(path, *c, f)) continue;
            const Estimate e = estimate_run(*c, f, o, Measurements(o.out_dir));
            queue.push_back({c, r, o, e, packing_path(*c, f, to.cache)});
        }
    std::stable_sort(queue.begin(), queue.end(),
                     [](const Job& a, const Job& b) { return a.e.wall_s > b.e.wall_s; });
    return queue;
}

void list_rungs(const Ladders& L, const TradeRequest& to, const std::vector<const Case*>& cases) {
    for (const Case* c : cases) {
        std::printf("\n%s\n", c->name.c_str());
        for (const Rung* r : rungs_of(L, to, c)) {
            const RunOptions o =
                rung_options(*r, *c, to.out, to.cache, to.threads, L.max_time_for(c->name));
            const Fidelity f = fidelity_for(o);
            const bool cur = result_is_current(result_path(o.out_dir, c->name), *c, f);
            const std::string resume = cur ? "" : resume_note(o.out_dir, *c, f);
            std::printf("  %-12s %-11s E %8.3g Pa  dt %9.3g s  %d period(s)  %-9s %s%s%s\n",
                        r->name.c_str(), r->ladder.c_str(), f.particle_young(), f.time_step(),
                        f.periods_for(*c), cur ? "current" : "to run", r->label.c_str(),
                        resume.empty() ? "" : " (", resume.empty() ? "" : (resume + ")").c_str());
        }
    }
}

// Runs the queue `jobs` at a time; a rung waits while another builds its packing. Returns the
// number of rungs that failed.
int run_queue(const std::vector<Job>& queue, int jobs) {
    std::map<pid_t, size_t> running;
    std::vector<bool> started(queue.size(), false);
    int failed = 0;
    auto busy_packing = [&](const Job& j) {
        if (std::filesystem::exists(j.packing)) return false;
        for (const auto& [pid, k] : running)
            if (queue[k].packing == j.packing) return true;
        return false;
    };
    for (;;) {
        for (size_t k = 0; k < queue.size() && static_cast<int>(running.size()) < jobs; ++k) {
            if (started[k] || busy_packing(queue[k])) continue;
            const Job& j = queue[k];
            started[k] = true;
            // Another trade study may have run it, or be running it, meanwhile.
            const std::string res = result_path(j.o.out_dir, j.c->name);
            if (result_is_current(res, *j.c, fidelity_for(j.o)) || RunLock::held_elsewhere(res)) {
                std::printf("  skipped %s / %s: done or running elsewhere\n", j.c->name.c_str(),
                            j.r->name.c_str());
                continue;
            }
            const std::string log =
                (std::filesystem::path(j.o.out_dir) / (j.c->name + ".log")).string();
            running[spawn_logged(run_command_line(j.c->name, j.o), log,
                                 j.c->name + " / " + j.r->name)] = k;
            std::printf("  started %s / %s (log %s)\n", j.c->name.c_str(), j.r->name.c_str(),
                        log.c_str());
            std::fflush(stdout);
        }
        if (running.empty()) break;
        int st = 0;
        const pid_t pid = wait_child(st);
        if (pid < 0) break;
        const auto it = running.find(pid);
        if (it == running.end()) continue;
        const Job& j = queue[it->second];
        running.erase(it);
        const bool ok = WIFEXITED(st) && WEXITSTATUS(st) == 0;
        // Another trade study's child holds the rung's log: it is running there.
        const bool busy = WIFEXITED(st) && WEXITSTATUS(st) == kLogBusy;
        failed += !ok && !busy;
        std::printf("  %s %s / %s\n",
                    ok     ? "finished"
                    : busy ? "skipped (running elsewhere)"
                           : "FAILED (see its log)",
                    j.c->name.c_str(), j.r->name.c_str());
        std::fflush(stdout);
    }
    return failed;
}

}  // namespace

void run_tradeoff(const TradeRequest& to) {
    const Ladders L = load_ladders();
    std::vector<const Case*> cases;
    for (const auto& n : to.cases.empty() ? L.cases : to.cases) cases.push_back(&find_case(n));
    for (const auto& n : to.rungs) L.rung(n);  // unknown names are errors
    std::set<std::string> ladders;
    for (const auto& r : L.rungs) ladders.insert(r.ladder);
    for (const auto& l : to.ladders)
        if (!ladders.count(l)) throw UserError("unknown ladder '" + l + "'");
    size_t n_rungs = 0;
    for (const Case* c : cases) n_rungs += rungs_of(L, to, c).size();
    if (n_rungs == 0)
        throw UserError("no rung of the ladder file matches these cases, --rung and --ladder");
    const std::vector<Job> queue = trade_queue(L, to, cases);
    double total = 0;
    std::vector<double> costs;
    for (const auto& j : queue) {
        total += j.e.particle_steps + j.e.packing_particle_steps;
        costs.push_back(j.e.wall_s);
    }
    const int cores = available_cores();
    const int jobs = to.jobs > 0 ? to.jobs : std::max(1, cores / to.threads);
    threads_per_job(jobs, to.threads, cores);  // refuses jobs x threads > cores
    std::printf(
        "tradeoff: %zu case(s), %zu rung(s) in all; %zu to run, ~%.2e particle-steps, ~%s with "
        "%d at once (each rung's estimate from the measured rate of its profile; its log says "
        "which)\n",
        cases.size(), n_rungs, queue.size(), total, human_time(makespan(costs, jobs)).c_str(),
        jobs);
    if (to.list) return list_rungs(L, to, cases);
    if (!to.collect_only)
        if (const int failed = run_queue(queue, jobs))
            std::printf("%d rung(s) failed; they read \"failed\" below\n", failed);
    for (const Case* c : cases) {
        const json::Value t = collect_tradeoff(L, *c, to.out, to.cache);
        const std::string path =
            (std::filesystem::path(to.out) / c->name / "tradeoff.json").string();
        std::filesystem::create_directories(std::filesystem::path(path).parent_path());
        json::write_file(path, t);
        std::printf("\n%s\nwrote %s\n", tradeoff_table(t).c_str(), path.c_str());
    }
}

}  // namespace bb::exp
