// Moving walls (Simulation::set_wall_velocity): a wall translating rigidly at constant velocity
// against closed forms — a sphere dragged by a plate sliding under it (Coulomb slip, then rolling),
// a sphere struck by a wall arriving from beyond the skin, a wall receding from a sphere, and a
// floor lifting a sphere against gravity (the work the wall does is booked, so the energy
// watchdog stays quiet).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "engine_test_util.hpp"
#include "io/error.hpp"

using namespace bbtest;

namespace {

constexpr double kG = 9.81;
const double kEps = std::numeric_limits<double>::epsilon();

// Static Hertz overlap of a sphere of radius kR resting on a plane of the same material under g.
double resting_overlap() {
    const double k = 4.0 / 3.0 * estar_same() * std::sqrt(kR);
    return std::pow(sphere_mass(kR) * kG / k, 2.0 / 3.0);
}

// G* of two kE/kNu bodies: 1/G* = 2 · 2(2−ν)(1+ν)/E (written from the Mindlin law, not the
// engine).
double gstar_same() { return 1.0 / (2 * 2 * (2 - kNu) * (1 + kNu) / kE); }

}  // namespace

// A sphere rests on a plate (static overlap, no transient) that starts sliding along x at V.
// Closed form (m v' = F, I ω' = −l F, Coulomb F = μ m g while the contact point slips):
//   v(t) = μ g t, the slip V − v − l|ω| falls at μ g (1 + l²/(2R²/5)) until it vanishes, and
//   the sphere then rolls at v_f = V / (1 + l²/(2R²/5)) (= 2V/7 for l = R), reached at
//   t_s = v_f/(μ g); the wall's work is W = Σ F·V Δt = V · m v_f (V is constant, so W is V times
//   the impulse) = the kinetic energy m v_f² (1 + l²/(2R²/5))/2 + the slip dissipation.
TEST(MovingWall, SlidingPlateDragsASphereUntilItRolls) {
    const double mu = 0.3, V = 0.1;
    SimulationConfig cfg;
    cfg.dt = 1e-6;
    cfg.gravity = Vec3{0, 0, -kG};
    cfg.threads = 1;
    cfg.ledger = true;
    Simulation sim(glass(PairInput{0.5, mu, 0.0}), cfg);
    const int plate = sim.add_plane(Vec3{0, 0, 0}, Vec3{0, 0, 1}, 0, "plate");
    const double delta = resting_overlap();
    const double m = sphere_mass(kR), l = kR - 0.5 * delta;
    sim.add_particle(Vec3{0, 0, kR - delta}, kR, 0);
    // The first half kick has no contact force yet (−g Δt/2): let that tiny normal oscillation
    // decay (e = 0.5 halves it every half period: 60 half periods leave 2^-60).
    const double omega_n = std::sqrt(2 * estar_same() * std::sqrt(kR * delta) / m);
    sim.step(static_cast<long long>(60 * M_PI / omega_n / cfg.dt));
    const double e0 = sim.kinetic_energy() + sim.potential_energy() + sim.ledger().elastic;
    sim.set_wall_velocity(plate, Vec3{V, 0, 0});
    const double k_rot = 1 + l * l / (0.4 * kR * kR);
    const double vf = V / k_rot, ts = vf / (mu * kG);
    // Mid-slide: two samples a third and two thirds into the slip phase.
    const auto n_s = static_cast<long long>(ts / cfg.dt);
    sim.step(n_s / 3);
    const double v1 = sim.particles().vel[0].x;
    sim.step(n_s / 3);
    const double v2 = sim.particles().vel[0].x;
    const double a = (v2 - v1) / (static_cast<double>(n_s / 3) * cfg.dt);
    // Then 20 ms more: the stick-phase tangential oscillation (frequency ω_t = sqrt(S_t/m_eff),
    // m_eff = m/k_rot) decays with the damping ratio ζ_t below.
    const long long n_more = static_cast<long long>(0.02 / cfg.dt);
    sim.step(n_s - 2 * (n_s / 3) + n_more);
    const auto& p = sim.particles();
    const double v_end = p.vel[0].x, w_end = p.omega[0].y;
    const auto& led = sim.ledger();
    std::printf(
        "[moving plate] a = %.9f (μg %.9f); v_end = %.9f (V/(1+l²/0.4R²) %.9f); slip %.2e; "
        "W = %.6e J (V m v_end %.6e); E_d,t %.4e\n",
        a, mu * kG, v_end, vf, V - v_end + l * w_end, led.wall_work, V * m * v_end,
        led.tangential[1]);
    // While sliding the Coulomb force is μ F_n = μ m g exactly (no normal motion, the force is
    // along −v_t), and Verlet integrates a constant force exactly: round-off only, ≤ ε v2 per
    // step of the n_s/3 steps between the samples, relative to v2 − v1.
    EXPECT_NEAR(a, mu * kG, static_cast<double>(n_s / 3) * kEps * v2 / (v2 - v1) * mu * kG);
    // Rolling speed: exact from the two impulse balances once the stick oscillation has decayed.
    // Its velocity amplitude starts ≤ μ g/ω_t (the Coulomb force released into the spring) and
    // decays as exp(−ζ_t ω_t t) over the 20 ms; round-off adds ≤ 4ε per step, relative.
    const double st = 8 * gstar_same() * std::sqrt(kR * delta);
    const double omega_t = std::sqrt(st * k_rot / m);
    const double le = std::log(0.5), beta = le / std::sqrt(le * le + M_PI * M_PI);
    const double zeta_t = std::sqrt(5.0 / 6.0) * -beta * std::sqrt(k_rot);  // γ_t/(2√(S_t m_eff))
    const double resid = mu * kG / omega_t * std::exp(-zeta_t * omega_t * 0.02);
    const double n_steps = static_cast<double>(sim.stats().steps);
    EXPECT_NEAR(v_end, vf, resid + 4 * n_steps * kEps * vf);
    EXPECT_NEAR(l * -w_end, V - vf, resid + 4 * n_steps * kEps * V);  // rolls: no slip
    // W = V · impulse: the ledger's Σ F_x V Δt and the momentum's Σ F_x Δt are the same sum
    // (Verlet's half kicks telescope; the tangential force is 0 at both ends), round-off only.
    EXPECT_NEAR(led.wall_work, V * m * v_end, 4 * n_steps * kEps * V * m * vf);
    // And ≈ 2/7 m V² (l = R; the lever correction is O(δ/R) = 1e-4).
    EXPECT_NEAR(led.wall_work, 2.0 / 7.0 * m * V * V, 2 * delta / kR * m * V * V);
    // Closure E_k + E_p + E_d + E_s = E_0 + W. The slip phase closes exactly (constant force:
    // the half-step velocity is the mean of the step's end velocities); the stick oscillation
    // carries ≤ ½(μ m g)²/S_t, which the damping books one-sidedly (per step, at its end), O(ω_t
    // Δt/2) of it, and the switch on and off of sliding mis-books at most that spring energy each.
    const double e_spring = 0.5 * (mu * m * kG) * (mu * m * kG) / st;
    const double closure = sim.kinetic_energy() + sim.potential_energy() + led.dissipated_total() +
                           led.elastic - e0 - led.wall_work;
    std::printf("[moving plate] closure %.2e J of W %.2e J; spring energy %.2e J\n", closure,
                led.wall_work, e_spring);
    const double bound = (2 + 0.5 * omega_t * cfg.dt) * e_spring;
    EXPECT_LE(std::abs(closure), bound);
    // The rolling sphere holds E_k = ½ m v_f² k_rot = ½ V m v_f = W/2: slip dissipated the other
    // half (booked as tangential, in the plate's class).
    EXPECT_NEAR(led.tangential[1], 0.5 * led.wall_work, bound + resid * m * V);
}

