#pragma once
// The force loop (engine/README.md, "Force loop" and "Threads and determinism"): every contact of
// the neighbour list and of the wall slots through the one contact evaluation of contact.hpp,
// with the contact law and the terms the scene uses (periodic minimum image, rolling friction,
// energy ledger) as template parameters.
//
// Threads: the loop runs over a FIXED number of particle chunks (independent of the thread
// count); forces on a partner in another chunk are buffered and added in chunk order after the
// loop, and so are the wall loads and the ledger. Summation order therefore never depends on the
// number of threads: results are bitwise identical for 1, 2 or more threads.
#include <array>
#include <cstdint>
#include <vector>

#include "bb/engine/boundaries.hpp"
#include "bb/engine/contact.hpp"
#include "bb/engine/energy_ledger.hpp"
#include "bb/engine/materials.hpp"
#include "bb/engine/neighbor_list.hpp"
#include "bb/engine/particles.hpp"
#include "bb/engine/walls.hpp"

namespace bb::engine {

// What one force evaluation reads and writes.
struct ForceInputs {
    Particles& p;        // force, torque, wall springs and wall_force written
    NeighborList& list;  // springs written
    const std::vector<Wall>& walls;
    const MaterialTable& mats;
    double dt = 0;
    PeriodicY periodic;
    bool rolling = false;  // any pair with μ_r > 0
    bool ledger = false;
    int threads = 1;
};

// What it measured besides the forces.
struct ForceSummary {
    long long contacts = 0;
    double halo_fraction = 0;  // share of pair contributions buffered across chunks
    double max_overlap = 0;    // max δ / min(R_i, R_j) of this evaluation
};

class ForceLoop {
  public:
    static constexpr int kChunks = 64;
    // Splits n particle slots into the fixed chunks (at every neighbour build).
    void set_chunks(size_t n);
    // Evaluates every contact with the law `Law`: Particles::force and torque (contacts only,
    // gravity is the integrator's), the wall loads (`loads`, one per wall) and, with the ledger
    // on, the dissipation, stored energy and wall work of this step (added to `ledger`).
    template <class Law = HertzMindlin>
    ForceSummary run(const ForceInputs& in, std::vector<WallLoad>& loads, EnergyLedger& ledger);

    // A chunk whose share of touching list pairs was below this at its last evaluation is
    // evaluated in two passes: the touching pairs found first, without a branch on the test,
    // then their contacts; at or above it in one, each pair tested and evaluated in turn. Both
    // take every sum in the same order, so the choice moves no bit: it is for speed (two passes
    // gain where most of the list is apart, as with quick's skin of 0.4 d, and lose where most
    // of it touches, as with a skin of 0.1 d on a dense block; engine/README.md, "Force loop").
    // Tests set it to 0 (always one pass) or above 1 (always two) to compare the two.
    double two_pass_below = 1.0 / 3.0;

  private:
    template <class Law, bool Ledger>
    void dispatch(const ForceInputs& in, size_t ledger_classes);
    template <class Law, bool Periodic, bool Rolling, bool Ledger>
    void evaluate(const ForceInputs& in, size_t ledger_classes);
    template <bool Ledger>
    ForceSummary reduce(const ForceInputs& in, std::vector<WallLoad>& loads, EnergyLedger& ledger);

  public:
    // Per-chunk results, summed in chunk order by reduce().
    struct Halo {
        int32_t j;
        Vec3 f, t;
    };
    struct ChunkScratch {
        std::vector<Halo> halo;
        std::vector<int32_t> hits;  // list slots (from the chunk's first) of the pairs in contact
        double touch_share = 0;     // touching share of the chunk's list pairs, last evaluation
        bool two_pass = true;       // this evaluation's way (two_pass_below)
        std::vector<WallLoad> loads;
        std::vector<double> diss_n, diss_t, diss_r;
        double elastic = 0, max_overlap = 0, wall_work = 0;
        long long contacts = 0;
    };

  private:
    std::array<size_t, kChunks + 1> chunk_begin_{};
    std::vector<ChunkScratch> scratch_ = std::vector<ChunkScratch>(kChunks);
    std::vector<double> roll_cap_;  // each body's rolling cap of this step (rolling_cap)
};

}  // namespace bb::engine
