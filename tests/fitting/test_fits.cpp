// Ceres fits on synthetic data: recovery of known coefficients, honest standard errors, and
// clear errors for degenerate data.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "fits.hpp"
#include "io/error.hpp"

using namespace bb;

namespace {

// The six S_B/delta values of the study (70 mm over 7, 8, 10, 12.5, 14, 16 mm).
const double kRatios[] = {10.0, 8.75, 7.0, 5.6, 5.0, 4.375};

std::vector<fit::PsiEPoint> psi_e_data(double a, double b, double sigma, unsigned seed,
                                       int repeats = 10) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, sigma);
    std::vector<fit::PsiEPoint> pts;
    for (int r = 0; r < repeats; ++r)
        for (double x : kRatios) pts.push_back({x, a + b * x + noise(rng)});
    return pts;
}

// Eq. 20 typed out here, not taken from jet_model.hpp (the fit evaluates that one):
// psi_m = (c + d N_Fr)(1 + k (S_B/delta - 4.375)).
std::vector<fit::PsiMPoint> psi_m_data(const double* cdk, double sigma, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, sigma);
    std::vector<fit::PsiMPoint> pts;
    for (double n = 4.0; n <= 7.5; n += 0.5)
        for (double x : kRatios)
            pts.push_back(
                {n, x, (cdk[0] + cdk[1] * n) * (1.0 + cdk[2] * (x - 4.375)) + noise(rng)});
    return pts;
}

std::vector<fit::Alpha0Point> alpha0_data(double p, double q, double sigma, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, sigma);
    std::vector<fit::Alpha0Point> pts;
    for (int i = 0; i < 60; ++i) {
        const double n = 4.0 + 3.5 * i / 59.0;
        pts.push_back({n, p * std::pow(n, q) + noise(rng)});
    }
    return pts;
}

void expect_all_finite(const fit::FitResult& r) {
    for (double v : r.coefficients) EXPECT_TRUE(std::isfinite(v));
    for (double v : r.std_errors) EXPECT_TRUE(std::isfinite(v));
    for (double v : r.residuals) EXPECT_TRUE(std::isfinite(v));
    EXPECT_TRUE(std::isfinite(r.rms));
}

}  // namespace

// With Gaussian noise the estimate is (asymptotically, exactly for the linear Eq. 19) normal
// about the true value with the standard deviation the fit reports, so |estimate - true| < 3 SE
// holds with probability 99.73 % per coefficient; 60 points make the asymptotics good. The
// seed is fixed, so the test is deterministic; the bound is not tuned to the seed.
TEST(Fits, PsiELineRecoversKnownCoefficients) {
    const auto pts = psi_e_data(0.2, 0.02, 0.01, 12345);
    const auto r = fit::fit_psi_e(pts);
    expect_all_finite(r);
    ASSERT_EQ(r.names, (std::vector<std::string>{"a", "b"}));
    EXPECT_EQ(r.n, 60);
    EXPECT_EQ(r.dof, 58);
    EXPECT_LT(std::fabs(r.coefficients[0] - 0.2), 3 * r.std_errors[0]);
    EXPECT_LT(std::fabs(r.coefficients[1] - 0.02), 3 * r.std_errors[1]);
    EXPECT_GT(r.std_errors[0], 0.0);
    // published values are reported beside the fit
    EXPECT_DOUBLE_EQ(r.published[0], 0.116);
    EXPECT_DOUBLE_EQ(r.published[1], 0.0281);
    // s estimates sigma: 58 s^2/sigma^2 ~ chi2(58); Wilson-Hilferty at z = -/+3.29 gives
    // 58 (1 - 2/522 -/+ 3.29 sqrt(2/522))^3 = 28.9, 100.2, so s/sigma in [0.70, 1.31] at 99.9 %.
    EXPECT_GT(r.residual_std / 0.01, 0.70);
    EXPECT_LT(r.residual_std / 0.01, 1.32);
    // residuals are observed - fitted
    EXPECT_NEAR(r.residuals[3], pts[3].psi_e - r.fitted[3], 1e-15);
}

