// Boundaries and run control: periodic contacts with their history, the Δt check, the outlet,
// and thread-count independence.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <string>

#include "engine_test_util.hpp"
#include "io/error.hpp"

using namespace bbtest;

// Test 7. A loaded contact across y = y_hi/y_lo gives the same force as the same pair in the
// middle of the box, and its tangential spring survives a rebuild (which also wraps the particle
// that has crossed y_hi).
TEST(Periodic, ContactAcrossBoundaryKeepsForceAndSpring) {
    const double ylo = -0.05, yhi = 0.05, Ly = yhi - ylo;
    const double dt = 2e-7;
    auto make = [&](bool across) {
        SimulationConfig cfg;
        cfg.dt = dt;
        cfg.gravity = Vec3{0, 0, 0};
        cfg.periodic_y = true;
        cfg.y_lo = ylo;
        cfg.y_hi = yhi;
        cfg.threads = 1;
        cfg.skin = 1e-3;
        auto sim = std::make_unique<Simulation>(glass(PairInput{0.5, 0.5, 0.0}), cfg);
        const double gap = 2 * kR - 1e-6;  // centre distance: 1 µm overlap
        const double ya = across ? yhi - 0.3 * kR : -0.3 * kR;
        const double yb = across ? ya + gap - Ly : ya + gap;
        // a slides along x over b and presses towards it (+y): spring loads, contact persists.
        sim->add_particle(Vec3{0, ya, 0}, kR, 0, 0, Vec3{0.02, 0.05, 0}, Vec3{0, 0, 3});
        sim->add_particle(Vec3{0, yb, 0}, kR, 0, 0, Vec3{0, 0, 0});
        return sim;
    };
    auto A = make(true), B = make(false);
    A->step(400);
    B->step(400);
    const auto& pa = A->particles();
    const auto& pb = B->particles();
    const size_t ka = slot_of(*A, 0), kb = slot_of(*B, 0);
    const Vec3 fa = pa.force[ka], fb = pb.force[kb];
    const Vec3 ta = pa.torque[ka], tb = pb.torque[kb];
    ASSERT_GT(norm(fa), 0.1);
    ASSERT_GT(norm(ta), 1e-6);  // torque ⇔ a loaded tangential spring
    // Round-off: the across pair's separation is computed through a ±L shift, losing
    // ε·L of 1 µm overlap → relative ε L/δ ≈ 2e-11 per evaluation; the spring integrates this over
    // 400 steps linearly: 400 ε L/δ.
    const double eps = std::numeric_limits<double>::epsilon();
    const double rel = 400 * eps * Ly / 1e-6;
    EXPECT_LE(norm(fa - fb), rel * norm(fb));
    EXPECT_LE(norm(ta - tb), rel * norm(tb));
    std::printf("[periodic] |ΔF|/F = %.1e, |Δτ|/τ = %.1e before rebuild\n",
                norm(fa - fb) / norm(fb), norm(ta - tb) / norm(tb));
    // Rebuild A (not B), continue both.
    A->invalidate();
    const long long rb = A->stats().rebuilds;
    A->step(200);
    B->step(200);
    EXPECT_GT(A->stats().rebuilds, rb);
    const size_t ka2 = slot_of(*A, 0), kb2 = slot_of(*B, 0);
    EXPECT_GE(A->particles().pos[ka2].y, ylo);  // the crossing particle was wrapped
    const Vec3 fa2 = A->particles().force[ka2], fb2 = B->particles().force[kb2];
    const Vec3 ta2 = A->particles().torque[ka2], tb2 = B->particles().torque[kb2];
    // A lost spring would drop the tangential force to the 200-step increment (~1/3 of it).
    EXPECT_LE(norm(ta2 - tb2), 2 * rel * norm(tb2));
    EXPECT_LE(norm(fa2 - fb2), 2 * rel * norm(fb2));
    std::printf("[periodic] after rebuild |ΔF|/F = %.1e, |Δτ|/τ = %.1e\n",
                norm(fa2 - fb2) / norm(fb2), norm(ta2 - tb2) / norm(tb2));
}

