#pragma once
// An opt-in census of the particle-steps spent on spheres at rest (issue 27: is deactivating
// them worth it?). It reads the engine's state after a step (Simulation::rest_levels) and
// changes nothing: a run with the census gives the same results, bit for bit, as one without.
// Off (the default), nothing is computed.
//
// A census at a step weighs the particles it sees by the steps since the previous census
// (the run takes one per probe sample, the packing preparation one per 0.01 s check), so its
// totals estimate particle-steps. Each sphere is booked in one of three regions of the flume
// (the release box x < the gate, the reach from the gate to R1's face, beyond R1's face) and
// in the phase the caller names; it counts as at rest below a speed v when its |v| and |ω| R are
// below v ("still"), and with all of its contacts static when every sphere it touches is still
// too and it touches no moving wall ("at rest": what a sleeping scheme could freeze).
#include <array>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "bb/engine/simulation.hpp"

namespace bb::exp {

class RestCensus {
  public:
    // The speeds the census counts below (m/s); 1e-3 is the one quoted.
    static constexpr std::array<double, 3> kSpeeds{1e-4, 1e-3, 1e-2};
    static constexpr int kRegions = 3;  // release box, gate to R1, beyond R1's face

    // Books the particles of `sim` now, in `phase`, weighted by the steps since the last call.
    void observe(const engine::Simulation& sim, const std::string& phase, long long steps);
    // The table of shares per phase and region, and over the run's phases (those whose name
    // does not start with "packing").
    void print(std::FILE* out) const;

  private:
    struct Tally {
        double steps = 0;  // particle-steps seen
        std::array<double, kSpeeds.size()> still{}, rest{};
    };
    std::vector<std::string> order_;                                // phases as first seen
    std::map<std::string, std::array<Tally, kRegions + 1>> tally_;  // [kRegions]: all regions
    std::vector<double> levels_;
};

}  // namespace bb::exp
