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
#if defined(__AVX512F__) && defined(__AVX512VL__)
#include <immintrin.h>
#define BB_SIMD_PAIR_FILTER 1
#endif

#include "bb/engine/boundaries.hpp"
#include "bb/engine/vec3.hpp"

namespace bb::engine {

// The pair filter of CellGrid::for_rows tests eight candidates at once where the build targets
// AVX-512 (-march=native on a CPU that has it): the same operations in the same order as the
// scalar test, so the same pairs, bit for bit (tests/engine/test_simd_pair_filter.cpp). Tests
// switch it off to compare; it is on otherwise (and absent without AVX-512).
inline bool& simd_pair_filter() {
    static bool on = true;
    return on;
}
inline constexpr bool kHasSimdPairFilter =
#ifdef BB_SIMD_PAIR_FILTER
    true;
#else
    false;
#endif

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
#ifdef BB_SIMD_PAIR_FILTER
        const bool simd = simd_pair_filter();
#endif
        for (int k = 0; k < st.runs; ++k) {
            int64_t j = std::max(st.begin[k], first);
#ifdef BB_SIMD_PAIR_FILTER
            // Eight candidates at a time: d = x_i − x_j (the periodic image as below), cut =
            // (R_i + R_j) + skin, kept when (d_x² + d_y²) + d_z² < cut², each operation rounded
            // as in the scalar loop (no fusing: -ffp-contract=off), the kept slots stored in
            // order.
            if (simd && st.end[k] - j >= 8) {
                const __m512i idx = _mm512_setr_epi64(0, 3, 6, 9, 12, 15, 18, 21);
                const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
                // Masked forms with every lane on: the plain gather and round leave their
                // source undefined, which GCC 12 reports as maybe uninitialised.
                const __mmask8 all = 0xFF;
                const __m512d z = _mm512_setzero_pd();
                const __m512d px = _mm512_set1_pd(xi.x), py = _mm512_set1_pd(xi.y),
                              pz = _mm512_set1_pd(xi.z), pr = _mm512_set1_pd(ri),
                              ps = _mm512_set1_pd(skin), pL = _mm512_set1_pd(L_),
                              pinv = _mm512_set1_pd(invL_);
                for (; st.end[k] - j >= 8; j += 8) {
                    const double* b = &pos[j].x;
                    const __m512d dx =
                        _mm512_sub_pd(px, _mm512_mask_i64gather_pd(z, all, idx, b, 8));
                    __m512d dy = _mm512_sub_pd(py, _mm512_mask_i64gather_pd(z, all, idx, b + 1, 8));
                    const __m512d dz =
                        _mm512_sub_pd(pz, _mm512_mask_i64gather_pd(z, all, idx, b + 2, 8));
                    if (periodic_) {
                        const __m512d img = _mm512_maskz_roundscale_pd(
                            all, _mm512_mul_pd(dy, pinv),
                            _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
                        dy = _mm512_sub_pd(dy, _mm512_mul_pd(pL, img));
                    }
                    const __m512d cut =
                        _mm512_add_pd(_mm512_add_pd(pr, _mm512_loadu_pd(rad + j)), ps);
                    const __m512d dd =
                        _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                                      _mm512_mul_pd(dz, dz));
                    const __mmask8 keep =
                        _mm512_cmp_pd_mask(dd, _mm512_mul_pd(cut, cut), _CMP_LT_OQ);
                    _mm256_mask_compressstoreu_epi32(
                        o + cnt, keep,
                        _mm256_add_epi32(_mm256_set1_epi32(static_cast<int32_t>(j)), lane));
                    cnt += static_cast<size_t>(__builtin_popcount(keep));
                }
            }
#endif
            for (; j < st.end[k]; ++j) {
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
