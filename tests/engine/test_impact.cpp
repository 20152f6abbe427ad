// Normal impacts: elastic Hertz theory (peak force, contact duration, rebound) and the restitution
// of the EDEM damping law against an independent RK4 integration of the same 1-D ODE.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "bb/engine/contact.hpp"
#include "engine_test_util.hpp"

using namespace bbtest;

namespace {

struct Geometry {
    bool plane;
    double rstar, mstar;
};
Geometry geometry(bool plane) {
    const double m = sphere_mass(kR);
    return plane ? Geometry{true, kR, m} : Geometry{false, kR / 2, m / 2};
}

}  // namespace

// The pure kernel: at rest (v_rel = 0) the normal force is exactly the Hertz law, and the stored
// energy is (8/15) E* sqrt(R*) δ^{5/2}.
TEST(HertzKernel, ElasticForceAndEnergy) {
    MaterialTable mt;
    const int m = mt.add(Material{"glass", kRho, kE, kNu});
    mt.set_pair(m, m, PairInput{0.5, 0.5, 0.0});
    const auto& P = mt.pair(m, m);
    const double es = estar_same(), rs = kR / 2, d = 1e-5;
    Vec3 xi{};
    bb::engine::StepDissipation diss;
    double el = 0;
    const auto cf = bb::engine::HertzMindlin::force<true>(P, Vec3{1, 0, 0}, d, rs, 1e-3, Vec3{},
                                                          Vec3{}, xi, 1e-6, &diss, &el);
    // Only round-off separates the two ways of writing the same product: 8 ulp.
    EXPECT_NEAR(cf.force.x, 4.0 / 3.0 * es * std::sqrt(rs) * std::pow(d, 1.5), 8e-16 * cf.force.x);
    EXPECT_NEAR(el, 8.0 / 15.0 * es * std::sqrt(rs) * std::pow(d, 2.5), 8e-16 * el);
    EXPECT_EQ(diss.normal, 0.0);
    EXPECT_EQ(cf.force.y, 0.0);
}

// The tangential spring's energy balance at kernel level. Step 1 loads ξ (sticking, no damping)
// at overlap δ1; step 2 evaluates the same contact at δ2 > δ1 with zero relative velocity, so
// the tangential force does no work on the bodies. The ledger identity then demands
// ΔE_s(tangential) + ΔE_d(tangential) = 0.
// Engine bug found by this test, now fixed (the kernel books the spring energy at S_t(δ_prev)): it
// failed. Measured ΔE_s,t = ½ (S_t(δ2) − S_t(δ1)) |ξ|² exactly, with ΔE_d,t = 0: in contact.hpp
// hertz_mindlin, `u_before = 0.5 * st * dot(x, x)` takes the stiffness S_t of the CURRENT overlap,
// while the energy booked into `elastic` at the previous evaluation used S_t(δ_prev). The
// difference ½ ΔS_t |ξ|² (energy the non-conservative incremental Mindlin spring gains or loses
// when δ changes at fixed ξ, plus the ½ S_t|ξ|² dropped when a contact ends) is booked in no class:
// it is why EnergyLedger.ClosesAndBooksByClass does not close.
TEST(HertzKernel, TangentialSpringEnergyIsBooked) {
    MaterialTable mt;
    const int m = mt.add(Material{"glass", kRho, kE, kNu});
    mt.set_pair(m, m, PairInput{1.0, 10.0, 0.0});
    const auto& P = mt.pair(m, m);
    const double rs = kR / 2, ms = 1e-3, dt = 1e-6, d1 = 1e-5, d2 = 2e-5;
    const Vec3 n{1, 0, 0};
    auto normal_energy = [&](double d) {
        return 8.0 / 15.0 * estar_same() * std::sqrt(rs) * std::pow(d, 2.5);
    };
    Vec3 xi{};
    bb::engine::StepDissipation diss1, diss2;
    double el1 = 0, el2 = 0;
    const auto c1 = bb::engine::HertzMindlin::force<true>(P, n, d1, rs, ms, Vec3{0, 0.1, 0},
                                                          Vec3{0, 0.1, 0}, xi, dt, &diss1, &el1);
    ASSERT_FALSE(c1.sliding);
    const double xi2 = dot(xi, xi);
    // The overlap grows from d1 to d2 in this step: the normal relative velocity that does so
    // is v_n = −(d2 − d1)/Δt (δ' = −v_n). The kernel books the stiffness change of the spring
    // from δ_prev = δ + v_n Δt, which this makes exact. (e = 1: no normal damping.)
    bb::engine::HertzMindlin::force<true>(P, n, d2, rs, ms, Vec3{-(d2 - d1) / dt, 0, 0},
                                          Vec3{-(d2 - d1) / dt, 0, 0}, xi, dt, &diss2, &el2);
    const double et1 = el1 - normal_energy(d1), et2 = el2 - normal_energy(d2);
    const double st1 = 8 * P.g_star * std::sqrt(rs * d1), st2 = 8 * P.g_star * std::sqrt(rs * d2);
    std::printf("[kernel] ΔE_s,t = %.4e J, ½ΔS_t|ξ|² = %.4e J, ΔE_d,t = %.4e J\n", et2 - et1,
                0.5 * (st2 - st1) * xi2, diss2.tangential);
    // Zero work in step 2: the balance must hold to round-off of the energies (1e-12 relative).
    EXPECT_NEAR(et2 - et1 + diss2.tangential, 0.0, 1e-12 * et2);
}

