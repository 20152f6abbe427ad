#pragma once
// One case at one profile, resolved once: the step "case definition + profile -> plan" of the data
// path (experiments/README.md, "From a case to a run"). The width the width rule picks, the mass
// and sphere counts that width holds, Table 1's materials at the profile's stiffness for the
// packing and for the scene, and the packing's key. The packing (flume.cpp), the scene (scene.cpp)
// and the estimate (estimate.cpp) read a plan and work none of it out again.
#include <string>
#include <vector>

#include "bb/engine/materials.hpp"
#include "catalog.hpp"
#include "fidelity.hpp"

namespace bb::exp {

struct CasePlan {
    Case c;
    Fidelity f;
    int periods = 1;           // the width rule's pick (Fidelity::periods_for)
    double width = 0.1;        // simulated width W (m)
    double width_scale = 3;    // W_F / W: forces and masses per the paper's 0.3 m
    double mass = 0;           // kg of spheres in the simulated width
    std::vector<long> counts;  // spheres per species of c.mix
    long particles = 0;
    // Table 1 at f's stiffness, with the material indices of spheres, flume and baffles.
    struct Materials {
        engine::MaterialTable table;
        int particle = -1, flume = -1, barrier = -1;
    };
    Materials packing;        // the packing choice "frictionless" settles without sphere friction
    Materials scene;          // the rolling choice "none" sets every rolling coefficient to 0
    std::string packing_key;  // everything the settled packing depends on
};

CasePlan plan_case(const Case& c, const Fidelity& f);

}  // namespace bb::exp
