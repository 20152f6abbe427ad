// Conservation laws: energy (elastic, frictionless gas in a closed box), linear and angular
// momentum in frictional particle–particle impacts, and the energy-ledger closure of a dissipative
// scene with its booking by contact class.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>

#include "engine_test_util.hpp"

using namespace bbtest;

namespace {

// Closed box of six planes [0, L]^3.
void add_box_planes(Simulation& sim, double L, int mat_floor, int mat_side) {
    sim.add_plane(Vec3{0, 0, 0}, Vec3{0, 0, 1}, mat_floor, "floor");
    sim.add_plane(Vec3{0, 0, L}, Vec3{0, 0, -1}, mat_side, "side");
    sim.add_plane(Vec3{0, 0, 0}, Vec3{1, 0, 0}, mat_side, "side");
    sim.add_plane(Vec3{L, 0, 0}, Vec3{-1, 0, 0}, mat_side, "side");
    sim.add_plane(Vec3{0, 0, 0}, Vec3{0, 1, 0}, mat_side, "side");
    sim.add_plane(Vec3{0, L, 0}, Vec3{0, -1, 0}, mat_side, "side");
}

}  // namespace

// Test 3. e = 1, μ = 0: E_k + E_p + E_s constant over 10^5 steps.
TEST(EnergyConservation, ElasticGasInClosedBox) {
    MaterialTable mt;
    const int m = mt.add(Material{"glass", kRho, kE, kNu});
    mt.set_pair(m, m, PairInput{1.0, 0.0, 0.0});
    SimulationConfig cfg;
    const double vmax = 1.0;
    // Fastest possible impact: every sphere's energy into one pair, sphere–plane geometry (the
    // stiffest, largest ω_max for given speed goes with the largest m*): bound v ≤ 2 vmax + fall.
    const double vimp = 2 * vmax + std::sqrt(2 * 9.81 * 0.06);
    const Hertz H = hertz(estar_same(), kR, sphere_mass(kR), vimp);
    cfg.dt = H.tc / 60;
    const double wh = H.omega_max * cfg.dt;
    cfg.ledger = true;  // E_s
    cfg.threads = 1;
    cfg.skin = 1e-3;
    Simulation sim(mt, cfg);
    const double L = 0.06;
    add_box_planes(sim, L, m, m);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> U(-1, 1);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k) {
                Vec3 v{U(rng), U(rng), U(rng)};
                v = v * (vmax / std::sqrt(3.0));
                sim.add_particle(Vec3{0.01 + 0.02 * i, 0.01 + 0.02 * j, 0.01 + 0.02 * k}, kR, m, 0,
                                 v);
            }
    sim.step(1);
    const double e0 = sim.kinetic_energy() + sim.potential_energy() + sim.ledger().elastic;
    double ek_max = 0, worst = 0;
    long long collisions = 0, prev_contacts = 0;
    const long nsteps = 100000;
    for (long s = 0; s < nsteps; ++s) {
        sim.step(1);
        const double ek = sim.kinetic_energy();
        ek_max = std::max(ek_max, ek);
        const double e = ek + sim.potential_energy() + sim.ledger().elastic;
        worst = std::max(worst, std::abs(e - e0));
        const long long c = sim.stats().contacts;
        if (c > prev_contacts) collisions += c - prev_contacts;
        prev_contacts = c;
    }
    const double e1 = sim.kinetic_energy() + sim.potential_energy() + sim.ledger().elastic;
    std::printf(
        "[energy] %ld steps, ~%lld contacts begun, ω_maxΔt = %.3f, max |E-E0|/E0 = %.2e, "
        "end drift %.2e\n",
        nsteps, collisions, wh, worst / e0, (e1 - e0) / e0);
    EXPECT_GT(collisions, 200);  // the scene really collides
    // Velocity Verlet is symplectic: the energy error of a contact in progress is the shadow-energy
    // offset, ≤ (ωΔt)²/8 of the energy in that contact, and the energy in all contacts together is
    // ≤ E_k,max. The non-smooth switch-on of δ^{3/2} adds per contact ≤ (ωΔt)^{5/2}·E_contact of
    // systematic error (see ElasticImpact); summed over all contacts begun, each carrying at most
    // the mean kinetic energy per particle times 2 (a pair), for a random-sign sum sqrt(N) of them.
    const double per = 2 * ek_max / 27 * std::pow(wh, 2.5);
    const double bound = wh * wh / 8 * ek_max + std::sqrt(static_cast<double>(collisions)) * per;
    EXPECT_LE(worst, bound) << "bound " << bound / e0 << " of E0";
}

