#pragma once
// The probes of a run: every sample of every series the registry defines (registry_defs.cpp,
// "probes"; experiments/README.md, "Probes"), taken from the simulation at the sample instants.
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "approach.hpp"
#include "catalog.hpp"
#include "fidelity.hpp"
#include "interval_means.hpp"
#include "registry.hpp"
#include "scene.hpp"

namespace bb::exp {

class Probes {
  public:
    Probes(const Case& c, const Fidelity& f, const FlumeScene& scene);
    // One sample of every probe that applies to the case, at the simulation's current time.
    void sample();
    // After every step of a baffle case: the row forces of that step, held over the step, into
    // the interval means (fine base interval and comparison interval).
    void after_step();
    // The interval-mean series (mean/, fine/) of the bins completed by the end of the run.
    void finish();
    // A baffle run branched from its free twin's approach (approach.hpp): the twin's series up
    // to the save, the rows' samples until then (zero: nothing had reached them) and the
    // interval means' zero bins, exactly as this run's own probes would have recorded them.
    void adopt(const Approach& a);
    // Everything the probes have recorded and accumulated, as bytes (a run's checkpoint,
    // checkpoint.hpp); restore_state() continues exactly where save_state() was. Bytes that are
    // not such a state are a bb::UserError.
    std::string save_state() const;
    void restore_state(const std::string& bytes);
    // The fine base interval of the stored row totals (s).
    static constexpr double kFineInterval = 1e-4;
    metrics::Series& series() { return s_; }
    double ek_max() const { return ek_max_; }
    double max_closure() const { return max_closure_; }  // energy closure error so far
    double m1_length() const { return m1_.length(); }
    // What the end criterion watches: each row's force (the mean of its last five comparison
    // intervals) and run-up at the last sample; zeros for a free case.
    std::array<double, 4> watched() const;

  private:
    void flow();  // M1, the fluxes, the front
    void front();
    void row(int r);  // R1 (0) or R2 (1): forces and run-up
    // The last force evaluation's row loads, scaled to W_F: per row total, static, dynamic, then
    // one per species (bi). Splits only while a row is loaded.
    void row_loads(std::vector<double>& out, bool split) const;
    void energy();

    // An M1 window and where its series go: the default M1 ("m1/"), and the windows of the
    // recorded alternatives (alt/<choice>=<value>/m1/: M1 past R1, M1 of another delta).
    // Its series names are made once (prefix + n_particles, mass, h_f, u_f, u_mass, phi_f), not
    // at every sample.
    struct M1Window {
        M1Window(const std::string& prefix, flume::Slab s, int min);
        flume::Slab slab;
        int min_count;
        std::array<std::string, 6> keys;
    };
    // A run-up alternative: its slab length (delta), whether only the flowing spheres (faster
    // than static_speed) count, and its series names at R1 and R2 (prefix + R1, R2).
    struct RunupWindow {
        RunupWindow(const std::string& prefix, double s, bool f);
        double slab;
        bool flowing;
        std::array<std::string, 2> keys;
    };
    double runup(int r, const RunupWindow& w);
    static constexpr size_t kMaxM1Windows = 4;  // the default, M1 past R1, two deltas

    const Case& c_;
    const FlumeScene& scene_;
    const engine::Simulation& sim_;
    flume::Slab m1_, slit_;
    double delta_;
    int m1_min_, runup_min_;
    double runup_percentile_, runup_slab_, static_speed_;
    std::vector<std::string> species_suffix_;  // "_d8", "_d16" (bi)
    std::vector<M1Window> m1_windows_;         // [0] is the default M1
    std::vector<RunupWindow> runup_windows_;   // [0] is the default run-up
    metrics::Series s_;
    double ek_max_ = 0, max_closure_ = 0;
    // Scratch buffers reused by every sample (no allocation per sample once grown).
    std::vector<std::pair<double, size_t>> front_;
    std::vector<double> tops_;
    size_t per_row_;  // channels per row: total, static, dynamic, species...
    metrics::IntervalMeans mean_, fine_;
    std::vector<double> loads_, fine_loads_;
};

}  // namespace bb::exp
