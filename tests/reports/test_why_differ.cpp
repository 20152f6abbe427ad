// "Why we differ" on the calibration case: offsets against the paper, the effects of the trade
// study's rungs, and the rule's verdicts, on hand-chosen numbers computed again here.
#include <gtest/gtest.h>

#include <cmath>

#include "chromium.hpp"  // slurp
#include "report.hpp"
#include "trade_fixture.hpp"
#include "why_differ.hpp"

namespace {

using bbtest::TradeRungSpec;
namespace v = bb::report::verdict;

TEST(WhyDiffer, TheRuleOnOneEffect) {
    // o = -25 %, s = 5 %, b = 10 %.
    EXPECT_EQ(bb::report::effect_verdict(-0.25, 0.04, 0.05, 0.10), v::kWithinScatter);
    EXPECT_EQ(bb::report::effect_verdict(-0.25, -0.20, 0.05, 0.10), v::kNo);  // same sign
    // 0.75 x 1.30 = 0.975: -2.5 % left, within 10 %.
    EXPECT_EQ(bb::report::effect_verdict(-0.25, 0.30, 0.05, 0.10), v::kExplains);
    // 0.75 x 1.10 = 0.825: -17.5 % left, smaller than 25 % but outside 10 %.
    EXPECT_EQ(bb::report::effect_verdict(-0.25, 0.10, 0.05, 0.10), v::kPartly);
    // 0.75 x 2.00 = 1.5: +50 % left, an overshoot larger than the offset.
    EXPECT_EQ(bb::report::effect_verdict(-0.25, 1.00, 0.05, 0.10), v::kNo);
}

// The baffle case has no results file: "ours" is the trade study's quick rung. Published
// (Tables 6, 7, d10 a35): F_R1 213.80, F_R2 86.27, h_r R1 0.260; the fixture's bands: forces
// ±10 %, run-up ±0.01 m.
void write_fixture(const bbtest::fs::path& root) {
    const auto res = root / "results";
    bbtest::fs::create_directories(res);
    // The free flow ran: u_f,max 20 % above the paper's 3.78, no trade study of it.
    bbtest::write_case(res, "mono-d10-a35-free", {{"u_f_max", 3.78 * 1.2}});
    bbtest::write_trade_file(
        res, "mono-d10-a35-baffle",
        {{"paper", "reference", "", 5e10, 3, {}, {}, "not run"},
         {"E50GPa", "young", "paper", 5e10, 1, {{"F_R1_peak", 300}, {"runup_R1_max", 0.31}}, {}},
         {"E50MPa", "young", "E50GPa", 5e7, 1, {{"F_R1_peak", 200}, {"runup_R1_max", 0.24}}, {}},
         {"quick",
          "profile",
          "E50GPa",
          5e7,
          1,
          {{"F_R1_peak", 160}, {"F_R2_peak", 80}, {"runup_R1_max", 0.20}},
          {}},
         {"seed2",
          "realisation",
          "E50MPa",
          5e7,
          1,
          {},
          {{"F_R1_peak", 0.05}, {"runup_R1_max", 0.01}}},
         {"W3", "width", "E50MPa", 5e7, 3, {}, {{"F_R1_peak", 0.10}, {"runup_R1_max", -0.02}}},
         {"gate1",
          "choices",
          "quick",
          5e7,
          1,
          {},
          {{"F_R1_peak", -0.20}, {"runup_R1_max", 0.03}},
          "done",
          "gate lifted at 1 m/s"}});
}

const bb::json::Value& row(const bb::json::Value& w, const std::string& metric) {
    for (const auto& r : w.at("rows").array())
        if (r.at("metric").string() == metric) return r;
    throw std::runtime_error("no row " + metric);
}

TEST(WhyDiffer, OffsetsEffectsAndVerdictsOfTheCalibrationCase) {
    const auto root = bbtest::fresh_dir("why_differ");
    const auto ref = bbtest::make_reference(root);
    write_fixture(root);
    const auto out = bbtest::run_report(root, ref, false);
    const auto diff = bb::json::parse_file(out.diff_json);
    const auto& w = diff.at("why_we_differ");
    ASSERT_EQ(w.at("columns").array().size(), 3u);  // stiffness, width, gate1

    // F_R1: o = 160 / 213.8 - 1; s 5 %, b = max(5 %, 10 %). Stiffness 300 / 200 - 1 = +50 %
    // leaves (1 + o) 1.5 - 1 = +12.3 %: partly; width +10 % leaves -17.7 %: partly; the gate
    // -20 % has o's sign: does not explain.
    const double o = 160 / 213.80 - 1;
    const auto& f1 = row(w, "F_R1_peak");
    EXPECT_NEAR(f1.at("offset").number(), o, 1e-9);
    EXPECT_EQ(f1.at("ours_source").string(), "trade-study rung quick");
    EXPECT_NEAR(f1.at("scatter").number(), 0.05, 1e-12);
    EXPECT_NEAR(f1.at("band").number(), 0.10, 1e-12);
    EXPECT_NEAR(f1.at("effects").at("stiffness").at("value").number(), 0.5, 1e-12);
    EXPECT_EQ(f1.at("effects").at("stiffness").at("verdict").string(), v::kPartly);
    EXPECT_EQ(f1.at("effects").at("width").at("verdict").string(), v::kPartly);
    EXPECT_EQ(f1.at("effects").at("gate1").at("verdict").string(), v::kNo);
    EXPECT_NEAR(f1.at("at_paper_fidelity").number(), (1 + o) * 1.5 * 1.1 - 1, 1e-9);
    EXPECT_EQ(f1.at("verdict").string(), "partly explained by stiffness, width");

    // F_R2: 80 / 86.27 - 1 = -7.3 %, inside the 10 % band (no scatter measured for it).
    EXPECT_EQ(row(w, "F_R2_peak").at("verdict").string().rfind("agrees", 0), 0u);

    // Run-up R1: o = 0.20 / 0.26 - 1 = -23.1 %; b = max(1 %, 0.01 / 0.26 = 3.85 %). Stiffness
    // 0.31 / 0.24 - 1 = +29.2 % leaves 0.7692 x 1.2917 - 1 = -0.64 %: explains. The gate +3 %
    // leaves -20.8 %: partly.
    const auto& h1 = row(w, "runup_R1_max");
    EXPECT_NEAR(h1.at("band").number(), 0.01 / 0.26, 1e-9);
    EXPECT_EQ(h1.at("effects").at("stiffness").at("verdict").string(), v::kExplains);
    EXPECT_EQ(h1.at("effects").at("gate1").at("verdict").string(), v::kPartly);
    EXPECT_EQ(h1.at("effects").at("width").at("verdict").string(), v::kNo);
    EXPECT_EQ(h1.at("verdict").string(), "explained by stiffness");

    // u_f,max: from the results file, +20 % against a 10 % band, no trade study of the free flow.
    const auto& u = row(w, "u_f_max");
    EXPECT_NEAR(u.at("offset").number(), 0.2, 1e-9);
    EXPECT_EQ(u.at("ours_source").string(), "results file (quick)");
    EXPECT_EQ(u.at("effects").at("stiffness").at("verdict").string(), v::kNotMeasured);
    EXPECT_EQ(u.at("verdict").string(), "not explained");
    // The fixture's claims have no Fig. 9 times; N'_Fr was not run.
    EXPECT_EQ(row(w, "t_runup_start").at("verdict").string(), "no published value");
    EXPECT_EQ(row(w, "N_Fr_prime").at("verdict").string(), "not run");

    // The same row in report.md and the HTML table.
    const std::string md = bbtest::slurp(out.report_md);
    EXPECT_NE(md.find("| F_R1 peak | 213.8 (Table 6) | 160 (trade-study rung quick) | -25.2 % | "
                      "±10.0 % | 5.0 % | +50.0 % ◐ | +10.0 % ◐ | -20.0 % ○ | +23.5 % | partly "
                      "explained by stiffness, width |"),
              std::string::npos)
        << md;
    const std::string html = bbtest::slurp(out.index_html);
    EXPECT_NE(html.find("<h2 id=\"why-we-differ\">"), std::string::npos);
    EXPECT_NE(html.find("<td title=\"E50GPa over E50MPa\">+50.0 % ◐</td>"), std::string::npos);
}

// With a done paper rung the paper's whole set-up is one column, and "at paper fidelity" is that
// rung's offset: F_R1 220 N over ours 160 N = +37.5 %, leaving 220 / 213.8 - 1 = +2.9 %, inside
// the 10 % band: explains.
TEST(WhyDiffer, ADonePaperRungIsTheWholeSetUpAtOnce) {
    const auto root = bbtest::fresh_dir("why_differ_paper");
    const auto ref = bbtest::make_reference(root);
    const auto res = root / "results";
    bbtest::fs::create_directories(res);
    bbtest::write_trade_file(res, "mono-d10-a35-baffle",
                             {{"paper", "reference", "", 5e10, 3, {{"F_R1_peak", 220}}, {}},
                              {"E50GPa", "young", "paper", 5e10, 1, {{"F_R1_peak", 300}}, {}},
                              {"E50MPa", "young", "E50GPa", 5e7, 1, {{"F_R1_peak", 200}}, {}},
                              {"quick", "profile", "E50GPa", 5e7, 1, {{"F_R1_peak", 160}}, {}},
                              {"seed2", "realisation", "E50MPa", 5e7, 1, {}, {{"F_R1_peak", 0.05}}},
                              {"W3", "width", "E50MPa", 5e7, 3, {}, {{"F_R1_peak", 0.10}}}});
    const auto out = bbtest::run_report(root, ref, false);
    const auto diff = bb::json::parse_file(out.diff_json);
    const auto& w = diff.at("why_we_differ");
    ASSERT_EQ(w.at("columns").array().size(), 3u);  // paper, stiffness, width
    EXPECT_EQ(w.at("columns").array()[0].at("name").string(), "paper");
    const auto& f1 = row(w, "F_R1_peak");
    EXPECT_NEAR(f1.at("effects").at("paper").at("value").number(), 220.0 / 160 - 1, 1e-12);
    EXPECT_EQ(f1.at("effects").at("paper").at("verdict").string(), v::kExplains);
    EXPECT_NEAR(f1.at("at_paper_fidelity").number(), 220 / 213.80 - 1, 1e-9);
    EXPECT_EQ(f1.at("verdict").string().rfind("explained by paper", 0), 0u)
        << f1.at("verdict").string();
    // A metric the paper rung does not give: not measured, and the factors apply as before.
    const auto& h1 = row(w, "runup_R1_max");
    EXPECT_EQ(h1.at("effects").at("paper").at("verdict").string(), v::kNotMeasured);
}

}  // namespace
