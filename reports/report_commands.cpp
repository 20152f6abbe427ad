// `bafflebench report`: the comparison report a referee opens (reads files only).
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>

#include "budget.hpp"
#include "catalog.hpp"
#include "cli/checks.hpp"
#include "io/atomic_write.hpp"
#include "io/error.hpp"
#include "io/json.hpp"
#include "noise.hpp"
#include "reference_tables.hpp"
#include "report.hpp"
#include "results_file.hpp"
#include "summary_stats.hpp"

namespace bb {
namespace {
// After the report is written: results files under their final names that could not be used
// (unreadable, complete != 1, another format version, another case's file, a failed checksum)
// are printed one line each and make the command fail, so that a script never takes a report
// built around broken files for a good one. The report itself lists them too.
void fail_on_unusable_results(const std::string& results_dir, const report::Outcome& out) {
    std::string bad;
    int n = 0;
    for (const auto& spec : report::catalog()) {
        const report::CaseData c = report::read_case(results_dir, spec.name());
        if (c.state == "ok" || c.state == "missing" || c.state == "partial") continue;
        std::cout << "set aside " << results::path_for(results_dir, c.name) << ": " << c.state
                  << ": " << c.detail << "\n";
        ++n;
        if (n <= 3)
            bad += (bad.empty() ? "" : "; ") + c.name + " (" + c.state + ": " + c.detail + ")";
    }
    std::cout.flush();
    if (n)
        throw UserError("wrote " + out.index_html + ", but " + std::to_string(n) +
                        " results file(s) could not be used: " + bad + (n > 3 ? "; ..." : "") +
                        ": rerun those cases (bafflebench sweep) or remove the files");
}
// The output folder's lock, held while a report is written into it: two reports into one --out
// mixed one study's text with the other's figures. A second report is refused at once.
class OutLock {
  public:
    explicit OutLock(const std::string& out_dir) {
        std::filesystem::create_directories(out_dir);
        const std::string path = (std::filesystem::path(out_dir) / ".report.lock").string();
        fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
        if (fd_ < 0)
            throw UserError("cannot create the lock file " + path + ": " + std::strerror(errno));
        if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
            ::close(fd_);
            throw UserError("another report is being written into " + out_dir + " (lock " + path +
                            " is held): wait for it, or give this one another --out");
        }
    }
    ~OutLock() { ::close(fd_); }
    OutLock(const OutLock&) = delete;
    OutLock& operator=(const OutLock&) = delete;

  private:
    int fd_ = -1;
};

// LABEL=PATH of option `opt`: refused by name when malformed or when PATH does not exist.
report::noise::ReplicaSource label_path(const std::string& r, const std::string& opt) {
    const auto eq = r.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == r.size())
        throw UserError(opt + " '" + r + "': expected LABEL=PATH");
    const std::string path = r.substr(eq + 1);
    if (!std::filesystem::exists(path))
        throw UserError(opt + " '" + r + "': no such file or folder '" + path + "'");
    return {path, r.substr(0, eq)};
}

// The noise model at `path` (empty: the committed one).
report::noise::Model noise_model_at(const std::string& path) {
    const std::string p = path.empty() ? report::noise::default_path() : path;
    if (!std::filesystem::exists(p))
        throw UserError("no noise model '" + p + "' (bafflebench noise --out writes one)");
    return report::noise::from_json(json::parse_file(p), p);
}

// Writes <dir>/<stem>.json and <dir>/<stem>.txt, prints the text and where it went.
void write_outputs(const std::string& out, const std::string& stem, const json::Value& v,
                   const std::string& text, const std::string& what) {
    const auto dir = std::filesystem::path(out);
    std::filesystem::create_directories(dir);
    const auto js = dir / (stem + ".json"), txt = dir / (stem + ".txt");
    json::write_file(js.string(), v);
    io::write_file_atomically(txt.string(), text, what);
    std::cout << text << "wrote " << js.string() << ", " << txt.string() << "\n";
}
}  // namespace

