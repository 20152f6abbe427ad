// Oblique sphere–plane impacts (sliding: Coulomb impulse theory; sticking: Mindlin spring against
// an independent 2-DOF RK4 integration) and type-A rolling friction on a plane.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <vector>

#include "engine_test_util.hpp"

using namespace bbtest;

namespace {

// Sphere (radius kR, mass m) on a rigid plane of the same material: normal Hertz + EDEM damping,
// tangential incremental Mindlin spring ξ' = u with S_t = 8 G* sqrt(R δ), damping
// γ_t = γ_n sqrt(4 G*/E*), contact-point slip u = v − l ω, l = R − δ/2 (engine/README.md), Coulomb
// cap μ max(F_n, 0) with the spring reset to carry the capped force (ξ = −F_t/S_t, applied after
// each tiny step). max_ratio reports the largest |F_t|/μF_n over 0.1 t_c … 0.8 t_c
// (at entry and exit F_n → 0 faster than the damping term, so every contact micro-slips there).
struct Oblique {
    double v_after = 0, w_after = 0, max_ratio = 0, e = 0;
};
Oblique oblique_ode(double e_in, double mu, double vn, double vt, int n_per_tc = 100000) {
    const double m = sphere_mass(kR), I = 0.4 * m * kR * kR;
    const double es = estar_same();
    const double gs = 1.0 / (2 * 2 * (2 - kNu) * (1 + kNu) / kE);
    const double damp = -2.0 * std::sqrt(5.0 / 6.0) * beta_of(e_in);
    const double tratio = std::sqrt(4 * gs / es);
    struct S {
        double d, dd, v, w, xi;
    };
    double ratio = 0, t = 0;
    const double tc = hertz(es, kR, m, vn).tc;
    auto tforce = [&](const S& s, double& fn, double& st) {
        const double d = std::max(s.d, 0.0);
        const double srd = std::sqrt(kR * d);
        const double sn = 2 * es * srd;
        st = 8 * gs * srd;
        const double gn = damp * std::sqrt(sn * m), gt = gn * tratio;
        fn = 2.0 / 3.0 * sn * d + gn * s.dd;
        const double u = s.v - (kR - 0.5 * d) * s.w;
        double ft = -st * s.xi - gt * u;
        const double cap = mu * std::max(fn, 0.0);
        if (std::abs(ft) > cap) ft = std::copysign(cap, ft);
        return ft;
    };
    auto rhs = [&](const S& s, bool track) {
        const double d = std::max(s.d, 0.0);
        const double srd = std::sqrt(kR * d);
        const double sn = 2 * es * srd, st = 8 * gs * srd;
        const double gn = damp * std::sqrt(sn * m), gt = gn * tratio;
        const double fn = 2.0 / 3.0 * sn * d + gn * s.dd;  // repulsive
        const double l = kR - 0.5 * d;
        const double u = s.v - l * s.w;
        (void)st;
        (void)gt;
        double fnc, stc;
        const double ft = tforce(s, fnc, stc);
        const double trial = std::abs(-st * s.xi - gt * u);
        if (track && fn > 0 && t > 0.1 * tc && t < 0.8 * tc)
            ratio = std::max(ratio, trial / (mu * fn));
        return S{s.dd, -fn / m, ft / m, -l * ft / I, u};
    };
    auto axpy = [](const S& a, double h, const S& k) {
        return S{a.d + h * k.d, a.dd + h * k.dd, a.v + h * k.v, a.w + h * k.w, a.xi + h * k.xi};
    };
    const double h = hertz(es, kR, m, vn).tc / n_per_tc;
    S s{0, vn, vt, 0, 0};
    for (long it = 0; it < 10L * n_per_tc; ++it) {
        const S k1 = rhs(s, true), k2 = rhs(axpy(s, h / 2, k1), false);
        const S k3 = rhs(axpy(s, h / 2, k2), false), k4 = rhs(axpy(s, h, k3), false);
        S n = s;
        n.d += h / 6 * (k1.d + 2 * k2.d + 2 * k3.d + k4.d);
        n.dd += h / 6 * (k1.dd + 2 * k2.dd + 2 * k3.dd + k4.dd);
        n.v += h / 6 * (k1.v + 2 * k2.v + 2 * k3.v + k4.v);
        n.w += h / 6 * (k1.w + 2 * k2.w + 2 * k3.w + k4.w);
        n.xi += h / 6 * (k1.xi + 2 * k2.xi + 2 * k3.xi + k4.xi);
        {  // Coulomb: reset the spring to carry the capped force
            double fn, st;
            const double ft = tforce(n, fn, st);
            const double u = n.v - (kR - 0.5 * std::max(n.d, 0.0)) * n.w;
            const double gt =
                damp * std::sqrt(2 * es * std::sqrt(kR * std::max(n.d, 0.0)) * m) * tratio;
            if (st > 0 && std::abs(-st * n.xi - gt * u) > std::abs(ft) * (1 + 1e-12))
                n.xi = -ft / st;  // the spring carries the whole capped force (contact.hpp)
        }
        t += h;
        if (n.d <= 0) {
            const double f = s.d / (s.d - n.d);
            return Oblique{s.v + f * (n.v - s.v), s.w + f * (n.w - s.w), ratio,
                           -(s.dd + f * (n.dd - s.dd)) / vn};
        }
        s = n;
    }
    return Oblique{};
}

}  // namespace

