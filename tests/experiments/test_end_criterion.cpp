// The stated end criterion (experiments/src/end_criterion.hpp), on hand-made histories sampled
// every 1/8 s (exact in binary, so the 0.5 s holds are met exactly where the comments say).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "end_criterion.hpp"

using bb::exp::EndCriterion;

namespace {

constexpr double kStep = 0.125;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Feeds samples t = 0, 1/8, ... up to `horizon` and returns the time of the first stop (NaN if
// none).
double stop_time(EndCriterion e, const std::function<EndCriterion::Sample(double)>& at,
                 double horizon = 6) {
    for (int i = 0; i * kStep <= horizon; ++i) {
        EndCriterion::Sample s = at(i * kStep);
        s.t = i * kStep;
        if (e.observe(s)) return s.t;
    }
    return kNaN;
}

// A baffle history: forces and run-ups rising until `peak_at`, then held below their maxima;
// E_k peaking at 1 s; E_d growing at `ed_rate` J/s until `ed_until`, then flat. E_0 = 100 J.
EndCriterion::Sample baffle(double t, double peak_at, double ed_rate, double ed_until) {
    EndCriterion::Sample s;
    const double rise = std::min(t, peak_at);
    s.watched = {100 * rise, 40 * rise, 0.1 * rise, 0.05 * rise};
    if (t > peak_at)
        for (double& w : s.watched) w *= 0.9;
    s.ek = t < 1 ? 50 * t : 50 * std::exp(-(t - 1));
    s.ed = ed_rate * std::min(t, ed_until);
    return s;
}

}  // namespace

TEST(EndCriterion, FreeFlowStopsWhenKineticEnergyHasDecayedAfterHalfASecond) {
    // E_0 = 100 J: E_k must fall below 0.2 J (0.2 % of E_0) and below 1 % of its peak of 50 J.
    auto ek = [](double t) {
        EndCriterion::Sample s;
        s.ek = t <= 0.25 ? 200 * t : t < 1 ? 0.1 : 0.3;  // peak 50 J at 0.25 s
        return s;
    };
    // 0.1 J from t = 0.375 s, but nothing stops before 0.5 s: the first sample after is 0.625.
    EXPECT_EQ(stop_time(EndCriterion(false, true, 100), ek), 0.625);
    // 0.3 J (above 0.2 % of E_0) never stops a run of E_0 = 100 J; with E_0 = 1000 J (2 J)
    // the 0.3 J samples stop it at 0.625 s: the rule is relative to E_0.
    auto later = [](double t) {
        EndCriterion::Sample s;
        s.ek = t <= 0.25 ? 200 * t : 0.3;
        return s;
    };
    EXPECT_TRUE(std::isnan(stop_time(EndCriterion(false, true, 100), later)));
    EXPECT_EQ(stop_time(EndCriterion(false, true, 1000), later), 0.625);
}

TEST(EndCriterion, BaffleRunStopsHalfASecondAfterTheLastMaximumOnceTheDissipationHasSettled) {
    // Peaks at 1 s, E_d flat from 1 s: no new maximum for 0.5 s and E_d grew by 0 over it at
    // t = 1.5 s, the first sample at which both hold.
    EXPECT_EQ(
        stop_time(EndCriterion(true, true, 100), [](double t) { return baffle(t, 1.0, 10, 1.0); }),
        1.5);
    // E_d still growing 2 J/s (1 J per 0.5 s, above 0.5 % of E_0) until 2 s: at 2.25 s it grew
    // 0.5 J since 1.75 s (not below 0.5 J); at 2.375 s 0.25 J since 1.875 s: stop.
    EXPECT_EQ(
        stop_time(EndCriterion(true, true, 100), [](double t) { return baffle(t, 1.0, 2, 2.0); }),
        2.375);
    // A maximum as late as 2 s holds the run until 2.5 s.
    EXPECT_EQ(
        stop_time(EndCriterion(true, true, 100), [](double t) { return baffle(t, 2.0, 10, 1.0); }),
        2.5);
}

TEST(EndCriterion, OneRisingWatchedQuantityKeepsTheRunGoing) {
    // Forces peak at 1 s but the R2 run-up (watched[3]) rises until 3 s: stop at 3.5 s.
    auto s = [](double t) {
        EndCriterion::Sample x = baffle(t, 1.0, 10, 1.0);
        x.watched[3] = std::min(t, 3.0);
        return x;
    };
    EXPECT_EQ(stop_time(EndCriterion(true, true, 100), s), 3.5);
}

TEST(EndCriterion, WithoutTheLedgerTheKineticEnergyDecidesOnceThePeaksHavePassed) {
    // No E_d (bidisperse runs book no ledger): after the hold, E_k must be below 1 % of its
    // peak: 50 e^-(t-1) < 0.5 from t - 1 > ln 100 = 4.605, i.e. the first sample t = 5.625 s.
    auto s = [](double t) {
        EndCriterion::Sample x = baffle(t, 1.0, 0, 0);
        x.ed = kNaN;
        return x;
    };
    EXPECT_EQ(stop_time(EndCriterion(true, false, 100), s), 5.625);
}
