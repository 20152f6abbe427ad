// End to end: the refits that the published Tables 3, 6 and 7 support, on the real CSV files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "io/error.hpp"
#include "refit.hpp"

using namespace bb;

namespace {

const std::string kRefDir = std::string(BB_SOURCE_DIR) + "/reference_tables";

bool tables_present() {
    for (const char* f :
         {"table3_free_flow_mono.csv", "table6_peak_force_mono.csv", "table7_runup_mono.csv"})
        if (!std::filesystem::exists(kRefDir + "/" + f)) return false;
    return true;
}

fit::Refit run(double phi_f) {
    fit::RefitOptions opt;
    opt.phi_f = phi_f;
    return fit::refit(fit::published_cases(kRefDir, phi_f), opt);
}

}  // namespace

TEST(PublishedFit, ReadsThirtyMonodisperseCases) {
    if (!tables_present()) GTEST_SKIP() << "reference tables not written yet";
    const auto cases = fit::published_cases(kRefDir, 0.5);
    ASSERT_EQ(cases.size(), 30u);  // 6 diameters x 5 slopes
    for (const auto& c : cases) {
        EXPECT_GT(c.froude, 3.0);
        EXPECT_GT(c.h_f, 0.0);
        EXPECT_GT(c.force_r1, 0.0);
        EXPECT_GT(c.runup_r1, c.h_f);  // run-up exceeds the flow depth in every case
    }
}

TEST(PublishedFit, ResultsAreFiniteAndSane) {
    if (!tables_present()) GTEST_SKIP() << "reference tables not written yet";
    const auto r = run(0.5);
    for (const auto* f : {&r.psi_e, &r.alpha0}) {
        EXPECT_EQ(f->n, 30);
        EXPECT_EQ(f->dof, 28);
        for (size_t k = 0; k < f->coefficients.size(); ++k) {
            EXPECT_TRUE(std::isfinite(f->coefficients[k]));
            EXPECT_TRUE(std::isfinite(f->std_errors[k]));
            EXPECT_GT(f->std_errors[k], 0.0);
        }
        // Provable: Ceres' Levenberg-Marquardt starts at the published coefficients and (with
        // monotonic steps, the default) accepts only steps that lower the cost, and the
        // published coefficients are a member of the same model family, so the refit can only
        // match the points at least as well: SSR(refit) <= SSR(published).
        EXPECT_LE(f->rms, f->rms_published + 1e-12);
    }
    // Each per-case psi_e inverted from Eq. 18 reproduces that case's measured run-up exactly,
    // with Eq. 18 and Eq. 20 typed out here (kappa_f 1.0, kappa_o 2.5, B 0.7):
    // h_r/h_f = sqrt((1 + (1 - psi_e)(N^2 + 2)) / ((psi_e/psi_m) 0.7 x 2.5)),
    // psi_m = (0.26 + 0.0388 N)(1 + 0.11 (70/d - 4.375)).
    for (size_t i = 0; i < r.cases.size(); ++i) {
        const auto& c = r.cases[i];
        const double pe = r.derived[i].psi_e_inverted, n = c.froude;
        const double pm = (0.26 + 0.0388 * n) * (1 + 0.11 * (70.0 / c.diameter_mm - 4.375));
        const double hr = std::sqrt((1 + (1 - pe) * (n * n + 2)) / (pe / pm * 0.7 * 2.5));
        EXPECT_NEAR(hr, c.runup_r1 / c.h_f, 1e-9) << c.label;
        EXPECT_NEAR(r.derived[i].psi_m_eq20, pm, 1e-12) << c.label;
        EXPECT_GT(pe, 0.0);
        EXPECT_LT(pe, 1.0);  // an energy reduction coefficient
    }
    // Psi_e refit line stays a reduction coefficient over the study's S_B/delta range.
    for (double x : {4.375, 10.0}) {
        const double pe = r.psi_e.coefficients[0] + r.psi_e.coefficients[1] * x;
        EXPECT_GT(pe, 0.0);
        EXPECT_LT(pe, 1.0);
    }
}

