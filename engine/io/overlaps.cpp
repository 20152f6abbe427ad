#include "io/overlaps.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace bb::io {

namespace {
struct Grid {
    double cell = 1, lo[3] = {0, 0, 0};
    long ny = 0;  // periodic cells along y (0: not periodic)
    std::unordered_map<uint64_t, std::vector<size_t>> cells;

    long index(double x, int axis) const {
        return static_cast<long>(std::floor((x - lo[axis]) / cell));
    }
    long wrap_y(long iy) const { return ny > 0 ? ((iy % ny) + ny) % ny : iy; }
    // 21 bits per axis: cells 2^21 apart share a key, which only adds candidates (each pair's
    // distance is computed exactly).
    static uint64_t key(long ix, long iy, long iz) {
        auto u = [](long v) { return static_cast<uint64_t>(v + (1L << 20)) & 0x1FFFFF; };
        return u(ix) | (u(iy) << 21) | (u(iz) << 42);
    }
};
}  // namespace

std::vector<Overlap> find_overlaps(const SphereSet& s, double min_ratio, size_t max_pairs) {
    const auto& x = *s.xyz;
    const auto& r = *s.radius;
    const size_t n = r.size();
    std::vector<Overlap> out;
    if (n < 2) return out;
    Grid g;
    double rmax = 0;
    for (size_t i = 0; i < n; ++i) rmax = std::max(rmax, r[i]);
    for (int a = 0; a < 3; ++a) {
        g.lo[a] = x[static_cast<size_t>(a)];
        for (size_t i = 0; i < n; ++i)
            g.lo[a] = std::min(g.lo[a], x[3 * i + static_cast<size_t>(a)]);
    }
    // Two spheres that touch are closer than 2 rmax: with cells of that size, partners are in
    // the same or a neighbouring cell.
    g.cell = std::max(2 * rmax, 1e-300);
    const double L = s.y_hi - s.y_lo;
    if (s.periodic_y) {
        g.lo[1] = s.y_lo;
        g.ny = std::max(1L, static_cast<long>(std::floor(L / g.cell)));
    }
    auto y_of = [&](size_t i) {
        const double y = x[3 * i + 1];
        return s.periodic_y ? s.y_lo + std::fmod(std::fmod(y - s.y_lo, L) + L, L) : y;
    };
    // Periodic cells span L / ny >= cell along y.
    const double cell_y = s.periodic_y ? L / static_cast<double>(g.ny) : g.cell;
    auto iy_of = [&](size_t i) {
        return g.wrap_y(static_cast<long>(std::floor((y_of(i) - g.lo[1]) / cell_y)));
    };
    for (size_t i = 0; i < n; ++i)
        g.cells[Grid::key(g.index(x[3 * i], 0), iy_of(i), g.index(x[3 * i + 2], 2))].push_back(i);
    for (size_t i = 0; i < n; ++i) {
        const long ix = g.index(x[3 * i], 0), iy = iy_of(i), iz = g.index(x[3 * i + 2], 2);
        std::vector<uint64_t> seen;
        for (long dx = -1; dx <= 1; ++dx)
            for (long dy = -1; dy <= 1; ++dy)
                for (long dz = -1; dz <= 1; ++dz) {
                    const uint64_t k = Grid::key(ix + dx, g.wrap_y(iy + dy), iz + dz);
                    if (std::find(seen.begin(), seen.end(), k) != seen.end()) continue;  // ny < 3
                    seen.push_back(k);
                    const auto it = g.cells.find(k);
                    if (it == g.cells.end()) continue;
                    for (size_t j : it->second) {
                        if (j <= i) continue;
                        double d[3] = {x[3 * j] - x[3 * i], y_of(j) - y_of(i),
                                       x[3 * j + 2] - x[3 * i + 2]};
                        if (s.periodic_y) d[1] -= L * std::round(d[1] / L);
                        const double dist = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                        const double ratio = (r[i] + r[j] - dist) / std::min(r[i], r[j]);
                        if (ratio > min_ratio) out.push_back({i, j, ratio});
                    }
                }
    }
    std::sort(out.begin(), out.end(), [](const Overlap& a, const Overlap& b) {
        return a.ratio != b.ratio ? a.ratio > b.ratio : (a.i != b.i ? a.i < b.i : a.j < b.j);
    });
    if (out.size() > max_pairs) out.resize(max_pairs);
    return out;
}

}  // namespace bb::io
