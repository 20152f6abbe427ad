// The named metrics of reference_tables/claims.csv that need more than one summary value:
// per-size fits, rank correlations, model-vs-measured errors, the refits of Eqs. 19-21, the
// trend statements and the model properties of Figs. 11-12. One evaluator per metric (the table
// in evaluators()); each records what it could not get, so that a missing or NaN input can never
// read as a pass.
#include "claim_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>

#include "fits.hpp"
#include "jet_model.hpp"
#include "model.hpp"
#include "text.hpp"

namespace bb::report {

namespace {

using text::num;

// ---- reading the cases ----------------------------------------------------------------------

std::string twin_of(const std::string& name) {
    for (const auto& [from, to] : {std::pair<std::string, std::string>{"-baffle", "-free"},
                                   std::pair<std::string, std::string>{"-free", "-baffle"}})
        if (name.size() > from.size() &&
            name.compare(name.size() - from.size(), from.size(), from) == 0)
            return name.substr(0, name.size() - from.size()) + to;
    return "";
}

// What an evaluator reads, recording every case that did not run and every quantity that is
// absent or NaN in the ClaimEval it fills.
class Probe {
  public:
    Probe(const Cases& cases, ClaimEval& e) : cases_(cases), e_(e) {}

    bool ok(const std::string& name) const {
        auto it = cases_.find(name);
        return it != cases_.end() && it->second.ok();
    }
    // A finite /summary value of a complete case.
    std::optional<double> v(const std::string& name, const std::string& key) {
        if (!ok(name)) {
            e_.not_run.insert(name);
            return std::nullopt;
        }
        auto x = cases_.at(name).get(key);
        if (!x || !std::isfinite(*x)) {
            e_.no_data.insert(name + ": " + key);
            return std::nullopt;
        }
        return x;
    }
    // case_metric(metric, name), finite. A missing value is charged to the case or its twin
    // when one of them did not run, else to the quantity.
    std::optional<double> m(const std::string& metric, const std::string& name) {
        auto x = case_metric(metric, name, cases_);
        if (x && std::isfinite(*x)) return x;
        const std::string twin = twin_of(name);
        if (!ok(name) && (cases_.count(name) || twin.empty()))
            e_.not_run.insert(name);
        else if (ok(name) && cases_.at(name).summary.count(metric))  // there, and NaN
            e_.no_data.insert(name + ": " + metric);
        else if (!twin.empty() && !ok(twin))
            e_.not_run.insert(twin);
        else
            e_.no_data.insert(name + ": " + metric);
        return std::nullopt;
    }
    // A value computed from the model or from other values: itself when finite.
    std::optional<double> finite(double x, const std::string& what) {
        if (std::isfinite(x)) return x;
        e_.no_data.insert(what + " (not finite)");
        return std::nullopt;
    }

