// The thread guard (thread_guard.hpp): it times one thread against all now and then and runs on
// the faster, and — results being independent of the thread count — a run it steers is bitwise
// the run on a fixed count.
#include <gtest/gtest.h>

#include <random>

#include "bb/engine/thread_guard.hpp"
#include "engine_test_util.hpp"

using namespace bbtest;
using bb::engine::ThreadGuard;

namespace {

// Drives the guard through one period in which a step takes t1 seconds on one thread and tn on
// all; returns how many steps of the period ran on one thread.
long long one_period(ThreadGuard& g, double t1, double tn, bool rebuild_one_thread = false) {
    long long on_one = 0;
    for (long long k = 0; k < ThreadGuard::kPeriod; ++k) {
        const bool one = g.threads() == 1;
        on_one += one;
        // A rebuild step on one thread that took 100x longer must not count.
        const bool rebuilt = rebuild_one_thread && one && k % 2 == 0;
        g.step_done(rebuilt ? 100 * t1 : (one ? t1 : tn), rebuilt);
    }
    return on_one;
}

}  // namespace

TEST(ThreadGuard, RunsOnTheFasterAndProbesEveryPeriod) {
    constexpr long long W = ThreadGuard::kWindow, P = ThreadGuard::kPeriod;
    ThreadGuard g;
    g.configure(2, true);
    EXPECT_EQ(g.threads(), 1);  // the period starts with the one-thread window
    // Two threads 1.6x faster: one-thread steps only in the probe window.
    EXPECT_EQ(one_period(g, 1.0, 1.0 / 1.6), W);
    EXPECT_EQ(g.best(), 2);
    // A busy core: two threads 4x slower. The probe sees it and the rest runs on one.
    EXPECT_EQ(one_period(g, 1.0, 4.0), P - W);
    EXPECT_EQ(g.best(), 1);
    // The load goes away: the next probe returns to two threads.
    EXPECT_EQ(one_period(g, 1.0, 0.6), W);
    // Rebuild steps are not timed: 100x slower one-thread rebuilds do not flip the choice.
    EXPECT_EQ(one_period(g, 1.0, 4.0, true), P - W);
    // Off, or one thread at most: no probing.
    g.configure(2, false);
    EXPECT_EQ(one_period(g, 1.0, 4.0), 0);
    g.configure(1, true);
    EXPECT_EQ(one_period(g, 1.0, 4.0), P);
}

TEST(ThreadGuard, SteeredRunIsBitwiseTheFixedRun) {
    auto run = [](int threads, bool adaptive) {
        const int m = 0;  // glass(), the only material
        Simulation sim(glass(PairInput{0.5, 0.7, 0.06}), threaded_chute_config(threads, adaptive));
        sim.add_plane(Vec3{0, 0, 0}, Vec3{0, 0, 1}, m, "floor");
        std::mt19937_64 rng(2);
        std::uniform_real_distribution<double> U(-1, 1);
        for (int k = 0; k < 200; ++k)
            sim.add_particle(Vec3{0.0105 * (k % 6), -0.025 + 0.0105 * ((k / 6) % 5),
                                  0.006 + 0.0105 * (k / 30) + 0.001 * U(rng)},
                             kR, m, 0, Vec3{U(rng), U(rng), 0});
        // Past one guard period, so that probe and chosen phases both occur.
        sim.step(ThreadGuard::kPeriod + 3 * ThreadGuard::kWindow);
        return sim.save_state();  // every array, the ledger and the counters, as bytes
    };
    const std::string fixed1 = run(1, false), steered = run(2, true), fixed2 = run(2, false);
    // The states differ only in RunStats (timings, threads_used); compare the particles'
    // trajectories through a restored copy's arrays instead of the raw bytes.
    auto arrays = [](const std::string& state) {
        Simulation s(glass(PairInput{0.5, 0.7, 0.06}), SimulationConfig{});
        s.restore_state(state);
        const auto& p = s.particles();
        std::vector<double> v;
        for (size_t i = 0; i < p.size(); ++i)
            for (const Vec3& x : {p.pos[i], p.vel[i], p.omega[i], p.force[i]})
                v.insert(v.end(), {x.x, x.y, x.z});
        v.push_back(s.ledger().dissipated_total());
        return v;
    };
    EXPECT_EQ(arrays(fixed1), arrays(steered));
    EXPECT_EQ(arrays(fixed1), arrays(fixed2));
}