// A wall (plane, then box) approaches a resting sphere (no gravity) at V from 10 skins away and
// strikes it elastically (e = 1, μ = 0): the sphere leaves at 2V (an infinitely massive wall),
// and the wall's work is the sphere's kinetic energy 2 m V². Without the rebuild that a moving
// wall triggers, the sphere would never get a wall slot and the wall would pass through it.
TEST(MovingWall, ArrivingWallStrikesASphereBeyondTheSkin) {
    for (bool box : {false, true}) {
        const double V = 0.5;
        const Hertz H = hertz(estar_same(), kR, sphere_mass(kR), V);  // wall frame: speed V
        SimulationConfig cfg;
        cfg.dt = H.tc / 250.37;
        cfg.gravity = Vec3{};
        cfg.threads = 1;
        cfg.ledger = true;
        cfg.skin = 1e-4;
        const double wh = H.omega_max * cfg.dt;
        Simulation sim(glass(PairInput{1.0, 0.0, 0.0}), cfg);
        const double face = -kR - 10 * cfg.skin;  // the wall's face, 10 skins from the sphere
        const int w =
            box ? sim.add_box(Vec3{face - 0.02, -0.01, -0.01}, Vec3{face, 0.01, 0.01}, 0, "wall")
                : sim.add_plane(Vec3{face, 0, 0}, Vec3{1, 0, 0}, 0, "wall");
        sim.add_particle(Vec3{0, 0, 0}, kR, 0);
        sim.set_wall_velocity(w, Vec3{V, 0, 0});
        const double t_hit = 10 * cfg.skin / V;
        const auto n = static_cast<long long>((t_hit + 3 * H.tc) / cfg.dt);
        sim.step(n);
        const auto& p = sim.particles();
        const double m = sphere_mass(kR);
        const auto& led = sim.ledger();
        const bb::engine::Wall& wall = sim.walls()[static_cast<size_t>(w)];
        const long long refreshes = sim.stats().rebuilds + sim.stats().wall_refreshes;
        std::printf("[arriving %s] v/2V = %.6f, W/(2mV²) = %.6f, wall-slot refreshes %lld\n",
                    box ? "box" : "plane", p.vel[0].x / (2 * V), led.wall_work / (2 * m * V * V),
                    refreshes);
        EXPECT_GE(refreshes, 20);  // ≥ one per half skin of wall travel (10 skins)
        // Elastic rebound in the wall frame, the bound of ElasticImpact: (ωΔt)².
        EXPECT_NEAR(p.vel[0].x, 2 * V, wh * wh * 2 * V);
        EXPECT_EQ(p.vel[0].y, 0.0);
        EXPECT_EQ(p.vel[0].z, 0.0);
        // W = V · impulse = V m v_x to round-off (4ε per step); = ½ m v² = E_k then.
        EXPECT_NEAR(led.wall_work, V * m * p.vel[0].x,
                    4 * static_cast<double>(n) * kEps * m * V * V);
        EXPECT_NEAR(led.wall_work, sim.kinetic_energy(), wh * wh * 2 * m * V * V);
        // The wall's geometry moved by V t (n additions of V Δt: n ε relative round-off).
        const double moved = (box ? wall.hi.x : wall.point.x) - face;
        EXPECT_NEAR(moved, V * sim.time(), static_cast<double>(n) * kEps * std::abs(face));
        EXPECT_NEAR(wall.ref.x - (box ? face - 0.01 : face), V * sim.time(),
                    static_cast<double>(n) * kEps * std::abs(face));
    }
}