  private:
    const Cases& cases_;
    ClaimEval& e_;
};

// The claim's cases of one family, each once, as its -baffle variant, in catalog order.
std::vector<CaseSpec> baffle_specs(const std::vector<std::string>& names,
                                   const std::string& family) {
    std::vector<CaseSpec> out;
    for (const auto& c : catalog()) {
        if (c.family != family || c.variant != "baffle") continue;
        const bool listed = std::any_of(names.begin(), names.end(), [&](const std::string& n) {
            return n == c.name() || n == c.stem() + "-free" || n == c.stem();
        });
        if (listed) out.push_back(c);
    }
    return out;
}

std::string free_of(const CaseSpec& s) { return s.stem() + "-free"; }

double sbd(double diameter_mm) { return kSlitWidth / (diameter_mm * 1e-3); }

std::string deg(double a) {
    char b[16];
    std::snprintf(b, sizeof b, "%g", a);
    return b;
}

double psd_d16_fraction(const std::string& psd) {  // Table 2
    static const std::map<std::string, double> f = {{"PSD1", 0.1}, {"PSD2", 0.2}, {"PSD3", 0.4},
                                                    {"PSD4", 0.6}, {"PSD5", 0.8}, {"PSD6", 0.9}};
    auto it = f.find(psd);
    return it == f.end() ? NAN : it->second;
}

double mean(const std::vector<double>& v) {
    return v.empty() ? NAN : std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
}

// max - min over the mean, |.|; NaN for fewer than two values.
double relative_spread(const std::vector<double>& v) {
    if (v.size() < 2) return NAN;
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    return (*hi - *lo) / std::fabs(mean(v));
}

using Evaluator = std::function<void(const ClaimInput&, Probe&, ClaimEval&)>;

// ---- properties of the model alone (Figs. 11, 12) ---------------------------------------------

// h_r/h_f of Eq. 18 at the captions' Psi_e 0.3, Psi_m 0.6; NaN where Eq. 18 has no solution.
double caption_runup(double n, const jet::Constants& k) {
    try {
        return jet::runup_ratio(n, 0.3, 0.3 / 0.6, k);
    } catch (const std::exception&) {
        return NAN;
    }
}

jet::Constants kappas(double kf, double ko, double gr = 0.0) {
    jet::Constants k;
    k.kappa_f = kf;
    k.kappa_o = ko;
    k.gamma_r = gr;
    return k;
}

void eval_kappa_sensitivity(const ClaimInput&, Probe& p, ClaimEval& e) {
    e.model = true;
    const double pm = 0.6, h = 1e-4;  // Fig. 11 caption; h: a finite-difference step
    double worst_ko = 0;
    bool kf_less = true;
    for (double n = 2.0; n <= 8.0; n += 0.5) {
        const jet::Constants a = kappas(1.0, 1.0), b = kappas(1.0, 2.5);
        auto al = p.finite(jet::alpha_dyn(n, pm, caption_runup(n, a), 0.0, a), "alpha_dyn");
        auto bl = p.finite(jet::alpha_dyn(n, pm, caption_runup(n, b), 0.0, b), "alpha_dyn");
        auto base = p.finite(caption_runup(n, a), "h_r/h_f");
        auto dkf = p.finite(caption_runup(n, kappas(1.0 + h, 1.0)), "h_r/h_f");
        auto dko = p.finite(caption_runup(n, kappas(1.0, 1.0 + h)), "h_r/h_f");
        if (!al || !bl || !base || !dkf || !dko) return;
        worst_ko = std::max(worst_ko, std::fabs(*al - *bl));
        kf_less = kf_less && std::fabs(*dkf - *base) < std::fabs(*dko - *base);
    }
    // d alpha_dyn / d kappa_f at N_Fr 3 against 6 (Eq. 9: 1/(2 N_Fr^2), so 4x).
    auto slope_at = [&](double n) {
        const jet::Constants k0 = kappas(1.0, 1.0), k1 = kappas(1.0 + h, 1.0);
        return (jet::alpha_dyn(n, pm, caption_runup(n, k1), 0.0, k1) -
                jet::alpha_dyn(n, pm, caption_runup(n, k0), 0.0, k0)) /
               h;
    };
    auto s3 = p.finite(slope_at(3.0), "d alpha_dyn/d kappa_f"),
         s6 = p.finite(slope_at(6.0), "d alpha_dyn/d kappa_f");
    if (!s3 || !s6) return;
    e.verdict = worst_ko == 0.0 && kf_less && *s3 > *s6;
    e.shown = worst_ko;
    e.detail = "max |d alpha_dyn| over kappa_o 1.0 -> 2.5: " + num(worst_ko) +
               "; kappa_f moves h_r/h_f less than kappa_o at every N_Fr in [2, 8]: " +
               (kf_less ? "yes" : "no") + "; d alpha_dyn/d kappa_f at N_Fr 3 vs 6: " + num(*s3) +
               " vs " + num(*s6);
}

void eval_gamma_r_sensitivity(const ClaimInput&, Probe& p, ClaimEval& e) {
    e.model = true;
    const double pm = 0.6;  // Fig. 12 caption: Psi_e 0.3, Psi_m 0.6, kappa_f 1.0, kappa_o 1.0
    bool negative = false;
    double range[2] = {0, 0};  // over gamma_r in [0, 1] at N_Fr 3 and 6
    for (int i = 0; i < 2; ++i) {
        const double n = i == 0 ? 3.0 : 6.0;
        auto hr = p.finite(caption_runup(n, kappas(1.0, 1.0)), "h_r/h_f");
        if (!hr) return;
        double lo = INFINITY, hi = -INFINITY;
        for (int k = 0; k <= 10; ++k) {
            const jet::Constants c = kappas(1.0, 1.0, 0.1 * k);
            auto a = p.finite(jet::alpha_dyn(n, pm, *hr, 0.0, c), "alpha_dyn");
            if (!a) return;
            lo = std::min(lo, *a), hi = std::max(hi, *a);
            negative = negative || (k > 0 && *a < 0);
        }
        range[i] = hi - lo;
    }
    e.verdict = negative && range[0] > range[1];
    e.shown = range[0] / range[1];
    e.detail = std::string("alpha_dyn < 0 for some gamma_r > 0: ") + (negative ? "yes" : "no") +
               "; range over gamma_r at N_Fr 3 vs 6: " + num(range[0]) + " vs " + num(range[1]);
}

// ---- the refits of Eqs. 19-21 from our runs -------------------------------------------------

// A fit.json value agrees with the results file when within the JSON writer's 10 digits.
bool same_value(double a, double b) {
    return std::fabs(a - b) <= 1e-8 * std::max(1.0, std::fabs(b));
}

struct PointCheck {
    const char* point_key;  // field of the fit.json point
    bool twin;              // the value lives in the free twin's summary
    const char* summary_key;
};

// The fit.json points of `section` for the claim's baffle cases, each checked against the
// results: the fit must be of our runs (source "results") and of these files.
std::vector<const FitSummary::Point*> refit_points(const ClaimInput& in, Probe& p, ClaimEval& e,
                                                   const std::string& section,
                                                   const std::vector<CaseSpec>& specs,
                                                   const std::vector<PointCheck>& checks) {
    std::vector<const FitSummary::Point*> out;
    if (!in.fit || !in.fit->present) {
        e.not_run.insert("fit.json (bafflebench fit --source results --json <results>/fit.json)");
        return out;
    }
    if (in.fit->source != "results") {
        e.not_run.insert("a refit of our runs (fit.json has source '" + in.fit->source + "')");
        return out;
    }
    for (const auto& s : specs) {
        const auto it = std::find_if(in.fit->points.begin(), in.fit->points.end(), [&](auto& q) {
            return q.section == section && q.case_name == s.name();
        });
        if (!p.ok(s.name())) {
            e.not_run.insert(s.name());
            continue;
        }
        if (it == in.fit->points.end()) {
            e.no_data.insert(s.name() + ": no " + section + " point in fit.json");
            continue;
        }
        bool fresh = true;
        for (const auto& c : checks) {
            auto mine = p.v(c.twin ? free_of(s) : s.name(), c.summary_key);
            auto theirs = it->values.find(c.point_key);
            if (!mine || theirs == it->values.end() || !same_value(theirs->second, *mine)) {
                if (mine)
                    e.not_run.insert("a fresh refit (fit.json's " + section + " " + c.point_key +
                                     " of " + s.name() + " differs from the results file)");
                fresh = false;
            }
        }
        if (fresh) out.push_back(&*it);
    }
    return out;
}

struct Coefficient {
    double value, std_error;
    int dof;
};

// Published value within our refit's 95 % interval, widened by the printed rounding.
void judge_coefficient(const ClaimInput& in, ClaimEval& e, const std::string& what,
                       const Coefficient& c, const std::string& fitted) {
    const auto half = text::half_unit_of_last_digit(in.published_text);
    if (!in.published || !half) {
        e.not_judged = "published coefficient '" + in.published_text + "' is not one number";
        return;
    }
    if (c.dof < 1 || !std::isfinite(c.value) || !std::isfinite(c.std_error)) {
        e.no_data.insert(what + ": refit has no standard error (too few points)");
        return;
    }
    const double t = student_t95(c.dof);
    e.values = {c.value};
    e.half_width = t * c.std_error + *half;
    e.band = "±" + num(*e.half_width) + " = t95(" + std::to_string(c.dof) + ") " + num(t) +
             " × our SE " + num(c.std_error) + " + printed rounding " + num(*half);
    e.detail = "our refit: " + fitted;
}

Coefficient pick(const LineFit& f, int index) {
    return index == 0 ? Coefficient{f.a, f.se_a, f.dof} : Coefficient{f.b, f.se_b, f.dof};
}

// Eq. 19 refitted as the paper did: psi_e averaged over the slopes of each size, a line in
// S_B/delta through the per-size means (Determination of empirical coefficients).
void eval_eq19_refit(const ClaimInput& in, Probe& p, ClaimEval& e, int index) {
    const auto specs = baffle_specs(in.names, "mono");
    const auto pts = refit_points(in, p, e, "psi_e", specs, {{"psi_e", false, "psi_e"}});
    if (!e.not_run.empty() || !e.no_data.empty()) return;
    std::map<double, std::vector<double>> by_size;
    std::map<double, double> x_of;
    for (const auto* q : pts) {
        const auto s = parse_case(q->case_name);
        by_size[s->diameter_mm].push_back(q->values.at("psi_e"));
        x_of[s->diameter_mm] = sbd(s->diameter_mm);
    }
    std::vector<double> x, y;
    for (const auto& [d, v] : by_size) x.push_back(x_of[d]), y.push_back(mean(v));
    const LineFit f = fit_line(x, y);
    judge_coefficient(in, e, "Eq. 19", pick(f, index),
                      num(f.a) + " ± " + num(f.se_a) + " + (" + num(f.b) + " ± " + num(f.se_b) +
                          ") S_B/delta through " + std::to_string(x.size()) +
                          " per-size means of " + std::to_string(pts.size()) + " cases");
}

// Eq. 20's c + d N_Fr: the line of the 16 mm psi_m against N_Fr (the paper's fit of Fig. 10b;
// at 16 mm the S_B/delta bracket of Eq. 20 is 1).
void eval_eq20_refit(const ClaimInput& in, Probe& p, ClaimEval& e, int index) {
    const auto specs = baffle_specs(in.names, "mono");
    const auto pts = refit_points(in, p, e, "psi_m", specs, {{"psi_m", false, "psi_m"}});
    if (!e.not_run.empty() || !e.no_data.empty()) return;
    std::vector<double> x, y;
    for (const auto* q : pts) {
        auto f = q->values.find("froude");
        if (f == q->values.end()) {
            e.no_data.insert(q->case_name + ": fit.json psi_m point without froude");
            return;
        }
        x.push_back(f->second), y.push_back(q->values.at("psi_m"));
    }
    const LineFit f = fit_line(x, y);
    judge_coefficient(in, e, "Eq. 20", pick(f, index),
                      "(" + num(f.a) + " ± " + num(f.se_a) + ") + (" + num(f.b) + " ± " +
                          num(f.se_b) + ") N_Fr through " + std::to_string(x.size()) + " cases");
}

// Eq. 21 refitted by Ceres (bb::fit::fit_alpha0) on the claim's points of fit.json.
void eval_eq21_refit(const ClaimInput& in, Probe& p, ClaimEval& e, int index) {
    const auto specs = baffle_specs(in.names, "mono");
    const auto pts = refit_points(in, p, e, "alpha0", specs,
                                  {{"force_r1_N", false, "F_R1_peak"}, {"froude", true, "N_Fr"}});
    if (!e.not_run.empty() || !e.no_data.empty()) return;
    std::vector<fit::Alpha0Point> a;
    for (const auto* q : pts) {
        auto err = q->values.find("alpha0_error");
        if (err == q->values.end()) {
            e.no_data.insert(q->case_name + ": fit.json alpha0 point without alpha0_error");
            return;
        }
        a.push_back({q->values.at("froude"), err->second});
    }
    try {
        const fit::FitResult r = fit::fit_alpha0(a);
        const size_t i = size_t(index);
        judge_coefficient(in, e, "Eq. 21", {r.coefficients[i], r.std_errors[i], r.dof},
                          "(" + num(r.coefficients[0]) + " ± " + num(r.std_errors[0]) + ") N_Fr^(" +
                              num(r.coefficients[1]) + " ± " + num(r.std_errors[1]) + ") through " +
                              std::to_string(a.size()) + " cases");
    } catch (const std::exception& x) {
        e.no_data.insert(std::string("Eq. 21 refit: ") + x.what());
    }
}

// ---- evaluators over the monodisperse cases -------------------------------------------------

void eval_case_count(const ClaimInput& in, Probe& p, ClaimEval& e) {
    double n = 0;
    for (const auto& name : in.names) {
        if (p.ok(name))
            ++n;
        else
            e.not_run.insert(name);
    }
    e.values = {n};
    e.detail = "complete results files among the listed cases";
}

void eval_d16_over_d7(const ClaimInput& in, Probe& p, ClaimEval& e) {
    std::optional<double> a, b;
    for (const auto& s : baffle_specs(in.names, "mono")) {
        if (s.diameter_mm == 16.0) a = p.v(s.name(), "F_R1_peak");
        if (s.diameter_mm == 7.0) b = p.v(s.name(), "F_R1_peak");
    }
    if (!a || !b) return;
    if (auto r = p.finite(*b > 0 ? *a / *b : NAN, "F_R1_peak ratio")) e.values = {*r};
}

// Per size: R^2 of the line of F_R1_peak against N_Fr over the slopes (0 when its slope <= 0).
void eval_force_vs_nfr_r2(const ClaimInput& in, Probe& p, ClaimEval& e) {
    std::map<double, std::pair<std::vector<double>, std::vector<double>>> by_size;
    for (const auto& s : baffle_specs(in.names, "mono")) {
        auto F = p.v(s.name(), "F_R1_peak");
        auto n = p.v(free_of(s), "N_Fr");
        if (F && n)
            by_size[s.diameter_mm].first.push_back(*n), by_size[s.diameter_mm].second.push_back(*F);
    }
    for (const auto& [d, xy] : by_size) {
        const LineFit f = fit_line(xy.first, xy.second);
        auto r2 = p.finite(f.r2, "R^2 at " + num(d) + " mm (needs >= 3 slopes with spread)");
        if (r2) e.values.push_back(f.b > 0 ? *r2 : 0.0);
    }
}

// Per slope: Spearman correlation of particle size and F_R1_peak.
void eval_force_rank_size(const ClaimInput& in, Probe& p, ClaimEval& e) {
    std::map<double, std::pair<std::vector<double>, std::vector<double>>> by_slope;
    for (const auto& s : baffle_specs(in.names, "mono"))
        if (auto F = p.v(s.name(), "F_R1_peak"))
            by_slope[s.slope_deg].first.push_back(s.diameter_mm),
                by_slope[s.slope_deg].second.push_back(*F);
    for (const auto& [a, xy] : by_slope)
        if (auto r = p.finite(spearman(xy.first, xy.second), "Spearman at " + deg(a) + " deg"))
            e.values.push_back(*r);
}

void eval_eq19_max_rel_error(const ClaimInput& in, Probe& p, ClaimEval& e) {
    std::map<double, std::vector<double>> by_size;
    for (const auto& s : baffle_specs(in.names, "mono"))
        if (auto x = p.v(s.name(), "psi_e")) by_size[s.diameter_mm].push_back(*x);
    const JetCoefficients pub;
    double worst = 0;
    for (const auto& [d, v] : by_size) {
        auto err = p.finite(std::fabs(mean(v) / model_psi_e(pub, sbd(d)) - 1.0),
                            "Eq. 19 error at " + num(d) + " mm");
        if (!err) return;
        worst = std::max(worst, *err);
    }
    if (!by_size.empty()) e.values = {worst};
}

void eval_psi_spreads(const ClaimInput& in, Probe& p, ClaimEval& e) {
    std::map<double, std::vector<double>> pe, pm;
    for (const auto& s : baffle_specs(in.names, "mono")) {
        if (auto x = p.v(s.name(), "psi_e")) pe[s.diameter_mm].push_back(*x);
        if (auto x = p.v(s.name(), "psi_m")) pm[s.diameter_mm].push_back(*x);
    }
    auto spread = [](const std::map<double, std::vector<double>>& m) {
        std::vector<double> s;
        for (const auto& [d, v] : m) s.push_back(relative_spread(v));
        return mean(s);
    };
    auto a = p.finite(spread(pe), "psi_e spread"), b = p.finite(spread(pm), "psi_m spread");
    if (!a || !b) return;
    e.shown = *a / *b;
    e.verdict = *a < *b;
    e.detail = "mean relative spread across slopes: psi_e " + num(*a) + ", psi_m " + num(*b);
}

// Eq. 9 (alpha_0 = 0 and Eq. 21) against the measured alpha_dyn of every mono baffle case.
struct Eq9Errors {
    double without = -1, with = -1, argmax_d = NAN;
    bool any = false;
};

Eq9Errors eq9_errors(const ClaimInput& in, Probe& p) {
    const JetCoefficients pub;
    Eq9Errors r;
    for (const auto& s : baffle_specs(in.names, "mono")) {
        auto a = p.m("alpha_dyn_R1", s.name());
        auto n = p.v(free_of(s), "N_Fr");
        if (!a || !n) continue;
        auto e0 = p.finite(std::fabs(model_alpha_dyn(pub, *n, sbd(s.diameter_mm), false) / *a - 1),
                           s.name() + ": Eq. 9 error");
        auto e1 = p.finite(std::fabs(model_alpha_dyn(pub, *n, sbd(s.diameter_mm), true) / *a - 1),
                           s.name() + ": Eq. 9 + Eq. 21 error");
        if (!e0 || !e1) continue;
        if (*e0 > r.without) r.without = *e0, r.argmax_d = s.diameter_mm;
        r.with = std::max(r.with, *e1);
        r.any = true;
    }
    return r;
}

void eval_eq9_no_alpha0(const ClaimInput& in, Probe& p, ClaimEval& e) {
    const Eq9Errors r = eq9_errors(in, p);
    if (r.any) e.values = {r.without};
}

void eval_eq9_alpha0(const ClaimInput& in, Probe& p, ClaimEval& e) {
    const Eq9Errors r = eq9_errors(in, p);
    if (!r.any) return;
    if (in.comparison != "trend") {
        e.values = {r.with};
        return;
    }
    e.shown = r.with;
    e.verdict = r.with < r.without;
    e.detail = "max error with alpha_0 " + num(r.with) + " vs without " + num(r.without);
}

void eval_eq9_argmax(const ClaimInput& in, Probe& p, ClaimEval& e) {
    const Eq9Errors r = eq9_errors(in, p);
    if (!r.any) return;
    e.shown = r.argmax_d;
    e.verdict = r.argmax_d >= 12.5;
    e.detail =
        "largest Eq. 9 (alpha_0 = 0) error " + num(r.without) + " at " + num(r.argmax_d) + " mm";
}

// Eq. 18 with N'_Fr over the measured h_r/h_f_fro: every ratio below 1, and the
// underestimation growing with N'_Fr (Kendall tau of the ratio against N'_Fr < 0).
void eval_eq18_frontal(const ClaimInput& in, Probe& p, ClaimEval& e) {
    const JetCoefficients pub;
    std::vector<double> n_prime;
    for (const auto& s : baffle_specs(in.names, "mono")) {
        auto n = p.v(free_of(s), "N_Fr_prime");
        auto hr = p.m("runup_ratio_R1_fro", s.name());
        if (!n || !hr) continue;
        if (auto r = p.finite(model_hr_over_hf(pub, *n, sbd(s.diameter_mm)) / *hr,
                              s.name() + ": Eq. 18 (N'_Fr) ratio"))
            e.values.push_back(*r), n_prime.push_back(*n);
    }
    if (e.values.size() < 2) return;
    const double tau = kendall_tau(n_prime, e.values);
    e.verdict = tau < 0;
    e.detail = "Kendall tau of the ratio against N'_Fr " + num(tau) + " (must be < 0)";
}

void eval_eq18_runup_error(const ClaimInput& in, Probe& p, ClaimEval& e) {
    const JetCoefficients pub;
    double worst = -1;
    CaseSpec arg;
    for (const auto& s : baffle_specs(in.names, "mono")) {
        auto n = p.v(free_of(s), "N_Fr");
        auto hr = p.m("runup_ratio_R1", s.name());
        if (!n || !hr) continue;
        auto err = p.finite(std::fabs(model_hr_over_hf(pub, *n, sbd(s.diameter_mm)) / *hr - 1),
                            s.name() + ": Eq. 18 error");
        if (err && *err > worst) worst = *err, arg = s;
    }
    if (worst < 0) return;
    e.shown = worst;
    e.verdict = arg.diameter_mm >= 14 && arg.slope_deg <= 30;
    e.detail = "largest Eq. 18 error " + num(worst) + " at " + arg.name();
}

// ---- energy -------------------------------------------------------------------------------

// E_d^{p-p} increase against N_Fr: a positive least-squares slope, and the spread across sizes
// at one slope smaller than the spread across slopes at one size ("does not vary appreciably
// with S_B/delta").
void eval_pp_increase_slope(const ClaimInput& in, Probe& p, ClaimEval& e) {
    std::vector<double> x, y;
    std::map<double, std::vector<double>> by_slope, by_size;
    for (const auto& s : baffle_specs(in.names, "mono")) {
        auto n = p.v(free_of(s), "N_Fr");
        auto d = p.m("dE_d_pp_baffle_minus_free", s.name());
        if (!n || !d) continue;
        x.push_back(*n), y.push_back(*d);
        by_slope[s.slope_deg].push_back(*d), by_size[s.diameter_mm].push_back(*d);
    }
    if (x.size() < 3) return;
    auto range = [](const std::map<double, std::vector<double>>& m) {
        std::vector<double> r;
        for (const auto& [k, v] : m)
            r.push_back(*std::max_element(v.begin(), v.end()) -
                        *std::min_element(v.begin(), v.end()));
        return mean(r);
    };
    const LineFit f = fit_line(x, y);
    auto slope = p.finite(f.b, "slope against N_Fr");
    if (!slope) return;
    const double sizes = range(by_slope), slopes = range(by_size);
    e.shown = *slope;
    e.verdict = *slope > 0 && sizes < slopes;
    e.detail = "slope against N_Fr " + num(*slope) + " (R^2 " + num(f.r2) +
               "); mean range across sizes " + num(sizes) + " vs across slopes " + num(slopes);
}

void eval_pf_difference_slope(const ClaimInput& in, Probe& p, ClaimEval& e) {
    std::vector<double> x, y;
    for (const auto& s : baffle_specs(in.names, "mono")) {
        auto n = p.v(free_of(s), "N_Fr");
        auto d = p.m("dE_d_pf_baffle_minus_free", s.name());
        if (n && d) x.push_back(*n), y.push_back(*d);
    }
    if (x.size() < 3) return;
    const LineFit f = fit_line(x, y);
    auto slope = p.finite(f.b, "slope against N_Fr");
    if (!slope) return;
    e.shown = *slope;
    e.verdict = *slope < 0;
    e.detail = "least-squares slope against N_Fr " + num(*slope) + " (R^2 " + num(f.r2) + ")";
}

void eval_pp_main_loss(const ClaimInput& in, Probe& p, ClaimEval& e) {
    auto pp = p.v("mono-d10-a35-baffle", "E_d_pp_final_frac");
    auto pf = p.v("mono-d10-a35-baffle", "E_d_pf_final_frac");
    double worst_pb = -INFINITY;
    for (const auto& s : baffle_specs(in.names, "mono"))
        if (auto x = p.m("E_d_pb_peak_frac", s.name())) worst_pb = std::max(worst_pb, *x);
    if (!pp || !pf || !std::isfinite(worst_pb)) return;
    e.shown = *pp / *pf;
    // 0.0275: the upper end of fig3_Ed_pb_range ("approximately 0.5-2.5 %" with its rounding).
    e.verdict = *pp > *pf && worst_pb < 0.0275;
    e.detail =
        "E_d_pp/E_d_pf (10 mm 35 deg) " + num(*pp / *pf) + "; max E_d_pb peak " + num(worst_pb);
}

void eval_static_share_trend(const ClaimInput&, Probe& p, ClaimEval& e) {
    auto s = [&](const char* n) { return p.v(n, "static_share_R1_at_peak"); };
    auto a = s("mono-d7-a25-baffle"), b = s("mono-d16-a25-baffle"), d = s("mono-d7-a45-baffle"),
         f = s("mono-d16-a45-baffle");
    if (!a || !b || !d || !f) return;
    const int ok = (*b < *a) + (*f < *d) + (*d < *a) + (*f < *b);
    e.shown = ok;
    e.verdict = ok == 4;
    e.detail =
        std::to_string(ok) + " of 4 expected decreases (size at 25/45 deg, slope at 7/16 mm)";
}

// ---- bidisperse and force statements ---------------------------------------------------------

void eval_bi_velocity(const ClaimInput& in, Probe& p, ClaimEval& e) {
    for (const auto& s : baffle_specs(in.names, "bi")) {
        const std::string a = deg(s.slope_deg);
        auto u = p.v(free_of(s), "u_f_max");
        auto u8 = p.v("mono-d8-a" + a + "-free", "u_f_max");
        auto u16 = p.v("mono-d16-a" + a + "-free", "u_f_max");
        if (!u || !u8 || !u16) continue;
        const double m = 0.5 * (*u8 + *u16);
        if (auto d = p.finite(std::fabs(*u - m) / m, free_of(s) + ": deviation"))
            e.values.push_back(*d);
    }
}

// Eqs. 18 and 9 (alpha_0 from Eq. 21) fed with the diameter `d` over the measured values of
// every bi baffle case; each case gives two ratios.
std::vector<double> bi_model_ratios(const std::vector<CaseSpec>& bi, Probe& p, double d) {
    const JetCoefficients pub;
    std::vector<double> out;
    for (const auto& s : bi) {
        auto n = p.v(free_of(s), "N_Fr");
        auto hr = p.m("runup_ratio_R1", s.name());
        auto a = p.m("alpha_dyn_R1", s.name());
        if (!n || !hr || !a) continue;
        auto r1 = p.finite(model_hr_over_hf(pub, *n, sbd(d)) / *hr, s.name() + ": Eq. 18 ratio");
        auto r2 = p.finite(model_alpha_dyn(pub, *n, sbd(d), true) / *a, s.name() + ": Eq. 9 ratio");
        if (r1 && r2) out.push_back(*r1), out.push_back(*r2);
    }
    return out;
}

// Fed with 16 mm the model overestimates (every ratio > 1); with the averaged size (12 mm) its
// mean |error| is smaller than with 8 or 16 mm (Fig. 15).
void eval_bi_model_d16(const ClaimInput& in, Probe& p, ClaimEval& e) {
    const auto bi = baffle_specs(in.names, "bi");
    e.values = bi_model_ratios(bi, p, 16.0);
    if (e.values.empty() || !e.not_run.empty() || !e.no_data.empty()) return;
    auto mean_err = [&](double d) {
        std::vector<double> err;
        for (double r : d == 16.0 ? e.values : bi_model_ratios(bi, p, d))
            err.push_back(std::fabs(r - 1));
        return mean(err);
    };
    const double e8 = mean_err(8.0), e12 = mean_err(12.0), e16 = mean_err(16.0);
    e.verdict = e12 < e8 && e12 < e16;
    e.detail = "mean |model/measured - 1| fed with 8, 12, 16 mm: " + num(e8) + ", " + num(e12) +
               ", " + num(e16) + " (12 mm must be smallest)";
}

// Per slope, (16 mm fraction, value of `key`) of the bi baffle cases.
std::map<double, std::pair<std::vector<double>, std::vector<double>>> by_slope_psd(
    const std::vector<CaseSpec>& bi, Probe& p, const std::string& key) {
    std::map<double, std::pair<std::vector<double>, std::vector<double>>> out;
    for (const auto& s : bi)
        if (auto v = p.v(s.name(), key)) {
            out[s.slope_deg].first.push_back(psd_d16_fraction(s.psd));
            out[s.slope_deg].second.push_back(*v);
        }
    return out;
}

void eval_bi_within_mono(const ClaimInput& in, Probe& p, ClaimEval& e) {
    const Tolerance t = find_tolerance(in.tolerances, "Table 8", "F_peak");
    if (t.relative < 0) {
        e.not_judged = "tolerances.csv has no relative Table 8 F_peak tolerance";
        return;
    }
    const double w = t.relative;
    int inside = 0, total = 0;
    for (const auto& s : baffle_specs(in.names, "bi")) {
        const std::string a = deg(s.slope_deg);
        auto F = p.v(s.name(), "F_R1_peak");
        auto f8 = p.v("mono-d8-a" + a + "-baffle", "F_R1_peak");
        auto f16 = p.v("mono-d16-a" + a + "-baffle", "F_R1_peak");
        if (!F || !f8 || !f16) continue;
        ++total;
        inside += *F >= std::min(*f8, *f16) * (1 - w) && *F <= std::max(*f8, *f16) * (1 + w);
    }
    if (!total) return;
    e.shown = double(inside) / total;
    e.verdict = inside == total;
    e.detail = std::to_string(inside) + " of " + std::to_string(total) +
               " bi peaks within the 8/16 mm peaks widened by " + num(100 * w) + " %";
}

void eval_bi_spread_vs_slope(const ClaimInput& in, Probe& p, ClaimEval& e) {
    auto g = by_slope_psd(baffle_specs(in.names, "bi"), p, "F_R1_peak");
    auto range = [&](double a) {
        const auto& v = g[a].second;
        return v.size() < 2
                   ? NAN
                   : *std::max_element(v.begin(), v.end()) - *std::min_element(v.begin(), v.end());
    };
    auto s25 = p.finite(range(25), "PSD range at 25 deg"),
         s45 = p.finite(range(45), "PSD range at 45 deg");
    if (!s25 || !s45) return;
    e.shown = *s45 / *s25;
    e.verdict = *s45 > *s25;
    e.detail = "PSD range of F_R1_peak: 25 deg " + num(*s25) + " N, 45 deg " + num(*s45) + " N";
}

// The largest fall of a value below an earlier one of the sequence, relative to that earlier
// value (0 for a sequence that never falls): how far from monotonously rising it is.
double largest_relative_fall(const std::vector<double>& v) {
    double top = -INFINITY, fall = 0;
    for (double x : v) {
        top = std::max(top, x);
        if (top > 0) fall = std::max(fall, (top - x) / top);
    }
    return fall;
}

// fig7_bi_not_monotone, at every slope, over the PSDs in order of their 16 mm fraction: the R1
// peak "does not develop monotonously" (it falls below an earlier PSD's peak by more than the
// paper's resolution between neighbouring PSDs, tolerances.csv Table 8 F_peak, as Table 8 itself
// does at every slope), "roughly larger values are observed" (Spearman of the peak with the 16 mm
// fraction > 0) and "the raw force impulse grows" (its Spearman > 0). Shown: the smallest fall.
void eval_force_vs_psd(const ClaimInput& in, Probe& p, ClaimEval& e) {
    const Tolerance t = find_tolerance(in.tolerances, "Table 8", "F_peak");
    if (t.relative < 0) {
        e.not_judged = "tolerances.csv has no relative Table 8 F_peak tolerance";
        return;
    }
    const auto bi = baffle_specs(in.names, "bi");
    double worst_peak = INFINITY, worst_impulse = INFINITY, least_fall = INFINITY;
    for (const auto& [key, worst] : {std::pair<const char*, double*>{"F_R1_peak", &worst_peak},
                                     {"ts_impulse_R1", &worst_impulse}})
        for (const auto& [a, xy] : by_slope_psd(bi, p, key)) {
            if (auto r = p.finite(spearman(xy.first, xy.second),
                                  std::string(key) + " Spearman at " + deg(a) + " deg"))
                *worst = std::min(*worst, *r);
            if (worst != &worst_peak) continue;
            std::vector<std::pair<double, double>> by_fraction;
            for (size_t i = 0; i < xy.first.size(); ++i)
                by_fraction.emplace_back(xy.first[i], xy.second[i]);
            std::sort(by_fraction.begin(), by_fraction.end());
            std::vector<double> seq;
            for (const auto& [f, v] : by_fraction) seq.push_back(v);
            least_fall = std::min(least_fall, largest_relative_fall(seq));
        }
    if (!std::isfinite(worst_peak) || !std::isfinite(worst_impulse) || !std::isfinite(least_fall))
        return;
    e.shown = least_fall;
    e.verdict = least_fall > t.relative && worst_peak > 0 && worst_impulse > 0;
    e.detail = "min over slopes of the largest fall of the R1 peak below an earlier PSD's " +
               num(least_fall) + " (needs > " + num(t.relative) +
               ", Table 8's neighbour resolution), of Spearman(16 mm fraction, F_R1_peak) " +
               num(worst_peak) + ", of Spearman(16 mm fraction, R1 impulse) " + num(worst_impulse);
}

// At 45 deg the R2 peaks of PSD5/6 lie below those of PSD1-4, and the correlation of the R2 peak
// with the 16 mm fraction is lower at 45 than at 25 deg.
void eval_r2_vs_psd(const ClaimInput& in, Probe& p, ClaimEval& e) {
    auto g = by_slope_psd(baffle_specs(in.names, "bi"), p, "F_R2_peak");
    double coarse = -INFINITY, fine = INFINITY;
    const auto& v45 = g[45];
    for (size_t i = 0; i < v45.first.size(); ++i) {
        if (v45.first[i] >= 0.8)
            coarse = std::max(coarse, v45.second[i]);
        else
            fine = std::min(fine, v45.second[i]);
    }
    auto r25 = p.finite(spearman(g[25].first, g[25].second), "R2 Spearman at 25 deg");
    auto r45 = p.finite(spearman(v45.first, v45.second), "R2 Spearman at 45 deg");
    if (!std::isfinite(coarse) || !std::isfinite(fine) || !r25 || !r45) return;
    e.shown = coarse / fine;
    e.verdict = coarse < fine && *r45 < *r25;
    e.detail = "45 deg: max R2 peak of PSD5/6 " + num(coarse) + " N vs min of PSD1-4 " + num(fine) +
               " N; Spearman(16 mm fraction, R2 peak) 25 deg " + num(*r25) + ", 45 deg " +
               num(*r45);
}

void eval_r2_impulse(const ClaimInput& in, Probe& p, ClaimEval& e) {
    int ok = 0, total = 0;
    for (const auto& s : baffle_specs(in.names, "bi")) {
        auto i1 = p.v(s.name(), "ts_impulse_R1"), i2 = p.v(s.name(), "ts_impulse_R2");
        auto r = p.m("R2_over_R1_force", s.name());
        if (!i1 || !i2 || !r) continue;
        auto q = p.finite(*i1 > 0 ? *i2 / *i1 : NAN, s.name() + ": impulse ratio");
        if (!q) continue;
        ++total;
        ok += *q < *r;
    }
    if (!total) return;
    e.shown = double(ok) / total;
    e.verdict = ok == total;
    e.detail = std::to_string(ok) + " of " + std::to_string(total) +
               " cases with the R2/R1 impulse ratio below the peak ratio";
}

void eval_species16_r2(const ClaimInput&, Probe& p, ClaimEval& e) {
    auto s = [&](const char* n) { return p.v(n, "ts_share_d16_R2_at_peak"); };
    auto a = s("bi-psd2-a45-baffle"), b = s("bi-psd4-a45-baffle"), d = s("bi-psd5-a45-baffle");
    if (!a || !b || !d) return;
    e.shown = *d;
    e.verdict = *a < 0.5 && *b < 0.5 && *d > 0.5;
    e.detail = "16 mm share on R2: PSD2 " + num(*a) + ", PSD4 " + num(*b) + ", PSD5 " + num(*d);
}

// The fraction of the 7 mm psi_m at or below Eq. 20 (shown; the claim is not judged).
void eval_eq20_bounds_7mm(const ClaimInput& in, Probe& p, ClaimEval& e) {
    const JetCoefficients pub;
    int below = 0, total = 0;
    for (const auto& s : baffle_specs(in.names, "mono")) {
        auto m = p.v(s.name(), "psi_m");
        auto n = p.v(free_of(s), "N_Fr");
        if (!m || !n) continue;
        double line = NAN;
        try {  // model_psi_m throws for N_Fr <= 0
            line = model_psi_m(pub, *n, sbd(s.diameter_mm));
        } catch (const std::exception&) {
        }
        if (!p.finite(line, s.name() + ": Eq. 20")) continue;
        ++total;
        below += *m <= line;
    }
    if (!total) return;
    e.shown = double(below) / total;
    e.detail = std::to_string(below) + " of " + std::to_string(total) +
               " measured 7 mm psi_m at or below Eq. 20";
}

const std::map<std::string, Evaluator>& evaluators() {
    using std::placeholders::_1;
    using std::placeholders::_2;
    using std::placeholders::_3;
    static const std::map<std::string, Evaluator> m = {
        {"model_kappa_sensitivity", eval_kappa_sensitivity},
        {"model_gamma_r_sensitivity", eval_gamma_r_sensitivity},
        {"eq19_refit_a", std::bind(eval_eq19_refit, _1, _2, _3, 0)},
        {"eq19_refit_b", std::bind(eval_eq19_refit, _1, _2, _3, 1)},
        {"eq20_refit_c", std::bind(eval_eq20_refit, _1, _2, _3, 0)},
        {"eq20_refit_d", std::bind(eval_eq20_refit, _1, _2, _3, 1)},
        {"eq21_refit_p", std::bind(eval_eq21_refit, _1, _2, _3, 0)},
        {"eq21_refit_q", std::bind(eval_eq21_refit, _1, _2, _3, 1)},
        {"eq20_bounds_7mm_data", eval_eq20_bounds_7mm},
        {"case_count", eval_case_count},
        {"force_R1_peak_ratio_d16_over_d7", eval_d16_over_d7},
        {"force_R1_peak_vs_NFr_r2", eval_force_vs_nfr_r2},
        {"force_R1_peak_rank_corr_size", eval_force_rank_size},
        {"u_f_max_bi_rel_dev_from_mono_range", eval_bi_velocity},
        {"eq19_max_rel_error", eval_eq19_max_rel_error},
        {"psi_e_vs_psi_m_NFr_dependence", eval_psi_spreads},
        {"eq9_no_alpha0_max_rel_error", eval_eq9_no_alpha0},
        {"eq9_alpha0_max_rel_error", eval_eq9_alpha0},
        {"eq9_no_alpha0_argmax_size", eval_eq9_argmax},
        {"bi_model_d16_over_measured", eval_bi_model_d16},
        {"eq18_frontal_pred_over_measured", eval_eq18_frontal},
        {"eq18_runup_rel_error", eval_eq18_runup_error},
        {"energy_Ed_pp_increase_vs_NFr_slope", eval_pp_increase_slope},
        {"energy_Ed_pf_difference_vs_NFr_slope", eval_pf_difference_slope},
        {"energy_Ed_pp_over_Ed_pf_final", eval_pp_main_loss},
        {"force_R1_peak_bi_within_mono_8_16", eval_bi_within_mono},
        {"force_R1_peak_bi_spread_vs_slope", eval_bi_spread_vs_slope},
        {"force_R1_peak_vs_psd", eval_force_vs_psd},
        {"force_R2_peak_vs_psd", eval_r2_vs_psd},
        {"force_R2_over_R1_impulse", eval_r2_impulse},
        {"force_species16_share_R2_at_peak", eval_species16_r2},
        {"static_share_R1_at_peak", eval_static_share_trend},
    };
    return m;
}

// Named metrics that are only trends when written as a trend (as a bound they are per-case
// summary values of the generic path).
bool trend_only(const std::string& metric) { return metric == "static_share_R1_at_peak"; }

// ---- the generic forms ----------------------------------------------------------------------

void generic_trend(const ClaimInput& in, Probe& p, ClaimEval& e, const std::string& mt) {
    std::string y = mt, x;
    if (auto at = y.find(" vs "); at != std::string::npos) {
        x = text::trim(y.substr(at + 4));
        y = text::trim(y.substr(0, at));
    }
    if (x.empty()) {
        // A bare metric would be ordered by the listing alone: not a trend one can judge.
        e.not_judged = "trend statement without a stated criterion (see how_compared)";
        return;
    }
    if (!known_metric(y) || !known_metric(x)) {
        e.not_judged = "metric not supported";
        return;
    }
    std::vector<double> xs, ys;
    for (const auto& n : in.names) {
        auto yv = p.m(y, n), xv = p.m(x, n);
        if (yv && xv) xs.push_back(*xv), ys.push_back(*yv);
    }
    if (xs.size() < 2) return;
    const double dir = in.published && *in.published < 0 ? -1.0 : 1.0;
    const double need = in.lower ? *in.lower : 1.0;
    const double tau = kendall_tau(xs, ys);
    e.shown = tau;
    e.verdict = dir * tau >= need - 1e-12;
    e.detail =
        "Kendall tau " + num(tau) + " (direction " + num(dir) + ", needs >= " + num(need) + ")";
}

}  // namespace

// ---- statistics ---------------------------------------------------------------------------

double kendall_tau(const std::vector<double>& x, const std::vector<double>& y) {
    double conc = 0, disc = 0, pairs = 0;
    for (size_t i = 0; i < x.size(); ++i)
        for (size_t j = i + 1; j < x.size(); ++j) {
            const double s = (x[j] - x[i]) * (y[j] - y[i]);
            pairs += 1;
            if (s > 0) ++conc;
            if (s < 0) ++disc;
        }
    return pairs > 0 ? (conc - disc) / pairs : 0.0;
}

namespace {
std::vector<double> ranks(const std::vector<double>& v) {
    std::vector<size_t> idx(v.size());
    std::iota(idx.begin(), idx.end(), 0);
    std::sort(idx.begin(), idx.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
    std::vector<double> r(v.size());
    for (size_t i = 0; i < idx.size();) {
        size_t j = i;
        while (j + 1 < idx.size() && v[idx[j + 1]] == v[idx[i]]) ++j;
        for (size_t k = i; k <= j; ++k) r[idx[k]] = 0.5 * double(i + j);
        i = j + 1;
    }
    return r;
}
}  // namespace

double spearman(const std::vector<double>& x, const std::vector<double>& y) {
    const auto rx = ranks(x), ry = ranks(y);
    const LineFit f = fit_line(rx, ry);
    if (!std::isfinite(f.r2)) return NAN;
    return f.b >= 0 ? std::sqrt(f.r2) : -std::sqrt(f.r2);
}

LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
    LineFit f;
    f.n = int(std::min(x.size(), y.size()));
    f.dof = f.n - 2;
    if (f.n < 2) return f;
    const double n = f.n, mx = mean(x), my = mean(y);
    double sxx = 0, sxy = 0, syy = 0;
    for (int i = 0; i < f.n; ++i) {
        sxx += (x[i] - mx) * (x[i] - mx);
        sxy += (x[i] - mx) * (y[i] - my);
        syy += (y[i] - my) * (y[i] - my);
    }
    if (!(sxx > 0)) return f;
    f.b = sxy / sxx;
    f.a = my - f.b * mx;
    f.r2 = syy > 0 ? sxy * sxy / (sxx * syy) : NAN;
    if (f.dof >= 1) {
        const double s2 = std::max(0.0, syy - f.b * sxy) / f.dof;  // SSR / (n - 2)
        f.se_b = std::sqrt(s2 / sxx);
        f.se_a = std::sqrt(s2 * (1.0 / n + mx * mx / sxx));
    }
    return f;
}

double student_t95(int dof) {
    // Two-sided 95 % (0.975 one-sided) quantiles of Student's t, dof 1-30 (standard tables).
    static const double t[30] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306,
                                 2.262,  2.228, 2.201, 2.179, 2.160, 2.145, 2.131, 2.120,
                                 2.110,  2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
                                 2.060,  2.056, 2.052, 2.048, 2.045, 2.042};
    if (dof < 1) return NAN;
    if (dof <= 30) return t[dof - 1];
    // Beyond the table: linear in 1/dof between dof 30 and the normal quantile 1.960.
    return 1.960 + (2.042 - 1.960) * 30.0 / dof;
}

