// The report's "Speed against accuracy" section in HTML and Markdown: per case the reference's
// note, one table row per rung (settings, cost, signed errors of the headline metrics), a second
// table for the energy and Psi metrics, the Pareto front and its plot.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "noise.hpp"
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

// A status longer than this (a failed run's error message) goes to a note under the table, so
// that one message cannot widen the table past the window.
constexpr size_t kInlineStatus = 24;

// The notes of one study's tables: a long status shows as its first word(s) and a numbered
// marker ("failed [1]"), its text listed once under the table.
struct StatusNotes {
    std::vector<std::pair<std::string, std::string>> notes;  // rung, full status
    explicit StatusNotes(const TradeStudy& s) {
        for (const auto& r : s.rungs)
            if (status_text(r).size() > kInlineStatus) notes.push_back({r.name, status_text(r)});
    }
    // The cell's text: the status, or its head and the note's number.
    std::string cell(const TradeRung& r) const {
        const std::string st = status_text(r);
        for (size_t i = 0; i < notes.size(); ++i)
            if (notes[i].first == r.name) {
                const size_t colon = st.find(':');
                std::string head = st.substr(0, std::min(colon, kInlineStatus));
                return head + " [" + std::to_string(i + 1) + "]";
            }
        return st;
    }
};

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

// ---- HTML -------------------------------------------------------------------------------------

void html_study_header(const TradeStudy& s, std::ostringstream& h) {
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
}

void html_headline_row(const TradeStudy& s, const TradeRung& r, const StatusNotes& notes,
                       const std::vector<std::string>& front, std::ostringstream& h) {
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
    h << "</td><td>" << html_escape(notes.cell(r)) << "</td><td>" << html_escape(r.ladder)
      << "</td><td class=\"label\">" << html_escape(r.label) << "</td><td>"
      << young(r.young_modulus) << "</td><td>" << plain(r.dt_over_rayleigh) << "</td><td>"
      << plain(r.periods, "%g") << "</td><td>" << wall(r) << "</td><td>" << plain(r.particle_steps)
      << "</td><td>" << times(r.speedup) << "</td>";
    for (const auto& m : headline(s))
        h << "<td" << (r.done() && m == worst ? " class=\"worst\"" : "") << ">"
          << percent(lookup(r.error_vs_reference, m)) << "</td>";
    h << "<td>" << percent(s.max_error(r), false) << "</td><td>" << (on_front ? "✓" : "")
      << "</td></tr>\n";
}

void html_headline_table(const TradeStudy& s, const StatusNotes& notes, std::ostringstream& h) {
    const auto hl = headline(s);
    const auto front = pareto_front(s);
    const TradeRung* ref = s.rung(s.reference);
    h << "<div class=\"scroll\"><table class=\"trade\"><tr><th>rung</th><th>status</th>"
      << "<th>ladder</th><th>label</th><th>E</th><th>Δt/T_R</th><th>periods</th>"
      << "<th>wall time</th><th>particle-steps</th><th>speed-up vs reference</th>";
    for (const auto& m : hl) h << "<th>" << html_escape(m) << "</th>";
    h << "<th>max |error|</th><th>Pareto front</th></tr>\n";
    if (ref) {
        h << "<tr class=\"refvalues\"><td colspan=\"10\">reference value ("
          << html_escape(s.reference) << ")</td>";
        for (const auto& m : hl) h << "<td>" << plain(lookup(ref->values, m), "%.4g") << "</td>";
        h << "<td></td><td></td></tr>\n";
    }
    for (const auto& r : s.rungs) html_headline_row(s, r, notes, front, h);
    h << "</table></div>\n";
    if (!notes.notes.empty()) {
        h << "<ol class=\"small notes\">";
        for (const auto& [rung, text] : notes.notes)
            h << "<li><b>" << html_escape(rung) << "</b>: " << html_escape(text) << "</li>";
        h << "</ol>\n";
    }
    if (any_packing_included(s)) h << "<p class=\"small\">" << kDagger << "</p>\n";
}