// Test 5a. Sliding throughout (v_t/v_n = 3 ≫ (7/2) μ (1+e) = 1.05): Coulomb impulse theory.
TEST(ObliqueImpact, SlidingFollowsCoulombImpulse) {
    const double vn = 1.0, vt = 3.0, mu = 0.2, e_in = 0.5;
    const double m = sphere_mass(kR);
    const Hertz H = hertz(estar_same(), kR, m, vn);
    const double dt = H.tc / 250.37;
    const double wh = H.omega_max * dt;
    const Impact I = run_impact(true, vn, dt, PairInput{e_in, mu, 0.0}, vt);
    const OdeResult r = normal_ode(estar_same(), kR, m, e_in, vn);
    // The Coulomb cap uses max(F_n, 0): the tangential impulse is μ J₊, not μ (J₊ − J₋), where
    // J₋ is the small tensile impulse at the end of unloading (EDEM law, unclipped).
    const double jratio = r.jpos / (r.jpos - r.jneg);
    const double dv_pred = mu * (1 + I.e) * vn * jratio;  // v_t − v_t'
    const double vt_pred = vt - dv_pred;
    const double w_pred = 2.5 * dv_pred / kR;  // (5/2) μ (1+e) v_n / R with R as the lever
    std::printf(
        "[oblique sliding] e=%.5f J-/J+=%.2e  v_t' = %.6f (theory %.6f, rigid %.6f), "
        "ω' = %.3f (theory with lever R %.3f), lever deficit bound δmax/2R = %.1e\n",
        I.e, r.jneg / r.jpos, I.v_after.x, vt_pred, vt - mu * (1 + e_in) * vn, I.w_after.y, w_pred,
        H.dmax / (2 * kR));
    // The impulse Σ μ max(F_n,0) Δt equals μ J₊ of the engine's own normal history up to the
    // O((ωΔt)²) quadrature error, plus the O(ωΔt) engine–ODE difference in the tensile share J₋.
    EXPECT_NEAR(I.v_after.x, vt_pred, dv_pred * (wh * wh + wh * r.jneg / r.jpos) + 1e-12);
    // Spin: the torque lever is l = R − δ/2 ∈ [R − δmax/2, R], so ω' R / ((5/2)(v_t − v_t'))
    // lies in [1 − δmax/(2R), 1], up to the O((ωΔt)²) quadrature.
    const double s = I.w_after.y * kR / (2.5 * (vt - I.v_after.x));
    EXPECT_LE(s, 1 + wh * wh);
    EXPECT_GE(s, 1 - H.dmax / (2 * kR) - wh * wh);
    // The contact point still slides forward at exit (the premise of the sliding regime).
    EXPECT_GT(I.v_after.x - kR * I.w_after.y, 0.0);
}

