// The report run: gather rows, run conditions, fit section and plots; write HTML, MD and JSON.
#include "report.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "io/error.hpp"
#include "io/json.hpp"
#include "model.hpp"
#include "reference_tables.hpp"
#include "tradeoff.hpp"

#ifndef BB_REPORTS_DIR
#define BB_REPORTS_DIR "reports"
#endif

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

namespace {

const std::vector<std::string> kGroups = {"Table 3", "Table 4", "Table 5", "Table 6",
                                          "Table 7", "Table 8", "Claims"};

std::string num(std::optional<double> v, const char* f = "%.4g") {
    if (!v || !std::isfinite(*v)) return "—";
    char buf[48];
    std::snprintf(buf, sizeof buf, f, *v);
    return buf;
}

std::string esc(const std::string& s) { return html_escape(s); }
std::string md_cell(const std::string& s) { return md_escape(s); }

}  // namespace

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

namespace {

std::string anchor(const std::string& s) {
    std::string o;
    for (char c : s) o += std::isalnum(static_cast<unsigned char>(c)) ? char(std::tolower(c)) : '-';
    return o;
}

std::string read_bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::string shell_quote(const std::string& s) {
    std::string o = "'";
    for (char c : s) {
        if (c == '\'')
            o += "'\\''";
        else
            o += c;
    }
    return o + "'";
}

std::string join(const std::set<std::string>& s) {
    std::string o;
    for (const auto& x : s) o += (o.empty() ? "" : ", ") + x;
    return o.empty() ? "unknown" : o;
}

std::string counts_line(const std::string& label, const Counts& c) {
    return label + ": " + std::to_string(c.pass) + " of " + std::to_string(c.total()) +
           " within tolerance (" + std::to_string(c.fail) + " fail, " + std::to_string(c.not_run) +
           " not run)";
}

json::Value opt_json(std::optional<double> v) {
    if (!v || !std::isfinite(*v)) return nullptr;
    return *v;
}

std::string python_interpreter(const Options& o) {
    if (!o.python.empty()) return o.python;
    if (const char* e = std::getenv("BB_PYTHON"); e && *e) return e;
    if (fs::exists("/usr/bin/python3")) return "/usr/bin/python3";
    return "python3";
}

std::string plots_script(const Options& o) {
    if (!o.plots_script.empty()) return o.plots_script;
    if (const char* e = std::getenv("BB_PLOTS_SCRIPT"); e && *e) return e;
    return std::string(BB_REPORTS_DIR) + "/plots.py";
}

// Data for the figures that need the model or the published tables; plots.py draws them and
// reads the time series from the HDF5 files it is given.
json::Value plot_data(const std::string& ref_dir, const std::map<std::string, CaseData>& cases,
                      const FitSummary& fit, const TradeSet& trade) {
    json::Object pd;
    json::Object files;
    for (const auto& [n, c] : cases)
        if (c.ok()) files[n] = fs::absolute(c.path).string();
    pd["files"] = files;

    std::vector<ref::Row> refs;
    for (size_t i = 2; i < ref::table_files().size(); ++i)
        if (fs::exists(fs::path(ref_dir) / ref::table_files()[i])) {
            auto r = ref::load(ref::table_files()[i], ref_dir);
            refs.insert(refs.end(), r.begin(), r.end());
        }
    auto refv = [&](const std::string& src, const std::string& q, const CaseSpec& s,
                    const std::string& row) -> std::optional<double> {
        for (const auto& r : refs) {
            if (r.source != src || r.quantity != q || r.row != row) continue;
            if (s.family == "mono" && std::fabs(r.diameter_mm - s.diameter_mm) > 1e-9) continue;
            if (s.family == "bi" && r.psd != s.psd) continue;
            if (std::fabs(r.slope_deg - s.slope_deg) > 1e-9) continue;
            return r.value;
        }
        return std::nullopt;
    };
    auto get = [&](const std::string& n, const char* k) -> std::optional<double> {
        auto it = cases.find(n);
        if (it == cases.end() || !it->second.ok()) return std::nullopt;
        return it->second.get(k);
    };
    const JetCoefficients pub;
    json::Array fig5, fig13a, fig13b, fig15, fig16;
    for (const auto& s : catalog()) {
        if (s.variant != "baffle") continue;
        const std::string b = s.name(), f = s.stem() + "-free";
        const bool mono = s.family == "mono";
        const double sbd = mono ? kSlitWidth / (s.diameter_mm * 1e-3) : NAN;
        const std::string t_free = mono ? "Table 3" : "Table 5";
        // Published points.
        auto pn = refv(t_free, "N_Fr", s, ""), ph = refv(t_free, "h_f_max", s, "");
        auto prun = refv(mono ? "Table 7" : "Table 8", "h_r_peak", s, "R1");
        json::Object base{{"case", b},
                          {"family", s.family},
                          {"slope", s.slope_deg},
                          {"d", mono ? json::Value(s.diameter_mm) : json::Value(nullptr)},
                          {"psd", s.psd}};
        if (mono) {
            for (const char* r : {"R1", "R2"}) {
                auto pf = refv("Table 6", "F_peak", s, r);
                if (pn && pf) {
                    json::Object o = base;
                    o["who"] = "published";
                    o["row"] = r;
                    o["N_Fr"] = *pn;
                    o["F"] = *pf;
                    fig5.push_back(o);
                }
                auto on = get(f, "N_Fr");
                auto of = get(b, r == std::string("R1") ? "F_R1_peak" : "F_R2_peak");
                if (on && of) {
                    json::Object o = base;
                    o["who"] = "ours";
                    o["row"] = r;
                    o["N_Fr"] = *on;
                    o["F"] = *of;
                    fig5.push_back(o);
                }
            }
        }
        auto point = [&](const std::string& who, std::optional<double> n,
                         std::optional<double> measured, json::Array& into, bool alpha) {
            if (!n || !measured) return;
            json::Object o = base;
            o["who"] = who;
            o["N_Fr"] = *n;
            o["measured"] = *measured;
            if (mono) {
                if (alpha) {
                    o["model_published_a0"] = model_alpha_dyn(pub, *n, sbd, true);
                    o["model_published_no_a0"] = model_alpha_dyn(pub, *n, sbd, false);
                    if (fit.ours) o["model_ours"] = model_alpha_dyn(*fit.ours, *n, sbd, true);
                } else {
                    o["model_published"] = model_hr_over_hf(pub, *n, sbd);
                    if (fit.ours) o["model_ours"] = model_hr_over_hf(*fit.ours, *n, sbd);
                }
            }
            into.push_back(o);
        };
        auto& a13 = mono ? fig13a : fig15;
        if (pn && ph && prun) point("published", pn, *prun / *ph, a13, false);
        point("ours", get(f, "N_Fr"), case_metric("runup_ratio_R1", b, cases), a13, false);
        if (mono) {
            point("ours", get(f, "N_Fr"), case_metric("alpha_dyn_R1", b, cases), fig13b, true);
            auto pnp = refv("Table 4", "N_Fr_prime", s, ""),
                 phf = refv("Table 4", "h_f_fro", s, "");
            if (pnp && phf && prun) point("published", pnp, *prun / *phf, fig16, false);
            point("ours", get(f, "N_Fr_prime"), case_metric("runup_ratio_R1_fro", b, cases), fig16,
                  false);
        } else {
            auto a = case_metric("alpha_dyn_R1", b, cases);
            auto n = get(f, "N_Fr");
            if (a && n) {
                json::Object o = base;
                o["who"] = "ours";
                o["N_Fr"] = *n;
                o["alpha"] = *a;
                fig15.push_back(o);
            }
        }
    }
    // Fig. 13b published points: the fit of the published tables measures alpha_dyn with an
    // assumed phi_f (the paper prints none); shown only when fit.json was fitted to them.
    if (fit.source == "published") {
        for (const auto& p : fit.alpha_points) {
            const double sbd = kSlitWidth / (p.diameter_mm * 1e-3);
            json::Object o{{"who", "published"},
                           {"d", p.diameter_mm},
                           {"N_Fr", p.froude},
                           {"measured", p.alpha_dyn},
                           {"phi_f", p.phi_f},
                           {"model_published_a0", model_alpha_dyn(pub, p.froude, sbd, true)},
                           {"model_published_no_a0", model_alpha_dyn(pub, p.froude, sbd, false)}};
            if (fit.ours) o["model_ours"] = model_alpha_dyn(*fit.ours, p.froude, sbd, true);
            fig13b.push_back(o);
        }
    }
    // Fig. 15 model lines for 8, 12 and 16 mm.
    json::Array curves;
    for (double d : {8.0, 12.0, 16.0}) {
        json::Array pts;
        for (double n = 3.5; n <= 8.01; n += 0.1) {
            const double sbd = kSlitWidth / (d * 1e-3);
            pts.push_back(
                json::Array{n, model_hr_over_hf(pub, n, sbd), model_alpha_dyn(pub, n, sbd, true)});
        }
        curves.push_back(json::Object{{"d", d}, {"points", pts}});
    }
    pd["fig5"] = fig5;
    pd["fig13a"] = fig13a;
    pd["fig13b"] = fig13b;
    pd["fig15"] = fig15;
    pd["fig15_curves"] = curves;
    pd["fig16"] = fig16;
    pd["have_fit"] = fit.ours.has_value();
    pd["fit_source"] = fit.source;
    pd["tradeoff"] = tradeoff_plot_data(trade);
    return pd;
}

struct Plot {
    std::string id, title, file, reason;
    bool ok = false;
};

// plots.py names a case's Pareto plot tradeoff-<case>.
constexpr const char* kTradePlotPrefix = "tradeoff-";

}  // namespace

