// "A force that converges": the peaks by stiffness and interval as the trade files carry them,
// the 5 -> 50 GPa change, the realisation scatter and the interval the rule picks, on trade files
// whose cells are hand-chosen numbers.
#include <gtest/gtest.h>

#include "chromium.hpp"  // slurp
#include "convergence.hpp"
#include "report.hpp"
#include "trade_fixture.hpp"

namespace {

using bb::report::force_peak_metric;
using bbtest::TradeRungSpec;

// R1 interval-mean peaks at 0.5, 1, 2, 5, 10 ms of one stiffness rung (and an instantaneous
// 1 ms peak 1.5 times the mean, R2 a third of R1).
std::map<std::string, double> peaks(const std::vector<double>& r1_mean) {
    std::map<std::string, double> v;
    const auto& ms = bb::report::convergence_intervals_ms();
    for (size_t i = 0; i < ms.size(); ++i) {
        v[force_peak_metric("R1", "mean", ms[i])] = r1_mean[i];
        v[force_peak_metric("R2", "mean", ms[i])] = r1_mean[i] / 3;
    }
    v[force_peak_metric("R1", "inst", 1)] = 1.5 * r1_mean[1];
    return v;
}

std::map<std::string, double> r1_effects(const std::vector<double>& e) {
    std::map<std::string, double> v;
    const auto& ms = bb::report::convergence_intervals_ms();
    for (size_t i = 0; i < ms.size(); ++i) v[force_peak_metric("R1", "mean", ms[i])] = e[i];
    return v;
}

// mono-d10-a35-baffle: 50 GPa 500 400 300 250 220, 5 GPa 350 330 280 240 215 -> changes
// 150/500 = 30 %, 70/400 = 17.5 %, 20/300 = 6.67 %, 10/250 = 4 %, 5/220 = 2.27 %; scatter (the
// larger of seed2 and seed3) 8, 8, 5, 5, 5 %: at 2 ms the change is below 10 % but above the
// scatter; 5 ms is the first interval meeting both.
// mono-d7-a45-baffle (no seed rungs: the d10 scatter): 50 GPa 600 500 400 300 280, 5 GPa
// 420 450 390 286 279 -> 30 %, 10 % (> 8 %), 2.5 %, 4.67 %, 0.36 %: 2 ms here. Both: 5 ms.
void write_fixture(const bbtest::fs::path& res) {
    bbtest::write_trade_file(
        res, "mono-d10-a35-baffle",
        {{"E50GPa", "young", "", 5e10, 1, peaks({500, 400, 300, 250, 220}), {}},
         {"E5GPa", "young", "E50GPa", 5e9, 1, peaks({350, 330, 280, 240, 215}), {}},
         {"E50MPa", "young", "E50GPa", 5e7, 1, peaks({200, 190, 180, 170, 160}), {}},
         {"E500MPa", "young", "E50GPa", 5e8, 1, peaks({250, 240, 230, 220, 210}), {}},
         {"seed2",
          "realisation",
          "E50MPa",
          5e7,
          1,
          {},
          r1_effects({0.08, -0.02, 0.05, 0.01, 0.05})},
         {"seed3", "realisation", "E50MPa", 5e7, 1, {}, r1_effects({-0.03, 0.08, -0.01, -0.05, 0})},
         {"W3", "width", "E50MPa", 5e7, 3, {}, {}}});
    bbtest::write_trade_file(
        res, "mono-d7-a45-baffle",
        {{"E50GPa", "young", "", 5e10, 1, peaks({600, 500, 400, 300, 280}), {}},
         {"E5GPa", "young", "E50GPa", 5e9, 1, peaks({420, 450, 390, 286, 279}), {}}});
    // A free flow has no force: not in the table although it has stiffness rungs.
    bbtest::write_trade_file(res, "mono-d10-a35-free",
                             {{"E50GPa", "young", "", 5e10, 1, {{"u_f_max", 3.9}}, {}}});
}

TEST(Convergence, ChangesScatterAndThePickedInterval) {
    const auto root = bbtest::fresh_dir("convergence");
    write_fixture(root / "results");
    const auto set =
        bb::report::find_tradeoffs((root / "results").string(), (root / "none").string());
    const auto c = bb::report::force_convergence(set);
    ASSERT_EQ(c.cases.size(), 2u);
    const auto& d10 = c.cases[0];
    EXPECT_EQ(d10.case_name, "mono-d10-a35-baffle");
    ASSERT_EQ(d10.stiffness.size(), 4u);
    EXPECT_EQ(d10.stiffness.front().name, "E50MPa");  // softest first
    EXPECT_EQ(d10.stiffness.back().name, "E50GPa");
    const auto m = [](double ms) { return force_peak_metric("R1", "mean", ms); };
    EXPECT_NEAR(d10.change.at(m(0.5)), 0.30, 1e-12);
    EXPECT_NEAR(d10.change.at(m(1)), 0.175, 1e-12);
    EXPECT_NEAR(d10.change.at(m(2)), 20.0 / 300, 1e-12);
    EXPECT_NEAR(d10.change.at(m(5)), 0.04, 1e-12);
    EXPECT_NEAR(d10.change.at(force_peak_metric("R1", "inst", 1)), 0.175, 1e-12);
    EXPECT_NEAR(d10.scatter.at(m(0.5)), 0.08, 1e-12);
    EXPECT_NEAR(d10.scatter.at(m(5)), 0.05, 1e-12);
    EXPECT_EQ(d10.meets.at(2), false);  // 6.7 % <= 10 % but > 5 % scatter
    EXPECT_EQ(d10.meets.at(5), true);
    EXPECT_EQ(d10.meets.at(10), true);
    EXPECT_EQ(*d10.pick_ms, 5);
    const auto& d7 = c.cases[1];
    EXPECT_EQ(d7.case_name, "mono-d7-a45-baffle");
    EXPECT_NE(d7.scatter_from.find("mono-d10-a35-baffle"), std::string::npos);
    EXPECT_EQ(d7.meets.at(1), false);  // 10 % is within 10 % but above the 8 % scatter
    EXPECT_EQ(*d7.pick_ms, 2);
    ASSERT_TRUE(c.pick_ms);
    EXPECT_EQ(*c.pick_ms, 5);
    EXPECT_EQ(c.pick_note.rfind("5 ms: the smallest interval meeting the rule on every case", 0),
              0u);
    // No coincidence here: the settled reading agrees with the pick.
    EXPECT_EQ(d10.settled_ms, 5.0);
    EXPECT_EQ(d7.settled_ms, 2.0);
    EXPECT_EQ(c.settled_ms, 5.0);
}

TEST(Convergence, WithoutTheStiffRungsNothingIsPicked) {
    const auto root = bbtest::fresh_dir("convergence_none");
    bbtest::write_trade_file(root / "results", "mono-d10-a35-baffle",
                             {{"E50MPa", "young", "", 5e7, 1, peaks({1, 2, 3, 4, 5}), {}}});
    const auto c = bb::report::force_convergence(
        bb::report::find_tradeoffs((root / "results").string(), (root / "none").string()));
    ASSERT_EQ(c.cases.size(), 1u);
    EXPECT_FALSE(c.pick_ms);
    EXPECT_FALSE(c.cases[0].meets.at(1).has_value());
    EXPECT_EQ(c.cases[0].pick_note, "not judged: the 5 GPa or 50 GPa rung is not done");
    EXPECT_EQ(c.pick_note.rfind("none: not judged on any case", 0), 0u);
}

// A baffle case with one stiffness (the base of its width and seed rungs) is shown, not judged,
// and does not stop the pick over the cases with a 5 -> 50 GPa ladder.
TEST(Convergence, ACaseWithoutTheLadderDoesNotDecideThePick) {
    const auto root = bbtest::fresh_dir("convergence_unladdered");
    write_fixture(root / "results");
    bbtest::write_trade_file(root / "results", "mono-d16-a35-baffle",
                             {{"E50MPa", "young", "", 5e7, 1, peaks({1, 2, 3, 4, 5}), {}},
                              {"W3-E50MPa", "width", "E50MPa", 5e7, 3, {}, {}}});
    const auto c = bb::report::force_convergence(
        bb::report::find_tradeoffs((root / "results").string(), (root / "none").string()));
    ASSERT_EQ(c.cases.size(), 3u);
    ASSERT_TRUE(c.pick_ms);
    EXPECT_EQ(*c.pick_ms, 5);
    EXPECT_EQ(c.settled_ms, 5.0);
    EXPECT_NE(c.pick_note.find("without them, not judged: mono-d16-a35-baffle"), std::string::npos)
        << c.pick_note;
    int unladdered = 0;
    for (const auto& k : c.cases) {
        if (k.case_name == "mono-d16-a35-baffle") {
            ++unladdered;
            EXPECT_EQ(k.pick_note, "not judged: the 5 GPa or 50 GPa rung is not done");
        }
    }
    EXPECT_EQ(unladdered, 1);  // the case is among the three: its note was checked
}

TEST(Convergence, TheSectionAndDiffJson) {
    const auto root = bbtest::fresh_dir("convergence_report");
    const auto ref = bbtest::make_reference(root);
    bbtest::fs::create_directories(root / "results");
    write_fixture(root / "results");
    const auto out = bbtest::run_report(root, ref, false);
    const auto diff = bb::json::parse_file(out.diff_json);
    const auto& fc = diff.at("force_convergence");
    EXPECT_EQ(fc.at("pick_ms").number(), 5);
    const auto& d10 = fc.at("cases").at("mono-d10-a35-baffle");
    EXPECT_NEAR(d10.at("change_5_to_50GPa").at(force_peak_metric("R1", "mean", 10)).number(),
                5.0 / 220, 1e-9);
    EXPECT_EQ(d10.at("meets_rule").at("0.5").boolean(), false);
    EXPECT_EQ(d10.at("meets_rule").at("5").boolean(), true);
    EXPECT_EQ(d10.at("rungs").array().size(), 4u);
    const std::string md = bbtest::slurp(out.report_md);
    // The E5GPa row of R1: recorded (none), means, then the instantaneous 1 ms (1.5 x 330).
    EXPECT_NE(md.find("| E5GPa | 5 GPa | — | 350 | 330 | 280 | 240 | 215 | — | 495 | — | — | — |"),
              std::string::npos)
        << md;
    EXPECT_NE(md.find("| change 5 → 50 GPa |  | — | 30.0 % | 17.5 % | 6.7 % | 4.0 % | 2.3 % |"),
              std::string::npos);
    EXPECT_NE(md.find("| rule met |  |  | ✗ | ✗ | ✗ | ✓ | ✓ |"), std::string::npos);
    EXPECT_NE(md.find("**The rule picks:** 5 ms"), std::string::npos);
    const std::string html = bbtest::slurp(out.index_html);
    EXPECT_NE(html.find("<h2 id=\"force-convergence\">A force that converges</h2>"),
              std::string::npos);
    EXPECT_NE(html.find("<p id=\"convergence-pick\"><b>The rule picks:</b> 5 ms"),
              std::string::npos);
}

}  // namespace

