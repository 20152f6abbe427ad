#pragma once
// The contact law and the one contact evaluation every contact goes through (engine/README.md,
// "Contact law"; paper Appendix Eqs. 22–24).
//
// A contact law is a small struct with one pure force function, `Law::force<Ledger>(...)`
// (HertzMindlin below): the force loop (force_loop.cpp) takes the law as a template parameter and
// adds what every contact needs around it (torques, type-A rolling friction, energy booking) in
// one function for particle–particle and particle–wall contacts alike. Terms a scene does not use
// (rolling at μ_r = 0, the ledger) are template switches, compiled out.
//
// Sign conventions: n is the unit vector from the partner (particle j or the wall) to particle i;
// δ > 0 is the overlap; v_rel is the velocity of i's contact point relative to the partner's.
// Damping uses that velocity predicted at the full step (see HertzMindlin::force).
//
// Normal:      F_n = (4/3) E* sqrt(R*) δ^{3/2} − γ_n v_n,   S_n = 2 E* sqrt(R* δ),
//              γ_n = −2 sqrt(5/6) β sqrt(S_n m*).  F_n is not clipped (EDEM applies no clip), so a
//              small tensile force can appear at the end of unloading; the Coulomb cap and the
//              rolling torque use max(F_n, 0).
// Tangential:  S_t = 8 G* sqrt(R* δ), incremental spring ξ (kept per contact, rotated into the
//              current tangent plane with its length preserved), γ_t = −2 sqrt(5/6) β sqrt(S_t m*),
//              trial F_t = −S_t ξ − γ_t v_t, capped at μ_s max(F_n, 0) (Eq. 23 caps spring and
//              damping together).
//              WHILE SLIDING: the tangential force is the Coulomb force μ_s F_n along the trial
//              direction, so tangential damping does no separate work, and the spring is reset to
//              carry that whole force, ξ = −F_t/S_t (codes differ here: LAMMPS keeps the damping
//              term out of the reset spring; we do not, so sticking resumes from the Coulomb
//              limit without a jump by the damping term).
// Rolling:     τ_i = −μ_r max(F_n, 0) l_i ω̂_i with l_i the distance from i's centre to the
//              contact point (R_i − δ/2) and ω̂_i i's own unit angular velocity (type A).
#include <algorithm>
#include <cmath>

#include "bb/engine/materials.hpp"
#include "bb/engine/vec3.hpp"

