// The AVX-512 pair filter of CellGrid::for_rows (neighbor_list.hpp) against the scalar one: the
// same operations in the same order, so the same list and the same run, bit for bit. Skipped in
// a build without the vector path (no AVX-512: the portable build).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "bb/engine/neighbor_list.hpp"
#include "engine_test_util.hpp"

using namespace bbtest;
using bb::engine::simd_pair_filter;

namespace {

// The chute of the thread test (300 spheres, 10 % polydisperse, thrown at up to 1 m/s in each
// direction, periodic in y, a baffle box in the way), `steps` steps on one thread, with the
// quick profile's skin of 0.4 d: cells 2 R_max + skin wide hold enough spheres for candidate
// runs of eight and more (with the thread test's 0.1 d, few runs are that long and the vector
// path is hardly taken).
Simulation& flowing_chute(std::unique_ptr<Simulation>& sim, long long steps) {
    SimulationConfig cfg = threaded_chute_config(1, false);
    cfg.skin = 0.4 * 2 * kR;
    MaterialTable mt;
    const int m = mt.add(Material{"glass", kRho, kE, kNu});
    const int w = mt.add(Material{"wall", 2800, 7e8, 0.2});
    mt.set_pair(m, m, PairInput{0.5, 0.7, 0.06});
    mt.set_pair(m, w, PairInput{0.5, 0.36, 0.01});
    mt.set_pair(w, w, PairInput{0.5, 0.36, 0.01});
    sim = std::make_unique<Simulation>(mt, cfg);
    sim->add_plane(Vec3{0, 0, 0}, Vec3{0, 0, 1}, w, "flume");
    sim->add_plane(Vec3{0, 0, 0}, Vec3{1, 0, 0}, w, "gate");
    sim->add_box(Vec3{0.08, -0.01, 0}, Vec3{0.09, 0.01, 0.05}, w, "baffle");
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> U(-1, 1);
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 5; ++j)
            for (int k = 0; k < 10; ++k)
                sim->add_particle(Vec3{0.006 + 0.0115 * i, -0.0288 + 0.0115 * j + 0.001 * U(rng),
                                       0.006 + 0.0115 * k},
                                  kR * (1 + 0.1 * U(rng)), m, 0, Vec3{U(rng), U(rng), U(rng)});
    sim->step(steps);
    return *sim;
}

struct Restore {
    ~Restore() { simd_pair_filter() = true; }
};

}  // namespace

// The lists of a flowing state (the chute after 1500 steps) with a skin of 5 mm (half a
// diameter: long candidate runs, many pairs near the cut), built by both filters.
TEST(SimdPairFilter, FlowingStateGivesTheScalarList) {
    if (!bb::engine::kHasSimdPairFilter) GTEST_SKIP() << "no AVX-512 pair filter in this build";
    Restore restore;
    std::unique_ptr<Simulation> owner;
    const Simulation& sim = flowing_chute(owner, 1500);
    const auto& P = sim.particles();
    const size_t n = P.size();
    bb::engine::PeriodicY per;
    per.on = true;
    per.lo = sim.config().y_lo;
    per.hi = sim.config().y_hi;
    double rmax = 0;
    for (size_t i = 0; i < n; ++i) rmax = std::max(rmax, P.radius[i]);
    const double skin = 0.005;
    bb::engine::CellGrid grid;
    const std::vector<int32_t> perm = sorted_grid(grid, P.pos, rmax, skin, per);
    std::vector<Vec3> pos(n);
    std::vector<double> rad(n);
    for (size_t i = 0; i < n; ++i) {
        pos[i] = P.pos[static_cast<size_t>(perm[i])];
        rad[i] = P.radius[static_cast<size_t>(perm[i])];
    }
    auto build = [&](bool simd, std::vector<size_t>& row_end) {
        simd_pair_filter() = simd;
        std::vector<int32_t> out;
        row_end.assign(n, 0);
        grid.for_rows(0, n, pos.data(), rad.data(), skin, out,
                      [&](size_t i, size_t k) { row_end[i] = k; });
        return out;
    };
    std::vector<size_t> ends_v, ends_s;
    const std::vector<int32_t> vec = build(true, ends_v), sca = build(false, ends_s);
    EXPECT_GT(sca.size(), 3 * n);
    EXPECT_EQ(vec, sca);
    EXPECT_EQ(ends_v, ends_s);
}

// The whole run: 2000 steps of the chute with each filter, every position and force bit for bit.
TEST(SimdPairFilter, ARunIsBitwiseTheScalarRun) {
    if (!bb::engine::kHasSimdPairFilter) GTEST_SKIP() << "no AVX-512 pair filter in this build";
    Restore restore;
    auto run = [](bool simd) {
        simd_pair_filter() = simd;
        std::unique_ptr<Simulation> owner;
        const Simulation& sim = flowing_chute(owner, 2000);
        std::vector<Vec3> out(2 * sim.particles().size());
        for (size_t k = 0; k < sim.particles().size(); ++k) {
            const auto id = static_cast<size_t>(sim.particles().id[k]);
            out[2 * id] = sim.particles().pos[k];
            out[2 * id + 1] = sim.particles().force[k];
        }
        return out;
    };
    const auto a = run(true), b = run(false);
    ASSERT_EQ(a.size(), b.size());
    long differ = 0;
    for (size_t k = 0; k < a.size(); ++k)
        differ += a[k].x != b[k].x || a[k].y != b[k].y || a[k].z != b[k].z;
    EXPECT_EQ(differ, 0) << "of " << a.size() << " positions and forces";
}
