// Comparison rows of Tables 3–8, judged against the tolerances written in tolerances.csv (never
// widened here), and the per-case metrics the claims use (case_metric). The claims themselves are
// judged in claim_rows.cpp.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "claim_metrics.hpp"
#include "io/error.hpp"
#include "jet_model.hpp"
#include "reference_tables.hpp"
#include "registry.hpp"
#include "report.hpp"
#include "text.hpp"

namespace bb::report {

namespace {

using text::field;
using text::num;
using text::parse_num;

bool is_wild(const std::string& s) { return s.empty() || s == "*"; }

}  // namespace

void Counts::add(const std::string& word) {
    const std::pair<const char*, int*> slots[] = {{status::kPass, &pass},
                                                  {status::kFail, &fail},
                                                  {status::kNotRun, &not_run},
                                                  {status::kNoData, &no_data},
                                                  {status::kNotJudged, &not_judged},
                                                  {status::kHolds, &holds},
                                                  {status::kDoesNotHold, &does_not_hold}};
    for (const auto& [w, slot] : slots)
        if (word == w) {
            ++*slot;
            return;
        }
    throw std::logic_error("comparison row with an unknown status '" + word + "'");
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
    row.tolerance_reason = tol.reason;
    if (!row.ours || !row.published || !std::isfinite(*row.ours) ||
        !std::isfinite(*row.published)) {
        // Nothing to compare: never a pass (a NaN difference would compare false both ways).
        row.status = status::kNoData;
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
    row.status = ok ? status::kPass : status::kFail;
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
            row.quantity = r.quantity + (r.row.empty() ? "" : " " + r.row);
            row.unit = r.unit;
            row.published = r.value;
            row.metric = key;
            row.published_step = r.printed_step;
            const Tolerance tol = find_tolerance(tolerances, r.source, r.quantity);
            auto it = cases.find(row.case_name);
            if (it != cases.end() && it->second.ok()) row.ours = it->second.get(key);
            if (!row.ours) {
                // Not run (no complete case) or no data (the case ran, the value is absent or
                // NaN): still show the tolerance that would apply.
                Row tmp = row;
                tmp.ours = r.value;
                judge(tmp, tol);
                row.tolerance = tmp.tolerance;
                row.tolerance_value = tmp.tolerance_value;
                row.tolerance_reason = tmp.tolerance_reason;
                row.status = status::kNotRun;
                if (it == cases.end()) {
                    row.note = "case not in catalog";
                } else if (!it->second.ok()) {
                    row.note = it->second.state + ": " + it->second.detail;
                } else {
                    row.status = status::kNoData;
                    row.note = "summary/" + key + " absent or NaN";
                }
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
        return it == cases.end() ? nullptr : it->second.view(n);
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

}  // namespace bb::report