Outcome run(const Options& opt) {
    Outcome res;
    const std::string ref_dir = ref::reference_dir(opt.reference_dir);
    if (!fs::is_directory(opt.results_dir))
        throw UserError("results folder '" + opt.results_dir + "' does not exist");
    const auto tolerances = read_csv_records((fs::path(ref_dir) / "tolerances.csv").string());
    const auto claims = read_csv_records((fs::path(ref_dir) / "claims.csv").string());

    std::map<std::string, CaseData> cases;
    for (const auto& s : catalog()) cases[s.name()] = read_case(opt.results_dir, s.name());

    // Fit.
    const std::string fit_path =
        opt.fit_file.empty() ? (fs::path(opt.results_dir) / "fit.json").string() : opt.fit_file;
    const FitSummary fit = read_fit(fit_path);

    // Trade study: this run's results first, then the committed copies.
    const TradeSet trade = find_tradeoffs(opt.results_dir, opt.committed_tradeoff_dir);

    res.rows = table_rows(ref_dir, cases, tolerances);
    auto crow = claim_rows(claims, cases, tolerances, &fit);
    res.rows.insert(res.rows.end(), crow.begin(), crow.end());
    for (const auto& r : res.rows) {
        res.per_group[r.group].add(r.status);
        res.overall.add(r.status);
    }

    // Run conditions from the root attributes of the finished files.
    std::set<std::string> fidelity, revisions, machines;
    double wall = 0;
    int ok = 0, partial = 0, incomplete = 0, unreadable = 0;
    for (const auto& [n, c] : cases) {
        if (c.state == "partial") ++partial;
        if (c.state == "incomplete") ++incomplete;
        if (c.state == "unreadable") ++unreadable;
        if (!c.ok()) continue;
        ++ok;
        auto s = [&](const char* k) {
            auto it = c.root_strings.find(k);
            return it == c.root_strings.end() || it->second.empty() ? std::string("unknown")
                                                                    : it->second;
        };
        fidelity.insert(s("fidelity"));
        revisions.insert(s("git_revision"));
        machines.insert(s("machine"));
        if (auto it = c.root_numbers.find("wall_time");
            it != c.root_numbers.end() && std::isfinite(it->second))
            wall += it->second;
    }
    const int n_all = int(catalog().size());
    auto& L = res.summary_lines;
    L.push_back(counts_line("Overall", res.overall));
    for (const auto& g : kGroups)
        if (res.per_group.count(g)) L.push_back(counts_line(g, res.per_group[g]));
    L.push_back(
        "Cases run: " + std::to_string(ok) + " of " + std::to_string(n_all) +
        (ok < n_all ? " (reduced set: the other cases read \"not run\")" : " (full set)") +
        (partial ? "; " + std::to_string(partial) + " unfinished (.part)" : "") +
        (incomplete ? "; " + std::to_string(incomplete) + " incomplete (complete != 1)" : "") +
        (unreadable ? "; " + std::to_string(unreadable) + " unreadable" : ""));
    {
        // With each profile, its error and speed as the trade study measured them.
        std::string line = "Fidelity profile(s): " + (ok ? join(fidelity) : std::string("none"));
        std::string measured;
        for (const auto& p : ok ? fidelity : std::set<std::string>{}) {
            if (p == "unknown") continue;
            std::string m = profile_measurement(p, trade);
            if (p == "paper" && m.rfind("not yet measured", 0) == 0)
                m = "Table 1 as printed, the physics the others are measured against";
            measured += (measured.empty() ? "" : "; ") + p + ": " + m;
        }
        if (!measured.empty()) line += " — " + measured;
        L.push_back(line);
    }
    L.push_back("Git revision(s): " + (ok ? join(revisions) : std::string("none")));
    L.push_back("Machine(s): " + (ok ? join(machines) : std::string("none")));
    {
        char buf[96];
        std::snprintf(buf, sizeof buf, "Total wall time: %.1f s (%.2f h) over %d finished cases",
                      wall, wall / 3600.0, ok);
        L.push_back(buf);
    }

    fs::create_directories(opt.out_dir);
    const fs::path out(opt.out_dir);
    const fs::path plots_dir = out / "plots";

    // Plots.
    std::vector<Plot> plots;
    std::map<std::string, TradeFigure> trade_figures;  // by case
    std::string plots_message;
    if (opt.plots) {
        fs::create_directories(plots_dir);
        for (const auto& e : fs::directory_iterator(plots_dir))
            if (e.path().extension() == ".png" || e.path().filename() == "manifest.json")
                fs::remove(e.path());
        const std::string data_path = (plots_dir / "plot_data.json").string();
        json::write_file(data_path, plot_data(ref_dir, cases, fit, trade));
        const std::string py = python_interpreter(opt), script = plots_script(opt);
        const std::string log = (plots_dir / "plots.log").string();
        const std::string probe =
            shell_quote(py) + " -c 'import matplotlib, h5py' > " + shell_quote(log) + " 2>&1";
        if (!fs::exists(script)) {
            plots_message = "plots unavailable: script " + script + " not found";
        } else if (std::system(probe.c_str()) != 0) {
            plots_message = "plots unavailable: " + py +
                            " cannot import matplotlib and h5py (set BB_PYTHON); tables only";
        } else {
            const std::string cmd =
                shell_quote(py) + " " + shell_quote(script) + " --data " + shell_quote(data_path) +
                " --out " + shell_quote(plots_dir.string()) + " > " + shell_quote(log) + " 2>&1";
            if (std::system(cmd.c_str()) != 0)
                plots_message = "plots unavailable: plots.py failed (see " + log + ")";
        }
        const fs::path manifest = plots_dir / "manifest.json";
        if (plots_message.empty() && fs::exists(manifest)) {
            res.plots_available = true;
            const json::Value listing = json::parse_file(manifest.string());
            for (const auto& p : listing.array()) {
                Plot pl;
                pl.id = p.get("id", std::string());
                pl.title = p.get("title", std::string());
                pl.file = p.get("file", std::string());
                pl.reason = p.get("reason", std::string());
                pl.ok = !pl.file.empty() && fs::exists(plots_dir / pl.file) &&
                        read_bytes((plots_dir / pl.file).string()).rfind("\x89PNG", 0) == 0;
                if (!pl.ok && pl.reason.empty()) pl.reason = "image not written";
                if (pl.id.rfind(kTradePlotPrefix, 0) == 0) {
                    // Drawn in the trade-study section, not among the paper's figures.
                    TradeFigure& tf =
                        trade_figures[pl.id.substr(std::string(kTradePlotPrefix).size())];
                    tf.ok = pl.ok;
                    tf.path = (plots_dir / pl.file).string();
                    tf.file = pl.file;
                    tf.reason = pl.reason;
                    continue;
                }
                plots.push_back(pl);
            }
        } else if (plots_message.empty()) {
            plots_message = "plots unavailable: plots.py wrote no manifest";
        }
    } else {
        plots_message = "plots not requested";
    }

    // ---- diff.json ----
    json::Object summary;
    auto cj = [](const Counts& c) {
        return json::Object{
            {"pass", c.pass}, {"fail", c.fail}, {"not_run", c.not_run}, {"total", c.total()}};
    };
    for (const auto& [g, c] : res.per_group) summary[g] = cj(c);
    summary["overall"] = cj(res.overall);
    json::Array rows;
    for (const auto& r : res.rows) {
        rows.push_back(json::Object{{"source", r.source},
                                    {"key", r.key},
                                    {"published", opt_json(r.published)},
                                    {"ours", opt_json(r.ours)},
                                    {"difference", opt_json(r.difference)},
                                    {"tolerance", opt_json(r.tolerance_value)},
                                    {"status", r.status},
                                    {"case", r.case_name}});
    }
    res.diff_json = (out / "diff.json").string();
    json::write_file(
        res.diff_json,
        json::Object{{"summary", summary}, {"rows", rows}, {"tradeoff", tradeoff_json(trade)}});

    // ---- report.md ----
    std::ostringstream md;
    md << "# bafflebench — comparison with Zhang & Huang\n\n";
    md << "Generated from files only (results: `" << opt.results_dir << "`, reference tables: `"
       << ref_dir
       << "`). A row is `pass` when within the tolerance of tolerances.csv / claims.csv, "
       << "`not run` when its case is missing, unfinished (.part) or incomplete.\n\n## Summary\n\n";
    for (const auto& l : L) md << "- " << l << "\n";
    md << "\n## Speed against accuracy\n\n"
       << tradeoff_markdown(trade, trade_figures, plots_message);
    md << "\n## Fit (Eqs. 19–21)\n\n";
    if (!fit.present) {
        md << fit.note << "\n";
    } else {
        md << "Source: " << (fit.source.empty() ? "—" : fit.source) << "\n\n";
        md << "| equation | coefficient | published | ours | std. error |\n|---|---|---|---|---|\n";
        for (const auto& c : fit.coefficients)
            md << "| " << c.equation << " | " << md_cell(c.name) << " | " << num(c.published)
               << " | " << num(c.ours) << " | " << num(c.std_error) << " |\n";
        for (const auto& [e, r] : fit.rms) md << "\nRMS residual, " << e << ": " << num(r) << "\n";
        if (!fit.assumptions.empty()) {
            md << "\nAssumptions:\n\n";
            for (const auto& [k, a] : fit.assumptions)
                md << "- " << k << ": " << md_cell(a) << "\n";
        }
    }
    md << "\n## Plots\n\n";
    if (!plots_message.empty()) md << plots_message << "\n";
    for (const auto& p : plots) {
        if (p.ok)
            md << "![" << p.title << "](plots/" << p.file << ")\n\n";
        else
            md << "- " << p.title << ": omitted — " << p.reason << "\n";
    }
    for (const auto& g : kGroups) {
        if (!res.per_group.count(g)) continue;
        md << "\n## " << g << "\n\n" << counts_line(g, res.per_group[g]) << "\n\n";
        md << "| key | case | published | ours | difference | tolerance | status | note |\n"
           << "|---|---|---|---|---|---|---|---|\n";
        for (const auto& r : res.rows) {
            if (r.group != g) continue;
            md << "| " << md_cell(r.key) << " | " << md_cell(r.case_name) << " | "
               << num(r.published) << " | " << num(r.ours) << " | " << num(r.difference) << " | "
               << md_cell(r.tolerance) << " | " << r.status << " | " << md_cell(r.note) << " |\n";
        }
    }
    md << "\n## Supported claim metrics\n\n";
    for (const auto& [m, d] : supported_metrics()) md << "- `" << m << "`: " << md_cell(d) << "\n";
    res.report_md = (out / "report.md").string();
    std::ofstream(res.report_md) << md.str();

    // ---- index.html ----
    std::ostringstream h;
    h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
      << "<title>bafflebench comparison report</title><style>"
      << "body{font-family:sans-serif;margin:2em;max-width:1200px}"
      << "table{border-collapse:collapse;margin:1em 0;font-size:90%}"
      << "td,th{border:1px solid #bbb;padding:2px 6px;text-align:left}"
      << ".profile{background:#fff3c4}.profile td:first-child{border-left:4px solid #c98f00;"
      << "font-weight:bold}.reference td:first-child{font-weight:bold}"
      << ".pass{background:#d8f5d0}.fail{background:#f8d0d0}.notrun{background:#eee;color:#666}"
      << ".trade{font-size:80%}.trade td{white-space:nowrap}.trade td.label{white-space:normal}"
      << ".trade .worst{font-weight:bold}.refvalues{font-style:italic;color:#444}"
      << ".badge{font-size:75%;font-weight:normal;background:#c98f00;color:#fff;"
      << "border-radius:3px;padding:0 3px;margin-left:4px}.badge.ref{background:#555}"
      << ".small{font-size:85%;color:#555}"
      << "img{max-width:100%;border:1px solid #ddd}figure{margin:1em 0}"
      << "</style></head><body>\n<h1>bafflebench — comparison with Zhang &amp; Huang</h1>\n";
    h << "<p>Generated from files only (results: <code>" << esc(opt.results_dir)
      << "</code>, reference tables: <code>" << esc(ref_dir)
      << "</code>). <em>pass</em>: within the tolerance of tolerances.csv / claims.csv; "
      << "<em>not run</em>: case missing, unfinished (.part) or incomplete.</p>\n";
    h << "<h2>Summary</h2>\n<ul id=\"summary\">\n";
    for (const auto& l : L) h << "<li>" << esc(l) << "</li>\n";
    h << "</ul>\n<table><tr><th>group</th><th>pass</th><th>fail</th><th>not run</th><th>total</th>"
      << "</tr>\n";
    for (const auto& g : kGroups) {
        if (!res.per_group.count(g)) continue;
        const auto& c = res.per_group[g];
        h << "<tr><td><a href=\"#" << anchor(g) << "\">" << esc(g) << "</a></td><td>" << c.pass
          << "</td><td>" << c.fail << "</td><td>" << c.not_run << "</td><td>" << c.total()
          << "</td></tr>\n";
    }
    h << "<tr><th>overall</th><th>" << res.overall.pass << "</th><th>" << res.overall.fail
      << "</th><th>" << res.overall.not_run << "</th><th>" << res.overall.total()
      << "</th></tr></table>\n";
    h << "<h2 id=\"speed-against-accuracy\">Speed against accuracy</h2>\n"
      << tradeoff_html(trade, trade_figures, plots_message);
    h << "<h2>Fit (Eqs. 19–21)</h2>\n";
    if (!fit.present) {
        h << "<p>" << esc(fit.note) << "</p>\n";
    } else {
        h << "<p>Source: " << esc(fit.source.empty() ? "—" : fit.source) << "</p>\n"
          << "<table><tr><th>equation</th><th>coefficient</th><th>published</th><th>ours</th>"
          << "<th>std. error</th></tr>\n";
        for (const auto& c : fit.coefficients)
            h << "<tr><td>" << esc(c.equation) << "</td><td>" << esc(c.name) << "</td><td>"
              << num(c.published) << "</td><td>" << num(c.ours) << "</td><td>" << num(c.std_error)
              << "</td></tr>\n";
        h << "</table>\n";
        for (const auto& [e, r] : fit.rms)
            h << "<p>RMS residual, " << esc(e) << ": " << num(r) << "</p>\n";
        if (!fit.assumptions.empty()) {
            h << "<p>Assumptions:</p><ul>";
            for (const auto& [k, a] : fit.assumptions)
                h << "<li>" << esc(k) << ": " << esc(a) << "</li>";
            h << "</ul>\n";
        }
    }
    h << "<h2>Plots</h2>\n";
    if (!plots_message.empty()) h << "<p>" << esc(plots_message) << "</p>\n";
    for (const auto& p : plots) {
        if (p.ok)
            h << "<figure><img alt=\"" << esc(p.title) << "\" src=\"data:image/png;base64,"
              << base64(read_bytes((plots_dir / p.file).string())) << "\"><figcaption>"
              << esc(p.title) << "</figcaption></figure>\n";
        else
            h << "<p>" << esc(p.title) << ": omitted — " << esc(p.reason) << "</p>\n";
    }
    for (const auto& g : kGroups) {
        if (!res.per_group.count(g)) continue;
        h << "<h2 id=\"" << anchor(g) << "\">" << esc(g) << "</h2>\n<p>"
          << esc(counts_line(g, res.per_group[g])) << "</p>\n"
          << "<table><tr><th>key</th><th>case</th><th>published</th><th>ours</th>"
          << "<th>difference</th><th>tolerance</th><th>status</th><th>note</th></tr>\n";
        for (const auto& r : res.rows) {
            if (r.group != g) continue;
            const std::string cls = r.status == "pass"   ? "pass"
                                    : r.status == "fail" ? "fail"
                                                         : "notrun";
            h << "<tr class=\"" << cls << "\"><td>" << esc(r.key) << "</td><td>" << esc(r.case_name)
              << "</td><td>" << num(r.published) << "</td><td>" << num(r.ours) << "</td><td>"
              << num(r.difference) << "</td><td>" << esc(r.tolerance) << "</td><td>" << r.status
              << "</td><td>" << esc(r.note) << "</td></tr>\n";
        }
        h << "</table>\n";
    }
    h << "<h2>Supported claim metrics</h2>\n<ul>";
    for (const auto& [m, d] : supported_metrics())
        h << "<li><code>" << esc(m) << "</code>: " << esc(d) << "</li>";
    h << "</ul>\n</body></html>\n";
    res.index_html = (out / "index.html").string();
    std::ofstream(res.index_html) << h.str();
    return res;
}

}  // namespace bb::report
