// The engine's run watchdogs (SimulationConfig): each numerical failure stops the run with a
// bb::UserError that starts with the run's label and names the cause, and a sound run is left
// alone. Every scene here is built so that only the watchdog under test can stop it: without the
// check, the failing runs finish silently (asserted below with the check switched off).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "bb/engine/bench.hpp"
#include "bb/engine/scene.hpp"
#include "engine_test_util.hpp"
#include "io/error.hpp"
#include "io/json.hpp"

using namespace bbtest;

namespace {

const Material kGrain{"grain", 2650, 50e9, 0.12};  // Table 1
constexpr double kRg = 0.0035;                     // 7 mm grain

bool starts_with(const std::string& s, const std::string& prefix) {
    return s.compare(0, prefix.size(), prefix) == 0;
}
bool contains(const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
}

// Runs `steps` steps; returns the UserError's message, or "" if none was thrown.
std::string run_steps(Simulation& sim, long steps) {
    try {
        sim.step(steps);
    } catch (const bb::UserError& e) {
        std::printf("[watchdog] %s\n", e.what());
        return e.what();
    }
    return "";
}

MaterialTable one_material(const Material& m, const PairInput& p) {
    MaterialTable mt;
    const int k = mt.add(m);
    mt.set_pair(k, k, p);
    return mt;
}

// Two spheres of radius r (material 0) head-on along x at relative speed v, `gap` apart.
void add_head_on(Simulation& sim, double r, double v, double gap) {
    sim.add_particle(Vec3{-r - gap / 2, 0, 0}, r, 0, 0, Vec3{v / 2, 0, 0});
    sim.add_particle(Vec3{r + gap / 2, 0, 0}, r, 0, 0, Vec3{-v / 2, 0, 0});
}

// --- Overlap: glass-sized spheres (R 5 mm) with E = 1e5 Pa, head-on at 2 m/s. The Hertz
// δ_max/R of this impact is ≈ 0.8 (far past the 0.3 limit); Δt = 1e-5 s is 1/440 of T_R.
constexpr double kSoftE = 1e5, kSoftV = 2.0, kSoftDt = 1e-5;
SimulationConfig soft_config(double max_overlap) {
    SimulationConfig cfg;
    cfg.dt = kSoftDt;
    cfg.gravity = Vec3{};
    cfg.threads = 1;
    cfg.label = "soft-pair";
    cfg.max_overlap_ratio = max_overlap;
    return cfg;
}
MaterialTable soft_glass(double young) {
    return one_material(Material{"soft", kRho, young, kNu}, PairInput{0.5, 0.5, 0.0});
}

// --- Energy growth: two 7 mm grains (e = 0.5) head-on at 2 m/s at Δt = 3/ω_max (ω_max the
// Hertz contact frequency of the impact), 3.8 T_R, forced: Verlet is unstable there (ωΔt > 2).
// Started kUnstableGap · vΔt apart, the first overlap sample is 0.94 vΔt deep, and the impact
// returns ≈ 70x the kinetic energy (measured; shallower first samples gain less or lose);
// δ/R stays below 0.01 and the state finite, so only the energy watchdog can see it.
constexpr double kUnstableGap = 2.0625;
double unstable_dt(double v) {
    const double es = 1.0 / (2 * (1 - kGrain.poisson * kGrain.poisson) / kGrain.young);
    return 3.0 / hertz(es, kRg / 2, sphere_mass(kRg, kGrain.density) / 2, v).omega_max;
}
SimulationConfig grain_config(double dt, double max_growth) {
    SimulationConfig cfg;
    cfg.dt = dt;
    cfg.gravity = Vec3{};
    cfg.threads = 1;
    cfg.skin = 20 * 2.0 * dt;
    cfg.force_dt = true;
    cfg.ledger = true;
    cfg.label = "fast-grains";
    cfg.max_energy_growth = max_growth;
    return cfg;
}
MaterialTable grains() { return one_material(kGrain, PairInput{0.5, 0.7, 0.0}); }

}  // namespace

TEST(Watchdog, OverlapStopsASoftImpactNamingIt) {
    Simulation sim(soft_glass(kSoftE), soft_config(0.3));
    ASSERT_LT(sim.config().dt, 0.01 * bb::engine::rayleigh_time(kR, {"soft", kRho, kSoftE, kNu}));
    add_head_on(sim, kR, kSoftV, 1e-4);
    const std::string msg = run_steps(sim, 3000);
    ASSERT_FALSE(msg.empty()) << "no UserError for an overlap of ~0.8 R";
    EXPECT_TRUE(starts_with(msg, "soft-pair: overlap reached ")) << msg;
    EXPECT_TRUE(contains(msg, "(limit 0.3)")) << msg;
    EXPECT_TRUE(contains(msg, "t = ")) << msg;
    EXPECT_TRUE(contains(msg, "stiffness is too low")) << msg;
    // It stops at the first step past the limit: δ moves by at most v Δt per step.
    const double ov = sim.stats().max_overlap_ratio;
    EXPECT_GT(ov, 0.3);
    EXPECT_LE(ov, 0.3 + kSoftV * kSoftDt / kR);
    EXPECT_LT(sim.time(), 0.05);
}

