// The section "A force that converges" in HTML and Markdown (convergence.hpp). Each table is built
// once as a grid of text cells and written out in either form.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "convergence.hpp"
#include "report.hpp"

namespace bb::report {

namespace {

struct Grid {
    std::vector<std::string> head;
    std::vector<std::vector<std::string>> rows;
    std::vector<std::string> cls;  // per row: "" or a CSS class
};

std::string num(std::optional<double> v) {
    if (!v || !std::isfinite(*v)) return "—";
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", *v);
    return b;
}

std::string young_text(double e) {
    char b[32];
    if (e >= 1e9)
        std::snprintf(b, sizeof b, "%g GPa", e / 1e9);
    else
        std::snprintf(b, sizeof b, "%g MPa", e / 1e6);
    return b;
}

std::optional<double> find(const std::map<std::string, double>& m, const std::string& k) {
    auto it = m.find(k);
    if (it == m.end()) return std::nullopt;
    return it->second;
}

// The columns of one row's table: the recorded peak, then interval means and instantaneous
// samples at each interval.
std::vector<std::string> columns(const std::string& row) {
    std::vector<std::string> m = {"F_" + row + "_peak"};
    for (const char* kind : {"mean", "inst"})
        for (double ms : convergence_intervals_ms()) m.push_back(force_peak_metric(row, kind, ms));
    return m;
}

Grid row_grid(const ConvergenceCase& c, const std::string& row) {
    Grid g;
    g.head = {"rung", "E", "recorded F_" + row + "_peak"};
    for (const char* kind : {"mean", "inst"})
        for (double ms : convergence_intervals_ms()) {
            char b[48];
            std::snprintf(b, sizeof b, "%s %g ms", kind, ms);
            g.head.push_back(b);
        }
    const auto cols = columns(row);
    for (const auto& r : c.stiffness) {
        std::vector<std::string> cells = {r.name, young_text(r.young)};
        for (const auto& m : cols) cells.push_back(num(find(r.values, m)));
        g.rows.push_back(cells), g.cls.push_back("");
    }
    std::vector<std::string> change = {"change 5 → 50 GPa", ""},
                             scatter = {"realisation scatter", ""};
    for (const auto& m : cols) {
        change.push_back(percent(find(c.change, m), false));
        scatter.push_back(percent(find(c.scatter, m), false));
    }
    g.rows.push_back(change), g.cls.push_back("derived");
    g.rows.push_back(scatter), g.cls.push_back("derived");
    if (row == "R1") {
        std::vector<std::string> rule = {"rule met", "", ""};
        for (double ms : convergence_intervals_ms()) {
            const auto m = c.meets.find(ms);
            rule.push_back(m == c.meets.end() || !m->second ? "—" : *m->second ? "✓" : "✗");
        }
        for (size_t i = 0; i < convergence_intervals_ms().size(); ++i) rule.push_back("");
        g.rows.push_back(rule), g.cls.push_back("rule");
    }
    return g;
}

void html_grid(const Grid& g, std::ostringstream& h) {
    h << "<div class=\"scroll\"><table class=\"trade conv\"><tr>";
    for (const auto& x : g.head) h << "<th>" << html_escape(x) << "</th>";
    h << "</tr>\n";
    for (size_t i = 0; i < g.rows.size(); ++i) {
        h << "<tr" << (g.cls[i].empty() ? "" : " class=\"" + g.cls[i] + "\"") << ">";
        for (const auto& x : g.rows[i]) h << "<td>" << html_escape(x) << "</td>";
        h << "</tr>\n";
    }
    h << "</table></div>\n";
}

void md_grid(const Grid& g, std::ostringstream& md) {
    md << "|";
    for (const auto& x : g.head) md << " " << md_escape(x) << " |";
    md << "\n|";
    for (size_t i = 0; i < g.head.size(); ++i) md << "---|";
    md << "\n";
    for (const auto& r : g.rows) {
        md << "|";
        for (const auto& x : r) md << " " << md_escape(x) << " |";
        md << "\n";
    }
}

const char* kRule =
    "Rule (experiments/CHOICES.md, force sampling): the comparison interval is the smallest "
    "sampling interval at which the 5-point smoothed R1 peak of the interval-mean force changes "
    "by at most 10 % from 5 GPa to 50 GPa, and by no more than the realisation scatter, on every "
    "case of the table. Change: |P(50 GPa) − P(5 GPa)| / |P(50 GPa)|; scatter: the largest "
    "|difference| of a realisation rung (another packing seed) from its base. Peaks in N per the "
    "paper's 0.3 m; mean: interval-mean force (impulse per interval), inst: instantaneous "
    "sample; recorded: the rung's F_R1_peak / F_R2_peak at its own sampling.";

std::string missing_note(const ConvergenceCase& c) {
    if (c.has_peaks) return "";
    return "The trade file's rungs carry no interval peaks (" + force_peak_metric("R1", "mean", 1) +
           ", …, " + force_peak_metric("R2", "inst", 10) +
           "): the trade study must list them among its metrics; only the recorded peaks are "
           "shown.";
}

// The stiffness rungs stopped short of the end criterion (experiments/tradeoff/ladders.json).
std::string horizon_note(const ConvergenceCase& k) {
    char b[64];
    std::snprintf(b, sizeof b, "%.3g s", k.horizon);
    return std::string("These rungs run to ") + b +
           " (the ladder file's horizon for this case, past both force peaks), not to the end "
           "criterion: the force peaks are the full run's, values that need the end of the run "
           "are not.";
}

}  // namespace

std::string convergence_html(const Convergence& c) {
    std::ostringstream h;
    h << "<p>" << html_escape(kRule) << "</p>\n";
    for (const auto& k : c.cases) {
        h << "<h3 id=\"convergence-" << html_escape(k.case_name) << "\">"
          << html_escape(k.case_name) << "</h3>\n<p class=\"small\">File: <code>"
          << html_escape(k.file) << "</code>; scatter from "
          << html_escape(k.scatter_from.empty() ? "no realisation rung" : k.scatter_from)
          << ".</p>\n";
        if (const auto m = missing_note(k); !m.empty()) h << "<p>" << html_escape(m) << "</p>\n";
        if (k.horizon > 0) h << "<p>" << html_escape(horizon_note(k)) << "</p>\n";
        for (const char* row : {"R1", "R2"}) {
            h << "<p>" << row << ":</p>\n";
            html_grid(row_grid(k, row), h);
        }
        h << "<p>" << html_escape(k.pick_note) << ".</p>\n";
    }
    h << "<p id=\"convergence-pick\"><b>The rule picks:</b> " << html_escape(c.pick_note)
      << ".</p>\n";
    return h.str();
}

std::string convergence_markdown(const Convergence& c) {
    std::ostringstream md;
    md << kRule << "\n";
    for (const auto& k : c.cases) {
        md << "\n### " << k.case_name << "\n\nFile: `" << k.file << "`; scatter from "
           << (k.scatter_from.empty() ? "no realisation rung" : k.scatter_from) << ".\n\n";
        if (const auto m = missing_note(k); !m.empty()) md << m << "\n\n";
        if (k.horizon > 0) md << horizon_note(k) << "\n\n";
        for (const char* row : {"R1", "R2"}) {
            md << row << ":\n\n";
            md_grid(row_grid(k, row), md);
            md << "\n";
        }
        md << k.pick_note << ".\n";
    }
    md << "\n**The rule picks:** " << c.pick_note << ".\n";
    return md.str();
}

}  // namespace bb::report
