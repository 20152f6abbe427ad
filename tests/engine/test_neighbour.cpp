// The neighbour list's skin check follows relative motion (engine/README.md, "Neighbour
// search"): a flow moving as a whole keeps its list, and the wall slots, which follow absolute
// motion, are refreshed on their own. Both must still see every contact: a head-on impact in a
// frame moving at 20 m/s gives the impact at rest, and a sphere swept along a wall by a fast
// block still meets it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "bb/engine/neighbor_list.hpp"
#include "engine_test_util.hpp"

using namespace bbtest;

// Two spheres head-on at relative speed v, both drifting at U along x (and across the periodic
// y): the impact in their common frame is the impact at rest (Galilean invariance). The drift
// carries them 100 skins; an absolute skin check would rebuild the list every half skin (≥ 200
// times), the relative one only when the spheres have approached by half a skin.
TEST(NeighbourList, ImpactInAMovingFrameIsTheImpactAtRest) {
    const double v = 1.0, e = 0.5;
    const Hertz H = hertz(estar_same(), kR / 2, sphere_mass(kR) / 2, v);
    auto run = [&](const Vec3& U, long long& rebuilds, double& t_travel) {
        SimulationConfig cfg;
        cfg.dt = H.tc / 200.3;
        cfg.gravity = Vec3{};
        cfg.threads = 1;
        cfg.skin = 2e-4;
        cfg.periodic_y = true;
        cfg.y_lo = -0.05;
        cfg.y_hi = 0.05;
        Simulation sim(glass(PairInput{e, 0.0, 0.0}), cfg);
        const double gap = 4 * cfg.skin;
        sim.add_particle(Vec3{-kR - gap / 2, 0, 0}, kR, 0, 0, U + Vec3{v / 2, 0, 0});
        sim.add_particle(Vec3{kR + gap / 2, 0, 0}, kR, 0, 0, U - Vec3{v / 2, 0, 0});
        t_travel = gap / v + 2 * H.tc;
        sim.step(static_cast<long long>(t_travel / cfg.dt));
        rebuilds = sim.stats().rebuilds;
        const auto& p = sim.particles();
        const size_t a = slot_of(sim, 0), b = slot_of(sim, 1);
        return (p.vel[b].x - p.vel[a].x) / v;  // rebound / impact speed
    };
    long long rb0, rb1;
    double t0, t1;
    const double e_rest = run(Vec3{}, rb0, t0);
    const Vec3 U{20, 7, 0};
    const double e_moving = run(U, rb1, t1);
    const double travel = norm(U) * t1;
    std::printf(
        "[moving frame] e %.12f at rest, %.12f drifting %.1f skins; list builds %lld, %lld\n",
        e_rest, e_moving, travel / 2e-4, rb0, rb1);
    ASSERT_GT(travel, 100 * 2e-4);
    // Contact found at the same step: the list was valid. Round-off: positions of magnitude
    // |U| t carry ε |U| t absolute error into overlaps of δ_max; a few hundred contact steps
    // accumulate it linearly: 400 ε |U| t / δ_max relative in the rebound.
    const double eps = std::numeric_limits<double>::epsilon();
    EXPECT_NEAR(e_moving, e_rest, 400 * eps * (travel + 0.05) / H.dmax);
    EXPECT_LE(rb1, rb0 + 2);
}

// A block of spheres launched at 3 m/s along a floor, periodic in y: the pair list is built once
// (the block moves as a whole), the wall slots are refreshed as it travels, and the block keeps
// resting on the floor (a missed wall slot would let spheres sink through it).
TEST(NeighbourList, TranslatingBlockKeepsItsListAndItsFloor) {
    SimulationConfig cfg;
    cfg.dt = 2e-6;
    cfg.gravity = Vec3{0, 0, -9.81};
    cfg.threads = 1;
    cfg.skin = 5e-4;
    cfg.periodic_y = true;
    cfg.y_lo = -0.02;
    cfg.y_hi = 0.02;
    Simulation sim(glass(PairInput{0.5, 0.0, 0.0}), cfg);  // frictionless: it slides unbraked
    sim.add_plane(Vec3{0, 0, 0}, Vec3{0, 0, 1}, 0, "floor");
    const Vec3 U{3, 1, 0};
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            sim.add_particle(Vec3{0.01 * i, -0.02 + 0.01 * j + 0.005, kR}, kR, 0, 0, U);
    sim.step(5000);  // 10 ms: 30 mm along x, 10 mm across the period
    double zmin = 1;
    for (const Vec3& x : sim.particles().pos) zmin = std::min(zmin, x.z);
    std::printf(
        "[translating block] list builds %lld, wall-slot refreshes %lld, lowest centre "
        "%.6f m\n",
        sim.stats().rebuilds, sim.stats().wall_refreshes, zmin);
    EXPECT_EQ(sim.stats().rebuilds, 1);
    // 31 mm of travel over a half skin of 0.25 mm: at least 120 refreshes.
    EXPECT_GE(sim.stats().wall_refreshes, 120);
    // Resting on the floor: the static overlap m g / S_n is far below 1 µm.
    EXPECT_GT(zmin, kR - 1e-6);
    // Wrapped into the period at every refresh (at most half a skin out).
    for (const Vec3& x : sim.particles().pos) {
        EXPECT_GE(x.y, cfg.y_lo - 0.5 * cfg.skin);
        EXPECT_LT(x.y, cfg.y_hi + 0.5 * cfg.skin);
    }
}

