// Every row of claims.csv, judged: the claim's cases expanded, its band built from its own
// lower/upper (or tolerances.csv), its metric evaluated (claim_metrics.cpp), and the status
// decided. A status is earned: a missing case is `not run`, a missing or NaN quantity `no data`,
// a claim with no criterion `not judged`; a property of the model alone goes to its own group.
#include <algorithm>
#include <cmath>
#include <regex>
#include <sstream>

#include "catalog.hpp"
#include "claim_metrics.hpp"
#include "noise.hpp"
#include "report.hpp"
#include "text.hpp"

namespace bb::report {

namespace {

using text::field;
using text::num;
using text::parse_num;

void add_unknown(std::string& unknown, const std::string& tok) {
    unknown += (unknown.empty() ? "" : ", ") + tok;
}

// Catalog names matching a token with `*` wildcards (names and stems).
bool expand_wildcard(const std::string& tok, std::vector<std::string>& out) {
    std::string re;
    for (char c : tok) {
        if (c == '*')
            re += ".*";
        else if (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_')
            re += c;
        else
            re += std::string("\\") + c;
    }
    const std::regex rx(re);
    bool any = false;
    for (const auto& c : catalog())
        for (const std::string& cand : {c.name(), c.stem()})
            if (std::regex_match(cand, rx) &&
                std::find(out.begin(), out.end(), cand) == out.end()) {
                out.push_back(cand);
                any = true;
            }
    return any;
}

// The `cases` cell as case names: group words (all, all-mono-baffle, ...), wildcards, names.
std::vector<std::string> expand_cases(const std::string& text, std::string& unknown) {
    std::vector<std::string> out;
    std::string s = text;
    for (auto& c : s)
        if (c == ';' || c == ',' || c == '|' || c == '\t') c = ' ';
    std::istringstream in(s);
    for (std::string tok; in >> tok;) {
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
            if (!any) add_unknown(unknown, tok);
        } else if (tok.find('*') != std::string::npos) {
            if (!expand_wildcard(tok, out)) add_unknown(unknown, tok);
        } else {
            bool known = parse_case(tok).has_value();
            for (const auto& c : catalog()) known = known || c.stem() == tok;
            if (!known) add_unknown(unknown, tok);
            out.push_back(tok);
        }
    }
    return out;
}

// The acceptance band of one value: [lo, hi] (either may be open; strict for less/greater).
struct Bound {
    double lo = -INFINITY, hi = INFINITY;
    bool strict = false;
    bool relative = false;  // difference shown relative (tolerances.csv gave a relative part)
    std::string missing;    // non-empty: no band (the reason)
};

Bound claim_bound(const std::map<std::string, std::string>& c, Row& row, const Records& tol) {
    Bound b;
    const std::string cmp = field(c, "comparison");
    const auto lower = parse_num(field(c, "lower")), upper = parse_num(field(c, "upper"));
    const auto& pub = row.published;
    if (cmp == "approx" && lower && upper) {
        b.lo = *lower, b.hi = *upper;
        row.tolerance = "[" + num(b.lo) + ", " + num(b.hi) + "]";
        if (pub) row.tolerance_value = std::max(b.hi - *pub, *pub - b.lo);
    } else if (cmp == "approx" && pub) {
        const Tolerance t = find_tolerance(tol, row.source, field(c, "metric"));
        if (!t.found) {
            b.missing = "approx claim without lower/upper and without a tolerances.csv row";
            return b;
        }
        const double w = std::max(t.relative >= 0 ? t.relative * std::fabs(*pub) : 0.0,
                                  t.absolute >= 0 ? t.absolute : 0.0);
        b.lo = *pub - w, b.hi = *pub + w, b.relative = t.relative >= 0;
        row.tolerance = b.relative ? "±" + num(100 * t.relative) + " % rel" : "±" + num(w);
        row.tolerance_value = b.relative ? t.relative : w;
        if (row.tolerance_reason.empty()) row.tolerance_reason = t.reason;
    } else if (cmp == "less_than" && (upper || pub)) {
        b.hi = upper ? *upper : *pub, b.strict = true;
        row.tolerance = "< " + num(b.hi);
    } else if (cmp == "greater_than" && (lower || pub)) {
        b.lo = lower ? *lower : *pub, b.strict = true;
        row.tolerance = "> " + num(b.lo);
    } else if (cmp == "range" && (lower || upper)) {
        if (lower) b.lo = *lower;
        if (upper) b.hi = *upper;
        row.tolerance =
            "[" + (lower ? num(b.lo) : "-inf") + ", " + (upper ? num(b.hi) : "inf") + "]";
    } else if (cmp == "noise_approx" && pub &&
               text::half_unit_of_last_digit(field(c, "published"))) {
        row.tolerance = "± 2 σ_d (noise model, per case)";
    } else if (cmp == "noise_less_than" && upper) {
        b.hi = *upper;
        row.tolerance = "< " + num(b.hi) + " × (1 + 2 σ) (noise model, per case)";
    } else if (cmp == "noise_approx" || cmp == "noise_less_than") {
        b.missing = cmp == "noise_approx" ? "noise_approx claim without one printed number"
                                          : "noise_less_than claim without an upper bound";
    } else if (cmp == "trend" || cmp == "none") {
        row.tolerance = cmp == "trend" ? "trend (see how_compared)" : "shown, not judged";
    } else if (cmp == "refit") {
        if (!pub) b.missing = "refit claim without one published coefficient";
    } else if (cmp == "approx" || cmp == "less_than" || cmp == "greater_than" || cmp == "range") {
        b.missing = "claim gives no bound to compare with";
    } else {
        b.missing = "unknown comparison '" + cmp + "'";
    }
    return b;
}

void set_status(Row& row, const char* status, const std::string& why) {
    row.status = status;
    if (!why.empty()) row.note = why + (row.note.empty() ? "" : " — " + row.note);
}

std::string listing(const std::set<std::string>& s) {
    std::string o = std::to_string(s.size()) + " (";
    size_t k = 0;
    for (const auto& x : s) {
        if (k++ == 3) {
            o += ", ...";
            break;
        }
        o += (k > 1 ? ", " : "") + x;
    }
    return o + ")";
}

// A property of the model alone: holds / does not hold, in its own group.
void settle_model(Row& row, const ClaimEval& e) {
    row.group = kModelGroup;
    row.ours = e.shown;
    if (!e.not_judged.empty()) return set_status(row, status::kNotJudged, e.not_judged);
    if (!e.no_data.empty() || !e.verdict)
        return set_status(row, status::kNoData, "model value not computable " + listing(e.no_data));
    set_status(row, *e.verdict ? status::kHolds : status::kDoesNotHold, e.detail);
}

// Judge the evaluated values against the band: pass only on finite values inside it (and the
// evaluator's own criterion, where it has one).
void settle(Row& row, const ClaimEval& e, Bound b, const std::string& cmp) {
    if (e.model) return settle_model(row, e);
    if (!e.not_judged.empty()) return set_status(row, status::kNotJudged, e.not_judged);
    if (!e.not_run.empty())
        return set_status(row, status::kNotRun, "not run: " + listing(e.not_run));
    if (!e.no_data.empty())
        return set_status(row, status::kNoData, "no data: " + listing(e.no_data));
    const bool all_finite =
        std::all_of(e.values.begin(), e.values.end(), [](double v) { return std::isfinite(v); });
    if (!all_finite || (e.values.empty() && !e.verdict))
        return set_status(row, status::kNoData, "nothing computable from the cases run");
    if (cmp == "refit") {
        if (!e.half_width) return set_status(row, status::kNoData, "refit gave no band");
        b.lo = *row.published - *e.half_width, b.hi = *row.published + *e.half_width;
        row.tolerance = e.band;
        row.tolerance_value = *e.half_width;
    }
    // The value closest to (or farthest beyond) an end of the band is the one shown.
    double worst_margin = INFINITY;
    std::optional<double> worst;
    for (double v : e.values) {
        const double margin = std::min(v - b.lo, b.hi - v);
        if (!worst || margin < worst_margin) worst_margin = margin, worst = v;
    }
    row.ours = worst ? worst : e.shown;
    if (row.published && row.ours && (cmp == "approx" || cmp == "refit"))
        row.difference = b.relative && *row.published != 0
                             ? (*row.ours - *row.published) / std::fabs(*row.published)
                             : *row.ours - *row.published;
    const bool in_band = e.values.empty() || (b.strict ? worst_margin > 0 : worst_margin >= 0);
    const bool verdict = !e.verdict || *e.verdict;
    std::string why = e.detail;
    if (e.values.size() > 1)
        why = "worst of " + std::to_string(e.values.size()) + " values" +
              (why.empty() ? "" : "; " + why);
    set_status(row, in_band && verdict ? status::kPass : status::kFail, why);
}

// A band from our measured scatter (reports/README.md, "Claims judged against our noise"): σ of
// one run for the claim's metric at each case's mean diameter and slope (noise.hpp). noise_approx:
// the published number is one run of the paper's, so |ours − published| ≤ 2 σ_d |published| with
// σ_d = √(2σ² + (u/√12/|published|)²), u the printed unit (the rule of the table cells' noise
// verdict); noise_less_than: a bound the paper states, so ours < upper (1 + 2σ), one run's scatter.
void settle_noise(Row& row, const ClaimEval& e, const ClaimInput& in, const noise::Model* model) {
    if (!e.not_judged.empty()) return set_status(row, status::kNotJudged, e.not_judged);
    if (!e.not_run.empty())
        return set_status(row, status::kNotRun, "not run: " + listing(e.not_run));
    if (!e.no_data.empty())
        return set_status(row, status::kNoData, "no data: " + listing(e.no_data));
    if (e.values.size() != in.names.size() || e.values.empty())
        return set_status(row, status::kNotJudged,
                          "a noise band needs one value per listed case (no aggregate)");
    const std::string metric = claim_metric_alias(in.metric);
    const bool approx = in.comparison == "noise_approx";
    const double unit = approx ? 2 * *text::half_unit_of_last_digit(in.published_text) : 0.0;
    double worst_margin = INFINITY, worst_half = NAN;
    std::optional<double> worst;
    for (size_t i = 0; i < in.names.size(); ++i) {
        const std::string& name = in.names[i];
        const auto spec = parse_case(name);
        const noise::MetricNoise* mn = model && spec ? model->find(spec->variant, metric) : nullptr;
        if (!mn)
            return set_status(
                row, status::kNotJudged,
                "no noise model for " + metric + (spec ? " (" + spec->variant + ")" : ""));
        const exp::Case& c = exp::find_case(name);
        const double sigma = mn->sigma_for(c.mean_diameter(), c.slope_deg);
        const double v = e.values[i];
        double half, margin;
        if (approx) {
            const double pub = std::fabs(*in.published);
            const double round_rel = unit / std::sqrt(12.0) / pub;
            half = 2 * std::sqrt(2 * sigma * sigma + round_rel * round_rel) * pub;
            margin = half - std::fabs(v - *in.published);
        } else {
            half = 2 * sigma * *in.upper;
            margin = *in.upper + half - v;
        }
        if (!std::isfinite(margin))
            return set_status(row, status::kNoData, name + ": band not computable");
        if (!worst || margin < worst_margin) worst_margin = margin, worst = v, worst_half = half;
    }
    row.ours = worst;
    if (approx) {
        row.difference = (*worst - *in.published) / std::fabs(*in.published);
        row.tolerance_value = worst_half;
        row.tolerance = "± " + num(worst_half) + " (2 σ_d, noise model)";
    }
    const bool in_band = approx ? worst_margin >= 0 : worst_margin > 0;
    std::string why = std::string(approx ? "band ± " : "bound + ") + num(worst_half) +
                      " for the worst case (2 σ" + (approx ? "_d" : "") + " of " + metric + ")";
    if (e.values.size() > 1)
        why = "worst of " + std::to_string(e.values.size()) + " values; " + why;
    set_status(row, in_band ? status::kPass : status::kFail, why);
}

}  // namespace

std::vector<Row> claim_rows(const std::vector<std::map<std::string, std::string>>& claims,
                            const std::map<std::string, CaseData>& cases,
                            const std::vector<std::map<std::string, std::string>>& tolerances,
                            const FitSummary* fit, const noise::Model* noise) {
    std::vector<Row> out;
    for (const auto& c : claims) {
        Row row;
        row.group = field(c, "cases") == "model"           ? kModelGroup
                    : is_run_condition(field(c, "metric")) ? kRunConditionGroup
                                                           : "Claims";
        row.source = field(c, "source");
        const std::string cmp = field(c, "comparison");
        row.key = field(c, "id") + " " + field(c, "metric");
        row.unit = field(c, "unit");
        row.note = field(c, "statement");
        row.case_name = field(c, "cases");
        row.published = parse_num(field(c, "published"));
        row.tolerance_reason = field(c, "tolerance_reason");
        std::string unknown;
        ClaimInput in{field(c, "metric"),
                      cmp,
                      expand_cases(field(c, "cases"), unknown),
                      cases,
                      tolerances,
                      fit,
                      field(c, "published"),
                      row.published,
                      parse_num(field(c, "lower")),
                      parse_num(field(c, "upper"))};
        const Bound b = claim_bound(c, row, tolerances);
        if (!b.missing.empty() || !unknown.empty()) {
            set_status(row, status::kNotJudged,
                       !b.missing.empty() ? b.missing : "unknown case(s) " + unknown);
            out.push_back(row);
            continue;
        }
        const bool by_noise = cmp == "noise_approx" || cmp == "noise_less_than";
        if (by_noise) in.comparison = cmp == "noise_approx" ? "approx" : "less_than";
        std::optional<ClaimEval> e = special_claim_metric(in);
        if (!e) e = generic_claim_metric(in);
        if (by_noise) {
            in.comparison = cmp;
            settle_noise(row, *e, in, noise);
        } else if (cmp == "none" && !e->model) {
            // Shown for the reader; the claim has no criterion the report could judge.
            row.ours = e->values.empty()
                           ? e->shown
                           : std::optional(*std::min_element(e->values.begin(), e->values.end()));
            set_status(row, status::kNotJudged,
                       "shown, not judged (why: the band's reason)" +
                           (e->detail.empty() ? "" : "; " + e->detail));
        } else if (row.group == kModelGroup) {
            e->model = true;
            settle(row, *e, b, cmp);
        } else {
            settle(row, *e, b, cmp);
        }
        out.push_back(row);
    }
    return out;
}

}  // namespace bb::report