TEST(Watchdog, OverlapCheckOffOrStiffContactRunsThrough) {
    // Switched off, the same impact runs to the end and does pass 0.3 R: the test above can only
    // pass through the watchdog.
    {
        Simulation sim(soft_glass(kSoftE), soft_config(0.0));
        add_head_on(sim, kR, kSoftV, 1e-4);
        EXPECT_EQ(run_steps(sim, 3000), "");
        EXPECT_GT(sim.stats().max_overlap_ratio, 0.5);
    }
    // A sound contact (E = 5e8 Pa, Hertz δ_max/R ≈ 0.03) at the default limit is not stopped.
    Simulation sim(soft_glass(kE), soft_config(SimulationConfig{}.max_overlap_ratio));
    add_head_on(sim, kR, kSoftV, 1e-4);
    EXPECT_EQ(run_steps(sim, 3000), "");
    EXPECT_GT(sim.stats().max_overlap_ratio, 0.0);  // the spheres did meet
    EXPECT_LT(sim.stats().max_overlap_ratio, 0.05);
}

TEST(Watchdog, EnergyGrowthStopsAnUnstableStepNamingIt) {
    const double dt = unstable_dt(2.0);
    Simulation sim(grains(), grain_config(dt, SimulationConfig{}.max_energy_growth));
    add_head_on(sim, kRg, 2.0, kUnstableGap * 2.0 * dt);
    ASSERT_GT(sim.dt_over_rayleigh(), 3.0);
    const std::string msg = run_steps(sim, 400);  // 6.5 ms; checked every 1 ms (the default)
    ASSERT_FALSE(msg.empty()) << "no UserError for an impact that multiplied the energy";
    EXPECT_TRUE(starts_with(msg, "fast-grains: energy grew by ")) << msg;
    EXPECT_TRUE(contains(msg, "(limit 0.1;")) << msg;
    EXPECT_TRUE(contains(msg, "t = ")) << msg;
    EXPECT_TRUE(contains(msg, "time step is too large")) << msg;
    EXPECT_TRUE(contains(msg, "forced")) << msg;
    EXPECT_LT(sim.stats().max_overlap_ratio, 0.05);  // not a case for the overlap watchdog
    EXPECT_LT(sim.time(), 1.5e-3);                   // the first check after the impact
}

TEST(Watchdog, EnergyCheckOffOrStableStepRunsThrough) {
    // Switched off, the unstable impact runs on with finite state and multiplied energy.
    {
        const double dt = unstable_dt(2.0);
        Simulation sim(grains(), grain_config(dt, 0.0));
        add_head_on(sim, kRg, 2.0, kUnstableGap * 2.0 * dt);
        const double ke0 = sim.kinetic_energy();
        EXPECT_EQ(run_steps(sim, 400), "");
        EXPECT_GT(sim.kinetic_energy(), 10 * ke0);
    }
    // At the paper's Δt/T_R (0.24) the same impact loses energy and is not stopped, though
    // checked after every step, mid-contact included (where the ledger's total reads up to
    // 4.7 % above E_0 here, measured; see SimulationConfig::max_energy_growth).
    {
        const double tr = bb::engine::rayleigh_time(kRg, kGrain);
        SimulationConfig cfg = grain_config(0.24 * tr, SimulationConfig{}.max_energy_growth);
        cfg.energy_check_interval = cfg.dt;
        Simulation sim(grains(), cfg);
        add_head_on(sim, kRg, 2.0, 5 * 2.0 * cfg.dt);
        const double ke0 = sim.kinetic_energy();
        EXPECT_EQ(run_steps(sim, 2000), "");
        EXPECT_LT(sim.kinetic_energy(), 0.5 * ke0);  // e = 0.5: the impact did happen
    }
    // A grain dropped from rest onto a plane under gravity (0.24 T_R), checked after every
    // step: E_p turns into E_k, E_s and E_d, and the total stays near E_0 (a check that missed
    // E_p, or had its sign wrong, would read the fall as growth of 100 % or more).
    {
        SimulationConfig cfg = grain_config(1e-6, SimulationConfig{}.max_energy_growth);
        cfg.gravity = Vec3{0, 0, -9.81};
        cfg.force_dt = false;
        cfg.energy_check_interval = cfg.dt;
        cfg.skin = 1e-4;
        Simulation sim(grains(), cfg);
        sim.add_plane(Vec3{0, 0, 0}, Vec3{0, 0, 1}, 0, "floor");
        sim.add_particle(Vec3{0, 0, kRg + 0.005}, kRg, 0, 0, Vec3{0.3, 0, 0});
        EXPECT_EQ(run_steps(sim, 60000), "");  // fall (32 ms), impact, rebound, sliding
        EXPECT_GT(sim.ledger().dissipated_total(), 0.0);
    }
}

