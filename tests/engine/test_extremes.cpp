// Numerical stability at the edges of the study and past them: the stiffest pair of the paper,
// a Δt sweep across the Rayleigh limit (and a forced run past the contact's stability limit), the
// 8:1 mass ratio of the 8/16 mm mixes, restitution near 1 and near 0, frictionless contacts and
// impact speeds far above the paper's 4.7 m/s. References are the Hertz closed forms and the RK4
// ODE of engine_test_util.hpp; material constants are the paper's Table 1.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "engine_test_util.hpp"
#include "io/error.hpp"

using namespace bbtest;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kG = 9.81;

// Table 1: particles and flume.
const Material kGrain{"grain", 2650, 50e9, 0.12};
const Material kFlume{"flume", 2800, 71e9, 0.2};
const PairInput kGrainGrain{0.5, 0.7, 0.06};
const PairInput kGrainFlume{0.5, 0.364, 0.01};

// E* written from engine/README.md, "Contact law" (not the engine's function).
double estar(const Material& a, const Material& b) {
    return 1.0 / ((1 - a.poisson * a.poisson) / a.young + (1 - b.poisson * b.poisson) / b.young);
}
double mass_of(double r, const Material& m) { return sphere_mass(r, m.density); }
// T_R = π R sqrt(ρ/G) / (0.1631 ν + 0.8766), G = E / (2(1+ν)) (engine/README.md, "Contact law").
double rayleigh(double r, const Material& m) {
    const double g = m.young / (2 * (1 + m.poisson));
    return kPi * r * std::sqrt(m.density / g) / (0.1631 * m.poisson + 0.8766);
}

// Tolerance on ln e of the engine against the ODE (generalises the bound of test_impact.cpp to
// strong damping). Derived for damping with the half-step velocity, a lag τ = Δt/2 that acts as a
// mass change m* → m* − γτ and so raises the damping ratio: ζ → ζ(1 + ζωτ); the engine now damps
// with the predicted full-step velocity (second order: Restitution.DampedContactConverges...), so
// this first-order bound is an upper bound of its error. We take τ = Δt (a
// factor 2 for the Hertz non-linearity) and ω = ω_max. The equivalent ratio of a restitution is
// ζ = a/sqrt(1+a²), a = −ln e/π (the linear oscillator's ln e = −πζ/sqrt(1−ζ²)); the shift of
// ln e is evaluated exactly through that relation, not linearised, because dln e/dζ blows up as
// ζ → 1 (e → 0). Plus the second-order Verlet error (ωΔt)².
double lne_tol(double e_ode, double wdt) {
    const double a = -std::log(e_ode) / kPi;
    const double z = a / std::sqrt(1 + a * a);
    const double zh = z * (1 + z * wdt);
    if (zh >= 1) return std::numeric_limits<double>::infinity();
    const double lne_hi = -kPi * zh / std::sqrt(1 - zh * zh);
    return std::abs(lne_hi - std::log(e_ode)) + wdt * wdt;
}

// Bracket of the sampled maximum overlap ratio δ_max/R_min of one impact. The ODE's δ_max falls
// monotonically as the damping grows, so the damping lag of lne_tol maps into δ_max through the
// ODE run at ln e ± tol (for e = 1 the engine applies no damping at all, so no shift). Then the
// samples: the true peak lies within Δt/2 of a sample, where δ'' = −F/m* = −(2/3) ω_max² δ_max,
// so the sampled peak is low by at most (1/8)(2/3)(ωΔt)² = (1/12)(ωΔt)² relative; and Verlet's
// modified energy (linear oscillator: ½v² + ½ω²x²(1 − (ωΔt)²/4)) lets the turning point
// overshoot by up to (ωΔt)²/8 relative. `extra` adds any further relative term (gravity).
struct Bracket {
    double lo, hi;
};
Bracket overlap_bracket(double es, double rs, double ms, double e_in, double e_ode, double v,
                        double wdt, double rmin, double extra = 0) {
    double dlo, dhi;
    if (e_in >= 1) {
        dlo = dhi = hertz(es, rs, ms, v).dmax;
    } else {
        const double tol = lne_tol(e_ode, wdt);
        const double e_more = std::exp(std::log(e_ode) - tol);
        const double e_less = std::min(1.0, std::exp(std::log(e_ode) + tol));
        dlo = normal_ode(es, rs, ms, e_more, v, 50000).dmax;
        dhi =
            e_less >= 1 ? hertz(es, rs, ms, v).dmax : normal_ode(es, rs, ms, e_less, v, 50000).dmax;
    }
    return {dlo / rmin * (1 - wdt * wdt / 12 - extra), dhi / rmin * (1 + wdt * wdt / 8 + extra)};
}

