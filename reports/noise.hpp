#pragma once
// How much one run scatters, and what that does to a verdict (experiments/noise/README.md,
// reference_tables/README.md "The second verdict").
//
// The statistics are small and tested against hand computations (tests/reports/test_noise.cpp):
// pooled relative variance of replicas, its χ² interval, a gamma GLM of the per-case variances on
// size and slope with a likelihood-ratio test against the constant model, and the Student-t
// interval of a mean. Quantiles are Boost.Math's.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "io/json.hpp"
#include "report.hpp"

namespace bb::report::noise {

// ---- statistics ---------------------------------------------------------------------------------

// Student-t interval of the mean of `x` at confidence `level` (two-sided): mean ± t s / √n.
struct MeanInterval {
    int n = 0;
    double mean = 0, sd = 0, low = 0, high = 0;
};
std::optional<MeanInterval> t_interval(const std::vector<double>& x, double level = 0.95);

// One group of replicas of one case: its relative sample variance s² = Σ(x − x̄)² / ((n−1) x̄²).
struct Replicas {
    std::string case_name;
    std::vector<double> values;
    double log_delta = 0;  // ln of the mass-weighted mean diameter (m)
    double slope_deg = 0;
    int dof() const { return int(values.size()) - 1; }
    std::optional<double> rel_variance() const;  // nullopt for fewer than 2 values or x̄ = 0
};

// Pooled relative σ of one run over groups: σ² = Σ ν_c s_c² / Σ ν_c, ν = Σ ν_c, and its χ²
// interval [σ √(ν / χ²(1−a/2, ν)), σ √(ν / χ²(a/2, ν))].
struct Pooled {
    double sigma = 0, low = 0, high = 0;
    int dof = 0, groups = 0;
};
std::optional<Pooled> pooled_sigma(const std::vector<Replicas>& groups, double level = 0.95);

// ln σ_c² = a + b (ln δ_c − mean) + c (θ_c − mean), fitted to s_c² ~ σ_c² χ²(ν_c)/ν_c (a gamma
// GLM, log link, known shape ν_c/2) by Fisher scoring; `lr` = 2 (ℓ_fit − ℓ_constant) against
// the constant model with the same data, `p` its χ²(2) tail. `keep` = p < 0.05.
struct TrendFit {
    double a = 0, b_log_delta = 0, c_slope = 0;
    double se_b = 0, se_c = 0;
    double mean_log_delta = 0, mean_slope = 0;
    double lr = 0, p = 1;
    bool keep = false;
    int groups = 0;
    // σ of one run at δ (m) and θ (deg) by the fit.
    double sigma_at(double delta_m, double slope_deg) const;
};
std::optional<TrendFit> fit_trend(const std::vector<Replicas>& groups);

// ---- the noise model ------------------------------------------------------------------------

struct MetricNoise {
    std::string variant;  // free | baffle: the run whose value the metric is
    std::string metric;   // the results' metric name (cases.csv column)
    Pooled pooled;
    std::optional<TrendFit> trend;
    std::vector<Replicas> groups;  // as measured (values in replica order)
    // σ of one run for a case: the trend where it is kept, else the pooled value.
    double sigma_for(double delta_m, double slope_deg) const;
};

struct Model {
    std::string profile;                // the fidelity profile the replicas ran at
    // That profile's parameters as results record them (its fidelity_json without the
    // documentation, the width rule included), when the model was made; "" in older models.
    std::string profile_parameters;
    std::vector<std::string> replicas;  // where each replica came from, in order
    std::string engine;                 // git revisions of the runs
    std::string made_with;              // the command that regenerates it
    std::vector<MetricNoise> metrics;
    const MetricNoise* find(const std::string& variant, const std::string& metric) const;
};

// One replica source: a results folder, or a cases.csv (the committed reference's).
struct ReplicaSource {
    std::string path;
    std::string label;  // e.g. "seed 1 (reports/reference/cases.csv)"
};

// Builds the model of the cases in `cases` (names with variant) from the sources. Metrics are the
// numeric columns of a reference cases.csv after its run columns; a case counts for a metric when
// at least two sources give a finite value.
Model build(const std::vector<ReplicaSource>& sources, const std::vector<std::string>& cases,
            const std::string& profile, const std::string& made_with);

// The fidelity's bias: per metric, the paired relative difference base/against − 1 over the cases
// both sources hold (e.g. quick's reference runs against fast runs of the same cases and seed),
// with its 95 % Student-t interval. A pair needs both values finite and `against` nonzero.
struct MetricBias {
    std::string variant, metric;
    std::vector<std::string> cases;
    std::vector<double> differences;
    std::optional<MeanInterval> mean;  // nullopt for fewer than two pairs
};
std::vector<MetricBias> paired_bias(const ReplicaSource& base, const ReplicaSource& against,
                                    const std::vector<std::string>& cases);
std::string render_bias_text(const std::vector<MetricBias>& bias, const std::string& base_label,
                             const std::string& against_label);
// The committed fidelity bias (experiments/noise/fidelity_bias.json): the pairs' differences
// and intervals, with the labels and the command that made it.
json::Value bias_to_json(const std::vector<MetricBias>& bias, const std::string& base_label,
                         const std::string& against_label, const std::string& made_with);
std::vector<MetricBias> bias_from_json(const json::Value& v);
std::string default_bias_path();
// The first screen's cell for a quantity: quick's bias against fast, b [low, high], and the mean
// offset it would have at fast, (1 + o) / (1 + b) - 1; "—" without a bias for the metric.
// Without `interval`, "b; o" only (the first screen, which must fit a 1400 px window).
std::string bias_cell(const ErrorStats& s, const std::vector<MetricBias>* bias,
                      bool interval = true);

// The equivalence check of a bit-moving engine change (experiments/noise/README.md): per cell
// z = d / (√2 σ) of `now` against `ref` (the same case and seed, another engine), the count
// inside |z| <= 2 against its binomial expectation, and per metric the mean relative difference
// with its t-interval at the Bonferroni level 1 - 0.05/m.
struct Equivalence {
    int cells = 0, within = 0, unmodelled = 0;
    double expected = 0, required = 0;  // N·0.954 and N·0.954 − 2 binomial sd
    int metrics = 0;                    // m, judged for a shift
    double level = 0.95;                // the Bonferroni level of the shift intervals
    std::vector<MetricBias> shifts;     // now / ref − 1 per metric, at `level`
    std::vector<std::string> shifted;   // "variant metric" whose interval excludes 0
    std::vector<std::string> outside;   // "case metric z" of the cells with |z| > 2
    bool pass() const { return within >= required && shifted.empty(); }
};
Equivalence equivalence(const ReplicaSource& ref, const ReplicaSource& now,
                        const std::vector<std::string>& cases, const Model& model);
std::string render_equivalence_text(const Equivalence& e, const std::string& ref_label,
                                    const std::string& now_label);

json::Value to_json(const Model& m);
Model from_json(const json::Value& v, const std::string& source_name);
// A profile's entry of experiments/fidelity.json (without measured_error, which is
// documentation) as compact JSON: what a noise model made at that profile stores.
std::string profile_parameters(const std::string& profile);

// Default file: experiments/noise/noise_model.json of the source tree; nullopt when absent.
std::optional<Model> load_default();
std::string default_path();
std::string render_text(const Model& m);

// ---- verdicts ---------------------------------------------------------------------------------

inline constexpr const char* kConsistent = "consistent";
inline constexpr const char* kDiffers = "differs";
inline constexpr const char* kNoModel = "no noise model";

// The results metric a table row reads, and the variant of its run: ("free", "u_f_max").
std::pair<std::string, std::string> row_metric(const Row& row);

// Sets sigma, z and noise_verdict of every compared table row (the rule of
// reference_tables/README.md): z = d / √(2σ² + (u/√12/|published|)²), |z| ≤ 2 consistent.
void judge_noise(std::vector<Row>& rows, const Model* model);

// The per-quantity words (reference_tables/README.md): "differs", "reproduces", "cannot decide"
// or "not judged", from the mean's interval and the quantity's relative tolerance.
std::string quantity_verdict(const ErrorStats& s);

// The rows of a written diff.json judged again: the table cells rebuilt from reference_tables/
// with "ours" from the file, the tolerance verdict redone, then the noise verdict by `model`.
// Lets the committed reference be read against a noise model measured after it.
std::vector<Row> rejudge_diff(const std::string& diff_json, const std::string& reference_dir,
                              const Model* model);

// The per-quantity table against our noise, as text (noise-verdicts.txt) and Markdown.
std::string verdict_table_text(const std::vector<ErrorStats>& stats);
std::string verdict_table_markdown(const std::vector<ErrorStats>& stats,
                                   const std::vector<MetricBias>* bias = nullptr);

// The README's answer (README.md, "What you should get"): one Markdown table per quantity family
// (free flow: Tables 3-5; row forces: Tables 6 and 8; run-ups: Tables 7 and 8), each row a table
// and quantity of `stats` with its mean offset at the reference's profile and 95 % interval, its
// cells consistent at 2σ, the offset of the paper rung of the calibration case where diff.json's
// "why we differ" has one (`why`: its "why_we_differ" object, or null), and the verdict.
std::string answer_markdown(const std::vector<ErrorStats>& stats, const json::Value& why,
                            const std::string& profile);

}  // namespace bb::report::noise
