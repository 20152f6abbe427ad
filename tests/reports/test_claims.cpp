// Every named claim metric of reports/claim_metrics.cpp, judged on in-memory cases whose values
// are chosen so that the expected number follows from a hand computation written here (closed
// forms of the paper's equations, typed out again, never the code under test), and the paths
// that must never pass: a case not run, a quantity NaN, a fit not made from our runs.
#include "claims_fixture.hpp"

namespace {

using namespace bbclaims;

// ---- statistics -------------------------------------------------------------------------------

TEST(ClaimStatistics, LineFitAgainstAHandComputation) {
    // x = 0..3, y = 1, 3, 2, 4: Sxx = 5, Sxy = 4, Syy = 5 -> b = 0.8, a = 2.5 - 0.8 * 1.5 = 1.3;
    // residuals -0.3, 0.9, -0.9, 0.3 -> SSR 1.8, s^2 = 0.9; se_b = sqrt(0.9/5),
    // se_a = sqrt(0.9 (1/4 + 1.5^2/5)) = sqrt(0.63); R^2 = 16/25.
    const auto f = bb::report::fit_line({0, 1, 2, 3}, {1, 3, 2, 4});
    EXPECT_NEAR(f.b, 0.8, 1e-12);
    EXPECT_NEAR(f.a, 1.3, 1e-12);
    EXPECT_NEAR(f.se_b, std::sqrt(0.18), 1e-12);
    EXPECT_NEAR(f.se_a, std::sqrt(0.63), 1e-12);
    EXPECT_NEAR(f.r2, 0.64, 1e-12);
    EXPECT_EQ(f.dof, 2);
    EXPECT_TRUE(std::isnan(bb::report::fit_line({1, 1, 1}, {1, 2, 3}).b));  // no spread in x
}

TEST(ClaimStatistics, StudentQuantilesAndRankCorrelations) {
    // Standard-table values of t_0.975.
    EXPECT_DOUBLE_EQ(bb::report::student_t95(1), 12.706);
    EXPECT_DOUBLE_EQ(bb::report::student_t95(4), 2.776);
    EXPECT_DOUBLE_EQ(bb::report::student_t95(28), 2.048);
    EXPECT_NEAR(bb::report::student_t95(60), 2.000, 0.002);  // table value 2.000
    EXPECT_TRUE(std::isnan(bb::report::student_t95(0)));
    // One adjacent swap among six: rho = 1 - 6 * 2 / (6 * 35) = 0.942857.
    EXPECT_NEAR(bb::report::spearman({1, 2, 3, 4, 5, 6}, {1, 2, 3, 4, 6, 5}), 1 - 12.0 / 210,
                1e-12);
    // Kendall tau-a: pairs (1,2) c, (1,3) c, (2,3) d -> (2 - 1) / 3.
    EXPECT_NEAR(bb::report::kendall_tau({1, 2, 3}, {1, 3, 2}), 1.0 / 3, 1e-12);
    EXPECT_TRUE(std::isnan(bb::report::spearman({1, 2, 3}, {5, 5, 5})));
}

// ---- properties of the model alone ------------------------------------------------------------

TEST(ClaimMetrics, ModelPropertiesHoldInTheirOwnGroup) {
    const Cases none;
    const Row k = judge({"model", "model_kappa_sensitivity", "trend"}, none);
    EXPECT_EQ(k.status, st::kHolds);
    EXPECT_EQ(k.group, bb::report::kModelGroup);
    EXPECT_DOUBLE_EQ(*k.ours, 0.0);  // Eq. 9 has no kappa_o at gamma_r = 0
    // Fig. 12 caption inputs (Psi_e 0.3, Psi_u 0.5, kappa_f = kappa_o = 1, B 0.7):
    // (h_r/h_f)^2 = (1 + 0.7 (N^2 + 2)) / 0.35; over gamma_r in [0, 1] alpha_dyn spans
    // 0.7 (h_r/h_f)^2 / (2 N^2) = (2.4 + 0.7 N^2) / N^2.
    const Row g = judge({"model", "model_gamma_r_sensitivity", "trend"}, none);
    EXPECT_EQ(g.status, st::kHolds);
    EXPECT_EQ(g.group, bb::report::kModelGroup);
    EXPECT_NEAR(*g.ours, ((2.4 + 0.7 * 9) / 9) / ((2.4 + 0.7 * 36) / 36), 1e-9);
    // A model claim whose metric the report does not know is not judged, still in the group.
    const Row u = judge({"model", "model_unknown_property", "trend"}, none);
    EXPECT_EQ(u.status, st::kNotJudged);
    EXPECT_EQ(u.group, bb::report::kModelGroup);
}

// ---- counting runs ---------------------------------------------------------------------------

TEST(ClaimMetrics, CaseCountCountsCompleteRunsNotTheCatalog) {
    Cases c;
    for (const auto& s : bb::report::catalog()) put(c, s.name(), {});
    const Claim k{"all", "case_count", "approx", "96", "96", "96"};
    const Row all = judge(k, c);
    EXPECT_EQ(all.status, st::kPass);
    EXPECT_EQ(all.group, bb::report::kRunConditionGroup);  // what ran, not a claim
    EXPECT_DOUBLE_EQ(*all.ours, 96);
    c["bi-psd6-a45-free"].state = "partial";
    EXPECT_EQ(judge(k, c).status, st::kNotRun);
    EXPECT_EQ(judge(k, Cases{}).status, st::kNotRun);
}

// ---- forces ----------------------------------------------------------------------------------

TEST(ClaimMetrics, PeakRatioOf16Over7mm) {
    Cases c;
    put(c, "mono-d7-a25-baffle", {{"F_R1_peak", 80.0}});
    put(c, "mono-d16-a25-baffle", {{"F_R1_peak", 140.0}});
    const Claim k{"mono-d7-a25-baffle mono-d16-a25-baffle",
                  "force_R1_peak_ratio_d16_over_d7",
                  "approx",
                  "2",
                  "1.5",
                  "2.0"};
    const Row r = judge(k, c);
    EXPECT_NEAR(*r.ours, 1.75, 1e-12);
    EXPECT_EQ(r.status, st::kPass);
    c["mono-d16-a25-baffle"].summary["F_R1_peak"] = 170.0;  // 2.125 > 2.0
    EXPECT_EQ(judge(k, c).status, st::kFail);
    c["mono-d7-a25-baffle"].summary["F_R1_peak"] = NAN;
    EXPECT_EQ(judge(k, c).status, st::kNoData);
}

TEST(ClaimMetrics, LinearityOfR1PeakAgainstFroude) {
    // One size, four slopes: N_Fr 4..7 against F 1, 3, 2, 4 is the line-fit example above
    // shifted in x (R^2 unchanged): 0.64.
    Cases c;
    const double n[4] = {4, 5, 6, 7}, F[4] = {1, 3, 2, 4};
    std::string names;
    for (int i = 0; i < 4; ++i) {
        const std::string stem = "mono-d10-a" + std::to_string(25 + 5 * i);
        put(c, stem + "-baffle", {{"F_R1_peak", F[i]}});
        free_case(c, stem, n[i]);
        names += stem + "-baffle ";
    }
    const Row r = judge({names, "force_R1_peak_vs_NFr_r2", "greater_than", "", "0.6"}, c);
    EXPECT_NEAR(*r.ours, 0.64, 1e-12);
    EXPECT_EQ(r.status, st::kPass);
    EXPECT_EQ(judge({names, "force_R1_peak_vs_NFr_r2", "greater_than", "", "0.7"}, c).status,
              st::kFail);
    // A falling line scores 0 whatever its R^2.
    for (int i = 0; i < 4; ++i)
        c["mono-d10-a" + std::to_string(25 + 5 * i) + "-baffle"].summary["F_R1_peak"] = 10 - i;
    EXPECT_DOUBLE_EQ(*judge({names, "force_R1_peak_vs_NFr_r2", "greater_than", "", "0.6"}, c).ours,
                     0.0);
}

TEST(ClaimMetrics, RankCorrelationOfSizeAndPeak) {
    Cases c;
    const double d[6] = {7, 8, 10, 12.5, 14, 16}, F[6] = {1, 2, 3, 4, 6, 5};
    std::string names;
    for (int i = 0; i < 6; ++i) {
        char n[48];
        std::snprintf(n, sizeof n, "mono-d%g-a25-baffle", d[i]);
        put(c, n, {{"F_R1_peak", F[i]}});
        names += std::string(n) + " ";
    }
    const Row r = judge({names, "force_R1_peak_rank_corr_size", "greater_than", "", "0.94"}, c);
    EXPECT_NEAR(*r.ours, 1 - 12.0 / 210, 1e-12);  // one adjacent swap
    EXPECT_EQ(r.status, st::kPass);
    EXPECT_EQ(judge({names, "force_R1_peak_rank_corr_size", "greater_than", "", "0.95"}, c).status,
              st::kFail);
}

TEST(ClaimMetrics, BidisperseVelocityAgainstTheMonoMean) {
    Cases c;
    free_case(c, "bi-psd1-a25", 4.0, 2.6);
    free_case(c, "mono-d8-a25", 4.0, 2.4);
    free_case(c, "mono-d16-a25", 4.0, 2.6);
    // |2.6 - (2.4 + 2.6)/2| / 2.5 = 0.04
    const Row r = judge(
        {"bi-psd1-a25-free", "u_f_max_bi_rel_dev_from_mono_range", "less_than", "", "", "0.05"}, c);
    EXPECT_NEAR(*r.ours, 0.04, 1e-12);
    EXPECT_EQ(r.status, st::kPass);
    c.erase("mono-d16-a25-free");
    EXPECT_EQ(judge({"bi-psd1-a25-free", "u_f_max_bi_rel_dev_from_mono_range", "less_than", "", "",
                     "0.05"},
                    c)
                  .status,
              st::kNotRun);
}

// Bidisperse force statements: PSD1..PSD4 at 25 and 45 deg with peaks and impulses chosen below.
Cases bi_forces() {
    Cases c;
    const char* psd[4] = {"psd1", "psd2", "psd5", "psd6"};  // 16 mm fractions 0.1, 0.2, 0.8, 0.9
    for (int i = 0; i < 4; ++i) {
        put(c, std::string("bi-") + psd[i] + "-a25-baffle",
            {{"F_R1_peak", 100.0 + i},
             {"F_R2_peak", 30.0 + i},
             {"ts_impulse_R1", 10.0 + i},
             {"ts_impulse_R2", 1.0}});
        put(c, std::string("bi-") + psd[i] + "-a45-baffle",
            {{"F_R1_peak", 300.0 + 20 * i},
             {"F_R2_peak", 120.0 - 10 * i},
             {"ts_impulse_R1", 30.0 + i},
             {"ts_impulse_R2", 2.0}});
    }
    return c;
}
const char* kBiNames =
    "bi-psd1-a25-baffle bi-psd2-a25-baffle bi-psd5-a25-baffle bi-psd6-a25-baffle "
    "bi-psd1-a45-baffle bi-psd2-a45-baffle bi-psd5-a45-baffle bi-psd6-a45-baffle";

TEST(ClaimMetrics, BidisperseForceTrends) {
    Cases c = bi_forces();
    // Range across PSDs: 25 deg 103 - 100 = 3 N, 45 deg 360 - 300 = 60 N.
    const Row s = judge({kBiNames, "force_R1_peak_bi_spread_vs_slope", "trend"}, c);
    EXPECT_EQ(s.status, st::kPass);
    EXPECT_NEAR(*s.ours, 60.0 / 3.0, 1e-12);
    // R2 at 45 deg: PSD5/6 (100, 90 N) below PSD1/2 (120, 110 N); Spearman 45 deg -1 < 25 deg +1.
    const Row r2 = judge({kBiNames, "force_R2_peak_vs_psd", "trend"}, c);
    EXPECT_EQ(r2.status, st::kPass);
    EXPECT_NEAR(*r2.ours, 100.0 / 110.0, 1e-12);
    // Impulse ratio R2/R1 (1/10 .. 2/33) below the peak ratio (30/100 .. 90/360) everywhere.
    EXPECT_EQ(judge({kBiNames, "force_R2_over_R1_impulse", "trend"}, c).status, st::kPass);
    c["bi-psd1-a25-baffle"].summary["ts_impulse_R2"] = 5.0;  // 5/10 > 30/100
    EXPECT_EQ(judge({kBiNames, "force_R2_over_R1_impulse", "trend"}, c).status, st::kFail);
}

// fig7_bi_not_monotone: the R1 peaks of bi_forces() with a fall at both slopes, PSD5 below PSD2:
// 25 deg (100, 120, 105, 130 N), a fall of 15/120 = 12.5 %; 45 deg (300, 360, 320, 380 N),
// 40/360 = 11.1 %; both above Table 8's 8.5 % neighbour resolution. Ranks (1, 3, 2, 4): sum d^2
// = 2, Spearman 1 - 12/60 = 0.8 > 0. The impulses rise at both slopes (Spearman 1).
Cases bi_not_monotone() {
    Cases c = bi_forces();
    const char* psd[4] = {"psd1", "psd2", "psd5", "psd6"};
    const double p25[4] = {100, 120, 105, 130}, p45[4] = {300, 360, 320, 380};
    for (int i = 0; i < 4; ++i) {
        c[std::string("bi-") + psd[i] + "-a25-baffle"].summary["F_R1_peak"] = p25[i];
        c[std::string("bi-") + psd[i] + "-a45-baffle"].summary["F_R1_peak"] = p45[i];
    }
    return c;
}
const Records kTable8Tolerance = {
    {{"source", "Table 8"}, {"quantity", "F_peak"}, {"relative", "0.085"}, {"absolute", ""}}};
Row not_monotone(const Cases& c, const Records& tol = kTable8Tolerance) {
    return judge({kBiNames, "force_R1_peak_vs_psd", "trend"}, c, nullptr, tol);
}

// "Does not develop monotonously": a sequence that falls by more than the resolution at every
// slope passes; a monotone one fails, and so does one whose only fall is within the resolution.
TEST(ClaimMetrics, BidisperseR1PeakNotMonotone) {
    const Row r = not_monotone(bi_not_monotone());
    EXPECT_EQ(r.status, st::kPass) << r.note;
    ASSERT_TRUE(r.ours);
    EXPECT_NEAR(*r.ours, 40.0 / 360.0, 1e-12);  // the smaller of the two slopes' falls
    // bi_forces() rises at both slopes (100..103 N, 300..360 N): Spearman +1 everywhere, the
    // sign criterion alone would pass it; it never falls.
    const Row mono = not_monotone(bi_forces());
    EXPECT_EQ(mono.status, st::kFail);
    ASSERT_TRUE(mono.ours);
    EXPECT_EQ(*mono.ours, 0.0);
    // 45 deg falls 360 -> 340 N only, 5.6 % < 8.5 % (25 deg still 12.5 %): every slope must fall.
    Cases small = bi_not_monotone();
    small["bi-psd5-a45-baffle"].summary["F_R1_peak"] = 340.0;
    EXPECT_EQ(not_monotone(small).status, st::kFail);
    EXPECT_NEAR(*not_monotone(small).ours, 20.0 / 360.0, 1e-12);
    // Without the resolution to judge the fall against, the claim is not judged.
    EXPECT_EQ(not_monotone(bi_not_monotone(), {}).status, st::kNotJudged);
}

// The paper's own Table 8 R1 peaks pass: at every slope they fall below PSD3's by 11.8 %
// (25 deg, 103.60 -> 91.42 N), 14.6 % (35 deg, 215.55 -> 184.02) and 9.1 % (45 deg, 380.78 ->
// 346.21), and they correlate positively with the 16 mm fraction; impulses rising.
TEST(ClaimMetrics, BidisperseR1PeakNotMonotoneOnTable8) {
    const std::map<double, std::vector<double>> table8 = {
        {25, {89.82, 90.82, 103.60, 99.55, 91.42, 94.90}},
        {35, {184.91, 181.75, 215.55, 184.02, 202.86, 225.09}},
        {45, {310.75, 337.33, 380.78, 346.21, 374.65, 395.39}}};
    Cases c;
    std::string names;
    for (const auto& [a, f] : table8)
        for (int k = 0; k < 6; ++k) {
            const std::string n =
                "bi-psd" + std::to_string(k + 1) + "-a" + std::to_string(int(a)) + "-baffle";
            put(c, n, {{"F_R1_peak", f[size_t(k)]}, {"ts_impulse_R1", 10.0 + k}});
            names += n + " ";
        }
    const Row r = judge({names, "force_R1_peak_vs_psd", "trend"}, c, nullptr, kTable8Tolerance);
    EXPECT_EQ(r.status, st::kPass) << r.note;
    ASSERT_TRUE(r.ours);
    EXPECT_NEAR(*r.ours, (380.78 - 346.21) / 380.78, 1e-12);
}

// Its other two halves each decide alone on the non-monotone peaks: the peak's rank correlation
// and the impulse's.
TEST(ClaimMetrics, BidisperseR1PeakHalfDecidesAlone) {
    // PSD6 at 45 deg drops to 250 N: peaks (300, 360, 320, 250), ranks (2, 4, 3, 1) against the
    // 16 mm fractions' (1, 2, 3, 4), sum d^2 = 1 + 4 + 0 + 9 = 14, rho = 1 - 6 x 14 / 60 = -0.4
    // (25 deg stays 0.8); its fall is 110/360, above the resolution; the impulses still rise.
    Cases c = bi_not_monotone();
    c["bi-psd6-a45-baffle"].summary["F_R1_peak"] = 250.0;
    const Row r = not_monotone(c);
    EXPECT_EQ(r.status, st::kFail);
    EXPECT_NE(r.note.find("Spearman(16 mm fraction, F_R1_peak) -0.4"), std::string::npos) << r.note;
    // The impulse half: PSD6's 45 deg impulse set to 1: ranks (2, 3, 4, 1), rho -0.2 < 0.
    Cases falling = bi_not_monotone();
    falling["bi-psd6-a45-baffle"].summary["ts_impulse_R1"] = 1.0;
    EXPECT_EQ(not_monotone(falling).status, st::kFail);
}

// fig7b_R2_filtration judges two halves: at 45 deg PSD5/6 below PSD1-4, and the correlation with
// the 16 mm fraction lower at 45 than at 25 deg. Each fixture breaks one half only.
TEST(ClaimMetrics, BidisperseR2HalvesDecideAlone) {
    // The 25 -> 45 deg half: R2 peaks falling at 25 deg (30, 29, 28, 27 N: rho -1) and at 45 deg
    // (110, 120, 100, 90 N): PSD5/6's 100 N max is below PSD1/2's 110 N min, but their ranks
    // (3, 4, 2, 1) give sum d^2 = 4 + 4 + 1 + 9 = 18, rho = 1 - 108/60 = -0.8, not below -1.
    Cases c = bi_forces();
    const char* psd[4] = {"psd1", "psd2", "psd5", "psd6"};
    const double r25[4] = {30, 29, 28, 27}, r45[4] = {110, 120, 100, 90};
    for (int i = 0; i < 4; ++i) {
        c[std::string("bi-") + psd[i] + "-a25-baffle"].summary["F_R2_peak"] = r25[i];
        c[std::string("bi-") + psd[i] + "-a45-baffle"].summary["F_R2_peak"] = r45[i];
    }
    const Row slopes = judge({kBiNames, "force_R2_peak_vs_psd", "trend"}, c);
    EXPECT_EQ(slopes.status, st::kFail);
    ASSERT_TRUE(slopes.ours);
    EXPECT_NEAR(*slopes.ours, 100.0 / 110.0, 1e-12);  // the 45 deg half holds: below 1
    // The same 45 deg peaks with 25 deg rising (+1, bi_forces'): -0.8 < +1, so it passes.
    Cases rising = bi_forces();
    for (int i = 0; i < 4; ++i)
        rising[std::string("bi-") + psd[i] + "-a45-baffle"].summary["F_R2_peak"] = r45[i];
    EXPECT_EQ(judge({kBiNames, "force_R2_peak_vs_psd", "trend"}, rising).status, st::kPass);
    // The 45 deg half: peaks (120, 90, 110, 100 N), ranks (4, 1, 3, 2), sum d^2 = 9 + 1 + 0 + 4
    // = 14, rho = 1 - 84/60 = -0.4 < +1 at 25 deg, but PSD5/6's max 110 N is above PSD1/2's
    // min 90 N.
    const double mixed[4] = {120, 90, 110, 100};
    for (int i = 0; i < 4; ++i)
        rising[std::string("bi-") + psd[i] + "-a45-baffle"].summary["F_R2_peak"] = mixed[i];
    const Row coarse = judge({kBiNames, "force_R2_peak_vs_psd", "trend"}, rising);
    EXPECT_EQ(coarse.status, st::kFail);
    ASSERT_TRUE(coarse.ours);
    EXPECT_NEAR(*coarse.ours, 110.0 / 90.0, 1e-12);
}

TEST(ClaimMetrics, BidispersePeaksBetweenTheMonoPeaks) {
    Cases c;
    put(c, "bi-psd3-a35-baffle", {{"F_R1_peak", 210.0}});
    put(c, "mono-d8-a35-baffle", {{"F_R1_peak", 100.0}});
    put(c, "mono-d16-a35-baffle", {{"F_R1_peak", 200.0}});
    const Records tol = {{{"source", "Table 8"}, {"quantity", "F_peak"}, {"relative", "0.085"}}};
    const Claim k{"bi-psd3-a35-baffle", "force_R1_peak_bi_within_mono_8_16", "trend"};
    EXPECT_EQ(judge(k, c, nullptr, tol).status, st::kPass);  // 210 <= 200 x 1.085 = 217
    c["bi-psd3-a35-baffle"].summary["F_R1_peak"] = 220.0;
    EXPECT_EQ(judge(k, c, nullptr, tol).status, st::kFail);
    EXPECT_EQ(judge(k, c).status, st::kNotJudged);  // no Table 8 tolerance to widen by
}

TEST(ClaimMetrics, SpeciesShareOnR2AndStaticShareTrend) {
    Cases c;
    put(c, "bi-psd2-a45-baffle", {{"ts_share_d16_R2_at_peak", 0.3}});
    put(c, "bi-psd4-a45-baffle", {{"ts_share_d16_R2_at_peak", 0.45}});
    put(c, "bi-psd5-a45-baffle", {{"ts_share_d16_R2_at_peak", 0.6}});
    const Claim k{"bi-psd2-a45-baffle", "force_species16_share_R2_at_peak", "trend"};
    EXPECT_EQ(judge(k, c).status, st::kPass);
    c["bi-psd4-a45-baffle"].summary["ts_share_d16_R2_at_peak"] = 0.55;
    EXPECT_EQ(judge(k, c).status, st::kFail);
    // Static share falls with size and with slope: 0.6 (7 mm 25) > 0.3 (16 mm 25), 0.2 (7 mm 45)
    // > 0.05 (16 mm 45); 0.6 > 0.2 and 0.3 > 0.05.
    put(c, "mono-d7-a25-baffle", {{"static_share_R1_at_peak", 0.6}});
    put(c, "mono-d16-a25-baffle", {{"static_share_R1_at_peak", 0.3}});
    put(c, "mono-d7-a45-baffle", {{"static_share_R1_at_peak", 0.2}});
    put(c, "mono-d16-a45-baffle", {{"static_share_R1_at_peak", 0.05}});
    const Claim t{"all-mono-baffle", "static_share_R1_at_peak", "trend"};
    EXPECT_EQ(judge(t, c).status, st::kPass);
    EXPECT_DOUBLE_EQ(*judge(t, c).ours, 4);
    c["mono-d16-a45-baffle"].summary["static_share_R1_at_peak"] = 0.25;  // not below 7 mm 45
    EXPECT_EQ(judge(t, c).status, st::kFail);
    // As a bound the same metric is the summary value of the listed case.
    EXPECT_EQ(judge({"mono-d7-a25-baffle", "static_share_R1_at_peak", "greater_than", "", "0.5"}, c)
                  .status,
              st::kPass);
}

// The project's claims.csv judged on `c`: every row of `want` is judged (pass or fail), with
// the band's reason, and shows the value given (1e-9: the values are a few operations deep).
std::map<std::string, Row> project_claims_show(const Cases& c,
                                               const std::map<std::string, double>& want) {
    const auto claims =
        bb::report::read_csv_records(std::string(BB_SOURCE_DIR) + "/reference_tables/claims.csv");
    // The committed noise model serves the rows whose band is one run's scatter.
    const auto noise = bb::report::noise::load_default();
    EXPECT_TRUE(noise.has_value());
    std::map<std::string, Row> rows;
    for (const auto& r : bb::report::claim_rows(claims, c, {}, nullptr, noise ? &*noise : nullptr))
        rows[r.key] = r;
    for (const auto& [key, value] : want) {
        EXPECT_TRUE(rows.count(key)) << key;
        if (!rows.count(key)) continue;
        const Row& r = rows.at(key);
        EXPECT_TRUE(r.status == st::kPass || r.status == st::kFail) << key << ": " << r.status;
        EXPECT_TRUE(r.ours.has_value()) << key;
        if (r.ours) {
            EXPECT_NEAR(*r.ours, value, 1e-9) << key;
        }
        EXPECT_FALSE(r.tolerance_reason.empty()) << key;
    }
    return rows;
}

// The project's claims.csv on values chosen per summary metric: each claim reads its own
// quantity (through its alias) and shows it, or the difference/ratio written beside it.
TEST(ClaimMetrics, ProjectClaimsReadTheirSummaryValues) {
    Cases c;
    put(c, "mono-d10-a35-free",
        {{"E_k_max_frac", 0.301},
         {"ts_E_p_final_frac", 0.002},
         {"E_d_pp_final_frac", 0.118},
         {"E_d_pf_final_frac", 0.392}});
    put(c, "mono-d10-a35-baffle",
        {{"E_k_max_frac", 0.180},
         {"E_d_pp_final_frac", 0.428},
         {"E_d_pf_final_frac", 0.309},
         {"E_d_pb_final_frac", 0.015},
         {"t_runup_start", 0.861},
         {"t_runup_peak", 1.251}});
    const double dyn[4] = {0.7, 0.8, 0.9, 0.95};
    int k = 0;
    for (const char* n :
         {"mono-d7-a25-baffle", "mono-d7-a45-baffle", "mono-d16-a25-baffle", "mono-d16-a45-baffle"})
        put(c, n, {{"ts_impulse_R1", 10.0}, {"ts_impulse_R1_dynamic", 10.0 * dyn[k++]}});
    c["mono-d7-a25-baffle"].summary["static_share_R1_at_peak"] = 0.55;
    c["mono-d16-a25-baffle"].summary["static_share_R1_at_peak"] = 0.04;
    const double share[4] = {0.3, 0.45, 0.6, 0.7};
    k = 0;
    for (const char* n :
         {"bi-psd2-a45-baffle", "bi-psd4-a45-baffle", "bi-psd5-a45-baffle", "bi-psd6-a45-baffle"})
        put(c, n, {{"share_d16_R1_at_peak", share[k++]}});
    // alpha_dyn 1.5 at N_Fr 4 for 12.5, 14, 16 mm at 25 deg: 1.5 / (1 + 1/32) against Armanini.
    for (const char* stem : {"mono-d12.5-a25", "mono-d14-a25", "mono-d16-a25"}) {
        c[std::string(stem) + "-baffle"].state = "ok";
        c[std::string(stem) + "-baffle"].summary["F_R1_peak"] =
            force_for_alpha(1.5, 0.55, 2.5, 0.04);
        free_case(c, stem, 4.0, 2.5, 0.04);
    }
    put(c, "mono-d7-a35-baffle", {{"F_R1_peak", 160.0}});
    c["mono-d16-a35-baffle"].state = "ok";
    c["mono-d16-a35-baffle"].summary["F_R1_peak"] = 250.0;
    // 16 mm 25 deg carries the alpha_dyn above; 7 mm 25 deg 1.75 times less (Fig. 5a ratio).
    c["mono-d7-a25-baffle"].summary["F_R1_peak"] = force_for_alpha(1.5, 0.55, 2.5, 0.04) / 1.75;
    const std::map<std::string, double> want = {
        {"fig2_free_Ek_peak energy_Ek_peak_frac", 0.301},
        {"fig2_free_Ep_final energy_Ep_final_frac", 0.002},
        {"fig2_free_Ed_pp_final energy_Ed_pp_final_frac", 0.118},
        {"fig2_free_Ed_pf_final energy_Ed_pf_final_frac", 0.392},
        {"fig2_baffle_Ek_peak_drop energy_Ek_peak_frac_drop", 0.301 - 0.180},
        {"fig2_baffle_Ed_pp_final energy_Ed_pp_final_frac", 0.428},
        {"fig2_baffle_Ed_pf_final energy_Ed_pf_final_frac", 0.309},
        {"fig2_baffle_Ed_pb_final energy_Ed_pb_final_frac", 0.015},
        {"fig9_runup_peak_time runup_peak_time", 1.251},
        {"fig6_static_share_d16_a25 static_share_R1_at_peak", 0.04},
        {"fig6_dynamic_dominant dynamic_share_R1_impulse", 0.7},  // nearest the bound 0.5
        {"fig8_psd4_fine_dominates force_species16_share_R1_at_peak", 0.45},
        {"fig8_psd5_coarse_dominates force_species16_share_R1_at_peak", 0.6},
        {"fig8_psd6_fine_considerable force_species8_share_R1_at_peak", 1 - 0.7},
        {"alpha_dyn_over_armanini_a25 alpha_dyn_over_armanini", 1.5 / (1 + 1.0 / 32)},
        {"fig4_large_vs_small_peak force_R1_peak_ratio_d16_over_d7", 250.0 / 160.0},
        {"fig5a_d16_over_d7_a25 force_R1_peak_ratio_d16_over_d7", 1.75}};
    const auto rows = project_claims_show(c, want);
    // Rows any plausible run meets are shown, not judged.
    for (const auto& [key, shown] : std::map<std::string, double>{
             {"fig6_static_share_d7_a25 static_share_R1_at_peak", 0.55},
             {"fig8_psd2_fine_dominates force_species16_share_R1_at_peak", 0.3}}) {
        const Row& r = rows.at(key);
        EXPECT_EQ(r.status, st::kNotJudged) << key;
        ASSERT_TRUE(r.ours) << key;
        EXPECT_DOUBLE_EQ(*r.ours, shown) << key;
    }
    // fig2_baffle_Ed_pb_final is bounded from below too (Fig. 3b's 0.5 % less its rounding): a run
    // whose baffles dissipate nothing fails it.
    Cases lossless = c;
    lossless["mono-d10-a35-baffle"].summary["E_d_pb_final_frac"] = 0.001;
    bool seen = false;
    for (const auto& r :
         bb::report::claim_rows(bb::report::read_csv_records(std::string(BB_SOURCE_DIR) +
                                                             "/reference_tables/claims.csv"),
                                lossless, {}, nullptr)) {
        if (r.key != "fig2_baffle_Ed_pb_final energy_Ed_pb_final_frac") continue;
        seen = true;
        EXPECT_EQ(r.status, st::kFail);
    }
    EXPECT_TRUE(seen) << "no fig2_baffle_Ed_pb_final row";
    // The run-up start time has no measured scatter (the noise model lacks t_runup_start): its
    // band cannot be built, so it is not judged, and says why.
    const Row& start = rows.at("fig9_runup_start_time runup_start_time");
    EXPECT_EQ(start.status, st::kNotJudged);
    EXPECT_NE(start.note.find("no noise model for t_runup_start"), std::string::npos) << start.note;
}

// The project's claims over all 30 monodisperse pairs, on values that rise case by case
// (k = 0..29 in catalog order): each aggregate shows the value its comparison makes the worst.
TEST(ClaimMetrics, ProjectClaimsOverAllMonoPairs) {
    Cases c;
    int k = 0;
    for (const auto& s : bb::report::catalog()) {
        if (s.family != "mono" || s.variant != "baffle") continue;
        // increase of E_d^{p-p} 0.05 + 0.01 k, decrease of E_d^{p-f} 0.02 + 0.005 k,
        // E_d^{p-b} peak 0.006 + 0.0005 k, R2/R1 peak 0.30 + 0.005 k.
        put(c, s.name(),
            {{"E_d_pp_final_frac", 0.15 + 0.01 * k},
             {"E_d_pf_final_frac", 0.38 - 0.005 * k},
             {"ts_E_d_pb_peak_frac", 0.006 + 0.0005 * k},
             {"F_R1_peak", 200.0},
             {"F_R2_peak", 200.0 * (0.30 + 0.005 * k)}});
        put(c, s.stem() + "-free", {{"E_d_pp_final_frac", 0.10}, {"E_d_pf_final_frac", 0.40}});
        ++k;
    }
    ASSERT_EQ(k, 30);
    const std::map<std::string, double> want = {
        {"fig3_Ed_pf_decrease_max energy_Ed_pf_decrease_max", 0.02 + 0.005 * 29},
        {"fig3_Ed_pf_decrease_sign energy_Ed_pf_decrease", 0.02},  // the smallest, nearest 0.005
        {"fig3_Ed_pp_increase_min energy_Ed_pp_increase_min", 0.05},
        {"fig3_Ed_pp_increase_max energy_Ed_pp_increase_max", 0.05 + 0.01 * 29},
        // every pair in [0.045, 0.45]: 0.05 is 0.005 from its end, 0.34 is 0.11 from its end
        {"fig3_Ed_pp_increase_range energy_Ed_pp_increase", 0.05},
        // every case in [0.0025, 0.0275]: 0.006 is 0.0035 from its end, 0.0205 is 0.007 from its
        {"fig3_Ed_pb_range energy_Ed_pb_peak_frac", 0.006},
        {"fig5b_R2_over_R1 force_R2_over_R1_peak", 0.30 + 0.005 * 29}};
    const auto rows = project_claims_show(c, want);
    // With the bands of claims.csv: the pb peaks 0.006-0.0205 lie in [0.0025, 0.0275], the
    // largest R2/R1 0.445 is below 0.5, the pp increase 0.05-0.34 inside [0.045, 0.45].
    EXPECT_EQ(rows.at("fig3_Ed_pb_range energy_Ed_pb_peak_frac").status, st::kPass);
    EXPECT_EQ(rows.at("fig5b_R2_over_R1 force_R2_over_R1_peak").status, st::kPass);
    EXPECT_EQ(rows.at("fig3_Ed_pp_increase_range energy_Ed_pp_increase").status, st::kPass);
    // The largest E_d^{p-p} increase 0.34 is outside [0.35, 0.45].
    EXPECT_EQ(rows.at("fig3_Ed_pp_increase_max energy_Ed_pp_increase_max").status, st::kFail);
}

}  // namespace

