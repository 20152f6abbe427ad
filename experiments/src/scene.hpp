#pragma once
// The flume scene of a case at the moment the gate opens (experiments/README.md, "The flume"):
// the settled block released onto the inclined flume with y periodic, the outlet at the distal
// end, and the two baffle rows for a baffle case.
#include <array>
#include <memory>
#include <vector>

#include "bb/engine/simulation.hpp"
#include "catalog.hpp"
#include "fidelity.hpp"
#include "flume.hpp"

namespace bb::exp {

struct FlumeScene {
    std::unique_ptr<engine::Simulation> sim;
    std::array<std::vector<int>, 2> rows;  // wall indices of R1's and R2's baffles
    double width = 0;                      // simulated width W (m)
    double width_scale = 1;                // W_F / W: forces and masses per the paper's width
    double e0 = 0;                         // E_p + E_k at gate opening (J)
    double dt_over_rayleigh = 0;
    bool ledger = false;
    // Which row a wall belongs to (0 for R1, 1 for R2), -1 for a flume wall.
    std::vector<int> row_of_wall;
};

// Side walls and gate gone, y periodic, gravity turned to θ (the flume is not rotated), outlet
// at x = 4 m, energy datum at the distal end (Eq. 3).
FlumeScene build_scene(const Case& c, const Fidelity& f, const Packing& pk, int threads);

}  // namespace bb::exp
