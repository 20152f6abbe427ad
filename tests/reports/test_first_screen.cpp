// What a reader sees first: per table, the cells within tolerance and the median and spread of
// the signed relative error (summary_stats), checked on hand-computed values.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "chromium.hpp"
#include "conditions.hpp"
#include "fixture.hpp"
#include "io/json.hpp"
#include "reference_tables.hpp"
#include "report.hpp"
#include "summary_stats.hpp"
#include "trade_fixture.hpp"
#include "tradeoff.hpp"

namespace {

using bbtest::fs::path;

TEST(SummaryStats, QuantileInterpolatesBetweenOrderStatistics) {
    // Four values given unsorted; sorted 1, 2, 4, 8. Type 7: h = 3p.
    const std::vector<double> v = {8, 1, 4, 2};
    EXPECT_DOUBLE_EQ(*bb::report::quantile(v, 0.0), 1.0);
    EXPECT_DOUBLE_EQ(*bb::report::quantile(v, 0.25), 1.75);  // h 0.75: 1 + 0.75 (2 − 1)
    EXPECT_DOUBLE_EQ(*bb::report::quantile(v, 0.5), 3.0);    // h 1.5: 2 + 0.5 (4 − 2)
    EXPECT_DOUBLE_EQ(*bb::report::quantile(v, 0.75), 5.0);   // h 2.25: 4 + 0.25 (8 − 4)
    EXPECT_DOUBLE_EQ(*bb::report::quantile(v, 1.0), 8.0);
    EXPECT_DOUBLE_EQ(*bb::report::quantile({7.5}, 0.25), 7.5);
    EXPECT_FALSE(bb::report::quantile({}, 0.5));
}

bb::report::Row row(const std::string& group, const std::string& q, const char* st,
                    std::optional<double> pub, std::optional<double> ours) {
    bb::report::Row r;
    r.group = group, r.quantity = q, r.status = st, r.published = pub, r.ours = ours;
    r.tolerance = "±10 % rel";
    return r;
}

TEST(SummaryStats, OnlyJudgedCellsEnterTheErrorAndRelativeEvenWhereTheBandIsAbsolute) {
    using namespace bb::report::status;
    const std::vector<bb::report::Row> rows = {
        row("Table 7", "h_r_peak R1", kPass, 0.2, 0.21),   // +5 %
        row("Table 7", "h_r_peak R1", kFail, 0.1, 0.07),   // −30 %
        row("Table 7", "h_r_peak R1", kNotRun, 0.3, {}),   // a cell, not compared
        row("Table 7", "h_r_peak R1", kNoData, 0.3, {}),   // a cell, not compared
        row("Table 7", "h_r_peak R2", kFail, -0.5, -1.0),  // (−1 + 0.5) / 0.5 = −100 %
        row("Claims", "", kPass, 1.0, 1.0)};               // not a table cell
    const auto s = bb::report::summary_stats(rows);
    ASSERT_EQ(s.size(), 2u);
    EXPECT_EQ(s[0].quantity, "h_r_peak R1");
    EXPECT_EQ(s[0].cells, 4);
    EXPECT_EQ(s[0].compared, 2);
    EXPECT_EQ(s[0].within, 1);
    EXPECT_NEAR(*s[0].median, (0.05 - 0.30) / 2, 1e-12);
    EXPECT_NEAR(*s[0].q1, -0.30 + 0.25 * 0.35, 1e-12);
    EXPECT_NEAR(*s[0].q3, -0.30 + 0.75 * 0.35, 1e-12);
    EXPECT_NEAR(*s[0].iqr(), 0.5 * 0.35, 1e-12);
    EXPECT_NEAR(*s[1].median, -1.0, 1e-12);
    EXPECT_EQ(bb::report::within_text(s[0]), "1 of 2 within ±10 % rel (4 cells)");
}

// Five Table 6 R1 cells at 35° with our peaks at known multiples of the published ones.
TEST(SummaryStats, DiffJsonCarriesTheStatsOfEveryTable) {
    const path root = bbtest::fresh_dir("stats");
    const path ref = bbtest::make_reference(root), res = root / "results";
    const auto t6 = bb::ref::load("table6_peak_force_mono.csv", ref.string());
    // Signed errors −8 %, 0, +5 %, +12 %, +20 %: sorted, median +5 %, q1 (h = 1) 0, q3 (h = 3)
    // +12 %; the fixture's Table 6 band is ±10 %: three within.
    const std::vector<std::pair<double, double>> size_factor = {
        {7, 0.92}, {8, 1.00}, {10, 1.05}, {12.5, 1.12}, {14, 1.20}};
    bbtest::fs::create_directories(res);
    for (const auto& [d, f] : size_factor) {
        const double pub = bb::ref::value(t6, {"F_peak", "mono", d, "", 35.0, "R1"});
        char name[64];
        std::snprintf(name, sizeof name, "mono-d%g-a35-baffle", d);
        bbtest::write_case(res, name, {{"F_R1_peak", pub * f}});
    }
    const auto out = bbtest::run_report(root, ref, false);
    const auto diff = bb::json::parse_file(out.diff_json);
    const bb::json::Value* r1 = nullptr;
    int entries = 0;
    for (const auto& s : diff.at("summary_stats").array()) {
        ++entries;
        if (s.at("group").string() == "Table 6" && s.at("quantity").string() == "F_peak R1")
            r1 = &s;
    }
    // Tables 3, 4, 5: three quantities each; 6, 7: R1 and R2; 8: F R1, F R2, h_r R1.
    EXPECT_EQ(entries, 3 + 3 + 3 + 2 + 2 + 3);
    ASSERT_NE(r1, nullptr);
    EXPECT_EQ(r1->at("cells").number(), 30);  // 6 sizes x 5 slopes
    EXPECT_EQ(r1->at("compared").number(), 5);
    EXPECT_EQ(r1->at("within").number(), 3);
    EXPECT_NEAR(r1->at("median").number(), 0.05, 1e-9);
    EXPECT_NEAR(r1->at("q1").number(), 0.0, 1e-9);
    EXPECT_NEAR(r1->at("q3").number(), 0.12, 1e-9);
    EXPECT_NEAR(r1->at("iqr").number(), 0.12, 1e-9);
    EXPECT_NEAR(r1->at("min").number(), -0.08, 1e-9);
    EXPECT_NEAR(r1->at("max").number(), 0.20, 1e-9);
    EXPECT_EQ(r1->at("unit").string(), "N");
    // A quantity nothing was compared for has no statistics, only its cells: Table 5's three.
    int table5 = 0;
    for (const auto& s : diff.at("summary_stats").array())
        if (s.at("group").string() == "Table 5") {
            ++table5;
            EXPECT_EQ(s.at("compared").number(), 0);
            EXPECT_TRUE(s.at("median").is_null());
        }
    EXPECT_EQ(table5, 3);  // u_f_max, h_f_max, N_Fr: the loop checked something
    // The same line in report.md.
    const std::string md = bbtest::slurp(out.report_md);
    EXPECT_NE(md.find("| Table 6 | F_peak R1 | 3 of 5 within ±10 % rel (30 cells) | +5.0 % | "
                      "0 % … +12.0 % |"),
              std::string::npos);
}

bb::report::CaseData finished(const std::string& name, const std::string& fidelity, double interval,
                              const std::string& choices) {
    bb::report::CaseData c;
    c.name = name;
    c.state = "ok";
    c.root_strings["fidelity"] = fidelity;
    c.root_numbers["sample_interval"] = interval;
    if (!choices.empty()) c.root_strings["choices"] = choices;
    return c;
}

// The conditions say what every finished case agrees on, and who holds what where they differ.
TEST(FirstScreen, ConditionsSayWhenCasesDisagree) {
    std::map<std::string, bb::report::CaseData> cases;
    const std::string staggered = R"({"gate": "at once", "r2": {"arrangement": "staggered"}})";
    cases["a"] = finished("a", "quick", 1e-3, staggered);
    cases["b"] = finished("b", "quick", 1e-3, staggered);
    cases["c"] = finished("c", "fast", 2e-3,
                          R"({"gate": "lifted at 1 m/s", "r2": {"arrangement": "staggered"}})");
    cases["d"] = finished("d", "quick", 1e-3, "");
    cases["e"] = finished("e", "paper", 5e-4, staggered);
    cases["e"].state = "partial";  // not finished: not counted
    const auto c = bb::report::run_conditions(cases, bb::report::TradeSet{});
    EXPECT_EQ(c.finished, 4);
    EXPECT_EQ(c.fidelity.text(), "cases disagree: fast (1 case: c); quick (3 cases: a, b, d)");
    EXPECT_EQ(c.sample_interval.text(),
              "cases disagree: 1 ms (3 cases: a, b, d); 2 ms (1 case: c)");
    ASSERT_EQ(c.choices.size(), 2u);
    EXPECT_FALSE(c.choices.at("gate").agree());
    EXPECT_EQ(c.choices.at("r2.arrangement").text(),
              "staggered (3 cases); not recorded by 1 case (d)");
    const auto lines = c.lines();
    ASSERT_EQ(lines.size(), 3u);
    EXPECT_EQ(lines[0].label, "Fidelity");
    EXPECT_TRUE(lines[0].disagree);
    EXPECT_EQ(lines[1].text,
              "instantaneous samples every cases disagree: 1 ms (3 cases: a, b, d); 2 ms (1 case: "
              "c)");
    EXPECT_EQ(lines[2].label, "Choices that differ");
    EXPECT_EQ(lines[2].text,
              "gate: cases disagree: at once (2 cases: a, b); lifted at 1 m/s (1 case: c); not "
              "recorded by 1 case (d); r2.arrangement: staggered (3 cases); not recorded by 1 "
              "case (d)");
    // All agree: one line, every choice with its value.
    cases.erase("c"), cases.erase("d");
    const auto same = bb::report::run_conditions(cases, bb::report::TradeSet{}).lines();
    ASSERT_EQ(same.size(), 3u);
    EXPECT_EQ(same[0].text, "quick (2 cases) — quick: not yet measured");
    EXPECT_EQ(same[1].text, "instantaneous samples every 1 ms (2 cases)");
    EXPECT_EQ(same[2].text, "gate: at once · r2.arrangement: staggered (every case)");
    EXPECT_FALSE(same[2].disagree);
    // The comparison interval of the force peaks, a recorded choice, leads the force line.
    const std::string with_interval =
        R"({"force_interval": 0.005, "gate": "at once", "r2": {"arrangement": "staggered"}})";
    cases["a"] = finished("a", "quick", 1e-3, with_interval);
    cases["b"] = finished("b", "quick", 1e-3, with_interval);
    const auto fl = bb::report::run_conditions(cases, bb::report::TradeSet{}).lines();
    ASSERT_GE(fl.size(), 2u);
    EXPECT_EQ(fl[1].text,
              "peaks of the 5-point smoothed interval mean over 5 ms (Tables 6, 8); instantaneous "
              "samples every 1 ms (2 cases)");
    EXPECT_FALSE(fl[1].disagree);
    cases["a"] = finished("a", "quick", 1e-3, staggered);
    cases["b"] = finished("b", "quick", 1e-3, staggered);
    // Choices written as one text (the older results format) are kept whole.
    cases["a"].root_strings["choices"] = "M1: x in [x_R1 - 4 delta, x_R1) ...";
    const auto prose = bb::report::run_conditions(cases, bb::report::TradeSet{});
    EXPECT_EQ(prose.choices_prose.by_value.size(), 1u);
    const auto pl = prose.lines();
    ASSERT_EQ(pl.size(), 4u);
    EXPECT_EQ(pl[2].label, "Choices that differ");  // b records them, a does not (as JSON)
    EXPECT_EQ(pl[3].text,
              "1 case records its choices as one text (older results format), shown under "
              "Summary");
    EXPECT_TRUE(pl[3].disagree);
}

// Every cell of Tables 3-8 run, at published x a factor between 0.85 and 1.25 (forces 20 %
// high): a full page, the worst case for the first screen.
void write_full_results(const path& ref, const path& res) {
    std::map<std::string, std::map<std::string, double>> cases;
    int i = 0;
    for (const auto& r : bb::ref::load_all(ref.string())) {
        if (r.source < "Table 3") continue;
        bb::report::CaseSpec s{r.family, r.diameter_mm, r.psd, r.slope_deg, "free"};
        std::string key = r.quantity;
        if (r.quantity == "F_peak" || r.quantity == "h_r_peak") {
            s.variant = "baffle";
            key = r.quantity == "F_peak" ? "F_" + r.row + "_peak" : "runup_" + r.row + "_max";
        }
        const double bias = r.quantity == "F_peak" ? 1.2 : 1.0;
        cases[s.name()][key] = r.value * bias * (1.0 + 0.05 * std::sin(++i));
    }
    bbtest::fs::create_directories(res);
    for (const auto& [name, summary] : cases) bbtest::write_case(res, name, summary);
}

// The geometry the page reports of itself once rendered: window size, the whole page's width,
// and the box of each element named, with the parity image's decoded width.
const char* kProbe = R"(<script>window.addEventListener('load', function () {
  var box = function (id) { var e = document.getElementById(id); if (!e) return null;
    var r = e.getBoundingClientRect(); return [r.left, r.top, r.right, r.bottom]; };
  var img = document.querySelector('#parity img');
  var g = {w: window.innerWidth, h: window.innerHeight,
           page_w: document.documentElement.scrollWidth, parity: box('parity'),
           table: box('table-summary'), conditions: box('conditions'), overall: box('overall'),
           img_natural_w: img ? img.naturalWidth : 0, img: img ? box('parity') : null};
  var p = document.createElement('pre'); p.id = 'geometry'; p.textContent = JSON.stringify(g);
  document.body.appendChild(p); });</script>)";