// One impact of particle a on particle b (b < 0: on the plane z = 0 at rest), steps until the
// contact has begun and ended. n is the unit normal from the partner to a.
struct Shot {
    double v_in = 0, v_out = 0;  // normal relative speed before (towards) and after (apart)
    double ke_in = 0;            // kinetic energy before the step in which contact began
    long contact_steps = 0, steps = 0;
    double overlap_ratio = 0;  // stats().max_overlap_ratio of the simulation so far
    double min_centre = std::numeric_limits<double>::infinity();  // min n·x_a (plane runs)
    bool ended = false, finite = true, threw = false;
    std::string error;
    double e() const { return v_out / v_in; }
};

Shot shoot(Simulation& sim, int64_t a, int64_t b, const Vec3& n, long max_steps) {
    Shot s;
    auto vrel = [&]() {
        const auto& p = sim.particles();
        Vec3 v = p.vel[slot_of(sim, a)];
        if (b >= 0) v = v - p.vel[slot_of(sim, b)];
        return v;
    };
    bool touched = false;
    try {
        for (long k = 0; k < max_steps; ++k) {
            const double vn_before = dot(vrel(), n);
            const double ke_before = sim.kinetic_energy();
            sim.step(1);
            ++s.steps;
            const auto& p = sim.particles();
            for (size_t i = 0; i < p.size(); ++i)
                for (const Vec3* q : {&p.pos[i], &p.vel[i], &p.omega[i]})
                    if (!(std::isfinite(q->x) && std::isfinite(q->y) && std::isfinite(q->z)))
                        s.finite = false;
            const size_t ka = slot_of(sim, a);
            s.min_centre = std::min(s.min_centre, dot(p.pos[ka], n));
            if (norm(p.force[ka]) > 0) {
                if (!touched) {
                    s.v_in = -vn_before;
                    s.ke_in = ke_before;
                }
                touched = true;
                ++s.contact_steps;
            } else if (touched) {
                s.v_out = dot(vrel(), n);
                s.ended = true;
                break;
            }
        }
    } catch (const bb::UserError& e) {
        s.threw = true;
        s.error = e.what();
    }
    s.overlap_ratio = sim.stats().max_overlap_ratio;
    return s;
}

MaterialTable grain_and_flume(const PairInput& gg, const PairInput& gf) {
    MaterialTable mt;
    const int g = mt.add(kGrain);
    const int f = mt.add(kFlume);
    mt.set_pair(g, g, gg);
    mt.set_pair(g, f, gf);
    mt.set_pair(f, f, gf);
    return mt;
}

SimulationConfig config(double dt, const Vec3& gravity) {
    SimulationConfig cfg;
    cfg.dt = dt;
    cfg.gravity = gravity;
    cfg.threads = 1;
    cfg.skin = 2e-4;
    return cfg;
}

// A sphere of radius r (grain) dropped normally onto the flume plane z = 0 at speed v, starting
// `gap` above contact.
struct PlaneShot {
    Shot s;
    double mass;
};
PlaneShot sphere_on_flume(double r, double v, double dt, const Vec3& gravity, const PairInput& pin,
                          double gap, bool force_dt = false, const Vec3& vt = {},
                          const Vec3& w0 = {}) {
    SimulationConfig cfg = config(dt, gravity);
    cfg.force_dt = force_dt;
    Simulation sim(grain_and_flume(kGrainGrain, pin), cfg);
    sim.add_plane(Vec3{0, 0, 0}, Vec3{0, 0, 1}, 1, "flume");
    const int64_t a = sim.add_particle(Vec3{0, 0, r + gap}, r, 0, 0, vt + Vec3{0, 0, -v}, w0);
    PlaneShot out;
    out.s = shoot(sim, a, -1, Vec3{0, 0, 1}, 2000000);
    out.mass = sim.particles().mass[0];
    return out;
}

}  // namespace