// Sanity of alpha_0 at N_Fr = 6 for phi_f = 0.5. Eq. 21 gives 6^1.9 = exp(1.9*1.791759) = 30.094,
// 9.3/30.094 = 0.3090. The
// alpha_0 errors of the nine cases with |N_Fr - 6| <= 0.5 (computed from the tables, not
// typed here) lie within a factor 1.5 of that; a least-squares curve through 30 points passes
// through its local data, so we assert (weak, checkable) that the refit at N_Fr = 6 lies within
// the range of those local errors, and (what the brief asks) within a factor 3 of Eq. 21.
TEST(PublishedFit, Alpha0AtFroudeSixIsNearEq21) {
    if (!tables_present()) GTEST_SKIP() << "reference tables not written yet";
    const auto r = run(0.5);
    const double fitted = r.alpha0.coefficients[0] * std::pow(6.0, r.alpha0.coefficients[1]);
    const double eq21 = 9.3 * std::pow(6.0, -1.9);
    EXPECT_NEAR(eq21, 0.3090, 1e-4);
    double lo = 1e9, hi = -1e9;
    int local = 0;
    for (size_t i = 0; i < r.cases.size(); ++i)
        if (std::fabs(r.cases[i].froude - 6.0) <= 0.5) {
            lo = std::min(lo, r.derived[i].alpha0_err);
            hi = std::max(hi, r.derived[i].alpha0_err);
            ++local;
        }
    ASSERT_GE(local, 5);
    EXPECT_GE(fitted, lo);
    EXPECT_LE(fitted, hi);
    EXPECT_GT(fitted / eq21, 1.0 / 3.0);
    EXPECT_LT(fitted / eq21, 3.0);
}

// One case by hand, 10 mm at 35 deg (Table 3: u 3.78 m/s, h 0.050 m, N_Fr 5.98; Table 6 R1
// 213.80 N; Table 7 R1 0.260 m), phi_f 0.5:
//   alpha_meas = (213.80/0.3) / (0.5 x 2650 x 3.78^2 x 0.050) = 712.667 / 946.607 = 0.75286;
//   psi_m (Eq. 20, S_B/delta 7) = (0.26 + 0.0388 x 5.98)(1 + 0.11 x 2.625) = 0.634096;
//   Eq. 9 with alpha_0 = 0: 1 - 0.634096 + 1/(2 x 5.98^2) = 0.379886;
//   psi_e from Eq. 18 squared (linear in psi_e): (1 + N^2 + 2) / (R^2 B kappa_o / psi_m + N^2 + 2)
//   with R = 0.260/0.050 = 5.2: 38.7604 / (27.04 x 1.75 / 0.634096 + 37.7604) = 0.344885.
TEST(PublishedFit, OneCaseByHand) {
    if (!tables_present()) GTEST_SKIP() << "reference tables not written yet";
    const auto r = run(0.5);
    size_t k = r.cases.size();
    for (size_t i = 0; i < r.cases.size(); ++i)
        if (r.cases[i].diameter_mm == 10 && r.cases[i].slope_deg == 35) k = i;
    ASSERT_LT(k, r.cases.size());
    const auto& d = r.derived[k];
    EXPECT_NEAR(d.alpha_meas, (213.80 / 0.3) / (0.5 * 2650 * 3.78 * 3.78 * 0.050), 1e-12);
    EXPECT_NEAR(d.alpha_meas, 0.75286, 1e-5);
    EXPECT_NEAR(d.psi_m_eq20, 0.634096, 1e-6);
    EXPECT_NEAR(d.alpha_no_alpha0, 0.379886, 1e-6);
    EXPECT_NEAR(d.alpha0_err, 0.75286 - 0.379886, 1e-5);
    EXPECT_NEAR(d.psi_e_inverted, 0.344885, 1e-6);
}

// rho_f = phi_f rho_s enters alpha_meas as 1/phi_f, exactly.
TEST(PublishedFit, PhiFScalesMeasuredAlpha) {
    if (!tables_present()) GTEST_SKIP() << "reference tables not written yet";
    const auto a = run(0.5), b = run(0.6);
    for (size_t i = 0; i < a.cases.size(); ++i)
        EXPECT_NEAR(b.derived[i].alpha_meas, a.derived[i].alpha_meas * 0.5 / 0.6, 1e-12);
}

TEST(PublishedFit, JsonLayout) {
    if (!tables_present()) GTEST_SKIP() << "reference tables not written yet";
    const json::Value v = fit::to_json(run(0.5));
    EXPECT_EQ(v.at("source").string(), "published");
    for (const char* k : {"coefficients", "std_errors", "published", "points", "rms"}) {
        EXPECT_TRUE(v.at("psi_e").has(k)) << k;
        EXPECT_TRUE(v.at("alpha0").has(k)) << k;
    }
    EXPECT_DOUBLE_EQ(v.at("psi_e").at("published").at("a").number(), 0.116);
    EXPECT_DOUBLE_EQ(v.at("alpha0").at("published").at("q").number(), -1.9);
    EXPECT_EQ(v.at("psi_e").at("points").array().size(), 30u);
    EXPECT_TRUE(v.at("psi_m").has("published"));
    EXPECT_DOUBLE_EQ(v.at("assumptions").at("phi_f").number(), 0.5);
}

TEST(PublishedFit, MissingFolderIsAUserError) {
    EXPECT_THROW(fit::published_cases("/nonexistent/reference_tables", 0.5), UserError);
}