// A sphere moving at u towards a wall that recedes faster (V > u, same direction), starting
// inside the skin: it never touches. Its velocity is unchanged bit for bit, no force ever acts,
// and the wall does no work. (With the wall at rest the same sphere hits it within the run.)
TEST(MovingWall, RecedingWallNeverTouches) {
    const double u = 0.5, V = 0.8;
    for (bool moving : {true, false}) {
        SimulationConfig cfg;
        cfg.dt = 1e-6;
        cfg.gravity = Vec3{};
        cfg.threads = 1;
        cfg.ledger = true;
        cfg.skin = 1e-3;
        Simulation sim(glass(PairInput{0.5, 0.5, 0.0}), cfg);
        const int w = sim.add_plane(Vec3{kR + 2e-4, 0, 0}, Vec3{-1, 0, 0}, 0, "wall");
        sim.add_particle(Vec3{0, 0, 0}, kR, 0, 0, Vec3{u, 0, 0});
        if (moving) sim.set_wall_velocity(w, Vec3{V, 0, 0});
        double fmax = 0;
        for (int s = 0; s < 5000; ++s) {  // 5 ms: a fixed wall is reached after 0.4 ms
            sim.step(1);
            fmax = std::max(fmax, norm(sim.particles().force[0]));
        }
        if (!moving) {
            EXPECT_GT(fmax, 0.0);  // the control: a fixed wall is hit
            continue;
        }
        EXPECT_EQ(fmax, 0.0);
        EXPECT_EQ(sim.particles().vel[0].x, u);
        EXPECT_EQ(sim.ledger().wall_work, 0.0);
        EXPECT_EQ(sim.ledger().dissipated_total(), 0.0);
    }
}