// Four points by hand: x = 4, 5, 6, 7 and psi_e = 1, 3, 2, 4 give Sxx = 5, Sxy = 4, so
// b = 0.8 and a = 2.5 - 0.8 x 5.5 = -1.9; residuals -0.3, 0.9, -0.9, 0.3, SSR = 1.8, s^2 = 0.9
// (dof 2), se_b = sqrt(0.9/5), se_a = sqrt(0.9 (1/4 + 5.5^2/5)) = sqrt(5.67),
// cov(a, b) = -mean(x) s^2/Sxx = -0.99, so corr = -0.99 / (sqrt(0.18) sqrt(5.67)).
// Tolerances: Ceres stops when the cost changes by less than function_tolerance (1e-15) of
// itself, i.e. within 1e-15 x cost (0.9 = SSR/2) of the minimum; the cost rises as
// (1/2) d^T J^T J d with J^T J = [[4, 22], [22, 126]], smallest eigenvalue
// (130 - sqrt(130^2 - 4 x 20))/2 = 0.154, so the coefficients can sit
// |d| <= sqrt(2 x 1e-15 x 0.9 / 0.154) = 1.1e-7 off, and a residual (1 x da + 5 x db) 6.6e-7.
// The SSR and the standard errors are second order in d: 1e-9.
TEST(Fits, PsiELineAgainstAHandComputation) {
    const auto r = fit::fit_psi_e({{4, 1}, {5, 3}, {6, 2}, {7, 4}});
    EXPECT_NEAR(r.coefficients[1], 0.8, 1.1e-7);
    EXPECT_NEAR(r.coefficients[0], -1.9, 1.1e-7);
    EXPECT_NEAR(r.std_errors[1], std::sqrt(0.18), 1e-9);
    EXPECT_NEAR(r.std_errors[0], std::sqrt(5.67), 1e-9);
    EXPECT_NEAR(r.ssr, 1.8, 1e-9);
    EXPECT_NEAR(r.residual_std, std::sqrt(0.9), 1e-9);
    EXPECT_NEAR(fit::correlation(r, 0, 1), -0.99 / (std::sqrt(0.18) * std::sqrt(5.67)), 1e-9);
    EXPECT_NEAR(r.residuals[1], 0.9, 6.6e-7);
    // The published line 0.116 + 0.0281 x at x = 4..7 leaves 1 - 0.2284, 3 - 0.2565, ...
    double ssr_pub = 0;
    for (int i = 0; i < 4; ++i) {
        const double y[4] = {1, 3, 2, 4};
        const double e = y[i] - (0.116 + 0.0281 * (4 + i));
        ssr_pub += e * e;
    }
    EXPECT_NEAR(r.rms_published, std::sqrt(ssr_pub / 4), 1e-12);
}

// Eq. 21 through three exact points of 2 N^-1 plus one: p N^q with N = 1, 2, 4 and
// alpha_0 = 2, 1, 0.5 is exactly p = 2, q = -1 (log alpha_0 = log 2 - log N).
TEST(Fits, PowerLawThroughExactPoints) {
    const auto r = fit::fit_alpha0({{1, 2.0}, {2, 1.0}, {4, 0.5}, {8, 0.25}});
    EXPECT_NEAR(r.coefficients[0], 2.0, 1e-8);
    EXPECT_NEAR(r.coefficients[1], -1.0, 1e-8);
    EXPECT_LT(r.rms, 1e-9);
}

TEST(Fits, NoiselessDataAreFittedExactly) {
    const auto r = fit::fit_psi_e(psi_e_data(0.2, 0.02, 0.0, 1));
    EXPECT_NEAR(r.coefficients[0], 0.2, 1e-9);
    EXPECT_NEAR(r.coefficients[1], 0.02, 1e-10);
    EXPECT_LT(r.rms, 1e-10);
    for (double se : r.std_errors) EXPECT_TRUE(std::isfinite(se));
}

