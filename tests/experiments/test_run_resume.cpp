// Resuming a killed run (experiments/src/resume.hpp): a run stopped right after a checkpoint and
// run again must give the uninterrupted run's result bit for bit — every series, every summary
// metric, the end reason — on both sides of the shared approach (a free run killed before it
// saved the approach still saves it; a branched baffle run keeps its approach's accounting).
// A checkpoint of other parameters, of another revision or a partial one is never used.
#include <gtest/gtest.h>

#include <filesystem>

#include "approach.hpp"
#include "bb/engine/bench.hpp"
#include "bb/engine/simulation.hpp"
#include "catalog.hpp"
#include "io/error.hpp"
#include "results_file.hpp"
#include "resume.hpp"
#include "run.hpp"
#include "scratch.hpp"
#include "smoke_runs.hpp"

namespace fs = std::filesystem;
using namespace bb;
using namespace bb::exp;
using namespace bb::test;

namespace {

// Two results files of the same run, one of it resumed once: bit for bit, the same work.
void expect_same_result(const std::string& pa, const std::string& pb) {
    const results::Opened a = results::open(pa);
    const results::Opened b = results::open(pb);
    ASSERT_TRUE(a.ok() && b.ok()) << pa << " / " << pb;
    expect_same_run(*a.file, *b.file);
    const results::Result& ra = a.file->header();
    const results::Result& rb = b.file->header();
    for (const char* k : {"particle_steps", "neighbour_rebuilds"})
        EXPECT_EQ(ra.numbers.at(k), rb.numbers.at(k)) << k;
    EXPECT_EQ(ra.numbers.at("resumes"), 0.0);
    EXPECT_EQ(rb.numbers.at("resumes"), 1.0);
}

}  // namespace

TEST(RunResume, AResumedRunIsBitwiseTheUninterruptedOne) {
    const fs::path dir = scratch_dir("run_resume");
    const fs::path cache = dir / "cache";
    const Case& free_twin = find_case("mono-d10-a35-free");
    const Case& baffle = find_case("mono-d10-a35-baffle");

    // Uninterrupted: the free run saves the approach, the baffle run branches from it.
    const RunOptions whole = smoke_options(dir / "whole", cache);
    run_case(free_twin, whole);
    run_case(baffle, whole);

    // Killed: the free run before its approach save (~0.78 s), the baffle run after its impact.
    RunOptions killed = smoke_options(dir / "killed", cache);
    const std::string resume_free = resume_path(killed.out_dir, free_twin);
    killed.halt_after_checkpoint_at = 0.4;
    EXPECT_EQ(run_case(free_twin, killed), "");
    EXPECT_TRUE(fs::exists(resume_free));
    EXPECT_FALSE(fs::exists(result_path(killed.out_dir, free_twin.name)));
    EXPECT_FALSE(fs::exists(approach_path(killed.out_dir, baffle)));
    // Plans and lists say where the case will resume (the first sample at or after 0.4 s).
    EXPECT_EQ(resume_note(killed.out_dir, free_twin, fidelity_for(killed)),
              "resumes at t = 0.40 s");
    EXPECT_EQ(resume_note(whole.out_dir, free_twin, fidelity_for(whole)), "");
    killed.halt_after_checkpoint_at = 0;
    run_case(free_twin, killed);
    EXPECT_FALSE(fs::exists(resume_free)) << "a whole run's checkpoint is removed";
    ASSERT_TRUE(fs::exists(approach_path(killed.out_dir, baffle)))
        << "the resumed free run saved no approach";

    killed.halt_after_checkpoint_at = 0.9;
    EXPECT_EQ(run_case(baffle, killed), "");
    killed.halt_after_checkpoint_at = 0;
    run_case(baffle, killed);
    EXPECT_FALSE(fs::exists(resume_path(killed.out_dir, baffle)));

    expect_same_result(result_path(whole.out_dir, free_twin.name),
                       result_path(killed.out_dir, free_twin.name));
    expect_same_result(result_path(whole.out_dir, baffle.name),
                       result_path(killed.out_dir, baffle.name));
    // The branched run's accounting survives the resume: its own work excludes the approach's.
    const results::Opened b = results::open(result_path(killed.out_dir, baffle.name));
    ASSERT_TRUE(b.ok());
    EXPECT_EQ(b.file->header().strings.count("approach"), 1u);
    EXPECT_GT(b.file->header().numbers.at("approach_time"), 0.5);
    fs::remove_all(dir);
}

