#pragma once
// Helpers of the tests that compare whole runs bit for bit (shared approach, resumed runs): the
// smoke profile run past the impact on R1, and bitwise equality of series.
#include <cstring>
#include <filesystem>
#include <vector>

#include "run.hpp"

namespace bb::test {

inline exp::RunOptions smoke_options(const std::filesystem::path& out,
                                     const std::filesystem::path& cache) {
    exp::RunOptions o;
    o.fidelity = "smoke";
    o.threads = 1;
    o.verbose = false;
    o.out_dir = out.string();
    o.cache_dir = cache.string();
    // The smoke front passes R1 - 0.25 m at ~0.78 s and hits R1 at ~0.85 s: run past the
    // impact, not to the profile's 1.2 s.
    o.max_time = 0.95;
    return o;
}

// Same bits (NaN included) in two series.
inline bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace bb::test
