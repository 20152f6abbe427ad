// The claims on the jet model against our data (Eqs. 9, 18, 19, 20, 21), the refits of our runs,
// the energy statements, and the paths that must never pass (NaN values, a fit not of our runs).
// Expected numbers come from the equations typed out in claims_fixture.hpp.
#include "claims_fixture.hpp"

namespace {

using namespace bbclaims;

const double kDiameters[6] = {7, 8, 10, 12.5, 14, 16};
const int kSlopes[5] = {25, 30, 35, 40, 45};

std::string mono(double d, int a, const char* variant) {
    char b[48];
    std::snprintf(b, sizeof b, "mono-d%g-a%d-%s", d, a, variant);
    return b;
}

FitSummary results_fit() {
    FitSummary f;
    f.present = true;
    f.source = "results";
    return f;
}

// ---- Eq. 19 refit ----------------------------------------------------------------------------

// psi_e = a + b S_B/delta + delta(slope), with delta summing to zero over the five slopes, so the
// per-size means lie exactly on the line a + b x while the 30 raw points scatter by +-0.02.
void eq19_data(double a, double b, Cases& c, FitSummary& fit) {
    const double dev[5] = {0.02, -0.01, 0.0, 0.01, -0.02};
    for (double d : kDiameters)
        for (int i = 0; i < 5; ++i) {
            const double psi = a + b * sd(d) + dev[i];
            put(c, mono(d, kSlopes[i], "baffle"), {{"psi_e", psi}});
            fit.points.push_back({"psi_e",
                                  mono(d, kSlopes[i], "baffle"),
                                  {{"psi_e", psi}, {"sb_over_delta", sd(d)}}});
        }
}

TEST(RefitClaims, Eq19FromThePerSizeMeansOfOurRuns) {
    Cases c;
    FitSummary fit = results_fit();
    eq19_data(0.116, 0.0281, c, fit);
    const Claim a{"all-mono-baffle", "eq19_refit_a", "refit", "0.116"};
    const Claim b{"all-mono-baffle", "eq19_refit_b", "refit", "0.0281"};
    const Row ra = judge(a, c, &fit), rb = judge(b, c, &fit);
    EXPECT_EQ(ra.status, st::kPass);
    EXPECT_EQ(rb.status, st::kPass);
    EXPECT_NEAR(*ra.ours, 0.116, 1e-12);
    EXPECT_NEAR(*rb.ours, 0.0281, 1e-12);
    // The six means are exact: no standard error, the band is the printed rounding alone
    // (half a unit of 0.116 and of 0.0281). A fit of the 30 raw points would carry the slope
    // scatter: s^2 = 6 (0.02^2 + 0.01^2 + 0 + 0.01^2 + 0.02^2) / 28, t95(28) s / sqrt(Sxx) ~ 3e-3.
    EXPECT_NEAR(*ra.tolerance_value, 0.0005, 1e-7);
    EXPECT_NEAR(*rb.tolerance_value, 0.00005, 1e-7);
    EXPECT_EQ(ra.group, "Claims");

    // Every mean 0.01 higher: the intercept is 0.126 (outside 0.116 +- 0.0005), the slope holds.
    Cases c2;
    FitSummary fit2 = results_fit();
    eq19_data(0.126, 0.0281, c2, fit2);
    EXPECT_EQ(judge(a, c2, &fit2).status, st::kFail);
    EXPECT_NEAR(*judge(a, c2, &fit2).difference, 0.01, 1e-12);
    EXPECT_EQ(judge(b, c2, &fit2).status, st::kPass);
}

TEST(RefitClaims, NeedAFreshRefitOfOurRuns) {
    Cases c;
    FitSummary fit = results_fit();
    eq19_data(0.116, 0.0281, c, fit);
    const Claim a{"all-mono-baffle", "eq19_refit_a", "refit", "0.116"};
    // No fit.json, a fit of the published tables, a fit of other runs (stale value), a case that
    // did not run, a case the fit left out.
    EXPECT_EQ(judge(a, c, nullptr).status, st::kNotRun);
    FitSummary absent;
    EXPECT_EQ(judge(a, c, &absent).status, st::kNotRun);
    FitSummary published = fit;
    published.source = "published";
    EXPECT_EQ(judge(a, c, &published).status, st::kNotRun);
    FitSummary stale = fit;
    stale.points[3].values["psi_e"] += 0.01;
    EXPECT_EQ(judge(a, c, &stale).status, st::kNotRun);
    Cases missing = c;
    missing.erase(mono(12.5, 40, "baffle"));
    EXPECT_EQ(judge(a, missing, &fit).status, st::kNotRun);
    FitSummary partial = fit;
    partial.points.pop_back();
    EXPECT_EQ(judge(a, c, &partial).status, st::kNoData);
    // A coefficient cell that is not one number cannot be judged (the old "0.116; 0.0281").
    EXPECT_EQ(judge({"all-mono-baffle", "eq19_refit_a", "refit", "0.116; 0.0281"}, c, &fit).status,
              st::kNotJudged);
}

TEST(RefitClaims, Eq20LineOfThe16mmCases) {
    const double n[5] = {4.1, 5.1, 5.5, 6.1, 6.5};
    auto data = [&](double c0, Cases& c, FitSummary& fit) {
        for (int i = 0; i < 5; ++i) {
            const std::string name = mono(16, kSlopes[i], "baffle");
            const double psi = c0 + 0.0388 * n[i];
            put(c, name, {{"psi_m", psi}});
            fit.points.push_back({"psi_m", name, {{"psi_m", psi}, {"froude", n[i]}}});
        }
    };
    const std::string d16 = mono(16, 25, "baffle") + " " + mono(16, 30, "baffle") + " " +
                            mono(16, 35, "baffle") + " " + mono(16, 40, "baffle") + " " +
                            mono(16, 45, "baffle");
    Cases c;
    FitSummary fit = results_fit();
    data(0.26, c, fit);
    const Row rc = judge({d16, "eq20_refit_c", "refit", "0.26"}, c, &fit);
    const Row rd = judge({d16, "eq20_refit_d", "refit", "0.0388"}, c, &fit);
    EXPECT_EQ(rc.status, st::kPass);
    EXPECT_EQ(rd.status, st::kPass);
    EXPECT_NEAR(*rc.tolerance_value, 0.005, 1e-7);  // half a unit of 0.26
    Cases c2;
    FitSummary fit2 = results_fit();
    data(0.30, c2, fit2);
    EXPECT_EQ(judge({d16, "eq20_refit_c", "refit", "0.26"}, c2, &fit2).status, st::kFail);
    EXPECT_EQ(judge({d16, "eq20_refit_d", "refit", "0.0388"}, c2, &fit2).status, st::kPass);
}

TEST(RefitClaims, Eq21PowerLawOfTheAlpha0Errors) {
    auto data = [&](double p, Cases& c, FitSummary& fit) {
        int i = 0;
        for (double d : kDiameters)
            for (int a : kSlopes) {
                const double n = 4.0 + 0.1 * i++, F = 100.0 + i;
                put(c, mono(d, a, "baffle"), {{"F_R1_peak", F}});
                free_case(c, mono(d, a, "baffle").substr(0, mono(d, a, "baffle").size() - 7), n);
                fit.points.push_back(
                    {"alpha0",
                     mono(d, a, "baffle"),
                     {{"froude", n}, {"force_r1_N", F}, {"alpha0_error", p * std::pow(n, -1.9)}}});
            }
    };
    Cases c;
    FitSummary fit = results_fit();
    data(9.3, c, fit);
    const Claim p{"all-mono-baffle", "eq21_refit_p", "refit", "9.3"};
    const Claim q{"all-mono-baffle", "eq21_refit_q", "refit", "-1.9"};
    EXPECT_EQ(judge(p, c, &fit).status, st::kPass);
    EXPECT_EQ(judge(q, c, &fit).status, st::kPass);
    EXPECT_NEAR(*judge(q, c, &fit).ours, -1.9, 1e-6);
    Cases c2;
    FitSummary fit2 = results_fit();
    data(9.0, c2, fit2);  // |9.0 - 9.3| = 0.3 > half a unit of 9.3 (0.05)
    EXPECT_EQ(judge(p, c2, &fit2).status, st::kFail);
    EXPECT_EQ(judge(q, c2, &fit2).status, st::kPass);
    // The free twin's N_Fr changed after the fit: the fit is stale.
    c["mono-d8-a30-free"].summary["N_Fr"] += 0.5;
    EXPECT_EQ(judge(p, c, &fit).status, st::kNotRun);
}

// ---- Eq. 9, 18, 19 against measured values ---------------------------------------------------

void alpha_case(Cases& c, double d, int a, double n, double measured) {
    const double phi = 0.55, u = 3.0, h = 0.05;
    put(c, mono(d, a, "baffle"), {{"F_R1_peak", force_for_alpha(measured, phi, u, h)}});
    const std::string b = mono(d, a, "baffle");
    free_case(c, b.substr(0, b.size() - 7), n, u, h, phi);
}

TEST(ModelClaims, Eq9ErrorsWithAndWithoutAlpha0) {
    // Measured alpha_dyn = Eq. 9 with alpha_0 from Eq. 21, at 10 mm (N_Fr 6) and 16 mm (5.5):
    // with alpha_0 the error is 0; without it |E0/E1 - 1|.
    Cases c;
    alpha_case(c, 10, 35, 6.0, alpha(6.0, sd(10), true));
    alpha_case(c, 16, 35, 5.5, alpha(5.5, sd(16), true));
    const double e10 = std::fabs(alpha(6.0, sd(10), false) / alpha(6.0, sd(10), true) - 1);
    const double e16 = std::fabs(alpha(5.5, sd(16), false) / alpha(5.5, sd(16), true) - 1);
    const std::string names = mono(10, 35, "baffle") + " " + mono(16, 35, "baffle");
    const Row no = judge({names, "eq9_no_alpha0_max_rel_error", "approx", "", "0", "1"}, c);
    EXPECT_NEAR(*no.ours, std::max(e10, e16), 1e-9);
    const Row with = judge({names, "eq9_alpha0_max_rel_error", "trend"}, c);
    EXPECT_EQ(with.status, st::kPass);
    EXPECT_NEAR(*with.ours, 0.0, 1e-9);
    // Here e10 (0.449) > e16 (0.403): the largest error is at 10 mm, not at 12.5-16 mm.
    ASSERT_GT(e10, e16);
    const Row arg = judge({names, "eq9_no_alpha0_argmax_size", "trend"}, c);
    EXPECT_EQ(arg.status, st::kFail);
    EXPECT_DOUBLE_EQ(*arg.ours, 10);
    // Measured 16 mm alpha_dyn a quarter of E1: its error without alpha_0 becomes
    // |4 E0/E1 - 1| = 4 x 0.597 - 1 = 1.39 > e10.
    alpha_case(c, 16, 35, 5.5, 0.25 * alpha(5.5, sd(16), true));
    EXPECT_EQ(judge({names, "eq9_no_alpha0_argmax_size", "trend"}, c).status, st::kPass);
}

TEST(ModelClaims, NaNModelValuesAreNoDataNeverAPass) {
    // N_Fr = 0 is finite but outside the model (Eq. 9 divides by N_Fr^2): the old sentinel
    // (-1) of the worst error made "alpha_0 improves" pass on such a case.
    Cases c;
    alpha_case(c, 10, 35, 6.0, alpha(6.0, sd(10), true));
    alpha_case(c, 16, 35, 0.0, 1.0);
    const std::string names = mono(10, 35, "baffle") + " " + mono(16, 35, "baffle");
    EXPECT_EQ(judge({names, "eq9_alpha0_max_rel_error", "trend"}, c).status, st::kNoData);
    EXPECT_EQ(judge({names, "eq9_no_alpha0_max_rel_error", "approx", "", "0", "1"}, c).status,
              st::kNoData);
    // A bi case whose model ratios are NaN: the old worst-value loop skipped NaN and passed
    // with no value at all.
    Cases b;
    put(b, "bi-psd3-a35-baffle", {{"runup_R1_max", 0.3}, {"F_R1_peak", 200.0}});
    free_case(b, "bi-psd3-a35", 0.0);
    EXPECT_EQ(
        judge({"bi-psd3-a35-baffle", "bi_model_d16_over_measured", "greater_than", "", "1"}, b)
            .status,
        st::kNoData);
    // A NaN summary value: no data, for named and generic metrics alike.
    put(b, "mono-d10-a35-baffle", {{"psi_e", NAN}, {"E_d_pb_final_frac", NAN}});
    EXPECT_EQ(
        judge({"mono-d10-a35-baffle", "eq19_max_rel_error", "less_than", "", "", "0.1"}, b).status,
        st::kNoData);
    EXPECT_EQ(
        judge({"mono-d10-a35-baffle", "E_d_pb_final_frac", "less_than", "", "", "0.02"}, b).status,
        st::kNoData);
}

TEST(ModelClaims, Eq19ErrorOfTheSlopeMeans) {
    Cases c;
    for (int a : {25, 45}) {
        put(c, mono(10, a, "baffle"), {{"psi_e", 1.05 * psi_e(sd(10))}});  // 5 % above Eq. 19
        put(c, mono(7, a, "baffle"), {{"psi_e", psi_e(sd(7))}});
    }
    const std::string names = mono(10, 25, "baffle") + " " + mono(10, 45, "baffle") + " " +
                              mono(7, 25, "baffle") + " " + mono(7, 45, "baffle");
    const Row r = judge({names, "eq19_max_rel_error", "less_than", "", "", "0.10"}, c);
    EXPECT_EQ(r.status, st::kPass);
    EXPECT_NEAR(*r.ours, 0.05, 1e-12);
    EXPECT_EQ(judge({names, "eq19_max_rel_error", "less_than", "", "", "0.04"}, c).status,
              st::kFail);
}

TEST(ModelClaims, BidisperseModelFedWith16mmAnd12mm) {
    // Measured values equal to the model fed with 12 mm: the 12 mm error is 0; fed with 16 mm
    // both ratios exceed 1 (Eq. 18: 1.032, Eq. 9: 1.091 at N_Fr 5.5, by the closed forms).
    Cases c;
    const double n = 5.5, h = 0.06;
    put(c, "bi-psd3-a35-baffle",
        {{"runup_R1_max", hr(n, sd(12)) * h},
         {"F_R1_peak", force_for_alpha(alpha(n, sd(12), true), 0.55, 3.8, h)}});
    free_case(c, "bi-psd3-a35", n, 3.8, h);
    const Claim k{"bi-psd3-a35-baffle", "bi_model_d16_over_measured", "greater_than", "", "1"};
    const Row r = judge(k, c);
    EXPECT_EQ(r.status, st::kPass);
    EXPECT_NEAR(*r.ours, hr(n, sd(16)) / hr(n, sd(12)), 1e-9);  // the smaller of the two ratios
    // Measured run-up 10 % above the 16 mm model: overestimation fails.
    c["bi-psd3-a35-baffle"].summary["runup_R1_max"] = 1.1 * hr(n, sd(16)) * h;
    EXPECT_EQ(judge(k, c).status, st::kFail);
}

// fig15 judges three things: every 16 mm ratio > 1, and the 12 mm mean |error| below the 8 mm
// one and below the 16 mm one. Here every ratio is above 1 and one comparison of sizes alone
// decides (numbers by the closed forms at N_Fr 5.5).
TEST(ModelClaims, BidisperseModel12mmMustBeatBoth8And16mm) {
    const double n = 5.5, h = 0.06;
    const Claim k{"bi-psd3-a35-baffle", "bi_model_d16_over_measured", "greater_than", "", "1"};
    // Measured = the model fed with `scale` x (its value fed with d_mm).
    auto measured_as = [&](double d_mm, double scale) {
        Cases c;
        put(c, "bi-psd3-a35-baffle",
            {{"runup_R1_max", scale * hr(n, sd(d_mm)) * h},
             {"F_R1_peak", force_for_alpha(scale * alpha(n, sd(d_mm), true), 0.55, 3.8, h)}});
        free_case(c, "bi-psd3-a35", n, 3.8, h);
        return c;
    };
    // "12 mm beats 8 mm": measured = the 8 mm model. Fed with 16 mm the ratios are 1.100
    // (Eq. 18) and 1.335 (Eq. 9), both > 1; mean |error| 8 mm 0, 12 mm 0.145, 16 mm 0.218:
    // 12 mm beats 16 mm, not 8 mm.
    const Cases at8 = measured_as(8, 1.0);
    const Row r8 = judge(k, at8);
    EXPECT_EQ(r8.status, st::kFail);
    ASSERT_TRUE(r8.ours);
    EXPECT_NEAR(*r8.ours, hr(n, sd(16)) / hr(n, sd(8)), 1e-9);  // > 1: the band half holds
    EXPECT_GT(*r8.ours, 1.0);
    // "12 mm beats 16 mm": measured 1 % below the 16 mm model. Fed with 16 mm both ratios are
    // 1.01 > 1 (error 0.010); fed with 12 mm 1.01 x (0.969, 0.916): error 0.048; fed with 8 mm
    // 1.01 x (0.909, 0.749): error 0.163. 12 mm beats 8 mm, not 16 mm.
    const Row r16 = judge(k, measured_as(16, 1 / 1.01));
    EXPECT_EQ(r16.status, st::kFail);
    ASSERT_TRUE(r16.ours);
    EXPECT_NEAR(*r16.ours, 1.01, 1e-9);
}

TEST(ModelClaims, Eq18FedWithTheFrontalFroudeNumber) {
    // Ratios model/measured 0.9, 0.8, 0.7 at N'_Fr 6, 8, 10: all below 1 and falling.
    Cases c;
    const double np[3] = {6, 8, 10}, r[3] = {0.9, 0.8, 0.7}, hfro = 0.02;
    std::string names;
    for (int i = 0; i < 3; ++i) {
        const int a = 25 + 10 * i;
        put(c, mono(10, a, "baffle"), {{"runup_R1_max", hfro * hr(np[i], sd(10)) / r[i]}});
        free_case(c, mono(10, a, "baffle").substr(0, 12), 5.0, 3.0, 0.05, 0.55,
                  {{"N_Fr_prime", np[i]}, {"h_f_fro", hfro}});
        names += mono(10, a, "baffle") + " ";
    }
    const Claim k{names, "eq18_frontal_pred_over_measured", "less_than", "", "", "1"};
    const Row row = judge(k, c);
    EXPECT_EQ(row.status, st::kPass);
    EXPECT_NEAR(*row.ours, 0.9, 1e-9);  // the ratio closest to 1
    // Underestimation shrinking with N'_Fr (ratios 0.7, 0.8, 0.9): all < 1 but tau > 0.
    for (int i = 0; i < 3; ++i)
        c[mono(10, 25 + 10 * i, "baffle")].summary["runup_R1_max"] =
            hfro * hr(np[i], sd(10)) / r[2 - i];
    EXPECT_EQ(judge(k, c).status, st::kFail);
}

TEST(ModelClaims, LargestEq18RunUpErrorAtCoarseGentleCases) {
    Cases c;
    // Errors |Eq. 18 / measured - 1|: 16 mm 25 deg 0.3, 10 mm 45 deg 0.1.
    put(c, mono(16, 25, "baffle"), {{"runup_R1_max", 0.04 * hr(4.1, sd(16)) / 1.3}});
    free_case(c, "mono-d16-a25", 4.1, 2.5, 0.04);
    put(c, mono(10, 45, "baffle"), {{"runup_R1_max", 0.06 * hr(7.0, sd(10)) / 1.1}});
    free_case(c, "mono-d10-a45", 7.0, 4.6, 0.06);
    const std::string names = mono(16, 25, "baffle") + " " + mono(10, 45, "baffle");
    const Row r = judge({names, "eq18_runup_rel_error", "trend"}, c);
    EXPECT_EQ(r.status, st::kPass);
    EXPECT_NEAR(*r.ours, 0.3, 1e-9);
    c[mono(10, 45, "baffle")].summary["runup_R1_max"] = 0.06 * hr(7.0, sd(10)) / 1.5;
    EXPECT_EQ(judge({names, "eq18_runup_rel_error", "trend"}, c).status, st::kFail);
}

// eq18_runup_captures_trend's two halves ("14 and 16 mm", "especially at lower N_Fr": 25-30
// deg), each deciding alone: the largest error at a coarse size on a steep slope, at a fine size
// on a gentle one, and at the corner both halves include (14 mm, 30 deg).
TEST(ModelClaims, LargestEq18RunUpErrorNeedsBothACoarseSizeAndAGentleSlope) {
    // Errors |Eq. 18 / measured - 1|: the case under test 0.3, 10 mm at 35 deg 0.1.
    auto largest_at = [](double d, int a) {
        Cases c;
        const std::string free = mono(d, a, "free"), stem = free.substr(0, free.size() - 5);
        put(c, mono(d, a, "baffle"), {{"runup_R1_max", 0.04 * hr(4.1, sd(d)) / 1.3}});
        free_case(c, stem, 4.1, 2.5, 0.04);
        put(c, mono(10, 35, "baffle"), {{"runup_R1_max", 0.06 * hr(7.0, sd(10)) / 1.1}});
        free_case(c, "mono-d10-a35", 7.0, 4.6, 0.06);
        const Row r = judge(
            {mono(d, a, "baffle") + " " + mono(10, 35, "baffle"), "eq18_runup_rel_error", "trend"},
            c);
        EXPECT_TRUE(r.ours && std::fabs(*r.ours - 0.3) < 1e-9) << stem;  // the largest, shown
        return r.status;
    };
    EXPECT_EQ(largest_at(16, 45), st::kFail);  // coarse, but 45 deg: the slope half decides
    EXPECT_EQ(largest_at(16, 35), st::kFail);  // just past 30 deg
    EXPECT_EQ(largest_at(8, 25), st::kFail);   // 25 deg, but 8 mm: the size half decides
    EXPECT_EQ(largest_at(12.5, 30), st::kFail);
    EXPECT_EQ(largest_at(14, 30), st::kPass);  // both ends included
    EXPECT_EQ(largest_at(16, 25), st::kPass);
}

TEST(ModelClaims, PsiEnergyLessSpreadThanPsiMomentum) {
    Cases c;
    // psi_e 0.30, 0.33: spread 0.03 / 0.315; psi_m 0.5, 0.7: 0.2 / 0.6.
    put(c, mono(10, 25, "baffle"), {{"psi_e", 0.30}, {"psi_m", 0.5}});
    put(c, mono(10, 45, "baffle"), {{"psi_e", 0.33}, {"psi_m", 0.7}});
    const std::string names = mono(10, 25, "baffle") + " " + mono(10, 45, "baffle");
    const Row r = judge({names, "psi_e_vs_psi_m_NFr_dependence", "trend"}, c);
    EXPECT_EQ(r.status, st::kPass);
    EXPECT_NEAR(*r.ours, (0.03 / 0.315) / (0.2 / 0.6), 1e-12);
    c[mono(10, 45, "baffle")].summary["psi_m"] = 0.51;
    EXPECT_EQ(judge({names, "psi_e_vs_psi_m_NFr_dependence", "trend"}, c).status, st::kFail);
}

TEST(ModelClaims, Eq20SideIsShownNotJudged) {
    Cases c;
    // Eq. 20 at 7 mm (S_B/delta 10), N_Fr 5: (0.26 + 0.194)(1 + 0.11 x 5.625) = 0.7359.
    const double line = psi_m(5.0, 10.0);
    ASSERT_NEAR(line, (0.26 + 0.0388 * 5) * (1 + 0.11 * 5.625), 1e-12);
    put(c, mono(7, 25, "baffle"), {{"psi_m", line - 0.1}});
    put(c, mono(7, 30, "baffle"), {{"psi_m", line + 0.1}});
    free_case(c, "mono-d7-a25", 5.0);
    free_case(c, "mono-d7-a30", 5.0);
    const Row r = judge(
        {mono(7, 25, "baffle") + " " + mono(7, 30, "baffle"), "eq20_bounds_7mm_data", "none"}, c);
    EXPECT_EQ(r.status, st::kNotJudged);
    EXPECT_DOUBLE_EQ(*r.ours, 0.5);
}

// ---- energy ----------------------------------------------------------------------------------

TEST(EnergyClaims, InterparticleIncreaseGrowsWithFroudeNotWithSize) {
    // Increase = 0.05 N_Fr: slope 0.05; mean range across sizes (0.02 at 25, 0.025 at 45 deg)
    // below the mean range across slopes (0.125 at 10 mm, 0.12 at 16 mm).
    Cases c;
    const double n[2][2] = {{4.5, 7.0}, {4.1, 6.5}};  // [10 mm, 16 mm][25, 45 deg]
    std::string names;
    for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j) {
            const double d = i ? 16 : 10;
            const int a = j ? 45 : 25;
            put(c, mono(d, a, "baffle"),
                {{"E_d_pp_final_frac", 0.1 + 0.05 * n[i][j]},
                 {"E_d_pf_final_frac", 0.3 - 0.02 * n[i][j]}});
            free_case(c, mono(d, a, "baffle").substr(0, mono(d, a, "baffle").size() - 7), n[i][j],
                      3.0, 0.05, 0.55, {{"E_d_pp_final_frac", 0.1}, {"E_d_pf_final_frac", 0.3}});
            names += mono(d, a, "baffle") + " ";
        }
    const Row pp = judge({names, "energy_Ed_pp_increase_vs_NFr_slope", "trend"}, c);
    EXPECT_EQ(pp.status, st::kPass);
    EXPECT_NEAR(*pp.ours, 0.05, 1e-12);
    const Row pf = judge({names, "energy_Ed_pf_difference_vs_NFr_slope", "trend"}, c);
    EXPECT_EQ(pf.status, st::kPass);
    EXPECT_NEAR(*pf.ours, -0.02, 1e-12);
    // Sizes now differ more than slopes: 16 mm increase 0.3 higher at both slopes.
    for (int a : {25, 45}) c[mono(16, a, "baffle")].summary["E_d_pp_final_frac"] += 0.3;
    EXPECT_EQ(judge({names, "energy_Ed_pp_increase_vs_NFr_slope", "trend"}, c).status, st::kFail);
}

