#include "bb/engine/neighbor_list.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace bb::engine {

void CellGrid::size(const Vec3& lo, const Vec3& hi, double rmax, double skin, size_t n,
                    const PeriodicY& periodic) {
    lo_ = lo;
    periodic_ = periodic.on;
    L_ = periodic.length();
    invL_ = periodic_ ? 1.0 / L_ : 0.0;
    double h = 2 * rmax + skin;
    // Cell counts in double until they are capped: a long would overflow for a span of 1e300.
    double nx = 1, ny = 1, nz = 1;
    auto dims = [&]() {
        nx = n ? std::floor((hi.x - lo.x) / h) + 1 : 1;
        nz = n ? std::floor((hi.z - lo.z) / h) + 1 : 1;
        if (periodic_) {
            ny = std::floor(L_ / h);
            if (ny < 3) ny = 1;
        } else {
            ny = n ? std::floor((hi.y - lo.y) / h) + 1 : 1;
        }
    };
    dims();
    const double cap = 4.0 * static_cast<double>(n) + 1024;
    if (!std::isfinite(nx * ny * nz))
        throw std::invalid_argument("neighbour grid: the particles' span is not finite");
    while (nx * ny * nz > cap) {
        h *= 1.25;
        dims();
    }
    nx_ = static_cast<long>(nx), ny_ = static_cast<long>(ny), nz_ = static_cast<long>(nz);
    hy_ = periodic_ ? L_ / ny : h;
    h_ = h;
    ylo_ = periodic_ ? periodic.lo : lo.y;
}

std::vector<int32_t> CellGrid::sort(const std::vector<int32_t>& keep, const Vec3* pos) {
    const size_t n = keep.size();
    const size_t ncell = static_cast<size_t>(nx_ * ny_ * nz_);
    cell_start_.assign(ncell + 1, 0);
    std::vector<int64_t> cell(n);
    for (size_t k = 0; k < n; ++k) {
        cell[k] = cell_of(pos[static_cast<size_t>(keep[k])]);
        cell_start_[static_cast<size_t>(cell[k]) + 1]++;
    }
    for (size_t c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
    std::vector<int32_t> perm(n);  // new slot -> old slot
    std::vector<int64_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (size_t k = 0; k < n; ++k)
        perm[static_cast<size_t>(fill[static_cast<size_t>(cell[k])]++)] = keep[k];
    return perm;
}

void NeighborList::build(const CellGrid& grid, const Vec3* pos, const double* rad, size_t n,
                         double skin, const std::vector<int32_t>& perm, int nthreads) {
    // The previous list becomes the old one, and the new one is filled into the buffers of the
    // one before (their capacity kept: no allocation once the list has its size).
    row_start_.swap(old_start_);
    nbr_.swap(old_nbr_);
    xi_.swap(old_xi_);
    fill_rows(grid, pos, rad, n, skin, nthreads);
    carry_springs(old_start_, old_nbr_, old_xi_, perm, nthreads);
}

// One pass over the candidates: each thread fills the rows of a contiguous block of particles
// into its own buffer, and the buffers are joined in block order (the rows, and the order within
// each row, are those of a serial pass).
void NeighborList::fill_rows(const CellGrid& grid, const Vec3* pos, const double* rad, size_t n,
                             double skin, int nthreads) {
    row_start_.assign(n + 1, 0);
    // More blocks than threads, taken dynamically: a thread on a free core takes over the blocks
    // of one the scheduler has parked.
    const int blocks = nthreads > 1 ? 8 * nthreads : 1;
    if (blocks == 1) {
        nbr_.clear();
        nbr_.reserve(nbr_capacity_);
        grid.for_rows(0, n, pos, rad, skin, nbr_,
                      [&](size_t i, size_t k) { row_start_[i + 1] = static_cast<int64_t>(k); });
    } else {
        block_nbr_.resize(static_cast<size_t>(blocks));
#pragma omp parallel for schedule(dynamic, 1) num_threads(nthreads)
        for (int t = 0; t < blocks; ++t) {
            std::vector<int32_t>& out = block_nbr_[static_cast<size_t>(t)];
            out.clear();
            const size_t a = n * static_cast<size_t>(t) / static_cast<size_t>(blocks);
            const size_t b = n * static_cast<size_t>(t + 1) / static_cast<size_t>(blocks);
            grid.for_rows(a, b, pos, rad, skin, out, [&](size_t i, size_t k) {
                row_start_[i + 1] = static_cast<int64_t>(k);  // within the block
            });
        }
        size_t total = 0;
        for (int t = 0; t < blocks; ++t) {
            const size_t a = n * static_cast<size_t>(t) / static_cast<size_t>(blocks);
            const size_t b = n * static_cast<size_t>(t + 1) / static_cast<size_t>(blocks);
            for (size_t i = a; i < b; ++i) row_start_[i + 1] += static_cast<int64_t>(total);
            total += block_nbr_[static_cast<size_t>(t)].size();
        }
        nbr_.resize(total);
        size_t at = 0;
        for (const std::vector<int32_t>& out : block_nbr_) {
            std::copy(out.begin(), out.end(), nbr_.begin() + static_cast<std::ptrdiff_t>(at));
            at += out.size();
        }
    }
    nbr_capacity_ = std::max(nbr_capacity_, nbr_.size() + nbr_.size() / 8);
    xi_.assign(nbr_.size(), Vec3{});
}

// Carries the springs of the previous list over. Only a pair in contact at the last force
// evaluation has a spring (the force loop zeroes it when a pair separates), so the old list's
// non-zero springs are moved to their pairs' places in the new rows: old slots a < b (row a)
// become new slots na = inv(a), nb = inv(b); the pair now lives in row min(na, nb), and seen from
// the other side (na > nb) its spring changes sign.
void NeighborList::carry_springs(const std::vector<int64_t>& old_start,
                                 const std::vector<int32_t>& old_nbr,
                                 const std::vector<Vec3>& old_xi, const std::vector<int32_t>& perm,
                                 int nthreads) {
    const size_t old_rows = old_start.empty() ? 0 : old_start.size() - 1;
    if (old_rows == 0) return;
    // Old slot -> new slot (-1: deleted at the outlet).
    inv_.assign(old_rows, -1);
    for (size_t i = 0; i < perm.size(); ++i)
        if (static_cast<size_t>(perm[i]) < old_rows)
            inv_[static_cast<size_t>(perm[i])] = static_cast<int32_t>(i);
    const int32_t* inv = inv_.data();
    const int64_t* rs = row_start_.data();
    const int32_t* nb = nbr_.data();
    Vec3* xi = xi_.data();
    // Every old pair maps to its own new place: the writes never collide.
#pragma omp parallel for schedule(dynamic, 256) num_threads(nthreads) if (nthreads > 1)
    for (size_t a = 0; a < old_rows; ++a) {
        const int32_t na = inv[a];
        if (na < 0) continue;
        for (int64_t q = old_start[a]; q < old_start[a + 1]; ++q) {
            const Vec3& s = old_xi[static_cast<size_t>(q)];
            if (s.x == 0 && s.y == 0 && s.z == 0) continue;
            const int32_t nbb = inv[old_nbr[static_cast<size_t>(q)]];
            if (nbb < 0) continue;
            const int32_t row = std::min(na, nbb), partner = std::max(na, nbb);
            for (int64_t k = rs[row]; k < rs[row + 1]; ++k)
                if (nb[k] == partner) {
                    xi[k] = na < nbb ? s : -s;
                    break;
                }
        }
    }
}

}  // namespace bb::engine
