#include "bb/engine/force_loop.hpp"

#include <omp.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

namespace bb::engine {

void ForceLoop::set_chunks(size_t n) {
    for (int c = 0; c <= kChunks; ++c)
        chunk_begin_[static_cast<size_t>(c)] = n * static_cast<size_t>(c) / kChunks;
}

namespace {

// One chunk's running sums besides the forces.
struct ChunkSums {
    StepDissipation pp_diss;  // particle–particle normal and tangential dissipation
    double pp_roll = 0, elastic = 0, wall_work = 0, max_ov = 0;
    long long contacts = 0;
    long long pair_contacts = 0;  // of them, with list partners
};

// The state of particle i that its contacts read, loaded once.
struct Self {
    size_t i;
    Vec3 x, v, w;  // position, half-step velocities
    Vec3 vp, wp;   // predicted full-step velocities (damping)
    double r, ir, im;
    int mat;
};

// The contact kernel of one evaluation: restrict-qualified views (the kernel's stores never
// alias its loads, and saying so lets the compiler keep particle i's state in registers across
// the pair loop) and the step's constants.
template <class Law, bool Periodic, bool Rolling, bool Ledger>
struct Kernel {
    Vec3* __restrict F;
    Vec3* __restrict T;
    const Vec3* __restrict X;
    const Vec3* __restrict V;
    const Vec3* __restrict W;
    const Vec3* __restrict WH;
    const Vec3* __restrict VP;
    const Vec3* __restrict WP;
    const double* __restrict R;
    const double* __restrict IR;
    const double* __restrict IM;
    const double* __restrict M;
    const double* __restrict CAP;  // each body's rolling cap of this step (rolling_cap)
    const int32_t* __restrict MAT;
    const int64_t* __restrict RS;
    const int32_t* __restrict NB;
    Vec3* __restrict XI;
    const int32_t* __restrict WID;
    Vec3* __restrict WXI;
    Vec3* __restrict WF;
    const Wall* __restrict WALLS;
    const MaterialTable& mats;
    double dt, L, halfL;

    Kernel(const ForceInputs& in, const double* roll_cap)
        : F(in.p.force.data()),
          T(in.p.torque.data()),
          X(in.p.pos.data()),
          V(in.p.vel.data()),
          W(in.p.omega.data()),
          WH(in.p.omega_hat.data()),
          VP(in.p.vel_pred.data()),
          WP(in.p.omega_pred.data()),
          R(in.p.radius.data()),
          IR(in.p.inv_radius.data()),
          IM(in.p.inv_mass.data()),
          M(in.p.mass.data()),
          CAP(roll_cap),
          MAT(in.p.material.data()),
          RS(in.list.row_start().data()),
          NB(in.list.neighbors().data()),
          XI(in.list.springs().data()),
          WID(in.p.wall_id.data()),
          WXI(in.p.wall_xi.data()),
          WF(in.p.wall_force.data()),
          WALLS(in.walls.data()),
          mats(in.mats),
          dt(in.dt),
          L(in.periodic.length()),
          halfL(0.5 * L) {}

    // The separation of particle i from list partner j (minimum image across the periodic
    // bounds; positions stray at most half a skin out of the cell) and its square.
    [[gnu::always_inline]] Vec3 separation(const Vec3& xi, size_t j, double& r2) const {
        Vec3 d = xi - X[j];
        if constexpr (Periodic) {
            if (d.y > halfL) {
                d.y -= L;
            } else if (d.y < -halfL) {
                d.y += L;
            }
        }
        r2 = dot(d, d);
        return d;
    }