// Test 4. Linear momentum exact, angular momentum about the origin exact to round-off, with
// friction on (head-on and oblique, spinning).
TEST(MomentumConservation, FrictionalParticleImpacts) {
    for (int oblique = 0; oblique < 2; ++oblique) {
        MaterialTable mt;
        const int m = mt.add(Material{"glass", kRho, kE, kNu});
        const int m2 = mt.add(Material{"steel", 7800, 2e9, 0.3});
        mt.set_pair(m, m, PairInput{0.5, 0.5, 0.0});
        mt.set_pair(m, m2, PairInput{0.4, 0.3, 0.0});
        mt.set_pair(m2, m2, PairInput{0.5, 0.5, 0.0});
        SimulationConfig cfg;
        cfg.gravity = Vec3{0, 0, 0};
        cfg.dt = 2e-7;
        cfg.threads = 1;
        cfg.skin = 1e-4;
        Simulation sim(mt, cfg);
        const double r1 = kR, r2 = 0.7 * kR;
        const double b = oblique ? 0.6 * (r1 + r2) : 0.0;  // impact parameter
        sim.add_particle(Vec3{0.0, b, 0.001}, r1, m, 0, Vec3{1.0, 0, 0}, Vec3{30, -20, 50});
        // Start 20 µm short of touching along x.
        const double dyz = std::sqrt(b * b + 0.09 * b * b);
        const double x0 = std::sqrt((r1 + r2) * (r1 + r2) - dyz * dyz) + 2e-5;
        sim.add_particle(Vec3{x0, 0, 0.001 + 0.3 * b}, r2, m2, 0, Vec3{-0.5, 0.1, 0},
                         Vec3{-10, 40, 0});
        auto momenta = [&](Vec3& P, Vec3& Lm) {
            const auto& p = sim.particles();
            P = Vec3{};
            Lm = Vec3{};
            for (size_t k = 0; k < p.size(); ++k) {
                P += p.mass[k] * p.vel[k];
                Lm += p.mass[k] * cross(p.pos[k], p.vel[k]) + p.omega[k] * (1.0 / p.inv_inertia[k]);
            }
        };
        Vec3 P0, L0;
        momenta(P0, L0);
        const double pscale = sphere_mass(r1) * 1.0 + sphere_mass(r2, 7800) * 0.5;
        const double lscale = pscale * (r1 + r2 + b) + 0.4 * sphere_mass(r1) * r1 * r1 * 60;
        double fmax = 0;
        const long nsteps = 6000;
        for (long s = 0; s < nsteps; ++s) {
            sim.step(1);
            fmax = std::max(fmax, norm(sim.particles().force[0]));
            fmax = std::max(fmax, norm(sim.particles().force[1]));
        }
        Vec3 P1, L1;
        momenta(P1, L1);
        const double dp = norm(P1 - P0), dl = norm(L1 - L0);
        std::printf("[momentum %s] |ΔP|/P = %.1e, |ΔL|/L = %.1e, peak force %.1f N\n",
                    oblique ? "oblique" : "head-on", dp / pscale, dl / lscale, fmax);
        ASSERT_GT(fmax, 1.0);  // they did collide
        // Friction changed the spins (both cases: the initial spins give tangential slip).
        ASSERT_GT(norm(sim.particles().omega[slot_of(sim, 0)] - Vec3{30, -20, 50}), 1.0);
        // Pair forces are applied as +F and −F; each step adds ±F·Δt/2 twice to the two momenta,
        // so the sum changes only by round-off: ≤ a few ε per step of the momentum scale,
        // random-walk accumulated: 4 ε sqrt(N) (linear accumulation N ε as a hard bound).
        const double eps = std::numeric_limits<double>::epsilon();
        EXPECT_LE(dp, 4 * eps * nsteps * pscale);
        // Orbital torque (x_i − x_j) × F = r n × F_t cancels the spin torques −(l_i + l_j) n × F_t
        // exactly since l_i + l_j = R_i + R_j − δ = r; drift keeps x × v unchanged. Round-off only.
        EXPECT_LE(dl, 4 * eps * nsteps * lscale);
    }
}

