#pragma once
// The integrator (engine/README.md, "Integrator"): velocity Verlet at fixed Δt, split around the
// force evaluation — kick_drift() before it (first half kick with the last forces, drift), and
// half_kick() after it (second half kick with the new forces). kick_drift() leaves the half-step
// velocities in Particles::vel (they advance the tangential springs) and the full-step ones
// predicted with the last forces in Particles::vel_pred / omega_pred (the damping uses them:
// second order instead of the half-step velocity's first).
#include "bb/engine/particles.hpp"
#include "bb/engine/vec3.hpp"

namespace bb::engine {

struct DriftOptions {
    double dt = 0;
    Vec3 gravity;
    bool rolling = false;  // refresh Particles::omega_hat (rolling friction)
    bool outlet = false;   // mark particles past x = outlet_x as leaving
    double outlet_x = 0;
    int threads = 1;
    // First apply the previous step's second half kick (deferred: one pass over the particles
    // instead of two when steps follow each other).
    bool finish_half_kick = false;
    // The common displacement u the pair list's skin check subtracts (see DriftReport).
    Vec3 shift;
};

struct DriftReport {
    // Largest |Δx − u|² over the particles, Δx the displacement since the last neighbour build
    // and u = DriftOptions::shift: every pair's separation has changed by at most twice its root.
    double max_rel2 = 0;
    double max_wall2 = 0;   // largest squared displacement since the last wall-slot refresh
    Vec3 disp_lo, disp_hi;  // per-component range of Δx (for the next step's u)
    long long leaving = 0;  // particles past the outlet
    long long bad = 0;      // particles with a non-finite displacement
};

// v += (F/m + g) Δt/2, ω += τ/I Δt/2, x += v Δt (after the deferred half kick, if asked).
DriftReport kick_drift(Particles& p, const DriftOptions& opt);
// v += (F/m + g) Δt/2, ω += τ/I Δt/2.
void half_kick(Particles& p, double dt, const Vec3& gravity, int threads);

}  // namespace bb::engine