TEST(Convergence, APickByCoincidenceAndAMissingRuleCaseAreSaid) {
    // The numbers of our own 10 mm 35° trade study, rounded: 50 GPa 430 320 270 212 191, 5 GPa
    // 470 384 295 205 189 -> 9.3 %, 20 %, 9.3 %, 3.3 %, 1.0 %; scatter 14 18 14 11 5 %. 0.5 ms
    // meets the rule although 1 ms does not; the 7 mm 45° case the rule also names is absent.
    const auto root = bbtest::fresh_dir("convergence_coincidence");
    bbtest::write_trade_file(
        root / "results", "mono-d10-a35-baffle",
        {{"E50GPa", "young", "", 5e10, 1, peaks({430, 320, 270, 212, 191}), {}},
         {"E5GPa", "young", "E50GPa", 5e9, 1, peaks({470, 384, 295, 205, 189}), {}},
         {"seed2",
          "realisation",
          "E50GPa",
          5e7,
          1,
          {},
          r1_effects({0.14, 0.18, 0.14, 0.11, 0.05})}});
    const auto c = bb::report::force_convergence(
        bb::report::find_tradeoffs((root / "results").string(), (root / "none").string()));
    ASSERT_EQ(c.cases.size(), 1u);
    EXPECT_EQ(c.cases[0].meets.at(1), false);
    ASSERT_TRUE(c.pick_ms);
    EXPECT_EQ(*c.pick_ms, 0.5);
    EXPECT_NE(c.cases[0].pick_note.find("not met at the longer 1 ms: met by coincidence"),
              std::string::npos)
        << c.cases[0].pick_note;
    EXPECT_NE(c.pick_note.find("the rule also needs mono-d7-a45-baffle"), std::string::npos)
        << c.pick_note;
    EXPECT_NE(c.pick_note.find("not applied yet"), std::string::npos) << c.pick_note;
    // Read as met at the pick and at every longer interval: 2 ms (1 ms fails).
    EXPECT_EQ(c.cases[0].settled_ms, 2.0);
    ASSERT_TRUE(c.settled_ms);
    EXPECT_EQ(*c.settled_ms, 2.0);
    EXPECT_NE(c.pick_note.find("at every longer one (experiments/CHOICES.md): 2 ms on every case"),
              std::string::npos)
        << c.pick_note;
}