namespace {

// ~100 spheres dropped into a box whose floor shares the particle material (class "floor") and
// whose side walls are perfectly elastic and frictionless (class "side": must book exactly zero).
std::unique_ptr<Simulation> drop_scene(const PairInput& pp, double& wh, double& e0) {
    MaterialTable mt;
    const int m = mt.add(Material{"glass", kRho, kE, kNu});
    const int mside = mt.add(Material{"glass-side", kRho, kE, kNu});
    mt.set_pair(m, m, pp);
    mt.set_pair(m, mside, PairInput{1.0, 0.0, 0.0});
    mt.set_pair(mside, mside, PairInput{1.0, 0.0, 0.0});
    SimulationConfig cfg;
    const double L = 0.08;
    const double vimp = std::sqrt(2 * 9.81 * L);
    const Hertz H = hertz(estar_same(), kR, sphere_mass(kR), vimp);
    cfg.dt = H.tc / 60;
    wh = H.omega_max * cfg.dt;
    cfg.ledger = true;
    cfg.threads = 1;
    cfg.skin = 1e-3;
    auto sim = std::make_unique<Simulation>(mt, cfg);
    sim->add_plane(Vec3{0, 0, 0}, Vec3{0, 0, 1}, m, "floor");
    sim->add_plane(Vec3{0, 0, 0}, Vec3{1, 0, 0}, mside, "side");
    sim->add_plane(Vec3{L, 0, 0}, Vec3{-1, 0, 0}, mside, "side");
    sim->add_plane(Vec3{0, 0, 0}, Vec3{0, 1, 0}, mside, "side");
    sim->add_plane(Vec3{0, L, 0}, Vec3{0, -1, 0}, mside, "side");
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> U(-1, 1);
    for (int i = 0; i < 5; ++i)
        for (int j = 0; j < 5; ++j)
            for (int k = 0; k < 4; ++k)
                sim->add_particle(Vec3{0.008 + 0.016 * i + 0.002 * U(rng),
                                       0.008 + 0.016 * j + 0.002 * U(rng), 0.01 + 0.014 * k},
                                  kR * (1 + 0.05 * U(rng)), m, 0,
                                  Vec3{0.3 * U(rng), 0.3 * U(rng), 0}, Vec3{20 * U(rng), 0, 0});
    e0 = sim->kinetic_energy() + sim->potential_energy();
    sim->step(20000);
    return sim;
}

}  // namespace

// Normal damping and rolling friction only (μ_s = 0): the closure converges at first order.
TEST(EnergyLedger, NormalDampingAndRollingClose) {
    double wh, e0;
    const auto simp = drop_scene(PairInput{0.5, 0.0, 0.05}, wh, e0);
    const Simulation& sim = *simp;
    const auto& led = sim.ledger();
    const double ed = led.dissipated_total();
    const double closure =
        sim.potential_energy() + sim.kinetic_energy() + ed + led.removed() + led.elastic - e0;
    std::printf("[ledger mu=0] closure %.2e of E_d (E_d = %.2f E0), ω_maxΔt = %.3f\n", closure / ed,
                ed / e0, wh);
    EXPECT_GT(ed, 0.3 * e0);
    EXPECT_GT(led.rolling[0], 0.0);
    EXPECT_EQ(led.tangential[0], 0.0);
    // Same bound as below: (ωΔt/2) E_d + (ωΔt)²/8 E_0.
    EXPECT_LE(std::abs(closure), 0.5 * wh * ed + wh * wh / 8 * e0);
}

