#pragma once
// One case, from its name to results/<case>.h5: settled packing, release, probes, summary.
#include <map>
#include <string>
#include <vector>

#include "catalog.hpp"
#include "fidelity.hpp"
#include "io/json.hpp"

namespace bb::exp {

struct RunOptions {
    std::string fidelity = "quick";
    int threads = 0;
    double dt = 0;     // override (s)
    double young = 0;  // override: particle Young's modulus (Pa)
    bool force_dt = false;
    std::string out_dir = "results";
    std::string cache_dir = "cache";
    bool verbose = true;
    double snapshot_interval = 0;  // > 0: particle snapshots every this many seconds (+ XDMF)
    double max_time = 0;           // > 0: override the profile's horizon (s)
    bool early_stop = true;        // stop when the flow has left or stopped (stated criterion)
    // Overrides of single profile fields (0: the profile's value), for the trade study.
    int periods = 0;
    double skin = 0;             // Verlet skin in smallest-particle diameters
    double sample_interval = 0;  // probe sampling interval (s)
    double young_floor = 0;      // lowest softened modulus (Pa)
    int seed = 0;                // packing seed
    // Scene choices, `name=value` (choices.hpp; --choice).
    std::vector<std::string> choices;
    // A free run saves its approach for its baffle twin, a baffle run starts from its twin's
    // saved approach when there is one (approach.hpp); off: both run from the release.
    bool share_approach = true;
    // A checkpoint of the whole run every this many seconds of wall clock, from which a killed
    // run resumes (resume.hpp); 0: none. Not with snapshots.
    double checkpoint_interval = 600;
    // Tests only: save a checkpoint at the first sample at or after this simulated time (s), then
    // stop as if killed, writing no results (run_case returns ""); 0: never.
    double halt_after_checkpoint_at = 0;
    // Non-empty: write the engine's state (Simulation::save_state_file) to this file at the first
    // sample at or after state_at (s), for `bafflebench bench --state`; the run goes on.
    std::string state_file;
    double state_at = 0;
    // Print the rest census (rest_census.hpp) of the packing preparation and of the run at its
    // end (--rest-census). It reads the state and changes no result.
    bool rest_census = false;
};

// Everything a run measured, before it is written.
struct RunRecord {
    std::map<std::string, std::vector<double>> series;  // "m1/h_f", "force/R1_total", ...
    std::map<std::string, double> summary;
    std::map<std::string, double> attrs_num;
    std::map<std::string, std::string> attrs_str;
    // Optional particle snapshots: time, and per particle x, y, z, vx, vy, vz, radius (7 values).
    std::vector<double> snapshot_t;
    std::vector<std::vector<double>> snapshots;
};

// What the result depends on (case, profile, overrides, code versions of the scene and probes):
// a results file with another hash is stale.
std::string parameter_key(const Case& c, const Fidelity& f);

Fidelity fidelity_for(const RunOptions& opt);
std::string result_path(const std::string& out_dir, const std::string& case_name);

// An advisory lock (flock) on <result>.lock for the life of a run: a second run into the same
// file is refused with a clear error. Released when the process ends, however it ends.
class RunLock {
  public:
    explicit RunLock(const std::string& result);
    ~RunLock();
    RunLock(const RunLock&) = delete;
    RunLock& operator=(const RunLock&) = delete;
    static bool held_elsewhere(const std::string& result);  // another process holds it now

  private:
    int fd_ = -1;
};

// Runs the case and writes the results file atomically; returns its path. A checkpoint of the
// same run (resume.hpp) is continued from where it was saved.
std::string run_case(const Case& c, const RunOptions& opt, RunRecord* record_out = nullptr);

// Summary peaks from the series (also used by tests on synthetic series).
void summarise(const Case& c, const Fidelity& f, RunRecord& r);
void write_results(const std::string& path, const Case& c, const Fidelity& f, const RunRecord& r);
// <case>.xdmf beside the results file, for ParaView (written when snapshots were taken).
void write_xdmf(const std::string& h5_path, const RunRecord& r);

// True if `path` is a complete result whose parameter hash matches.
bool result_is_current(const std::string& path, const Case& c, const Fidelity& f);

// `git describe --always --dirty` of the source this binary was built from ("unknown" outside a
// git checkout), fixed at build time: a copied binary records its own revision, not the
// checkout's at run time.
std::string git_revision();
std::string machine();  // "host, N cores"
std::string now_utc();  // ISO 8601

}  // namespace bb::exp
