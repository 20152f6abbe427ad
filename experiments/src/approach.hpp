#pragma once
// The shared approach of a free/baffle pair (experiments/README.md, "Shared approach").
//
// A free flow and its baffle twin run the same release on the same flume: until the front comes
// near R1 the baffles are out of every particle's reach and both runs are the same run, bit for
// bit. The free run therefore saves its state at the first sample at which the front (the
// largest x + r) is within kBranchMargin of R1's face — the engine state, its probes' series so
// far and the samples the end criterion saw — into <results>/<pair>.approach, and the baffle run
// starts from there: the same scene, the saved state restored, the rows added out of reach
// (bb::engine::Simulation::add_box keeps the run unperturbed), the row probes' zeros until then
// filled in. The baffle result is bitwise the one of an unshared run (test
// SharedApproach.TheBaffleResultIsBitwiseTheUnsharedOne); its attributes say it was branched.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "catalog.hpp"
#include "fidelity.hpp"
#include "registry.hpp"

namespace bb::exp {

// How far upstream of R1's face the front is when the state is saved (m). The run-up slab
// (at most 5 diameters of 16 mm) and the wall reach (radius plus skin) are far shorter, and the
// front moves a few mm per sample, so at the save no particle has entered either.
inline constexpr double kBranchMargin = 0.25;

struct Approach {
    std::string key;       // pair_key() of the run that saved it
    std::string revision;  // git revision of the program that saved it
    double t_branch = 0;   // simulated time of the save (s)
    std::string engine_state;
    metrics::Series series;                      // the free run's probe series up to t_branch
    std::vector<std::array<double, 3>> samples;  // (t, E_k, E_d) of every sample, for the end
    double ek_max = 0, max_closure = 0;          // the probes' running maxima
    // What computing the approach cost (the free run's counters at the save).
    double wall_time = 0, particle_steps = 0, time_force = 0, time_neighbour = 0,
           time_integrate = 0, rebuilds = 0;
};

// The parameter key of a free/baffle pair: the run's parameter key with the case name replaced
// by the pair's (mono-d10-a35).
std::string pair_key(const Case& c, const Fidelity& f);
// mono-d10-a35 for mono-d10-a35-free and -baffle.
std::string pair_name(const Case& c);
std::string approach_path(const std::string& out_dir, const Case& c);

// Whether this run may share its approach (either side of the pair): a lifted gate is a wall
// between the flume's and the rows' in the baffle scene, and snapshots need every sample's
// particles; both run unshared. Returns the reason when not.
std::optional<std::string> why_not_shared(const Fidelity& f, double snapshot_interval);

// An approach as bytes (bytes.hpp), the layout of the approach file and of a run checkpoint's
// record of the approach it continues (checkpoint.hpp).
class ByteWriter;
class ByteReader;
void put_approach(ByteWriter& w, const Approach& a);
Approach get_approach(ByteReader& r);  // a bb::UserError when the bytes are not one

// Atomic (temporary file, then rename): a killed free run leaves no partial approach.
void write_approach(const std::string& path, const Approach& a);
// The approach at `path` if it is there, complete and of this pair key; otherwise nothing, with
// the reason in `why` ("" when there is no file).
std::optional<Approach> read_approach(const std::string& path, const std::string& key,
                                      std::string& why);

}  // namespace bb::exp
