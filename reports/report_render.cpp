// The report as Markdown (report.md) and as one self-contained HTML page (index.html).
#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "budget.hpp"
#include "psi_normalisation.hpp"
#include "report_internal.hpp"
#include "summary_stats.hpp"

namespace bb::report::detail {

namespace {

std::string esc(const std::string& s) { return html_escape(s); }
std::string md_cell(const std::string& s) { return md_escape(s); }

std::string anchor(const std::string& s) {
    std::string o;
    for (char c : s) o += std::isalnum(static_cast<unsigned char>(c)) ? char(std::tolower(c)) : '-';
    return o;
}

// What the per-table statistics are, in one sentence.
const char* kFirstScreenIntro =
    "Per table and quantity: cells within the paper's resolution between neighbouring cells "
    "(the tolerance verdict); cells whose difference is within 2σ of our own run-to-run noise "
    "(the noise verdict, σ from seed replicas; see Summary); the mean signed offset "
    "(ours − published) / |published| with its 95 % Student-t interval; the verdict in words.";

const char* kStatsIntro =
    "Signed relative error (ours − published) / |published| of the cells compared (both values "
    "present); median and interquartile range (25th to 75th percentile, linear interpolation "
    "between order statistics) per table and quantity.";

std::string header_note(const Options& opt, const Inputs& in) {
    return "Generated from files only (results: " + opt.results_dir +
           ", reference tables: " + in.ref_dir + ").";
}

// ---- Markdown -------------------------------------------------------------------------------

void md_fit(const FitSummary& fit, std::ostringstream& md) {
    md << "\n## Fit (Eqs. 19–21)\n\n";
    if (!fit.present) {
        md << fit.note << "\n";
        return;
    }
    md << "Source: " << (fit.source.empty() ? "—" : fit.source) << "\n\n";
    md << "| equation | coefficient | published | ours | std. error |\n|---|---|---|---|---|\n";
    for (const auto& c : fit.coefficients)
        md << "| " << c.equation << " | " << md_cell(c.name) << " | " << fmt(c.published) << " | "
           << fmt(c.ours) << " | " << fmt(c.std_error) << " |\n";
    for (const auto& [e, r] : fit.rms) md << "\nRMS residual, " << e << ": " << fmt(r) << "\n";
    if (!fit.assumptions.empty()) {
        md << "\nAssumptions:\n\n";
        for (const auto& [k, a] : fit.assumptions) md << "- " << k << ": " << md_cell(a) << "\n";
    }
}

void md_stats(const Outcome& res, std::ostringstream& md) {
    md << "\n### Per table: cells within tolerance and the signed relative error\n\n"
       << kStatsIntro << "\n\n| table | quantity | within tolerance | median error | IQR |\n"
       << "|---|---|---|---|---|\n";
    for (const auto& s : res.stats)
        md << "| " << s.group << " | " << md_cell(s.quantity) << " | " << md_cell(within_text(s))
           << " | " << percent(s.median) << " | "
           << (s.median ? percent(s.q1) + " … " + percent(s.q3) : std::string("—")) << " |\n";
}

// The noise verdict's intro: what σ is, the assumption, and where the model came from.
std::string noise_intro(const Inputs& in) {
    if (!in.noise)
        return "No noise model (experiments/noise/noise_model.json): the cells carry only the "
               "resolution verdict.";
    return "Each compared cell carries ours ± σ, the relative scatter of one run from the noise "
           "model (packing-seed replicas at the '" +
           in.noise->profile +
           "' profile, experiments/noise/). Assumed: the published number is one realisation of "
           "the same physics with the same scatter, so the difference has σ_d = √2 σ, with the "
           "published rounding (u/√12 for a printed unit u) added; `consistent` where |z| = "
           "|ours/published − 1| / σ_d ≤ 2, `differs` beyond. Per quantity, the mean offset with "
           "its 95 % Student-t interval over the cells; the words: differs (interval excludes "
           "0), reproduces (holds 0 and lies within the paper's resolution), cannot decide. "
           "Quick's bias against fast (the bias column, where measured) is that of quick's "
           "stiffness, skin and end time, both profiles on one period: it is not the bias against "
           "the paper's own set-up (fast is one period, quick widens only the cases its width rule "
           "names), so the words are about our profile, not about the physics at paper "
           "fidelity.";
}

std::string noise_cells(const Row& r) {
    if (!r.sigma)
        return "— | — | " + (r.noise_verdict.empty() ? std::string("—") : r.noise_verdict);
    char b[96];
    std::snprintf(b, sizeof b, "±%.1f %% | %+.2f | ", 100 * *r.sigma, r.z ? *r.z : NAN);
    return b + r.noise_verdict;
}

void md_groups(const Outcome& res, std::ostringstream& md) {
    for (const auto& g : groups()) {
        if (!res.per_group.count(g)) continue;
        md << "\n## " << g << "\n\n" << counts_line(g, res.per_group.at(g)) << "\n\n";
        const bool table = g.rfind("Table ", 0) == 0;
        md << "| key | case | published | ours | difference | band | why this band | "
           << (table ? "resolution verdict | σ of one run | z | noise verdict" : "status")
           << " | note |\n|---|---|---|---|---|---|---|---|" << (table ? "---|---|---|" : "")
           << "---|\n";
        for (const auto& r : res.rows) {
            if (r.group != g) continue;
            md << "| " << md_cell(r.key) << " | " << md_cell(r.case_name) << " | "
               << fmt(r.published) << " | " << fmt(r.ours) << " | " << fmt(r.difference) << " | "
               << md_cell(r.tolerance) << " | " << md_cell(r.tolerance_reason) << " | " << r.status
               << (table ? " | " + noise_cells(r) : std::string()) << " | " << md_cell(r.note)
               << " |\n";
        }
    }
}

// ---- HTML -----------------------------------------------------------------------------------

const char* kStyle =
    "body{font-family:sans-serif;margin:0.6em 1em;max-width:1380px}"
    "h1{font-size:1.45em;margin:0.2em 0}"
    "#first-screen{display:flex;gap:14px;align-items:flex-start}"
    "#parity{flex:0 0 auto;margin:0}#parity img{width:702px;max-width:702px}"
    "#parity .placeholder{width:680px;height:200px;border:1px dashed #aaa;padding:10px}"
    "#glance{flex:1 1 auto;min-width:0;font-size:88%}#glance p{margin:0.3em 0}"
    "#table-summary{margin:0.3em 0;font-size:95%}#table-summary td,#table-summary th"
    "{padding:1px 5px}#table-summary .band{font-size:85%;color:#555}"
    "#table-summary td.num{text-align:right}#table-summary td{white-space:nowrap}"
    "#conditions{margin:0.3em 0;padding-left:1.2em}#conditions li{margin:0.15em 0}"
    ".disagree{color:#a00}.conv tr.derived td{font-style:italic}.conv tr.rule td{font-weight:bold}"
    ".figrow{display:flex;flex-wrap:wrap;gap:12px;align-items:flex-start;margin:1em 0}"
    ".figrow figure{flex:0 1 900px;margin:0}.figrow .omitted{flex:0 1 900px}"
    ".figrow .beside{flex:1 1 380px;min-width:0;font-size:82%}"
    ".figrow .beside table{width:100%;margin:0}"
    "table{border-collapse:collapse;margin:1em 0;font-size:90%}"
    "td,th{border:1px solid #bbb;padding:2px 6px;text-align:left}"
    ".profile{background:#fff3c4}.profile td:first-child{border-left:4px solid #c98f00;"
    "font-weight:bold}.reference td:first-child{font-weight:bold}"
    ".pass{background:#d8f5d0}.fail{background:#f8d0d0}.notrun{background:#eee;color:#666}"
    ".model{background:#dde8f8}"
    ".trade{font-size:80%}.trade td{white-space:nowrap}.trade td.label{white-space:normal}"
    ".trade .worst{font-weight:bold}.refvalues{font-style:italic;color:#444}"
    ".badge{font-size:75%;font-weight:normal;background:#c98f00;color:#fff;"
    "border-radius:3px;padding:0 3px;margin-left:4px}.badge.ref{background:#555}"
    ".small{font-size:85%;color:#555}.scroll{overflow-x:auto;max-width:100%}"
    "img{max-width:100%;border:1px solid #ddd}figure{margin:1em 0}";

// The parity plot, or why it is missing.
void html_parity(const PlotSet& plots, const std::filesystem::path& plots_dir,
                 std::ostringstream& h) {
    h << "<figure id=\"parity\">";
    if (plots.parity.ok)
        h << "<img alt=\"" << esc(plots.parity.title) << "\" src=\"data:image/png;base64,"
          << base64(image_bytes((plots_dir / plots.parity.file).string())) << "\">";
    else
        h << "<p class=\"placeholder\">Parity plot (ours against published, every compared "
             "table cell) omitted — "
          << esc(plots.message.empty() ? plots.parity.reason : plots.message) << "</p>";
    h << "</figure>\n";
}

// Per table and quantity, the first screen's answer: cells within the paper's resolution,
// cells consistent with our noise at 2σ, the mean offset with its 95 % interval, the fidelity's
// bias against fast and the offset expected at fast (where measured), and the verdict in words.
void html_stats_table(const Inputs& in, const Outcome& res, std::ostringstream& h) {
    h << "<table id=\"table-summary\"><tr><th>table</th><th>quantity</th><th>within "
         "resolution</th><th>within 2σ</th><th>mean offset, % [95 % CI]</th><th>bias; at "
         "fast*</th><th>verdict</th></tr>\n";
    for (size_t i = 0; i < res.stats.size(); ++i) {
        const ErrorStats& s = res.stats[i];
        size_t span = 1;
        while (i + span < res.stats.size() && res.stats[i + span].group == s.group) ++span;
        const bool first = i == 0 || res.stats[i - 1].group != s.group;
        char ci[96] = "—";
        if (s.mean)
            std::snprintf(ci, sizeof ci, "%+.1f [%+.1f, %+.1f]", 100 * *s.mean, 100 * *s.ci_low,
                          100 * *s.ci_high);
        std::string verdict = noise::quantity_verdict(s);
        if (verdict.rfind("not judged (", 0) == 0)
            verdict = verdict.substr(12, verdict.size() - 13);  // "no noise model"
        h << "<tr>";
        if (first)
            h << "<td rowspan=\"" << span << "\"><a href=\"#" << anchor(s.group) << "\">"
              << esc(s.group) << "</a></td>";
        h << "<td>" << esc(s.quantity) << "</td><td class=\"num\">"
          << (s.compared ? std::to_string(s.within) + " of " + std::to_string(s.compared)
                         : std::string("none"))
          << (s.compared < s.cells
                  ? " <span class=\"band\">(" + std::to_string(s.cells) + " cells)</span>"
                  : std::string())
          << "</td><td class=\"num\">"
          << (s.noise_judged
                  ? std::to_string(s.consistent) + " of " + std::to_string(s.noise_judged)
                  : std::string("—"))
          << "</td><td class=\"num\">" << ci << "</td><td class=\"num\">"
          << esc(noise::bias_cell(s, in.bias ? &*in.bias : nullptr, false)) << "</td><td>"
          << esc(verdict) << "</td></tr>\n";
    }
    h << "</table>\n<p class=\"small\">* "
      << (in.bias ? "quick's bias against fast (quick / fast − 1, %, paired over the bias set; "
                    "intervals in the report.md verdict table and "
                    "experiments/noise/fidelity_bias.txt) and the mean offset expected at fast; "
                    "both on one period, so the verdict is about the quick profile. "
                  : "quick's bias against fast and the offset expected there: not measured, so "
                    "the verdict is about the quick profile. ")
      << "Medians, IQRs and bands: Summary, below.</p>\n";
}

// What a reader sees without scrolling: the parity plot, the per-table errors, the conditions.
void html_first_screen(const Inputs& in, const Outcome& res, const PlotSet& plots,
                       const std::filesystem::path& plots_dir, std::ostringstream& h) {
    h << "<div id=\"first-screen\">\n";
    html_parity(plots, plots_dir, h);
    h << "<div id=\"glance\">\n<p id=\"overall\"><b>"
      << esc(counts_line("Overall (our simulations against the paper)", res.overall))
      << "</b></p>\n<p class=\"small\">" << esc(kFirstScreenIntro) << "</p>\n";
    html_stats_table(in, res, h);
    h << "<ul id=\"conditions\">";
    for (const auto& l : in.conditions.lines())
        h << "<li" << (l.disagree ? " class=\"disagree\"" : "") << "><b>" << esc(l.label)
          << "</b>: " << esc(l.text) << "</li>";
    h << "</ul>\n</div>\n</div>\n";
}

void html_summary(const Inputs& in, const Outcome& res, std::ostringstream& h) {
    h << "<h2>Summary</h2>\n<p class=\"small\">" << esc(noise_intro(in)) << "</p>\n"
      << "<table id=\"spread-summary\"><tr><th>table</th><th>quantity</th><th>within band</th>"
      << "<th>band</th><th>median error</th><th>IQR of the error</th><th>typical σ_d</th></tr>\n";
    for (const auto& s : res.stats) {
        char sd[32] = "—";
        if (s.sigma_d_median) std::snprintf(sd, sizeof sd, "%.1f %%", 100 * *s.sigma_d_median);
        h << "<tr><td>" << esc(s.group) << "</td><td>" << esc(s.quantity) << "</td><td>"
          << esc(within_text(s)) << "</td><td class=\"band\">" << esc(s.band)
          << "</td><td class=\"num\">" << percent(s.median) << "</td><td class=\"num\">"
          << esc(s.median ? percent(s.q1) + " … " + percent(s.q3) : std::string("—"))
          << "</td><td class=\"num\">" << sd << "</td></tr>\n";
    }
    h << "</table>\n<p class=\"small\">" << esc(kStatsIntro) << "</p>\n<ul id=\"summary\">\n";
    for (const auto& l : res.summary_lines) h << "<li>" << esc(l) << "</li>\n";
    h << "</ul>\n<table><tr><th>group</th><th>pass</th><th>fail</th><th>not run</th>"
      << "<th>no data</th><th>not judged</th><th>total</th></tr>\n";
    auto line = [&](const std::string& label, const Counts& c, bool link) {
        h << "<tr><td>"
          << (link ? "<a href=\"#" + anchor(label) + "\">" + esc(label) + "</a>"
                   : "<b>" + esc(label) + "</b>")
          << "</td><td>" << c.pass << "</td><td>" << c.fail << "</td><td>" << c.not_run
          << "</td><td>" << c.no_data << "</td><td>" << c.not_judged << "</td><td>" << c.total()
          << "</td></tr>\n";
    };
    for (const auto& g : groups())
        if (is_simulation_group(g) && res.per_group.count(g)) line(g, res.per_group.at(g), true);
    line("overall (simulations)", res.overall, false);
    h << "</table>\n";
    if (res.per_group.count(kModelGroup)) {
        const Counts& m = res.per_group.at(kModelGroup);
        h << "<p><a href=\"#" << anchor(kModelGroup) << "\">" << kModelGroup
          << "</a> (the analytical model alone, not counted above): " << m.holds << " hold, "
          << m.does_not_hold << " do not hold, " << m.no_data + m.not_judged
          << " not evaluated.</p>\n";
    }
    if (res.per_group.count(kRunConditionGroup)) {
        const Counts& m = res.per_group.at(kRunConditionGroup);
        h << "<p><a href=\"#" << anchor(kRunConditionGroup) << "\">" << kRunConditionGroup
          << "</a> (what was run, not counted above): " << m.pass << " met, " << m.fail
          << " not met, " << m.not_run << " not run.</p>\n";
    }
    h << "<p>Statuses:</p><ul class=\"small\">";
    for (const auto& [s, what] : status_legend())
        h << "<li><b>" << esc(s) << "</b>: " << esc(what) << "</li>";
    h << "</ul>\n";
}

// Results of the older format record their choices as one text: shown here in full.
void html_choices_prose(const Inputs& in, std::ostringstream& h) {
    for (const auto& [text, cases] : in.conditions.choices_prose.by_value)
        h << "<p class=\"small\"><b>Choices as recorded</b> (" << cases.size()
          << " case(s)): " << esc(text) << "</p>\n";
}

void html_fit(const FitSummary& fit, std::ostringstream& h) {
    h << "<h2>Fit (Eqs. 19–21)</h2>\n";
    if (!fit.present) {
        h << "<p>" << esc(fit.note) << "</p>\n";
        return;
    }
    h << "<p>Source: " << esc(fit.source.empty() ? "—" : fit.source) << "</p>\n"
      << "<table><tr><th>equation</th><th>coefficient</th><th>published</th><th>ours</th>"
      << "<th>std. error</th></tr>\n";
    for (const auto& c : fit.coefficients)
        h << "<tr><td>" << esc(c.equation) << "</td><td>" << esc(c.name) << "</td><td>"
          << fmt(c.published) << "</td><td>" << fmt(c.ours) << "</td><td>" << fmt(c.std_error)
          << "</td></tr>\n";
    h << "</table>\n";
    for (const auto& [e, r] : fit.rms)
        h << "<p>RMS residual, " << esc(e) << ": " << fmt(r) << "</p>\n";
    if (!fit.assumptions.empty()) {
        h << "<p>Assumptions:</p><ul>";
        for (const auto& [k, a] : fit.assumptions)
            h << "<li>" << esc(k) << ": " << esc(a) << "</li>";
        h << "</ul>\n";
    }
}

std::string row_class(const std::string& status) {
    if (status == status::kPass) return "pass";
    if (status == status::kFail || status == status::kDoesNotHold) return "fail";
    if (status == status::kHolds) return "model";
    return "notrun";
}
// The claims whose source names the figure of plot `id` ("fig3" <- "Fig. 3a; Text ...").
std::vector<const Row*> claims_beside(const Outcome& res, const std::string& id) {
    std::vector<const Row*> out;
    if (id.rfind("fig", 0) != 0) return out;
    const std::string want = id.substr(3);
    for (const auto& r : res.rows) {
        if (r.group != "Claims" && r.group != kModelGroup) continue;
        for (size_t at = r.source.find("Fig. "); at != std::string::npos;
             at = r.source.find("Fig. ", at + 5)) {
            size_t end = at + 5;
            while (end < r.source.size() && std::isdigit(static_cast<unsigned char>(r.source[end])))
                ++end;
            if (r.source.substr(at + 5, end - at - 5) == want) {
                out.push_back(&r);
                break;
            }
        }
    }
    return out;
}

std::string claim_id(const Row& r) { return r.key.substr(0, r.key.find(' ')); }

void html_claims_beside(const std::vector<const Row*>& claims, std::ostringstream& h) {
    if (claims.empty()) return;
    h << "<div class=\"beside\"><table><tr><th>claim it checks</th><th>published</th><th>ours</th>"
      << "<th>status</th></tr>\n";
    for (const Row* r : claims)
        h << "<tr class=\"" << row_class(r->status) << "\"><td><a href=\"#" << anchor(r->group)
          << "\">" << esc(claim_id(*r)) << "</a><br><span class=\"small\">" << esc(r->note)
          << "</span></td><td>" << fmt(r->published) << "</td><td>" << fmt(r->ours) << "</td><td>"
          << r->status << "</td></tr>\n";
    h << "</table>\n";
}

void html_plots(const PlotSet& plots, const Outcome& res, const std::filesystem::path& plots_dir,
                std::ostringstream& h) {
    h << "<h2>Plots</h2>\n<p>The paper's figures we draw from the results, each beside the "
         "published claims it checks.</p>\n";
    if (!plots.message.empty()) h << "<p>" << esc(plots.message) << "</p>\n";
    for (const auto& p : plots.plots) {
        h << "<div class=\"figrow\" id=\"plot-" << esc(p.id) << "\">";
        if (p.ok)
            h << "<figure><img alt=\"" << esc(p.title) << "\" src=\"data:image/png;base64,"
              << base64(image_bytes((plots_dir / p.file).string())) << "\"><figcaption>"
              << esc(p.title) << "</figcaption></figure>\n";
        else
            h << "<p class=\"omitted\">" << esc(p.title) << ": omitted — " << esc(p.reason)
              << "</p>\n";
        html_claims_beside(claims_beside(res, p.id), h);
        h << "</div>\n";
    }
}

void html_groups(const Outcome& res, std::ostringstream& h) {
    for (const auto& g : groups()) {
        if (!res.per_group.count(g)) continue;
        h << "<h2 id=\"" << anchor(g) << "\">" << esc(g) << "</h2>\n<p>"
          << esc(counts_line(g, res.per_group.at(g))) << "</p>\n"
          << "<table><tr><th>key</th><th>case</th><th>published</th><th>ours</th>"
          << "<th>difference</th><th>band</th><th>why this band</th><th>"
          << (g.rfind("Table ", 0) == 0 ? "resolution verdict</th><th>σ of one run</th><th>z</th>"
                                          "<th>noise verdict"
                                        : "status")
          << "</th><th>note</th></tr>\n";
        for (const auto& r : res.rows) {
            if (r.group != g) continue;
            h << "<tr class=\"" << row_class(r.status) << "\"><td>" << esc(r.key) << "</td><td>"
              << esc(r.case_name) << "</td><td>" << fmt(r.published) << "</td><td>" << fmt(r.ours)
              << "</td><td>" << fmt(r.difference) << "</td><td>" << esc(r.tolerance)
              << "</td><td class=\"small\">" << esc(r.tolerance_reason) << "</td><td>" << r.status;
            if (g.rfind("Table ", 0) == 0) {
                std::string c = noise_cells(r);
                for (size_t at = c.find(" | "); at != std::string::npos; at = c.find(" | "))
                    c.replace(at, 3, "</td><td>");
                h << "</td><td>" << c;
            }
            h << "</td><td>" << esc(r.note) << "</td></tr>\n";
        }
        h << "</table>\n";
    }
}

}  // namespace

std::string render_markdown(const Options& opt, const Inputs& in, const Outcome& res,
                            const PlotSet& plots) {
    std::ostringstream md;
    md << "# bafflebench — comparison with Zhang & Huang\n\n" << header_note(opt, in) << "\n\n";
    if (plots.parity.ok)
        md << "![" << plots.parity.title << "](plots/" << plots.parity.file << ")\n\n";
    md << "### Against our own noise, per quantity\n\n"
       << noise_intro(in) << "\n\n"
       << noise::verdict_table_markdown(res.stats, in.bias ? &*in.bias : nullptr) << "\n";
    md << "Statuses (the resolution verdict: within the paper's resolution between "
          "neighbouring cells, or not):\n\n";
    for (const auto& [s, what] : status_legend()) md << "- `" << s << "`: " << what << "\n";
    md << "\n## Summary\n\n";
    for (const auto& l : res.summary_lines) md << "- " << l << "\n";
    md << "\nRun conditions:\n\n";
    for (const auto& l : in.conditions.lines())
        md << "- " << l.label << ": " << md_cell(l.text) << (l.disagree ? " **(differs)**" : "")
           << "\n";
    for (const auto& [text, cases] : in.conditions.choices_prose.by_value)
        md << "- Choices as recorded (" << cases.size() << " case(s)): " << md_cell(text) << "\n";
    md_stats(res, md);
    md << "\n## Speed against accuracy\n\n"
       << tradeoff_markdown(in.trade, plots.trade_figures, plots.message);
    md << "\n## A force that converges\n\n" << convergence_markdown(in.convergence);
    md << "\n## Why we differ (10 mm at 35°)\n\n" << why_differ_markdown(in.why);
    if (in.budget)
        md << "\n## Why we differ across the envelope (error budget)\n\n"
           << budget::markdown_of(*in.budget, in.budget_source);
    md_fit(in.fit, md);
    md << "\n### Ψ by normalisation\n\n" << psi_markdown(psi_by_size(in.cases));
    md << "\n## Plots\n\n";
    if (!plots.message.empty()) md << plots.message << "\n";
    for (const auto& p : plots.plots) {
        if (p.ok)
            md << "![" << p.title << "](plots/" << p.file << ")\n\n";
        else
            md << "- " << p.title << ": omitted — " << p.reason << "\n\n";
        const auto claims = claims_beside(res, p.id);
        if (claims.empty()) continue;
        md << "| claim it checks | published | ours | status |\n|---|---|---|---|\n";
        for (const Row* r : claims)
            md << "| " << claim_id(*r) << ": " << md_cell(r->note) << " | " << fmt(r->published)
               << " | " << fmt(r->ours) << " | " << r->status << " |\n";
        md << "\n";
    }
    md_groups(res, md);
    md << "\n## Supported claim metrics\n\n";
    for (const auto& [m, d] : supported_metrics()) md << "- `" << m << "`: " << md_cell(d) << "\n";
    return md.str();
}

std::string render_html(const Options& opt, const Inputs& in, const Outcome& res,
                        const PlotSet& plots, const std::filesystem::path& plots_dir) {
    std::ostringstream h;
    h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
      << "<title>bafflebench comparison report</title><style>" << kStyle
      << "</style></head><body>\n<h1>bafflebench — comparison with Zhang &amp; Huang</h1>\n"
      << "<p class=\"small\">" << esc(header_note(opt, in)) << "</p>\n";
    html_first_screen(in, res, plots, plots_dir, h);
    html_summary(in, res, h);
    html_choices_prose(in, h);
    h << "<h2 id=\"speed-against-accuracy\">Speed against accuracy</h2>\n"
      << tradeoff_html(in.trade, plots.trade_figures, plots.message);
    h << "<h2 id=\"force-convergence\">A force that converges</h2>\n"
      << convergence_html(in.convergence);
    h << "<h2 id=\"why-we-differ\">Why we differ (10 mm at 35°)</h2>\n" << why_differ_html(in.why);
    if (in.budget)
        h << "<h2 id=\"error-budget\">Why we differ across the envelope (error budget)</h2>\n"
          << budget::html_of(*in.budget, in.budget_source);
    html_fit(in.fit, h);
    h << "<h3 id=\"psi-normalisation\">Ψ by normalisation</h3>\n"
      << psi_html(psi_by_size(in.cases));
    html_plots(plots, res, plots_dir, h);
    html_groups(res, h);
    h << "<h2>Supported claim metrics</h2>\n<ul>";
    for (const auto& [m, d] : supported_metrics())
        h << "<li><code>" << esc(m) << "</code>: " << esc(d) << "</li>";
    h << "</ul>\n</body></html>\n";
    return h.str();
}

}  // namespace bb::report::detail
