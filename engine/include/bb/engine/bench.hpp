#pragma once
// The standard dense-chute benchmark scene (issue: engine speed): ≈29,000 spheres of 10 mm (40 kg)
// at rest as a block on the base plane, θ = 35°, y periodic at 0.3 m, open in x, Table 1
// materials, Δt = 1e-6 s, skin 0.1 d. The options soften the materials (with Δt stretched to keep
// the paper's Δt/T_R, as the experiments' fidelity profiles do), widen the skin, launch the block
// down the slope (so that neighbour rebuilds come as often as in a flowing run) and switch the
// energy ledger on: `--young 5e7 --skin 0.4 --speed 4 --ledger` is a quick-profile run's load.
#include <string>

#include "bb/engine/simulation.hpp"

namespace bb::engine {

struct BenchOptions {
    long long particles = 0;  // 0: 40 kg of 10 mm spheres (28,829)
    long long steps = 2000;
    int threads = 1;
    std::string from_csv;  // id,x,y,z,radius (m); overrides the generated block
    // A saved engine state (Simulation::save_state_file, e.g. `bafflebench run --save-state`):
    // the scene, its materials, Δt and skin as they were (overrides everything above but the
    // steps and threads). A flowing run's state times what a run spends, unlike a block at rest.
    std::string state_file;
    double diameter = 0.010;
    double slope_deg = 35;
    double young = 50e9;  // particle Young's modulus (Pa); the flume's scales with it
    double dt = 0;        // 0: 1e-6 s · sqrt(50 GPa / young) (the paper's Δt/T_R)
    double skin_diameters = 0.1;
    double speed = 0;  // initial downslope speed of every sphere (m/s)
    bool ledger = false;
    bool adaptive_threads = true;  // the thread guard (SimulationConfig::adaptive_threads)
};

// Builds the scene (particles at rest, walls, periodic y, gravity at θ).
Simulation make_bench_scene(const BenchOptions& opt);

struct BenchResult {
    long long particles = 0, steps = 0;
    int threads = 1;
    double wall_time = 0, particle_steps_per_s = 0;
    // CPU time of the process over the timed steps (all threads): on a loaded machine,
    // particle-steps per CPU second stays meaningful when wall-clock rates do not.
    double cpu_time = 0, particle_steps_per_cpu_s = 0;
    double share_force = 0, share_neighbor = 0, share_integrate = 0;
    long long rebuilds = 0, contacts = 0, pairs = 0;
    double halo_fraction = 0;
    double start_time = 0;  // simulated time of the scene when the timing began (s)
    double dt = 0;
    int threads_used = 1;  // the thread guard's choice at the end
};

// The machine's 1-minute load average and core count; busy when other work keeps the cores
// occupied (load average at least the number of cores), so that wall-clock rates mislead.
struct MachineLoad {
    double load1 = 0;
    int cores = 1;
    bool busy() const { return load1 >= cores; }
};
MachineLoad machine_load();

BenchResult run_bench(const BenchOptions& opt);

}  // namespace bb::engine
