#pragma once
// "Why we differ" (issue 12) for the calibration case, 10 mm at 35°: per headline metric the offset
// of the profile's result from the paper, the realisation scatter, the stiffness and width
// effects and each choice's effect from the trade study, and which of them explain the offset.
//
// The rule (stated in the section): an offset o = (ours − paper) / |paper| needs no explanation
// when |o| <= b, b = max(s, t), s the realisation scatter and t the cell's tolerance as a
// fraction of the published value. An effect e (the relative change of our value when one
// setting or choice is switched toward the paper's, measured by the trade study) explains o
// when it has the opposite sign, |e| > s, and the offset it leaves, (1 + o)(1 + e) − 1, is
// within ±b; it explains o partly when it has the opposite sign, |e| > s, and leaves a smaller
// offset outside ±b. Otherwise it does not explain o.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "io/json.hpp"
#include "report.hpp"
#include "tradeoff.hpp"

namespace bb::report {

// The calibration case (experiments/CHOICES.md): 10 mm at 35°.
inline constexpr const char* kCalibrationStem = "mono-d10-a35";

namespace verdict {
inline constexpr const char* kExplains = "explains";
inline constexpr const char* kPartly = "partly explains";
inline constexpr const char* kNo = "does not explain";
inline constexpr const char* kWithinScatter = "within the scatter";  // |e| <= s
inline constexpr const char* kNotApplicable = "n/a";
inline constexpr const char* kNotMeasured = "not measured";
}  // namespace verdict

struct DifferEffect {
    std::optional<double> value;  // relative effect on our value
    std::string verdict;          // namespace verdict
    std::string note;             // e.g. "the profile runs the paper's stiffness"
};

struct DifferColumn {
    std::string name, kind, label;  // kind: stiffness | width | choice
};

struct DifferRow {
    std::string label, variant, metric;  // metric: the results / trade-study key
    std::string published_source;        // "Table 3", "Claims fig9_runup_start_time"
    std::optional<double> published, ours, offset, band, scatter;
    std::string ours_source, scatter_from;
    std::map<std::string, DifferEffect> effects;  // by column name
    std::optional<double> at_paper_fidelity;      // o with the stiffness and width effects applied
    std::vector<std::string> explained_by, partly_explained_by;
    std::string verdict;  // agrees | explained by … | partly explained by … | not explained | …
};

struct WhyDiffer {
    std::string stem = kCalibrationStem;
    std::vector<DifferColumn> columns;
    std::vector<DifferRow> rows;
    std::string profile;  // which result "ours" is, and its settings
    std::vector<std::string> notes;
};

// The verdict of one effect e on offset o with scatter s and band b (the rule above).
std::string effect_verdict(double offset, double effect, double scatter, double band);

WhyDiffer why_we_differ(const std::map<std::string, CaseData>& cases, const std::vector<Row>& rows,
                        const std::vector<std::map<std::string, std::string>>& tolerances,
                        const TradeSet& trade, const std::string& fidelity_hint);

std::string why_differ_html(const WhyDiffer& w);
std::string why_differ_markdown(const WhyDiffer& w);
json::Value why_differ_json(const WhyDiffer& w);

}  // namespace bb::report
