#pragma once
// Neighbour search (engine/README.md, "Neighbour search"): linked cells over the particles'
// bounding box, a counting sort of the particle slots by cell (memory locality), and a half
// Verlet list (pairs i < j closer than R_i + R_j + skin, CSR rows) that carries each pair's
// tangential spring from one build to the next and across the periodic boundary.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "bb/engine/boundaries.hpp"
#include "bb/engine/vec3.hpp"

namespace bb::engine {

// The cell grid of one build. Cells are at least the largest pair cutoff 2 R_max + skin wide
// (wider when there would be more than 4 N + 1024 of them: sparse, spread-out scenes); in a
// periodic y the cells tile the period exactly (one cell across when fewer than 3 fit).
class CellGrid {
  public:
    // Sizes the grid for n particles with bounding box [lo, hi] and largest radius rmax.
    void size(const Vec3& lo, const Vec3& hi, double rmax, double skin, size_t n,
              const PeriodicY& periodic);
    long cell_of(const Vec3& x) const {
        const long ix = std::clamp(static_cast<long>((x.x - lo_.x) / h_), 0L, nx_ - 1);
        const long iy = std::clamp(static_cast<long>((x.y - ylo_) / hy_), 0L, ny_ - 1);
        const long iz = std::clamp(static_cast<long>((x.z - lo_.z) / h_), 0L, nz_ - 1);
        return (ix * ny_ + iy) * nz_ + iz;
    }
    // Counting sort by cell of the slots `keep` (positions pos[keep[k]]): returns the
    // permutation new slot -> old slot and records where each cell's run of new slots starts.
    std::vector<int32_t> sort(const std::vector<int32_t>& keep, const Vec3* pos);
    // Calls emit(j) for every j > i (new slots, after the sort) within R_i + R_j + skin of i, in
    // a fixed order: the 27 (or 9) neighbouring cells, each in slot order.
    template <class Emit>
    void for_candidates(size_t i, const Vec3* pos, const double* rad, double skin,
                        Emit&& emit) const;

  private:
    Vec3 lo_;
    double ylo_ = 0, h_ = 1, hy_ = 1, L_ = 0, invL_ = 0;
    long nx_ = 1, ny_ = 1, nz_ = 1;
    bool periodic_ = false;
    std::vector<int64_t> cell_start_;
};

// The half neighbour list with one tangential spring per pair.
class NeighborList {
  public:
    // Builds the list over the n sorted particles and carries the springs of the previous list
    // over (perm: new slot -> old slot, as the previous list was indexed; a pair stored in the
    // partner's row before is seen from the other side, so its spring changes sign).
    void build(const CellGrid& grid, const Vec3* pos, const double* rad, size_t n, double skin,
               const std::vector<int32_t>& perm, int nthreads);
    size_t pairs() const { return nbr_.size(); }
    const std::vector<int64_t>& row_start() const { return row_start_; }
    const std::vector<int32_t>& neighbors() const { return nbr_; }
    std::vector<Vec3>& springs() { return xi_; }
    const std::vector<Vec3>& springs() const { return xi_; }

  private:
    friend struct StateAccess;  // checkpoints (checkpoint.cpp)
    void fill_rows(const CellGrid& grid, const Vec3* pos, const double* rad, size_t n, double skin,
                   int nthreads);
    void carry_springs(const std::vector<int64_t>& old_start, const std::vector<int32_t>& old_nbr,
                       const std::vector<Vec3>& old_xi, const std::vector<int32_t>& perm,
                       int nthreads);
    std::vector<int64_t> row_start_;  // CSR: row i is nbr_[row_start_[i] .. row_start_[i+1])
    std::vector<int32_t> nbr_;
    std::vector<Vec3> xi_;
    // Scratch of the build, kept to spare allocations.
    std::vector<std::vector<int32_t>> block_nbr_;
    std::vector<int32_t> inv_;
    size_t nbr_capacity_ = 0;
};

template <class Emit>
void CellGrid::for_candidates(size_t i, const Vec3* pos, const double* rad, double skin,
                              Emit&& emit) const {
    const Vec3 xi = pos[i];
    const long c = cell_of(xi);
    const long iz0 = c % nz_, iy0 = (c / nz_) % ny_, ix0 = c / (nz_ * ny_);
    const long dy_lo = ny_ == 1 ? 0 : -1, dy_hi = ny_ == 1 ? 0 : 1;
    for (long dx = -1; dx <= 1; ++dx) {
        const long ix = ix0 + dx;
        if (ix < 0 || ix >= nx_) continue;
        for (long dy = dy_lo; dy <= dy_hi; ++dy) {
            long iy = iy0 + dy;
            if (periodic_) {
                iy = (iy + ny_) % ny_;
            } else if (iy < 0 || iy >= ny_) {
                continue;
            }
            for (long dz = -1; dz <= 1; ++dz) {
                const long iz = iz0 + dz;
                if (iz < 0 || iz >= nz_) continue;
                const size_t cc = static_cast<size_t>((ix * ny_ + iy) * nz_ + iz);
                for (int64_t j = std::max<int64_t>(cell_start_[cc], static_cast<int64_t>(i) + 1);
                     j < cell_start_[cc + 1]; ++j) {
                    Vec3 d = xi - pos[j];
                    if (periodic_) d.y -= L_ * std::nearbyint(d.y * invL_);
                    const double cut = rad[i] + rad[j] + skin;
                    if (dot(d, d) < cut * cut) emit(static_cast<int32_t>(j));
                }
            }
        }
    }
}

}  // namespace bb::engine