void html_other_table(const TradeStudy& s, const StatusNotes& notes, std::ostringstream& h) {
    const auto rest = others(s);
    if (rest.empty()) return;
    const TradeRung* ref = s.rung(s.reference);
    h << "<p>Energy and Ψ metrics, error vs reference:</p>\n<div class=\"scroll\">"
      << "<table class=\"trade\"><tr><th>rung</th><th>status</th>";
    for (const auto& m : rest) h << "<th>" << html_escape(m) << "</th>";
    h << "</tr>\n";
    if (ref) {
        h << "<tr class=\"refvalues\"><td colspan=\"2\">reference value</td>";
        for (const auto& m : rest) h << "<td>" << plain(lookup(ref->values, m), "%.4g") << "</td>";
        h << "</tr>\n";
    }
    for (const auto& r : s.rungs) {
        std::string cls = r.is_profile() ? "profile" : "";
        if (!r.done()) cls += cls.empty() ? "notrun" : " notrun";
        h << "<tr" << (cls.empty() ? "" : " class=\"" + cls + "\"") << "><td>"
          << html_escape(r.name) << "</td><td>" << html_escape(notes.cell(r)) << "</td>";
        for (const auto& m : rest)
            h << "<td>" << percent(lookup(r.error_vs_reference, m)) << "</td>";
        h << "</tr>\n";
    }
    h << "</table></div>\n";
}

// Each done rung's worst headline error against 2σ_d of the noise model (one run against one):
// which rungs the data tell from the reference and which they do not. Empty without a model.
std::string noise_sentence(const TradeSet& set, const TradeStudy& s) {
    if (!set.noise) return "";
    std::string beyond, within;
    for (const auto& r : s.rungs) {
        if (!r.done() || s.is_reference(r)) continue;
        const std::string m = s.max_error_metric(r);
        const auto e = r.error_vs_reference.find(m);
        const auto two = m.empty() ? std::nullopt : two_sigma_d(set, s.case_name, m);
        if (!two || e == r.error_vs_reference.end()) continue;
        const std::string t =
            r.name + " (" + m + " " + percent(e->second) + " ± " + percent(two, false) + ")";
        std::string& into = std::fabs(e->second) > *two ? beyond : within;
        into += (into.empty() ? "" : ", ") + t;
    }
    if (beyond.empty() && within.empty()) return "";
    return "Against the noise model (each rung and the reference are one run each: 2σ_d = 2√2 σ "
           "of one run, σ at the '" +
           set.noise->profile + "' profile): distinguishable from the reference: " +
           (beyond.empty() ? std::string("none") : beyond) +
           "; within the noise: " + (within.empty() ? std::string("none") : within) + ".";
}

// The front as one line, with the seed-to-seed scatter when realisation rungs ran.
std::string front_sentence(const TradeStudy& s) {
    std::string fr;
    for (const auto& n : pareto_front(s)) fr += (fr.empty() ? "" : " → ") + n;
    std::string out =
        "Pareto front (cheapest first): " +
        (fr.empty() ? std::string("none (no done rung with a wall time and an error)") : fr) + ".";
    if (auto sc = realisation_scatter(s))
        out +=
            " Seed-to-seed scatter (realisation rungs): max headline difference from the same "
            "settings with the first seed, " +
            percent(sc, false) + "; smaller errors do not distinguish settings.";
    if (auto w = same_work_wall_spread(s)) {
        char nums[96];
        std::snprintf(nums, sizeof nums, "%.0f s and %.0f s, %.1fx apart", w->slow_wall,
                      w->fast_wall, w->ratio);
        out += " Wall times are the machine's too: " + w->slow + " and " + w->fast +
               " did the same work (equal particle-steps and skin) in " + nums +
               ", so speed-ups (and the front's order) within that factor do not tell settings "
               "apart.";
    }
    return out;
}

void html_figure(const TradeStudy& s, const std::map<std::string, TradeFigure>& figures,
                 const std::string& plots_message, std::ostringstream& h) {
    auto f = figures.find(s.case_name);
    if (f != figures.end() && f->second.ok) {
        const std::string title = "Pareto plot, " + s.case_name +
                                  ": wall time against max headline |error| (step line: "
                                  "the front; stars: fidelity profiles)";
        h << "<figure><img alt=\"" << html_escape(title) << "\" src=\"data:image/png;base64,"
          << base64(read_bytes(f->second.path)) << "\"><figcaption>" << html_escape(title)
          << "</figcaption></figure>\n";
    } else {
        h << "<p>Pareto plot omitted — "
          << html_escape(f != figures.end()      ? f->second.reason
                         : plots_message.empty() ? std::string("no figure written")
                                                 : plots_message)
          << "</p>\n";
    }
}

