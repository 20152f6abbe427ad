// The force loop's bookkeeping of list pairs (force_loop.cpp): which pairs of the Verlet list are
// evaluated as contacts and what happens to the tangential spring each pair carries. Checked
// against an independent distance test on a jittered lattice where about half of the list pairs
// touch, with the minimum image across the periodic bounds: every touching pair is one contact,
// no apart pair is; an apart pair's spring is zero afterwards, a touching pair's is the old one
// carried on (nonzero); a particle without a touching pair gets no force.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "bb/engine/energy_ledger.hpp"
#include "bb/engine/force_loop.hpp"
#include "bb/engine/neighbor_list.hpp"
#include "engine_test_util.hpp"

using namespace bbtest;
using bb::engine::CellGrid;
using bb::engine::EnergyLedger;
using bb::engine::ForceInputs;
using bb::engine::ForceLoop;
using bb::engine::NeighborList;
using bb::engine::Particles;
using bb::engine::PeriodicY;
using bb::engine::Wall;
using bb::engine::WallLoad;

namespace {

struct Bed {
    Particles p;
    NeighborList list;
    PeriodicY per;
    MaterialTable mats;
    double skin = 0;
};

// n_x × n_y × n_z spheres of radius kR (±5 %), jittered by up to ±0.03 kR per axis, in rows
// along x of spacing a = 1.98 kR, every other row (in y) shifted by a/2 and the rows b = 1.71 kR
// apart: each sphere's neighbours in its row and the four diagonal ones in the next rows are
// about 1.98 kR away, so each touches or not by the draw. y is periodic over n_y rows (n_y
// even), so the diagonal pairs across the bound cross it in both senses. The skin (1.2 kR) puts
// the neighbours in z's diagonal (2.8 kR) in the list too: apart by far. At rest: no damping, so
// every overlap pushes (F_n > 0) and its Coulomb cap is positive, and a touching pair's spring
// cannot be reset to zero by the law.
void make_bed(Bed& bed, int nx, int ny, int nz, unsigned seed) {
    const double a = 1.98 * kR, b = std::sqrt(1.98 * 1.98 - 0.99 * 0.99) * kR;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> U(-1, 1);
    bed.per.on = true;
    bed.per.lo = 0;
    bed.per.hi = ny * b;
    bed.skin = 1.2 * kR;
    const size_t n = static_cast<size_t>(nx * ny * nz);
    Particles& p = bed.p;
    p.resize(n);
    size_t k = 0;
    for (int ix = 0; ix < nx; ++ix)
        for (int iy = 0; iy < ny; ++iy)
            for (int iz = 0; iz < nz; ++iz, ++k) {
                const double r = kR * (1 + 0.05 * U(rng));
                p.pos[k] = bed.per.wrap(Vec3{(ix + 0.5 + 0.5 * (iy % 2)) * a + 0.03 * kR * U(rng),
                                             (iy + 0.5) * b + 0.03 * kR * U(rng),
                                             (iz + 0.5) * a + 0.03 * kR * U(rng)});
                p.radius[k] = r;
                p.inv_radius[k] = 1 / r;
                p.mass[k] = sphere_mass(r);
                p.inv_mass[k] = 1 / p.mass[k];
                p.inv_inertia[k] = 1 / (0.4 * p.mass[k] * r * r);
                p.id[k] = static_cast<int64_t>(k);
            }
    bed.mats = glass(PairInput{0.5, 0.5, 0.0});
    // The engine's own order: slots sorted by cell, then the list built over them.
    CellGrid grid;
    const std::vector<int32_t> perm = sorted_grid(grid, p.pos, 1.05 * kR, bed.skin, bed.per);
    p.permute(perm);
    bed.list.build(grid, p.pos.data(), p.radius.data(), n, bed.skin, perm, 1);
}

// The minimum-image separation of slots i and j, written here from the geometry.
double gap(const Bed& bed, size_t i, size_t j) {
    Vec3 d = bed.p.pos[i] - bed.p.pos[j];
    const double L = bed.per.length();
    d.y -= L * std::round(d.y / L);
    return norm(d) - (bed.p.radius[i] + bed.p.radius[j]);
}

}  // namespace