// ---- the entry points ---------------------------------------------------------------------

const std::vector<std::pair<std::string, std::string>>& claim_metric_docs() {
    static const std::vector<std::pair<std::string, std::string>> d = {
        {"energy_Ek_peak_frac, energy_Ed_pp_final_frac, energy_Ed_pf_final_frac, "
         "energy_Ed_pb_final_frac",
         "the /summary fractions E_k_max_frac, E_d_*_final_frac of each listed case"},
        {"energy_Ep_final_frac", "last E_p / E_0 of /timeseries/energy"},
        {"energy_Ed_pb_peak_frac", "max over time of E_d_pb / E_0 (else E_d_pb_final_frac)"},
        {"energy_Ek_peak_frac_drop", "E_k_max_frac(free) - E_k_max_frac(baffle)"},
        {"energy_Ed_pp_increase", "E_d_pp_final_frac(baffle) - (free), per pair"},
        {"energy_Ed_pf_decrease", "E_d_pf_final_frac(free) - (baffle), per pair"},
        {"energy_Ed_pf_decrease_max, energy_Ed_pp_increase_min/_max", "max/min over the pairs"},
        {"force_R1_peak_ratio_d16_over_d7", "F_R1_peak of the 16 mm case over the 7 mm case"},
        {"force_R1_peak_vs_NFr_r2",
         "per size, R^2 of F_R1_peak vs N_Fr over the slopes (0 when the slope is <= 0)"},
        {"force_R1_peak_rank_corr_size", "per slope, Spearman(size, F_R1_peak)"},
        {"force_R2_over_R1_peak", "F_R2_peak / F_R1_peak per baffle case"},
        {"force_species16_share_R1_at_peak, force_species8_share_R1_at_peak",
         "share_d16_R1_at_peak and 1 - it"},
        {"dynamic_share_R1_impulse", "integral of R1_dynamic over integral of R1_total"},
        {"u_f_max_bi_rel_dev_from_mono_range",
         "per bi free case |u_f_max - mean(8 mm, 16 mm mono)| / mean, same slope"},
        {"runup_start_time, runup_peak_time", "t_runup_start, t_runup_peak"},
        {"eq19_max_rel_error", "per size, |mean over slopes of psi_e / Eq. 19 - 1|; the max"},
        {"eq19_refit_a/_b, eq20_refit_c/_d, eq21_refit_p/_q",
         "our refit of the claim's cases from fit.json (source results, points checked against "
         "the results files): Eq. 19 line through the per-size means of psi_e, Eq. 20 line of "
         "the 16 mm psi_m against N_Fr, Eq. 21 p N_Fr^q (Ceres); the published coefficient must "
         "lie within t95(dof) x our standard error + half a unit of its last printed digit"},
        {"eq9_no_alpha0_max_rel_error, eq9_alpha0_max_rel_error",
         "max over cases |Eq. 9 (alpha_0 = 0 / Eq. 21, our N_Fr) / measured alpha_dyn - 1|"},
        {"alpha_dyn_over_armanini", "measured alpha_dyn / (1 + 1/(2 N_Fr^2))"},
        {"bi_model_d16_over_measured",
         "Eq. 18 and Eq. 9 (alpha_0 Eq. 21) at 16 mm over measured, per bi baffle case; and "
         "the mean |error| fed with 12 mm below that with 8 and with 16 mm"},
        {"N_Fr_prime_over_N_Fr", "N_Fr_prime / N_Fr per free case"},
        {"eq18_frontal_pred_over_measured",
         "Eq. 18 (N'_Fr) / (runup_R1_max / h_f_fro); and Kendall tau of it against N'_Fr < 0"},
        {"eq20_bounds_7mm_data", "fraction of the 7 mm psi_m at or below Eq. 20 (shown only)"},
        {"case_count", "complete results files among the listed cases (needs every one)"},
        {"model_kappa_sensitivity, model_gamma_r_sensitivity",
         "properties of Eqs. 9 and 18 at the Fig. 11/12 captions' inputs (group Model "
         "properties, never counted with the simulations)"},
        {"trends",
         "energy_Ed_pp_increase_vs_NFr_slope (>0, size spread < slope spread), "
         "energy_Ed_pf_difference_vs_NFr_slope (<0), energy_Ed_pp_over_Ed_pf_final, "
         "static_share_R1_at_peak, force_R1_peak_bi_within_mono_8_16 (Table 8 F_peak "
         "tolerance), force_R1_peak_bi_spread_vs_slope, force_R1_peak_vs_psd (a fall of the peak "
         "beyond the Table 8 F_peak tolerance, peak and impulse rank correlations > 0), "
         "force_R2_over_R1_impulse, force_R2_peak_vs_psd, force_species16_share_R2_at_peak, "
         "eq9_alpha0_max_rel_error, eq9_no_alpha0_argmax_size, eq18_runup_rel_error, "
         "psi_e_vs_psi_m_NFr_dependence"},
    };
    return d;
}