// `bafflebench noise`: the noise model from seed replicas, or the noise verdicts of a diff.json.
void register_noise_command(CLI::App& app) {
    struct Opts {
        std::vector<std::string> replicas;
        std::string set = "noise", profile = "quick", out, verdicts, answer, model, engine;
        std::vector<std::string> bias, equivalence;
    };
    auto o = std::make_shared<Opts>();
    auto* cmd = app.add_subcommand(
        "noise",
        "The noise model: the relative scatter of one run from packing-seed replicas of the "
        "stratified set (experiments/noise/README.md); or, with --verdicts, the noise verdict of "
        "each table cell of a written diff.json (never runs a simulation)");
    cmd->add_option("--replica", o->replicas,
                    "LABEL=PATH, repeatable: a replica of every case of the set, as a results "
                    "folder or a reference cases.csv (e.g. seed1=reports/reference/cases.csv "
                    "seed2=DIR2 seed3=DIR3)");
    cmd->add_option("--set", o->set, "the case set (catalog.json)")->capture_default_str();
    cmd->add_option("--profile", o->profile, "the fidelity profile the replicas ran at")
        ->capture_default_str();
    cmd->add_option("--out", o->out,
                    "folder for noise_model.json and noise_model.txt, or with --bias "
                    "fidelity_bias.json and .txt (default: print the text)");
    cmd->add_option("--engine", o->engine,
                    "which engine made the runs, in words (default: the revisions the results "
                    "record)");
    cmd->add_option("--bias", o->bias,
                    "BASE=PATH AGAINST=PATH: the paired relative difference of two fidelities "
                    "over the cases of --set both hold (e.g. quick=reports/reference/cases.csv "
                    "fast=DIR), printed per metric with its 95 % interval")
        ->expected(2);
    cmd->add_option("--equivalence", o->equivalence,
                    "REF=PATH NEW=PATH: the equivalence check of a bit-moving engine change "
                    "(experiments/noise/README.md) over every case of the catalog both hold, e.g. "
                    "reference=reports/reference/cases.csv new=DIR; exits non-zero when not "
                    "equivalent")
        ->expected(2);
    cmd->add_option("--verdicts", o->verdicts,
                    "a diff.json: print its table cells' noise verdicts per quantity instead");
    cmd->add_option("--answer", o->answer,
                    "a diff.json: print the README's answer tables from it (one per quantity "
                    "family: the mean offset with its 95 % interval, the consistent cells, the "
                    "paper rung, the verdict)");
    cmd->add_option("--model", o->model,
                    "with --verdicts or --answer: the noise model (default: "
                    "experiments/noise/noise_model.json)");
    cmd->callback([o] {
        if (!o->equivalence.empty()) {
            const auto ref = label_path(o->equivalence[0], "--equivalence");
            const auto now = label_path(o->equivalence[1], "--equivalence");
            const auto model = noise_model_at(o->model);
            std::vector<std::string> names;
            for (const auto& c : exp::all_cases()) names.push_back(c.name);
            const auto e = report::noise::equivalence(ref, now, names, model);
            std::cout << report::noise::render_equivalence_text(e, ref.label, now.label);
            std::cout.flush();
            if (!e.pass()) throw UserError("not equivalent (above)");
            return;
        }
        if (!o->bias.empty()) {
            const auto base = label_path(o->bias[0], "--bias");
            const auto against = label_path(o->bias[1], "--bias");
            std::vector<std::string> names;
            for (const auto& c : exp::case_set({o->set})) names.push_back(c.name);
            const auto bias = report::noise::paired_bias(base, against, names);
            const std::string text =
                report::noise::render_bias_text(bias, base.label, against.label);
            if (o->out.empty()) {
                std::cout << text;
                return;
            }
            // The command, each folder named by its label (no machine's path).
            auto shown = [](const report::noise::ReplicaSource& r) {
                return r.label + "=" + (r.path.rfind('/', 0) == 0 ? "DIR_" + r.label : r.path);
            };
            const std::string made = "bafflebench noise --set " + o->set + " --bias " +
                                     shown(base) + " " + shown(against);
            write_outputs(o->out, "fidelity_bias",
                          report::noise::bias_to_json(bias, base.label, against.label, made),
                          text + "made with: " + made + "\n", "the fidelity bias");
            return;
        }
        if (!o->answer.empty()) {
            const auto model = noise_model_at(o->model);
            const auto rows = report::noise::rejudge_diff(o->answer, ref::reference_dir(), &model);
            const json::Value diff = json::parse_file(o->answer);
            std::cout << report::noise::answer_markdown(
                report::summary_stats(rows),
                diff.has("why_we_differ") ? diff.at("why_we_differ") : json::Value(),
                model.profile);
            return;
        }
        if (!o->verdicts.empty()) {
            const auto model = noise_model_at(o->model);
            const auto rows =
                report::noise::rejudge_diff(o->verdicts, ref::reference_dir(), &model);
            std::cout << "# Noise verdicts of " << o->verdicts
                      << " against the noise model of the '" << model.profile << "' profile ("
                      << (o->model.empty() ? std::string("experiments/noise/noise_model.json")
                                           : o->model)
                      << ")\n"
                      << report::noise::verdict_table_text(report::summary_stats(rows));
            return;
        }
        if (o->replicas.size() < 2)
            throw UserError("--replica: give at least two replicas (LABEL=PATH)");
        std::vector<report::noise::ReplicaSource> src;
        std::string made = "bafflebench noise --set " + o->set + " --profile " + o->profile;
        std::string made_dirs;
        for (const auto& r : o->replicas) {
            const auto lp = label_path(r, "--replica");
            const std::string label = lp.label, path = lp.path;
            // A label seedK names the sweep that made a results folder: --seed K.
            const bool csv = std::filesystem::path(path).extension() == ".csv";
            const std::string seed = label.rfind("seed", 0) == 0 && label.size() > 4
                                         ? " --seed " + label.substr(4)
                                         : std::string();
            const std::string sweep = "bafflebench sweep --set " + o->set + " --fidelity " +
                                      o->profile + seed + " --out DIR_" + label;
            src.push_back({path, label + " (" + (csv ? path : "results of " + sweep) + ")"});
            made += " --replica " + label + "=" + (csv ? path : "DIR_" + label);
            if (!csv)
                made_dirs += (made_dirs.empty() ? "" : "; ") + std::string("DIR_") + label +
                             " from " + sweep;
        }
        if (!made_dirs.empty()) made += " (" + made_dirs + ")";
        std::vector<std::string> names;
        for (const auto& c : exp::case_set({o->set})) names.push_back(c.name);
        auto model = report::noise::build(src, names, o->profile, made);
        model.profile_parameters = report::noise::profile_parameters(o->profile);
        if (!o->engine.empty()) model.engine = o->engine;
        const std::string text = report::noise::render_text(model);
        if (o->out.empty()) {
            std::cout << text;
            return;
        }
        write_outputs(o->out, "noise_model", report::noise::to_json(model), text,
                      "the noise model");
    });
}