// A 1400 x 900 window shows, without scrolling, the parity plot (decoded), the per-table error
// summary and the run conditions; nothing on the page is wider than the window.
TEST(FirstScreen, ParityPlotAndPerTableSummaryFitA1400x900Window) {
    if (!bbtest::chromium_available()) GTEST_SKIP() << "/usr/bin/chromium absent";
    if (!bbtest::plotting_available()) GTEST_SKIP() << "python3 with matplotlib + h5py absent";
    const path root = bbtest::fresh_dir("first_screen");
    const path ref = bbtest::make_reference(root), res = root / "results";
    write_full_results(ref, res);
    // The source tree's committed trade files (an absolute path): the long measured lines.
    const auto out =
        bbtest::run_report(root, ref, true, bb::report::default_committed_tradeoff_dir());
    ASSERT_TRUE(out.plots_available);
    std::string html = bbtest::slurp(out.index_html);
    ASSERT_NE(html.find("</body>"), std::string::npos);
    html.insert(html.find("</body>"), kProbe);
    const path probe = root / "probe.html", dom = root / "dom.html", shot = root / "shot.png";
    bbtest::write_text(probe, html);
    ASSERT_TRUE(bbtest::chromium(probe, root / "profile", "--dump-dom", dom));
    const std::string d = bbtest::slurp(dom);
    const size_t at = d.find("<pre id=\"geometry\">");
    ASSERT_NE(at, std::string::npos) << "the probe did not run";
    const size_t from = d.find('>', at) + 1;
    const auto g = bb::json::parse(d.substr(from, d.find("</pre>", from) - from));
    const double w = g.at("w").number(), h = g.at("h").number();
    EXPECT_EQ(w, 1400);
    // The window's inner height: 900 less the browser's own bars, as a reader's window has.
    EXPECT_GT(h, 600);
    EXPECT_LE(g.at("page_w").number(), w) << "something on the page is wider than the window";
    EXPECT_GT(g.at("img_natural_w").number(), 0) << "parity plot missing or not decoded";
    for (const char* id : {"parity", "table", "conditions", "overall"}) {
        ASSERT_TRUE(g.at(id).is_array()) << id << " not on the page";
        const auto& b = g.at(id).array();
        EXPECT_GE(b[0].number(), 0) << id;
        EXPECT_GE(b[1].number(), 0) << id;
        EXPECT_LE(b[2].number(), w) << id << " right edge past the window";
        EXPECT_LE(b[3].number(), h) << id << " bottom below the first screen";
    }
    // The screenshot a reader would take is of that window.
    ASSERT_TRUE(bbtest::chromium(out.index_html, root / "profile", "--screenshot=" + shot.string(),
                                 root / "shot.log"));
    const std::string png = bbtest::slurp(shot);
    ASSERT_GT(png.size(), 24u);
    auto be32 = [&](size_t k) {
        return (unsigned char)png[k] << 24 | (unsigned char)png[k + 1] << 16 |
               (unsigned char)png[k + 2] << 8 | (unsigned char)png[k + 3];
    };
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    EXPECT_EQ(be32(16), 1400u);  // IHDR width
    EXPECT_EQ(be32(20), 900u);   // IHDR height
}

}  // namespace