// Test 10. Ledger closure on a dissipative scene (e = 0.5, μ = 0.5, μ_r = 0.05); booking by class.
TEST(EnergyLedger, ClosesAndBooksByClass) {
    double wh, e0;
    const auto simp = drop_scene(PairInput{0.5, 0.5, 0.05}, wh, e0);
    const Simulation& sim = *simp;
    const auto& led = sim.ledger();
    const double ek = sim.kinetic_energy(), ep = sim.potential_energy();
    const double ed = led.dissipated_total();
    const double closure = ep + ek + ed + led.removed() + led.elastic - e0;
    std::printf(
        "[ledger] E0 = %.4e J: Ep %.4e Ek %.3e Ed %.4e Es %.2e; closure %.2e of E_d, "
        "ω_maxΔt = %.3f\n",
        e0, ep, ek, ed, led.elastic, closure / ed, wh);
    for (size_t c = 0; c < led.class_names.size(); ++c)
        std::printf("[ledger]   %-18s normal %.4e tangential %.4e rolling %.4e\n",
                    led.class_names[c].c_str(), led.normal[c], led.tangential[c], led.rolling[c]);
    ASSERT_EQ(led.class_names.size(), 3u);
    ASSERT_EQ(led.class_names[1], "floor");
    ASSERT_EQ(led.class_names[2], "side");
    EXPECT_GT(ed, 0.3 * e0);  // a real dissipative scene
    // Engine bug found by this test, now fixed (contact.hpp books the spring energy at
    // S_t(δ_prev)): this closure failed (measured 9 % of E_d against a bound of 3.5 %) and does not
    // converge with Δt → 0 when friction is on. With e = 1, μ = 0.5 (only Coulomb slip
    // dissipates) the closure error / E_d is 13 %, 8.5 %, 5.9 %, 4.1 % at t_c/Δt = 60, 120, 240,
    // 960; with μ = 0 (normal damping only, see NormalDampingOnlyCloses) it is 0.9 % at 60 and
    // 0.23 % at 240, first order as derived below. Diagnosis: hertz_mindlin<true> books
    // u_before = ½ S_t(δ_now) |ξ|², with the stiffness of the *current* overlap, while the
    // elastic energy E_s booked at the previous step was ½ S_t(δ_prev) |ξ|²: the change
    // ½ (S_t(δ_now) − S_t(δ_prev)) |ξ|² of E_s at fixed ξ (the incremental Mindlin spring is not
    // conservative when S_t varies) appears in E_s but in no dissipation class, and the ½ S_t|ξ|²
    // left when a contact ends is dropped unbooked too.
    //
    // Closure. The ledger books damping per step as γ v² Δt with the velocity at the end of the
    // step (predicted), a one-sided rule, while the integrator's energy change uses the trapezoid
    // of the end-step forces: they differ by at most (Δt/2)·∫ F_d a dt, relative O(ωΔt/2) of the
    // energy dissipated. Add the symplectic shadow-energy offset (ωΔt)²/8 of E_0.
    EXPECT_LE(std::abs(closure), 0.5 * wh * ed + wh * wh / 8 * e0);
    // Booking by class: elastic frictionless side walls dissipate exactly nothing.
    EXPECT_EQ(led.dissipated(2), 0.0);
    EXPECT_GT(led.normal[0], 0.0);
    EXPECT_GT(led.tangential[0], 0.0);
    EXPECT_GT(led.rolling[0], 0.0);
    EXPECT_GT(led.normal[1], 0.0);
    for (size_t c = 0; c < 3; ++c) {
        // Each mechanism dissipates (≥ 0) up to round-off of its own sum.
        EXPECT_GE(led.normal[c], 0.0);
        EXPECT_GE(led.tangential[c], -1e-12 * e0);
        EXPECT_GE(led.rolling[c], -1e-12 * e0);
    }
}

// A single sphere bouncing on the floor books everything in the floor class, nothing in
// particle–particle; the normal dissipation of the first bounce is (1 − e²) of its KE.
TEST(EnergyLedger, SingleBounceGoesToFloorClass) {
    MaterialTable mt;
    const int m = mt.add(Material{"glass", kRho, kE, kNu});
    mt.set_pair(m, m, PairInput{0.5, 0.5, 0.0});
    SimulationConfig cfg;
    const double v = 1.0;
    const Hertz H = hertz(estar_same(), kR, sphere_mass(kR), v);
    cfg.dt = H.tc / 250.37;
    const double wh = H.omega_max * cfg.dt;
    cfg.gravity = Vec3{0, 0, 0};
    cfg.ledger = true;
    cfg.threads = 1;
    Simulation sim(mt, cfg);
    sim.add_plane(Vec3{0, 0, 0}, Vec3{0, 0, 1}, m, "floor");
    sim.add_particle(Vec3{0, 0, kR + 1e-5}, kR, m, 0, Vec3{0, 0, -v});
    sim.step(static_cast<long long>(1e-5 / (v * cfg.dt)) + 600);
    const auto& led = sim.ledger();
    const double ke0 = 0.5 * sphere_mass(kR) * v * v;
    const double e = sim.particles().vel[0].z / v;
    EXPECT_EQ(led.dissipated(0), 0.0);
    EXPECT_EQ(led.tangential[1], 0.0);  // head-on: no tangential motion
    // Booked normal dissipation vs the kinetic energy actually lost, O(ωΔt/2) relative (above).
    EXPECT_NEAR(led.normal[1], ke0 * (1 - e * e), 0.5 * wh * ke0 * (1 - e * e));
    std::printf("[ledger single bounce] booked/lost = %.5f\n", led.normal[1] / (ke0 * (1 - e * e)));
}
