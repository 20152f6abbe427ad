#pragma once
// What a run will cost, said before it starts (issues 13 and 15 item 7): particles, steps,
// expected particle-steps and wall time, from measurements made on this machine, each estimate
// naming the measurement it used.
//
// A run's cost is particles x steps while particles remain on the flume. Its expected
// particle-steps are N T / Δt, with T the particle-weighted run time of a measured run of the
// case (or of its variant): T = particle_steps Δt / N of that run (the flow leaves the flume and
// the early-stop criterion ends it, so T is well below the horizon; quick on 10 mm at 35°: 2.8 s
// of 5 s with baffles, 1.6 s free). The wall time is that over a rate in particle-steps/s
// measured at the same fidelity.
#include <map>
#include <string>
#include <vector>

#include "catalog.hpp"
#include "fidelity.hpp"
#include "run.hpp"

namespace bb::exp {

struct CasePlan;

// Used when nothing of a profile was measured (the order of the committed trade study's rates
// at one thread, 3e6 to 1.2e7).
inline constexpr double kAssumedRate = 5e6;
// Runs estimated longer than this are refused unless --max-hours says otherwise (30 days: a
// paper-fidelity case takes hours; a 1e-300 s time step would take 1e290 hours).
inline constexpr double kDefaultMaxHours = 720;

struct Rate {
    double per_s = kAssumedRate;  // particle-steps per second of one job
    std::string source;           // which measurement
};

struct Estimate {
    long particles = 0;
    double dt = 0, horizon = 0, steps = 0;  // steps to the horizon
    double run_time = 0;                    // expected particle-weighted run time T (s)
    std::string run_time_source;
    double particle_steps = 0;           // N T / Δt, less the shared approach's
    double approach_particle_steps = 0;  // a baffle run's shared approach (its twin computes it)
    std::string approach_source;
    double packing_particle_steps = 0;  // settling, when the packing is not cached (upper bound)
    Rate rate;
    double wall_s = 0;
};

// The committed study of reports/reference/ (its cases.csv and stamp.json).
std::string default_reference_study_dir();

// The measurements estimates are made from: the results files in a results folder (this
// machine's runs), the committed reference study (reports/reference/cases.csv: every case of a
// whole study at one profile, with its wall time and particle-steps) and the committed trade
// study (experiments/tradeoff/<case>.json).
class Measurements {
  public:
    explicit Measurements(const std::string& results_dir,
                          const std::string& reference_dir = default_reference_study_dir());
    // Particle-steps/s of one job of `threads` threads (0: all cores): the median of this
    // folder's results at the profile (the case's own first); else the median of the reference
    // study's runs of the case's size distribution at the profile (ten runs: a run the machine
    // paused or crowded does not move it); else the trade study's rung of the profile (or of a
    // rung with its stiffness and skin), preferring the case's own; else kAssumedRate. A job
    // with fewer threads than the measurement is slowed in proportion; more are not credited.
    Rate rate(const Case& c, const Fidelity& f, int threads) const;
    // T of the case: its own results file here (any fidelity), else the trade study's runs of
    // the case, else the reference study's run of it, else the trade study's runs of its
    // variant (baffle, free); else the horizon (an upper bound). Never above the horizon; the
    // horizon when the early stop is off.
    double run_time(const Case& c, const Fidelity& f, std::string& source) const;

    struct Run {  // one measured run
        std::string case_name, variant;
        std::string profile;  // fidelity name (trade study: the rung's name when it is a profile)
        std::string source;   // "results/mono-d10-a35-free.h5", "trade study rung 'quick' of ..."
        bool from_results = false;
        bool from_reference = false;  // the committed reference study
        std::string group;            // the size distribution: "mono-d7", "bi-psd3"
        double particle_steps = 0, dt = 0, particles = 0, rate = 0, threads = 1;
        double young = 0, skin = 0;  // Pa; smallest-particle diameters (0: unknown)
        int periods = 0;
        double approach_time = 0;  // a branched baffle run's (s); particle_steps include it
    };
    // The time at which a free run saves the shared approach (s): the median of the branched
    // runs here, else kApproachTimeAssumed.
    double approach_time(std::string& source) const;
    void add(const Run& r) { runs_.push_back(r); }  // for tests

  private:
    std::vector<Run> runs_;  // results files first, then trade-study rungs
};

Estimate estimate_run(const CasePlan& plan, const RunOptions& o, const Measurements& m);
Estimate estimate_run(const Case& c, const Fidelity& f, const RunOptions& o, const Measurements& m);
// A baffle run that will start from its twin's shared approach (approach.hpp): N t_a / Δt fewer
// particle-steps.
void credit_shared_approach(Estimate& e, double t_approach, const std::string& source);
// The approach time of the quick study's 45 deg pairs (0.60 s; 0.64 at 35 deg, 0.73 at 25 deg):
// the earliest, so the saving is not overstated.
inline constexpr double kApproachTimeAssumed = 0.60;
// One line: spheres, steps, expected particle-steps, wall time, and the sources.
std::string describe(const Estimate& e);
// "42 s", "3.1 min", "2.4 h", "12 days", "3.2e+05 years".
std::string human_time(double seconds);
// Greedy schedule of the costs (s) on `jobs` slots in the order given (the order a sweep or a
// trade study starts them: costliest first): the time the last slot ends.
double makespan(const std::vector<double>& costs, int jobs);
// Throws bb::UserError when the estimate exceeds max_hours, naming --max-hours.
void check_cost(const Case& c, const Estimate& e, double max_hours);

}  // namespace bb::exp