// ---- Markdown ---------------------------------------------------------------------------------

void md_study_header(const TradeStudy& s, std::ostringstream& md) {
    md << "\n### " << s.case_name
       << "\n\n**Reference: " << (s.reference.empty() ? "none" : s.reference) << "**"
       << (s.reference_note.empty() ? "" : " — " + s.reference_note) << "\n\n";
    md << "File: `" << s.path << "` ("
       << (s.source == "results" ? "this run's results" : "committed copy") << ")";
    if (!s.generated.empty()) md << "; generated " << s.generated;
    if (!s.revision.empty()) md << "; revision " << s.revision;
    if (!s.machine.empty()) md << "; machine " << s.machine;
    md << ".\n\n";
}

void md_headline_table(const TradeStudy& s, const StatusNotes& notes, std::ostringstream& md) {
    const auto hl = headline(s);
    const auto front = pareto_front(s);
    const TradeRung* ref = s.rung(s.reference);
    md << "| rung | status | ladder | label | E | Δt/T_R | periods | wall time | "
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
        st += md_escape(notes.cell(r));
        if (!r.done()) st += "*";
        md << "| " << name << " | " << st << " | " << md_escape(r.ladder) << " | "
           << md_escape(r.label) << " | " << young(r.young_modulus) << " | "
           << plain(r.dt_over_rayleigh) << " | " << plain(r.periods, "%g") << " | " << wall(r)
           << " | " << plain(r.particle_steps) << " | " << times(r.speedup) << " |";
        for (const auto& m : hl) md << " " << percent(lookup(r.error_vs_reference, m)) << " |";
        md << " " << percent(s.max_error(r), false) << " | " << (on_front ? "✓" : "") << " |\n";
    }
    if (!notes.notes.empty()) md << "\n";
    for (size_t i = 0; i < notes.notes.size(); ++i)
        md << "[" << i + 1 << "] " << notes.notes[i].first << ": "
           << md_escape(notes.notes[i].second) << "\n\n";
    if (any_packing_included(s)) md << "\n" << kDagger << "\n";
}

void md_other_table(const TradeStudy& s, const StatusNotes& notes, std::ostringstream& md) {
    const auto rest = others(s);
    if (rest.empty()) return;
    const TradeRung* ref = s.rung(s.reference);
    md << "\nEnergy and Ψ metrics, error vs reference:\n\n| rung | status |";
    for (const auto& m : rest) md << " " << md_escape(m) << " |";
    md << "\n|---|---|";
    for (size_t i = 0; i < rest.size(); ++i) md << "---|";
    md << "\n";
    if (ref) {
        md << "| reference value | |";
        for (const auto& m : rest) md << " " << plain(lookup(ref->values, m), "%.4g") << " |";
        md << "\n";
    }
    for (const auto& r : s.rungs) {
        md << "| " << md_escape(r.name) << (r.is_profile() ? " (profile)" : "") << " | "
           << md_escape(notes.cell(r)) << " |";
        for (const auto& m : rest) md << " " << percent(lookup(r.error_vs_reference, m)) << " |";
        md << "\n";
    }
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
        const StatusNotes notes(s);
        html_study_header(s, h);
        html_headline_table(s, notes, h);
        html_other_table(s, notes, h);
        h << "<p>" << html_escape(front_sentence(s)) << "</p>\n";
        if (const std::string n = noise_sentence(set, s); !n.empty())
            h << "<p>" << html_escape(n) << "</p>\n";
        html_figure(s, figures, plots_message, h);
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
        const StatusNotes notes(s);
        md_study_header(s, md);
        md_headline_table(s, notes, md);
        md_other_table(s, notes, md);
        md << "\n" << front_sentence(s) << "\n\n";
        if (const std::string n = noise_sentence(set, s); !n.empty()) md << n << "\n\n";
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