// Every contact is seen, every step, in a flow that shears, wraps across the period, hits a
// baffle and leaves at the outlet: the contacts the force loop counted equal a brute-force count
// over all pairs and all walls (minimum image in y).
TEST(NeighbourList, FlowSeesEveryContactEveryStep) {
    MaterialTable mt;
    const int g = mt.add(Material{"grain", kRho, kE, kNu});
    const int w = mt.add(Material{"wall", 2800, 7e8, 0.2});
    mt.set_pair(g, g, PairInput{0.5, 0.7, 0.06});
    mt.set_pair(g, w, PairInput{0.5, 0.364, 0.01});
    SimulationConfig cfg;
    cfg.dt = 1e-5;
    cfg.gravity = Vec3{5.6, 0, -8.0};
    cfg.periodic_y = true;
    cfg.y_lo = -0.03;
    cfg.y_hi = 0.03;
    cfg.outlet = true;
    cfg.outlet_x = 0.2;
    cfg.skin = 1e-3;
    cfg.threads = 1;
    Simulation sim(mt, cfg);
    sim.add_box(Vec3{-0.05, -1, -0.05}, Vec3{0.25, 1, 0}, w, "flume");
    sim.add_plane(Vec3{0, 0, 0}, Vec3{1, 0, 0}, w, "flume");
    sim.add_box(Vec3{0.12, -0.01, 0}, Vec3{0.13, 0.01, 0.3}, w, "baffle");
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j)
            for (int k = 0; k < 6; ++k)
                sim.add_particle(Vec3{0.006 + 0.0102 * i, -0.03 + 0.0101 * j, 0.0052 + 0.0102 * k},
                                 kR * (1 - 0.002 * ((i + j + k) % 3)), g, 0,
                                 Vec3{1.0 + 0.3 * k, 0.4 * (j % 2 ? 1 : -1), 0});
    const double L = cfg.y_hi - cfg.y_lo;
    long long checked = 0, worst = 0;
    for (int s = 0; s < 6000; ++s) {
        sim.step(1);
        const auto& p = sim.particles();
        long long brute = 0;
        for (size_t a = 0; a < p.size(); ++a) {
            for (size_t b = a + 1; b < p.size(); ++b) {
                Vec3 d = p.pos[a] - p.pos[b];
                d.y -= L * std::nearbyint(d.y / L);
                const double rs = p.radius[a] + p.radius[b];
                brute += dot(d, d) < rs * rs;
            }
            for (const auto& wall : sim.walls()) {
                double dist;
                Vec3 n;
                brute += wall.active && bb::engine::wall_gap(wall, p.pos[a], p.radius[a], dist, n);
            }
        }
        worst = std::max(worst, std::abs(brute - sim.stats().contacts));
        checked += brute;
    }
    std::printf(
        "[flow contacts] %lld contacts checked over 6000 steps; list builds %lld, wall "
        "refreshes %lld, %lld left at the outlet; worst miscount %lld\n",
        checked, sim.stats().rebuilds, sim.stats().wall_refreshes, sim.ledger().removed_count,
        worst);
    EXPECT_EQ(worst, 0);
    EXPECT_GT(sim.ledger().removed_count, 0);  // it reached the outlet
    EXPECT_GT(sim.stats().wall_refreshes, 0);
}

