#pragma once
// Shared helpers of the engine physics tests: a test material, single-impact drivers and an
// independent high-accuracy (RK4, tiny steps) integration of the 1-D Hertz + EDEM-damping ODE
//     m* δ'' = −(4/3) E* sqrt(R*) δ^{3/2} − γ(δ) δ',   γ(δ) = −2 sqrt(5/6) β sqrt(2 E* sqrt(R* δ)
//     m*)
// written here from the contact law of engine/README.md (paper Appendix Eq. 22), not from the
// engine.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "bb/engine/materials.hpp"
#include "bb/engine/neighbor_list.hpp"
#include "bb/engine/simulation.hpp"

namespace bbtest {

using bb::engine::Material;
using bb::engine::MaterialTable;
using bb::engine::PairInput;
using bb::engine::Simulation;
using bb::engine::SimulationConfig;
using bb::engine::Vec3;

// A glass-like sphere material, 100x softer than glass so that contacts last a few hundred
// steps at moderate Δt.
inline constexpr double kRho = 2650, kE = 5e8, kNu = 0.25, kR = 0.005;

// One material (the test glass) with its self-pair.
inline MaterialTable glass(const PairInput& pin) {
    MaterialTable mt;
    const int m = mt.add(Material{"glass", kRho, kE, kNu});
    mt.set_pair(m, m, pin);
    return mt;
}

// The small periodic chute of the thread tests: gravity tilted downslope, y periodic over
// 6 cm, the ledger on, and `threads` forced even for a scene this small; `adaptive` lets the
// thread guard choose instead of running every step on all of them.
inline SimulationConfig threaded_chute_config(int threads, bool adaptive) {
    SimulationConfig cfg;
    cfg.dt = 4e-6;
    cfg.gravity = Vec3{4, 0, -9};
    cfg.periodic_y = true;
    cfg.y_lo = -0.03;
    cfg.y_hi = 0.03;
    cfg.threads = threads;
    cfg.parallel_min_particles = 0;
    cfg.adaptive_threads = adaptive;
    cfg.ledger = true;
    return cfg;
}

// The cell grid over positions `pos` (largest radius rmax, the given skin and periodic bounds),
// sized and sorted as a neighbour build does: returns the permutation, new slot -> old slot.
inline std::vector<int32_t> sorted_grid(bb::engine::CellGrid& grid, const std::vector<Vec3>& pos,
                                        double rmax, double skin,
                                        const bb::engine::PeriodicY& per) {
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (const Vec3& x : pos) {
        lo = {std::min(lo.x, x.x), std::min(lo.y, x.y), std::min(lo.z, x.z)};
        hi = {std::max(hi.x, x.x), std::max(hi.y, x.y), std::max(hi.z, x.z)};
    }
    const size_t n = pos.size();
    grid.size(lo, hi, rmax, skin, n, per);
    std::vector<int32_t> keep(n);
    for (size_t i = 0; i < n; ++i) keep[i] = static_cast<int32_t>(i);
    return grid.sort(keep, pos.data());
}

inline double sphere_mass(double r, double rho = kRho) {
    return rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
}
// E* of two kE/kNu bodies.
inline double estar_same() { return 1.0 / (2 * (1 - kNu * kNu) / kE); }

inline double beta_of(double e) {
    if (e >= 1) return 0;
    const double l = std::log(e);
    return l / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
}

// Hertz (undamped) closed forms for relative impact speed v.
struct Hertz {
    double dmax, fmax, tc, omega_max;
};
inline Hertz hertz(double estar, double rstar, double mstar, double v) {
    Hertz h;
    h.dmax = std::pow(15.0 * mstar * v * v / (16.0 * estar * std::sqrt(rstar)), 0.4);
    h.fmax = 4.0 / 3.0 * estar * std::sqrt(rstar) * std::pow(h.dmax, 1.5);
    // t_c = 2 δmax/v ∫_0^1 (1 − x^{5/2})^{-1/2} dx = 2·(2/5) B(2/5, 1/2) δmax/v = 2.9432 δmax/v,
    // which is the same as 2.868 (m*²/(R* E*² v))^{1/5}. (The factor 3.2145 quoted in the task
    // brief disagrees with 2.868 by 9 %: the ODE below and the engine both give 2.9432.)
    const double quad = 0.4 * std::tgamma(0.4) * std::sqrt(std::numbers::pi) / std::tgamma(0.9);
    h.tc = 2.0 * quad * h.dmax / v;
    // Largest local contact frequency sqrt(S_n(δmax)/m*) = sqrt(15/8) v/δmax.
    h.omega_max = std::sqrt(2.0 * estar * std::sqrt(rstar * h.dmax) / mstar);
    return h;
}

struct OdeResult {
    double e = 0;     // rebound / impact speed
    double tc = 0;    // contact duration (δ > 0)
    double fmax = 0;  // peak normal force
    double jpos = 0;  // impulse of the compressive (F > 0) part
    double jneg = 0;  // |impulse| of the tensile (F < 0) part at the end of unloading
    double dmax = 0;
};

// RK4 with n_per_tc steps per Hertz contact time. δ is clamped at 0 inside the right-hand side.
inline OdeResult normal_ode(double estar, double rstar, double mstar, double e_in, double v0,
                            int n_per_tc = 200000) {
    const double damp = -2.0 * std::sqrt(5.0 / 6.0) * beta_of(e_in);
    const double k = 4.0 / 3.0 * estar * std::sqrt(rstar);
    auto force = [&](double d, double u) {  // repulsive normal force, u = δ'
        d = std::max(d, 0.0);
        return k * d * std::sqrt(d) +
               damp * std::sqrt(2.0 * estar * std::sqrt(rstar * d) * mstar) * u;
    };
    const double h = hertz(estar, rstar, mstar, v0).tc / n_per_tc;
    double d = 0, u = v0, t = 0;
    OdeResult r;
    for (long it = 0; it < 100L * n_per_tc; ++it) {
        const double f0 = force(d, u);
        r.fmax = std::max(r.fmax, f0);
        const double k1d = u, k1u = -f0 / mstar;
        const double k2d = u + 0.5 * h * k1u, k2u = -force(d + 0.5 * h * k1d, k2d) / mstar;
        const double k3d = u + 0.5 * h * k2u, k3u = -force(d + 0.5 * h * k2d, k3d) / mstar;
        const double k4d = u + h * k3u, k4u = -force(d + h * k3d, k4d) / mstar;
        const double dn = d + h / 6 * (k1d + 2 * k2d + 2 * k3d + k4d);
        const double un = u + h / 6 * (k1u + 2 * k2u + 2 * k3u + k4u);
        // Impulse by the trapezoid rule on the two signs (the sign change is resolved to h).
        const double f1 = force(dn, un);
        const double jm = 0.5 * h * (f0 + f1);
        if (jm >= 0)
            r.jpos += jm;
        else
            r.jneg -= jm;
        r.dmax = std::max(r.dmax, dn);
        if (dn <= 0 && it > 0) {
            const double s = d / (d - dn);  // linear interpolation of the exit
            r.tc = t + s * h;
            r.e = -(u + s * (un - u)) / v0;
            return r;
        }
        d = dn;
        u = un;
        t += h;
    }
    return r;
}

inline size_t slot_of(const Simulation& sim, int64_t id) {
    const auto& ids = sim.particles().id;
    for (size_t k = 0; k < ids.size(); ++k)
        if (ids[k] == id) return k;
    return static_cast<size_t>(-1);
}

// What one engine impact produced.
struct Impact {
    double e = 0;     // normal rebound / impact relative speed
    double tc = 0;    // (steps with nonzero contact force) · Δt
    double fmax = 0;  // largest sampled |F|
    long steps = 0;
    Vec3 v_after, w_after;  // of particle "a" (sphere–plane: the sphere)
};

// A sphere of radius kR hits an identical sphere (head-on along x) or the plane z = 0 (sphere
// coming down along −z), at relative normal speed v, with tangential speed vt (plane only,
// along +x). No gravity. Contact starts a few steps after the start.
// `phase`: the first touch comes that fraction of a step after the 3rd step (contacts sample a
// smooth law at a phase that depends on where they start).
inline Impact run_impact(bool plane, double v, double dt, const PairInput& pin, double vt = 0,
                         double omega_y = 0, double phase = 0.5) {
    MaterialTable mt;
    const int m = mt.add(Material{"glass", kRho, kE, kNu});
    mt.set_pair(m, m, pin);
    SimulationConfig cfg;
    cfg.dt = dt;
    cfg.gravity = Vec3{0, 0, 0};
    cfg.threads = 1;
    cfg.skin = 2e-4;
    Simulation sim(mt, cfg);
    const double gap = (3 + phase) * v * dt;  // free flight of 3 + phase steps before first touch
    int64_t a = 0;
    Vec3 n;
    if (plane) {
        sim.add_plane(Vec3{0, 0, 0}, Vec3{0, 0, 1}, m, "floor");
        a = sim.add_particle(Vec3{0, 0, kR + gap}, kR, m, 0, Vec3{vt, 0, -v}, Vec3{0, omega_y, 0});
        n = Vec3{0, 0, 1};
    } else {
        a = sim.add_particle(Vec3{-kR - gap / 2, 0, 0}, kR, m, 0, Vec3{v / 2, 0, 0});
        sim.add_particle(Vec3{kR + gap / 2, 0, 0}, kR, m, 0, Vec3{-v / 2, 0, 0});
        n = Vec3{-1, 0, 0};  // from b to a
    }
    Impact out;
    bool touched = false;
    long contact_steps = 0;
    for (long s = 0; s < 1000000; ++s) {
        sim.step(1);
        const auto& p = sim.particles();
        const double f = norm(p.force[slot_of(sim, a)]);
        if (f > 0) {
            touched = true;
            ++contact_steps;
            out.fmax = std::max(out.fmax, f);
        } else if (touched) {
            out.steps = s;
            break;
        }
    }
    const auto& p = sim.particles();
    const size_t ka = slot_of(sim, a);
    Vec3 vrel = p.vel[ka];
    if (!plane) vrel = vrel - p.vel[1 - ka];
    out.e = dot(vrel, n) / v;
    out.tc = static_cast<double>(contact_steps) * dt;
    out.v_after = p.vel[ka];
    out.w_after = p.omega[ka];
    return out;
}

}  // namespace bbtest
