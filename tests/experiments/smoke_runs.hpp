#pragma once
// Helpers of the tests that compare whole runs bit for bit (shared approach, resumed runs): the
// smoke profile run past the impact on R1, and bitwise equality of series.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "results_file.hpp"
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

// Every series and summary metric of two results files bit for bit, and the end reason and the
// largest overlap alike.
inline void expect_same_run(const results::File& a, const results::File& b) {
    ASSERT_EQ(a.series_names(), b.series_names());
    for (const std::string& name : a.series_names()) {
        const std::vector<double>* va = a.series(name);
        const std::vector<double>* vb = b.series(name);
        ASSERT_TRUE(va && vb) << name;
        EXPECT_TRUE(same_bits(*va, *vb)) << name;
    }
    const results::Result& ra = a.header();
    const results::Result& rb = b.header();
    ASSERT_EQ(ra.summary.size(), rb.summary.size());
    for (const auto& [name, v] : ra.summary)
        EXPECT_TRUE(same_bits({v}, {rb.summary.at(name)}))
            << name << ": " << v << " vs " << rb.summary.at(name);
    EXPECT_EQ(ra.strings.at("end_reason"), rb.strings.at("end_reason"));
    EXPECT_EQ(ra.numbers.at("max_overlap_ratio"), rb.numbers.at("max_overlap_ratio"));
}

}  // namespace bb::test
