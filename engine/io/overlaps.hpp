#pragma once
// Start-state check of spheres read from input (a scene file, a cached packing): the pairs that
// overlap by more than a given share of the smaller radius, worst first, found on a cell grid
// (O(N)). Without it an impossible start (two spheres placed at one point, a corrupted cache)
// reached the engine's overlap watchdog at the first step, whose advice is about stiffness and
// time step.
#include <cstddef>
#include <vector>

namespace bb::io {

struct Overlap {
    size_t i = 0, j = 0;  // i < j, indices into the input
    double ratio = 0;     // (r_i + r_j - |x_i - x_j|) / min(r_i, r_j)
};

struct SphereSet {
    const std::vector<double>* xyz = nullptr;     // 3 per sphere
    const std::vector<double>* radius = nullptr;  // 1 per sphere
    bool periodic_y = false;                      // minimal image in y over [y_lo, y_hi)
    double y_lo = 0, y_hi = 0;
};

// The pairs with ratio > min_ratio, largest ratio first, at most `max_pairs` of them.
std::vector<Overlap> find_overlaps(const SphereSet& s, double min_ratio, size_t max_pairs = 5);

}  // namespace bb::io