TEST(EnergyClaims, InterparticleLossIsTheMainOne) {
    Cases c;
    put(c, "mono-d10-a35-baffle",
        {{"E_d_pp_final_frac", 0.43}, {"E_d_pf_final_frac", 0.31}, {"E_d_pb_final_frac", 0.015}});
    const Claim k{"mono-d10-a35-baffle", "energy_Ed_pp_over_Ed_pf_final", "trend"};
    const Row r = judge(k, c);
    EXPECT_EQ(r.status, st::kPass);
    EXPECT_NEAR(*r.ours, 0.43 / 0.31, 1e-12);
    c["mono-d10-a35-baffle"].summary["ts_E_d_pb_peak_frac"] = 0.03;  // above 2.75 %
    EXPECT_EQ(judge(k, c).status, st::kFail);
}

TEST(GenericClaims, AggregatesOverTheListedCases) {
    Cases c;
    put(c, "mono-d10-a35-baffle", {{"F_R1_peak", 200.0}});
    put(c, "mono-d16-a35-baffle", {{"F_R1_peak", 250.0}});
    const std::string two = "mono-d16-a35-baffle mono-d10-a35-baffle";
    EXPECT_NEAR(*judge({two, "ratio:F_R1_peak", "approx", "", "0", "9"}, c).ours, 1.25, 1e-12);
    EXPECT_NEAR(*judge({two, "diff:F_R1_peak", "approx", "", "0", "99"}, c).ours, 50, 1e-12);
    EXPECT_NEAR(*judge({two, "mean:F_R1_peak", "approx", "", "0", "999"}, c).ours, 225, 1e-12);
    // Every case must meet a bound; the value nearest to (or beyond) its end is shown.
    const Row each = judge({two, "F_R1_peak", "less_than", "", "", "240"}, c);
    EXPECT_EQ(each.status, st::kFail);
    EXPECT_DOUBLE_EQ(*each.ours, 250);
    // An unknown metric, and a trend without a stated criterion, are not judged.
    EXPECT_EQ(judge({two, "impulse_R1", "greater_than", "", "1"}, c).status, st::kNotJudged);
    EXPECT_EQ(judge({two, "F_R1_peak", "trend"}, c).status, st::kNotJudged);
    EXPECT_EQ(judge({two, "F_R1_peak", "approx"}, c).status, st::kNotJudged);  // no band at all
}

}  // namespace