TEST(Watchdog, EnergyReferenceFollowsSceneEdits) {
    // Energy added on purpose (a particle added mid-run, gravity turned on, the datum moved) is
    // not growth: E_0 is taken again at the next step. Without that, each edit below would fire
    // the check (each at least doubles the total).
    const double tr = bb::engine::rayleigh_time(kRg, kGrain);
    SimulationConfig cfg = grain_config(0.5 * tr, 0.01);
    cfg.energy_check_interval = cfg.dt;
    Simulation sim(grains(), cfg);
    sim.add_particle(Vec3{0, 0, 1}, kRg, 0, 0, Vec3{0.1, 0, 0});
    EXPECT_EQ(run_steps(sim, 100), "");
    sim.add_particle(Vec3{0, 0.1, 1}, kRg, 0, 0, Vec3{5.0, 0, 0});  // 2500x the kinetic energy
    EXPECT_EQ(run_steps(sim, 100), "");
    sim.set_gravity(Vec3{0, 0, -9.81});  // E_p from 0 to 2 m g · 1 m (1.6 x E_k)
    EXPECT_EQ(run_steps(sim, 100), "");
    sim.set_datum(Vec3{0, 0, -1});  // E_p doubles
    EXPECT_EQ(run_steps(sim, 100), "");
    // Editing velocities: invalidate() says so.
    sim.particles_mut().vel[0] = Vec3{0, 0, 20.0};
    sim.invalidate();
    EXPECT_EQ(run_steps(sim, 100), "");
    // Without invalidate(), the same kind of edit is caught as growth.
    sim.particles_mut().vel[1] = Vec3{0, 0, 40.0};
    const std::string msg = run_steps(sim, 100);
    EXPECT_TRUE(starts_with(msg, "fast-grains: energy grew by ")) << msg;
}

TEST(Watchdog, NonFiniteStateStopsNamingIt) {
    SimulationConfig cfg = soft_config(0.3);
    cfg.label = "nan-start";
    Simulation sim(soft_glass(kE), cfg);
    sim.add_particle(Vec3{0, 0, 0}, kR, 0, 0, Vec3{std::numeric_limits<double>::quiet_NaN(), 0, 0});
    sim.add_particle(Vec3{0.1, 0, 0}, kR, 0);
    const std::string msg = run_steps(sim, 10);
    EXPECT_TRUE(starts_with(msg, "nan-start: non-finite particle")) << msg;
    EXPECT_TRUE(contains(msg, "t = ")) << msg;
    EXPECT_TRUE(contains(msg, "time step too large")) << msg;
    // The same scene with a finite velocity runs.
    Simulation ok(soft_glass(kE), cfg);
    ok.add_particle(Vec3{0, 0, 0}, kR, 0, 0, Vec3{1.0, 0, 0});
    ok.add_particle(Vec3{0.1, 0, 0}, kR, 0);
    EXPECT_EQ(run_steps(ok, 10), "");
}

TEST(Watchdog, RayleighRefusalCarriesTheLabel) {
    SimulationConfig cfg;
    cfg.dt = 1.5 * bb::engine::rayleigh_time(kRg, kGrain);
    cfg.label = "mono-d7-a45-free";
    Simulation sim(grains(), cfg);
    sim.add_particle(Vec3{0, 0, 1}, kRg, 0);
    const std::string msg = run_steps(sim, 1);
    EXPECT_TRUE(starts_with(msg, "mono-d7-a45-free: time step ")) << msg;
    EXPECT_TRUE(contains(msg, "Rayleigh")) << msg;
}

TEST(Watchdog, BadLimitsAreRefused) {
    SimulationConfig a, b, c;
    a.max_overlap_ratio = -0.1;
    b.max_energy_growth = -0.1;
    c.energy_check_interval = 0;
    for (const SimulationConfig& cfg : {a, b, c})
        EXPECT_THROW(Simulation(grains(), cfg), bb::UserError);
}