// ---- bands from our noise ---------------------------------------------------------------------

namespace {
bb::report::noise::Model one_metric_noise(const std::string& metric, double sigma) {
    bb::report::noise::Model m;
    bb::report::noise::MetricNoise n;
    n.variant = "baffle";
    n.metric = metric;
    n.pooled.sigma = sigma;
    m.metrics.push_back(n);
    return m;
}
}  // namespace

// noise_approx: a published time of one run, 1.25 s printed to 0.01 s, against σ = 5 % of one
// run: σ_d = √(2 × 0.05² + (0.01/√12/1.25)²) = 0.070748, band ± 2 σ_d × 1.25 = ± 0.17687 s.
TEST(ClaimMetrics, NoiseApproxBandIsTwoSigmaOfTheDifferenceOfTwoRuns) {
    const auto model = one_metric_noise("t_runup_peak", 0.05);
    const Claim k{"mono-d10-a35-baffle", "runup_peak_time", "noise_approx", "1.25"};
    auto at = [&](double t, const bb::report::noise::Model* m) {
        Cases c;
        put(c, "mono-d10-a35-baffle", {{"t_runup_peak", t}});
        return judge(k, c, nullptr, {}, m);
    };
    const double half =
        2 * std::sqrt(2 * 0.05 * 0.05 + std::pow(0.01 / std::sqrt(12.0) / 1.25, 2)) * 1.25;
    EXPECT_NEAR(half, 0.17687, 1e-5);
    const Row in = at(1.25 - half + 1e-4, &model);
    EXPECT_EQ(in.status, st::kPass) << in.note;
    ASSERT_TRUE(in.tolerance_value);
    EXPECT_NEAR(*in.tolerance_value, half, 1e-12);
    EXPECT_EQ(at(1.25 + half + 1e-4, &model).status, st::kFail);
    EXPECT_EQ(at(1.25 - half - 1e-4, &model).status, st::kFail);
    // Without a noise model for the metric there is no band: not judged, never a pass.
    EXPECT_EQ(at(1.25, nullptr).status, st::kNotJudged);
    const auto other = one_metric_noise("F_R1_peak", 0.05);
    EXPECT_EQ(at(1.25, &other).status, st::kNotJudged);
}