// Test 8. Δt check.
TEST(TimeStep, RayleighCheckThrowsAndForceDtOverrides) {
    const double tr = bb::engine::rayleigh_time(kR, Material{"glass", kRho, kE, kNu});
    for (int force = 0; force < 2; ++force) {
        SimulationConfig cfg;
        cfg.max_dt_over_rayleigh = 0.2;
        cfg.dt = 0.25 * tr;
        cfg.force_dt = force;
        Simulation sim(glass(PairInput{}), cfg);
        sim.add_particle(Vec3{0, 0, 1}, kR, 0);
        EXPECT_NEAR(sim.dt_over_rayleigh(), 0.25, 1e-12);
        if (force) {
            EXPECT_NO_THROW(sim.step(3));
        } else {
            try {
                sim.step(1);
                ADD_FAILURE() << "no UserError for dt = 0.25 T_R > 0.2 T_R";
            } catch (const bb::UserError& e) {
                EXPECT_NE(std::string(e.what()).find("Rayleigh"), std::string::npos) << e.what();
            }
        }
    }
    SimulationConfig ok;
    ok.max_dt_over_rayleigh = 0.2;
    ok.dt = 0.19 * tr;
    Simulation sim(glass(PairInput{}), ok);
    sim.add_particle(Vec3{0, 0, 1}, kR, 0);
    EXPECT_NO_THROW(sim.step(2));
}

// Test 9. Outlet.
TEST(Outlet, RemovesAndBooksEnergy) {
    SimulationConfig cfg;
    cfg.dt = 1e-5;
    cfg.gravity = Vec3{3, 0, -9};
    cfg.outlet = true;
    cfg.outlet_x = 0.01;
    cfg.datum = Vec3{0, 0, -0.2};
    cfg.threads = 1;
    Simulation sim(glass(PairInput{}), cfg);
    const int64_t id = sim.add_particle(Vec3{0, 0, 0}, kR, 0, 2, Vec3{1.0, 0, 0.5}, Vec3{0, 5, 0});
    // A second, static particle far away so the scene is not empty after removal.
    sim.add_particle(Vec3{-1, 0, 0}, kR, 0, 0);
    sim.set_gravity(Vec3{3, 0, -9});
    const double e0 = sim.kinetic_energy() + sim.potential_energy();
    long s = 0;
    for (; s < 10000 && sim.particles().size() == 2; ++s) sim.step(1);
    ASSERT_EQ(sim.particles().size(), 1u);
    const auto removed = sim.take_removed();
    ASSERT_EQ(removed.size(), 1u);
    const auto& r = removed[0];
    EXPECT_EQ(r.id, id);
    EXPECT_EQ(r.species, 2);
    const double m = sphere_mass(kR);
    EXPECT_NEAR(r.mass, m, 1e-15 * m);
    // It crossed during the last step: x > outlet_x, x − v·Δt − g Δt²/2 ≤ outlet_x.
    EXPECT_GT(r.pos.x, 0.01);
    EXPECT_LE(r.pos.x - r.vel.x * cfg.dt, 0.01 + 3 * cfg.dt * cfg.dt);
    const double I = 0.4 * m * kR * kR;
    EXPECT_NEAR(r.kinetic, 0.5 * m * dot(r.vel, r.vel) + 0.5 * I * 25, 1e-14 * r.kinetic);
    EXPECT_NEAR(r.potential, -m * dot(Vec3{3, 0, -9}, r.pos - cfg.datum),
                1e-12 * std::abs(r.potential));
    EXPECT_EQ(sim.ledger().removed_count, 1);
    EXPECT_DOUBLE_EQ(sim.ledger().removed(), r.kinetic + r.potential);
    EXPECT_DOUBLE_EQ(sim.ledger().removed_mass, r.mass);
    // Verlet is exact for constant gravity: the removed energy is the initial energy of that
    // particle to round-off (the other particle keeps its own KE + PE).
    // Engine bug found by this test, now fixed (rebuild() completes the velocity to the full step):
    // it failed by 4.25e-9 J (4.2e-7 relative) = m (g·v) Δt/2 exactly: rebuild() (which books E_r
    // in simulation.cpp, step 1 "Outlet deletions") runs between drift() and half_kick(), so p_.vel
    // is the half-step velocity v_{n+1/2} while p_.pos is x_{n+1}. The kinetic energy (and
    // RemovedParticle::vel) should use v_{n+1} = v_{n+1/2} + (F/m + g) Δt/2. Per removed particle
    // the error is m (g·v) Δt/2: small at Δt = 1e-6, but systematic.
    const double e_rest = sim.kinetic_energy() + sim.potential_energy();
    EXPECT_NEAR(r.kinetic + r.potential + e_rest, e0, 1e-10 * std::abs(e0));
    EXPECT_TRUE(sim.take_removed().empty());
}