// Test 1. The stiffest pair of the paper: a 7 mm grain (E 50 GPa, ν 0.12) on the flume
// (E 71 GPa, ν 0.2) at Δt = 1e-6 under 45° gravity, at 4.7 m/s and 3 × 4.7 m/s.
TEST(ExtremeStiffestPair, SevenMmOnFlumeAtPaperDt) {
    const double r = 0.0035, dt = 1e-6, th = kPi / 4;
    const Vec3 g{kG * std::sin(th), 0, -kG * std::cos(th)};
    const double gn = kG * std::cos(th);
    const double es = estar(kGrain, kFlume), m = mass_of(r, kGrain);
    for (double v : {4.7, 3 * 4.7}) {
        const double gap = 3.5 * v * dt;
        const PlaneShot P = sphere_on_flume(r, v, dt, g, kGrainFlume, gap);
        const Shot& s = P.s;
        ASSERT_TRUE(s.ended && s.finite && !s.threw) << s.error;
        const Hertz H = hertz(es, r, m, s.v_in);
        const OdeResult ode = normal_ode(es, r, m, 0.5, s.v_in);
        const double wdt = H.omega_max * dt;
        const double N = ode.tc / dt;
        // Gravity's normal part acts for at most t_c + 2Δt between the two velocity samples and
        // only lowers the rebound: |Δ ln e| ≤ g_n (t_c + 2Δt) / (e v_in).
        const double tol = lne_tol(ode.e, wdt) + gn * (ode.tc + 2 * dt) / (ode.e * s.v_in);
        // Elastic twin (e = 1, same scene) for the Hertz δ_max/R. Gravity's normal load adds
        // m g_n δ_max to the energy converted, (2/5)·g_n δ_max/(v²/2) to δ_max (δ_max ∝ E^{2/5}).
        const PlaneShot El = sphere_on_flume(r, v, dt, g, PairInput{1.0, 0.364, 0.01}, gap);
        const double grav_d = 0.8 * gn * H.dmax / (s.v_in * s.v_in);
        const Bracket be = overlap_bracket(es, r, m, 1.0, 1.0, El.s.v_in, wdt, r, grav_d);
        const Bracket bd = overlap_bracket(es, r, m, 0.5, ode.e, s.v_in, wdt, r, grav_d);
        std::printf(
            "[stiffest v=%5.2f] e=%.5f e_ode=%.5f (tol ln e %.3f)  t_c/dt: ode %.2f engine %ld  "
            "omega*dt=%.3f  overlap: elastic %.5f (Hertz %.5f [%.5f,%.5f]) damped %.5f "
            "[%.5f,%.5f]\n",
            v, s.e(), ode.e, tol, N, s.contact_steps, wdt, El.s.overlap_ratio, H.dmax / r, be.lo,
            be.hi, s.overlap_ratio, bd.lo, bd.hi);
        // N = t_c/Δt of the damped ODE: 21.5 at 4.7 m/s, 17.3 at 14.1 m/s (the elastic Hertz
        // t_c gives 19.7 and 15.8; t_c ∝ v^{-1/5}).
        EXPECT_GT(N, 10.0);
        EXPECT_NEAR(std::log(s.e()), std::log(ode.e), tol);
        // Contact duration: ±Δt sampling, (ωΔt)² t_c integration error, damping-lag change.
        EXPECT_NEAR(static_cast<double>(s.contact_steps) * dt, ode.tc,
                    dt + (wdt * wdt + tol) * ode.tc);
        EXPECT_GE(El.s.overlap_ratio, be.lo);
        EXPECT_LE(El.s.overlap_ratio, be.hi);
        EXPECT_GE(s.overlap_ratio, bd.lo);
        EXPECT_LE(s.overlap_ratio, bd.hi);
        EXPECT_TRUE(El.s.finite && El.s.ended);
    }
}

// Test 2. Δt across the Rayleigh limit: a 7 mm grain bouncing on the flume (e = 0.5) from 1 m/s.
TEST(ExtremeTimeStep, SweepBelowRayleighLimitIsStable) {
    const double r = 0.0035, tr = rayleigh(r, kGrain);
    const double es = estar(kGrain, kFlume), m = mass_of(r, kGrain);
    const double e_ode = normal_ode(es, r, m, 0.5, 1.0).e;  // speed independent (test_impact)
    for (double ratio : {0.1, 0.3, 0.6, 0.9}) {
        const double dt = ratio * tr;
        Simulation sim(grain_and_flume(kGrainGrain, kGrainFlume), config(dt, Vec3{0, 0, -kG}));
        sim.add_plane(Vec3{0, 0, 0}, Vec3{0, 0, 1}, 1, "flume");
        const int64_t a = sim.add_particle(Vec3{0, 0, r + 3.5 * dt}, r, 0, 0, Vec3{0, 0, -1});
        EXPECT_NEAR(sim.dt_over_rayleigh(), ratio, 1e-12);
        std::vector<Shot> shots;
        for (int k = 0; k < 4; ++k) {
            shots.push_back(shoot(sim, a, -1, Vec3{0, 0, 1}, 2000000));
            ASSERT_TRUE(shots.back().ended && shots.back().finite) << "dt/T_R " << ratio;
        }
        std::printf("[dt/T_R=%.1f dt=%.3g] KE peaks:", ratio, dt);
        for (const Shot& s : shots) std::printf(" %.4e", s.ke_in);
        std::printf("\n");
        for (size_t k = 1; k < shots.size(); ++k) {
            const Shot& prev = shots[k - 1];
            const double v = prev.v_in;
            const double wdt = hertz(es, r, m, v).omega_max * dt;
            EXPECT_LT(shots[k].ke_in, prev.ke_in) << "dt/T_R " << ratio << " bounce " << k;
            // The peak-to-peak ratio is e² of impact k−1: ballistic flight returns the rebound
            // KE at the same height, the pre-contact samples differ in phase by < Δt (relative
            // KE error 2gΔt/v each), gravity during contact lowers e by g(t_c + 2Δt)/(e v).
            const double tc = hertz(es, r, m, v).tc;
            const double tol =
                lne_tol(e_ode, wdt) + kG * (tc + 2 * dt) / (e_ode * v) + 2 * kG * dt / (e_ode * v);
            const double e_meas = std::sqrt(shots[k].ke_in / prev.ke_in);
            std::printf(
                "   impact %zu v=%.4f omega*dt=%.3f t_c/dt=%.1f e(KE)=%.5f e_ode=%.5f tol=%.3f\n",
                k, v, wdt, tc / dt, e_meas, e_ode, tol);
            EXPECT_NEAR(std::log(e_meas), std::log(e_ode), tol);
        }
    }
}

