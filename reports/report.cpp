// The report run: read the inputs, judge every row, count them by group, state the run
// conditions, then write diff.json, report.md and index.html (the renderers are in
// report_render.cpp, the figures in report_plots.cpp).
#include "report.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>

#include "budget.hpp"
#include "io/atomic_write.hpp"
#include "io/error.hpp"
#include "io/json.hpp"
#include "model.hpp"
#include "noise.hpp"
#include "psi_normalisation.hpp"
#include "reference_tables.hpp"
#include "report_internal.hpp"
#include "summary_stats.hpp"
#include "tradeoff.hpp"

namespace bb::report {

namespace fs = std::filesystem;

std::string base64(const std::string& in) {
    static const char* tbl = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((in.size() + 2) / 3 * 4);
    size_t i = 0;
    for (; i + 2 < in.size(); i += 3) {
        const unsigned n =
            (unsigned char)in[i] << 16 | (unsigned char)in[i + 1] << 8 | (unsigned char)in[i + 2];
        out += tbl[n >> 18 & 63];
        out += tbl[n >> 12 & 63];
        out += tbl[n >> 6 & 63];
        out += tbl[n & 63];
    }
    if (i + 1 == in.size()) {
        const unsigned n = (unsigned char)in[i] << 16;
        out += tbl[n >> 18 & 63];
        out += tbl[n >> 12 & 63];
        out += "==";
    } else if (i + 2 == in.size()) {
        const unsigned n = (unsigned char)in[i] << 16 | (unsigned char)in[i + 1] << 8;
        out += tbl[n >> 18 & 63];
        out += tbl[n >> 12 & 63];
        out += tbl[n >> 6 & 63];
        out += '=';
    }
    return out;
}

std::string html_escape(const std::string& s) {
    std::string o;
    for (char c : s) {
        switch (c) {
            case '&':
                o += "&amp;";
                break;
            case '<':
                o += "&lt;";
                break;
            case '>':
                o += "&gt;";
                break;
            case '"':
                o += "&quot;";
                break;
            default:
                o += c;
        }
    }
    return o;
}

std::string md_escape(const std::string& s) {
    std::string o;
    for (char c : s) {
        if (c == '|')
            o += "\\|";
        else if (c == '\n')
            o += ' ';
        else
            o += c;
    }
    return o;
}

namespace detail {

const std::vector<std::string>& groups() {
    static const std::vector<std::string> g = {"Table 3", "Table 4",   "Table 5",
                                               "Table 6", "Table 7",   "Table 8",
                                               "Claims",  kModelGroup, kRunConditionGroup};
    return g;
}

bool is_simulation_group(const std::string& group) {
    return group != kModelGroup && group != kRunConditionGroup;
}

std::string counts_line(const std::string& label, const Counts& c) {
    const std::string n = " (" + std::to_string(c.total()) + " rows)";
    if (label == kModelGroup)
        return label + " (the analytical model alone; not counted with the simulations): " +
               std::to_string(c.holds) + " hold, " + std::to_string(c.does_not_hold) +
               " do not hold, " + std::to_string(c.no_data + c.not_judged) + " not evaluated" + n;
    if (label == kRunConditionGroup)
        return label + " (what was run; not counted with the claims): " + std::to_string(c.pass) +
               " met, " + std::to_string(c.fail) + " not met, " + std::to_string(c.not_run) +
               " not run" + n;
    return label + ": " + std::to_string(c.pass) + " pass, " + std::to_string(c.fail) + " fail; " +
           std::to_string(c.not_run) + " not run, " + std::to_string(c.no_data) + " no data, " +
           std::to_string(c.not_judged) + " not judged" + n;
}

const std::vector<std::pair<std::string, std::string>>& status_legend() {
    static const std::vector<std::pair<std::string, std::string>> l = {
        {status::kPass, "our simulation within the band of a published number or stated criterion"},
        {status::kFail, "our simulation outside that band"},
        {status::kNotRun,
         "a case the row needs has no complete results file (missing, .part, complete != 1, "
         "unreadable), or the refit it needs was not made from these runs"},
        {status::kNoData, "the cases ran but a quantity the row needs is absent or NaN"},
        {status::kNotJudged,
         "the claim gives nothing to judge (no criterion, an identity, a metric not supported)"},
        {std::string(status::kHolds) + " / " + status::kDoesNotHold,
         "a property of the analytical model alone (group Model properties), never counted with "
         "the simulations"}};
    return l;
}

std::string fmt(std::optional<double> v, const char* f) {
    if (!v || !std::isfinite(*v)) return "—";
    char buf[48];
    std::snprintf(buf, sizeof buf, f, *v);
    return buf;
}

}  // namespace detail

namespace {

using detail::Inputs;
namespace fs = std::filesystem;

Inputs load_inputs(const Options& opt) {
    Inputs in;
    in.ref_dir = ref::reference_dir(opt.reference_dir);
    if (!fs::is_directory(opt.results_dir))
        throw UserError("results folder '" + opt.results_dir + "' does not exist");
    in.tolerances = read_csv_records((fs::path(in.ref_dir) / "tolerances.csv").string());
    in.claims = read_csv_records((fs::path(in.ref_dir) / "claims.csv").string());
    for (const auto& s : catalog()) in.cases[s.name()] = read_case(opt.results_dir, s.name());
    in.fit = read_fit(opt.fit_file.empty() ? (fs::path(opt.results_dir) / "fit.json").string()
                                           : opt.fit_file);
    // Trade study: this run's results first, then the committed copies.
    if (opt.noise_file.empty())
        in.noise = noise::load_default();
    else if (opt.noise_file != "none")
        in.noise = noise::from_json(json::parse_file(opt.noise_file), opt.noise_file);
    in.trade = find_tradeoffs(opt.results_dir, opt.committed_tradeoff_dir);
    if (in.noise) in.trade.noise = std::make_shared<const noise::Model>(*in.noise);
    if (in.noise && std::filesystem::exists(noise::default_bias_path()))
        in.bias = noise::bias_from_json(json::parse_file(noise::default_bias_path()));
    if (opt.budget_file != "none") {
        const std::string bp = opt.budget_file.empty() ? budget::default_path() : opt.budget_file;
        if (std::filesystem::exists(bp)) {
            in.budget = json::parse_file(bp);
            in.budget_source = opt.budget_file.empty() ? "experiments/budget/budget.json" : bp;
        } else if (!opt.budget_file.empty()) {
            throw UserError("no error budget '" + bp + "' (bafflebench budget --out writes one)");
        }
    }
    in.conditions = run_conditions(in.cases, in.trade);
    in.convergence = force_convergence(in.trade);
    return in;
}

// Rows of every group; the overall count is of the simulation groups only.
void judge_rows(const Inputs& in, Outcome& res) {
    res.rows = table_rows(in.ref_dir, in.cases, in.tolerances);
    noise::judge_noise(res.rows, in.noise ? &*in.noise : nullptr);
    auto crow =
        claim_rows(in.claims, in.cases, in.tolerances, &in.fit, in.noise ? &*in.noise : nullptr);
    res.rows.insert(res.rows.end(), crow.begin(), crow.end());
    for (const auto& r : res.rows) {
        res.per_group[r.group].add(r.status);
        if (detail::is_simulation_group(r.group)) res.overall.add(r.status);
    }
    res.stats = summary_stats(res.rows);
}

std::string join(const std::set<std::string>& s) {
    std::string o;
    for (const auto& x : s) o += (o.empty() ? "" : ", ") + x;
    return o.empty() ? "unknown" : o;
}

// The lines at the top: counts, then the run conditions from the finished files' root attributes.
void summary_lines(const Inputs& in, Outcome& res) {
    std::set<std::string> fidelity, revisions, machines;
    double wall = 0;
    int ok = 0, partial = 0, incomplete = 0, unreadable = 0;
    for (const auto& [n, c] : in.cases) {
        partial += c.state == "partial", incomplete += c.state == "incomplete";
        unreadable += c.state == "unreadable";
        if (!c.ok()) continue;
        ++ok;
        auto s = [&](const char* k) {
            auto it = c.root_strings.find(k);
            return it == c.root_strings.end() || it->second.empty() ? std::string("unknown")
                                                                    : it->second;
        };
        fidelity.insert(s("fidelity")), revisions.insert(s("git_revision"));
        machines.insert(s("machine"));
        if (auto it = c.root_numbers.find("wall_time");
            it != c.root_numbers.end() && std::isfinite(it->second))
            wall += it->second;
    }
    const int n_all = int(catalog().size());
    auto& L = res.summary_lines;
    L.push_back(detail::counts_line("Overall (our simulations against the paper)", res.overall));
    for (const auto& g : detail::groups())
        if (res.per_group.count(g)) L.push_back(detail::counts_line(g, res.per_group[g]));
    L.push_back(
        "Cases run: " + std::to_string(ok) + " of " + std::to_string(n_all) +
        (ok < n_all ? " (reduced set: the other cases read \"not run\")" : " (full set)") +
        (partial ? "; " + std::to_string(partial) + " unfinished (.part)" : "") +
        (incomplete ? "; " + std::to_string(incomplete) + " incomplete (complete != 1)" : "") +
        (unreadable ? "; " + std::to_string(unreadable) + " unreadable" : ""));
    // With each profile, its error and speed as the trade study measured them.
    std::string line = "Fidelity profile(s): " + (ok ? join(fidelity) : std::string("none"));
    std::string measured;
    for (const auto& p : ok ? fidelity : std::set<std::string>{}) {
        if (p == "unknown") continue;
        std::string m = profile_measurement(p, in.trade);
        if (p == "paper" && m.rfind("not yet measured", 0) == 0)
            m = "Table 1 as printed, the physics the others are measured against";
        measured += (measured.empty() ? "" : "; ") + p + ": " + m;
    }
    L.push_back(line + (measured.empty() ? "" : " — " + measured));
    L.push_back("Git revision(s): " + (ok ? join(revisions) : std::string("none")));
    L.push_back("Machine(s): " + (ok ? join(machines) : std::string("none")));
    char buf[96];
    std::snprintf(buf, sizeof buf, "Total wall time: %.1f s (%.2f h) over %d finished cases", wall,
                  wall / 3600.0, ok);
    L.push_back(buf);
}

json::Value opt_json(std::optional<double> v) {
    if (!v || !std::isfinite(*v)) return nullptr;
    return *v;
}

json::Value diff_json(const Inputs& in, const Outcome& res) {
    auto cj = [](const Counts& c) {
        return json::Object{{"pass", c.pass},
                            {"fail", c.fail},
                            {"not_run", c.not_run},
                            {"no_data", c.no_data},
                            {"not_judged", c.not_judged},
                            {"holds", c.holds},
                            {"does_not_hold", c.does_not_hold},
                            {"total", c.total()}};
    };
    json::Object summary;
    for (const auto& [g, c] : res.per_group) summary[g] = cj(c);
    summary["overall"] = cj(res.overall);
    json::Array rows;
    for (const auto& r : res.rows)
        rows.push_back(json::Object{
            {"source", r.source},
            {"key", r.key},
            {"group", r.group},
            {"published", opt_json(r.published)},
            {"ours", opt_json(r.ours)},
            {"difference", opt_json(r.difference)},
            {"tolerance", opt_json(r.tolerance_value)},
            {"tolerance_reason", r.tolerance_reason},
            {"status", r.status},
            {"note", r.note},
            {"case", r.case_name},
            {"sigma", opt_json(r.sigma)},
            {"sigma_d", opt_json(r.sigma_d)},
            {"z", opt_json(r.z)},
            {"noise_verdict",
             r.noise_verdict.empty() ? json::Value(nullptr) : json::Value(r.noise_verdict)}});
    return json::Object{{"summary", summary},
                        {"summary_stats", summary_stats_json(res.stats)},
                        {"conditions", conditions_json(in.conditions)},
                        {"force_convergence", convergence_json(in.convergence)},
                        {"why_we_differ", why_differ_json(in.why)},
                        {"psi_normalisation", psi_json(psi_by_size(in.cases))},
                        {"rows", rows},
                        {"tradeoff", tradeoff_json(in.trade)}};
}

}  // namespace

Outcome run(const Options& opt) {
    Outcome res;
    Inputs in = load_inputs(opt);
    judge_rows(in, res);
    const auto& fid = in.conditions.fidelity.by_value;
    // Without a finished calibration case, "ours" is the trade study's rung of the profile the
    // other cases ran, else of quick (the profile of `make quick`).
    in.why = why_we_differ(in.cases, res.rows, in.tolerances, in.trade,
                           fid.size() == 1 ? fid.begin()->first : "quick");
    summary_lines(in, res);
    fs::create_directories(opt.out_dir);
    const fs::path out(opt.out_dir), plots_dir = out / "plots";
    const detail::PlotSet plots = detail::make_plots(opt, in, res, plots_dir);
    res.plots_available = plots.available;
    res.diff_json = (out / "diff.json").string();
    json::write_file(res.diff_json, diff_json(in, res));
    res.report_md = (out / "report.md").string();
    io::write_file_atomically(res.report_md, detail::render_markdown(opt, in, res, plots),
                              "the report");
    res.index_html = (out / "index.html").string();
    io::write_file_atomically(res.index_html, detail::render_html(opt, in, res, plots, plots_dir),
                              "the report");
    return res;
}

}  // namespace bb::report
