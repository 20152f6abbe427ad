#pragma once
// The flume scene's materials, baffle layout and settled packing (geometry: flume_geometry.hpp).
#include <optional>
#include <string>
#include <vector>

#include "bb/engine/simulation.hpp"
#include "catalog.hpp"
#include "fidelity.hpp"
#include "flume_geometry.hpp"

namespace bb::exp {

class RestCensus;
struct CasePlan;

// Table 1 materials, every Young's modulus multiplied by `young_factor` (< 1 softens) but not
// below `floor` when softened: uniform scaling would make the 1 GPa barrier 50x softer than
// the particles and its contacts overlap far beyond Hertz's range.
engine::MaterialTable table1_materials(double young_factor, double floor, int& particle,
                                       int& flume_m, int& barrier);
// The same with a choice of friction: `rolling` false sets every rolling coefficient to 0 (the
// rolling choice "none"); `sphere_friction` false sets the sphere-sphere sliding and rolling
// friction to 0 (the "frictionless" packing preparation).
engine::MaterialTable table1_materials(double young_factor, double floor, int& particle,
                                       int& flume_m, int& barrier, bool rolling,
                                       bool sphere_friction);

// Baffle y-centres for a width of `periods` periods: R1 at -W/2 + 0.025 + k·0.1, R2 staggered by
// half a period (Ng et al. 2014 layout; the paper does not print the lateral offset — our choice:
// `aligned` puts R2 behind R1's baffles instead, the r2_layout choice "aligned").
std::vector<double> baffle_centres(int row, int periods, bool aligned = false);

// A settled packing: 40 kg × (width/0.3) of spheres between side walls and the gate.
struct Packing {
    std::vector<engine::Vec3> pos;
    std::vector<double> radius;
    std::vector<int> species;  // index into Case::mix
    double height = 0;         // top of the block (95th percentile of z + r)
    double settle_time = 0;
    std::string key;  // everything it depends on
};

// Spheres in the case's packing (CasePlan::particles: Table 2 read as mass fractions of the
// simulated width's share of the paper's mass), for callers without a plan.
long particle_count(const Case& c, const Fidelity& f);

// Everything the packing of a plan depends on, stored in its cache file (plan_case keeps it as
// CasePlan::packing_key); the (c, f) forms resolve the plan first.
std::string packing_key(const CasePlan& plan);
std::string packing_key(const Case& c, const Fidelity& f);
// The cache file the packing of a plan is stored in.
std::string packing_path(const CasePlan& plan, const std::string& cache_dir);
std::string packing_path(const Case& c, const Fidelity& f, const std::string& cache_dir);

// Loads the packing from the cache (cache/packing-<size>-<hash>.h5) or makes it and caches it.
// A cache file is used only when it is complete, its stored key is this packing's, its checksum
// matches its data and its spheres are a valid start (packing_problem); any other is rebuilt,
// saying why. One process at a time prepares a cache file (a lock, <file>.lock): a second one
// waits for it and then loads what it wrote. A cache file of an older version without a checksum
// is used if its spheres are valid, and gets one.
// With `census`, a packing prepared here (not one loaded from the cache) is booked in it as the
// phase "packing: settling" (rest_census.hpp; the census changes nothing).
Packing settled_packing(const CasePlan& plan, const std::string& cache_dir, int threads,
                        bool verbose, RestCensus* census = nullptr);
Packing settled_packing(const Case& c, const Fidelity& f, const std::string& cache_dir, int threads,
                        bool verbose, RestCensus* census = nullptr);

// The cache file format: datasets position (N x 3), radius, species; attributes key, height,
// settle_time, checksum (FNV-1a of the three datasets' bytes and the key, 16 hex digits),
// complete = 1. Written atomically.
void write_packing_cache(const std::string& path, const Packing& p);
// True with the packing stored in `path` for (c, f) in `out`; false with the reason in `why`
// (missing, stale, partial, checksum mismatch, or the packing_problem). `no_checksum` is set for
// an older file that has none (accepted when its spheres are valid).
bool read_packing_cache(const std::string& path, const CasePlan& plan, Packing& out,
                        std::string& why, bool& no_checksum);
bool read_packing_cache(const std::string& path, const Case& c, const Fidelity& f, Packing& out,
                        std::string& why, bool& no_checksum);
// Why `p` cannot start a run of (c, f), naming the spheres ("" when it can): sphere counts and
// radii per species, finite positions, no sphere reaching into the block's walls (base, back wall,
// gate, side walls) or into another sphere by more than the engine's overlap limit (0.3 of the
// smaller radius: the overlap watchdog would stop the run at its first step).
std::string packing_problem(const Packing& p, const CasePlan& plan);
std::string packing_problem(const Packing& p, const Case& c, const Fidelity& f);

}  // namespace bb::exp
