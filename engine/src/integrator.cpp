#include "bb/engine/integrator.hpp"

#include <algorithm>
#include <cmath>

namespace bb::engine {

namespace {
// Particles per scheduling block: dynamic scheduling lets a thread on a free core take the work
// of one the scheduler has parked (the updates are independent, so results do not change).
constexpr int kBlock = 1024;
}  // namespace

void half_kick(Particles& p, double dt, const Vec3& gravity, int threads) {
    const double h = 0.5 * dt;
    const Vec3 g = gravity;
    const size_t n = p.size();
#pragma omp parallel for schedule(dynamic, kBlock) num_threads(threads) if (threads > 1)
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
    double maxd2 = 0;
    long long leaving = 0, bad = 0;
#pragma omp parallel for schedule(dynamic, kBlock) num_threads(nthreads) if (nthreads > 1) reduction(max : maxd2) \
    reduction(+ : leaving, bad)
    for (size_t i = 0; i < n; ++i) {
        Vec3 v0 = p.vel[i], w0 = p.omega[i];
        if constexpr (Finish) {
            // The previous step's second half kick, exactly as half_kick() would do it.
            v0 += (p.force[i] * p.inv_mass[i] + g) * h;
            w0 += p.torque[i] * (p.inv_inertia[i] * h);
        }
        Vec3 v = v0 + (p.force[i] * p.inv_mass[i] + g) * h;
        Vec3 w = w0 + p.torque[i] * (p.inv_inertia[i] * h);
        p.vel[i] = v;
        p.omega[i] = w;
        if (rolling) {
            const double wn = norm(w);
            p.omega_hat[i] = wn > 0 ? w * (1.0 / wn) : Vec3{};
        }
        Vec3 x = p.pos[i] + v * dt;
        p.pos[i] = x;
        const Vec3 d = x - p.pos_at_build[i];
        const double d2 = dot(d, d);
        if (!(d2 <= 1e300)) ++bad;  // NaN or inf
        maxd2 = std::max(maxd2, d2);
        // The outlet's test rides on this pass (the particle was just moved).
        if (outlet && x.x > xout) {
            p.leaving[i] = 1;
            ++leaving;
        }
    }
    return {maxd2, leaving, bad};
}

}  // namespace

DriftReport kick_drift(Particles& p, const DriftOptions& opt) {
    return opt.finish_half_kick ? kick_drift_impl<true>(p, opt) : kick_drift_impl<false>(p, opt);
}

}  // namespace bb::engine
