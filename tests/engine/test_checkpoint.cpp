// Checkpoints (Simulation::save_state / restore_state): N steps, save, restore into a fresh
// Simulation, M more steps must equal N + M steps straight, bit for bit — positions, velocities,
// spins, the ledger and the run counters — including walls added after the restore (the harness
// branches a shared approach run into its free and baffle twins at the snapshot) and a wall that
// is moving at the snapshot. Bad states are clear errors that leave the Simulation untouched.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

#include "engine_test_util.hpp"
#include "io/error.hpp"

using namespace bbtest;

namespace {

MaterialTable flume_materials() {
    MaterialTable mt;
    const int g = mt.add(Material{"grain", kRho, kE, kNu});
    const int w = mt.add(Material{"wall", 2800, 7e8, 0.2});
    mt.set_pair(g, g, PairInput{0.5, 0.7, 0.06});
    mt.set_pair(g, w, PairInput{0.5, 0.364, 0.01});
    return mt;
}

SimulationConfig flume_config(int threads) {
    SimulationConfig cfg;
    cfg.dt = 1e-5;                     // 0.16 T_R
    cfg.gravity = Vec3{5.6, 0, -8.0};  // ≈ 35° slope
    cfg.periodic_y = true;
    cfg.y_lo = -0.03;
    cfg.y_hi = 0.03;
    cfg.outlet = true;
    cfg.outlet_x = 0.16;  // the front leaves after the snapshot
    cfg.ledger = true;
    cfg.datum = Vec3{0.16, 0, 0};
    cfg.skin = 1e-3;
    cfg.threads = threads;
    cfg.parallel_min_particles = 0;  // threads even for this small scene
    return cfg;
}

// A block of 300 spheres sliding at 2 m/s under a gate (its bottom 20 mm up) that lifts at 1 m/s.
Simulation approach(int threads) {
    Simulation sim(flume_materials(), flume_config(threads));
    sim.add_box(Vec3{-0.05, -1, -0.05}, Vec3{0.2, 1, 0}, 1, "flume");
    sim.add_plane(Vec3{0, 0, 0}, Vec3{1, 0, 0}, 1, "flume");
    const int gate = sim.add_box(Vec3{0.08, -1, 0.02}, Vec3{0.09, 1, 0.3}, 1, "gate");
    sim.set_wall_velocity(gate, Vec3{0, 0, 1.0});
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> U(-1, 1);
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 5; ++j)
            for (int k = 0; k < 10; ++k)
                sim.add_particle(Vec3{0.006 + 0.0105 * i, -0.0288 + 0.0115 * j + 0.001 * U(rng),
                                      0.0055 + 0.0105 * k},
                                 kR * (1 + 0.08 * U(rng)), 0, k % 2,
                                 Vec3{2 + 0.1 * U(rng), 0.1 * U(rng), 0});
    return sim;
}

// The baffles of the branch.
void add_baffles(Simulation& sim) {
    sim.add_box(Vec3{0.13, -0.02, 0}, Vec3{0.14, -0.01, 0.3}, 1, "baffle");
    sim.add_box(Vec3{0.13, 0.01, 0}, Vec3{0.14, 0.02, 0.3}, 1, "baffle");
}

// Bitwise equality of two runs' states; returns how many particle values differ.
long differences(const Simulation& a, const Simulation& b) {
    const auto& p = a.particles();
    const auto& q = b.particles();
    if (p.size() != q.size()) return -1;
    long d = 0;
    auto same = [](const Vec3& x, const Vec3& y) { return x.x == y.x && x.y == y.y && x.z == y.z; };
    for (size_t i = 0; i < p.size(); ++i) {
        d += p.id[i] != q.id[i];
        d += !same(p.pos[i], q.pos[i]) + !same(p.vel[i], q.vel[i]) + !same(p.omega[i], q.omega[i]);
        d += !same(p.force[i], q.force[i]) + !same(p.torque[i], q.torque[i]);
    }
    return d;
}

void expect_same_ledger_and_counters(const Simulation& a, const Simulation& b) {
    const auto& la = a.ledger();
    const auto& lb = b.ledger();
    ASSERT_EQ(la.class_names, lb.class_names);
    EXPECT_EQ(la.normal, lb.normal);
    EXPECT_EQ(la.tangential, lb.tangential);
    EXPECT_EQ(la.rolling, lb.rolling);
    EXPECT_EQ(la.elastic, lb.elastic);
    EXPECT_EQ(la.wall_work, lb.wall_work);
    EXPECT_EQ(la.removed_kinetic, lb.removed_kinetic);
    EXPECT_EQ(la.removed_potential, lb.removed_potential);
    EXPECT_EQ(la.removed_count, lb.removed_count);
    EXPECT_EQ(a.time(), b.time());
    EXPECT_EQ(a.stats().steps, b.stats().steps);
    EXPECT_EQ(a.stats().rebuilds, b.stats().rebuilds);
    EXPECT_EQ(a.stats().contacts, b.stats().contacts);
    for (size_t w = 0; w < a.walls().size(); ++w) {
        EXPECT_EQ(a.wall_load(static_cast<int>(w)).force.x,
                  b.wall_load(static_cast<int>(w)).force.x);
        EXPECT_EQ(a.walls()[w].lo.z, b.walls()[w].lo.z);  // the moving gate
    }
}

}  // namespace