TEST(ExtremeTimeStep, PastRayleighIsRefusedNamingIt) {
    const double r = 0.0035, tr = rayleigh(r, kGrain);
    SimulationConfig cfg = config(1.05 * tr, Vec3{0, 0, -kG});
    ASSERT_EQ(cfg.max_dt_over_rayleigh, 1.0);
    Simulation sim(grain_and_flume(kGrainGrain, kGrainFlume), cfg);
    sim.add_particle(Vec3{0, 0, 1}, r, 0);
    try {
        sim.step(1);
        ADD_FAILURE() << "no UserError for dt = 1.05 T_R";
    } catch (const bb::UserError& e) {
        std::printf("[refused] %s\n", e.what());
        EXPECT_NE(std::string(e.what()).find("Rayleigh"), std::string::npos) << e.what();
    }
}

// Forced far past the contact's stability limit: ω Δt = 3 with ω = sqrt(S_n(δ_max)/m*), the
// linearised Hertz stiffness at impact. Velocity Verlet on a linear spring is unstable for
// ωΔt > 2 (amplification root of λ² − (2 − ω²Δt²)λ + 1: |λ| = 6.85 at ωΔt = 3). The failure must be
// caught: the engine throws UserError (non-finite state), or a rebound speed exceeds its impact
// speed, which a dissipative contact (e = 0.5) can never produce, or a rebound is far from the
// contact's restitution: |e/0.5 − 1| > 25 %, ten times the largest restitution error at e = 0.5 of
// the scheme at Δt/T_R ≤ 0.3 (2.3 %, Restitution.DampedContactConvergesAtSecondOrder). Here t_c
// ≈ 1.3 Δt: an impact is one or two samples, and what it does depends on the depth of its first
// sample (as measured: a first sample deeper than ≈ 0.3 vΔt gains energy; a shallower one is
// over-damped, e = 0.2–0.4, by the damping's full-step velocity predicted across the whole
// contact). So the sphere keeps bouncing under gravity (each flight sets a new entry phase) and
// detection is required within 50 bounces, from eight start phases (first overlap sample at
// (1 − (k + ½)/8) · vΔt).
TEST(ExtremeTimeStep, ForcedPastStabilityLimitIsDetected) {
    const double r = 0.0035, v = 1.0;
    const double es = estar(kGrain, kFlume), m = mass_of(r, kGrain);
    const Hertz H = hertz(es, r, m, v);
    const double dt = 3.0 / H.omega_max;
    std::printf("[forced] dt = %.3g s = %.2f T_R, t_c/dt = %.2f, v dt / delta_max = %.2f\n", dt,
                dt / rayleigh(r, kGrain), H.tc / dt, v * dt / H.dmax);
    for (int k = 0; k < 8; ++k) {
        SimulationConfig cfg = config(dt, Vec3{0, 0, -kG});
        cfg.force_dt = true;
        Simulation sim(grain_and_flume(kGrainGrain, kGrainFlume), cfg);
        sim.add_plane(Vec3{0, 0, 0}, Vec3{0, 0, 1}, 1, "flume");
        const double gap = (k + 0.5) / 8 * v * dt;
        const int64_t a = sim.add_particle(Vec3{0, 0, r + gap}, r, 0, 0, Vec3{0, 0, -v});
        bool caught = false;
        int bounce = 0;
        std::string how;
        for (; bounce < 50 && !caught; ++bounce) {
            const Shot s = shoot(sim, a, -1, Vec3{0, 0, 1}, 2000000);
            char buf[256];
            if (s.threw) {
                caught = true;
                how = "engine threw UserError: " + s.error;
            } else if (s.ended && s.v_out > s.v_in) {
                caught = true;
                std::snprintf(buf, sizeof buf,
                              "energy grew: v_in=%.4f v_out=%.4g (%ld contact steps)", s.v_in,
                              s.v_out, s.contact_steps);
                how = buf;
            } else if (s.ended && std::abs(s.e() / 0.5 - 1) > 0.25) {
                caught = true;
                std::snprintf(buf, sizeof buf,
                              "restitution off: e = %.3f for 0.5 (%ld contact steps)", s.e(),
                              s.contact_steps);
                how = buf;
            } else if (!s.ended) {
                break;  // resting or lost: reported as not caught
            } else {
                std::printf("[forced phase %d bounce %d] v_in=%.4f v_out=%.4f (e = %.3f)\n", k,
                            bounce, s.v_in, s.v_out, s.e());
            }
        }
        std::printf("[forced phase %d] %s at bounce %d: %s\n", k, caught ? "CAUGHT" : "NOT CAUGHT",
                    bounce - 1, how.c_str());
        EXPECT_TRUE(caught) << "phase " << k;
    }
}

