#pragma once
// Fidelity profiles (experiments/fidelity.json) plus the user's overrides for one run.
#include <string>

#include "choices.hpp"
#include "io/json.hpp"

namespace bb::exp {

struct Fidelity {
    std::string name;
    double young_scale = 1;  // multiplies every Young's modulus of Table 1
    double young_floor = 0;  // ... but no softened modulus goes below this (Pa)
    double dt = 1e-6;        // time step at young_scale = 1; scaled by 1/sqrt(young_scale)
    // Simulated width in baffle periods (0.1 m each): the profile's, or the user's --periods.
    // With the width rule (min_width_diameters > 0) it is the narrowest width periods_for() may
    // pick; a case gets more periods when its largest sphere needs them.
    int periods = 3;
    // The width rule: a case's width is the smallest whole number of periods (>= periods, at
    // most 3) that holds at least this many diameters of its largest sphere; 0: no rule.
    double min_width_diameters = 0;
    bool periods_forced = false;  // --periods given: the width is `periods`, the rule is off
    double sample_interval = 1e-3;
    double skin_diameters = 0.1;  // Verlet skin in smallest-particle diameters (packing and run)
    double max_time = 6;          // hard stop (s after gate opening)
    double settle_max_time = 1.5;
    double mass_scale = 1;  // test profiles only
    int seed = 1;  // random seed of the packing's start (another seed: another realisation)
    std::string measured_error;
    // Overrides (NaN/0 when not set), recorded in the results file.
    double dt_override = 0;
    double young_override = 0;  // particle Young's modulus (Pa); walls scale with it
    double skin_override = 0;   // the run's skin only: the packing keeps the profile's
    bool force_dt = false;
    bool early_stop = true;  // the stated end criterion (off: run to max_time)
    // The scene's choices (not a fidelity knob: kept here so that every result's key has them).
    Choices choices;

    double young_factor() const;    // effective multiplier on Table 1's moduli
    double particle_young() const;  // Table 1's particle modulus times young_factor() (Pa)
    double time_step() const;       // effective Δt
    // Δt at this stiffness without the user's Δt override: the settled packing is always prepared
    // with it, so a Δt study changes the run and shares the packing.
    double nominal_time_step() const;
    // The width of `c`'s scene, in periods and in metres: the only way the code asks for a width,
    // so that the packing, the scene, the probes and the estimate agree.
    int periods_for(const Case& c) const;
    double width_for(const Case& c) const { return 0.1 * periods_for(c); }
    double run_skin_diameters() const { return skin_override > 0 ? skin_override : skin_diameters; }
    json::Value to_json() const;
};

Fidelity load_fidelity(const std::string& name);

}  // namespace bb::exp
