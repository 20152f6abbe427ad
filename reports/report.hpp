#pragma once
// The comparison report: reads results/<case>.h5, results/fit.json and reference_tables/, and
// writes <out>/index.html (self-contained), <out>/report.md and <out>/diff.json.
// It only reads files; it never runs a simulation.
//
// Status of a comparison row (namespace `status` below):
//   pass / fail   our simulations against a published number or stated criterion, within / outside
//                 the band of tolerances.csv / claims.csv (used as written, never widened here);
//   not run       a case the row needs has no complete results file (missing, .part, complete != 1,
//                 unreadable), or the fit it needs was not made from our runs;
//   no data       the cases ran but a quantity the row needs is absent or NaN;
//   not judged    the claim gives nothing the report can judge (no criterion, an identity, a
//                 metric not supported);
//   holds / does not hold   a property of the analytical model alone (group "Model properties"),
//                 never counted with the simulation groups.
// A claim about what was run (group "Run conditions") reads pass / fail / not run, and is never
// counted with the claims or overall either.
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace bb::results {
class File;
}
namespace bb::metrics {
class CaseView;
}

namespace bb::report {

struct Options {
    std::string results_dir = "results";
    std::string out_dir = "reports/out";
    std::string reference_dir;  // empty: bb::ref::reference_dir() (env, then the source tree)
    std::string fit_file;       // empty: <results_dir>/fit.json
    bool plots = true;          // run reports/plots.py (needs matplotlib + h5py)
    std::string python;         // empty: $BB_PYTHON, else /usr/bin/python3 if present, else python3
    std::string plots_script;   // empty: $BB_PLOTS_SCRIPT, else reports/plots.py of the source tree
    // Committed trade-study copies, read for the cases <results_dir>/tradeoff/ lacks.
    // Empty: experiments/tradeoff of the source tree.
    std::string committed_tradeoff_dir;
    // The noise model (noise.hpp) for the second verdict. Empty: experiments/noise/
    // noise_model.json of the source tree when it exists; "none": no noise verdict.
    std::string noise_file;
    // The error budget (budget.hpp) for "Why we differ across the envelope". Empty:
    // experiments/budget/budget.json of the source tree when it exists; "none": no section.
    std::string budget_file;
};

// ---- results files ---------------------------------------------------------------------------

struct CaseSpec {
    std::string family;      // mono | bi
    double diameter_mm = 0;  // mono
    std::string psd;         // PSD1..PSD6 (bi)
    double slope_deg = 0;
    std::string variant;       // baffle | free
    std::string stem() const;  // e.g. mono-d12.5-a35, bi-psd3-a45
    std::string name() const { return stem() + "-" + variant; }
};

// The paper's 96 cases in catalog order (mono by diameter then slope, then bi).
const std::vector<CaseSpec>& catalog();
std::optional<CaseSpec> parse_case(const std::string& name);

class Folder;  // the results files of one folder, opened on demand (cases.cpp)

// One case's results file as the report reads it (the typed reader of results_file.hpp).
struct CaseData {
    std::string name, path;
    // ok | missing | partial (.part only) | incomplete (complete != 1) | unreadable |
    // old format (re-run) | wrong case (the file holds another case: renamed) | corrupt (its
    // data do not match its checksum)
    std::string state = "missing";
    std::string detail;
    std::map<std::string, double> summary;       // /summary: the case metrics the run stored
    std::map<std::string, double> root_numbers;  // numeric run attributes
    std::map<std::string, std::string> root_strings;
    std::shared_ptr<const results::File> file;  // the checked file (state ok)
    bool ok() const { return state == "ok"; }
    // A metric of THIS case by the registry (bafflebench metrics): the stored value, else the
    // registry's reduction of the stored series; a pair metric (alpha_dyn_R1, psi_e, ...) with
    // its twin read from the same folder. Aliases (claims.csv's names) are accepted; a key the
    // registry does not know is looked up in /summary as stored. nullopt when not finite.
    std::optional<double> get(const std::string& key) const;
    // The registry's view of this case: the file, or (for a CaseData made in memory, without
    // a file) its `summary` as stored values. nullptr unless ok() and a catalog case; `as` names
    // the case when `name` was left empty.
    const metrics::CaseView* view(const std::string& as = "") const;
    mutable std::shared_ptr<Folder> siblings;  // the folder's other files, for pair metrics
    mutable std::shared_ptr<const metrics::CaseView> memory;
    mutable std::map<std::string, double> memory_of;  // the summary `memory` was built from
};

CaseData read_case(const std::string& results_dir, const std::string& name);

// ---- tolerances and comparison rows ----------------------------------------------------------

struct Tolerance {
    double relative = -1;  // < 0: not given
    double absolute = -1;
    std::string reason;
    bool found = false;
};

// tolerances.csv lookup: exact (source, quantity), then (source, * or empty), then (*, quantity).
Tolerance find_tolerance(const std::vector<std::map<std::string, std::string>>& tolerances,
                         const std::string& source, const std::string& quantity);

namespace status {
inline constexpr const char* kPass = "pass";
inline constexpr const char* kFail = "fail";
inline constexpr const char* kNotRun = "not run";
inline constexpr const char* kNoData = "no data";
inline constexpr const char* kNotJudged = "not judged";
inline constexpr const char* kHolds = "holds";
inline constexpr const char* kDoesNotHold = "does not hold";
}  // namespace status

// The group of the claims that are properties of the analytical model alone.
inline constexpr const char* kModelGroup = "Model properties";
// The group of the claims that say what was run (setup_case_count: every case has a result), not
// what the runs found: shown with the run conditions, never counted with the claims.
inline constexpr const char* kRunConditionGroup = "Run conditions";

struct Row {
    std::string source, key, case_name, status, unit, note;
    std::optional<double> published, ours, difference;
    std::string tolerance;                  // as shown ("10 % rel", "0.005 abs", "< 0.5", ...)
    std::optional<double> tolerance_value;  // the number in diff.json when there is one
    std::string tolerance_reason;  // why the band is what it is (the paper's words/rounding)
    std::string group;             // summary group: "Table 3".."Table 8", "Claims" or kModelGroup
    std::string quantity;          // Tables 3-8: the cell's quantity and row ("F_peak R1")
    // Tables 3-8: the results metric the cell reads (u_f_max, F_R1_peak) and the unit of the
    // published value's last printed digit (0.01 for 2.68).
    std::string metric;
    std::optional<double> published_step;
    // The noise verdict (noise.hpp; reference_tables/README.md): σ of one run (relative), σ of
    // the difference, z = relative difference / σ_d, and consistent | differs | no noise model.
    std::optional<double> sigma, sigma_d, z;
    std::string noise_verdict;
};

struct Counts {
    int pass = 0, fail = 0, not_run = 0, no_data = 0, not_judged = 0, holds = 0, does_not_hold = 0;
    int total() const {
        return pass + fail + not_run + no_data + not_judged + holds + does_not_hold;
    }
    // Throws std::logic_error for a word that is not one of namespace `status`.
    void add(const std::string& status);
};

// Compare `ours` with `published` under `tol`. Relative tolerances give a relative difference.
void judge(Row& row, const Tolerance& tol);

// Every cell of Tables 3–8 against the matching case summary.
std::vector<Row> table_rows(const std::string& reference_dir,
                            const std::map<std::string, CaseData>& cases,
                            const std::vector<std::map<std::string, std::string>>& tolerances);

struct FitSummary;  // model.hpp
namespace noise {
struct Model;  // noise.hpp
}

// Every row of claims.csv. The supported metrics are listed by supported_metrics(); `fit` (the
// read fit.json, may be null) serves the refit claims; `noise` (may be null) the claims whose band
// is the scatter of one run (comparisons noise_approx, noise_less_than: reports/README.md).
std::vector<Row> claim_rows(const std::vector<std::map<std::string, std::string>>& claims,
                            const std::map<std::string, CaseData>& cases,
                            const std::vector<std::map<std::string, std::string>>& tolerances,
                            const FitSummary* fit = nullptr, const noise::Model* noise = nullptr);
const std::vector<std::pair<std::string, std::string>>& supported_metrics();

// A per-case metric value (see supported_metrics); nullopt when it cannot be computed.
std::optional<double> case_metric(const std::string& metric, const std::string& case_name,
                                  const std::map<std::string, CaseData>& cases);

// ---- running the whole report ----------------------------------------------------------------

// Per table and quantity of Tables 3-8 (summary_stats.hpp): cells within tolerance and the
// signed relative error (ours − published) / |published| of the compared cells.
struct ErrorStats {
    std::string group;     // "Table 3" .. "Table 8"
    std::string quantity;  // the cell's quantity and row: "u_f_max", "F_peak R1"
    std::string unit;
    std::string band;             // the tolerance as the rows show it ("±6 % rel or ±0.005 abs")
    std::string metric, variant;  // the results metric its cells read, and its run (free|baffle)
    int cells = 0;                // rows of this table and quantity
    int compared = 0;             // rows judged pass or fail (ours and published finite)
    int within = 0;               // rows judged pass
    // Over the compared rows; absent when none was compared.
    std::optional<double> median, q1, q3, min, max;
    // The noise verdict's counts, and the mean signed relative error with its 95 % Student-t
    // interval over the compared cells (absent for fewer than two).
    int noise_judged = 0, consistent = 0, differs = 0;
    std::optional<double> mean, ci_low, ci_high;
    std::optional<double> sigma_d_median;  // the typical σ of a cell's difference
    std::optional<double> tolerance_rel;   // the quantity's relative tolerance, if relative
    std::optional<double> iqr() const {
        if (!q1 || !q3) return std::nullopt;
        return *q3 - *q1;
    }
};

struct Outcome {
    std::map<std::string, Counts> per_group;
    std::vector<ErrorStats> stats;  // per table and quantity (summary_stats.hpp)
    Counts overall;  // the simulation groups (Tables 3-8, Claims); never kModelGroup or
                     // kRunConditionGroup
    std::vector<Row> rows;
    std::vector<std::string> summary_lines;  // the lines at the top of the report
    bool plots_available = false;
    std::string index_html, report_md, diff_json;  // output paths
};

Outcome run(const Options& options);

// Helpers shared by the renderer and tests.
std::string base64(const std::string& bytes);
std::vector<std::map<std::string, std::string>> read_csv_records(const std::string& path);
std::string html_escape(const std::string& text);  // & < > "
std::string md_escape(const std::string& text);    // | and newlines, for a Markdown table cell

}  // namespace bb::report
