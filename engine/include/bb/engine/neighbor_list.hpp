#pragma once
// Neighbour search (engine/README.md, "Neighbour search"): linked cells over the particles'
// bounding box, a counting sort of the particle slots by cell (memory locality), and a half
// Verlet list (pairs i < j closer than R_i + R_j + skin, CSR rows) that carries each pair's
// tangential spring from one build to the next and across the periodic boundary.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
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
    // Appends to `out`, for each slot i in [a, b) in order (new slots, after the sort), every
    // j > i within R_i + R_j + skin of i, in a fixed order (the 27, or 9, neighbouring cells,
    // each in slot order), and then calls row_done(i, number of entries of out so far).
    template <class RowDone>
    void for_rows(size_t a, size_t b, const Vec3* pos, const double* rad, double skin,
                  std::vector<int32_t>& out, RowDone&& row_done) const;

    // Cells along x, y, z, and the slots [first, second) of cell c after the sort.
    long cells_x() const { return nx_; }
    long cells_y() const { return ny_; }
    long cells_z() const { return nz_; }
    std::pair<int64_t, int64_t> slots_of_cell(long c) const {
        return {cell_start_[static_cast<size_t>(c)], cell_start_[static_cast<size_t>(c) + 1]};
    }

  private:
    // The candidate slots of the particles of cell c: one run per neighbouring (x, y) column in
    // visiting order, its cells z-1 .. z+1 together (z is the fastest cell index, so they are
    // contiguous and in the order the cells would be visited one by one).
    struct Stencil {
        int64_t begin[9], end[9];
        int runs = 0;
    };
    Stencil stencil(long c) const;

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
    std::vector<int64_t> old_start_;  // the previous build's list, during a build
    std::vector<int32_t> old_nbr_;
    std::vector<Vec3> old_xi_;
    std::vector<int32_t> inv_;
    size_t nbr_capacity_ = 0;
};

inline CellGrid::Stencil CellGrid::stencil(long c) const {
    Stencil s;
    const long iz0 = c % nz_, iy0 = (c / nz_) % ny_, ix0 = c / (nz_ * ny_);
    const long dy_lo = ny_ == 1 ? 0 : -1, dy_hi = ny_ == 1 ? 0 : 1;
    const size_t z_lo = static_cast<size_t>(std::max(iz0 - 1, 0L)),
                 z_hi = static_cast<size_t>(std::min(iz0 + 1, nz_ - 1));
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
            const size_t col = static_cast<size_t>((ix * ny_ + iy) * nz_);
            s.begin[s.runs] = cell_start_[col + z_lo];
            s.end[s.runs] = cell_start_[col + z_hi + 1];
            ++s.runs;
        }
    }
    return s;
}

template <class RowDone>
void CellGrid::for_rows(size_t a, size_t b, const Vec3* pos, const double* rad, double skin,
                        std::vector<int32_t>& out, RowDone&& row_done) const {
    if (a >= b) return;
    // The cell of slot a, then walk the cells along with the slots (the sort made them
    // contiguous); the stencil is the same for every particle of a cell.
    const int64_t* cs = cell_start_.data();
    const size_t ncell = cell_start_.size() - 1;
    long c =
        static_cast<long>(std::upper_bound(cs, cs + ncell + 1, static_cast<int64_t>(a)) - cs - 1);
    Stencil st = stencil(c);
    size_t cnt = out.size();
    for (size_t i = a; i < b; ++i) {
        if (static_cast<int64_t>(i) >= cs[c + 1]) {
            while (static_cast<int64_t>(i) >= cs[c + 1]) ++c;
            st = stencil(c);
        }
        const Vec3 xi = pos[i];
        const double ri = rad[i];
        const int64_t first = static_cast<int64_t>(i) + 1;
        // Room for every candidate, so that each one is written and kept or overwritten
        // without a branch on the test.
        size_t bound = 0;
        for (int k = 0; k < st.runs; ++k)
            bound +=
                static_cast<size_t>(std::max<int64_t>(st.end[k] - std::max(st.begin[k], first), 0));
        if (cnt + bound > out.size()) out.resize(std::max(2 * out.size(), cnt + bound));
        int32_t* o = out.data();
        for (int k = 0; k < st.runs; ++k) {
            for (int64_t j = std::max(st.begin[k], first); j < st.end[k]; ++j) {
                Vec3 d = xi - pos[j];
                if (periodic_) d.y -= L_ * std::nearbyint(d.y * invL_);
                const double cut = ri + rad[j] + skin;
                o[cnt] = static_cast<int32_t>(j);
                cnt += dot(d, d) < cut * cut;
            }
        }
        row_done(i, cnt);
    }
    out.resize(cnt);
}

}  // namespace bb::engine