// Each way of the loop (two passes, one pass: ForceLoop::two_pass_below) on 1 and 2 threads.
TEST(ForceLoop, EveryTouchingListPairIsOneContactAndApartPairsLoseTheirSprings) {
    for (double two_pass_below : {2.0, 0.0})
        for (int threads : {1, 2}) {
            SCOPED_TRACE(two_pass_below > 1 ? "two passes" : "one pass");
            Bed bed;
            make_bed(bed, 9, 8, 9, 5);
            const size_t n = bed.p.size();
            // Every pair starts with a spring, as if each had touched at the last evaluation.
            std::vector<Vec3>& xi = bed.list.springs();
            for (Vec3& s : xi) s = Vec3{1e-7, -2e-7, 3e-7};
            const std::vector<int64_t>& rs = bed.list.row_start();
            const std::vector<int32_t>& nb = bed.list.neighbors();
            long long touching = 0, apart = 0;
            std::vector<char> any(n, 0);
            for (size_t i = 0; i < n; ++i)
                for (int64_t k = rs[i]; k < rs[i + 1]; ++k) {
                    const size_t j = static_cast<size_t>(nb[static_cast<size_t>(k)]);
                    if (gap(bed, i, j) < 0) {
                        ++touching;
                        any[i] = any[j] = 1;
                    } else {
                        ++apart;
                    }
                }
            // The bed is what it is meant to be: both kinds plentiful.
            ASSERT_GT(touching, static_cast<long long>(n));
            ASSERT_GT(apart, touching);

            const std::vector<Wall> walls;
            ForceInputs in{bed.p, bed.list, walls, bed.mats, 1e-6, bed.per, false, false, threads};
            ForceLoop loop;
            loop.two_pass_below = two_pass_below;
            loop.set_chunks(n);
            std::vector<WallLoad> loads;
            EnergyLedger ledger;
            const auto summary = loop.run(in, loads, ledger);
            EXPECT_EQ(summary.contacts, touching) << threads << " thread(s)";

            long long zeroed_apart = 0, kept_touching = 0;
            for (size_t i = 0; i < n; ++i)
                for (int64_t k = rs[i]; k < rs[i + 1]; ++k) {
                    const size_t j = static_cast<size_t>(nb[static_cast<size_t>(k)]);
                    const Vec3& s = xi[static_cast<size_t>(k)];
                    const bool zero = s.x == 0 && s.y == 0 && s.z == 0;
                    if (gap(bed, i, j) < 0) {
                        kept_touching += !zero;
                    } else {
                        zeroed_apart += zero;
                    }
                }
            EXPECT_EQ(zeroed_apart, apart) << threads << " thread(s)";
            EXPECT_EQ(kept_touching, touching) << threads << " thread(s)";
            // Forces: on exactly the particles with a touching pair.
            long long forced_wrongly = 0, missing = 0;
            for (size_t i = 0; i < n; ++i) {
                const Vec3& f = bed.p.force[i];
                const bool has = f.x != 0 || f.y != 0 || f.z != 0;
                forced_wrongly += has && !any[i];
                missing += !has && any[i];
            }
            EXPECT_EQ(forced_wrongly, 0) << threads << " thread(s)";
            EXPECT_EQ(missing, 0) << threads << " thread(s)";
        }
}

// The two ways give the same forces, torques and springs bit for bit, with rolling friction and
// the ledger on (the other template branches), and the same ledger.
TEST(ForceLoop, OnePassAndTwoPassesAreBitwiseTheSame) {
    struct Out {
        std::vector<Vec3> f, t, xi;
        long long contacts = 0;
        double elastic = 0, normal = 0, tangential = 0, rolling = 0;
    };
    auto run = [](double two_pass_below) {
        Bed bed;
        make_bed(bed, 9, 8, 9, 7);
        bed.mats = glass(PairInput{0.5, 0.5, 0.05});
        std::mt19937_64 rng(3);
        std::uniform_real_distribution<double> U(-1, 1);
        for (size_t i = 0; i < bed.p.size(); ++i) {
            bed.p.vel[i] = bed.p.vel_pred[i] = Vec3{0.1 * U(rng), 0.1 * U(rng), 0.1 * U(rng)};
            bed.p.omega[i] = bed.p.omega_pred[i] = Vec3{10 * U(rng), 10 * U(rng), 10 * U(rng)};
            bed.p.omega_hat[i] = bed.p.omega[i] * (1 / norm(bed.p.omega[i]));
        }
        for (Vec3& s : bed.list.springs()) s = Vec3{1e-7 * U(rng), 1e-7 * U(rng), 1e-7 * U(rng)};
        const std::vector<Wall> walls;
        ForceInputs in{bed.p, bed.list, walls, bed.mats, 1e-6, bed.per, true, true, 1};
        ForceLoop loop;
        loop.two_pass_below = two_pass_below;
        loop.set_chunks(bed.p.size());
        std::vector<WallLoad> loads;
        EnergyLedger ledger;
        Out o;
        o.contacts = loop.run(in, loads, ledger).contacts;
        o.f = bed.p.force;
        o.t = bed.p.torque;
        o.xi = bed.list.springs();
        o.elastic = ledger.elastic;
        o.normal = ledger.normal[0];
        o.tangential = ledger.tangential[0];
        o.rolling = ledger.rolling[0];
        return o;
    };
    const Out two = run(2.0), one = run(0.0);
    auto same = [](const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
        long differ = 0;
        for (size_t k = 0; k < a.size(); ++k)
            differ += std::memcmp(&a[k], &b[k], sizeof(Vec3)) != 0;
        return differ;
    };
    ASSERT_GT(two.contacts, 1000);
    EXPECT_EQ(two.contacts, one.contacts);
    EXPECT_EQ(same(two.f, one.f), 0);
    EXPECT_EQ(same(two.t, one.t), 0);
    EXPECT_EQ(same(two.xi, one.xi), 0);
    EXPECT_EQ(std::memcmp(&two.elastic, &one.elastic, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&two.normal, &one.normal, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&two.tangential, &one.tangential, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&two.rolling, &one.rolling, sizeof(double)), 0);
    EXPECT_NE(two.rolling, 0.0);
}
