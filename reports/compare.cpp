// Comparison rows: every cell of Tables 3–8 and every claim of claims.csv, judged against the
// tolerances written in tolerances.csv / claims.csv (never widened here).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <sstream>

#include "claim_metrics.hpp"
#include "io/error.hpp"
#include "jet_model.hpp"
#include "reference_tables.hpp"
#include "registry.hpp"
#include "report.hpp"

namespace bb::report {

namespace {

std::string trim(const std::string& s) {
    size_t a = s.find_first_not_of(" \t\r\n"), b = s.find_last_not_of(" \t\r\n");
    return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

std::string num(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.4g", v);
    return buf;
}

std::optional<double> parse_num(const std::string& s) {
    const std::string t = trim(s);
    if (t.empty()) return std::nullopt;
    try {
        size_t pos = 0;
        double v = std::stod(t, &pos);
        if (pos != t.size()) return std::nullopt;
        return v;
    } catch (const std::exception&) {
        return std::nullopt;
    }
}

std::string field(const std::map<std::string, std::string>& r, const std::string& k) {
    auto it = r.find(k);
    return it == r.end() ? "" : trim(it->second);
}

bool is_wild(const std::string& s) { return s.empty() || s == "*"; }

}  // namespace

void Counts::add(const std::string& status) {
    if (status == "pass")
        ++pass;
    else if (status == "fail")
        ++fail;
    else
        ++not_run;
}

Tolerance find_tolerance(const std::vector<std::map<std::string, std::string>>& tolerances,
                         const std::string& source, const std::string& quantity) {
    auto make = [](const std::map<std::string, std::string>& r) {
        Tolerance t;
        t.found = true;
        if (auto v = parse_num(field(r, "relative"))) t.relative = *v;
        if (auto v = parse_num(field(r, "absolute"))) t.absolute = *v;
        t.reason = field(r, "reason");
        return t;
    };
    for (int pass = 0; pass < 3; ++pass) {
        for (const auto& r : tolerances) {
            const std::string s = field(r, "source"), q = field(r, "quantity");
            const bool hit = pass == 0   ? (s == source && q == quantity)
                             : pass == 1 ? (s == source && is_wild(q))
                                         : (is_wild(s) && q == quantity);
            if (hit) return make(r);
        }
    }
    return {};
}

void judge(Row& row, const Tolerance& tol) {
    if (!row.ours || !row.published) {
        row.status = "not run";
        return;
    }
    const double pub = *row.published, ours = *row.ours;
    const double d_abs = ours - pub;
    const bool has_rel = tol.relative >= 0 && pub != 0.0;
    const bool has_abs = tol.absolute >= 0;
    bool ok = false;
    if (has_rel) {
        row.difference = d_abs / std::fabs(pub);
        row.tolerance_value = tol.relative;
        ok = std::fabs(*row.difference) <= tol.relative;
        row.tolerance = "±" + num(100 * tol.relative) + " % rel";
        if (has_abs) {
            // A row giving both: within either bound (as tolerances.csv states both).
            ok = ok || std::fabs(d_abs) <= tol.absolute;
            row.tolerance += " or ±" + num(tol.absolute) + " abs";
        }
    } else {
        row.difference = d_abs;
        const double a = has_abs ? tol.absolute : 0.0;
        row.tolerance_value = a;
        ok = std::fabs(d_abs) <= a;
        row.tolerance = has_abs ? "±" + num(a) + " abs" : "exact (no tolerance row)";
    }
    if (!tol.found) {
        if (!row.note.empty()) row.note += "; ";
        row.note += "no tolerances.csv row: exact match required";
    }
    row.status = ok ? "pass" : "fail";
}

// ---- Tables 3–8 ---------------------------------------------------------------------------------

std::vector<Row> table_rows(const std::string& reference_dir,
                            const std::map<std::string, CaseData>& cases,
                            const std::vector<std::map<std::string, std::string>>& tolerances) {
    std::vector<Row> out;
    const auto& files = ref::table_files();
    for (size_t i = 2; i < files.size(); ++i) {  // Tables 3..8
        if (!std::filesystem::exists(std::filesystem::path(reference_dir) / files[i])) continue;
        for (const auto& r : ref::load(files[i], reference_dir)) {
            CaseSpec spec;
            spec.family = r.family;
            spec.diameter_mm = r.diameter_mm;
            spec.psd = r.psd;
            spec.slope_deg = r.slope_deg;
            const bool force_table = r.quantity == "F_peak" || r.quantity == "h_r_peak";
            spec.variant = force_table ? "baffle" : "free";
            std::string key = r.quantity;
            if (r.quantity == "F_peak") key = "F_" + r.row + "_peak";
            if (r.quantity == "h_r_peak") key = "runup_" + r.row + "_max";

            Row row;
            row.source = r.source;
            row.group = r.source;
            row.case_name = spec.name();
            row.key = spec.stem() + (r.row.empty() ? "" : " " + r.row) + " " + r.quantity;
            row.unit = r.unit;
            row.published = r.value;
            const Tolerance tol = find_tolerance(tolerances, r.source, r.quantity);
            auto it = cases.find(row.case_name);
            if (it != cases.end() && it->second.ok()) row.ours = it->second.get(key);
            if (!row.ours) {
                // Not run: still show the tolerance that would apply.
                Row tmp = row;
                tmp.ours = r.value;
                judge(tmp, tol);
                row.tolerance = tmp.tolerance;
                row.tolerance_value = tmp.tolerance_value;
                row.status = "not run";
                if (it == cases.end())
                    row.note = "case not in catalog";
                else if (!it->second.ok())
                    row.note = it->second.state + ": " + it->second.detail;
                else
                    row.note = "summary/" + key + " absent or NaN";
                out.push_back(row);
                continue;
            }
            judge(row, tol);
            out.push_back(row);
        }
    }
    return out;
}

const std::vector<std::pair<std::string, std::string>>& generic_metric_docs();

// ---- claims -----------------------------------------------------------------------------------

const std::vector<std::pair<std::string, std::string>>& supported_metrics() {
    static const std::vector<std::pair<std::string, std::string>> all = [] {
        auto v = claim_metric_docs();
        for (const auto& g : generic_metric_docs()) v.push_back(g);
        return v;
    }();
    return all;
}

const std::vector<std::pair<std::string, std::string>>& generic_metric_docs() {
    // The registry's metrics (bafflebench metrics), then the claim forms built on them.
    static const std::vector<std::pair<std::string, std::string>> m = [] {
        std::vector<std::pair<std::string, std::string>> v;
        for (const auto& x : metrics::all()) {
            std::string doc = x.doc + (x.pair() ? " (pair: baffle case and free twin)" : "");
            for (const auto& a : x.aliases) doc += "; also named " + a;
            v.push_back({x.name, doc});
        }
        v.push_back({"ratio:<m>", "m(first case) / m(second case); exactly two cases"});
        v.push_back({"diff:<m>", "m(first case) - m(second case); exactly two cases"});
        v.push_back({"max:<m>, min:<m>, mean:<m>", "aggregate of m over the listed cases"});
        v.push_back(
            {"<m> (several cases)", "every case must satisfy the comparison; the worst is shown"});
        v.push_back({"trend: <y> vs <x>",
                     "Kendall tau of y against x over the listed cases; published > 0 means "
                     "increasing; passes when direction*tau >= lower (lower empty: tau must be "
                     "±1)"});
        return v;
    }();
    return m;
}

// A metric of a case by the registry's rules (registry.hpp): a case metric from its home variant
// (Table 3 quantities from the free case, forces and run-up from the baffle case, energy from
// the case named), a pair metric from the stem's baffle case and free twin. A name the registry
// does not know is read as stored in the named case's /summary, then its partner's.
std::optional<double> case_metric(const std::string& metric, const std::string& case_name,
                                  const std::map<std::string, CaseData>& cases) {
    const metrics::CaseLookup lookup = [&](const std::string& n) -> const metrics::CaseView* {
        const auto it = cases.find(n);
        return it == cases.end() ? nullptr : it->second.view();
    };
    if (metrics::find(metric)) return metrics::value(metric, case_name, lookup);
    const auto twin = case_name.size() > 5 && case_name.rfind("-free") == case_name.size() - 5
                          ? case_name.substr(0, case_name.size() - 5) + "-baffle"
                          : case_name.substr(0, case_name.rfind('-') + 1) + "free";
    for (const std::string& n : {case_name, twin})
        if (const auto it = cases.find(n); it != cases.end())
            if (const auto v = it->second.get(metric)) return v;
    return std::nullopt;
}

namespace {

std::vector<std::string> expand_cases(const std::string& text, std::string& unknown) {
    std::vector<std::string> out;
    std::string s = text;
    for (auto& c : s)
        if (c == ';' || c == ',' || c == '|' || c == '\t') c = ' ';
    std::istringstream in(s);
    std::string tok;
    while (in >> tok) {
        if (tok == "model") continue;  // an equation property: no case needed
        if (tok == "all" || tok.rfind("all-", 0) == 0) {
            bool any = false;
            for (const auto& c : catalog()) {
                const bool hit = tok == "all" || tok == "all-" + c.family + "-" + c.variant ||
                                 tok == "all-" + c.family || tok == "all-" + c.variant;
                if (hit && std::find(out.begin(), out.end(), c.name()) == out.end()) {
                    out.push_back(c.name());
                    any = true;
                }
            }
            if (!any) unknown += (unknown.empty() ? "" : ", ") + tok;
            continue;
        }
        if (tok.find('*') != std::string::npos) {
            std::string re;
            for (char c : tok) {
                if (c == '*')
                    re += ".*";
                else if (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_')
                    re += c;
                else {
                    re += '\\';
                    re += c;
                }
            }
            const std::regex rx(re);
            bool any = false;
            for (const auto& c : catalog()) {
                for (const std::string& cand : {c.name(), c.stem()}) {
                    if (std::regex_match(cand, rx) &&
                        std::find(out.begin(), out.end(), cand) == out.end()) {
                        out.push_back(cand);
                        any = true;
                    }
                }
            }
            if (!any) unknown += (unknown.empty() ? "" : ", ") + tok;
        } else {
            bool known = parse_case(tok).has_value();
            for (const auto& c : catalog()) known = known || c.stem() == tok;
            if (!known) unknown += (unknown.empty() ? "" : ", ") + tok;
            out.push_back(tok);
        }
    }
    return out;
}

bool known_metric(const std::string& m) {
    static const std::vector<std::string> derived = {"R2_over_R1_force",
                                                     "force_attenuation_R2",
                                                     "dE_d_pp_baffle_minus_free",
                                                     "dE_d_pf_baffle_minus_free",
                                                     "runup_ratio_R1",
                                                     "runup_ratio_R1_fro",
                                                     "alpha_dyn_R1",
                                                     "alpha_dyn_over_armanini",
                                                     "N_Fr_prime_over_N_Fr",
                                                     "dynamic_share_R1_at_peak",
                                                     "share_d8_R1_at_peak",
                                                     "raw_over_smoothed_R1",
                                                     "E_k_max_drop_free_minus_baffle",
                                                     "dE_d_pf_free_minus_baffle",
                                                     "E_d_pb_peak_frac",
                                                     "dynamic_share_R1_impulse"};
    if (m.rfind("ts_", 0) == 0) return true;
    static const std::vector<std::string> summary = {"u_f_max",
                                                     "h_f_max",
                                                     "phi_f_at_max",
                                                     "N_Fr",
                                                     "h_f_fro",
                                                     "N_Fr_prime",
                                                     "F_R1_peak",
                                                     "F_R2_peak",
                                                     "F_R1_peak_raw",
                                                     "F_R2_peak_raw",
                                                     "runup_R1_max",
                                                     "runup_R2_max",
                                                     "static_share_R1_at_peak",
                                                     "share_d16_R1_at_peak",
                                                     "E_k_max_frac",
                                                     "E_d_pp_final_frac",
                                                     "E_d_pf_final_frac",
                                                     "E_d_pb_final_frac",
                                                     "E_r_final_frac",
                                                     "psi_e",
                                                     "psi_m",
                                                     "t_runup_start",
                                                     "t_runup_peak"};
    return std::find(derived.begin(), derived.end(), m) != derived.end() ||
           std::find(summary.begin(), summary.end(), m) != summary.end();
}

double kendall_tau(const std::vector<double>& x, const std::vector<double>& y) {
    double conc = 0, disc = 0;
    for (size_t i = 0; i < x.size(); ++i)
        for (size_t j = i + 1; j < x.size(); ++j) {
            const double s = (x[j] - x[i]) * (y[j] - y[i]);
            if (s > 0) ++conc;
            if (s < 0) ++disc;
        }
    const double n = conc + disc;
    return n > 0 ? (conc - disc) / n : 0.0;
}

}  // namespace

std::vector<Row> claim_rows(const std::vector<std::map<std::string, std::string>>& claims,
                            const std::map<std::string, CaseData>& cases,
                            const std::vector<std::map<std::string, std::string>>& tolerances,
                            const FitSummary* fit) {
    std::vector<Row> out;
    for (const auto& c : claims) {
        Row row;
        row.group = "Claims";
        row.source = field(c, "source");
        const std::string id = field(c, "id"), metric_text = field(c, "metric");
        const std::string cmp = field(c, "comparison");
        row.key = id + " " + metric_text;
        row.unit = field(c, "unit");
        row.note = field(c, "statement");
        std::string unknown;
        const auto names = expand_cases(field(c, "cases"), unknown);
        row.case_name = field(c, "cases");
        row.published = parse_num(field(c, "published"));
        const auto lower = parse_num(field(c, "lower")), upper = parse_num(field(c, "upper"));
        auto not_run = [&](const std::string& why) {
            row.status = "not run";
            row.note = why + (row.note.empty() ? "" : " — " + row.note);
            out.push_back(row);
        };

        // The acceptance test for one value: a bound pair [lo, hi] (either may be open).
        double lo = -INFINITY, hi = INFINITY;
        std::optional<double> rel;
        bool band_ok = true;
        if (cmp == "approx") {
            if (lower && upper) {
                lo = *lower;
                hi = *upper;
                row.tolerance = "[" + num(lo) + ", " + num(hi) + "]";
                if (row.published)
                    row.tolerance_value = std::max(hi - *row.published, *row.published - lo);
            } else if (row.published) {
                Tolerance t = find_tolerance(tolerances, row.source, metric_text);
                const double p = *row.published;
                double w = 0;
                if (t.relative >= 0) {
                    w = std::max(w, t.relative * std::fabs(p));
                    rel = t.relative;
                }
                if (t.absolute >= 0) w = std::max(w, t.absolute);
                lo = p - w;
                hi = p + w;
                row.tolerance = t.found ? (rel ? "±" + num(100 * *rel) + " % rel" : "±" + num(w))
                                        : "exact (no tolerance row)";
                row.tolerance_value = rel ? *rel : w;
            } else {
                band_ok = false;
            }
        } else if (cmp == "less_than") {
            auto b = upper ? upper : row.published;
            if (b) {
                hi = *b;
                row.tolerance = "< " + num(hi);
            } else
                band_ok = false;
        } else if (cmp == "greater_than") {
            auto b = lower ? lower : row.published;
            if (b) {
                lo = *b;
                row.tolerance = "> " + num(lo);
            } else
                band_ok = false;
        } else if (cmp == "range") {
            if (lower || upper) {
                if (lower) lo = *lower;
                if (upper) hi = *upper;
                row.tolerance =
                    "[" + (lower ? num(lo) : "-inf") + ", " + (upper ? num(hi) : "inf") + "]";
            } else
                band_ok = false;
        } else if (cmp != "trend") {
            not_run("unknown comparison '" + cmp + "'");
            continue;
        }
        if (!band_ok) {
            not_run("claim gives no bound to compare with");
            continue;
        }
        if (!unknown.empty()) {
            not_run("unknown case(s) " + unknown);
            continue;
        }
        if (auto ev = special_claim_metric(metric_text, cmp, names, cases, tolerances, fit)) {
            if (ev->missing) {
                not_run(std::to_string(ev->missing) +
                        " needed case(s)/quantities not available (e.g. " + ev->first_missing +
                        ")");
                continue;
            }
            if (cmp == "trend") {
                if (!ev->trend_pass) {
                    not_run("trend not computable from the cases run");
                    continue;
                }
                row.ours = ev->shown;
                row.status = *ev->trend_pass ? "pass" : "fail";
                row.tolerance = "trend (see how_compared)";
                row.note = ev->detail + (row.note.empty() ? "" : " — " + row.note);
                out.push_back(row);
                continue;
            }
            if (ev->values.empty()) {
                not_run("metric not computable from the cases run");
                continue;
            }
            double worst = ev->values[0], worst_margin = INFINITY;
            for (double v : ev->values) {
                const double margin = std::min(v - lo, hi - v);
                if (margin < worst_margin) worst_margin = margin, worst = v;
            }
            row.ours = worst;
            const bool strict = cmp == "less_than" || cmp == "greater_than";
            row.status = (strict ? worst_margin > 0 : worst_margin >= 0) ? "pass" : "fail";
            if (cmp == "approx" && row.published) row.difference = worst - *row.published;
            if (ev->values.size() > 1)
                row.note =
                    "worst of " + std::to_string(ev->values.size()) + " values — " + row.note;
            out.push_back(row);
            continue;
        }
        if (names.empty()) {
            not_run(field(c, "cases") == "model" ? "model property: not evaluated by the report"
                                                 : "claim lists no cases");
            continue;
        }
        const std::string mt = claim_metric_alias(metric_text);

        if (cmp == "trend") {
            std::string y = mt, x;
            if (auto p = y.find(" vs "); p != std::string::npos) {
                x = trim(y.substr(p + 4));
                y = trim(y.substr(0, p));
            }
            if (x.empty()) {
                // A bare metric would be ordered by the listing alone: not a trend we can judge.
                not_run("trend statement not evaluated automatically (see how_compared)");
                continue;
            }
            if (!known_metric(y) || !known_metric(x)) {
                not_run("metric not supported yet");
                continue;
            }
            std::vector<double> xs, ys;
            bool missing = false;
            for (size_t i = 0; i < names.size(); ++i) {
                auto yv = case_metric(y, names[i], cases);
                auto xv = case_metric(x, names[i], cases);
                if (!yv || !xv) {
                    missing = true;
                    break;
                }
                xs.push_back(*xv);
                ys.push_back(*yv);
            }
            if (missing || xs.size() < 2) {
                not_run("case(s) not run");
                continue;
            }
            const double dir = row.published && *row.published < 0 ? -1.0 : 1.0;
            const double tau = kendall_tau(xs, ys);
            row.ours = tau;
            row.published = dir;
            row.difference = std::nullopt;
            const double need = lower ? *lower : 1.0;
            row.tolerance = "direction×tau >= " + num(need);
            row.tolerance_value = need;
            row.status = dir * tau >= need - 1e-12 ? "pass" : "fail";
            out.push_back(row);
            continue;
        }

        // Aggregated or per-case metrics.
        std::string agg, m = mt;
        if (auto p = m.find(':'); p != std::string::npos) {
            agg = m.substr(0, p);
            m = trim(m.substr(p + 1));
        }
        if (!known_metric(m) || !(agg.empty() || agg == "ratio" || agg == "diff" || agg == "max" ||
                                  agg == "min" || agg == "mean")) {
            not_run("metric not supported yet");
            continue;
        }
        std::vector<double> vals;
        size_t missing = 0;
        std::string first_missing;
        for (const auto& n : names) {
            auto v = case_metric(m, n, cases);
            if (!v) {
                if (!missing++) first_missing = n;
                continue;
            }
            vals.push_back(*v);
        }
        if (missing) {
            not_run(std::to_string(missing) + " of " + std::to_string(names.size()) +
                    " case(s) not run or without the quantity (e.g. " + first_missing + ")");
            continue;
        }
        if ((agg == "ratio" || agg == "diff") && vals.size() != 2) {
            not_run(agg + ": needs exactly two cases");
            continue;
        }
        if (agg == "ratio") {
            if (vals[1] == 0) {
                not_run("ratio: zero denominator");
                continue;
            }
            vals = {vals[0] / vals[1]};
        } else if (agg == "diff") {
            vals = {vals[0] - vals[1]};
        } else if (agg == "max") {
            vals = {*std::max_element(vals.begin(), vals.end())};
        } else if (agg == "min") {
            vals = {*std::min_element(vals.begin(), vals.end())};
        } else if (agg == "mean") {
            double s = 0;
            for (double v : vals) s += v;
            vals = {s / vals.size()};
        }
        // Every value must lie within [lo, hi]; show the worst (smallest margin).
        double worst = vals[0], worst_margin = INFINITY;
        for (double v : vals) {
            const double margin = std::min(v - lo, hi - v);
            if (margin < worst_margin) {
                worst_margin = margin;
                worst = v;
            }
        }
        row.ours = worst;
        const bool strict = cmp == "less_than" || cmp == "greater_than";
        row.status = (strict ? worst_margin > 0 : worst_margin >= 0) ? "pass" : "fail";
        if (cmp == "approx" && row.published) {
            row.difference = rel && *row.published != 0
                                 ? (worst - *row.published) / std::fabs(*row.published)
                                 : worst - *row.published;
        }
        if (vals.size() > 1)
            row.note = "worst of " + std::to_string(vals.size()) + " cases — " + row.note;
        out.push_back(row);
    }
    return out;
}

}  // namespace bb::report
