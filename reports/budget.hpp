#pragma once
// The error budget (experiments/budget/README.md): per table cell of the budget cases, our offset
// from the paper against our noise, the paired effect of each recorded metric alternative
// (experiments/CHOICES.md, "How a metric reads the probes") read from the same runs, the
// fidelity's measured bias, and the verdict explained / partly explained / not explained.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "io/json.hpp"
#include "noise.hpp"
#include "report.hpp"

namespace bb::report::budget {

// One recorded alternative: a choice name and its non-default value ("m1_side", "downstream").
struct Alternative {
    std::string choice, value;
    std::string label() const { return choice + "=" + value; }
};
// Every alternative the runs record, in the order the budget prints them.
const std::vector<Alternative>& alternatives();

// Per case (name with variant) and per alternative label ("" is the default), the case metrics
// and pair metrics of one run read under that alternative. An alternative the case does not
// record (delta on a monodisperse case) is absent.
using Summaries = std::map<std::string, std::map<std::string, std::map<std::string, double>>>;

// The summaries of the pairs `stems` (mono-d10-a35, ...) of one results folder (one seed): every
// case must have a complete results file there (else bb::UserError naming it).
Summaries read_replica(const std::string& results_dir, const std::vector<std::string>& stems);

// The fidelity's bias of a metric (noise::paired_bias): mean and 95 % interval, relative to the
// quick value (fast / quick − 1, so quick = fast × (1 + b) and moving to fast changes a value by
// −b / (1 + b)).
// By (variant, metric), as the noise model names them: a free-flow cell reads the free runs'
// bias, not the baffle runs' of the same metric name.
using Bias = std::map<std::pair<std::string, std::string>, noise::MetricBias>;

namespace verdict {
inline constexpr const char* kAgrees = "agrees";
inline constexpr const char* kExplained = "explained";
inline constexpr const char* kPartly = "partly explained";
inline constexpr const char* kNot = "not explained";
inline constexpr const char* kNoData = "no data";
}  // namespace verdict

struct Effect {
    std::string label;           // alternative label, or "fidelity (fast)"
    std::vector<double> paired;  // e_k, in units of |published|
    std::optional<noise::MeanInterval> mean;
    bool resolved = false;  // the interval excludes 0
    std::string verdict;    // explained | partly explained | "" (neither)
};

struct Cell {
    std::string stem, case_name, source, quantity, metric;
    double published = 0, published_step = 0;
    std::vector<double> ours;  // the default's value per seed
    double sigma = 0;          // relative σ of one run (noise model)
    double offset = 0, s_offset = 0, z = 0;
    std::vector<Effect> effects;
    std::string verdict, by;     // by: the alternatives that explain it (or partly)
    std::optional<double> left;  // partly: o + ē of the best partial effect
};

struct Stability {
    std::string quantity, source, label;
    std::vector<double> effects;  // ē of each budget case where its interval excludes 0
    bool stable = false;
    double mean = 0, spread = 0;
};

struct Budget {
    std::vector<std::string> stems, replicas;
    std::vector<Cell> cells;
    std::vector<Stability> stability;
    std::string noise_profile;
    std::string made_with;  // the command that regenerates it
};

// The budget of `replicas` (one Summaries per seed, same cases) by the rule of
// experiments/budget/README.md; `bias` may be empty (no fidelity column).
Budget judge(const std::vector<Summaries>& replicas, const std::vector<std::string>& labels,
             const std::vector<std::string>& stems, const std::string& reference_dir,
             const noise::Model& model, const Bias& bias);

std::string render_text(const Budget& b);
json::Value to_json(const Budget& b);

// The report's section "Why we differ across the envelope" from a written budget.json: per case
// the cells that do not agree, with offset, verdict and what explains it, and the counts.
// `source` names the file as the report shows it.
std::string markdown_of(const json::Value& budget, const std::string& source);
std::string html_of(const json::Value& budget, const std::string& source);
// experiments/budget/budget.json of the source tree, when it exists.
std::string default_path();

}  // namespace bb::report::budget