TEST(Checkpoint, RestoredRunContinuesBitwiseWithWallsAddedAfter) {
    for (bool baffles : {false, true}) {
        Simulation straight = approach(1);
        straight.step(2000);
        const std::string state = straight.save_state();
        // The branch: a fresh Simulation of the same materials and configuration, another
        // thread count (results do not depend on it).
        Simulation branch(flume_materials(), flume_config(2));
        branch.restore_state(state);
        ASSERT_EQ(differences(straight, branch), 0);
        if (baffles) {
            add_baffles(straight);
            add_baffles(branch);
        }
        const long long removed_before = straight.ledger().removed_count;
        straight.step(3500);
        branch.step(3500);
        std::printf(
            "[checkpoint baffles=%d] %zu spheres, %lld rebuilds, %lld removed after the "
            "snapshot, E_d %.6e J\n",
            baffles, straight.particles().size(), straight.stats().rebuilds,
            straight.ledger().removed_count - removed_before, straight.ledger().dissipated_total());
        EXPECT_EQ(differences(straight, branch), 0);
        expect_same_ledger_and_counters(straight, branch);
        // The scene really moved on: contacts, rebuilds and outlet deletions after the snapshot.
        EXPECT_GT(straight.stats().contacts, 10);
        EXPECT_GT(straight.ledger().removed_count, removed_before);
        if (baffles) {
            EXPECT_GT(straight.ledger().dissipated(3), 0.0);  // the baffles were hit
        }
    }
}

// The shared approach of the harness adds the baffle rows to a run of the free flow before the
// front can reach them. A wall added out of every particle's reach (radius plus skin from where
// each was at the last wall-slot refresh) must leave the run bit for bit as if the wall had been
// there from the start, through the impact on it; a wall added within reach must be felt at once.
TEST(Checkpoint, AWallAddedOutOfReachIsAsIfThereFromTheStart) {
    Simulation early = approach(1);
    add_baffles(early);  // from t = 0
    Simulation late = approach(1);
    early.step(1000);
    late.step(1000);
    add_baffles(late);  // the front is ~2 cm from the baffles' face, reach is 6 mm
    early.step(1);
    late.step(1);
    // Nothing forced: the same refreshes and rebuilds as the run that had the walls all along.
    EXPECT_EQ(late.stats().wall_refreshes, early.stats().wall_refreshes);
    EXPECT_EQ(late.stats().rebuilds, early.stats().rebuilds);
    early.step(4499);
    late.step(4499);
    EXPECT_EQ(differences(early, late), 0);
    expect_same_ledger_and_counters(early, late);
    EXPECT_GT(early.ledger().dissipated(3), 0.0);  // the baffles were hit, after the add
}

TEST(Checkpoint, AWallAddedWithinReachIsFeltAtTheNextStep) {
    Simulation sim = approach(1);
    sim.step(200);
    // A box whose face cuts 0.3 mm into the front-most sphere (6 % of its radius).
    double front = -1;
    for (size_t i = 0; i < sim.particles().size(); ++i)
        front = std::max(front, sim.particles().pos[i].x + sim.particles().radius[i]);
    const int w = sim.add_box(Vec3{front - 3e-4, -1, 0}, Vec3{front + 0.01, 1, 0.3}, 1, "baffle");
    sim.step(1);
    EXPECT_GT(sim.wall_load(w).force.x, 0.0);  // pushed downslope by the sphere it touches
}

TEST(Checkpoint, FileRoundTripKeepsLabelAndThreadsOfTheReceiver) {
    Simulation a = approach(1);
    a.step(200);
    const std::string path =
        (std::filesystem::temp_directory_path() / ("bb_state_" + std::to_string(::getpid())))
            .string();
    a.save_state_file(path);
    SimulationConfig other = flume_config(2);
    other.label = "branch";
    other.dt = 1e-6;                                        // the state's Δt wins: it is physics
    other.adaptive_threads = !a.config().adaptive_threads;  // thread settings are the receiver's
    Simulation b(flume_materials(), other);
    b.restore_state_file(path);
    std::filesystem::remove(path);
    EXPECT_EQ(b.config().label, "branch");
    EXPECT_EQ(b.config().threads, 2);
    EXPECT_EQ(b.config().adaptive_threads, other.adaptive_threads);
    EXPECT_EQ(b.dt(), a.dt());
    a.step(300);
    b.step(300);
    EXPECT_EQ(differences(a, b), 0);
    expect_same_ledger_and_counters(a, b);
}

TEST(Checkpoint, BadStateIsAUserErrorAndLeavesTheSimulationAsItWas) {
    Simulation a = approach(1);
    const std::string state = a.save_state();
    Simulation b = approach(1);
    b.step(10);
    const double t = b.time();
    const std::string bad[] = {std::string(), std::string("not a state at all"),
                               state.substr(0, state.size() / 2), state.substr(0, state.size() - 1),
                               state + "x"};
    for (const std::string& s : bad) {
        try {
            b.restore_state(s);
            ADD_FAILURE() << "no UserError for a bad state of " << s.size() << " bytes";
        } catch (const bb::UserError& e) {
            EXPECT_NE(std::string(e.what()).find("simulation state"), std::string::npos)
                << e.what();
        }
        EXPECT_EQ(b.time(), t);
    }
    EXPECT_NO_THROW(b.step(10));
    EXPECT_THROW(b.restore_state_file("/nonexistent/bb_state"), bb::UserError);
}
