// What a reader sees first: per table, the cells within tolerance and the median and spread of
// the signed relative error (summary_stats), checked on hand-computed values.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "fixture.hpp"
#include "io/json.hpp"
#include "reference_tables.hpp"
#include "report.hpp"
#include "summary_stats.hpp"

namespace {

using bbtest::fs::path;

std::string slurp(const path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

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
    bb::report::Options o;
    o.results_dir = res.string();
    o.out_dir = (root / "out").string();
    o.reference_dir = ref.string();
    o.plots = false;
    o.committed_tradeoff_dir = (root / "none").string();
    const auto out = bb::report::run(o);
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
    // A quantity nothing was compared for has no statistics, only its cells.
    for (const auto& s : diff.at("summary_stats").array())
        if (s.at("group").string() == "Table 5") {
            EXPECT_EQ(s.at("compared").number(), 0);
            EXPECT_TRUE(s.at("median").is_null());
        }
    // The same line in report.md.
    const std::string md = slurp(out.report_md);
    EXPECT_NE(md.find("| Table 6 | F_peak R1 | 3 of 5 within ±10 % rel (30 cells) | +5.0 % | "
                      "0 % … +12.0 % |"),
              std::string::npos);
}

}  // namespace
