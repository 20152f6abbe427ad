#pragma once
// The pieces of one report run (report.cpp), shared by the plots (report_plots.cpp) and the
// Markdown / HTML renderers (report_render.cpp). Not part of the reports/ interface.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "conditions.hpp"
#include "convergence.hpp"
#include "model.hpp"
#include "noise.hpp"
#include "report.hpp"
#include "tradeoff.hpp"
#include "why_differ.hpp"

namespace bb::report::detail {

using Records = std::vector<std::map<std::string, std::string>>;

// Everything the report reads, once.
struct Inputs {
    std::string ref_dir;
    Records tolerances, claims;
    std::map<std::string, CaseData> cases;
    FitSummary fit;
    TradeSet trade;
    Conditions conditions;              // from the finished cases and the trade study
    Convergence convergence;            // from the trade study
    WhyDiffer why;                      // from the judged rows and the trade study (after judging)
    std::optional<noise::Model> noise;  // the second verdict's noise model, when there is one
    std::optional<json::Value> budget;  // the error budget (budget.json), when there is one
    std::optional<std::vector<noise::MetricBias>> bias;  // quick against fast, when measured
    std::string budget_source;                           // its path as the report shows it
};

struct Plot {
    std::string id, title, file, reason;
    bool ok = false;
};

struct PlotSet {
    std::vector<Plot> plots;                           // the paper's figures
    Plot parity;                                       // ours against published, first screen
    std::map<std::string, TradeFigure> trade_figures;  // by case
    std::string message;                               // non-empty: why plots are missing
    bool available = false;
};

// The summary groups in report order: Tables 3-8, Claims (simulation groups), then the model.
const std::vector<std::string>& groups();
bool is_simulation_group(const std::string& group);

// "Claims: 2 pass, 1 fail; 40 not run, 3 no data, 2 not judged (48 rows)"; the model group
// says "hold" / "do not hold".
std::string counts_line(const std::string& label, const Counts& c);

// What each status means, one line per status (shown above the tables).
const std::vector<std::pair<std::string, std::string>>& status_legend();

std::string fmt(std::optional<double> v, const char* f = "%.4g");  // "—" for none / non-finite

// The bytes of a file (the PNGs the HTML embeds).
std::string image_bytes(const std::string& path);

// Writes plot_data.json, runs plots.py and reads its manifest (opt.plots false: none).
PlotSet make_plots(const Options& opt, const Inputs& in, const Outcome& res,
                   const std::filesystem::path& plots_dir);

std::string render_markdown(const Options& opt, const Inputs& in, const Outcome& res,
                            const PlotSet& plots);
std::string render_html(const Options& opt, const Inputs& in, const Outcome& res,
                        const PlotSet& plots, const std::filesystem::path& plots_dir);

}  // namespace bb::report::detail