TEST(Fits, PsiMRecoversKnownCoefficients) {
    const double truth[3] = {0.30, 0.030, 0.15};
    const auto r = fit::fit_psi_m(psi_m_data(truth, 0.01, 777));
    expect_all_finite(r);
    EXPECT_EQ(r.n, 48);
    EXPECT_EQ(r.dof, 45);
    for (int k = 0; k < 3; ++k)
        EXPECT_LT(std::fabs(r.coefficients[k] - truth[k]), 3 * r.std_errors[k]) << r.names[k];
    EXPECT_DOUBLE_EQ(r.published[2], 0.11);
}

TEST(Fits, Alpha0PowerLawRecoversKnownCoefficients) {
    const auto r = fit::fit_alpha0(alpha0_data(8.0, -1.7, 0.01, 4242));
    expect_all_finite(r);
    EXPECT_LT(std::fabs(r.coefficients[0] - 8.0), 3 * r.std_errors[0]);
    EXPECT_LT(std::fabs(r.coefficients[1] + 1.7), 3 * r.std_errors[1]);
    EXPECT_DOUBLE_EQ(r.published[0], 9.3);
    EXPECT_DOUBLE_EQ(r.published[1], -1.9);
}

// Is the reported standard error the real scatter of the estimate? Refit M = 50 independent
// noise draws. If SE is right, the sample variance S^2 of the 50 estimates obeys
// 49 S^2/SE^2 ~ chi2(49). Wilson-Hilferty quantiles at 0.05 % and 99.95 % (z = -/+3.29):
// 49 (1 - 2/441 -/+ 3.29 sqrt(2/441))^3 = 22.7 and 88.3, so S/SE lies in
// [sqrt(22.7/49), sqrt(88.3/49)] = [0.681, 1.342] with probability 99.9 %. We compare with the
// mean reported SE; for n - p = 58 that mean is c4 = 1 - 1/(4*58) = 0.996 of the true sigma and
// scatters by ~1/sqrt(2*58*50) = 1.3 %, which widens the band by a 0.98 factor: [0.66, 1.37].
namespace {
template <typename Fit, typename Make>
void check_spread(Fit fit, Make make, int n_coef) {
    const int m = 50;
    std::vector<std::vector<double>> est(static_cast<size_t>(n_coef));
    std::vector<double> se_sum(static_cast<size_t>(n_coef), 0.0);
    for (int i = 0; i < m; ++i) {
        const auto r = fit(make(1000u + static_cast<unsigned>(i)));
        for (int k = 0; k < n_coef; ++k) {
            est[k].push_back(r.coefficients[k]);
            se_sum[k] += r.std_errors[k];
        }
    }
    for (int k = 0; k < n_coef; ++k) {
        double mean = 0.0, var = 0.0;
        for (double v : est[k]) mean += v / m;
        for (double v : est[k]) var += (v - mean) * (v - mean) / (m - 1);
        const double ratio = std::sqrt(var) / (se_sum[k] / m);
        EXPECT_GT(ratio, 0.66) << "coefficient " << k;
        EXPECT_LT(ratio, 1.37) << "coefficient " << k;
    }
}
}  // namespace

TEST(Fits, StandardErrorMatchesSpreadOverNoiseDraws_PsiE) {
    check_spread([](const auto& p) { return fit::fit_psi_e(p); },
                 [](unsigned seed) { return psi_e_data(0.2, 0.02, 0.01, seed); }, 2);
}

// Nonlinear: the linearised SE is asymptotic; with noise 0.005 on values 0.2-0.5 the curvature
// of p N^q over the data is negligible, so the same band applies.
TEST(Fits, StandardErrorMatchesSpreadOverNoiseDraws_Alpha0) {
    check_spread([](const auto& p) { return fit::fit_alpha0(p); },
                 [](unsigned seed) { return alpha0_data(8.0, -1.7, 0.005, seed); }, 2);
}

