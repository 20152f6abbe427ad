// The shared approach (experiments/src/approach.hpp): a baffle run that starts from its free
// twin's saved approach must give the result of a run from the release bit for bit — every
// series, every summary metric, the end reason — and say that it was branched. A stale or
// broken approach must never be used.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "approach.hpp"
#include "catalog.hpp"
#include "results_file.hpp"
#include "run.hpp"
#include "scratch.hpp"
#include "smoke_runs.hpp"

namespace fs = std::filesystem;
using namespace bb;
using namespace bb::exp;
using namespace bb::test;

TEST(SharedApproach, TheBaffleResultIsBitwiseTheUnsharedOne) {
    const fs::path dir = scratch_dir("shared_approach");
    const fs::path cache = dir / "cache";
    const Case& baffle = find_case("mono-d10-a35-baffle");
    const Case& free_twin = find_case("mono-d10-a35-free");

    RunOptions unshared = smoke_options(dir / "unshared", cache);
    unshared.share_approach = false;
    run_case(baffle, unshared);

    const RunOptions shared = smoke_options(dir / "shared", cache);
    run_case(free_twin, shared);
    const std::string approach = approach_path(shared.out_dir, baffle);
    ASSERT_TRUE(fs::exists(approach)) << "the free run saved no approach";
    run_case(baffle, shared);
    EXPECT_FALSE(fs::exists(approach)) << "a used approach is removed";

    const results::Opened a = results::open(result_path(unshared.out_dir, baffle.name));
    const results::Opened b = results::open(result_path(shared.out_dir, baffle.name));
    ASSERT_TRUE(a.ok() && b.ok());
    const results::Result& ra = a.file->header();
    const results::Result& rb = b.file->header();
    expect_same_run(*a.file, *b.file);
    EXPECT_GT(ra.summary.at("F_R1_peak"), 0.0);  // the rows were hit after the branch
    EXPECT_EQ(rb.strings.count("approach"), 1u);
    EXPECT_EQ(ra.strings.count("approach"), 0u);
    // The branched run's own work excludes the approach's.
    EXPECT_GT(rb.numbers.at("approach_time"), 0.5);
    EXPECT_NEAR(rb.numbers.at("particle_steps") + rb.numbers.at("approach_particle_steps"),
                ra.numbers.at("particle_steps"), 0.5);
    fs::remove_all(dir);
}

TEST(SharedApproach, AnApproachOfOtherParametersOrABrokenOneIsNotUsed) {
    const fs::path dir = scratch_dir("shared_approach_stale");
    const Case& baffle = find_case("mono-d10-a35-baffle");
    Approach a;
    a.key = "pair=mono-d10-a35 probes=0 other";
    a.engine_state = "not a state";
    const std::string path = (dir / "mono-d10-a35.approach").string();
    write_approach(path, a);
    std::string why;
    const Fidelity f = fidelity_for(smoke_options(dir, dir / "cache"));
    EXPECT_FALSE(read_approach(path, pair_key(baffle, f), why));
    EXPECT_EQ(why, "made with other parameters");
    // Truncated: never half-read.
    a.key = pair_key(baffle, f);
    write_approach(path, a);
    ASSERT_TRUE(read_approach(path, a.key, why)) << why;
    fs::resize_file(path, fs::file_size(path) - 3);
    EXPECT_FALSE(read_approach(path, a.key, why));
    EXPECT_NE(why.find("unreadable"), std::string::npos) << why;
    // No file: no reason either.
    EXPECT_FALSE(read_approach((dir / "none.approach").string(), a.key, why));
    EXPECT_EQ(why, "");
    fs::remove_all(dir);
}