// Test 5b. Sticking (v_t/v_n = 0.05): the Mindlin spring decides the rebound.
TEST(ObliqueImpact, StickingFollowsMindlinSpring) {
    const double vn = 1.0, mu = 0.5, e_in = 0.5;
    const double m = sphere_mass(kR);
    const Hertz H = hertz(estar_same(), kR, m, vn);
    const double dt = H.tc / 250.37;
    // Tangential frequency is sqrt(14 G*/E*) ≈ 1.73 times the normal one for ν = 0.25.
    const double gs = 1.0 / (2 * 2 * (2 - kNu) * (1 + kNu) / kE);
    const double wh = H.omega_max * dt * std::sqrt(14 * gs / estar_same());
    for (double vt : {0.02, 0.05}) {
        const Impact I = run_impact(true, vn, dt, PairInput{e_in, mu, 0.0}, vt);
        const Oblique o = oblique_ode(e_in, mu, vn, vt);
        const double u_after = I.v_after.x - kR * I.w_after.y;
        std::printf(
            "[oblique sticking v_t=%.2f] v_t'/v_t = %.5f (ODE %.5f; rolling limit 5/7 = "
            "%.5f; sliding bound %.3f), contact-point u'/v_t = %+.4f, ω'R/v_t = %.4f (ODE "
            "%.4f), max |F_t|/μF_n = %.2f\n",
            vt, I.v_after.x / vt, o.v_after / vt, 5.0 / 7, (vt - mu * (1 + e_in) * vn) / vt,
            u_after / vt, I.w_after.y * kR / vt, o.w_after * kR / vt, o.max_ratio);
        ASSERT_LT(o.max_ratio, 1.0);  // the reference really sticks throughout
        // Engine vs the 2-DOF ODE: first-order lag of the damping (as in the restitution test)
        // and second-order Verlet error, at the tangential frequency: (ω_t Δt + (ω_t Δt)²) v_t.
        EXPECT_NEAR(I.v_after.x, o.v_after, (wh + wh * wh) * vt);
        EXPECT_NEAR(I.w_after.y, o.w_after, (wh + wh * wh) * vt / kR);
        // Physics: the tangential impulse is capped by Coulomb, so v_t' stays above the sliding
        // prediction v_t − μ(1+e)v_n. Relative to the rigid no-slip rolling limit (5/7) v_t the
        // Mindlin spring decides: its tangential oscillation (ω_t ≈ 1.73 ω_n here) can reverse the
        // contact-point slip and push v_t' below 5/7 for a weakly damped spring; with e = 0.5 the
        // tangential damping γ_t = γ_n sqrt(4G*/E*) leaves the slip decayed but not reversed
        // (u' ≈ +0.10 v_t in the ODE), hence v_t' ≥ (5/7) v_t holds for this case (and the ODE
        // comparison above is the real check).
        EXPECT_GE(I.v_after.x, 5.0 / 7.0 * vt);
        EXPECT_GE(o.v_after, 5.0 / 7.0 * vt);
        EXPECT_GT(I.v_after.x, vt - mu * (1 + e_in) * vn);
        // Angular momentum about the contact point is conserved by a contact force through it,
        // up to the lever change δ/2: I ω' + m R v' ≈ m R v_t, i.e. v' + (2/5) R ω' ≈ v_t.
        EXPECT_NEAR(I.v_after.x + 0.4 * kR * I.w_after.y, vt,
                    H.dmax / (2 * kR) * vt + wh * wh * vt);
    }
}

