// "Why we differ" in HTML, Markdown and diff.json (why_differ.hpp). The table is built once as
// text cells and written in either form.
#include <sstream>

#include "text.hpp"
#include "why_differ.hpp"

namespace bb::report {

namespace {

const char* kRule =
    "Offset o = (ours − paper) / |paper|. It needs no explanation when |o| ≤ b, b = max(s, t): s "
    "the realisation scatter (the largest difference of another packing seed from its base in the "
    "trade study), t the cell's tolerance as a fraction of the published value. An effect e (the "
    "relative change of our value when one setting or choice is switched toward the paper's or to "
    "the other option, from the trade study) explains o when its sign is opposite to o's, |e| > s "
    "(beyond the scatter), and the offset it leaves, (1 + o)(1 + e) − 1, is within ±b; it partly "
    "explains o when its sign is opposite, |e| > s, and it leaves a smaller offset outside ±b. "
    "Effects are measured on this case at the trade study's settings and assumed to carry over as "
    "factors. 'at paper fidelity' is the paper rung's offset where that rung ran (its column: the "
    "paper's stiffness, time step and width at once), else o with the stiffness and width effects "
    "applied. Marks: ● "
    "explains, ◐ partly explains, ○ does not, · within the scatter.";

std::string mark(const std::string& v) {
    if (v == verdict::kExplains) return " ●";
    if (v == verdict::kPartly) return " ◐";
    if (v == verdict::kNo) return " ○";
    if (v == verdict::kWithinScatter) return " ·";
    return "";
}

std::string effect_cell(const DifferEffect& e) {
    if (e.value) return percent(e.value) + mark(e.verdict);
    return e.verdict == verdict::kNotApplicable ? "n/a" : "—";
}

std::string num(std::optional<double> v) {
    if (!v) return "—";
    return text::num(*v);
}

// The columns before the effects' (header() and cells() agree on them).
constexpr size_t kFixedColumns = 6;

std::vector<std::string> header(const WhyDiffer& w) {
    std::vector<std::string> h = {"metric", "paper", "ours", "offset", "band", "scatter"};
    for (const auto& c : w.columns) h.push_back(c.name);
    h.push_back("at paper fidelity");
    h.push_back("verdict");
    return h;
}

std::vector<std::string> cells(const WhyDiffer& w, const DifferRow& r) {
    std::vector<std::string> c = {
        r.label,
        num(r.published) + (r.published_source.empty() ? "" : " (" + r.published_source + ")"),
        num(r.ours) + (r.ours_source.empty() ? "" : " (" + r.ours_source + ")"),
        percent(r.offset),
        r.band ? "±" + percent(r.band, false) : "—",
        percent(r.scatter, false)};
    for (const auto& col : w.columns) {
        auto it = r.effects.find(col.name);
        c.push_back(it == r.effects.end() ? "—" : effect_cell(it->second));
    }
    c.push_back(percent(r.at_paper_fidelity));
    c.push_back(r.verdict);
    return c;
}

}  // namespace

std::string why_differ_html(const WhyDiffer& w) {
    std::ostringstream h;
    h << "<p>" << html_escape(kRule) << "</p>\n<p class=\"small\">Ours: " << html_escape(w.profile)
      << ".</p>\n";
    for (const auto& n : w.notes) h << "<p class=\"small\">" << html_escape(n) << ".</p>\n";
    h << "<div class=\"scroll\"><table class=\"trade why\" id=\"why-table\"><tr>";
    for (const auto& x : header(w)) h << "<th>" << html_escape(x) << "</th>";
    h << "</tr>\n";
    for (const auto& r : w.rows) {
        const bool open = r.verdict == "not explained" || r.verdict.rfind("partly", 0) == 0;
        const bool closed =
            r.verdict.rfind("agrees", 0) == 0 || r.verdict.rfind("explained", 0) == 0;
        h << "<tr" << (open ? " class=\"fail\"" : closed ? " class=\"pass\"" : "") << ">";
        const auto c = cells(w, r);
        for (size_t i = 0; i < c.size(); ++i) {
            // An effect's cell says in its title where the number comes from, or why there is none.
            const size_t col = i >= kFixedColumns && i < kFixedColumns + w.columns.size()
                                   ? i - kFixedColumns
                                   : w.columns.size();
            auto e = col < w.columns.size() ? r.effects.find(w.columns[col].name) : r.effects.end();
            h << "<td"
              << (e != r.effects.end() && !e->second.note.empty()
                      ? " title=\"" + html_escape(e->second.note) + "\""
                      : "")
              << ">" << html_escape(c[i]) << "</td>";
        }
        h << "</tr>\n";
    }
    h << "</table></div>\n<ul class=\"small\">";
    for (const auto& c : w.columns)
        h << "<li><b>" << html_escape(c.name) << "</b>: " << html_escape(c.label) << "</li>";
    h << "</ul>\n";
    return h.str();
}

std::string why_differ_markdown(const WhyDiffer& w) {
    std::ostringstream md;
    md << kRule << "\n\nOurs: " << w.profile << ".\n\n";
    for (const auto& n : w.notes) md << n << ".\n\n";
    const auto head = header(w);
    md << "|";
    for (const auto& x : head) md << " " << md_escape(x) << " |";
    md << "\n|";
    for (size_t i = 0; i < head.size(); ++i) md << "---|";
    md << "\n";
    for (const auto& r : w.rows) {
        md << "|";
        for (const auto& x : cells(w, r)) md << " " << md_escape(x) << " |";
        md << "\n";
    }
    md << "\n";
    for (const auto& c : w.columns) md << "- " << c.name << ": " << md_escape(c.label) << "\n";
    return md.str();
}

json::Value why_differ_json(const WhyDiffer& w) {
    auto opt = [](std::optional<double> v) { return v ? json::Value(*v) : json::Value(nullptr); };
    json::Array cols, rows;
    for (const auto& c : w.columns)
        cols.push_back(json::Object{{"name", c.name}, {"kind", c.kind}, {"label", c.label}});
    for (const auto& r : w.rows) {
        json::Object eff;
        for (const auto& [n, e] : r.effects)
            eff[n] =
                json::Object{{"value", opt(e.value)}, {"verdict", e.verdict}, {"note", e.note}};
        json::Array ex, part;
        for (const auto& x : r.explained_by) ex.push_back(x);
        for (const auto& x : r.partly_explained_by) part.push_back(x);
        rows.push_back(json::Object{{"label", r.label},
                                    {"metric", r.metric},
                                    {"variant", r.variant},
                                    {"published", opt(r.published)},
                                    {"published_source", r.published_source},
                                    {"ours", opt(r.ours)},
                                    {"ours_source", r.ours_source},
                                    {"offset", opt(r.offset)},
                                    {"band", opt(r.band)},
                                    {"scatter", opt(r.scatter)},
                                    {"scatter_from", r.scatter_from},
                                    {"effects", eff},
                                    {"at_paper_fidelity", opt(r.at_paper_fidelity)},
                                    {"explained_by", ex},
                                    {"partly_explained_by", part},
                                    {"verdict", r.verdict}});
    }
    json::Array notes;
    for (const auto& n : w.notes) notes.push_back(n);
    return json::Object{{"case", w.stem},  {"rule", kRule}, {"profile", w.profile},
                        {"columns", cols}, {"rows", rows},  {"notes", notes}};
}

}  // namespace bb::report