// The order of each row sets the order in which a particle's contact forces are summed, so the
// results' bits depend on it: it must be the documented one (the 27 neighbouring cells in x, y, z
// order, each in slot order, j > i), whatever shortcut the build takes. Checked against a
// cell-by-cell reference on a polydisperse cloud, open and periodic in y, with cells at the
// box's faces (where the z runs are clipped) and empty cells.
TEST(NeighbourList, RowsAreTheNeighbouringCellsInVisitingOrder) {
    for (const bool periodic : {false, true}) {
        std::mt19937_64 rng(periodic ? 7 : 3);
        std::uniform_real_distribution<double> ux(0.0, 0.4), uy(0.0, 0.1), uz(0.0, 0.06),
            ur(0.002, 0.006);
        const size_t n = 3000;
        std::vector<Vec3> pos0(n);
        std::vector<double> rad0(n);
        for (size_t i = 0; i < n; ++i) {
            pos0[i] = {ux(rng), uy(rng), uz(rng)};
            rad0[i] = ur(rng);
        }
        bb::engine::PeriodicY per;
        per.on = periodic;
        per.lo = 0;
        per.hi = 0.1;
        Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
        double rmax = 0;
        for (size_t i = 0; i < n; ++i) {
            lo = {std::min(lo.x, pos0[i].x), std::min(lo.y, pos0[i].y), std::min(lo.z, pos0[i].z)};
            hi = {std::max(hi.x, pos0[i].x), std::max(hi.y, pos0[i].y), std::max(hi.z, pos0[i].z)};
            rmax = std::max(rmax, rad0[i]);
        }
        const double skin = 0.004;
        bb::engine::CellGrid grid;
        grid.size(lo, hi, rmax, skin, n, per);
        std::vector<int32_t> keep(n);
        for (size_t i = 0; i < n; ++i) keep[i] = static_cast<int32_t>(i);
        const std::vector<int32_t> perm = grid.sort(keep, pos0.data());
        std::vector<Vec3> pos(n);
        std::vector<double> rad(n);
        for (size_t i = 0; i < n; ++i) {
            pos[i] = pos0[static_cast<size_t>(perm[i])];
            rad[i] = rad0[static_cast<size_t>(perm[i])];
        }
        const long nx = grid.cells_x(), ny = grid.cells_y(), nz = grid.cells_z();
        ASSERT_GE(nz, 3);  // the z runs are clipped at both faces and whole inside
        ASSERT_GE(ny, periodic ? 3 : 2);

        std::vector<int32_t> got;
        std::vector<size_t> row_end(n);
        grid.for_rows(0, n, pos.data(), rad.data(), skin, got,
                      [&](size_t i, size_t k) { row_end[i] = k; });

        const double L = per.length();
        size_t at = 0, pairs = 0;
        for (size_t i = 0; i < n; ++i) {
            std::vector<int32_t> want;
            const long c = grid.cell_of(pos[i]);
            const long iz0 = c % nz, iy0 = (c / nz) % ny, ix0 = c / (nz * ny);
            for (long dx = -1; dx <= 1; ++dx)
                for (long dy = -1; dy <= 1; ++dy)
                    for (long dz = -1; dz <= 1; ++dz) {
                        const long ix = ix0 + dx, iz = iz0 + dz;
                        long iy = iy0 + dy;
                        if (periodic) iy = (iy + ny) % ny;
                        if (ix < 0 || ix >= nx || iy < 0 || iy >= ny || iz < 0 || iz >= nz)
                            continue;
                        const auto [b, e] = grid.slots_of_cell((ix * ny + iy) * nz + iz);
                        for (int64_t j = std::max<int64_t>(b, static_cast<int64_t>(i) + 1); j < e;
                             ++j) {
                            Vec3 d = pos[i] - pos[static_cast<size_t>(j)];
                            if (periodic) d.y -= L * std::nearbyint(d.y * (1.0 / L));
                            const double cut = rad[i] + rad[static_cast<size_t>(j)] + skin;
                            if (dot(d, d) < cut * cut) want.push_back(static_cast<int32_t>(j));
                        }
                    }
            const std::vector<int32_t> row(got.begin() + static_cast<std::ptrdiff_t>(at),
                                           got.begin() + static_cast<std::ptrdiff_t>(row_end[i]));
            ASSERT_EQ(row, want) << "row " << i << (periodic ? " (periodic)" : " (open)");
            at = row_end[i];
            pairs += want.size();
        }
        EXPECT_EQ(got.size(), pairs);
        EXPECT_GT(pairs, n);  // a cloud dense enough for rows of several cells
    }
}