// noise_less_than: a stated bound 0.5 and σ = 10 % of one run: every case below 0.5 × 1.2 = 0.6.
// The paper's own Table 6 ratios 0.512 and 0.525 (7 and 8 mm at 30 deg) pass; 0.61 fails.
TEST(ClaimMetrics, NoiseLessThanBoundIsWidenedByTwoSigmaOfOneRun) {
    const auto model = one_metric_noise("R2_over_R1_force", 0.10);
    const Claim k{"mono-d7-a30-baffle mono-d8-a30-baffle",
                  "force_R2_over_R1_peak",
                  "noise_less_than",
                  "0.5",
                  "",
                  "0.5"};
    auto with = [&](double a, double b) {
        Cases c;
        put(c, "mono-d7-a30-baffle", {{"R2_over_R1_force", a}});
        put(c, "mono-d8-a30-baffle", {{"R2_over_R1_force", b}});
        return judge(k, c, nullptr, {}, &model);
    };
    const Row paper = with(0.512, 0.525);
    EXPECT_EQ(paper.status, st::kPass) << paper.note;
    ASSERT_TRUE(paper.ours);
    EXPECT_DOUBLE_EQ(*paper.ours, 0.525);  // the case nearest its bound
    EXPECT_EQ(with(0.45, 0.599).status, st::kPass);
    const Row over = with(0.45, 0.61);
    EXPECT_EQ(over.status, st::kFail);
    EXPECT_DOUBLE_EQ(*over.ours, 0.61);
    // The printed bound alone would fail the paper's own table.
    EXPECT_EQ(judge({k.cases, k.metric, "less_than", "0.5", "", "0.5"},
                    [] {
                        Cases c;
                        put(c, "mono-d7-a30-baffle", {{"R2_over_R1_force", 0.512}});
                        put(c, "mono-d8-a30-baffle", {{"R2_over_R1_force", 0.525}});
                        return c;
                    }())
                  .status,
              st::kFail);
}