// Test 6. Type-A rolling friction: a ≈ (5/7) μ_r g, exactly a = μ_r g l²/((2/5)R² + l²) with
// l = R − δ/2 (from m v' = F_t, I ω' = −l F_t − μ_r F_n l, v = l ω; for l = R this is 5/7 μ_r g;
// with ε = δ/(2R) the correction is a ≈ (5/7) μ_r g (1 − (4/7) ε)).
TEST(RollingFriction, TypeADecelerationOnPlane) {
    MaterialTable mt;
    const int m = mt.add(Material{"glass", kRho, kE, kNu});
    // A soft plane so that the overlap correction (4/7)ε is ≈ 1e-3, resolvable.
    const int w = mt.add(Material{"rubber", 1000, 5e6, 0.25});
    const double mu_r = 0.1;
    mt.set_pair(m, m, PairInput{0.5, 0.9, mu_r});
    mt.set_pair(m, w, PairInput{0.5, 0.9, mu_r});
    mt.set_pair(w, w, PairInput{0.5, 0.9, mu_r});
    const double g = 9.81;
    const double es = bb::engine::effective_young(mt.material(m), mt.material(w));
    const double mass = sphere_mass(kR);
    const double delta = std::pow(3 * mass * g / (4 * es * std::sqrt(kR)), 2.0 / 3.0);
    const double l = kR - 0.5 * delta;
    const double a_pred = mu_r * g * l * l / (0.4 * kR * kR + l * l);
    const double a_57 = 5.0 / 7.0 * mu_r * g;
    SimulationConfig cfg;
    const double omega_n = std::sqrt(2 * es * std::sqrt(kR * delta) / mass);
    cfg.dt = 0.02 / omega_n;  // ω_n Δt = 0.02
    cfg.gravity = Vec3{0, 0, -g};
    cfg.threads = 1;
    Simulation sim(mt, cfg);
    sim.add_plane(Vec3{0, 0, 0}, Vec3{0, 0, 1}, w, "floor");
    const double v0 = 0.8;
    sim.add_particle(Vec3{0, 0, kR - delta}, kR, m, 0, Vec3{v0, 0, 0}, Vec3{0, v0 / l, 0});
    // Let the small normal/tangential transients (start-up with zero force, then ≈ static) decay:
    // e = 0.5 damps each by 1/2 per half period; 30 periods leave 2^-60.
    const double period = 2 * std::numbers::pi / omega_n;
    sim.step(static_cast<long long>(30 * period / cfg.dt));
    std::vector<double> ts, vs;
    const long long n_samples = 400;
    const long long every =
        static_cast<long long>(0.25 / a_pred / cfg.dt / n_samples);  // v drops ~0.25
    for (long long k = 0; k < n_samples; ++k) {
        sim.step(every);
        ts.push_back(sim.time());
        vs.push_back(sim.particles().vel[0].x);
    }
    // Least-squares slope.
    double tm = 0, vm = 0;
    for (size_t k = 0; k < ts.size(); ++k) tm += ts[k], vm += vs[k];
    tm /= ts.size();
    vm /= vs.size();
    double sxy = 0, sxx = 0;
    for (size_t k = 0; k < ts.size(); ++k)
        sxy += (ts[k] - tm) * (vs[k] - vm), sxx += (ts[k] - tm) * (ts[k] - tm);
    const double a = -sxy / sxx;
    const auto& p = sim.particles();
    const double slip = p.vel[0].x - l * p.omega[0].y;
    std::printf(
        "[rolling] a = %.6f m/s² vs μ_r g l²/(2R²/5+l²) = %.6f (rel err %+.2e), vs (5/7)μ_r g "
        "%.6f (rel %+.2e); ε = δ/2R = %.2e; slip %.1e m/s\n",
        a, a_pred, a / a_pred - 1, a_57, a / a_57 - 1, delta / (2 * kR), slip);
    ASSERT_GT(vs.back(), 0.1);  // still rolling
    // After the transients have decayed (by 2^-60) the force is constant and Verlet integrates
    // it exactly; the static overlap differs from the Hertz value only by the rolling torque's
    // feedback on F_n, none here. Tolerance: 5 % of the lever correction (4/7)ε, so that the
    // test tells l = R − δ/2 from l = R.
    const double corr = 4.0 / 7.0 * delta / (2 * kR);
    EXPECT_NEAR(a / a_pred, 1.0, 0.05 * corr);
    EXPECT_GT(std::abs(a / a_57 - 1), 0.5 * corr);
    EXPECT_LT(std::abs(slip), 1e-3 * v0);  // rolls without slip
}