// --- The scene command gets the watchdogs, their keys and a label (the file), and writes no
// output when one fires.
namespace {
std::string soft_scene(const std::string& extra) {
    return R"({"dt": 1e-5, "duration": 0.02, "gravity": [0, 0, 0], )" + extra + R"(
      "materials": [{"name": "soft", "density": 2650, "young": 1e5, "poisson": 0.25}],
      "pairs": [{"a": "soft", "b": "soft", "restitution": 0.5, "friction": 0.5}],
      "particles": [{"pos": [-0.00505, 0, 0], "radius": 0.005, "material": "soft", "vel": [1, 0, 0]},
                    {"pos": [0.00505, 0, 0], "radius": 0.005, "material": "soft", "vel": [-1, 0, 0]}]})";
}
std::string unstable_scene(const std::string& extra) {
    const double dt = unstable_dt(2.0), gap = kUnstableGap * 2.0 * dt;
    char buf[1024];
    std::snprintf(buf, sizeof buf, R"({"dt": %.17g, "duration": 0.004, "gravity": [0, 0, 0],
      "force_dt": true, "skin": %.17g, "record": {"energy": true}, %s
      "materials": [{"name": "grain", "density": 2650, "young": 5e10, "poisson": 0.12}],
      "pairs": [{"a": "grain", "b": "grain", "restitution": 0.5, "friction": 0.7}],
      "particles": [{"pos": [%.17g, 0, 0], "radius": 0.0035, "material": "grain", "vel": [1, 0, 0]},
                    {"pos": [%.17g, 0, 0], "radius": 0.0035, "material": "grain", "vel": [-1, 0, 0]}]})",
                  dt, 40 * dt, extra.c_str(), -kRg - gap / 2, kRg + gap / 2);
    return buf;
}
struct SceneOutcome {
    std::string error;
    bool wrote = false, part_left = false;
};
SceneOutcome run_scene_text(const std::string& text, const std::string& name) {
    const auto dir = std::filesystem::temp_directory_path();
    const auto file = dir / (name + ".json");
    const auto out = dir / (name + ".h5");
    std::filesystem::remove(out);
    std::ofstream(file) << text;
    SceneOutcome r;
    try {
        bb::engine::run_scene_file(file.string(), out.string(), 1);
    } catch (const bb::UserError& e) {
        std::printf("[scene watchdog] %s\n", e.what());
        r.error = e.what();
    }
    r.wrote = std::filesystem::exists(out);
    r.part_left = std::filesystem::exists(out.string() + ".part");
    std::filesystem::remove(out);
    std::filesystem::remove(file);
    return r;
}
}  // namespace

TEST(Watchdog, SceneFileStopsNamingItselfAndWritesNothing) {
    const std::string path = (std::filesystem::temp_directory_path() / "bb_wd_soft.json").string();
    SceneOutcome r = run_scene_text(soft_scene(""), "bb_wd_soft");
    EXPECT_TRUE(starts_with(r.error, path + ": overlap reached ")) << r.error;
    EXPECT_FALSE(r.wrote);
    EXPECT_FALSE(r.part_left);
    // The scene's own label and limit keys.
    r = run_scene_text(soft_scene(R"("label": "my-scene", "max_overlap_ratio": 0.9,)"),
                       "bb_wd_soft");
    EXPECT_EQ(r.error, "");
    EXPECT_TRUE(r.wrote);
    r = run_scene_text(soft_scene(R"("label": "my-scene", "max_overlap_ratio": 0.2,)"),
                       "bb_wd_soft");
    EXPECT_TRUE(starts_with(r.error, "my-scene: overlap reached ")) << r.error;
    EXPECT_TRUE(contains(r.error, "(limit 0.2)")) << r.error;
    EXPECT_FALSE(r.wrote);

    r = run_scene_text(unstable_scene(""), "bb_wd_unstable");
    EXPECT_TRUE(contains(r.error, "bb_wd_unstable.json: energy grew by ")) << r.error;
    EXPECT_FALSE(r.wrote);
    r = run_scene_text(unstable_scene(R"("max_energy_growth": 0,)"), "bb_wd_unstable");
    EXPECT_EQ(r.error, "");
    EXPECT_TRUE(r.wrote);
}

TEST(Watchdog, BenchIsWatched) {
    // Two grains of the bench's 10 mm sharing 0.5 R from a starting file: stopped at the first
    // step, named "bench".
    const auto csv = std::filesystem::temp_directory_path() / "bb_wd_bench.csv";
    std::ofstream(csv) << "id,x,y,z,radius\n0,0.1,0,0.006,0.005\n1,0.1075,0,0.006,0.005\n";
    bb::engine::BenchOptions opt;
    opt.from_csv = csv.string();
    opt.steps = 10;
    std::string msg;
    try {
        bb::engine::run_bench(opt);
    } catch (const bb::UserError& e) {
        msg = e.what();
    }
    std::filesystem::remove(csv);
    EXPECT_TRUE(starts_with(msg, "bench: overlap reached 0.5 of a radius")) << msg;
    // The standard bench scene (a lattice of touching spheres) is not stopped.
    bb::engine::BenchOptions std_opt;
    std_opt.particles = 500;
    std_opt.steps = 200;
    EXPECT_NO_THROW(bb::engine::run_bench(std_opt));
}