    // Pass one over the chunk's list pairs, rows [a, b): which pairs touch. A pair whose
    // spheres are apart loses its spring; the slots of the others are written to H in order,
    // and a sentinel past the last. Without a branch on the test, which a flowing state makes
    // a coin toss: the slot is written every time and the count moves by the test, and the
    // spring is kept or zeroed through a mask.
    [[gnu::always_inline]] void touching(size_t a, size_t b, int32_t* __restrict H) const {
        const int64_t k0 = RS[a];
        size_t n = 0;
        for (size_t i = a; i < b; ++i) {
            const Vec3 xi = X[i];
            const double ri = R[i];
            for (int64_t k = RS[i]; k < RS[i + 1]; ++k) {
                const size_t j = static_cast<size_t>(NB[k]);
                double r2;
                separation(xi, j, r2);
                const double rs = ri + R[j];
                // The force loop's own test (NaN counts as touching, as it always did).
                const bool touch = !(r2 >= rs * rs);
                H[n] = static_cast<int32_t>(k - k0);
                n += touch;
                const uint64_t keep = 0 - static_cast<uint64_t>(touch);
                Vec3& xi_k = XI[k];
                xi_k.x = std::bit_cast<double>(std::bit_cast<uint64_t>(xi_k.x) & keep);
                xi_k.y = std::bit_cast<double>(std::bit_cast<uint64_t>(xi_k.y) & keep);
                xi_k.z = std::bit_cast<double>(std::bit_cast<uint64_t>(xi_k.z) & keep);
            }
        }
        H[n] = std::numeric_limits<int32_t>::max();
    }

    // One pass instead (a chunk where most list pairs touch): particle i against all its list
    // partners j > i, testing and evaluating each in turn, in the same order.
    [[gnu::always_inline]] void pairs_one_pass(const Self& s, size_t b, Vec3& fi, Vec3& ti,
                                               ChunkSums& acc, ForceLoop::ChunkScratch& S) const {
        for (int64_t k = RS[s.i]; k < RS[s.i + 1]; ++k) {
            const size_t j = static_cast<size_t>(NB[k]);
            double r2;
            const Vec3 d = separation(s.x, j, r2);
            const double rs = s.r + R[j];
            if (r2 >= rs * rs) {
                XI[k] = Vec3{};  // apart: no spring
                continue;
            }
            contact<true>(s, j, 0, d, r2, rs, XI[k], b, fi, ti, acc, S);
        }
    }

    // Pass two: particle i against its touching list partners j > i, H[h] onward (in list
    // order, so every sum is taken in the order of a single pass).
    [[gnu::always_inline]] void pairs(const Self& s, size_t b, int64_t k0, const int32_t* H,
                                      size_t& h, Vec3& fi, Vec3& ti, ChunkSums& acc,
                                      ForceLoop::ChunkScratch& S) const {
        const int64_t end = RS[s.i + 1] - k0;
        for (; H[h] < end; ++h) {
            const int64_t k = k0 + H[h];
            const size_t j = static_cast<size_t>(NB[k]);
            double r2;
            const Vec3 d = separation(s.x, j, r2);
            const double rs = s.r + R[j];
            contact<true>(s, j, 0, d, r2, rs, XI[k], b, fi, ti, acc, S);
        }
    }

    // Particle i against the walls in its slots.
    [[gnu::always_inline]] void walls(const Self& s, Vec3& fi, Vec3& ti, ChunkSums& acc,
                                      ForceLoop::ChunkScratch& S) const {
        // Most particles have no wall within reach: all slots -1, and the AND of their ids
        // is negative only then.
        static_assert(kWallSlots == 4);
        const int32_t* ids = WID + s.i * kWallSlots;
        if ((ids[0] & ids[1] & ids[2] & ids[3]) < 0) return;
        for (int sl = 0; sl < kWallSlots; ++sl) {
            const size_t slot = s.i * kWallSlots + static_cast<size_t>(sl);
            const int32_t w = WID[slot];
            if (w < 0) continue;
            double dist;
            Vec3 nn;
            if (!wall_gap(WALLS[w], s.x, s.r, dist, nn)) {
                WXI[slot] = Vec3{};
                WF[slot] = Vec3{};
                continue;
            }
            contact<false>(s, static_cast<size_t>(w), slot, nn, dist, 0, WXI[slot], 0, fi, ti, acc,
                           S);
        }
    }

