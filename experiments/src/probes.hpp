#pragma once
// The probes of a run: every sample of every series the registry defines (registry_defs.cpp,
// "probes"; experiments/README.md, "Probes"), taken from the simulation at the sample instants.
#include <string>
#include <utility>
#include <vector>

#include "catalog.hpp"
#include "fidelity.hpp"
#include "registry.hpp"
#include "scene.hpp"

namespace bb::exp {

class Probes {
  public:
    Probes(const Case& c, const Fidelity& f, const FlumeScene& scene);
    // One sample of every probe that applies to the case, at the simulation's current time.
    void sample();
    metrics::Series& series() { return s_; }
    double ek_max() const { return ek_max_; }
    double max_closure() const { return max_closure_; }  // energy closure error so far
    double m1_length() const { return m1_.length(); }

  private:
    void flow();  // M1, the fluxes, the front
    void front();
    void row(int r);  // R1 (0) or R2 (1): forces and run-up
    void energy();

    const Case& c_;
    const FlumeScene& scene_;
    const engine::Simulation& sim_;
    flume::Slab m1_, slit_;
    double delta_;
    int m1_min_, runup_min_;
    std::vector<std::string> species_suffix_;  // "_d8", "_d16" (bi)
    metrics::Series s_;
    double ek_max_ = 0, max_closure_ = 0;
    // Scratch buffers reused by every sample (no allocation per sample once grown).
    std::vector<std::pair<double, size_t>> front_;
    std::vector<double> tops_;
};

}  // namespace bb::exp