// `bafflebench budget`: the error budget of the budget set (experiments/budget/README.md).
void register_budget_command(CLI::App& app) {
    struct Opts {
        std::vector<std::string> replicas, bias;
        std::string set = "budget", out, model;
    };
    auto o = std::make_shared<Opts>();
    auto* cmd = app.add_subcommand(
        "budget",
        "The error budget: per table cell of the budget set, our offset from the paper against "
        "our noise, each recorded metric alternative's effect read from the same runs, the "
        "fidelity's bias, and explained / partly explained / not explained "
        "(experiments/budget/README.md; never runs a simulation)");
    cmd->add_option("--replica", o->replicas,
                    "LABEL=DIR, repeatable: a results folder holding every case of the set (one "
                    "packing seed each, e.g. seed1=DIR1 seed2=DIR2)")
        ->required();
    cmd->add_option("--set", o->set, "the case set (catalog.json)")->capture_default_str();
    cmd->add_option("--bias", o->bias,
                    "BASE=PATH AGAINST=PATH: the fidelity bias as `noise --bias` measures it, over "
                    "the set `bias` (e.g. quick=reports/reference/cases.csv fast=DIR)")
        ->expected(2);
    cmd->add_option("--model", o->model,
                    "the noise model (default: experiments/noise/noise_model.json)");
    cmd->add_option("--out", o->out, "folder for budget.txt and budget.json (default: print)");
    cmd->callback([o] {
        std::vector<std::string> stems;
        for (const auto& c : exp::case_set({o->set})) {
            const std::string stem = c.name.substr(0, c.name.rfind('-'));
            if (std::find(stems.begin(), stems.end(), stem) == stems.end()) stems.push_back(stem);
        }
        std::vector<report::budget::Summaries> reps;
        std::vector<std::string> labels;
        for (const auto& r : o->replicas) {
            const auto lp = label_path(r, "--replica");
            reps.push_back(report::budget::read_replica(lp.path, stems));
            labels.push_back(lp.label);
        }
        const auto model = noise_model_at(o->model);
        report::budget::Bias bias;
        if (!o->bias.empty()) {
            const auto a = label_path(o->bias[0], "--bias"), b = label_path(o->bias[1], "--bias");
            std::vector<std::string> names;
            for (const auto& c : exp::case_set({"bias"})) names.push_back(c.name);
            for (auto& m : report::noise::paired_bias(a, b, names)) bias[{m.variant, m.metric}] = m;
        }
        auto budget = report::budget::judge(reps, labels, stems, ref::reference_dir(), model, bias);
        // The command, with each folder named by what made it (no machine's path).
        budget.made_with = "bafflebench budget --set " + o->set;
        for (const auto& l : labels) budget.made_with += " --replica " + l + "=DIR_" + l;
        for (size_t k = 0; k < o->bias.size(); ++k) {
            const auto lp = label_path(o->bias[k], "--bias");
            budget.made_with += std::string(k == 0 ? " --bias " : " ") + lp.label + "=" +
                                (lp.path.rfind('/', 0) == 0 ? "DIR_" + lp.label : lp.path);
        }
        budget.made_with += " (DIR_seedK: bafflebench sweep --set " + o->set +
                            " --fidelity quick --seed K --out DIR_seedK; DIR_fast: bafflebench "
                            "sweep --set bias --fidelity fast --out DIR_fast, when given)";
        const std::string text = report::budget::render_text(budget);
        if (o->out.empty()) {
            std::cout << text;
            return;
        }
        write_outputs(o->out, "budget", report::budget::to_json(budget), text, "the error budget");
    });
}