namespace bb::engine {

// Energy dissipated by one contact during one step, by mechanism (J).
struct StepDissipation {
    double normal = 0;      // normal damping
    double tangential = 0;  // tangential damping and Coulomb slip
};

struct ContactForce {
    Vec3 force;       // total contact force on i (normal + tangential)
    Vec3 tangential;  // tangential part, for the torque
    double fn = 0;    // max(F_n, 0): for rolling friction
    bool sliding = false;
};

// Rotates ξ into the plane normal to n, keeping its length (the contact plane has turned).
[[gnu::always_inline]] inline Vec3 rotate_into_plane(const Vec3& xi, const Vec3& n) {
    const double before = dot(xi, xi);
    if (before == 0) return xi;
    const double hn = dot(xi, n);
    const double after = before - hn * hn;  // |ξ − (ξ·n)n|² for a unit n
    if (after <= 0) return Vec3{};
    const double q = hn * hn / after;
    // Length-preserving factor sqrt(before/after) = sqrt(1 + q); the plane turns little per
    // step, so q is tiny and 1 + q/2 − q²/8 is exact to double precision for q < 1e-4.
    const double scale = q < 1e-4 ? 1.0 + q * (0.5 - 0.125 * q) : std::sqrt(1.0 + q);
    return (xi - hn * n) * scale;
}

// The Hertz–Mindlin (no-slip) law with EDEM damping and Coulomb friction. force<Ledger>()
// updates the tangential spring `xi` in place and returns the contact force on i. Two relative
// velocities: v_rel at the half step (the drift's: it advances the spring ξ, a displacement, by
// the midpoint rule) and v_damp, the predicted full-step one (the time the force is evaluated
// at: it drives both damping terms; engine/README.md, "Integrator"). With Ledger = true it also
// adds the energy this contact dissipates over dt to `diss` and its stored elastic energy to
// `elastic`.
struct HertzMindlin {
    template <bool Ledger>
    [[gnu::always_inline]] static ContactForce force(const PairConstants& P, const Vec3& n,
                                                     double delta, double r_star, double m_star,
                                                     const Vec3& v_rel, const Vec3& v_damp,
                                                     Vec3& xi, double dt,
                                                     StepDissipation* diss = nullptr,
                                                     double* elastic = nullptr) {
        ContactForce out;
        const double srd = std::sqrt(r_star * delta);
        const double sn = 2.0 * P.e_star * srd;
        const double fn_el = (2.0 / 3.0) * sn * delta;  // = (4/3) E* sqrt(R*) δ^{3/2}
        const double gamma_n = P.damp * std::sqrt(sn * m_star);
        const double vn = dot(v_rel, n);
        const Vec3 vt = v_rel - vn * n;
        const double vdn = dot(v_damp, n);
        const Vec3 vdt = v_damp - vdn * n;
        const double fn = fn_el - gamma_n * vdn;

        const double st = 8.0 * P.g_star * srd;
        const double gamma_t = gamma_n * P.tdamp_ratio;
        Vec3 x = rotate_into_plane(xi, n);
        double u_before = 0;
        if constexpr (Ledger) {
            // The spring energy booked last step used last step's stiffness S_t(δ_prev), with
            // δ_prev = δ + v_n Δt (dδ/dt = −v_n): the incremental Mindlin spring is not a
            // potential, and the energy its stiffness change adds or removes is work the contact
            // does. Using S_t(δ_prev) books it here, so the ledger closes to O(Δt²).
            const double delta_prev = delta + vn * dt;
            const double st_prev =
                delta_prev > 0 ? 8.0 * P.g_star * std::sqrt(r_star * delta_prev) : 0.0;
            u_before = 0.5 * st_prev * dot(x, x);
        }
        x += vt * dt;
        Vec3 ft = -st * x - gamma_t * vdt;
        const double fn_pos = std::max(fn, 0.0);
        const double cap = P.friction * fn_pos;
        const double ft2 = dot(ft, ft);
        if (ft2 > cap * cap) {
            out.sliding = true;
            if (ft2 > 0) ft *= cap / std::sqrt(ft2);
            x = (st > 0) ? ft * (-1.0 / st) : Vec3{};
        }
        xi = x;
        out.tangential = ft;
        out.force = fn * n + ft;
        out.fn = fn_pos;
        if constexpr (Ledger) {
            diss->normal += gamma_n * vdn * vdn * dt;
            // Work done against the tangential force minus what the spring stored: damping + slip.
            const double u_after = 0.5 * st * dot(x, x);
            diss->tangential += -dot(ft, vt) * dt - (u_after - u_before);
            *elastic += 0.4 * fn_el * delta + u_after;  // (8/15)E*√R* δ^{5/2} = (2/5) F_el δ
        }
        return out;
    }
};

// Most contacts one sphere can have at once (kissing number): the rolling-torque limiter below.
inline constexpr double kMaxContactsPerSphere = 12;

// Type-A rolling torque, in two parts. Type A applies its full torque μ_r F_n l against ω̂
// however slow the spin, so near rest it would reverse ω every step and pump energy (chatter).
// The torque of one contact is therefore capped at I|ω|/(12 Δt): the sum over up to 12 contacts
// can at most stop the spin within a step, never reverse it. Above that spin rate (all practical
// rolling) this is exactly Eq. 24.
//
// The cap belongs to the body (its spin rate w_mag and inverse moment of inertia), not to the
// contact, so the force loop takes it once per body and step (rolling_cap) instead of once per
// contact side: two divisions per body instead of up to four per contact.
inline double rolling_cap(double w_mag, double inv_inertia, double dt) {
    return w_mag * (1.0 / inv_inertia) / (kMaxContactsPerSphere * dt);
}

// The rolling torque of one contact on a body with unit angular velocity w_hat (zero vector at
// rest) and rolling cap `cap` (rolling_cap of the body this step).
inline Vec3 rolling_torque(double mu_r, double fn_pos, double lever, const Vec3& w_hat,
                           double cap) {
    return w_hat * (-std::min(mu_r * fn_pos * lever, cap));
}

}  // namespace bb::engine
