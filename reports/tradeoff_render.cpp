// The report's "Speed against accuracy" section in HTML and Markdown: per case the reference's
// note, one table row per rung (settings, cost, signed errors of the headline metrics), a second
// table for the energy and Psi metrics, the Pareto front and its plot.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "report.hpp"
#include "tradeoff.hpp"

namespace bb::report {

namespace {

std::string fmt(const char* f, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

std::string young(std::optional<double> e) {
    if (!e) return "—";
    if (*e >= 1e9) return fmt("%.3g", *e / 1e9) + " GPa";
    return fmt("%.3g", *e / 1e6) + " MPa";
}

std::string plain(std::optional<double> v, const char* f = "%.3g") {
    if (!v || !std::isfinite(*v)) return "—";
    return fmt(f, *v);
}

std::string seconds(std::optional<double> t) {
    if (!t) return "—";
    std::string s = fmt(*t >= 100 ? "%.0f" : "%.1f", *t) + " s";
    if (*t >= 3600) s += " (" + fmt("%.1f", *t / 3600) + " h)";
    return s;
}

// The wall time, marked † when it includes the packing preparation.
std::string wall(const TradeRung& r) {
    return seconds(r.wall_time) + (r.wall_time && r.wall_includes_packing ? " †" : "");
}

bool any_packing_included(const TradeStudy& s) {
    for (const auto& r : s.rungs)
        if (r.wall_time && r.wall_includes_packing) return true;
    return false;
}

const char* kDagger =
    "† wall time includes the packing preparation (the run did not record it apart).";

std::optional<double> lookup(const std::map<std::string, double>& m, const std::string& k) {
    auto it = m.find(k);
    if (it == m.end()) return std::nullopt;
    return it->second;
}

std::string read_bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::vector<std::string> headline(const TradeStudy& s) {
    return s.headline_metrics.empty() ? s.metrics : s.headline_metrics;
}

std::vector<std::string> others(const TradeStudy& s) {
    std::vector<std::string> out;
    const auto h = headline(s);
    for (const auto& m : s.metrics)
        if (std::find(h.begin(), h.end(), m) == h.end()) out.push_back(m);
    return out;
}

std::string status_text(const TradeRung& r) { return r.status.empty() ? "not run" : r.status; }

// The section's shared sentences, written once with Markdown backticks.
const char* kIntro =
    "Each rung changes one setting of its base rung; the errors are (value − reference) / "
    "|reference| of each metric, in %, on the case named; max |error| is over the headline "
    "metrics; the speed-up is the reference's wall time over the rung's (packing preparation "
    "excluded: packings are cached). Rows marked `profile` are the fidelity profiles as "
    "`bafflebench run --fidelity` uses them; grey rows were not run or failed. The Pareto front "
    "holds the done rungs that no other done rung beats on both wall time and max |error|; "
    "realisation rungs (another seed of the same settings) measure the seed-to-seed scatter, "
    "not a setting, and are left out of it.";

const char* kHowToMake =
    "Make one with `bafflebench tradeoff` (it writes `results/tradeoff/<case>/tradeoff.json`; "
    "copies committed as `experiments/tradeoff/<case>.json` are read when the results have "
    "none). Until then the errors of the fast and quick profiles are not measured.";

// Escaped HTML with `code` spans.
std::string html_text(const std::string& s) {
    std::string o;
    bool code = false;
    for (char c : s) {
        if (c == '`') {
            o += code ? "</code>" : "<code>";
            code = !code;
        } else {
            o += html_escape(std::string(1, c));
        }
    }
    return o;
}

}  // namespace

std::string tradeoff_html(const TradeSet& set, const std::map<std::string, TradeFigure>& figures,
                          const std::string& plots_message) {
    std::ostringstream h;
    h << "<p>" << html_escape(set.source_text()) << "</p>\n";
    if (set.studies.empty())
        h << "<p>Looked for <code>" << html_escape(set.results_dir)
          << "/*/tradeoff.json</code> and <code>" << html_escape(set.committed_dir)
          << "/*.json</code>. " << html_text(kHowToMake) << "</p>\n";
    if (!set.problems.empty()) {
        h << "<p>Unreadable trade-study files:</p><ul>";
        for (const auto& p : set.problems) h << "<li>" << html_escape(p) << "</li>";
        h << "</ul>\n";
    }
    if (set.studies.empty()) return h.str();
    h << "<p>" << html_text(kIntro) << "</p>\n";
    for (const auto& s : set.studies) {
        const auto hl = headline(s), rest = others(s);
        const auto front = pareto_front(s);
        const TradeRung* ref = s.rung(s.reference);
        h << "<h3 id=\"tradeoff-" << html_escape(s.case_name) << "\">" << html_escape(s.case_name)
          << "</h3>\n";
        h << "<p class=\"refnote\"><strong>Reference: "
          << html_escape(s.reference.empty() ? "none" : s.reference) << "</strong>"
          << (s.reference_note.empty() ? "" : " — " + html_escape(s.reference_note)) << "</p>\n";
        h << "<p class=\"small\">File: <code>" << html_escape(s.path) << "</code> ("
          << (s.source == "results" ? "this run's results" : "committed copy") << ")";
        if (!s.generated.empty()) h << "; generated " << html_escape(s.generated);
        if (!s.revision.empty()) h << "; revision " << html_escape(s.revision);
        if (!s.machine.empty()) h << "; machine " << html_escape(s.machine);
        h << ".</p>\n";

        h << "<table class=\"trade\"><tr><th>rung</th><th>status</th><th>ladder</th>"
          << "<th>label</th><th>E</th><th>Δt/T_R</th><th>periods</th><th>wall time</th>"
          << "<th>particle-steps</th><th>speed-up vs reference</th>";
        for (const auto& m : hl) h << "<th>" << html_escape(m) << "</th>";
        h << "<th>max |error|</th><th>Pareto front</th></tr>\n";
        if (ref) {
            h << "<tr class=\"refvalues\"><td colspan=\"10\">reference value ("
              << html_escape(s.reference) << ")</td>";
            for (const auto& m : hl)
                h << "<td>" << plain(lookup(ref->values, m), "%.4g") << "</td>";
            h << "<td></td><td></td></tr>\n";
        }
        for (const auto& r : s.rungs) {
            std::string cls;
            if (r.is_profile()) cls += " profile";
            if (s.is_reference(r)) cls += " reference";
            if (!r.done()) cls += " notrun";
            const bool on_front = std::find(front.begin(), front.end(), r.name) != front.end();
            const std::string worst = s.max_error_metric(r);
            h << "<tr" << (cls.empty() ? "" : " class=\"" + cls.substr(1) + "\"") << "><td"
              << (r.base.empty() ? "" : " title=\"base: " + html_escape(r.base) + "\"") << ">"
              << html_escape(r.name);
            if (r.is_profile()) h << " <span class=\"badge\">profile</span>";
            if (s.is_reference(r)) h << " <span class=\"badge ref\">reference</span>";
            h << "</td><td>" << html_escape(status_text(r)) << "</td><td>" << html_escape(r.ladder)
              << "</td><td class=\"label\">" << html_escape(r.label) << "</td><td>"
              << young(r.young_modulus) << "</td><td>" << plain(r.dt_over_rayleigh) << "</td><td>"
              << plain(r.periods, "%g") << "</td><td>" << wall(r) << "</td><td>"
              << plain(r.particle_steps) << "</td><td>" << times(r.speedup) << "</td>";
            for (const auto& m : hl)
                h << "<td" << (r.done() && m == worst ? " class=\"worst\"" : "") << ">"
                  << percent(lookup(r.error_vs_reference, m)) << "</td>";
            h << "<td>" << percent(s.max_error(r), false) << "</td><td>" << (on_front ? "✓" : "")
              << "</td></tr>\n";
        }
        h << "</table>\n";
        if (any_packing_included(s)) h << "<p class=\"small\">" << kDagger << "</p>\n";
        if (!rest.empty()) {
            h << "<p>Energy and Ψ metrics, error vs reference:</p>\n<table class=\"trade\"><tr>"
              << "<th>rung</th><th>status</th>";
            for (const auto& m : rest) h << "<th>" << html_escape(m) << "</th>";
            h << "</tr>\n";
            if (ref) {
                h << "<tr class=\"refvalues\"><td colspan=\"2\">reference value</td>";
                for (const auto& m : rest)
                    h << "<td>" << plain(lookup(ref->values, m), "%.4g") << "</td>";
                h << "</tr>\n";
            }
            for (const auto& r : s.rungs) {
                std::string cls = r.is_profile() ? "profile" : "";
                if (!r.done()) cls += cls.empty() ? "notrun" : " notrun";
                h << "<tr" << (cls.empty() ? "" : " class=\"" + cls + "\"") << "><td>"
                  << html_escape(r.name) << "</td><td>" << html_escape(status_text(r)) << "</td>";
                for (const auto& m : rest)
                    h << "<td>" << percent(lookup(r.error_vs_reference, m)) << "</td>";
                h << "</tr>\n";
            }
            h << "</table>\n";
        }
        std::string fr;
        for (const auto& n : front) fr += (fr.empty() ? "" : " → ") + n;
        h << "<p>Pareto front (cheapest first): "
          << (fr.empty() ? std::string("none (no done rung with a wall time and an error)")
                         : html_escape(fr))
          << ".";
        if (auto sc = realisation_scatter(s))
            h << " Seed-to-seed scatter (realisation rungs): max headline difference from the same "
                 "settings with the first seed, "
              << percent(sc, false) << "; smaller errors do not distinguish settings.";
        h << "</p>\n";
        auto f = figures.find(s.case_name);
        if (f != figures.end() && f->second.ok) {
            const std::string title = "Pareto plot, " + s.case_name +
                                      ": wall time against max headline |error| (step line: "
                                      "the front; stars: fidelity profiles)";
            h << "<figure><img alt=\"" << html_escape(title) << "\" src=\"data:image/png;base64,"
              << base64(read_bytes(f->second.path)) << "\"><figcaption>" << html_escape(title)
              << "</figcaption></figure>\n";
        } else if (f != figures.end()) {
            h << "<p>Pareto plot omitted — " << html_escape(f->second.reason) << "</p>\n";
        } else {
            h << "<p>Pareto plot omitted — "
              << html_escape(plots_message.empty() ? "no figure written" : plots_message)
              << "</p>\n";
        }
    }
    return h.str();
}

std::string tradeoff_markdown(const TradeSet& set,
                              const std::map<std::string, TradeFigure>& figures,
                              const std::string& plots_message) {
    std::ostringstream md;
    md << set.source_text() << "\n\n";
    if (set.studies.empty())
        md << "Looked for `" << set.results_dir << "/*/tradeoff.json` and `" << set.committed_dir
           << "/*.json`. " << kHowToMake << "\n\n";
    for (const auto& p : set.problems) md << "- unreadable: " << md_escape(p) << "\n";
    if (!set.problems.empty()) md << "\n";
    if (set.studies.empty()) return md.str();
    md << kIntro << "\n";
    for (const auto& s : set.studies) {
        const auto hl = headline(s), rest = others(s);
        const auto front = pareto_front(s);
        const TradeRung* ref = s.rung(s.reference);
        md << "\n### " << s.case_name
           << "\n\n**Reference: " << (s.reference.empty() ? "none" : s.reference) << "**"
           << (s.reference_note.empty() ? "" : " — " + s.reference_note) << "\n\n";
        md << "File: `" << s.path << "` ("
           << (s.source == "results" ? "this run's results" : "committed copy") << ")";
        if (!s.generated.empty()) md << "; generated " << s.generated;
        if (!s.revision.empty()) md << "; revision " << s.revision;
        if (!s.machine.empty()) md << "; machine " << s.machine;
        md << ".\n\n| rung | status | ladder | label | E | Δt/T_R | periods | wall time | "
           << "particle-steps | speed-up vs reference |";
        for (const auto& m : hl) md << " " << md_escape(m) << " |";
        md << " max \\|error\\| | Pareto front |\n|";
        for (size_t i = 0; i < 12 + hl.size(); ++i) md << "---|";
        md << "\n";
        if (ref) {
            md << "| reference value (" << md_escape(s.reference) << ") |||||||||| ";
            for (const auto& m : hl) md << plain(lookup(ref->values, m), "%.4g") << " | ";
            md << " | |\n";
        }
        for (const auto& r : s.rungs) {
            const bool on_front = std::find(front.begin(), front.end(), r.name) != front.end();
            // Appended piecewise: GCC 12 warns falsely (-Wrestrict) on "x" + std::string&&.
            std::string name = r.is_profile() ? "**" : "";
            name += md_escape(r.name);
            if (r.is_profile()) name += "** (profile)";
            if (s.is_reference(r)) name += " (reference)";
            std::string st = r.done() ? "" : "*";
            st += status_text(r);
            if (!r.done()) st += "*";
            md << "| " << name << " | " << st << " | " << md_escape(r.ladder) << " | "
               << md_escape(r.label) << " | " << young(r.young_modulus) << " | "
               << plain(r.dt_over_rayleigh) << " | " << plain(r.periods, "%g") << " | " << wall(r)
               << " | " << plain(r.particle_steps) << " | " << times(r.speedup) << " |";
            for (const auto& m : hl) md << " " << percent(lookup(r.error_vs_reference, m)) << " |";
            md << " " << percent(s.max_error(r), false) << " | " << (on_front ? "✓" : "") << " |\n";
        }
        if (any_packing_included(s)) md << "\n" << kDagger << "\n";
        if (!rest.empty()) {
            md << "\nEnergy and Ψ metrics, error vs reference:\n\n| rung | status |";
            for (const auto& m : rest) md << " " << md_escape(m) << " |";
            md << "\n|---|---|";
            for (size_t i = 0; i < rest.size(); ++i) md << "---|";
            md << "\n";
            if (ref) {
                md << "| reference value | |";
                for (const auto& m : rest)
                    md << " " << plain(lookup(ref->values, m), "%.4g") << " |";
                md << "\n";
            }
            for (const auto& r : s.rungs) {
                md << "| " << md_escape(r.name) << (r.is_profile() ? " (profile)" : "") << " | "
                   << status_text(r) << " |";
                for (const auto& m : rest)
                    md << " " << percent(lookup(r.error_vs_reference, m)) << " |";
                md << "\n";
            }
        }
        std::string fr;
        for (const auto& n : front) fr += (fr.empty() ? "" : " → ") + n;
        md << "\nPareto front (cheapest first): "
           << (fr.empty() ? std::string("none (no done rung with a wall time and an error)") : fr)
           << ".";
        if (auto sc = realisation_scatter(s))
            md << " Seed-to-seed scatter (realisation rungs): max headline difference from the "
                  "same settings with the first seed, "
               << percent(sc, false) << "; smaller errors do not distinguish settings.";
        md << "\n\n";
        auto f = figures.find(s.case_name);
        if (f != figures.end() && f->second.ok)
            md << "![Pareto plot, " << s.case_name << "](plots/" << f->second.file << ")\n";
        else
            md << "Pareto plot omitted — "
               << (f != figures.end()      ? f->second.reason
                   : plots_message.empty() ? std::string("no figure written")
                                           : plots_message)
               << "\n";
    }
    return md.str();
}

}  // namespace bb::report