// Test 1. e = 1, μ = 0.
TEST(ElasticImpact, HertzPeakForceDurationAndRebound) {
    for (bool plane : {false, true}) {
        for (double v : {0.3, 3.0}) {
            const Geometry g = geometry(plane);
            const double es = estar_same();
            const Hertz H = hertz(es, g.rstar, g.mstar, v);
            const double dt = H.tc / 250.37;     // not a whole number of steps per contact
            const double wh = H.omega_max * dt;  // ω_max Δt ≈ 0.0175
            const Impact I = run_impact(plane, v, dt, PairInput{1.0, 0.0, 0.0});
            const double ef = I.fmax / H.fmax - 1, et = I.tc - H.tc, ev = I.e - 1;
            std::printf(
                "[elastic %s v=%.1f] F_max rel err %.2e, t_c err %.3f dt, rebound err %.2e\n",
                plane ? "sphere-plane " : "sphere-sphere", v, ef, et / dt, ev);
            // Peak force: F(t) near the peak has F''/F = −(3/2) k δ^{1/2}/m* = −(3/4) ω_max²;
            // the nearest sample is within Δt/2 of the peak: deficit ≤ (3/32)(ω_max Δt)². The
            // velocity-Verlet trajectory's turning point is off by the shadow-energy error
            // (≤ (ω Δt)²/8 in energy → ≤ (3/5)·(ω Δt)²/8 in F ∝ E^{3/5}). Sum: (3/32+3/40)(ωΔt)².
            EXPECT_NEAR(I.fmax / H.fmax, 1.0, (3.0 / 32 + 3.0 / 40) * wh * wh);
            // Duration: counting samples resolves an interval to ±Δt; the Verlet trajectory's
            // duration is off by O((ωΔt)²) relative: tolerance Δt + (ωΔt)² t_c.
            EXPECT_NEAR(I.tc, H.tc, dt + wh * wh * H.tc);
            // Rebound speed: no damping, a symplectic integrator; the only energy error left at
            // exit is from the non-smooth switch-on of δ^{3/2} at entry and exit, O((ωΔt)^{5/2});
            // bound it by (ωΔt)².
            EXPECT_NEAR(I.e, 1.0, wh * wh);
        }
    }
}

// The ODE integrator itself reproduces Hertz theory (a check of the reference, not the engine).
TEST(NormalOde, ReproducesHertzTheory) {
    const Geometry g = geometry(false);
    const Hertz H = hertz(estar_same(), g.rstar, g.mstar, 1.0);
    const OdeResult r = normal_ode(estar_same(), g.rstar, g.mstar, 1.0, 1.0);
    // Exact Beta-function duration vs RK4 at h = t_c/2e5 with linear exit interpolation: the
    // exit is resolved to ~(h/t_c)² ≈ 1e-10; allow 1e-6 for the δ^{1/4}, δ^{3/2} endpoint terms.
    EXPECT_NEAR(r.tc / H.tc, 1.0, 1e-6);
    // And the closed form written with 2.868 agrees with the δmax form to its 4 digits.
    const double tc_2868 =
        2.868 * std::pow(g.mstar * g.mstar / (g.rstar * estar_same() * estar_same() * 1.0), 0.2);
    EXPECT_NEAR(tc_2868 / H.tc, 1.0, 5e-4);
    EXPECT_NEAR(r.e, 1.0, 1e-9);
    EXPECT_NEAR(r.fmax / H.fmax, 1.0, 1e-9);
}

