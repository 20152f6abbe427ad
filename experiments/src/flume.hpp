#pragma once
// The flume scene's materials, baffle layout and settled packing (geometry: flume_geometry.hpp).
#include <string>
#include <vector>

#include "bb/engine/simulation.hpp"
#include "catalog.hpp"
#include "fidelity.hpp"
#include "flume_geometry.hpp"

namespace bb::exp {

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