// A ladder that stops a case's rungs short of the end criterion (ladders.json max_time): the
// section says the rungs run to that horizon; without one it says nothing of the kind.
TEST(Convergence, AShortHorizonIsSaid) {
    const auto root = bbtest::fresh_dir("convergence_horizon");
    std::vector<TradeRungSpec> d7 = {
        {"E50GPa", "young", "", 5e10, 1, peaks({600, 500, 400, 300, 280}), {}},
        {"E5GPa", "young", "E50GPa", 5e9, 1, peaks({420, 450, 390, 286, 279}), {}}};
    for (auto& r : d7) r.max_time = 1.3;
    bbtest::write_trade_file(root / "results", "mono-d7-a45-baffle", d7);
    bbtest::write_trade_file(
        root / "results", "mono-d10-a35-baffle",
        {{"E50GPa", "young", "", 5e10, 1, peaks({430, 320, 270, 212, 191}), {}},
         {"E5GPa", "young", "E50GPa", 5e9, 1, peaks({470, 384, 295, 205, 189}), {}}});
    const auto c = bb::report::force_convergence(
        bb::report::find_tradeoffs((root / "results").string(), (root / "none").string()));
    ASSERT_EQ(c.cases.size(), 2u);
    const std::string md = bb::report::convergence_markdown(c);
    for (const auto& k : c.cases)
        EXPECT_EQ(k.horizon, k.case_name == "mono-d7-a45-baffle" ? 1.3 : 0.0) << k.case_name;
    const auto at = md.find("These rungs run to 1.3 s");
    ASSERT_NE(at, std::string::npos) << md;
    EXPECT_GT(at, md.find("### mono-d7-a45-baffle"));  // under the 7 mm case, once
    EXPECT_EQ(md.find("These rungs run to", at + 1), std::string::npos);
}
