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
#include "io/json.hpp"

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
    // The gate when it is lifted (choice gate_speed > 0): its wall, and the time at which its
    // lower edge has cleared the block (then it is removed); -1 / 0 when removed at once.
    int gate = -1;
    double gate_clear_time = 0;
    int baffle_material = -1;
    // Removes the lifted gate once it has cleared the block; true when it did.
    bool release_gate();
};

// Everything build_scene takes from outside the case and the packing, for the reference's stamp:
// the scene's version (bumped when build_scene changes what it builds), the flume's constants,
// the width rule and, for every width it can pick, the width, its width_scale and the baffle
// centres of both rows, the materials of Table 1 at `f`'s stiffness and the gravity.
json::Value scene_parameters(const Fidelity& f);

// Side walls gone, y periodic, gravity turned to θ (the flume is not rotated), outlet at x = 4 m,
// energy datum at the distal end (Eq. 3). The gate is gone at t = 0, or (gate_speed > 0) a 20 mm
// box at the gate's face that rises at that speed from t = 0 and is removed when its lower edge
// is a largest diameter above the block's top.
FlumeScene build_scene(const CasePlan& plan, const Packing& pk, int threads);
FlumeScene build_scene(const Case& c, const Fidelity& f, const Packing& pk, int threads);

// The baffle scene `s` (built by build_scene) moved to the shared approach's save: the free
// twin's engine state restored, then the rows added again, out of every particle's reach, with
// the same wall indices. False when that is not so (the scene is then unusable: build it again
// and run from the release).
bool branch_scene(FlumeScene& s, const Case& c, const Fidelity& f, const std::string& state);

}  // namespace bb::exp
