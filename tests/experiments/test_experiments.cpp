#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>

#include "catalog.hpp"
#include "fidelity.hpp"
#include "flume.hpp"
#include "io/error.hpp"
#include "run.hpp"
#include "smoothing.hpp"

using namespace bb;
using namespace bb::exp;

TEST(Catalog, HasThePapersNinetySixDistinctCases) {
    const auto& cases = all_cases();
    ASSERT_EQ(cases.size(), 96u);  // (6 x 5 + 6 x 3) x 2
    std::set<std::string> names;
    for (const auto& c : cases) names.insert(c.name);
    EXPECT_EQ(names.size(), 96u);
    EXPECT_EQ(find_case("mono-d12.5-a40-free").diameter_mm, 12.5);
    EXPECT_EQ(find_case("bi-psd3-a45-baffle").twin(), "bi-psd3-a45-free");
}

TEST(Catalog, MixturesComeFromTable2ByMass) {
    const Case& c = find_case("bi-psd2-a25-free");
    ASSERT_EQ(c.mix.size(), 2u);
    EXPECT_DOUBLE_EQ(c.mix[0].diameter, 0.008);
    EXPECT_DOUBLE_EQ(c.mix[0].mass_fraction, 0.8);  // Table 2: PSD2 = 80 % 8 mm, 20 % 16 mm
    EXPECT_DOUBLE_EQ(c.mix[1].mass_fraction, 0.2);
    EXPECT_NEAR(c.mean_diameter(), 0.8 * 0.008 + 0.2 * 0.016, 1e-15);
}

TEST(Catalog, UnknownNameSuggestsTheNearest) {
    try {
        find_case("mono-d10-a36-baffle");
        FAIL();
    } catch (const UserError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("mono-d10-a35-baffle"), std::string::npos) << m;
    }
    EXPECT_THROW(load_fidelity("turbo"), UserError);
}

TEST(Fidelity, TimeStepKeepsThePapersFractionOfTheRayleighTime) {
    // T_R ∝ sqrt(ρ/G) ∝ E^{-1/2}: softening E by s and stretching dt by 1/sqrt(s) keeps dt/T_R.
    const Fidelity q = load_fidelity("quick");
    const Fidelity p = load_fidelity("paper");
    EXPECT_NEAR(q.time_step() / p.time_step(), 1 / std::sqrt(q.young_scale), 1e-12);
    int a, b, c;
    auto mp = table1_materials(p.young_factor(), p.young_floor, a, b, c);
    auto mq = table1_materials(q.young_factor(), q.young_floor, a, b, c);
    const double r = 0.005;
    EXPECT_NEAR(p.time_step() / engine::rayleigh_time(r, mp.material(a)),
                q.time_step() / engine::rayleigh_time(r, mq.material(a)), 1e-12);
    // The floor keeps the softened barrier from going below the softened particles.
    EXPECT_GE(mq.material(c).young, q.young_floor);
}

TEST(Baffles, RowsAreStaggeredAndNeverStraddleThePeriodicBoundary) {
    for (int periods : {1, 3}) {
        const double half = 0.05 * periods;
        for (int row : {1, 2})
            for (double y : baffle_centres(row, periods)) {
                EXPECT_GT(y - 0.015, -half);
                EXPECT_LT(y + 0.015, half);
            }
        EXPECT_NEAR(baffle_centres(2, periods)[0] - baffle_centres(1, periods)[0], 0.05, 1e-12);
    }
}

TEST(Smoothing, ParabolicWindowAttenuatesBelowCutoffAndRemovesAbove) {
    // n = 200 samples, 5-point window: f_c = n/5 = 40 bins. A cosine at bin 8 keeps
    // 1 − (8·5/200)² = 0.96 of its amplitude; one at bin 60 (> f_c) is removed. Cosines sampled at
    // (i + ½) have equal first/last 1 % means, so the subtracted line is a constant (the DC bin,
    // passed with weight 1) and the result is exact to round-off. A linear ramp is subtracted and
    // restored whole: it passes unchanged.
    const size_t n = 200;
    std::vector<double> y(n), ramp(n);
    auto c = [&](double k, size_t i) { return std::cos(2 * M_PI * k * (i + 0.5) / double(n)); };
    for (size_t i = 0; i < n; ++i) {
        y[i] = c(8, i) + 0.5 * c(60, i);
        ramp[i] = 3.0 + 2.0 * static_cast<double>(i);
    }
    const auto s = fft_smooth(y, 5);
    for (size_t i = 0; i < n; ++i) EXPECT_NEAR(s[i], 0.96 * c(8, i), 1e-12);
    const auto r = fft_smooth(ramp, 5);
    for (size_t i = 0; i < n; ++i) EXPECT_NEAR(r[i], ramp[i], 1e-9 * ramp.back());
}
