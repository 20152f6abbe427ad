#include "bb/engine/neighbor_list.hpp"

#include <algorithm>

namespace bb::engine {

void CellGrid::size(const Vec3& lo, const Vec3& hi, double rmax, double skin, size_t n,
                    const PeriodicY& periodic) {
    lo_ = lo;
    periodic_ = periodic.on;
    L_ = periodic.length();
    invL_ = periodic_ ? 1.0 / L_ : 0.0;
    double h = 2 * rmax + skin;
    auto dims = [&]() {
        nx_ = n ? static_cast<long>((hi.x - lo.x) / h) + 1 : 1;
        nz_ = n ? static_cast<long>((hi.z - lo.z) / h) + 1 : 1;
        if (periodic_) {
            ny_ = static_cast<long>(L_ / h);
            if (ny_ < 3) ny_ = 1;
            hy_ = L_ / static_cast<double>(ny_);
        } else {
            ny_ = n ? static_cast<long>((hi.y - lo.y) / h) + 1 : 1;
            hy_ = h;
        }
    };
    dims();
    const double cap = 4.0 * static_cast<double>(n) + 1024;
    while (static_cast<double>(nx_) * ny_ * nz_ > cap) {
        h *= 1.25;
        dims();
    }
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
    const std::vector<int64_t> old_start = std::move(row_start_);
    const std::vector<int32_t> old_nbr = std::move(nbr_);
    const std::vector<Vec3> old_xi = std::move(xi_);
    const size_t old_rows = old_start.empty() ? 0 : old_start.size() - 1;

    // Two passes (count, fill).
    row_start_.assign(n + 1, 0);
#pragma omp parallel for schedule(static) num_threads(nthreads) if (nthreads > 1)
    for (size_t i = 0; i < n; ++i) {
        int64_t cnt = 0;
        grid.for_candidates(i, pos, rad, skin, [&](int32_t) { ++cnt; });
        row_start_[i + 1] = cnt;
    }
    for (size_t i = 0; i < n; ++i) row_start_[i + 1] += row_start_[i];
    nbr_.assign(static_cast<size_t>(row_start_[n]), 0);
    xi_.assign(static_cast<size_t>(row_start_[n]), Vec3{});
#pragma omp parallel for schedule(static) num_threads(nthreads) if (nthreads > 1)
    for (size_t i = 0; i < n; ++i) {
        int64_t k = row_start_[i];
        grid.for_candidates(i, pos, rad, skin,
                            [&](int32_t j) { nbr_[static_cast<size_t>(k++)] = j; });
        // Carry the tangential springs over (looked up by old slots; the pair may have been
        // stored in the partner's row, from its side: then the spring changes sign).
        const size_t oi = static_cast<size_t>(perm[i]);
        for (int64_t kk = row_start_[i]; kk < row_start_[i + 1]; ++kk) {
            const size_t oj =
                static_cast<size_t>(perm[static_cast<size_t>(nbr_[static_cast<size_t>(kk)])]);
            bool found = false;
            if (oi < old_rows)
                for (int64_t q = old_start[oi]; q < old_start[oi + 1]; ++q)
                    if (static_cast<size_t>(old_nbr[static_cast<size_t>(q)]) == oj) {
                        xi_[static_cast<size_t>(kk)] = old_xi[static_cast<size_t>(q)];
                        found = true;
                        break;
                    }
            if (!found && oj < old_rows)
                for (int64_t q = old_start[oj]; q < old_start[oj + 1]; ++q)
                    if (static_cast<size_t>(old_nbr[static_cast<size_t>(q)]) == oi) {
                        xi_[static_cast<size_t>(kk)] = -old_xi[static_cast<size_t>(q)];
                        break;
                    }
        }
    }
}

}  // namespace bb::engine
