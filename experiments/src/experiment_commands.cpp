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
#include "flume.hpp"
#include "io/error.hpp"
#include "io/h5.hpp"
#include "process.hpp"
#include "run.hpp"
#include "slurm.hpp"
#include "tradeoff.hpp"

namespace bb {

namespace {
using namespace bb::exp;

void add_run_options(CLI::App* cmd, RunOptions& o) {
    cmd->add_option("--fidelity", o.fidelity,
                    "fidelity profile: paper, fast or quick (experiments/fidelity.json)");
    cmd->add_option("--threads", o.threads, "OpenMP threads (default: all cores)")
        ->check(bb::cli::non_negative());
    cmd->add_option("--dt", o.dt, "override the time step (s); recorded in the results")
        ->check(bb::cli::positive());
    cmd->add_option("--young-modulus", o.young,
                    "override the particle Young's modulus (Pa); wall moduli scale with it")
        ->check(bb::cli::positive());
    cmd->add_flag("--force-dt", o.force_dt, "run even if dt exceeds the Rayleigh limit");
    cmd->add_option("--max-time", o.max_time, "override the profile's simulated horizon (s)")
        ->check(bb::cli::positive());
    cmd->add_flag("!--no-early-stop", o.early_stop,
                  "run to the horizon instead of stopping once the flow has left or stopped");
    cmd->add_option("--periods", o.periods,
                    "override the simulated width in 0.1 m baffle periods (1-3)")
        ->check(CLI::Range(1, 3));
    cmd->add_option("--skin", o.skin, "override the Verlet skin (smallest-particle diameters)")
        ->check(bb::cli::positive());
    cmd->add_option("--sample-interval", o.sample_interval,
                    "override the probe sampling interval (s)")
        ->check(bb::cli::positive());
    cmd->add_option("--young-floor", o.young_floor,
                    "override the lowest softened modulus (Pa) of a softened profile")
        ->check(bb::cli::positive());
    cmd->add_option("--seed", o.seed, "packing seed (another realisation of the same case)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--out", o.out_dir, "results folder (default: results)");
    cmd->add_option("--cache", o.cache_dir, "settled-packing cache folder (default: cache)");
}

double summary_value(const std::string& path, const char* key) {
    try {
        h5::File f = h5::File::open(path);
        return f.open_group("summary").attr_double(key);
    } catch (const UserError&) {
        return std::nan("");
    }
}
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
    run->callback([ro, case_name]() {
        const Case& c = find_case(*case_name);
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
        "current; a killed sweep resumes where it stopped.");
    auto so = std::make_shared<RunOptions>();
    auto names = std::make_shared<std::vector<std::string>>();
    auto jobs = std::make_shared<int>(1);
    auto tpj = std::make_shared<int>(0);
    sweep->add_option("--set", *names, "quick | full | case names")->required();
    sweep->add_option("--jobs", *jobs, "cases run at once")->check(bb::cli::positive());
    sweep->add_option("--threads-per-job", *tpj, "threads per case (default: cores / jobs)");
    auto slurm = std::make_shared<bool>(false);
    auto partition = std::make_shared<std::string>();
    auto time_limit = std::make_shared<std::string>("24:00:00");
    sweep->add_flag("--slurm", *slurm,
                    "submit a Slurm job array (one case per task) and a fit + report job that "
                    "depends on it, instead of running here");
    sweep->add_option("--partition", *partition, "Slurm partition (with --slurm)");
    sweep->add_option("--time-limit", *time_limit, "Slurm time limit per task (with --slurm)");
    add_run_options(sweep, *so);
    sweep->callback([so, names, jobs, tpj, slurm, partition, time_limit]() {
        std::vector<Case> cases = case_set(*names);
        const Fidelity f = fidelity_for(*so);
        std::vector<const Case*> todo;
        for (const auto& c : cases)
            if (!result_is_current(result_path(so->out_dir, c.name), c, f)) todo.push_back(&c);
        // Up-front estimate: particles x steps over the profile's horizon (an upper bound).
        auto particles_of = [&](const Case* c) {
            return static_cast<double>(particle_count(*c, f));
        };
        double psteps = 0;
        for (const Case* c : todo) psteps += particles_of(c) * f.max_time / f.time_step();
        // Longest first (baffle cases run longer: material stays behind the rows), so that
        // parallel jobs finish together.
        std::stable_sort(todo.begin(), todo.end(), [&](const Case* a, const Case* b) {
            return particles_of(a) * (a->baffles() ? 2 : 1) >
                   particles_of(b) * (b->baffles() ? 2 : 1);
        });
        const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
        const int threads = *tpj > 0 ? *tpj : std::max(1, static_cast<int>(cores) / *jobs);
        const double rate = 8e6 * std::min<double>(cores, *jobs * threads);  // measured bench order
        std::printf(
            "sweep: %zu cases, %zu to run (%zu current), fidelity %s (%s); at most %.2e "
            "particle-steps, <= %.1f h at ~%.0e particle-steps/s\n",
            cases.size(), todo.size(), cases.size() - todo.size(), f.name.c_str(),
            profile_measurement(f).c_str(), psteps, psteps / rate / 3600, rate);
        std::fflush(stdout);
        if (*slurm) {
            if (todo.empty()) {
                std::printf("nothing to submit: every result is current\n");
                return;
            }
            // Tasks of one size distribution share a settled packing: make each once here, so
            // that array tasks never build the same cache file at the same time.
            for (const Case* c : todo) settled_packing(*c, f, so->cache_dir, 0, true);
            std::vector<std::string> todo_names;
            for (const Case* c : todo) todo_names.push_back(c->name);
            const SlurmPlan plan =
                write_slurm_scripts(todo_names, self_exe(), so->fidelity, so->out_dir,
                                    so->cache_dir, *tpj > 0 ? *tpj : 2, *partition, *time_limit);
            const std::string ids = submit_slurm(plan);
            std::printf("submitted Slurm array + finish job: %s (scripts and logs in %s)\n",
                        ids.c_str(), plan.dir.c_str());
            return;
        }
        std::map<pid_t, const Case*> running;
        std::map<std::string, std::pair<std::string, double>> status;
        std::map<std::string, std::chrono::steady_clock::time_point> started;
        size_t next = 0;
        auto launch = [&](const Case* c) {
            RunOptions child = *so;
            child.threads = threads;
            const std::string log =
                (std::filesystem::path(so->out_dir) / (c->name + ".log")).string();
            const pid_t pid = spawn_logged(run_command_line(c->name, child), log, c->name);
            running[pid] = c;
            started[c->name] = std::chrono::steady_clock::now();
            std::printf("  started %s (log %s)\n", c->name.c_str(), log.c_str());
            std::fflush(stdout);
        };
        // Runs share the settled packing of their size distribution: prepare each cache once
        // before running cases in parallel so two jobs never build the same packing.
        if (*jobs > 1)
            for (const Case* c : todo) settled_packing(*c, f, so->cache_dir, 0, false);
        while (next < todo.size() || !running.empty()) {
            while (next < todo.size() && static_cast<int>(running.size()) < *jobs)
                launch(todo[next++]);
            int st = 0;
            pid_t pid = wait_child(st);
            if (pid < 0) break;
            const Case* c = running[pid];
            running.erase(pid);
            const double secs =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - started[c->name])
                    .count();
            const bool ok = WIFEXITED(st) && WEXITSTATUS(st) == 0;
            status[c->name] = {ok ? "done" : "FAILED (see log)", secs};
            std::printf("  %s %s in %.0f s\n", ok ? "finished" : "FAILED", c->name.c_str(), secs);
            std::fflush(stdout);
        }
        std::printf("\n%-22s %-18s %9s %10s %10s %10s\n", "case", "status", "wall (s)", "F_R1 (N)",
                    "runup R1", "N_Fr");
        int failed = 0;
        for (const auto& c : cases) {
            const std::string path = result_path(so->out_dir, c.name);
            auto it = status.find(c.name);
            const std::string s = it == status.end() ? "current (skipped)" : it->second.first;
            failed += s.rfind("FAILED", 0) == 0;
            std::printf("%-22s %-18s %9.0f %10.1f %10.3f %10.2f\n", c.name.c_str(), s.c_str(),
                        it == status.end() ? 0.0 : it->second.second,
                        summary_value(path, "F_R1_peak"), summary_value(path, "runup_R1_max"),
                        summary_value(path, "N_Fr"));
        }
        if (failed)
            throw UserError(std::to_string(failed) + " case(s) failed; their logs are in " +
                            so->out_dir);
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
        const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
        const int jobs =
            to->jobs > 0 ? to->jobs : std::max(1, static_cast<int>(cores) / to->threads);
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
                failed += !ok;
                std::printf("  %s %s / %s\n", ok ? "finished" : "FAILED (see its log)",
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
