// The interval-mean accumulator of the row force (interval_means.hpp), fed step by step as a
// run does. Tolerances: a bin's mean is a sum of at most a few hundred products of doubles, each
// exact to 2^-53 relative, so 1e-12 of the signal's scale is some thousand times the rounding and
// still far below any physical difference.
#include <gtest/gtest.h>

#include <cmath>

#include "interval_means.hpp"

using bb::metrics::IntervalMeans;
using bb::metrics::rebin;

TEST(IntervalMeans, AConstantForceReadsAsThatConstantWhateverTheStep) {
    // dt = 37 µs is no divisor of 0.1 ms: steps straddle the bin edges.
    const double dt = 3.7e-5, f = 123.4;
    IntervalMeans fine(1e-4, 1);
    for (int k = 1; k <= 10000; ++k) fine.add((k - 1) * dt, k * dt, &f);
    const auto m = fine.means(0, 10000 * dt);
    ASSERT_EQ(m.size(), 3700u);  // 0.37 s of 0.1 ms bins
    for (double x : m) EXPECT_NEAR(x, f, 1e-12 * f);
    EXPECT_NEAR(fine.ends(10000 * dt).back(), 0.37, 1e-12);
}

TEST(IntervalMeans, AnImpulseTrainReadsAsItsMean) {
    // Impulses of 2 mN s every 0.25 ms (one 10 µs step of 200 N each): 4 per millisecond, a mean
    // of 4 × 0.002 / 0.001 = 8 N in every 1 ms bin; in 0.1 ms bins 0.002 / 1e-4 = 20 N in the
    // bins that hold one and 0 elsewhere, 8 N again on average.
    const double dt = 1e-5;
    IntervalMeans coarse(1e-3, 1), fine(1e-4, 1);
    for (int k = 1; k <= 2000; ++k) {
        const double f = k % 25 == 0 ? 0.002 / dt : 0.0;
        coarse.add((k - 1) * dt, k * dt, &f);
        fine.add((k - 1) * dt, k * dt, &f);
    }
    const auto c = coarse.means(0, 2000 * dt);
    ASSERT_EQ(c.size(), 20u);
    for (double x : c) EXPECT_NEAR(x, 8.0, 1e-12 * 200);
    int loaded = 0;
    for (double x : fine.means(0, 2000 * dt)) {
        EXPECT_TRUE(std::fabs(x) < 1e-12 * 200 || std::fabs(x - 20.0) < 1e-12 * 200) << x;
        loaded += std::fabs(x - 20.0) < 1e-9;
    }
    EXPECT_EQ(loaded, 80);  // 4 per ms over 20 ms
}

TEST(IntervalMeans, TheFineSeriesReBinnedIsTheCoarseIntervalMean) {
    // A varying force (a ramp and two frequencies), steps of 37 µs: the 0.1 ms means averaged ten
    // at a time are the 1 ms means accumulated directly, and five at a time the 0.5 ms ones.
    const double dt = 3.7e-5;
    IntervalMeans fine(1e-4, 1), half(5e-4, 1), milli(1e-3, 1);
    for (int k = 1; k <= 27000; ++k) {
        const double t = k * dt;
        const double f = 40 + 300 * t + 25 * std::sin(2 * M_PI * 37 * t) + 9 * std::cos(950 * t);
        fine.add(t - dt, t, &f);
        half.add(t - dt, t, &f);
        milli.add(t - dt, t, &f);
    }
    const double t_end = 27000 * dt;
    const auto r10 = rebin(fine.means(0, t_end), 10), r5 = rebin(fine.means(0, t_end), 5);
    const auto m = milli.means(0, t_end), h = half.means(0, t_end);
    ASSERT_EQ(r10.size(), m.size());
    ASSERT_EQ(r5.size(), h.size());
    for (size_t i = 0; i < m.size(); ++i) EXPECT_NEAR(r10[i], m[i], 1e-12 * 400) << i;
    for (size_t i = 0; i < h.size(); ++i) EXPECT_NEAR(r5[i], h[i], 1e-12 * 400) << i;
}

TEST(IntervalMeans, RebinAveragesWholeGroupsOnly) {
    EXPECT_EQ(rebin({1.0, 3.0, 5.0, 11.0, 7.0}, 2), (std::vector<double>{2.0, 8.0}));
    EXPECT_TRUE(rebin({1.0}, 2).empty());
}