// Type-A rolling friction must not spin up a sphere at rest. A sphere sits on a plane (static
// overlap, normal transient damped by e = 0.5) with a tiny spin ω0 = 1e-6 rad/s: the torque
// μ_r F_n l opposes ω and stops it within I ω0/τ ≪ Δt, after which the spin should stay ≤ ω0.
// Engine bug found by this test, now fixed (the rolling torque is capped at I|ω|/(12 Δt)): it
// failed. Measured max |ω| over the last 2000 steps = 3.0e-4 rad/s = 300 ω0 (the pure bang-bang
// estimate τΔt/I is 2.1e-3 rad/s; the tangential spring takes part of each reversal), and the
// ledger books 3.5e-10 J of rolling dissipation out of 7e-21 J of spin energy. The torque of a step
// is −μ_r F_n l ω̂(ω_{n+1/2}) at full magnitude (simulation.cpp compute_forces,
// `rolling_torque(P.rolling_friction, cf.fn, li, WH[i])`, contact.hpp rolling_torque): when |ω| <
// τΔt/I the two half kicks overshoot and reverse ω, and the next step reverses it again — a
// bang-bang chatter of amplitude τΔt/I that does positive work (½I[(ε − τΔt/I)² − ε²] > 0 for ε <
// τΔt/2I) while the ledger books −τ·ω Δt as dissipation. In a packing (heavy test) this pumps the
// bed: it never comes to rest. The torque needs limiting to what stops ω within the step, |τ| ≤
// I|ω|/Δt (plus the tangential coupling).
TEST(RollingFriction, TypeADoesNotSpinUpASphereAtRest) {
    MaterialTable mt;
    const int m = mt.add(Material{"glass", kRho, kE, kNu});
    const double mu_r = 0.1, g = 9.81;
    mt.set_pair(m, m, PairInput{0.5, 0.9, mu_r});
    const double es = estar_same(), mass = sphere_mass(kR);
    const double delta = std::pow(3 * mass * g / (4 * es * std::sqrt(kR)), 2.0 / 3.0);
    const double omega_n = std::sqrt(2 * es * std::sqrt(kR * delta) / mass);
    SimulationConfig cfg;
    cfg.dt = 0.02 / omega_n;
    cfg.gravity = Vec3{0, 0, -g};
    cfg.threads = 1;
    cfg.ledger = true;
    Simulation sim(mt, cfg);
    sim.add_plane(Vec3{0, 0, 0}, Vec3{0, 0, 1}, m, "floor");
    const double w0 = 1e-6;
    sim.add_particle(Vec3{0, 0, kR - delta}, kR, m, 0, Vec3{}, Vec3{0, w0, 0});
    const double period = 2 * std::numbers::pi / omega_n;
    sim.step(static_cast<long long>(30 * period / cfg.dt));  // normal transient: 2^-60
    double wmax = 0;
    for (int s = 0; s < 2000; ++s) {
        sim.step(1);
        wmax = std::max(wmax, norm(sim.particles().omega[0]));
    }
    const double chatter = mu_r * mass * g * (kR - delta / 2) * cfg.dt / (0.4 * mass * kR * kR);
    std::printf(
        "[rolling at rest] max |ω| = %.2e rad/s (ω0 = %.0e; chatter estimate τΔt/I = "
        "%.2e); booked rolling dissipation %.2e J vs initial spin energy %.2e J\n",
        wmax, w0, chatter, sim.ledger().rolling[1], 0.2 * mass * kR * kR * w0 * w0);
    EXPECT_LE(wmax, w0);
}