TEST(RunResume, ACheckpointOfOtherParametersOrRevisionOrAPartialOneIsNotUsed) {
    const fs::path dir = scratch_dir("run_resume_stale");
    fs::create_directories(dir);
    const std::string path = (dir / "mono-d10-a35-free.resume").string();
    RunCheckpoint k;
    k.key = "case=mono-d10-a35-free probes=0 other";
    k.revision = "abc";
    k.engine_state = "not a state";
    write_checkpoint(path, k);
    std::string why;
    EXPECT_FALSE(read_checkpoint(path, "case=mono-d10-a35-free probes=3", "abc", why));
    EXPECT_EQ(why, "made with other parameters");
    k.key = "case=mono-d10-a35-free probes=3";
    write_checkpoint(path, k);
    EXPECT_FALSE(read_checkpoint(path, k.key, "def", why));
    EXPECT_NE(why.find("another program revision (abc"), std::string::npos) << why;
    const auto back = read_checkpoint(path, k.key, "abc", why);
    ASSERT_TRUE(back) << why;
    EXPECT_EQ(back->engine_state, "not a state");
    fs::resize_file(path, fs::file_size(path) - 3);  // a partial file is never half-read
    EXPECT_FALSE(read_checkpoint(path, k.key, "abc", why));
    EXPECT_NE(why.find("unreadable"), std::string::npos) << why;
    EXPECT_FALSE(read_checkpoint((dir / "none.resume").string(), k.key, "abc", why));
    EXPECT_EQ(why, "");
    fs::remove_all(dir);
}

// `run --save-state FILE --save-state-at T` (RunOptions::state_file) writes the engine's state at
// the first sample at or after T and leaves the run as it was; `bench --state FILE` times steps
// from exactly that state (a flowing run's load instead of a block at rest).
TEST(RunResume, ASavedStateIsTheRunsAtThatTimeAndBenchesFromThere) {
    const fs::path dir = scratch_dir("save_state");
    const fs::path cache = dir / "cache";
    const Case& c = find_case("mono-d10-a35-free");
    RunOptions plain = smoke_options(dir / "plain", cache);
    plain.max_time = 0.3;
    plain.share_approach = false;
    run_case(c, plain);
    RunOptions saving = plain;
    saving.out_dir = (dir / "saving").string();
    saving.state_file = (dir / "flow.state").string();
    saving.state_at = 0.2;
    run_case(c, saving);
    {
        const results::Opened a = results::open(result_path(plain.out_dir, c.name));
        const results::Opened b = results::open(result_path(saving.out_dir, c.name));
        ASSERT_TRUE(a.ok() && b.ok());
        expect_same_run(*a.file, *b.file);
    }

    ASSERT_TRUE(fs::exists(saving.state_file));
    engine::Simulation sim(engine::MaterialTable{}, engine::SimulationConfig{});
    sim.restore_state_file(saving.state_file);
    const double interval = fidelity_for(saving).sample_interval;
    EXPECT_GE(sim.time(), 0.2 - 1e-9);
    EXPECT_LT(sim.time(), 0.2 + interval + 1e-9);
    EXPECT_GT(sim.particles().size(), 0u);

    engine::BenchOptions b;
    b.state_file = saving.state_file;
    b.steps = 20;
    b.threads = 1;
    const engine::BenchResult r = engine::run_bench(b);
    EXPECT_EQ(r.particles, static_cast<long long>(sim.particles().size()));
    EXPECT_EQ(r.dt, sim.dt());
    EXPECT_GT(r.start_time, sim.time());  // after the bench's 50 warm-up steps
    EXPECT_GT(r.particle_steps_per_s, 0);
    b.from_csv = "packing.csv";
    EXPECT_THROW(engine::run_bench(b), UserError);
    fs::remove_all(dir);
}