// Test 11. 1 and 2 threads, bitwise.
TEST(Threads, OneAndTwoThreadsBitwiseIdentical) {
    auto run = [](int threads) {
        // Every step on `threads` (not the thread guard's choice).
        SimulationConfig cfg = threaded_chute_config(threads, false);
        cfg.skin = 1e-3;
        MaterialTable mt;
        const int m = mt.add(Material{"glass", kRho, kE, kNu});
        const int w = mt.add(Material{"wall", 2800, 7e8, 0.2});
        mt.set_pair(m, m, PairInput{0.5, 0.7, 0.06});
        mt.set_pair(m, w, PairInput{0.5, 0.36, 0.01});
        mt.set_pair(w, w, PairInput{0.5, 0.36, 0.01});
        Simulation sim(mt, cfg);
        sim.add_plane(Vec3{0, 0, 0}, Vec3{0, 0, 1}, w, "flume");
        sim.add_plane(Vec3{0, 0, 0}, Vec3{1, 0, 0}, w, "gate");
        sim.add_box(Vec3{0.08, -0.01, 0}, Vec3{0.09, 0.01, 0.05}, w, "baffle");
        std::mt19937_64 rng(11);
        std::uniform_real_distribution<double> U(-1, 1);
        for (int i = 0; i < 6; ++i)
            for (int j = 0; j < 5; ++j)
                for (int k = 0; k < 10; ++k)
                    sim.add_particle(Vec3{0.006 + 0.0115 * i, -0.0288 + 0.0115 * j + 0.001 * U(rng),
                                          0.006 + 0.0115 * k},
                                     kR * (1 + 0.1 * U(rng)), m, 0, Vec3{U(rng), U(rng), U(rng)});
        sim.step(3000);
        std::vector<Vec3> pos(sim.particles().size());
        for (size_t k = 0; k < pos.size(); ++k)
            pos[static_cast<size_t>(sim.particles().id[k])] = sim.particles().pos[k];
        return std::make_pair(pos, sim.ledger().dissipated_total());
    };
    const auto a = run(1), b = run(2);
    ASSERT_EQ(a.first.size(), 300u);
    ASSERT_EQ(a.first.size(), b.first.size());
    long differ = 0;
    for (size_t k = 0; k < a.first.size(); ++k)
        if (a.first[k].x != b.first[k].x || a.first[k].y != b.first[k].y ||
            a.first[k].z != b.first[k].z)
            ++differ;
    std::printf(
        "[threads] %ld of %zu positions differ between 1 and 2 threads; E_d %.17g vs %.17g\n",
        differ, a.first.size(), a.second, b.second);
    EXPECT_EQ(differ, 0);
    EXPECT_EQ(a.second, b.second);
}