// Test 3a. The 8:1 mass ratio at rest: a 16 mm grain on an 8 mm grain on the flume, started at the
// static Hertz overlaps δ_i = (3 F_i / (4 E*_i sqrt(R*_i)))^{2/3} with zero velocity.
TEST(ExtremeMassRatio, SixteenOnEightStackRests) {
    const double rs = 0.004, rb = 0.008, dt = 1e-6;
    const double ms = mass_of(rs, kGrain), mb = mass_of(rb, kGrain);
    const double e1 = estar(kGrain, kFlume), e2 = estar(kGrain, kGrain);
    const double r2 = rs * rb / (rs + rb);
    const double f1 = (ms + mb) * kG, f2 = mb * kG;
    const double d1 = std::pow(3 * f1 / (4 * e1 * std::sqrt(rs)), 2.0 / 3.0);
    const double d2 = std::pow(3 * f2 / (4 * e2 * std::sqrt(r2)), 2.0 / 3.0);
    const double k1 = 1.5 * f1 / d1, k2 = 1.5 * f2 / d2;  // S_n = dF/dδ = (3/2) F/δ
    Simulation sim(grain_and_flume(kGrainGrain, kGrainFlume), config(dt, Vec3{0, 0, -kG}));
    sim.add_plane(Vec3{0, 0, 0}, Vec3{0, 0, 1}, 1, "flume");
    const double zs = rs - d1, zb = zs + rs + rb - d2;
    const int64_t a = sim.add_particle(Vec3{0, 0, zs}, rs, 0);
    const int64_t b = sim.add_particle(Vec3{0, 0, zb}, rb, 0);
    // The run starts with zero contact forces, so the first half kick gives both spheres gΔt/2:
    // perturbation energy E0 = ½ (m_s + m_b)(gΔt/2)². The contacts only dissipate, so (Verlet's
    // modified energy aside, (ωΔt)²/8 relative with ω² = (k1 + k2)/m_s the fastest mode) the
    // convex potential ½ k1 Δδ1² + ½ k2 Δδ2² can never exceed it: |Δδ_i| ≤ v0 sqrt(M/k_i). S_n ∝
    // δ^½ softens the spring on the opening side by at most ½|Δδ|/δ: k_i is taken at δ_i(1 −
    // 2Δ0/δ_i).
    const double v0 = 0.5 * kG * dt, M = ms + mb;
    const double wdt2 = (k1 + k2) / ms * dt * dt;
    const double E0 = 0.5 * M * v0 * v0 * (1 + wdt2 / 8);
    auto bound = [&](double k, double d) {
        const double b0 = std::sqrt(2 * E0 / k);
        return std::sqrt(2 * E0 / (k * std::sqrt(1 - 2 * b0 / d)));
    };
    const double b1 = bound(k1, d1), b2 = bound(k2, d2);
    double worst1 = 0, worst2 = 0, ke_max = 0;
    const long n = 30000;
    for (long s = 0; s < n; ++s) {
        sim.step(1);
        const auto& p = sim.particles();
        const size_t ka = slot_of(sim, a), kb = slot_of(sim, b);
        worst1 = std::max(worst1, std::abs((rs - p.pos[ka].z) - d1));
        worst2 = std::max(worst2, std::abs((rs + rb - (p.pos[kb].z - p.pos[ka].z)) - d2));
        ke_max = std::max(ke_max, sim.kinetic_energy());
        ASSERT_EQ(p.pos[ka].x, 0.0);
        ASSERT_EQ(p.pos[kb].y, 0.0);
        ASSERT_EQ(p.pos[kb].x, 0.0);
    }
    const auto& p = sim.particles();
    const size_t ka = slot_of(sim, a), kb = slot_of(sim, b);
    const double fin1 = (rs - p.pos[ka].z) - d1;
    const double fin2 = (rs + rb - (p.pos[kb].z - p.pos[ka].z)) - d2;
    std::printf(
        "[stack 16/8] static delta1=%.4e delta2=%.4e; max |dev| %.3e (bound %.3e), %.3e (bound "
        "%.3e); after %.0f ms dev %.2e, %.2e; KE max %.3e final %.3e (E0 %.3e)\n",
        d1, d2, worst1, b1, worst2, b2, n * dt * 1e3, fin1, fin2, ke_max, sim.kinetic_energy(), E0);
    EXPECT_LE(worst1, b1);
    EXPECT_LE(worst2, b2);
    EXPECT_LE(ke_max, E0);
    // Dissipation alone must have taken most of it out after 30 ms (≫ the contact periods
    // 2π sqrt(m/k) ≈ 0.1–0.5 ms): no growth, a decay.
    EXPECT_LT(sim.kinetic_energy(), E0);
}

