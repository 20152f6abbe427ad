// The report's figures: plot_data.json (what the C++ side computes: published table points, the
// jet model through fitting/jet_model.hpp, our summary values, the trade study), then plots.py,
// then its manifest.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "io/json.hpp"
#include "reference_tables.hpp"
#include "report_internal.hpp"
#include "text.hpp"

#ifndef BB_REPORTS_DIR
#define BB_REPORTS_DIR "reports"
#endif

namespace bb::report::detail {

namespace fs = std::filesystem;

namespace {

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

std::string read_bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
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

// The published cells of Tables 3-8 with a lookup by case.
struct Published {
    std::vector<ref::Row> rows;
    explicit Published(const std::string& ref_dir) {
        for (size_t i = 2; i < ref::table_files().size(); ++i)
            if (fs::exists(fs::path(ref_dir) / ref::table_files()[i])) {
                auto r = ref::load(ref::table_files()[i], ref_dir);
                rows.insert(rows.end(), r.begin(), r.end());
            }
    }
    std::optional<double> at(const std::string& src, const std::string& q, const CaseSpec& s,
                             const std::string& row = "") const {
        for (const auto& r : rows) {
            if (r.source != src || r.quantity != q || r.row != row) continue;
            if (s.family == "mono" && std::fabs(r.diameter_mm - s.diameter_mm) > 1e-9) continue;
            if (s.family == "bi" && r.psd != s.psd) continue;
            if (std::fabs(r.slope_deg - s.slope_deg) > 1e-9) continue;
            return r.value;
        }
        return std::nullopt;
    }
};

struct Figures {
    json::Array fig3, fig5, fig7, fig13a, fig13b, fig15, fig16;
};

std::optional<double> summary_of(const Inputs& in, const std::string& n, const char* k) {
    auto it = in.cases.find(n);
    if (it == in.cases.end() || !it->second.ok()) return std::nullopt;
    return it->second.get(k);
}

// A measured point with the model beside it (mono: Eq. 18, or Eq. 9 with and without alpha_0).
void add_point(const Inputs& in, const json::Object& base, const std::string& who,
               std::optional<double> n, std::optional<double> measured, double sbd,
               json::Array& into, bool alpha) {
    if (!n || !measured) return;
    const JetCoefficients pub;
    json::Object o = base;
    o["who"] = who;
    o["N_Fr"] = *n;
    o["measured"] = *measured;
    if (std::isfinite(sbd)) {
        if (alpha) {
            o["model_published_a0"] = model_alpha_dyn(pub, *n, sbd, true);
            o["model_published_no_a0"] = model_alpha_dyn(pub, *n, sbd, false);
            if (in.fit.ours) o["model_ours"] = model_alpha_dyn(*in.fit.ours, *n, sbd, true);
        } else {
            o["model_published"] = model_hr_over_hf(pub, *n, sbd);
            if (in.fit.ours) o["model_ours"] = model_hr_over_hf(*in.fit.ours, *n, sbd);
        }
    }
    into.push_back(o);
}

// Figs. 5 and 7: R1 and R2 peaks against N_Fr, published (mono: Tables 3, 6; bi: Tables 5, 8)
// and ours.
void add_force_points(const Inputs& in, const Published& pub, const CaseSpec& s,
                      const json::Object& base, json::Array& into) {
    const bool mono = s.family == "mono";
    const auto pn = pub.at(mono ? "Table 3" : "Table 5", "N_Fr", s);
    for (const char* r : {"R1", "R2"}) {
        const auto pf = pub.at(mono ? "Table 6" : "Table 8", "F_peak", s, r);
        const auto on = summary_of(in, s.stem() + "-free", "N_Fr");
        const auto of =
            summary_of(in, s.name(), r == std::string("R1") ? "F_R1_peak" : "F_R2_peak");
        for (const auto& [who, n, f] :
             {std::tuple{"published", pn, pf}, std::tuple{"ours", on, of}})
            if (n && f) {
                json::Object o = base;
                o["who"] = who;
                o["row"] = r;
                o["N_Fr"] = *n;
                o["F"] = *f;
                into.push_back(o);
            }
    }
}

// Fig. 3: per mono pair, the baffle-minus-free energy differences and the E_d^{p-b} peak (the
// claims' metrics) against the free flow's N_Fr.
void add_fig3(const Inputs& in, const CaseSpec& s, const json::Object& base, json::Array& fig3) {
    const auto n = summary_of(in, s.stem() + "-free", "N_Fr");
    if (!n) return;
    json::Object o = base;
    o["N_Fr"] = *n;
    bool any = false;
    for (const auto& [key, metric] : {std::pair{"pp_increase", "dE_d_pp_baffle_minus_free"},
                                      std::pair{"pf_decrease", "dE_d_pf_free_minus_baffle"},
                                      std::pair{"pb_peak", "E_d_pb_peak_frac"}})
        if (auto v = case_metric(metric, s.name(), in.cases)) {
            o[key] = *v;
            any = true;
        }
    if (any) fig3.push_back(o);
}

// The bands Fig. 3's claims state (claims.csv lower/upper), drawn behind the points.
json::Array fig3_bands(const Inputs& in) {
    json::Array out;
    for (const auto& c : in.claims) {
        const std::string metric = text::field(c, "metric");
        const char* panel = metric == "energy_Ed_pp_increase"    ? "pp_increase"
                            : metric == "energy_Ed_pb_peak_frac" ? "pb_peak"
                                                                 : nullptr;
        const auto lo = text::parse_num(text::field(c, "lower"));
        const auto hi = text::parse_num(text::field(c, "upper"));
        if (!panel || !lo || !hi) continue;
        out.push_back(json::Object{
            {"panel", panel}, {"id", text::field(c, "id")}, {"lower", *lo}, {"upper", *hi}});
    }
    return out;
}

// The points of one baffle case in Figs. 5, 13, 15 and 16.
void add_case(const Inputs& in, const Published& pub, const CaseSpec& s, Figures& f) {
    const std::string b = s.name(), fr = s.stem() + "-free";
    const bool mono = s.family == "mono";
    const double sbd = mono ? kSlitWidth / (s.diameter_mm * 1e-3) : NAN;
    const std::string t_free = mono ? "Table 3" : "Table 5";
    const json::Object base{{"case", b},
                            {"family", s.family},
                            {"slope", s.slope_deg},
                            {"d", mono ? json::Value(s.diameter_mm) : json::Value(nullptr)},
                            {"psd", s.psd}};
    const auto pn = pub.at(t_free, "N_Fr", s), ph = pub.at(t_free, "h_f_max", s);
    const auto prun = pub.at(mono ? "Table 7" : "Table 8", "h_r_peak", s, "R1");
    const auto on = summary_of(in, fr, "N_Fr");
    auto& a13 = mono ? f.fig13a : f.fig15;
    if (pn && ph && prun) add_point(in, base, "published", pn, *prun / *ph, sbd, a13, false);
    add_point(in, base, "ours", on, case_metric("runup_ratio_R1", b, in.cases), sbd, a13, false);
    if (!mono || s.diameter_mm == 8 || s.diameter_mm == 16)
        add_force_points(in, pub, s, base, f.fig7);
    if (!mono) {
        auto a = case_metric("alpha_dyn_R1", b, in.cases);
        if (a && on) {
            json::Object o = base;
            o["who"] = "ours";
            o["N_Fr"] = *on;
            o["alpha"] = *a;
            f.fig15.push_back(o);
        }
        return;
    }
    add_force_points(in, pub, s, base, f.fig5);
    add_fig3(in, s, base, f.fig3);
    add_point(in, base, "ours", on, case_metric("alpha_dyn_R1", b, in.cases), sbd, f.fig13b, true);
    const auto pnp = pub.at("Table 4", "N_Fr_prime", s), phf = pub.at("Table 4", "h_f_fro", s);
    if (pnp && phf && prun)
        add_point(in, base, "published", pnp, *prun / *phf, sbd, f.fig16, false);
    add_point(in, base, "ours", summary_of(in, fr, "N_Fr_prime"),
              case_metric("runup_ratio_R1_fro", b, in.cases), sbd, f.fig16, false);
}

// Fig. 13b published points: the fit of the published tables measures alpha_dyn with an assumed
// phi_f (the paper prints none); shown only when fit.json was fitted to them.
void add_fig13b_published(const Inputs& in, json::Array& fig13b) {
    if (in.fit.source != "published") return;
    const JetCoefficients pub;
    for (const auto& p : in.fit.alpha_points) {
        const double sbd = kSlitWidth / (p.diameter_mm * 1e-3);
        json::Object o;
        o["who"] = "published";
        o["d"] = p.diameter_mm;
        o["N_Fr"] = p.froude;
        o["measured"] = p.alpha_dyn;
        o["phi_f"] = p.phi_f;
        o["model_published_a0"] = model_alpha_dyn(pub, p.froude, sbd, true);
        o["model_published_no_a0"] = model_alpha_dyn(pub, p.froude, sbd, false);
        if (in.fit.ours) o["model_ours"] = model_alpha_dyn(*in.fit.ours, p.froude, sbd, true);
        fig13b.emplace_back(std::move(o));
    }
}

// Fig. 15 model lines for 8, 12 and 16 mm.
json::Array fig15_curves() {
    const JetCoefficients pub;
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
    return curves;
}

// The quantity families of the first screen's parity plot, one panel each, in panel order.
const std::vector<std::pair<std::string, std::vector<std::string>>>& parity_panels() {
    static const std::vector<std::pair<std::string, std::vector<std::string>>> p = {
        {"flow depth and speed", {"u_f_max", "h_f_max", "h_f_fro"}},
        {"N_Fr and N'_Fr", {"N_Fr", "N_Fr_prime"}},
        {"peak forces", {"F_peak"}},
        {"run-up", {"h_r_peak"}}};
    return p;
}

// Every compared cell of Tables 3-8 (pass or fail) with its band and what colours it.
json::Value parity_data(const Inputs& in, const std::vector<Row>& rows) {
    json::Array points, panels;
    for (const auto& [panel, quantities] : parity_panels()) panels.push_back(panel);
    for (const auto& r : rows) {
        if (r.status != status::kPass && r.status != status::kFail) continue;
        if (r.group.rfind("Table ", 0) != 0 || !r.ours || !r.published) continue;
        const std::string base = r.quantity.substr(0, r.quantity.find(' '));
        std::string panel;
        for (const auto& [p, qs] : parity_panels())
            if (std::find(qs.begin(), qs.end(), base) != qs.end()) panel = p;
        const auto spec = parse_case(r.case_name);
        if (panel.empty() || !spec) continue;
        const Tolerance tol = find_tolerance(in.tolerances, r.source, base);
        points.push_back(json::Object{
            {"panel", panel},
            {"table", r.source},
            {"quantity", r.quantity},
            {"unit", r.unit},
            {"case", r.case_name},
            {"family", spec->family},
            {"slope", spec->slope_deg},
            {"d", spec->family == "mono" ? json::Value(spec->diameter_mm) : json::Value(nullptr)},
            {"psd", spec->psd},
            {"published", *r.published},
            {"ours", *r.ours},
            {"status", r.status},
            {"rel", tol.relative >= 0 ? json::Value(tol.relative) : json::Value(nullptr)},
            {"abs", tol.absolute >= 0 ? json::Value(tol.absolute) : json::Value(nullptr)},
            // One run's σ (error bar on ours) and the difference's σ_d (the 2σ_d band).
            {"sigma", r.sigma ? json::Value(*r.sigma) : json::Value(nullptr)},
            {"sigma_d", r.sigma_d ? json::Value(*r.sigma_d) : json::Value(nullptr)},
            {"noise_verdict", r.noise_verdict}});
    }
    return json::Object{{"panels", panels}, {"points", points}};
}

// Data for the figures that need the model or the published tables; plots.py draws them and
// reads the time series from the HDF5 files it is given.
json::Value plot_data(const Inputs& in, const std::vector<Row>& rows) {
    json::Object pd, files;
    for (const auto& [n, c] : in.cases)
        if (c.ok()) files[n] = fs::absolute(c.path).string();
    pd["files"] = files;
    const Published pub(in.ref_dir);
    Figures f;
    for (const auto& s : catalog())
        if (s.variant == "baffle") add_case(in, pub, s, f);
    add_fig13b_published(in, f.fig13b);
    pd["fig3"] = f.fig3;
    pd["fig3_bands"] = fig3_bands(in);
    pd["fig5"] = f.fig5;
    pd["fig7"] = f.fig7;
    pd["fig13a"] = f.fig13a;
    pd["fig13b"] = f.fig13b;
    pd["fig15"] = f.fig15;
    pd["fig15_curves"] = fig15_curves();
    pd["fig16"] = f.fig16;
    pd["have_fit"] = in.fit.ours.has_value();
    pd["fit_source"] = in.fit.source;
    pd["tradeoff"] = tradeoff_plot_data(in.trade);
    pd["parity"] = parity_data(in, rows);
    return pd;
}

// plots.py names a case's Pareto plot tradeoff-<case>, the first screen's plot parity.
constexpr const char* kTradePlotPrefix = "tradeoff-";
constexpr const char* kParityPlot = "parity";

// The manifest plots.py wrote: the paper's figures, and the Pareto plots by case.
void read_manifest(const fs::path& plots_dir, PlotSet& set) {
    const json::Value listing = json::parse_file((plots_dir / "manifest.json").string());
    for (const auto& p : listing.array()) {
        Plot pl;
        pl.id = p.get("id", std::string());
        pl.title = p.get("title", std::string());
        pl.file = p.get("file", std::string());
        pl.reason = p.get("reason", std::string());
        pl.ok = !pl.file.empty() && fs::exists(plots_dir / pl.file) &&
                read_bytes((plots_dir / pl.file).string()).rfind("\x89PNG", 0) == 0;
        if (!pl.ok && pl.reason.empty()) pl.reason = "image not written";
        if (pl.id == kParityPlot) {
            set.parity = pl;
            continue;
        }
        if (pl.id.rfind(kTradePlotPrefix, 0) == 0) {
            // Drawn in the trade-study section, not among the paper's figures.
            TradeFigure& tf = set.trade_figures[pl.id.substr(std::string(kTradePlotPrefix).size())];
            tf.ok = pl.ok;
            tf.path = (plots_dir / pl.file).string();
            tf.file = pl.file;
            tf.reason = pl.reason;
            continue;
        }
        set.plots.push_back(pl);
    }
}

}  // namespace

std::string image_bytes(const std::string& path) { return read_bytes(path); }

PlotSet make_plots(const Options& opt, const Inputs& in, const Outcome& res,
                   const fs::path& plots_dir) {
    PlotSet set;
    set.parity.id = kParityPlot;
    set.parity.reason = "not drawn";
    if (!opt.plots) {
        set.message = "plots not requested";
        return set;
    }
    fs::create_directories(plots_dir);
    for (const auto& e : fs::directory_iterator(plots_dir))
        if (e.path().extension() == ".png" || e.path().filename() == "manifest.json")
            fs::remove(e.path());
    const std::string data_path = (plots_dir / "plot_data.json").string();
    json::write_file(data_path, plot_data(in, res.rows));
    const std::string py = python_interpreter(opt), script = plots_script(opt);
    const std::string log = (plots_dir / "plots.log").string();
    const std::string probe =
        shell_quote(py) + " -c 'import matplotlib, h5py' > " + shell_quote(log) + " 2>&1";
    if (!fs::exists(script)) {
        set.message = "plots unavailable: script " + script + " not found";
    } else if (std::system(probe.c_str()) != 0) {
        set.message = "plots unavailable: " + py +
                      " cannot import matplotlib and h5py (set BB_PYTHON); tables only";
    } else {
        const std::string cmd =
            shell_quote(py) + " " + shell_quote(script) + " --data " + shell_quote(data_path) +
            " --out " + shell_quote(plots_dir.string()) + " > " + shell_quote(log) + " 2>&1";
        if (std::system(cmd.c_str()) != 0)
            set.message = "plots unavailable: plots.py failed (see " + log + ")";
    }
    if (set.message.empty() && fs::exists(plots_dir / "manifest.json")) {
        set.available = true;
        read_manifest(plots_dir, set);
    } else if (set.message.empty()) {
        set.message = "plots unavailable: plots.py wrote no manifest";
    }
    return set;
}

}  // namespace bb::report::detail