std::string claim_metric_alias(const std::string& metric) {
    static const std::map<std::string, std::string> a = {
        {"energy_Ek_peak_frac", "E_k_max_frac"},
        {"energy_Ep_final_frac", "ts_E_p_final_frac"},
        {"energy_Ed_pp_final_frac", "E_d_pp_final_frac"},
        {"energy_Ed_pf_final_frac", "E_d_pf_final_frac"},
        {"energy_Ed_pb_final_frac", "E_d_pb_final_frac"},
        {"energy_Ed_pb_peak_frac", "E_d_pb_peak_frac"},
        {"energy_Ek_peak_frac_drop", "E_k_max_drop_free_minus_baffle"},
        {"energy_Ed_pp_final_frac_increase", "dE_d_pp_baffle_minus_free"},
        {"energy_Ed_pp_increase", "dE_d_pp_baffle_minus_free"},
        {"energy_Ed_pf_final_frac_decrease", "dE_d_pf_free_minus_baffle"},
        {"energy_Ed_pf_decrease", "dE_d_pf_free_minus_baffle"},
        {"energy_Ed_pf_decrease_max", "max:dE_d_pf_free_minus_baffle"},
        {"energy_Ed_pp_increase_min", "min:dE_d_pp_baffle_minus_free"},
        {"energy_Ed_pp_increase_max", "max:dE_d_pp_baffle_minus_free"},
        {"force_R2_over_R1_peak", "R2_over_R1_force"},
        {"force_species16_share_R1_at_peak", "share_d16_R1_at_peak"},
        {"force_species8_share_R1_at_peak", "share_d8_R1_at_peak"},
        {"dynamic_share_R1_impulse", "dynamic_share_R1_impulse"},
        {"runup_start_time", "t_runup_start"},
        {"runup_peak_time", "t_runup_peak"},
    };
    auto it = a.find(metric);
    return it == a.end() ? metric : it->second;
}

