#include "results_fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <set>

#include "fit_file.hpp"
#include "io/error.hpp"
#include "registry.hpp"
#include "strformat.hpp"

namespace bb::fit {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool ends_with(const std::string& s, const std::string& tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

bool positive(double v) { return std::isfinite(v) && v > 0.0; }

// Eq. 18 where it can be evaluated, NaN otherwise (a negative radicand, psi_u <= 0, ...).
double runup_or_nan(double froude, double psi_e, double psi_m, const jet::Constants& k) {
    if (!positive(froude) || !std::isfinite(psi_e) || !positive(psi_m)) return kNaN;
    try {
        return jet::runup_ratio(froude, psi_e, jet::psi_u(psi_e, psi_m), k);
    } catch (const UserError&) {
        return kNaN;
    }
}

FitOutcome run_fit(size_t n, int needed, const std::function<FitResult()>& fit) {
    FitOutcome o;
    o.needed = needed;
    if (static_cast<int>(n) < needed) {
        o.status = "insufficient data";
        o.reason = "not enough points (n = " + std::to_string(n) + "; needs ≥ " +
                   std::to_string(needed) + ")";
        return o;
    }
    try {
        o.result = fit();
        o.status = "fitted";
    } catch (const UserError& e) {
        // Enough points but they do not determine the coefficients (same diameter everywhere,
        // ...): reported like too few points, the other fits still run.
        o.status = "degenerate data";
        o.reason = e.what();
    }
    return o;
}

ResultCase case_of(const std::shared_ptr<const results::File>& f) {
    const exp::Case& c = f->spec();
    ResultCase r;
    r.file = f->path();
    r.name = c.name;
    r.family = c.family;
    r.psd = c.psd;
    r.variant = c.variant;
    r.diameter_mm = c.family == "mono" ? c.diameter_mm : kNaN;
    r.slope_deg = c.slope_deg;
    r.u_f_max = f->metric("u_f_max");
    r.h_f_max = f->metric("h_f_max");
    r.phi_f_max = f->metric("phi_f_max");
    r.phi_f_at_max = f->metric("phi_f_at_max");
    r.froude = f->metric("N_Fr");
    r.force_r1 = f->metric("F_R1_peak");
    r.force_r2 = f->metric("F_R2_peak");
    r.runup_r1 = f->metric("runup_R1_max");
    r.psi_e = r.psi_m = kNaN;  // pair metrics: set once the twin is known
    r.data = f;
    return r;
}

}  // namespace

ResultsScan load_results(const std::string& dir) {
    namespace fs = std::filesystem;
    if (!fs::is_directory(dir))
        throw UserError("results folder '" + dir +
                        "' does not exist (run `bafflebench run` first)");
    std::vector<std::string> files;
    ResultsScan scan;
    for (const auto& e : fs::directory_iterator(dir)) {
        if (!e.is_regular_file()) continue;
        const std::string p = e.path().string();
        if (ends_with(p, ".h5.part")) {
            scan.skipped.push_back(p + ": partial (.part) file, run not finished");
            continue;
        }
        if (ends_with(p, ".h5")) files.push_back(p);
    }
    std::sort(files.begin(), files.end());
    // The reader refuses a file whose case is not its file name's, so each case counts once.
    for (const auto& p : files) {
        const results::Opened r = results::open(p);
        if (!r.ok()) {
            scan.skipped.push_back(p + ": " + results::state_name(r.state) + ": " + r.detail);
            continue;
        }
        scan.cases.push_back(case_of(r.file));
    }
    if (scan.cases.empty()) {
        std::string msg =
            "no usable results file (a complete, current-format <case>.h5) in '" + dir + "'";
        if (!scan.skipped.empty())
            msg += "; skipped " + std::to_string(scan.skipped.size()) + ", e.g. " +
                   scan.skipped.front();
        throw UserError(msg);
    }
    return scan;
}

namespace {

// The registry's value of a metric for a case of the scan (its pair metrics from the scan's
// twin), NaN when it cannot be computed.
double reg(const ResultsScan& scan, const std::string& metric, const std::string& case_name) {
    const metrics::CaseLookup lookup = [&](const std::string& n) -> const metrics::CaseView* {
        for (const auto& c : scan.cases)
            if (c.name == n) return c.data.get();
        return nullptr;
    };
    return metrics::value(metric, case_name, lookup).value_or(kNaN);
}

// Everything a baffle case contributes, from the registry; the points it gives are added to `r`.
ResultsCaseDerived derive(ResultsFit& r, size_t i, const std::map<std::string, int>& by_name) {
    ResultCase& c = r.scan.cases[i];
    const auto& k = r.options.constants;
    const auto& pub = r.options.published;
    ResultsCaseDerived d;
    d.baffle = static_cast<int>(i);
    const exp::Case& spec = c.data->spec();
    if (const auto it = by_name.find(spec.twin()); it != by_name.end()) d.twin = it->second;
    d.delta_mm = spec.mean_diameter() * 1e3;
    d.sb_over_delta = jet::slit_ratio(k.slit_m, d.delta_mm);
    d.froude = reg(r.scan, "N_Fr", c.name);
    d.froude_from = d.twin >= 0 && positive(d.froude) ? "free twin" : "";
    d.h_f = reg(r.scan, "h_f_max", c.name);
    d.h_f_from = d.twin >= 0 ? "free twin" : "";
    d.runup_meas = reg(r.scan, "runup_ratio_R1", c.name);
    c.psi_e = reg(r.scan, "psi_e", c.name);
    c.psi_m = reg(r.scan, "psi_m", c.name);
    if (d.twin < 0)
        r.notes.push_back(c.name + ": no free twin (" + spec.twin() +
                          "): no psi_e, psi_m or alpha_0 point (each is relative to the free "
                          "flow)");
    d.psi_m_eq20 = positive(d.froude) ? jet::psi_m(d.froude, d.sb_over_delta, pub) : kNaN;
    d.runup_eq18_published =
        runup_or_nan(d.froude, jet::psi_e(d.sb_over_delta, pub), d.psi_m_eq20, k);
    d.runup_eq18_measured = runup_or_nan(d.froude, c.psi_e, c.psi_m, k);
    if (std::isfinite(c.psi_e)) {
        d.psi_e_point = true;
        r.psi_e_points.push_back({d.sb_over_delta, c.psi_e});
        r.psi_e_labels.push_back(c.name);
    } else if (d.twin >= 0) {
        r.notes.push_back(c.name + ": psi_e not computable (slit flux or twin's flow missing)");
    }
    if (std::isfinite(c.psi_m) && positive(d.froude)) {
        d.psi_m_point = true;
        r.psi_m_points.push_back({d.froude, d.sb_over_delta, c.psi_m});
        r.psi_m_labels.push_back(c.name);
    } else if (d.twin >= 0) {
        r.notes.push_back(c.name + ": psi_m or N_Fr not computable; no psi_m point");
    }
    d.u_f = d.phi_f = d.alpha_meas = d.alpha_no_alpha0 = d.alpha0_err = kNaN;
    d.alpha_model_published = d.alpha_model_refit = kNaN;
    if (c.family != "mono" || d.twin < 0) return d;
    d.u_f = reg(r.scan, "u_f_max", c.name);
    d.phi_f = reg(r.scan, "phi_f_max", c.name);
    d.phi_f_from = positive(d.phi_f) ? "phi_f_max" : "";
    d.alpha_meas = reg(r.scan, "alpha_dyn_R1", c.name);
    if (!std::isfinite(d.alpha_meas) || !positive(d.froude)) {
        r.notes.push_back(c.name +
                          ": alpha_dyn_R1 or the twin's N_Fr not computable; no "
                          "alpha_0 point");
        return d;
    }
    const double runup = std::isfinite(d.runup_eq18_published) ? d.runup_eq18_published
                                                               : 0.0;  // gamma_r = 0 drops it
    d.alpha_no_alpha0 = jet::alpha_dyn(d.froude, d.psi_m_eq20, runup, 0.0, k);
    d.alpha0_err = d.alpha_meas - d.alpha_no_alpha0;
    d.alpha_model_published = d.alpha_no_alpha0 + jet::alpha0(d.froude, pub);
    d.alpha0_point = true;
    r.alpha0_points.push_back({d.froude, d.alpha0_err});
    r.alpha0_labels.push_back(c.name);
    return d;
}

}  // namespace

ResultsFit fit_results(ResultsScan scan, const ResultsFitOptions& opt) {
    ResultsFit r;
    r.options = opt;
    r.scan = std::move(scan);
    const auto& k = opt.constants;
    const auto& pub = opt.published;
    std::map<std::string, int> by_name;
    for (size_t i = 0; i < r.scan.cases.size(); ++i)
        if (r.scan.cases[i].variant == "free") by_name[r.scan.cases[i].name] = static_cast<int>(i);
    for (size_t i = 0; i < r.scan.cases.size(); ++i)
        if (r.scan.cases[i].variant == "baffle") r.derived.push_back(derive(r, i, by_name));

    r.psi_e = run_fit(r.psi_e_points.size(), 3, [&] { return fit_psi_e(r.psi_e_points, pub); });
    r.psi_m = run_fit(r.psi_m_points.size(), 4, [&] { return fit_psi_m(r.psi_m_points, pub); });
    r.alpha0 = run_fit(r.alpha0_points.size(), 3, [&] { return fit_alpha0(r.alpha0_points, pub); });

    jet::Coefficients ours = pub;
    if (r.psi_e.result) ours = with_psi_e(ours, *r.psi_e.result);
    if (r.psi_m.result) ours = with_psi_m(ours, *r.psi_m.result);
    if (r.alpha0.result) ours = with_alpha0(ours, *r.alpha0.result);
    for (auto& d : r.derived) {
        if (r.psi_e.result || r.psi_m.result) {
            const double pm =
                positive(d.froude) ? jet::psi_m(d.froude, d.sb_over_delta, ours) : kNaN;
            d.runup_eq18_refit = runup_or_nan(d.froude, jet::psi_e(d.sb_over_delta, ours), pm, k);
        } else {
            d.runup_eq18_refit = kNaN;
        }
        if (d.alpha0_point && r.alpha0.result)
            d.alpha_model_refit = d.alpha_no_alpha0 + jet::alpha0(d.froude, ours);
    }
    return r;
}

namespace {

double at(const FitOutcome& o, const std::vector<double> FitResult::*field, size_t i) {
    return o.result ? ((*o.result).*field)[i] : kNaN;
}

// The fit's own JSON (or the status) with the points appended.
json::Value fit_json(const FitOutcome& o, json::Array points) {
    json::Value v;
    if (o.result) {
        v = to_json(*o.result);
        v["status"] = "fitted";
    } else {
        v = json::Object{};
        v["status"] = o.status;
        v["reason"] = o.reason;
        v["needed"] = o.needed;
        v["n"] = static_cast<int>(points.size());
    }
    v["points"] = std::move(points);
    return v;
}

}  // namespace

std::vector<std::string> cases_used(const ResultsFit& r) {
    std::set<std::string> used;
    for (const auto* labels : {&r.psi_e_labels, &r.psi_m_labels, &r.alpha0_labels})
        for (const auto& n : *labels) {
            used.insert(n);
            used.insert(exp::find_case(n).twin());  // every point is relative to the free twin
        }
    return {used.begin(), used.end()};
}

namespace {

// The points of the three fits (one list per equation).
struct PointLists {
    json::Array pe, pm, a0;
};

PointLists points_json(const ResultsFit& r) {
    const auto& pub = r.options.published;
    const auto& cases = r.scan.cases;
    PointLists out;
    auto& pe = out.pe;
    auto& pm = out.pm;
    auto& a0 = out.a0;
    size_t ie = 0, im = 0, ia = 0;
    for (const auto& d : r.derived) {
        const ResultCase& c = cases[static_cast<size_t>(d.baffle)];
        if (d.psi_e_point) {
            json::Object p;
            p["case"] = c.name;
            p["family"] = c.family;
            p["delta_mm"] = d.delta_mm;
            p["sb_over_delta"] = d.sb_over_delta;
            p["psi_e"] = c.psi_e;
            p["psi_e_eq19"] = jet::psi_e(d.sb_over_delta, pub);
            p["psi_e_fitted"] = at(r.psi_e, &FitResult::fitted, ie);
            p["residual"] = at(r.psi_e, &FitResult::residuals, ie);
            pe.push_back(p);
            ++ie;
        }
        if (d.psi_m_point) {
            json::Object p;
            p["case"] = c.name;
            p["family"] = c.family;
            p["froude"] = d.froude;
            p["froude_from"] = d.froude_from;
            p["sb_over_delta"] = d.sb_over_delta;
            p["psi_m"] = c.psi_m;
            p["psi_m_eq20"] = d.psi_m_eq20;
            p["psi_m_fitted"] = at(r.psi_m, &FitResult::fitted, im);
            p["residual"] = at(r.psi_m, &FitResult::residuals, im);
            pm.push_back(p);
            ++im;
        }
        if (d.alpha0_point) {
            json::Object q;
            q["case"] = c.name;
            q["diameter_mm"] = c.diameter_mm;
            q["slope_deg"] = c.slope_deg;
            q["froude"] = d.froude;
            q["force_r1_N"] = c.force_r1;
            q["u_f"] = d.u_f;
            q["h_f"] = d.h_f;
            q["phi_f"] = d.phi_f;
            q["phi_f_from"] = d.phi_f_from;
            q["alpha_dyn_measured"] = d.alpha_meas;
            q["alpha_dyn_without_alpha0"] = d.alpha_no_alpha0;
            q["alpha0_error"] = d.alpha0_err;
            q["alpha0_eq21"] = jet::alpha0(d.froude, pub);
            q["alpha0_fitted"] = at(r.alpha0, &FitResult::fitted, ia);
            q["residual"] = at(r.alpha0, &FitResult::residuals, ia);
            q["alpha_dyn_eq21"] = d.alpha_model_published;
            q["alpha_dyn_refit"] = d.alpha_model_refit;
            a0.push_back(q);
            ++ia;
        }
    }
    return out;
}

// One entry per usable file, with what a baffle case contributed.
json::Array cases_json(const ResultsFit& r) {
    const auto& pub = r.options.published;
    const auto& cases = r.scan.cases;
    json::Array list;
    std::map<int, const ResultsCaseDerived*> derived_of;
    for (const auto& d : r.derived) derived_of[d.baffle] = &d;
    for (size_t i = 0; i < cases.size(); ++i) {
        const ResultCase& c = cases[i];
        json::Object o;
        o["file"] = c.file;
        o["case"] = c.name;
        o["family"] = c.family;
        o["diameter_mm"] = c.diameter_mm;
        o["psd"] = c.psd;
        o["slope_deg"] = c.slope_deg;
        o["variant"] = c.variant;
        o["u_f_max"] = c.u_f_max;
        o["h_f_max"] = c.h_f_max;
        o["phi_f_max"] = c.phi_f_max;
        o["phi_f_at_max"] = c.phi_f_at_max;
        o["N_Fr"] = c.froude;
        const auto it = derived_of.find(static_cast<int>(i));
        if (it != derived_of.end()) {
            const ResultsCaseDerived& d = *it->second;
            o["twin_file"] = d.twin >= 0 ? json::Value(cases[static_cast<size_t>(d.twin)].file)
                                         : json::Value(nullptr);
            o["delta_mm"] = d.delta_mm;
            o["sb_over_delta"] = d.sb_over_delta;
            o["froude"] = d.froude;
            o["froude_from"] = d.froude_from;
            o["F_R1_peak"] = c.force_r1;
            o["F_R2_peak"] = c.force_r2;
            o["psi_e"] = c.psi_e;
            o["psi_m"] = c.psi_m;
            o["psi_e_eq19"] = jet::psi_e(d.sb_over_delta, pub);
            o["psi_m_eq20"] = d.psi_m_eq20;
            o["alpha_meas"] = d.alpha_meas;
            o["alpha_model_without_alpha0"] = d.alpha_no_alpha0;
            o["alpha_model_published"] = d.alpha_model_published;
            o["alpha_model_refit"] = d.alpha_model_refit;
            o["phi_f"] = d.phi_f;
            o["phi_f_from"] = d.phi_f_from;
            o["runup_R1_max"] = c.runup_r1;
            o["runup_h_f_from"] = d.h_f_from;
            o["runup_ratio_measured"] = d.runup_meas;
            o["runup_ratio_eq18_published"] = d.runup_eq18_published;
            o["runup_ratio_eq18_refit"] = d.runup_eq18_refit;
            o["runup_ratio_eq18_measured_psi"] = d.runup_eq18_measured;
        }
        list.push_back(o);
    }
    return list;
}

}  // namespace

json::Value to_json(const ResultsFit& r) {
    json::Object root;
    root["source"] = "results";
    root["results_dir"] = r.options.results_dir;
    auto [pe, pm, a0] = points_json(r);
    root["psi_e"] = fit_json(r.psi_e, pe);
    root["psi_e"]["method"] =
        "registry metric psi_e (slit kinetic-energy flux over the free twin's, Eq. 13) of each "
        "baffle case with a twin against S_B/delta; delta = the catalog's mass-weighted mean "
        "diameter (Table 2 for mixtures)";
    root["psi_m"] = fit_json(r.psi_m, pm);
    root["psi_m"]["method"] =
        "registry metric psi_m (slit momentum flux over the free twin's, Eq. 8) of each baffle "
        "case with a twin against the twin's N_Fr and S_B/delta; x0 fixed at the published "
        "value";
    root["alpha0"] = fit_json(r.alpha0, a0);
    root["alpha0"]["method"] =
        "mono baffle cases with a free twin: alpha0_error = alpha_dyn_R1 (registry: "
        "(F_R1/W_F)/(phi_f_max rho_s u_f^2 h_f) of the twin) - Eq. 9 with alpha_0 = 0 (psi_m "
        "from Eq. 20 as published, twin's N_Fr); fitted as p*N_Fr^q";

    root["cases"] = cases_json(r);
    json::Array skipped;
    for (const auto& s : r.scan.skipped) skipped.push_back(s);
    root["skipped"] = skipped;
    json::Array notes;
    for (const auto& s : r.notes) notes.push_back(s);
    root["notes"] = notes;

    const auto& k = r.options.constants;
    json::Object as = model_assumptions(k);
    as["phi_f_note"] =
        "phi_f_max of the free-flow twin (Fig. 13 caption: \"maximum flow density\"), the one "
        "phi_f of the registry's alpha_dyn_R1, psi_e and psi_m";
    as["bi_delta_note"] =
        "bi cases: delta = mass-weighted mean diameter 8 f8 + 16 f16 (Table 2 mass fractions)";
    as["froude_note"] = "N_Fr of the free-flow twin; a baffle case without its twin gives no point";
    root["assumptions"] = as;
    return with_header(root, "results", cases_used(r));
}

std::string to_text(const ResultsFit& r) {
    const auto& cases = r.scan.cases;
    const auto& pub = r.options.published;
    const auto& k = r.options.constants;
    size_t n_baffle = r.derived.size();
    std::string s = "bafflebench fit --source results: " + std::to_string(cases.size()) +
                    " usable file(s) in " + r.options.results_dir + " (" +
                    std::to_string(n_baffle) + " baffle, " +
                    std::to_string(cases.size() - n_baffle) + " other), " +
                    std::to_string(r.scan.skipped.size()) + " skipped\n";
    for (const auto& sk : r.scan.skipped) s += "  skipped " + sk + "\n";
    s += strformat(
        "assumptions: rho_s = %g kg/m^3, W_F = %g m, kappa_f = %g, kappa_o = %g, gamma_r = %g, "
        "B = %g, S_B = %g mm; N_Fr, u_f, h_f, phi_f_max from the free-flow twin (-free); bi "
        "cases use delta = 8 f8 + 16 f16 (Table 2 mass fractions)\n",
        jet::kRhoS, jet::kFlumeWidth, k.kappa_f, k.kappa_o, k.gamma_r, k.opening_ratio,
        k.slit_m * 1e3);
    for (const auto& n : r.notes) s += "  note: " + n + "\n";
    s += "\n";

    auto coef_lines = [&](const FitOutcome& o) {
        if (!o.result) return "  " + o.status + ": " + o.reason + "\n";
        return coefficient_lines(*o.result);
    };

    s += "(a) psi_e = a + b*S_B/delta (Eq. 19), from the registry's psi_e of the baffle cases\n";
    s += coef_lines(r.psi_e);
    s += "  case                    delta  S_B/d   psi_e  Eq.19   fit\n";
    size_t i = 0;
    for (const auto& d : r.derived) {
        if (!d.psi_e_point) continue;
        const ResultCase& c = cases[static_cast<size_t>(d.baffle)];
        s += strformat("  %-22s %6.2f  %5.2f  %6.4f  %5.3f  %6.4f\n", c.name.c_str(), d.delta_mm,
                       d.sb_over_delta, c.psi_e, jet::psi_e(d.sb_over_delta, pub),
                       at(r.psi_e, &FitResult::fitted, i++));
    }

    s +=
        "\n(b) psi_m = (c + d*N_Fr)*(1 + k*(S_B/delta - x0)) (Eq. 20), from the registry's psi_m\n";
    s += coef_lines(r.psi_m);
    s += "  case                    N_Fr (from)          S_B/d   psi_m  Eq.20   fit\n";
    i = 0;
    for (const auto& d : r.derived) {
        if (!d.psi_m_point) continue;
        const ResultCase& c = cases[static_cast<size_t>(d.baffle)];
        s += strformat("  %-22s %5.2f (%-11s)  %5.2f  %6.4f  %5.3f  %6.4f\n", c.name.c_str(),
                       d.froude, d.froude_from.c_str(), d.sb_over_delta, c.psi_m, d.psi_m_eq20,
                       at(r.psi_m, &FitResult::fitted, i++));
    }

    s += "\n(c) alpha_0 = p*N_Fr^q (Eq. 21), mono baffle cases with a free twin\n";
    s += "    alpha_meas = (F_R1/W_F)/(phi_f rho_s u_f^2 h_f); alpha0_error = alpha_meas - Eq. 9 "
         "with alpha_0 = 0\n";
    s += coef_lines(r.alpha0);
    s += "  case                    N_Fr   F_R1[N]  phi_f  alpha_meas  Eq.9(a0=0)  a0_err  Eq.21"
         "    fit\n";
    i = 0;
    for (const auto& d : r.derived) {
        if (!d.alpha0_point) continue;
        const ResultCase& c = cases[static_cast<size_t>(d.baffle)];
        s += strformat("  %-22s %5.2f  %8.2f  %5.3f  %10.3f  %10.3f  %6.3f  %5.3f  %6.3f\n",
                       c.name.c_str(), d.froude, c.force_r1, d.phi_f, d.alpha_meas,
                       d.alpha_no_alpha0, d.alpha0_err, jet::alpha0(d.froude, pub),
                       at(r.alpha0, &FitResult::fitted, i++));
    }

    s += "\nrun-up h_r/h_f at R1 (Fig. 13a) and alpha_dyn (Fig. 13b) per baffle case\n";
    s += "  case                    hr/hf meas  Eq.18 pub  Eq.18 ours  Eq.18(meas psi)   alpha "
         "meas  Eq.9+21 pub  Eq.9+fit\n";
    for (const auto& d : r.derived) {
        const ResultCase& c = cases[static_cast<size_t>(d.baffle)];
        s += strformat("  %-22s %10.3f  %9.3f  %10.3f  %15.3f   %10.3f  %11.3f  %8.3f\n",
                       c.name.c_str(), d.runup_meas, d.runup_eq18_published, d.runup_eq18_refit,
                       d.runup_eq18_measured, d.alpha_meas, d.alpha_model_published,
                       d.alpha_model_refit);
    }
    return s;
}

}  // namespace bb::fit
