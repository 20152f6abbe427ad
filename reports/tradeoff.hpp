#pragma once
// The speed-against-accuracy trade study as the report reads it: the per-case files written by
// `bafflebench tradeoff` (results/tradeoff/<case>/tradeoff.json, committed copies in
// experiments/tradeoff/<case>.json), the Pareto front of each study, and the measured error of a
// fidelity profile for the report's header.
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/json.hpp"

namespace bb::report {

namespace noise {
struct Model;
}

struct TradeRung {
    std::string name, ladder, label, base, status;
    // Settings (absent when the file gives none).
    std::optional<double> young_modulus, dt, dt_over_rayleigh, periods, skin_diameters,
        sample_interval, seed, max_time;
    std::optional<double> wall_time, particle_steps, speedup, max_abs_error;
    std::string max_abs_error_metric;
    bool wall_includes_packing = false;  // the run could not separate its packing time
    // Finite entries only; a null or absent metric is not in the map.
    std::map<std::string, double> values, error_vs_reference, effect_vs_base;

    bool done() const { return status == "done"; }
    bool is_profile() const { return ladder == "profile"; }
};

struct TradeStudy {
    std::string case_name, path, source;  // source: "results" | "committed"
    std::string generated, revision, machine, reference, reference_note;
    std::vector<std::string> metrics, headline_metrics;
    std::vector<TradeRung> rungs;

    const TradeRung* rung(const std::string& name) const;
    // The rung the errors are measured against (the file's `reference`; without one, none is).
    bool is_reference(const TradeRung& r) const {
        return !reference.empty() && r.name == reference;
    }
    // max |error_vs_reference| over the headline metrics as the file gives it; computed from the
    // errors when the file has none; 0 for the reference itself. nullopt for a rung not done.
    std::optional<double> max_error(const TradeRung& r) const;
    // The metric of max_error (the file's, else the computed one); "" when max_error is absent
    // or 0.
    std::string max_error_metric(const TradeRung& r) const;
};

// Reads one file; a malformed file throws bb::UserError naming it.
TradeStudy read_tradeoff(const std::string& path, const std::string& source);

struct TradeSet {
    std::string results_dir;            // <results>/tradeoff, searched first
    std::string committed_dir;          // experiments/tradeoff of the source tree (or the override)
    std::vector<TradeStudy> studies;    // one per case, sorted by case name
    std::vector<std::string> problems;  // files that could not be read, with the reason
    // The noise model the rungs' errors are read against (noise.hpp); null: none.
    std::shared_ptr<const noise::Model> noise;
    int from_results() const;
    int from_committed() const;
    // One sentence: which of the two places the studies came from.
    std::string source_text() const;
};

// experiments/tradeoff of the source tree.
std::string default_committed_tradeoff_dir();

// Per case, <results_dir>/tradeoff/<case>/tradeoff.json wins; a case without one (or whose copy
// cannot be read) takes <committed_dir>/<case>.json. Missing folders are not an error.
TradeSet find_tradeoffs(const std::string& results_dir, const std::string& committed_dir);

// The rungs no other eligible rung beats on both wall time and max headline error (at least as
// cheap and as accurate, strictly better in one), in order of increasing wall time. Eligible:
// done, with a wall time and a max error. Realisation rungs (another seed of the same settings)
// measure the seed-to-seed scatter, not a setting, and are left out.
std::vector<std::string> pareto_front(const TradeStudy& study);

// The largest max headline error among done realisation rungs: the scatter a setting's error
// has to exceed to mean something. nullopt without such rungs.
std::optional<double> realisation_scatter(const TradeStudy& study);

// The largest ratio of wall times between two done rungs that did the same work (equal
// particle-steps at the same skin, neither timing its packing too): how much of a speed-up is
// the load of the machine when each rung ran, not its settings. nullopt without such a pair.
struct WallSpread {
    double ratio = 1;
    std::string slow, fast;  // the two rungs
    double slow_wall = 0, fast_wall = 0;
};
std::optional<WallSpread> same_work_wall_spread(const TradeStudy& study);

// A relative error as a percentage: signed ("+5.2 %", "-0.35 %", "0 %") or not ("5.2 %");
// one decimal from 1 % to 100 %, two below 1 %, none from 100 %. "—" when absent.
std::string percent(std::optional<double> fraction, bool sign = true);
// "3.3×" (one decimal below 10, none from 10; two below 1); "—" when absent.
std::string times(std::optional<double> factor);

// The header text for a fidelity profile: per study with a profile rung of that name,
// "max headline error 24.0 % (F_R1_peak), 5.3× faster than the reference, measured on <case>";
// "not yet measured" when no study has it done.
// With set.noise, the worst headline error is signed and carries ± 2σ_d (√2 σ of one run: a rung
// and the reference are one run each), and says whether the rung is distinguishable from it.
std::string profile_measurement(const std::string& profile, const TradeSet& set);

// 2σ_d of a rung's error on `metric` of `case_name` by the noise model (√2 σ of one run, twice);
// nullopt without a model or one for the metric.
std::optional<double> two_sigma_d(const TradeSet& set, const std::string& case_name,
                                  const std::string& metric);

// ---- the report section ("Speed against accuracy") -----------------------------------------

// The Pareto plot of one case as plots.py left it.
struct TradeFigure {
    bool ok = false;
    std::string path;    // the PNG (embedded in the HTML)
    std::string file;    // its name under <out>/plots/ (linked from the Markdown)
    std::string reason;  // why it is missing
};

// The section's body (after its heading). `figures` by case name; `plots_message` is said when
// a case has no figure entry (plots not requested or unavailable).
std::string tradeoff_html(const TradeSet& set, const std::map<std::string, TradeFigure>& figures,
                          const std::string& plots_message);
std::string tradeoff_markdown(const TradeSet& set,
                              const std::map<std::string, TradeFigure>& figures,
                              const std::string& plots_message);

// The `tradeoff` entry of diff.json.
json::Value tradeoff_json(const TradeSet& set);
// The `tradeoff` entry of plot_data.json (what plots.py draws the Pareto plots from).
json::Value tradeoff_plot_data(const TradeSet& set);

}  // namespace bb::report