// Test 3b. Head-on 8 mm → 16 mm impact at 4.7 m/s (the 16 mm grain at rest), no gravity.
TEST(ExtremeMassRatio, HeadOnEightOnSixteen) {
    const double rs = 0.004, rb = 0.008, dt = 1e-6, v = 4.7;
    Simulation sim(grain_and_flume(kGrainGrain, kGrainFlume), config(dt, Vec3{}));
    const double gap = 3.5 * v * dt;
    const int64_t a = sim.add_particle(Vec3{-rs - gap, 0, 0}, rs, 0, 0, Vec3{v, 0, 0});
    const int64_t b = sim.add_particle(Vec3{rb, 0, 0}, rb, 0, 0, Vec3{});
    const double ms = sim.particles().mass[slot_of(sim, a)];
    const double mb = sim.particles().mass[slot_of(sim, b)];
    const double p0 = ms * v;
    const Shot s = shoot(sim, a, b, Vec3{-1, 0, 0}, 100000);
    ASSERT_TRUE(s.ended && s.finite);
    const auto& p = sim.particles();
    const Vec3 va = p.vel[slot_of(sim, a)], vb = p.vel[slot_of(sim, b)];
    const Vec3 p1 = ms * va + mb * vb;
    const double mstar = ms * mb / (ms + mb), rstar = rs * rb / (rs + rb);
    const double es = estar(kGrain, kGrain);
    const OdeResult ode = normal_ode(es, rstar, mstar, 0.5, s.v_in);
    const OdeResult ode_small = normal_ode(es, rstar, ms, 0.5, s.v_in);  // the wrong mass
    const Hertz H = hertz(es, rstar, mstar, s.v_in);
    const double wdt = H.omega_max * dt, tol = lne_tol(ode.e, wdt);
    // Momentum: forces are applied as exact ±pairs; each half kick rounds each velocity once
    // (½ ulp, ≤ ε|v|/2) and its increment F/m·h once (≤ ε|Δv|), so over the s.steps steps
    // (two half kicks each) |Δp| ≤ 2·steps·ε·Σ m_i (|v_i| + |Δv_i|) ≤ 4·steps·ε·(m_s + m_b)·v.
    const double ptol = 4.0 * static_cast<double>(s.steps) * kEps * (ms + mb) * v;
    std::printf(
        "[head-on 8->16] m_b/m_s=%.3f |dp|=%.2e (tol %.2e, p=%.4e)  e=%.5f e_ode(m*)=%.5f tol ln e "
        "%.3f  t_c/dt: engine %ld ode(m*) %.2f ode(m_s) %.2f  overlap %.4f\n",
        mb / ms, norm(p1 - Vec3{p0, 0, 0}), ptol, p0, s.e(), ode.e, tol, s.contact_steps,
        ode.tc / dt, ode_small.tc / dt, s.overlap_ratio);
    EXPECT_NEAR(mb / ms, 8.0, 8 * 4 * kEps);
    EXPECT_LE(norm(p1 - Vec3{p0, 0, 0}), ptol);
    EXPECT_NEAR(std::log(s.e()), std::log(ode.e), tol);
    EXPECT_NEAR(static_cast<double>(s.contact_steps) * dt, ode.tc, dt + (wdt * wdt + tol) * ode.tc);
    EXPECT_EQ(va.y, 0.0);
    EXPECT_EQ(vb.z, 0.0);
}

