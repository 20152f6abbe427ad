#pragma once
// Scenes from a file: a human-written JSON description of materials, particles, walls, gravity,
// Δt, duration and what to record (format: engine/scenes/README.md). This is how a user tries a
// new configuration without writing C++, and how single-contact checks run outside the tests.
#include <string>

#include "bb/engine/simulation.hpp"
#include "io/json.hpp"

namespace bb::engine {

struct SceneRun {
    long long steps = 0;
    size_t particles = 0;
    double dt_over_rayleigh = 0;
    std::string output;
};

// Builds the simulation a scene describes (throws bb::UserError naming the bad key).
Simulation build_scene(const json::Value& scene);
// Runs it and writes the HDF5 output (final states, requested time series). A watchdog that
// fires (SimulationConfig) throws bb::UserError before anything is written; its message starts
// with the scene's `label`, else with `label` here (run_scene_file passes the file's path).
SceneRun run_scene(const json::Value& scene, const std::string& output, int threads = 0,
                   const std::string& label = "");
SceneRun run_scene_file(const std::string& path, const std::string& output_override,
                        int threads = 0);

}  // namespace bb::engine
