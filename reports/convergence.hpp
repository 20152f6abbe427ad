#pragma once
// "A force that converges" (issue 12): for each trade-study case with stiffness rungs and baffles,
// the 5-point smoothed R1 and R2 peaks of the interval-mean force and of the instantaneous sample,
// by stiffness (the `young` ladder's rungs) and sampling interval (0.5-10 ms), with the
// realisation scatter (the `realisation` ladder's rungs) and the interval the stated rule picks
// (experiments/CHOICES.md, "force sampling"):
//
//   the smallest interval at which the interval-mean R1 peak changes by at most 10 % from 5 GPa
//   to 50 GPa, and by no more than the realisation scatter, on every case of the table.
//
// The peaks are registry metrics of each rung's results file (the fine 0.1 ms series re-binned)
// that the trade file carries in each rung's `values`, named by force_peak_metric(); the report
// reads them, it computes none.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "io/json.hpp"
#include "tradeoff.hpp"

namespace bb::report {

// The sampling intervals of the table (ms).
const std::vector<double>& convergence_intervals_ms();
// The change allowed from 5 to 50 GPa (CHOICES.md): 0.10.
inline constexpr double kConvergenceChange = 0.10;

// "F_R1_peak_mean_0.5ms", "F_R2_peak_inst_10ms": row R1|R2, kind mean (interval mean) | inst
// (instantaneous sample), interval in ms.
std::string force_peak_metric(const std::string& row, const std::string& kind, double interval_ms);

struct ConvergenceCase {
    std::string case_name, file, source;
    struct Rung {
        std::string name;
        double young = 0;                      // Pa
        std::map<std::string, double> values;  // the rung's values (finite only)
    };
    std::vector<Rung> stiffness;  // done `young` rungs, softest first
    // Per metric: max |effect_vs_base| over the done realisation rungs.
    std::map<std::string, double> scatter;
    std::vector<std::string> seeds;  // the realisation rungs the scatter comes from
    std::string scatter_from;        // whose rungs: this case's, or another case's (said)
    // Per metric: |P(50 GPa) − P(5 GPa)| / |P(50 GPa)|.
    std::map<std::string, double> change;
    // Per interval (ms): the rule met (true/false), or why it cannot be judged.
    std::map<double, std::optional<bool>> meets;
    std::map<double, std::string> why_not_judged;
    std::optional<double> pick_ms;
    std::string pick_note;
    // The smallest interval at which the rule is met there and at every longer interval (the
    // reading of experiments/CHOICES.md that a coincidence cannot meet).
    std::optional<double> settled_ms;
    bool has_peaks = false;  // any force_peak_metric value in the rungs
    // The stiffness rungs' common horizon (s) when the ladder file cut it short of the profile's
    // (its force peaks only are compared), else 0.
    double horizon = 0;
};

struct Convergence {
    std::vector<ConvergenceCase> cases;
    std::optional<double> pick_ms;     // the rule over every case of the table
    std::optional<double> settled_ms;  // the settled reading over every case: the largest
    std::string pick_note;
};

// From the trade studies of baffle cases with done `young` rungs.
Convergence force_convergence(const TradeSet& set);

// The section "A force that converges" (after its heading), and diff.json's `force_convergence`.
std::string convergence_html(const Convergence& c);
std::string convergence_markdown(const Convergence& c);
json::Value convergence_json(const Convergence& c);

}  // namespace bb::report
