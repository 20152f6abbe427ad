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
#include "io/atomic_write.hpp"
#include "io/error.hpp"
#include "process.hpp"
#include "reference.hpp"
#include "reference_tables.hpp"
#include "registry.hpp"
#include "results_file.hpp"
#include "run.hpp"
#include "slurm.hpp"
#include "sweep.hpp"
#include "tradeoff.hpp"
#include "validate.hpp"

namespace bb {

namespace {
using namespace bb::exp;

void add_list(CLI::App& app) {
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
}

void add_metrics(CLI::App& app) {
    auto* mcmd = app.add_subcommand(
        "metrics",
        "List every probe and metric: its definition, unit, the series it reads and the table "
        "cells / claims it feeds (the registry of experiments/metrics/).");
    auto metrics_json = std::make_shared<bool>(false);
    auto metrics_md = std::make_shared<bool>(false);
    mcmd->add_flag("--json", *metrics_json, "print JSON");
    mcmd->add_flag("--markdown", *metrics_md,
                   "print the Markdown tables experiments/README.md carries between its registry "
                   "markers");
    mcmd->callback([metrics_json, metrics_md]() {
        const std::string ref_dir = ref::reference_dir();
        if (*metrics_json)
            std::cout << json::dump(metrics::registry_json(ref_dir)) << "\n";
        else if (*metrics_md)
            std::cout << metrics::registry_markdown(ref_dir);
        else
            std::cout << metrics::registry_text(ref_dir);
    });
}

void add_run(CLI::App& app) {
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
    run->add_option("--save-state", ro->state_file,
                    "write the engine's whole state to this file at the first sample at or "
                    "after --save-state-at (for `bafflebench bench --state FILE`: a flowing "
                    "run's load); the run goes on");
    run->add_option("--save-state-at", ro->state_at,
                    "simulated time of --save-state (s; default 0: the first sample)")
        ->check(CLI::NonNegativeNumber);
    run->add_flag("--rest-census", ro->rest_census,
                  "print, at the end, the share of particle-steps spent on spheres at rest, per "
                  "phase and flume region (and in the packing's settling when it is prepared): "
                  "a measurement that changes no result");
    auto max_hours = std::make_shared<double>(kDefaultMaxHours);
    run->add_option("--max-hours", *max_hours,
                    "refuse a run estimated to take longer (hours; default 720, 30 days)")
        ->check(finite_positive());
    run->callback([ro, case_name, max_hours]() {
        if (ro->state_at > 0 && ro->state_file.empty())
            throw UserError("--save-state-at needs --save-state FILE");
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
        // A state file there before the run is not this run's.
        auto written_at = [&]() {
            std::error_code ec;
            return std::filesystem::last_write_time(ro->state_file, ec);
        };
        const auto state_before = written_at();
        const std::string path = run_case(c, *ro);
        std::printf("wrote %s\n", path.c_str());
        if (!ro->state_file.empty() && written_at() == state_before)
            std::printf("warning: the run ended before t = %g s: no state written to %s\n",
                        ro->state_at, ro->state_file.c_str());
        for (const char* k : {"u_f_max", "h_f_max", "N_Fr", "F_R1_peak", "F_R2_peak",
                              "runup_R1_max", "runup_R2_max"}) {
            const double v = summary_value(path, k);
            if (std::isfinite(v)) std::printf("  %-14s %.4g\n", k, v);
        }
    });
}

void add_packing(CLI::App& app) {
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
        std::string csv = "id,x,y,z,radius\n";
        for (size_t i = 0; i < p.pos.size(); ++i) {
            char line[160];
            std::snprintf(line, sizeof line, "%zu,%.9g,%.9g,%.9g,%.9g\n", i, p.pos[i].x, p.pos[i].y,
                          p.pos[i].z, p.radius[i]);
            csv += line;
        }
        io::write_file_atomically(*csv_out, csv, "the packing CSV");
        std::printf("wrote %s: %zu spheres, block height %.3f m, settled in %.2f s\n",
                    csv_out->c_str(), p.pos.size(), p.height, p.settle_time);
    });
}

void add_sweep(CLI::App& app) {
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
}