namespace {
void expect_user_error_mentioning(const std::function<void()>& f, const std::string& text) {
    try {
        f();
        FAIL() << "no exception";
    } catch (const UserError& e) {
        EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
}
}  // namespace

TEST(Fits, DegenerateDataAreUserErrors) {
    // one point, and exactly as many points as coefficients (dof = 0: no noise estimate)
    expect_user_error_mentioning([] { fit::fit_psi_e({{7.0, 0.3}}); }, "need at least 3");
    expect_user_error_mentioning(
        [] {
            fit::fit_psi_e({{7.0, 0.3}, {5.0, 0.25}});
        },
        "need at least 3");
    expect_user_error_mentioning([] { fit::fit_alpha0({}); }, "0 point");
    // all the same S_B/delta: the slope is undetermined
    expect_user_error_mentioning(
        [] {
            fit::fit_psi_e({{7.0, 0.3}, {7.0, 0.31}, {7.0, 0.29}, {7.0, 0.30}});
        },
        "same S_B/delta");
    // non-finite values
    expect_user_error_mentioning(
        [] {
            fit::fit_psi_e({{7.0, 0.3}, {5.0, NAN}, {4.0, 0.2}});
        },
        "non-finite");
    expect_user_error_mentioning(
        [] {
            fit::fit_alpha0({{4.0, 0.5}, {INFINITY, 0.3}, {6.0, 0.2}});
        },
        "non-finite");
    // power law needs N_Fr > 0; constant N_Fr leaves p and q inseparable
    expect_user_error_mentioning(
        [] {
            fit::fit_alpha0({{4.0, 0.5}, {0.0, 0.3}, {6.0, 0.2}});
        },
        "N_Fr <= 0");
    expect_user_error_mentioning(
        [] {
            fit::fit_alpha0({{5.0, 0.5}, {5.0, 0.3}, {5.0, 0.2}});
        },
        "same N_Fr");
    // psi_m: constant N_Fr, constant S_B/delta
    expect_user_error_mentioning(
        [] {
            fit::fit_psi_m({{5, 4, 0.5}, {5, 6, 0.6}, {5, 8, 0.7}, {5, 9, 0.75}});
        },
        "same N_Fr");
    expect_user_error_mentioning(
        [] {
            fit::fit_psi_m({{4, 7, 0.5}, {5, 7, 0.6}, {6, 7, 0.7}, {7, 7, 0.75}});
        },
        "same S_B/delta");
}

// Both inputs vary, but only two distinct (N_Fr, S_B/delta) pairs exist: three coefficients
// cannot be determined by two distinct rows. Only the Jacobian rank check can see this.
TEST(Fits, CollinearDesignIsCaughtByTheRankCheck) {
    std::vector<fit::PsiMPoint> pts;
    for (int i = 0; i < 3; ++i) {
        pts.push_back({4.0, 5.0, 0.45});
        pts.push_back({6.0, 8.0, 0.80});
    }
    expect_user_error_mentioning([&] { fit::fit_psi_m(pts); }, "rank-deficient");
}

TEST(Fits, JsonHasCoefficientsErrorsAndPublished) {
    const auto r = fit::fit_psi_e(psi_e_data(0.2, 0.02, 0.01, 5));
    const json::Value v = fit::to_json(r);
    EXPECT_NEAR(v.at("coefficients").at("a").number(), r.coefficients[0], 1e-15);
    EXPECT_NEAR(v.at("std_errors").at("b").number(), r.std_errors[1], 1e-15);
    EXPECT_DOUBLE_EQ(v.at("published").at("b").number(), 0.0281);
    EXPECT_EQ(v.at("n").number(), 60.0);
    EXPECT_EQ(v.at("dof").number(), 58.0);
}

// For the straight line, (X^T X)^-1 is proportional to [[sum x^2, -sum x], [-sum x, n]], so
// corr(a, b) = -sum x / sqrt(n sum x^2), whatever the noise: with the six S_B/delta values
// (sum 40.725; sum x^2 = 100 + 76.5625 + 49 + 31.36 + 25 + 19.140625 = 301.063125) that is
// -40.725/sqrt(6*301.063125) = -40.725/42.5015 = -0.95820.
TEST(Fits, LineCorrelationIsFixedByTheDesign) {
    const auto r = fit::fit_psi_e(psi_e_data(0.2, 0.02, 0.01, 9, 1));
    EXPECT_NEAR(fit::correlation(r, 0, 1), -0.95820, 1e-4);
    EXPECT_NEAR(fit::to_json(r).at("correlation").at("a,b").number(), -0.95820, 1e-4);
}