// Test 4. Restitution near 1 and near 0 (β → 0 and β → −1): a 7 mm grain on the flume at 1 m/s,
// no gravity, at the paper's Δt = 1e-6 and at Δt = t_c/1000.
TEST(ExtremeRestitution, NearOneAndNearZero) {
    const double r = 0.0035, v = 1.0;
    const double es = estar(kGrain, kFlume), m = mass_of(r, kGrain);
    const Hertz H = hertz(es, r, m, v);
    for (double e_in : {0.999, 0.01}) {
        const OdeResult ode = normal_ode(es, r, m, e_in, v);
        for (double dt : {1e-6, H.tc / 1000}) {
            const PlaneShot P =
                sphere_on_flume(r, v, dt, Vec3{}, PairInput{e_in, 0.364, 0.01}, 3.5 * v * dt);
            const Shot& s = P.s;
            const double wdt = H.omega_max * dt, tol = lne_tol(ode.e, wdt);
            std::printf(
                "[restitution e_in=%.3f dt=%.3g] e=%.6f e_ode=%.6f (ln e diff %+.2e, tol %.2e) "
                "t_c/dt engine %ld ode %.1f  min centre z/R %.5f overlap %.4e\n",
                e_in, dt, s.e(), ode.e, std::log(s.e()) - std::log(ode.e), tol, s.contact_steps,
                ode.tc / dt, s.min_centre / r, s.overlap_ratio);
            ASSERT_TRUE(s.finite && !s.threw) << s.error;
            // Must not stick: the contact ends (within the ODE duration and its tolerance) and
            // the sphere leaves with a positive normal velocity; must not pass through: the
            // centre stays above the plane and the overlap below R.
            ASSERT_TRUE(s.ended);
            EXPECT_GT(s.v_out, 0.0);
            EXPECT_LE(static_cast<double>(s.contact_steps) * dt,
                      ode.tc + dt + (wdt * wdt + tol) * ode.tc);
            EXPECT_GT(s.min_centre, 0.0);
            EXPECT_LT(s.overlap_ratio, 1.0);
            EXPECT_NEAR(std::log(s.e()), std::log(ode.e), tol);
        }
    }
}

// Test 5a. μ_s = 0, μ_r = 0: an oblique impact on the flume keeps its tangential velocity and
// spin exactly. The Coulomb cap is 0, the kernel scales the trial tangential force by 0, so the
// force is F_n n with n = (0, 0, 1) exactly and the torque cross(n, 0) = 0: not even round-off.
TEST(ExtremeFrictionless, ObliqueImpactKeepsTangentialVelocityAndSpin) {
    const double r = 0.0035, dt = 1e-6;
    const PairInput none{0.5, 0.0, 0.0};
    for (const Vec3 w0 : {Vec3{}, Vec3{0, 50, 0}, Vec3{10, -30, 20}}) {
        const Vec3 vt{2.0, -0.7, 0};
        const PlaneShot P =
            sphere_on_flume(r, 3.0, dt, Vec3{}, none, 3.5 * 3.0 * dt, false, vt, w0);
        ASSERT_TRUE(P.s.ended && P.s.finite);
        // Re-run to read the final state (shoot() keeps only scalars): same scene, same steps.
        SimulationConfig cfg = config(dt, Vec3{});
        Simulation sim(grain_and_flume(kGrainGrain, none), cfg);
        sim.add_plane(Vec3{0, 0, 0}, Vec3{0, 0, 1}, 1, "flume");
        sim.add_particle(Vec3{0, 0, r + 3.5 * 3.0 * dt}, r, 0, 0, vt + Vec3{0, 0, -3.0}, w0);
        sim.step(P.s.steps);
        const Vec3 v1 = sim.particles().vel[0], w1 = sim.particles().omega[0];
        std::printf(
            "[frictionless oblique w0=(%g,%g,%g)] e=%.4f v_t after (%.17g, %.17g) spin (%g, %g, "
            "%g)\n",
            w0.x, w0.y, w0.z, P.s.e(), v1.x, v1.y, w1.x, w1.y, w1.z);
        EXPECT_EQ(v1.x, vt.x);
        EXPECT_EQ(v1.y, vt.y);
        EXPECT_EQ(w1.x, w0.x);
        EXPECT_EQ(w1.y, w0.y);
        EXPECT_EQ(w1.z, w0.z);
    }
}

