// The experiments' subcommands: list, run, sweep.
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <thread>

#include "catalog.hpp"
#include "cli/checks.hpp"
#include "estimate.hpp"
#include "flume.hpp"
#include "io/error.hpp"
#include "io/h5.hpp"
#include "process.hpp"
#include "run.hpp"
#include "slurm.hpp"
#include "sweep.hpp"
#include "tradeoff.hpp"
#include "validate.hpp"

namespace bb {

namespace {
using namespace bb::exp;

}  // namespace

void register_experiment_commands(CLI::App& app) {
    // list
    auto* list = app.add_subcommand("list",
                                    "List the paper's 96 cases with their parameters and the "
                                    "published table cells each feeds.");
    auto list_json = std::make_shared<bool>(false);
    list->add_flag("--json", *list_json, "print JSON");
    list->callback([list_json]() {
        if (*list_json) {
            json::Array a;
            for (const auto& c : all_cases()) a.push_back(case_json(c));
            std::cout << json::dump(json::Value(a));
            return;
        }
        for (const auto& c : all_cases()) {
            std::string mix;
            for (const auto& s : c.mix) {
                char b[48];
                std::snprintf(b, sizeof b, "%s%.0f%% %.1f mm", mix.empty() ? "" : " + ",
                              100 * s.mass_fraction, 1e3 * s.diameter);
                mix += b;
            }
            std::string feeds;
            for (const auto& fd : c.feeds()) feeds += (feeds.empty() ? "" : "; ") + fd;
            std::printf("%-22s slope %2.0f  %-6s  %-26s feeds %s\n", c.name.c_str(), c.slope_deg,
                        c.variant.c_str(), mix.c_str(), feeds.c_str());
        }
        std::printf("%zu cases\n", all_cases().size());
    });

    // run
    auto* run =
        app.add_subcommand("run",
                           "Run one case (e.g. mono-d10-a35-baffle) and write results/<case>.h5 "
                           "(atomically: a killed run leaves no result).");
    auto ro = std::make_shared<RunOptions>();
    auto case_name = std::make_shared<std::string>();
    run->add_option("CASE", *case_name, "case name (bafflebench list)")->required();
    add_run_options(run, *ro);
    run->add_option("--snapshots", ro->snapshot_interval,
                    "store particle snapshots every S seconds and write CASE.xdmf for ParaView")
        ->check(bb::cli::positive());
    auto max_hours = std::make_shared<double>(kDefaultMaxHours);
    run->add_option("--max-hours", *max_hours,
                    "refuse a run estimated to take longer (hours; default 720, 30 days)")
        ->check(finite_positive());
    run->callback([ro, case_name, max_hours]() {
        const Case& c = find_case(*case_name);
        const Fidelity f = fidelity_for(*ro);
        check_run(c, f, *ro);
        const int cores = available_cores();
        if (ro->threads > cores)
            std::printf(
                "warning: %d threads on %d core(s): an oversubscribed run can be tens of "
                "times slower\n",
                ro->threads, cores);
        const Estimate e = estimate_run(c, f, *ro, Measurements(ro->out_dir));
        std::printf("%s: %s\n", c.name.c_str(), describe(e).c_str());
        std::fflush(stdout);
        check_cost(c, e, *max_hours);
        const std::string path = run_case(c, *ro);
        std::printf("wrote %s\n", path.c_str());
        for (const char* k : {"u_f_max", "h_f_max", "N_Fr", "F_R1_peak", "F_R2_peak",
                              "runup_R1_max", "runup_R2_max"}) {
            const double v = summary_value(path, k);
            if (std::isfinite(v)) std::printf("  %-14s %.4g\n", k, v);
        }
    });

    // packing
    auto* pack = app.add_subcommand(
        "packing",
        "Make (or load from the cache) the settled packing of a case's size distribution and "
        "write it as CSV (id,x,y,z,radius in metres), e.g. for `bafflebench bench --from`.");
    auto po = std::make_shared<RunOptions>();
    auto pcase = std::make_shared<std::string>();
    auto csv_out = std::make_shared<std::string>();
    pack->add_option("CASE", *pcase, "case name (its size distribution is what matters)")
        ->required();
    pack->add_option("--csv", *csv_out, "output CSV file")->required();
    add_run_options(pack, *po);
    pack->callback([po, pcase, csv_out]() {
        const Case& c = find_case(*pcase);
        check_run(c, fidelity_for(*po), *po);
        const Packing p = settled_packing(c, fidelity_for(*po), po->cache_dir, po->threads, true);
        FILE* f = std::fopen(csv_out->c_str(), "w");
        if (!f) throw UserError("cannot write '" + *csv_out + "'");
        std::fprintf(f, "id,x,y,z,radius\n");
        for (size_t i = 0; i < p.pos.size(); ++i)
            std::fprintf(f, "%zu,%.9g,%.9g,%.9g,%.9g\n", i, p.pos[i].x, p.pos[i].y, p.pos[i].z,
                         p.radius[i]);
        std::fclose(f);
        std::printf("wrote %s: %zu spheres, block height %.3f m, settled in %.2f s\n",
                    csv_out->c_str(), p.pos.size(), p.height, p.settle_time);
    });

    // sweep
    auto* sweep = app.add_subcommand(
        "sweep",
        "Run a set of cases (quick, full, or names), skipping those whose results are complete and "
        "current; a killed sweep resumes where it stopped. Prints the plan and its estimate first "
        "(--dry-run: only that), and each case's estimated against its actual time at the end.");
    auto so = std::make_shared<SweepOptions>();
    sweep->add_option("--set", so->set, "quick | full | case names")->required();
    sweep->add_option("--jobs", so->jobs, "cases run at once")->check(whole_number(1, 4096));
    sweep
        ->add_option("--threads-per-job", so->threads_per_job,
                     "threads per case (default: cores / jobs; jobs x threads <= cores)")
        ->check(whole_number(1, 4096));
    sweep->add_flag("--dry-run", so->dry_run,
                    "print the plan (cases, order, jobs x threads) and the estimate; run nothing");
    sweep
        ->add_option("--max-hours", so->max_hours,
                     "refuse a case estimated to take longer (hours; default 720)")
        ->check(finite_positive());
    sweep->add_flag("--slurm", so->slurm,
                    "submit a Slurm job array (one case per task) and a fit + report job that "
                    "depends on it, instead of running here");
    sweep->add_option("--partition", so->partition, "Slurm partition (with --slurm)");
    sweep->add_option("--time-limit", so->time_limit, "Slurm time limit per task (with --slurm)");
    add_run_options(sweep, so->run);
    sweep->get_option("--threads")->description("threads per case (the same as --threads-per-job)");
    sweep->callback([so, sweep]() {
        SweepOptions o = *so;
        // --threads (a run option) means threads per case here, as --threads-per-job does.
        if (sweep->count("--threads")) {
            if (sweep->count("--threads-per-job") && o.threads_per_job != o.run.threads)
                throw UserError("--threads " + std::to_string(o.run.threads) +
                                " and --threads-per-job " + std::to_string(o.threads_per_job) +
                                " disagree: give one of them");
            o.threads_per_job = o.run.threads;
        }
        o.max_hours_given = sweep->count("--max-hours") > 0;
        run_sweep(o);
    });

    // tradeoff
    auto* trade = app.add_subcommand(
        "tradeoff",
        "Speed against accuracy: run the ladders of experiments/tradeoff/ladders.json (stiffness, "
        "time step, width, skin, sampling, realisation, profiles) on a case, compare each rung "
        "with the reference and write results/tradeoff/<case>/tradeoff.json; resumes like sweep.");
    struct TradeOpts {
        std::vector<std::string> cases, rungs, ladders;
        int jobs = 0, threads = 1;
        std::string out = "results/tradeoff", cache = "cache";
        bool list = false, collect_only = false;
    };
    auto to = std::make_shared<TradeOpts>();
    trade->add_option("--case", to->cases, "case(s) (default: the ladder file's cases)");
    trade->add_option("--rung", to->rungs, "only these rungs (names as in --list)");
    trade->add_option("--ladder", to->ladders,
                      "only these ladders: reference young dt width skin sampling realisation end "
                      "profile");
    trade->add_option("--jobs", to->jobs, "rungs run at once (default: cores / threads)")
        ->check(bb::cli::positive());
    trade->add_option("--threads-per-job", to->threads, "threads per rung (default 1)")
        ->check(bb::cli::positive());
    trade->add_option("--out", to->out, "trade-study folder (default: results/tradeoff)");
    trade->add_option("--cache", to->cache, "settled-packing cache folder (default: cache)");
    trade->add_flag("--list", to->list, "print the rungs, their settings and status; run nothing");
    trade->add_flag("--collect-only", to->collect_only,
                    "run nothing: compare the rungs that have results and write tradeoff.json");
    trade->callback([to]() {
        const Ladders L = load_ladders();
        std::vector<const Case*> cases;
        for (const auto& n : to->cases.empty() ? L.cases : to->cases)
            cases.push_back(&find_case(n));
        for (const auto& n : to->rungs) L.rung(n);  // unknown names are errors
        std::set<std::string> ladders;
        for (const auto& r : L.rungs) ladders.insert(r.ladder);
        for (const auto& l : to->ladders)
            if (!ladders.count(l)) throw UserError("unknown ladder '" + l + "'");
        // A case's rungs: those named with --rung, else the case's list in the ladder file,
        // narrowed to the --ladder ones.
        auto rungs_of = [&](const Case* c) {
            std::vector<const Rung*> out;
            for (const Rung* r : L.rungs_for(c->name))
                if ((to->rungs.empty() ||
                     std::count(to->rungs.begin(), to->rungs.end(), r->name)) &&
                    (to->ladders.empty() ||
                     std::count(to->ladders.begin(), to->ladders.end(), r->ladder)))
                    out.push_back(r);
            return out;
        };
        size_t n_rungs = 0;
        for (const Case* c : cases) n_rungs += rungs_of(c).size();
        if (n_rungs == 0)
            throw UserError("no rung of the ladder file matches these cases, --rung and --ladder");
        // The queue: (case, rung) pairs without a current result, costliest first.
        struct Job {
            const Case* c;
            const Rung* r;
            RunOptions o;
            double cost;
            std::string packing;
        };
        std::vector<Job> queue;
        for (const Case* c : cases)
            for (const Rung* r : rungs_of(c)) {
                RunOptions o = rung_options(*r, *c, to->out, to->cache, to->threads);
                const Fidelity f = fidelity_for(o);
                const std::string path = result_path(o.out_dir, c->name);
                if (result_is_current(path, *c, f)) continue;
                const double n = static_cast<double>(particle_count(*c, f));
                const double horizon = f.early_stop ? 2.5 : f.max_time;  // typical flow time
                queue.push_back(
                    {c, r, o, n * horizon / f.time_step(), packing_path(*c, f, to->cache)});
            }
        std::stable_sort(queue.begin(), queue.end(),
                         [](const Job& a, const Job& b) { return a.cost > b.cost; });
        double total = 0;
        for (const auto& j : queue) total += j.cost;
        const int cores = available_cores();
        const int jobs = to->jobs > 0 ? to->jobs : std::max(1, cores / to->threads);
        threads_per_job(jobs, to->threads, cores);  // refuses jobs x threads > cores
        std::printf(
            "tradeoff: %zu case(s), %zu rung(s) in all; %zu to run, ~%.2e particle-steps "
            "(~%.1f h at 8e6 particle-steps/s per thread, %d at once)\n",
            cases.size(), n_rungs, queue.size(), total, total / (8e6 * to->threads * jobs) / 3600,
            jobs);
        if (to->list) {
            for (const Case* c : cases) {
                std::printf("\n%s\n", c->name.c_str());
                for (const Rung* r : rungs_of(c)) {
                    const RunOptions o = rung_options(*r, *c, to->out, to->cache, to->threads);
                    const Fidelity f = fidelity_for(o);
                    const bool cur = result_is_current(result_path(o.out_dir, c->name), *c, f);
                    std::printf("  %-12s %-11s E %8.3g Pa  dt %9.3g s  %d period(s)  %-9s %s\n",
                                r->name.c_str(), r->ladder.c_str(), 50e9 * f.young_factor(),
                                f.time_step(), f.periods, cur ? "current" : "to run",
                                r->label.c_str());
                }
            }
            return;
        }
        if (!to->collect_only) {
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
                // Start what may start: a rung waits while another builds its packing.
                for (size_t k = 0; k < queue.size() && static_cast<int>(running.size()) < jobs; ++k)
                    if (!started[k] && !busy_packing(queue[k])) {
                        const Job& j = queue[k];
                        // Another trade study may have run it, or be running it, meanwhile.
                        const std::string res = result_path(j.o.out_dir, j.c->name);
                        if (result_is_current(res, *j.c, fidelity_for(j.o)) ||
                            RunLock::held_elsewhere(res)) {
                            started[k] = true;
                            std::printf("  skipped %s / %s: done or running elsewhere\n",
                                        j.c->name.c_str(), j.r->name.c_str());
                            continue;
                        }
                        const std::string log =
                            (std::filesystem::path(j.o.out_dir) / (j.c->name + ".log")).string();
                        running[spawn_logged(run_command_line(j.c->name, j.o), log,
                                             j.c->name + " / " + j.r->name)] = k;
                        started[k] = true;
                        std::printf("  started %s / %s (log %s)\n", j.c->name.c_str(),
                                    j.r->name.c_str(), log.c_str());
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
            if (failed) std::printf("%d rung(s) failed; they read \"failed\" below\n", failed);
        }
        for (const Case* c : cases) {
            const json::Value t = collect_tradeoff(L, *c, to->out, to->cache);
            const std::string path =
                (std::filesystem::path(to->out) / c->name / "tradeoff.json").string();
            std::filesystem::create_directories(std::filesystem::path(path).parent_path());
            json::write_file(path + ".part", t);
            std::filesystem::rename(path + ".part", path);
            std::printf("\n%s\nwrote %s\n", tradeoff_table(t).c_str(), path.c_str());
        }
    });
}

}  // namespace bb
