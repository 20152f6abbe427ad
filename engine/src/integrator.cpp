#include "bb/engine/integrator.hpp"

#include <algorithm>
#include <cmath>

namespace bb::engine {

// Every loop here and in the force loop splits the particles into contiguous shares per thread
// (static schedule): the same shares when the thread count divides the force loop's 64 chunks,
// within a chunk of them otherwise. Each thread then updates the particles whose contacts it
// evaluates, and their data stay in its core's cache between the phases.

void half_kick(Particles& p, double dt, const Vec3& gravity, int threads) {
    const double h = 0.5 * dt;
    const Vec3 g = gravity;
    const size_t n = p.size();
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
    for (size_t i = 0; i < n; ++i) {
        p.vel[i] += (p.force[i] * p.inv_mass[i] + g) * h;
        p.omega[i] += p.torque[i] * (p.inv_inertia[i] * h);
    }
}

namespace {

template <bool Finish>
DriftReport kick_drift_impl(Particles& p, const DriftOptions& opt) {
    const double dt = opt.dt;
    const double h = 0.5 * dt;
    const Vec3 g = opt.gravity;
    const size_t n = p.size();
    const int nthreads = opt.threads;
    const bool outlet = opt.outlet;
    const double xout = opt.outlet_x;
    const bool rolling = opt.rolling;
    const Vec3 u = opt.shift;
    double maxr2 = 0, maxw2 = 0;
    double lox = 1e300, loy = 1e300, loz = 1e300, hix = -1e300, hiy = -1e300, hiz = -1e300;
    long long leaving = 0, bad = 0;
#pragma omp parallel for schedule(static) num_threads(nthreads) if (nthreads > 1) \
    reduction(max : maxr2, maxw2, hix, hiy, hiz) reduction(min : lox, loy, loz) reduction(+ : leaving, bad)
    for (size_t i = 0; i < n; ++i) {
        Vec3 v0 = p.vel[i], w0 = p.omega[i];
        if constexpr (Finish) {
            // The previous step's second half kick, exactly as half_kick() would do it.
            v0 += (p.force[i] * p.inv_mass[i] + g) * h;
            w0 += p.torque[i] * (p.inv_inertia[i] * h);
        }
        const Vec3 dv = (p.force[i] * p.inv_mass[i] + g) * h;
        const Vec3 dw = p.torque[i] * (p.inv_inertia[i] * h);
        const Vec3 v = v0 + dv;
        const Vec3 w = w0 + dw;
        p.vel[i] = v;
        p.omega[i] = w;
        // The full-step velocities the damping sees, predicted with these forces: v_{n+1} to
        // O(Δt²) (the new forces differ from these by O(Δt)).
        p.vel_pred[i] = v + dv;
        p.omega_pred[i] = w + dw;
        if (rolling) {
            const double wn = norm(w);
            p.omega_hat[i] = wn > 0 ? w * (1.0 / wn) : Vec3{};
        }
        Vec3 x = p.pos[i] + v * dt;
        p.pos[i] = x;
        const Vec3 d = x - p.pos_at_build[i];
        const Vec3 r = d - u;
        const double r2 = dot(r, r);
        if (!(r2 <= 1e300)) ++bad;  // NaN or inf
        maxr2 = std::max(maxr2, r2);
        const Vec3 moved = x - p.pos_at_walls[i];
        maxw2 = std::max(maxw2, dot(moved, moved));
        lox = std::min(lox, d.x);
        loy = std::min(loy, d.y);
        loz = std::min(loz, d.z);
        hix = std::max(hix, d.x);
        hiy = std::max(hiy, d.y);
        hiz = std::max(hiz, d.z);
        // The outlet's test rides on this pass (the particle was just moved).
        if (outlet && x.x > xout) {
            p.leaving[i] = 1;
            ++leaving;
        }
    }
    DriftReport r;
    r.max_rel2 = maxr2;
    r.max_wall2 = maxw2;
    r.disp_lo = Vec3{lox, loy, loz};
    r.disp_hi = Vec3{hix, hiy, hiz};
    r.leaving = leaving;
    r.bad = bad;
    return r;
}

}  // namespace

DriftReport kick_drift(Particles& p, const DriftOptions& opt) {
    return opt.finish_half_kick ? kick_drift_impl<true>(p, opt) : kick_drift_impl<false>(p, opt);
}

}  // namespace bb::engine