// The rolling cap is taken once per body and step (contact.hpp rolling_cap) and each contact
// applies min(μ_r F_n l, cap). Until the cap moved to the body, every contact side evaluated
// it itself, and only where it could bind: the full torque unless |ω| ≤ 12 Δt μ_r F_n l / I
// (with a margin of 1e-15, above the ~7e-16 the two sides' six roundings can differ by), else
// min(full, I|ω|/(12 Δt)). Above the margin the cap exceeds the full torque by construction, so
// min() returns the full torque and both forms agree bit for bit; this checks it where they
// could part: spin rates drawn within 1e-13 (relative) of the threshold on either side, as well
// as far from it. A difference of one rounding in rolling_cap (say I|ω| computed as |ω|/(I⁻¹),
// or 1/(12 Δt) taken first) would fail here, and it would change every rolling run's bits.
TEST(RollingFriction, ThePerBodyCapIsThePerContactOneBitForBit) {
    auto per_contact = [](double mu_r, double fn, double lever, const Vec3& w_hat, double w_mag,
                          double inv_inertia, double dt) {
        const double full = mu_r * fn * lever;
        const double t12 = 12.0 * dt;
        const double cap = w_mag > full * t12 * inv_inertia * (1 + 1e-15)
                               ? std::numeric_limits<double>::infinity()
                               : w_mag * (1.0 / inv_inertia) / t12;
        return w_hat * (-std::min(full, cap));
    };
    uint64_t state = 0x9e3779b97f4a7c15ULL;
    auto uniform = [&]() {  // splitmix64 -> [0, 1)
        uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
        return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
    };
    long long differ = 0, capped = 0;
    const int n = 200000;
    for (int k = 0; k < n; ++k) {
        const double mu_r = 0.01 + 0.2 * uniform();
        const double fn = std::pow(10.0, -3 + 6 * uniform());          // 1 mN to 1 kN
        const double lever = 0.002 + 0.01 * uniform();                 // 2 to 12 mm
        const double inv_inertia = std::pow(10.0, 4 + 6 * uniform());  // spheres of 3 to 20 mm
        const double dt = std::pow(10.0, -7 + 3 * uniform());
        const double threshold = mu_r * fn * lever * 12 * dt * inv_inertia;
        // Half the draws within ±1e-13 of the threshold, half over ±6 decades around it.
        const double w_mag = k % 2 == 0 ? threshold * (1 + 1e-13 * (2 * uniform() - 1))
                                        : threshold * std::pow(10.0, 6 * (2 * uniform() - 1));
        const Vec3 w_hat{0.6, 0.0, -0.8};
        const Vec3 a = per_contact(mu_r, fn, lever, w_hat, w_mag, inv_inertia, dt);
        using bb::engine::rolling_cap, bb::engine::rolling_torque;
        const Vec3 b = rolling_torque(mu_r, fn, lever, w_hat, rolling_cap(w_mag, inv_inertia, dt));
        if (std::memcmp(&a, &b, sizeof(Vec3)) != 0) ++differ;
        if (w_mag * (1.0 / inv_inertia) / (12 * dt) < mu_r * fn * lever) ++capped;
    }
    std::printf("[rolling cap] %lld of %d draws differ; the cap bound in %lld\n", differ, n,
                capped);
    EXPECT_EQ(differ, 0);
    EXPECT_GT(capped, n / 4);  // both branches were exercised
    EXPECT_LT(capped, 3 * n / 4);
}
