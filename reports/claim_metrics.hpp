#pragma once
// The metrics of reference_tables/claims.csv: named evaluators (claim_metric_docs()) for the
// claims that need more than one summary value, and the generic forms (a per-case metric of
// case_metric(), its aggregates, `<y> vs <x>` trends). Every evaluator says what it could not get:
// a case without a complete result (not run), a quantity absent or NaN (no data), or a claim it
// cannot judge (not judged); claim_rows() turns that into the row's status, so a NaN never passes.
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "model.hpp"
#include "report.hpp"

namespace bb::report {

using Cases = std::map<std::string, CaseData>;
using Records = std::vector<std::map<std::string, std::string>>;

// One claims.csv row as the evaluators see it.
struct ClaimInput {
    std::string metric, comparison;  // as written in claims.csv
    std::vector<std::string> names;  // the expanded `cases`
    const Cases& cases;
    const Records& tolerances;
    const FitSummary* fit = nullptr;     // read fit.json, may be null
    std::string published_text;          // the `published` cell as printed
    std::optional<double> published;     // the cell as a number
    std::optional<double> lower, upper;  // the `lower` / `upper` cells
};

struct ClaimEval {
    std::vector<double> values;     // each must satisfy the claim's bound
    std::optional<bool> verdict;    // a criterion the evaluator judged itself (trends, and the
                                    // extra conditions of some bounded claims)
    std::optional<double> shown;    // the value shown when there are no values
    std::string detail;             // what was computed, for the row's note
    std::set<std::string> not_run;  // cases without a complete result
    std::set<std::string> no_data;  // "case: quantity" absent or NaN (or a model value NaN)
    std::string not_judged;         // non-empty: why the claim is not judged
    bool model = false;             // a property of the analytical model alone
    // A band the evaluator derived (refit claims: published ± half_width, from our fit's
    // standard error and the printed digits), and how it was derived.
    std::optional<double> half_width;
    std::string band;
};

// claims.csv metric name -> the name case_metric() knows (identity when not aliased).
std::string claim_metric_alias(const std::string& metric);

// nullopt: not a named metric (the caller uses case_metric / aggregates / trends).
std::optional<ClaimEval> special_claim_metric(const ClaimInput& in);

// The generic forms: `<m>`, `ratio:`/`diff:`/`max:`/`min:`/`mean:<m>` over the listed cases,
// and for `trend` `<y> vs <x>` (Kendall tau, in `shown`; the caller judges it).
ClaimEval generic_claim_metric(const ClaimInput& in);

// Whether `metric` says what was run rather than what the runs found (case_count): its row goes
// to kRunConditionGroup, never counted with the claims.
bool is_run_condition(const std::string& metric);

// Whether case_metric() knows `m` (compare.cpp, beside case_metric).
bool known_metric(const std::string& m);

const std::vector<std::pair<std::string, std::string>>& claim_metric_docs();

// ---- statistics used by the evaluators (exposed for the tests) ------------------------------

// Kendall tau-a of y against x (0 when every pair ties).
double kendall_tau(const std::vector<double>& x, const std::vector<double>& y);
// Spearman rank correlation (ties take the mean rank); NaN when a rank set is constant.
double spearman(const std::vector<double>& x, const std::vector<double>& y);

// Ordinary least squares y = a + b x with the usual standard errors
// (s^2 = SSR/(n-2), se_b = s/sqrt(Sxx), se_a = s sqrt(1/n + mean(x)^2/Sxx)) and R^2.
struct LineFit {
    double a = NAN, b = NAN, se_a = NAN, se_b = NAN, r2 = NAN;
    int n = 0, dof = 0;
};
LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y);

// The two-sided 95 % quantile of Student's t with `dof` degrees of freedom (dof >= 1).
double student_t95(int dof);

}  // namespace bb::report
