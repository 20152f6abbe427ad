#pragma once
// The paper's flume ("Numerical model based on the DEM", Fig. 1; experiments/README.md), in model
// coordinates: base z = 0, x downslope, y across. Block from x = 0 (back wall) to the gate at
// x = 0.4 m; R1's upstream face 1.9 m downstream of the gate; R2 L_B = 0.21 m behind R1; distal
// end (outlet) at x = 4.0 m; energy datum at the distal end (x = 4, z = 0), as the paper's Eq. 3.
#include <string>
#include <vector>

#include "bb/engine/simulation.hpp"
#include "catalog.hpp"
#include "fidelity.hpp"
#include "paper.hpp"

namespace bb::exp {

namespace flume {
inline constexpr double kGateX = paper::kBlockLength;
inline constexpr double kR1X = kGateX + paper::kGateToR1;  // upstream face of R1
inline constexpr double kRowSpacing = paper::kRowSpacing;  // L_B, face to face
inline constexpr double kR2X = kR1X + kRowSpacing;
inline constexpr double kBaffleSize = paper::kBaffleSize;  // 30 x 30 mm blocks
inline constexpr double kSlit = paper::kSlit;              // S_B
inline constexpr double kPeriod = kSlit + kBaffleSize;
inline constexpr double kBaffleHeight = 1.0;  // never overtopped (run-up < 0.55 m)
inline constexpr double kEndX = paper::kFlumeLength;
inline constexpr double kPaperWidth = paper::kFlumeWidth;    // W_F
inline constexpr double kPaperMass = paper::kReleaseMass;    // kg for W_F
inline constexpr double kDensity = paper::kParticleDensity;  // ρ_s
inline constexpr double kStaticSpeed = 0.1;  // m/s: a baffle-contact particle slower is "static"
}  // namespace flume

// Table 1 materials, every Young's modulus multiplied by `young_factor` (< 1 softens) but not
// below `floor` when softened: uniform scaling would make the 1 GPa barrier 50x softer than
// the particles and its contacts overlap far beyond Hertz's range.
engine::MaterialTable table1_materials(double young_factor, double floor, int& particle,
                                       int& flume_m, int& barrier);

// Baffle y-centres for a width of `periods` periods: R1 at -W/2 + 0.025 + k·0.1, R2 staggered by
// half a period (Ng et al. 2014 layout; the paper does not print the lateral offset — our choice).
std::vector<double> baffle_centres(int row, int periods);

// A settled packing: 40 kg × (width/0.3) of spheres between side walls and the gate.
struct Packing {
    std::vector<engine::Vec3> pos;
    std::vector<double> radius;
    std::vector<int> species;  // index into Case::mix
    double height = 0;         // top of the block (95th percentile of z + r)
    double settle_time = 0;
    std::string key;  // everything it depends on
};

// Loads the packing from the cache (cache/packing-<size>-<hash>.h5) or makes it and caches it.
// A cache file whose stored key differs, or that is incomplete, is never used.
// Spheres per species of the case's packing (Table 2 read as mass fractions, the simulated width's
// share of the paper's mass): what the packing holds and what sweep and tradeoff estimate with.
std::vector<long> species_counts(const Case& c, const Fidelity& f);
long particle_count(const Case& c, const Fidelity& f);

// The cache file the packing of (c, f) is stored in.
std::string packing_path(const Case& c, const Fidelity& f, const std::string& cache_dir);
Packing settled_packing(const Case& c, const Fidelity& f, const std::string& cache_dir, int threads,
                        bool verbose);

}  // namespace bb::exp