// A floor lifts a resting sphere at V against gravity for long enough that its potential energy
// doubles. The wall's work is booked, so E_k + E_p + E_d + E_s − W stays at E_0 and the energy
// watchdog (limit 10 % of E_0) does not fire; the sphere rides the floor (z − z0 = V t after the
// start-up transient, which the damping ends).
TEST(MovingWall, LiftingFloorWorkIsBookedAndTheWatchdogStaysQuiet) {
    const double V = 0.05;
    SimulationConfig cfg;
    cfg.dt = 1e-6;
    cfg.gravity = Vec3{0, 0, -kG};
    cfg.threads = 1;
    cfg.ledger = true;
    cfg.label = "lift";
    cfg.max_energy_growth = 0.10;
    cfg.energy_check_interval = 1e-4;
    Simulation sim(glass(PairInput{0.5, 0.5, 0.0}), cfg);
    const int floor = sim.add_plane(Vec3{0, 0, 0}, Vec3{0, 0, 1}, 0, "floor");
    const double delta = resting_overlap();
    const double z0 = kR - delta;
    sim.add_particle(Vec3{0, 0, z0}, kR, 0);
    sim.step(1);
    const double e0 = sim.kinetic_energy() + sim.potential_energy() + sim.ledger().elastic;
    sim.set_wall_velocity(floor, Vec3{0, 0, V});
    const double t0 = sim.time();
    const double lift = 1.2 * z0;  // E_p = m g z: more than doubles
    EXPECT_NO_THROW(sim.step(static_cast<long long>(lift / V / cfg.dt)));
    const auto& p = sim.particles();
    const auto& led = sim.ledger();
    const double m = sphere_mass(kR);
    const double rise = p.pos[0].z - z0, t = sim.time() - t0;
    // Start-up: in the floor's frame the sphere meets it at V, a damped Hertz contact of
    // frequency ω_n about the static overlap; its amplitude ≤ V/ω_n decays by e = 0.5 per half
    // period (2^-n after n half periods).
    const double sn = 2 * estar_same() * std::sqrt(kR * delta);
    const double omega_n = std::sqrt(sn / m);
    const double half_periods = t * omega_n / M_PI;
    const double amp = V / omega_n * std::pow(0.5, half_periods);
    const double closure = sim.kinetic_energy() + sim.potential_energy() + led.dissipated_total() +
                           led.elastic - e0 - led.wall_work;
    std::printf("[lift] rise %.6e m vs V t %.6e; W %.4e J, m g rise + ½mV² %.4e J; closure %.2e\n",
                rise, V * t, led.wall_work, m * kG * rise + 0.5 * m * V * V, closure);
    EXPECT_GT(sim.potential_energy(), 2 * (e0 - sim.ledger().elastic));
    // Round-off: the floor's position and the time are sums of n increments (n ε relative each).
    const double n = t / cfg.dt;
    EXPECT_NEAR(rise, V * t, amp + 4 * n * kEps * lift);
    EXPECT_NEAR(p.vel[0].z, V, amp * omega_n + 4 * n * kEps * V);
    // Closure: the transient's dissipation (≤ ½ m V²) booked one-sidedly per step, O(ω_n Δt/2)
    // of it, plus the symplectic shadow offset (ω_n Δt)²/8 of the energy the wall moves.
    const double wh = omega_n * cfg.dt;
    EXPECT_LE(std::abs(closure), 0.5 * wh * 0.5 * m * V * V + wh * wh / 8 * led.wall_work);
}

TEST(MovingWall, BadWallOrVelocityIsAUserError) {
    SimulationConfig cfg;
    Simulation sim(glass(PairInput{}), cfg);
    sim.add_plane(Vec3{0, 0, 0}, Vec3{0, 0, 1}, 0, "floor");
    EXPECT_THROW(sim.set_wall_velocity(1, Vec3{1, 0, 0}), bb::UserError);
    EXPECT_THROW(sim.set_wall_velocity(-1, Vec3{1, 0, 0}), bb::UserError);
    EXPECT_THROW(sim.set_wall_velocity(0, Vec3{std::nan(""), 0, 0}), bb::UserError);
    EXPECT_NO_THROW(sim.set_wall_velocity(0, Vec3{1, 0, 0}));
}