void add_tradeoff(CLI::App& app) {
    auto* trade = app.add_subcommand(
        "tradeoff",
        "Speed against accuracy: run the ladders of experiments/tradeoff/ladders.json (stiffness, "
        "time step, width, skin, sampling, realisation, profiles) on a case, compare each rung "
        "with the reference and write results/tradeoff/<case>/tradeoff.json; resumes like sweep.");
    auto to = std::make_shared<TradeRequest>();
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
    trade->callback([to]() { run_tradeoff(*to); });
}

void add_reference(CLI::App& app) {
    auto r = std::make_shared<ShipRequest>();
    auto* cmd = app.add_subcommand(
        "reference",
        "Write reports/reference/ from a finished study: its report.md and diff.json, the fit, "
        "cases.csv (every case's compared metrics, revision, fidelity, wall time, particle-steps) "
        "and stamp.json (what it depends on). --check: say whether the committed one is stale. "
        "--compare: compare the results with it case by case (the same number, within the "
        "realisation band, outside) and write nothing.");
    cmd->add_option("--results", r->results_dir, "folder of <case>.h5 results")
        ->capture_default_str();
    cmd->add_option("--report", r->report_dir, "folder of the report of those results")
        ->capture_default_str();
    cmd->add_option("--fit", r->fit_file, "fit output (default <results>/fit.json)");
    cmd->add_option("--out", r->out_dir, "the reference folder")->capture_default_str();
    cmd->add_option("--fidelity", r->fidelity, "the fidelity of the study")->capture_default_str();
    auto check = std::make_shared<bool>(false);
    cmd->add_flag("--check", *check, "check the reference folder against the code; write nothing");
    auto compare = std::make_shared<bool>(false);
    auto seed = std::make_shared<int>(0);
    auto compare_json = std::make_shared<std::string>();
    cmd->add_flag("--compare", *compare,
                  "compare the current results of --results with the reference folder (--out); "
                  "write nothing")
        ->excludes("--check");
    cmd->add_option("--seed", *seed,
                    "with --compare: the packing seed the results were run with (run/sweep "
                    "--seed), to compare another realisation")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--json", *compare_json,
                    "with --compare: also write the comparison, metric by metric, as JSON to this "
                    "file");
    cmd->callback([r, check, compare, seed, compare_json]() {
        if (*compare) {
            CompareRequest q;
            q.results_dir = r->results_dir;
            q.reference_out = r->out_dir;
            q.seed = *seed;
            const Comparison c = compare_with_reference(q);
            std::cout << c.text;
            if (!compare_json->empty()) json::write_file(*compare_json, c.json);
            std::cout.flush();
            // A case the reference has whose file is there but refused was asked for and not
            // compared: a script must not take that for a clean comparison.
            if (!c.set_aside.empty())
                throw UserError(
                    std::to_string(c.set_aside.size()) +
                    " results file(s) of the reference's cases were set aside (listed "
                    "above): rerun those cases (bafflebench sweep) or remove the files");
            return;
        }
        if (*seed > 0 || !compare_json->empty())
            throw UserError("--seed and --json go with --compare");
        if (!*check) {
            std::cout << ship_reference(*r) << "\n";
            return;
        }
        const auto stale = reference_staleness(r->out_dir, ref::reference_dir());
        if (stale.empty()) {
            std::cout << r->out_dir << " is current\n";
            return;
        }
        std::string why;
        for (const auto& s : stale) why += "\n  " + s;
        const auto undeclared = undeclared_staleness(r->out_dir, ref::reference_dir());
        if (undeclared.empty()) {
            // Stale only as its declared rerun says: a comparison with it is within the noise
            // band, not "the same number".
            std::string pend;
            for (const auto& [k, w] : reference_pending(r->out_dir)) pend += "\n  " + k + ": " + w;
            throw UserError(r->out_dir +
                            " is stale, and its rerun is pending (pending.json):" + pend +
                            "\nuntil then compare with it within the noise band, not for "
                            "the same numbers");
        }
        throw UserError(r->out_dir + " is stale:" + why + "\nregenerate it: make reference");
    });
}

}  // namespace

void register_experiment_commands(CLI::App& app) {
    add_list(app);
    add_metrics(app);
    add_run(app);
    add_packing(app);
    add_sweep(app);
    add_tradeoff(app);
    add_reference(app);
}

}  // namespace bb
