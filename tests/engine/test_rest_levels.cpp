// Simulation::rest_levels, the read-only census behind `run --rest-census` (issue 27): a
// sphere's level is the largest |v| and |ω| R of itself and of the spheres it touches, +inf on a
// moving wall, and reading it changes no bit of the run.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "engine_test_util.hpp"

using namespace bbtest;

// A touches B (1e-7 m overlap), C slides over B at 0.1 m/s and is within A's list cutoff
// (2R + skin) without touching A, D sits alone and E rests against a box that moves.
TEST(RestLevels, ContactsRaiseTheLevelOnlyWhereSpheresTouch) {
    SimulationConfig cfg;
    cfg.dt = 1e-6;
    cfg.gravity = Vec3{0, 0, 0};
    cfg.skin = 5e-3;
    cfg.threads = 1;
    Simulation sim(glass(PairInput{0.5, 0.5, 0.0}), cfg);
    const double gap = 2 * kR - 1e-7;
    const int64_t a = sim.add_particle(Vec3{0, 0, 0}, kR, 0);
    const int64_t b = sim.add_particle(Vec3{gap, 0, 0}, kR, 0);
    const int64_t c = sim.add_particle(Vec3{gap, gap, 0}, kR, 0, 0, Vec3{0, 0, 0.1});
    const int64_t d = sim.add_particle(Vec3{0, 0.1, 0}, kR, 0);
    const int64_t e = sim.add_particle(Vec3{0.1, 0, 0}, kR, 0);
    const int box =
        sim.add_box(Vec3{0.1 + kR - 1e-7, -0.01, -0.01}, Vec3{0.13, 0.01, 0.01}, 0, "box");
    sim.set_wall_velocity(box, Vec3{0, 0, 0.01});
    std::vector<double> lv;
    sim.rest_levels(lv);  // before the first step: the particles' own levels
    ASSERT_EQ(lv.size(), 5u);
    sim.step(1);
    sim.rest_levels(lv);
    std::vector<double> by_id(lv.size());
    for (size_t k = 0; k < lv.size(); ++k)
        by_id[static_cast<size_t>(sim.particles().id[k])] = lv[k];
    EXPECT_LT(by_id[static_cast<size_t>(a)], 1e-5);  // its one partner B barely moves
    EXPECT_GT(by_id[static_cast<size_t>(b)], 0.09);  // C slides over it
    EXPECT_GT(by_id[static_cast<size_t>(c)], 0.09);
    EXPECT_EQ(by_id[static_cast<size_t>(d)], 0.0);
    EXPECT_TRUE(std::isinf(by_id[static_cast<size_t>(e)]));
}

// The chute of the thread test, 1500 steps, the census read every 10 steps or never: the
// same positions bit for bit.
TEST(RestLevels, ReadingChangesNothing) {
    auto run = [](bool census) {
        Simulation sim(glass(PairInput{0.5, 0.7, 0.06}), threaded_chute_config(1, false));
        sim.add_plane(Vec3{0, 0, 0}, Vec3{0, 0, 1}, 0, "base");
        std::mt19937_64 rng(5);
        std::uniform_real_distribution<double> U(-1, 1);
        for (int i = 0; i < 5; ++i)
            for (int j = 0; j < 5; ++j)
                for (int k = 0; k < 6; ++k)
                    sim.add_particle(
                        Vec3{0.0115 * i, -0.0288 + 0.0115 * j + 0.001 * U(rng), 0.006 + 0.0115 * k},
                        kR, 0, 0, Vec3{U(rng), U(rng), U(rng)});
        std::vector<double> lv;
        for (int s = 0; s < 150; ++s) {
            sim.step(10);
            if (census) sim.rest_levels(lv);
        }
        std::vector<Vec3> pos(sim.particles().size());
        for (size_t k = 0; k < pos.size(); ++k)
            pos[static_cast<size_t>(sim.particles().id[k])] = sim.particles().pos[k];
        return pos;
    };
    const auto with = run(true), without = run(false);
    ASSERT_EQ(with.size(), without.size());
    for (size_t k = 0; k < with.size(); ++k) {
        EXPECT_EQ(with[k].x, without[k].x);
        EXPECT_EQ(with[k].y, without[k].y);
        EXPECT_EQ(with[k].z, without[k].z);
    }
}