    // One contact of particle i, written once for both kinds: with list partner j (Pair; `g`
    // is the separation x_i − x_j, `q` its square, `rs` = R_i + R_j) or with wall j in wall
    // slot `slot` (`g` the unit normal, `q` the centre's distance to the surface). Forces on a
    // partner in this chunk (j < b) are applied at once, the others buffered in the halo.
    template <bool Pair>
    [[gnu::always_inline]] void contact(const Self& s, size_t j, size_t slot, const Vec3& g,
                                        double q, double rs, Vec3& xi, size_t b, Vec3& fi, Vec3& ti,
                                        ChunkSums& acc, ForceLoop::ChunkScratch& S) const {
        ++acc.contacts;
        if constexpr (Pair) ++acc.pair_contacts;
        Vec3 nn, vrel, vdamp;
        double delta, rstar, mstar, lj = 0;
        const Wall* wall = nullptr;
        const PairConstants* P;
        if constexpr (Pair) {
            const double r = std::sqrt(q);
            nn = g * (1.0 / r);
            delta = rs - r;
            // R* = 1/(1/R_i + 1/R_j), m* = 1/(1/m_i + 1/m_j), with one division.
            const double sr = s.ir + IR[j], sm = s.im + IM[j];
            const double inv = 1.0 / (sr * sm);
            rstar = sm * inv;
            mstar = sr * inv;
            lj = R[j] - 0.5 * delta;
        } else {
            wall = &WALLS[j];
            nn = g;
            delta = s.r - q;
            rstar = s.r;  // a wall has infinite radius and mass
            mstar = M[s.i];
        }
        const double li = s.r - 0.5 * delta;
        if constexpr (Pair) {
            vrel = s.v - V[j] - cross(li * s.w + lj * W[j], nn);
            vdamp = s.vp - VP[j] - cross(li * s.wp + lj * WP[j], nn);
            P = &mats.pair(s.mat, MAT[j]);
        } else {
            // A moving wall's surface point moves at its velocity (rigid translation).
            vrel = s.v - wall->velocity - cross(li * s.w, nn);
            vdamp = s.vp - wall->velocity - cross(li * s.wp, nn);
            P = &mats.pair(s.mat, wall->material);
        }
        StepDissipation wd;
        double wel = 0;
        const size_t cls = Pair ? 0 : static_cast<size_t>(wall->ledger_class);
        const ContactForce cf =
            Law::template force<Ledger>(*P, nn, delta, rstar, mstar, vrel, vdamp, xi, dt,
                                        Pair ? &acc.pp_diss : &wd, Pair ? &acc.elastic : &wel);
        // Torques: the tangential force acts at the contact point, l = R − δ/2 from each centre.
        const Vec3 nxt = cross(nn, cf.tangential);
        Vec3 tqi = -li * nxt, tqj;
        if constexpr (Pair) tqj = -lj * nxt;
        if constexpr (Rolling) {
            if (P->rolling_friction > 0) {
                const Vec3 ri_t = rolling_torque(P->rolling_friction, cf.fn, li, WH[s.i], CAP[s.i]);
                if constexpr (Pair) {
                    const Vec3 rj_t = rolling_torque(P->rolling_friction, cf.fn, lj, WH[j], CAP[j]);
                    tqi += ri_t;
                    tqj += rj_t;
                    if constexpr (Ledger) acc.pp_roll -= (dot(ri_t, s.w) + dot(rj_t, W[j])) * dt;
                } else {
                    tqi += ri_t;
                    if constexpr (Ledger) S.diss_r[cls] -= dot(ri_t, s.w) * dt;
                }
            }
        }
        if constexpr (Pair) {
            acc.max_ov = std::max(acc.max_ov, delta * std::max(s.ir, IR[j]));
            fi += cf.force;
            ti += tqi;
            if (j < b) {
                F[j] -= cf.force;
                T[j] += tqj;
            } else {
                S.halo.push_back({static_cast<int32_t>(j), -cf.force, tqj});
            }
        } else {
            if constexpr (Ledger) {
                // Power of the wall's force on the particle at the wall's velocity.
                acc.wall_work += dot(cf.force, wall->velocity) * dt;
                S.diss_n[cls] += wd.normal;
                S.diss_t[cls] += wd.tangential;
                acc.elastic += wel;
            }
            acc.max_ov = std::max(acc.max_ov, delta * s.ir);
            fi += cf.force;
            ti += tqi;
            WF[slot] = -cf.force;
            WallLoad& ld = S.loads[j];
            ld.force -= cf.force;
            ld.torque += cross(s.x - li * nn - wall->ref, -cf.force);
        }
    }