// Test 5b. μ_s = 0 on a 30° incline (gravity tilted, the flume plane z = 0): the sphere slides at
// exactly g sin θ with no spin. Verlet is exact for a constant force, so v_x = g_x t and
// x = ½ g_x t² up to round-off. Each of the 2N half kicks adds the same increment g_x h (its one
// rounding is a relative ε, common to all) and rounds the sum once (≤ ε/2·|v_N|): |Δv| ≤
// (ε + 2N·ε/2)|v_N| ≤ 3N ε |v_N|. Each of the N drifts rounds x once (≤ ε/2·|x_N|) and carries the
// velocity error: again ≤ 3N ε |x_N|.
TEST(ExtremeFrictionless, SlidesDownThirtyDegreeInclineAtGSinTheta) {
    const double r = 0.0035, dt = 1e-6, th = kPi / 6;
    const Vec3 g{kG * std::sin(th), 0, -kG * std::cos(th)};
    Simulation sim(grain_and_flume(kGrainGrain, PairInput{0.5, 0.0, 0.0}), config(dt, g));
    sim.add_plane(Vec3{0, 0, 0}, Vec3{0, 0, 1}, 1, "flume");
    const double m = mass_of(r, kGrain), es = estar(kGrain, kFlume);
    const double d = std::pow(3 * m * kG * std::cos(th) / (4 * es * std::sqrt(r)), 2.0 / 3.0);
    sim.add_particle(Vec3{0, 0, r - d}, r, 0);
    const long n = 20000;
    sim.step(n);
    const auto& p = sim.particles();
    const double t = static_cast<double>(n) * dt;
    const double vx = g.x * t, x = 0.5 * g.x * t * t;
    std::printf(
        "[incline 30 deg, mu=0] a = %.15f (g sin = %.15f), v_x err %.2e, x err %.2e, spin (%g, %g, "
        "%g), z-R = %.3e (static -%.3e)\n",
        p.vel[0].x / t, g.x, p.vel[0].x - vx, p.pos[0].x - x, p.omega[0].x, p.omega[0].y,
        p.omega[0].z, p.pos[0].z - r, d);
    EXPECT_NEAR(p.vel[0].x, vx, 3.0 * n * kEps * vx);
    EXPECT_NEAR(p.pos[0].x, x, 3.0 * n * kEps * x);
    EXPECT_EQ(p.vel[0].y, 0.0);
    EXPECT_EQ(p.omega[0].x, 0.0);
    EXPECT_EQ(p.omega[0].y, 0.0);
    EXPECT_EQ(p.omega[0].z, 0.0);
    EXPECT_GT(p.pos[0].z, 0.0);  // still resting on the plane, not through it
    EXPECT_LT(p.pos[0].z, r);    // and in contact
}

// Test 6. Far above the paper's speeds: 7 mm grains head-on at relative 20 and 50 m/s, Δt = 1e-6,
// E = 50 GPa (grain–grain: R* = R/2, m* = m/2, the shortest contact of the study's sizes).
TEST(ExtremeSpeed, TwentyAndFiftyMetresPerSecond) {
    const double r = 0.0035, dt = 1e-6;
    const double es = estar(kGrain, kGrain), m = mass_of(r, kGrain);
    for (double v : {20.0, 50.0}) {
        Simulation sim(grain_and_flume(kGrainGrain, kGrainFlume), config(dt, Vec3{}));
        const double gap = 3.5 * v * dt;
        const int64_t a = sim.add_particle(Vec3{-r - gap / 2, 0, 0}, r, 0, 0, Vec3{v / 2, 0, 0});
        const int64_t b = sim.add_particle(Vec3{r + gap / 2, 0, 0}, r, 0, 0, Vec3{-v / 2, 0, 0});
        const Shot s = shoot(sim, a, b, Vec3{-1, 0, 0}, 100000);
        ASSERT_TRUE(s.ended && s.finite && !s.threw) << s.error;
        const Hertz H = hertz(es, r / 2, m / 2, s.v_in);
        const OdeResult ode = normal_ode(es, r / 2, m / 2, 0.5, s.v_in);
        const double wdt = H.omega_max * dt, tol = lne_tol(ode.e, wdt);
        const Bracket bd = overlap_bracket(es, r / 2, m / 2, 0.5, ode.e, s.v_in, wdt, r);
        std::printf(
            "[speed %.0f m/s] e=%.5f e_ode=%.5f (tol ln e %.3f) t_c/dt: ode %.2f engine %ld  "
            "omega*dt=%.3f  overlap %.5f [%.5f, %.5f], Hertz elastic delta_max/R %.5f\n",
            v, s.e(), ode.e, tol, ode.tc / dt, s.contact_steps, wdt, s.overlap_ratio, bd.lo, bd.hi,
            H.dmax / r);
        EXPECT_GT(ode.tc / dt, 10.0);  // damped ODE: 15.0 at 20 m/s, 12.5 at 50 m/s
        EXPECT_NEAR(std::log(s.e()), std::log(ode.e), tol);
        EXPECT_NEAR(static_cast<double>(s.contact_steps) * dt, ode.tc,
                    dt + (wdt * wdt + tol) * ode.tc);
        EXPECT_GE(s.overlap_ratio, bd.lo);
        EXPECT_LE(s.overlap_ratio, bd.hi);
        if (v == 20.0) {
            // δ_max/R = 0.0265 (elastic Hertz) ≥ the damped δ_max; with the sampling/Verlet
            // margin (ωΔt)²/8 it stays below 0.05, and so must the measurement.
            EXPECT_LT(H.dmax / r * (1 + wdt * wdt / 8), 0.05);
            EXPECT_LT(s.overlap_ratio, 0.05);
        }
    }
}