bool is_run_condition(const std::string& metric) { return metric == "case_count"; }

std::optional<ClaimEval> special_claim_metric(const ClaimInput& in) {
    const auto it = evaluators().find(in.metric);
    if (it == evaluators().end() || (trend_only(in.metric) && in.comparison != "trend"))
        return std::nullopt;
    ClaimEval e;
    Probe p(in.cases, e);
    it->second(in, p, e);
    return e;
}

ClaimEval generic_claim_metric(const ClaimInput& in) {
    ClaimEval e;
    Probe p(in.cases, e);
    const std::string mt = claim_metric_alias(in.metric);
    if (in.names.empty()) {
        e.not_judged = "claim lists no cases";
        return e;
    }
    if (in.comparison == "trend") {
        generic_trend(in, p, e, mt);
        return e;
    }
    std::string agg, m = mt;
    if (auto at = m.find(':'); at != std::string::npos) {
        agg = m.substr(0, at);
        m = text::trim(m.substr(at + 1));
    }
    static const std::set<std::string> aggregates = {"", "ratio", "diff", "max", "min", "mean"};
    if (!known_metric(m) || !aggregates.count(agg)) {
        e.not_judged = "metric not supported";
        return e;
    }
    std::vector<double> v;
    for (const auto& n : in.names)
        if (auto x = p.m(m, n)) v.push_back(*x);
    if (v.empty() || !e.not_run.empty() || !e.no_data.empty()) return e;
    if ((agg == "ratio" || agg == "diff") && v.size() != 2) {
        e.not_judged = agg + ": needs exactly two cases";
        return e;
    }
    std::optional<double> one;
    if (agg == "ratio") one = p.finite(v[1] != 0 ? v[0] / v[1] : NAN, "ratio");
    if (agg == "diff") one = v[0] - v[1];
    if (agg == "max") one = *std::max_element(v.begin(), v.end());
    if (agg == "min") one = *std::min_element(v.begin(), v.end());
    if (agg == "mean") one = mean(v);
    if (agg.empty())
        e.values = v;
    else if (one)
        e.values = {*one};
    return e;
}

}  // namespace bb::report