// fig5b and conclusion5 as claims.csv writes them, on the paper's own Table 6 ratios R2/R1 (two
// above the printed 0.5: 0.512 at 7 mm 30 deg, 0.525 at 8 mm 30 deg) and the committed noise
// model: the paper passes its own claim; one case at 0.7 fails it.
TEST(ClaimMetrics, ProjectR2AttenuationOnTheTable6Ratios) {
    const auto t6 = bb::report::read_csv_records(std::string(BB_SOURCE_DIR) +
                                                 "/reference_tables/table6_peak_force_mono.csv");
    std::map<std::string, std::map<std::string, double>> f;
    for (const auto& r : t6) {
        const std::string d = r.at("diameter_mm"), a = r.at("slope_deg");
        f["mono-d" + d + "-a" + a + "-baffle"][r.at("row")] = std::stod(r.at("value"));
    }
    Cases c;
    double worst = 0;
    for (const auto& [name, rows] : f) {
        const double ratio = rows.at("R2") / rows.at("R1");
        worst = std::max(worst, ratio);
        put(c, name, {{"R2_over_R1_force", ratio}});
    }
    ASSERT_EQ(c.size(), 30u);
    EXPECT_GT(worst, 0.52);  // the printed bound alone fails the paper
    const auto claims =
        bb::report::read_csv_records(std::string(BB_SOURCE_DIR) + "/reference_tables/claims.csv");
    const auto noise = bb::report::noise::load_default();
    ASSERT_TRUE(noise);
    auto status = [&](const Cases& cases, const std::string& key) {
        for (const auto& r : bb::report::claim_rows(claims, cases, {}, nullptr, &*noise))
            if (r.key == key) return r.status;
        return std::string("missing");
    };
    const std::string fig5b = "fig5b_R2_over_R1 force_R2_over_R1_peak",
                      c5 = "conclusion5_R2_attenuation force_R2_over_R1_peak";
    EXPECT_EQ(status(c, fig5b), st::kPass);
    // Conclusion 5 also reads the mixtures: Table 8's R2/R1 (all below 0.5) added.
    const auto t8 = bb::report::read_csv_records(std::string(BB_SOURCE_DIR) +
                                                 "/reference_tables/table8_bi_force_runup.csv");
    std::map<std::string, std::map<std::string, double>> g;
    for (const auto& r : t8)
        if (r.at("quantity") == "F_peak") {
            std::string psd = r.at("psd");
            for (auto& ch : psd) ch = char(std::tolower(static_cast<unsigned char>(ch)));
            g["bi-" + psd + "-a" + r.at("slope_deg") + "-baffle"][r.at("row")] =
                std::stod(r.at("value"));
        }
    for (const auto& [name, rows] : g)
        put(c, name, {{"R2_over_R1_force", rows.at("R2") / rows.at("R1")}});
    ASSERT_EQ(c.size(), 48u);
    EXPECT_EQ(status(c, c5), st::kPass);
    c["mono-d10-a35-baffle"].summary["R2_over_R1_force"] = 0.7;
    EXPECT_EQ(status(c, fig5b), st::kFail);
    EXPECT_EQ(status(c, c5), st::kFail);
}