    // The particles of slots [a, b), each against its list partners (the touching ones of H in
    // two passes, all of its row in one) and then its wall slots.
    template <bool TwoPass>
    [[gnu::always_inline]] void rows(size_t a, size_t b, int64_t k0, const int32_t* H,
                                     ChunkSums& acc, ForceLoop::ChunkScratch& S) const {
        size_t h = 0;
        for (size_t i = a; i < b; ++i) {
            const Self s{i, X[i], V[i], W[i], VP[i], WP[i], R[i], IR[i], IM[i], MAT[i]};
            Vec3 fi{}, ti{};
            if constexpr (TwoPass) {
                pairs(s, b, k0, H, h, fi, ti, acc, S);
            } else {
                pairs_one_pass(s, b, fi, ti, acc, S);
            }
            walls(s, fi, ti, acc, S);
            F[i] += fi;
            T[i] += ti;
        }
    }

    // Every contact of the particles in slots [a, b). Static, with the kernel by value: its
    // restrict-qualified views are then known not to alias (member access through `this`
    // would be reloaded after every store).
    static void chunk(const Kernel k, size_t a, size_t b, ForceLoop::ChunkScratch& S) {
        k.chunk_body(a, b, S);
    }
    [[gnu::always_inline]] void chunk_body(size_t a, size_t b, ForceLoop::ChunkScratch& S) const {
        for (size_t i = a; i < b; ++i) {
            F[i] = Vec3{};
            T[i] = Vec3{};
        }
        ChunkSums acc;
        const int64_t k0 = RS[a];
        const size_t slots = static_cast<size_t>(RS[b] - k0);
        if (S.two_pass) {
            if (S.hits.size() < slots + 1) S.hits.resize(slots + slots / 8 + 1);
            touching(a, b, S.hits.data());
            rows<true>(a, b, k0, S.hits.data(), acc, S);
        } else {
            rows<false>(a, b, k0, nullptr, acc, S);
        }
        S.touch_share =
            slots == 0 ? 0.0 : static_cast<double>(acc.pair_contacts) / static_cast<double>(slots);
        if constexpr (Ledger) {
            S.diss_n[0] += acc.pp_diss.normal;
            S.diss_t[0] += acc.pp_diss.tangential;
            S.diss_r[0] += acc.pp_roll;
            S.elastic = acc.elastic;
            S.wall_work = acc.wall_work;
        }
        S.max_overlap = acc.max_ov;
        S.contacts = acc.contacts;
    }
};

}  // namespace

template <class Law, bool Periodic, bool Rolling, bool Ledger>
void ForceLoop::evaluate(const ForceInputs& in, size_t ncls) {
    const int nthreads = in.threads;
    if constexpr (Rolling) {
        // Every body's rolling cap, once per step (contact.hpp, rolling_cap).
        const size_t n = in.p.size();
        roll_cap_.resize(n);
        const Vec3* WH = in.p.omega_hat.data();
        const Vec3* W = in.p.omega.data();
        const double* II = in.p.inv_inertia.data();
        double* cap = roll_cap_.data();
        const double dt = in.dt;
#pragma omp parallel for schedule(static) num_threads(nthreads) if (nthreads > 1)
        for (size_t i = 0; i < n; ++i) cap[i] = rolling_cap(dot(WH[i], W[i]), II[i], dt);
    }
    const Kernel<Law, Periodic, Rolling, Ledger> k(in, roll_cap_.data());
#pragma omp parallel for schedule(static) num_threads(nthreads) if (nthreads > 1)
    for (int c = 0; c < kChunks; ++c) {
        ChunkScratch& S = scratch_[static_cast<size_t>(c)];
        S.halo.clear();
        S.two_pass = S.touch_share < two_pass_below;
        S.loads.assign(in.walls.size(), WallLoad{});
        if constexpr (Ledger) {
            S.diss_n.assign(ncls, 0.0);
            S.diss_t.assign(ncls, 0.0);
            S.diss_r.assign(ncls, 0.0);
            S.elastic = 0;
        }
        Kernel<Law, Periodic, Rolling, Ledger>::chunk(k, chunk_begin_[static_cast<size_t>(c)],
                                                      chunk_begin_[static_cast<size_t>(c) + 1], S);
    }
}

// Cross-chunk contributions and reductions, always in chunk order (thread-count independent).
template <bool Ledger>
ForceSummary ForceLoop::reduce(const ForceInputs& in, std::vector<WallLoad>& loads,
                               EnergyLedger& ledger) {
    Vec3* F = in.p.force.data();
    Vec3* T = in.p.torque.data();
    const size_t nwalls = in.walls.size(), ncls = ledger.classes();
    size_t halo = 0;
    ForceSummary out;
    for (auto& L2 : loads) L2 = WallLoad{};
    double elastic = 0;
    for (int c = 0; c < kChunks; ++c) {
        const ChunkScratch& S = scratch_[static_cast<size_t>(c)];
        for (const Halo& hh : S.halo) {
            F[hh.j] += hh.f;
            T[hh.j] += hh.t;
        }
        halo += S.halo.size();
        out.contacts += S.contacts;
        for (size_t w = 0; w < nwalls; ++w) {
            loads[w].force += S.loads[w].force;
            loads[w].torque += S.loads[w].torque;
        }
        if constexpr (Ledger) {
            for (size_t k = 0; k < ncls; ++k) {
                ledger.normal[k] += S.diss_n[k];
                ledger.tangential[k] += S.diss_t[k];
                ledger.rolling[k] += S.diss_r[k];
            }
            elastic += S.elastic;
            ledger.wall_work += S.wall_work;
        }
        out.max_overlap = std::max(out.max_overlap, S.max_overlap);
    }
    if constexpr (Ledger) ledger.elastic = elastic;
    const size_t pairs = in.list.pairs();
    out.halo_fraction = pairs == 0 ? 0.0 : static_cast<double>(halo) / static_cast<double>(pairs);
    return out;
}

// The instantiation for the scene's terms.
template <class Law, bool Ledger>
void ForceLoop::dispatch(const ForceInputs& in, size_t ncls) {
    if (in.periodic.on) {
        in.rolling ? evaluate<Law, true, true, Ledger>(in, ncls)
                   : evaluate<Law, true, false, Ledger>(in, ncls);
    } else {
        in.rolling ? evaluate<Law, false, true, Ledger>(in, ncls)
                   : evaluate<Law, false, false, Ledger>(in, ncls);
    }
}

template <class Law>
ForceSummary ForceLoop::run(const ForceInputs& in, std::vector<WallLoad>& loads,
                            EnergyLedger& ledger) {
    if (in.ledger) {
        dispatch<Law, true>(in, ledger.classes());
        return reduce<true>(in, loads, ledger);
    }
    dispatch<Law, false>(in, 0);
    return reduce<false>(in, loads, ledger);
}

template ForceSummary ForceLoop::run<HertzMindlin>(const ForceInputs&, std::vector<WallLoad>&,
                                                   EnergyLedger&);

}  // namespace bb::engine