void register_report_commands(CLI::App& app) {
    register_noise_command(app);
    register_budget_command(app);
    auto opt = std::make_shared<report::Options>();
    auto* cmd = app.add_subcommand(
        "report",
        "Compare results/*.h5 and the fit with the published tables and claims; writes "
        "index.html, report.md and diff.json, with the speed-against-accuracy trade study "
        "(never runs a simulation)");
    cmd->add_option("--results", opt->results_dir, "folder of <case>.h5 results")
        ->capture_default_str()
        ->check(bb::cli::folder(true));
    cmd->add_option("--out", opt->out_dir, "output folder")
        ->capture_default_str()
        ->check(bb::cli::folder(false));
    cmd->add_option("--reference-dir", opt->reference_dir,
                    "reference_tables/ folder (default: $BAFFLEBENCH_REFERENCE_DIR or the "
                    "source tree's)");
    cmd->add_option("--fit", opt->fit_file, "fit output (default <results>/fit.json)");
    cmd->add_option("--committed-tradeoff", opt->committed_tradeoff_dir,
                    "folder of committed trade-study copies <case>.json, read for the cases "
                    "<results>/tradeoff/<case>/tradeoff.json lacks (default: the source tree's "
                    "experiments/tradeoff)");
    cmd->add_option("--noise", opt->noise_file,
                    "noise model for the second verdict (default: experiments/noise/"
                    "noise_model.json when it exists; 'none': no noise verdict)");
    cmd->add_option("--budget", opt->budget_file,
                    "error budget for \"Why we differ across the envelope\" (default: "
                    "experiments/budget/budget.json when it exists; 'none': no section)");
    cmd->add_flag("!--no-plots", opt->plots, "skip the matplotlib plots");
    cmd->callback([opt] {
        const OutLock lock(opt->out_dir);
        const report::Outcome out = report::run(*opt);
        for (const auto& l : out.summary_lines) std::cout << l << "\n";
        std::cout << "wrote " << out.index_html << ", " << out.report_md << ", " << out.diff_json
                  << "\n";
        std::cout.flush();
        fail_on_unusable_results(opt->results_dir, out);
    });
}
}  // namespace bb