// Test 2. Restitution over e_in × speed, both geometries.
TEST(Restitution, EngineMatchesOdeAndIsSpeedIndependent) {
    const double es = estar_same();
    double worst_vs_ode = 0;
    for (bool plane : {false, true}) {
        const Geometry g = geometry(plane);
        for (double e_in : {0.1, 0.3, 0.5, 0.7, 0.9, 0.95}) {
            const double le = std::log(e_in);
            double e_first = -1;
            for (double v : {0.1, 1.0, 10.0}) {
                const Hertz H = hertz(es, g.rstar, g.mstar, v);
                const double dt = H.tc / 250;
                const double wh = H.omega_max * dt;
                const Impact I = run_impact(plane, v, dt, PairInput{e_in, 0.0, 0.0});
                const OdeResult r = normal_ode(es, g.rstar, g.mstar, e_in, v);
                std::printf(
                    "[restitution %s e_in=%.2f v=%5.1f] e_ode=%.5f e_engine=%.5f "
                    "(engine-ode %+.2e, engine-input %+.4f)  t_c/Δt err %+.2f\n",
                    plane ? "plane " : "sphere", e_in, v, r.e, I.e, I.e - r.e, I.e - e_in,
                    (I.tc - r.tc) / dt);
                // Tolerance on ln e, derived for damping with the half-step velocity v_{n+1/2} (the
                // engine now uses the predicted full-step one, second order, so this first-order
                // bound is an upper bound): a lag τ = Δt/2, i.e. F_d(t) ≈ −γ v(t) + γ τ v'(t),
                // which acts as a mass change m* → m* − γτ and raises the damping ratio by ζ ω τ.
                // With ln e = −π ζ/sqrt(1−ζ²) this moves ln e by (ln²e/π) sqrt(1 + ln²e/π²) ω τ. We
                // take ω = ω_max (≥ the mean contact frequency) and τ = Δt (a factor 2 for the
                // Hertz non-linearity), plus the second-order Verlet error (ωΔt)².
                const double tol =
                    le * le / std::numbers::pi *
                        std::sqrt(1 + le * le / (std::numbers::pi * std::numbers::pi)) * wh +
                    wh * wh;
                EXPECT_NEAR(std::log(I.e), std::log(r.e), tol)
                    << (plane ? "plane" : "sphere") << " e_in=" << e_in << " v=" << v;
                // Contact duration vs the ODE: ±Δt sampling, (ωΔt)² t_c integration error and
                // the damping lag's period change ζωτ·t_c (same bound as above, relative).
                EXPECT_NEAR(I.tc, r.tc, dt + (wh * wh + tol) * r.tc);
                worst_vs_ode = std::max(worst_vs_ode, std::abs(I.e - r.e));
                // Speed independence (exact for the ODE: Hertz + γ ∝ δ^{1/4} has no intrinsic
                // speed scale): the ODE's e at different speeds agree to its own accuracy.
                if (e_first < 0) e_first = r.e;
                EXPECT_NEAR(r.e, e_first, 1e-6);
            }
        }
    }
    std::printf("[restitution] worst |e_engine - e_ode| = %.2e\n", worst_vs_ode);
}

// Convergence of the damped contact in Δt (engine/README.md, "Integrator"). Restitution of
// sphere–plane and sphere–sphere impacts at 1 m/s against the RK4 ODE, e = 0.01 … 0.9, at
// Δt/T_R = 0.3, 0.15 and 0.075 (12 to 50 steps per contact). Each error is averaged over 8 entry
// phases (first touch at k/8 of a step): a contact switches on and off within a step, and the
// phase-dependent part of that is noise to the Δt dependence, not part of it.
// Order: a second-order scheme has err(h) = C h² (1 + ρ(h)) with a next-order part ρ; allowing
// |ρ| ≤ 1/4 at the coarser step (so ≤ 1/8 at the finer), err(h/2)/err(h) ≤ (1/4)(9/8)/(3/4)
// = 0.375, where a first-order scheme gives 1/2. The phase averages carry a sampling error: 3
// standard errors of each are added.
TEST(Restitution, DampedContactConvergesAtSecondOrder) {
    const double es = estar_same(), v = 1.0;
    const double tr = bb::engine::rayleigh_time(kR, Material{"glass", kRho, kE, kNu});
    const double ratios[] = {0.3, 0.15, 0.075};
    constexpr int kPhases = 8;
    for (bool plane : {true, false}) {
        const Geometry g = geometry(plane);
        for (double e_in : {0.01, 0.05, 0.2, 0.5, 0.9}) {
            const OdeResult r = normal_ode(es, g.rstar, g.mstar, e_in, v);
            double mean[3], se[3];
            for (int k = 0; k < 3; ++k) {
                double s1 = 0, s2 = 0;
                for (int ph = 0; ph < kPhases; ++ph) {
                    const Impact I = run_impact(plane, v, ratios[k] * tr, PairInput{e_in, 0.0, 0.0},
                                                0, 0, (ph + 0.5) / kPhases);
                    const double err = I.e - r.e;  // absolute: in units of the impact speed
                    s1 += err;
                    s2 += err * err;
                }
                mean[k] = s1 / kPhases;
                const double var = std::max(0.0, s2 / kPhases - mean[k] * mean[k]);
                se[k] = std::sqrt(var / (kPhases - 1));
            }
            std::printf(
                "[order %-5s e=%.2f] e_ode %.4f; e_engine − e_ode at Δt/T_R 0.3 %+.2e, "
                "0.15 %+.2e, 0.075 %+.2e (relative %+.2f %%, %+.2f %%, %+.3f %%)\n",
                plane ? "plane" : "pair", e_in, r.e, mean[0], mean[1], mean[2], 100 * mean[0] / r.e,
                100 * mean[1] / r.e, 100 * mean[2] / r.e);
            for (int k = 0; k < 2; ++k)
                EXPECT_LE(std::abs(mean[k + 1]),
                          0.375 * std::abs(mean[k]) + 3 * (0.375 * se[k] + se[k + 1]))
                    << (plane ? "plane" : "pair") << " e=" << e_in << " Δt/T_R " << ratios[k + 1];
        }
    }
}
