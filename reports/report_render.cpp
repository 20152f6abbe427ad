// The report as Markdown (report.md) and as one self-contained HTML page (index.html).
#include <cctype>
#include <sstream>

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

void md_groups(const Outcome& res, std::ostringstream& md) {
    for (const auto& g : groups()) {
        if (!res.per_group.count(g)) continue;
        md << "\n## " << g << "\n\n" << counts_line(g, res.per_group.at(g)) << "\n\n";
        md << "| key | case | published | ours | difference | band | why this band | status | "
              "note |\n|---|---|---|---|---|---|---|---|---|\n";
        for (const auto& r : res.rows) {
            if (r.group != g) continue;
            md << "| " << md_cell(r.key) << " | " << md_cell(r.case_name) << " | "
               << fmt(r.published) << " | " << fmt(r.ours) << " | " << fmt(r.difference) << " | "
               << md_cell(r.tolerance) << " | " << md_cell(r.tolerance_reason) << " | " << r.status
               << " | " << md_cell(r.note) << " |\n";
        }
    }
}

// ---- HTML -----------------------------------------------------------------------------------

const char* kStyle =
    "body{font-family:sans-serif;margin:2em;max-width:1200px}"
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

void html_summary(const Outcome& res, std::ostringstream& h) {
    h << "<h2>Summary</h2>\n<ul id=\"summary\">\n";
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
    h << "<p>Statuses:</p><ul class=\"small\">";
    for (const auto& [s, what] : status_legend())
        h << "<li><b>" << esc(s) << "</b>: " << esc(what) << "</li>";
    h << "</ul>\n";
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

void html_plots(const PlotSet& plots, const std::filesystem::path& plots_dir,
                std::ostringstream& h) {
    h << "<h2>Plots</h2>\n";
    if (!plots.message.empty()) h << "<p>" << esc(plots.message) << "</p>\n";
    for (const auto& p : plots.plots) {
        if (p.ok)
            h << "<figure><img alt=\"" << esc(p.title) << "\" src=\"data:image/png;base64,"
              << base64(image_bytes((plots_dir / p.file).string())) << "\"><figcaption>"
              << esc(p.title) << "</figcaption></figure>\n";
        else
            h << "<p>" << esc(p.title) << ": omitted — " << esc(p.reason) << "</p>\n";
    }
}

std::string row_class(const std::string& status) {
    if (status == status::kPass) return "pass";
    if (status == status::kFail || status == status::kDoesNotHold) return "fail";
    if (status == status::kHolds) return "model";
    return "notrun";
}

void html_groups(const Outcome& res, std::ostringstream& h) {
    for (const auto& g : groups()) {
        if (!res.per_group.count(g)) continue;
        h << "<h2 id=\"" << anchor(g) << "\">" << esc(g) << "</h2>\n<p>"
          << esc(counts_line(g, res.per_group.at(g))) << "</p>\n"
          << "<table><tr><th>key</th><th>case</th><th>published</th><th>ours</th>"
          << "<th>difference</th><th>band</th><th>why this band</th><th>status</th>"
          << "<th>note</th></tr>\n";
        for (const auto& r : res.rows) {
            if (r.group != g) continue;
            h << "<tr class=\"" << row_class(r.status) << "\"><td>" << esc(r.key) << "</td><td>"
              << esc(r.case_name) << "</td><td>" << fmt(r.published) << "</td><td>" << fmt(r.ours)
              << "</td><td>" << fmt(r.difference) << "</td><td>" << esc(r.tolerance)
              << "</td><td class=\"small\">" << esc(r.tolerance_reason) << "</td><td>" << r.status
              << "</td><td>" << esc(r.note) << "</td></tr>\n";
        }
        h << "</table>\n";
    }
}

}  // namespace

std::string render_markdown(const Options& opt, const Inputs& in, const Outcome& res,
                            const PlotSet& plots) {
    std::ostringstream md;
    md << "# bafflebench — comparison with Zhang & Huang\n\n" << header_note(opt, in) << "\n\n";
    md << "Statuses:\n\n";
    for (const auto& [s, what] : status_legend()) md << "- `" << s << "`: " << what << "\n";
    md << "\n## Summary\n\n";
    for (const auto& l : res.summary_lines) md << "- " << l << "\n";
    md_stats(res, md);
    md << "\n## Speed against accuracy\n\n"
       << tradeoff_markdown(in.trade, plots.trade_figures, plots.message);
    md_fit(in.fit, md);
    md << "\n## Plots\n\n";
    if (!plots.message.empty()) md << plots.message << "\n";
    for (const auto& p : plots.plots) {
        if (p.ok)
            md << "![" << p.title << "](plots/" << p.file << ")\n\n";
        else
            md << "- " << p.title << ": omitted — " << p.reason << "\n";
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
      << "<p>" << esc(header_note(opt, in)) << "</p>\n";
    html_summary(res, h);
    h << "<h2 id=\"speed-against-accuracy\">Speed against accuracy</h2>\n"
      << tradeoff_html(in.trade, plots.trade_figures, plots.message);
    html_fit(in.fit, h);
    html_plots(plots, plots_dir, h);
    html_groups(res, h);
    h << "<h2>Supported claim metrics</h2>\n<ul>";
    for (const auto& [m, d] : supported_metrics())
        h << "<li><code>" << esc(m) << "</code>: " << esc(d) << "</li>";
    h << "</ul>\n</body></html>\n";
    return h.str();
}

}  // namespace bb::report::detail
