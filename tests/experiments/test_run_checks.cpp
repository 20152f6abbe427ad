// Run options checked before anything runs, and what a run will cost (issue 15 items 6-10,
// issue 13): every refusal names the option to change; estimates come from measurements and say
// which.
#include <gtest/gtest.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>

#include "catalog.hpp"
#include "estimate.hpp"
#include "fidelity.hpp"
#include "flume.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/h5.hpp"
#include "run.hpp"
#include "scratch.hpp"
#include "sweep.hpp"
#include "validate.hpp"

namespace bb {
void register_experiment_commands(CLI::App& app);
}

namespace fs = std::filesystem;
using namespace bb;
using namespace bb::exp;
using namespace bb::test;

namespace {

// Parses a bafflebench command line (without the program name) and runs its callback; returns
// the error message ("" when it succeeded) and what it printed.
std::string run_cli(const std::string& line, std::string* out = nullptr) {
    CLI::App app;
    app.require_subcommand(1);
    register_experiment_commands(app);
    testing::internal::CaptureStdout();
    const std::string err = message_of([&] { app.parse(line, false); });
    const std::string printed = testing::internal::GetCapturedStdout();
    if (out) *out = printed;
    return err;
}

// T_R = π R sqrt(ρ/G) / (0.1631 ν + 0.8766), G = E / (2 (1 + ν)), written out here from the
// formula (engine/README.md, the Rayleigh time step) rather than taken from
// the engine. Smoke/quick: the particle modulus is 50 GPa x 1e-3 = 50 MPa, at the floor.
double rayleigh_by_hand(double radius) {
    const double E = 5e7, nu = 0.12, rho = 2650;
    const double G = E / (2 * (1 + nu));
    return M_PI * radius * std::sqrt(rho / G) / (0.1631 * nu + 0.8766);
}

}  // namespace

// Item 6: a horizon shorter than one step ran zero steps, skipped the stability check and wrote
// a complete result of NaNs over a good one.
TEST(RunChecks, AZeroStepRunIsRefusedAndTheOldResultIsKept) {
    const Case& c = find_case("mono-d10-a35-free");
    RunOptions o;
    o.fidelity = "smoke";
    o.dt = 1e-3;
    o.max_time = 1e-4;
    const fs::path dir = scratch_dir("checks_zero_step");
    o.out_dir = dir.string();
    o.cache_dir = (dir / "cache").string();
    const std::string result = result_path(o.out_dir, c.name);
    std::ofstream(result) << "a good result";
    const std::string m = message_of([&] { run_case(c, o); });
    EXPECT_TRUE(has(m, "shorter than one time step")) << m;
    EXPECT_TRUE(has(m, "--max-time")) << m;
    std::ifstream f(result);
    EXPECT_EQ(std::string(std::istreambuf_iterator<char>(f), {}), "a good result");
    EXPECT_FALSE(fs::exists(o.cache_dir)) << "refused before preparing a packing";
    fs::remove_all(dir);
}

// Item 10: the stability refusal names --force-dt, at the Rayleigh limit computed by hand.
TEST(RunChecks, TheRayleighLimitIsCheckedUpFrontAndNamesForceDt) {
    const Case& c = find_case("mono-d10-a35-free");
    Fidelity f = load_fidelity("smoke");
    const double tr = rayleigh_by_hand(0.005);
    EXPECT_NEAR(dt_over_rayleigh(c, f) * tr, f.time_step(), 1e-9 * f.time_step());
    RunOptions o;
    f.dt_override = 1.01 * tr;  // 1 % over the engine's limit dt/T_R = 1
    const std::string m = message_of([&] { check_run(c, f, o); });
    EXPECT_TRUE(has(m, "--force-dt")) << m;
    EXPECT_TRUE(has(m, "Rayleigh")) << m;
    f.dt_override = 0.99 * tr;
    EXPECT_EQ(message_of([&] { check_run(c, f, o); }), "");
    f.dt_override = 1.01 * tr;
    f.force_dt = true;
    EXPECT_EQ(message_of([&] { check_run(c, f, o); }), "");
}

// Item 7: a skin beyond kMaxSkinDiameters, and snapshots beyond half the memory, are refused.
TEST(RunChecks, SkinAndSnapshotMemoryAreBounded) {
    const Case& c = find_case("mono-d10-a35-free");
    Fidelity f = load_fidelity("smoke");
    RunOptions o;
    f.skin_override = 1.0;
    EXPECT_EQ(message_of([&] { check_run(c, f, o); }), "");
    f.skin_override = 1.5;
    EXPECT_TRUE(has(message_of([&] { check_run(c, f, o); }), "--skin"));
    f.skin_override = 0;
    // One snapshot per step of 2402 spheres, 56 bytes each: 1.2 s / 3.2e-5 s x 2402 x 56 B =
    // 5 GB. A few GB more than half a small machine, so compare with the machine's own memory.
    o.snapshot_interval = 1e-9;
    const double bytes = (std::floor(f.max_time / f.time_step()) + 1) *
                         static_cast<double>(particle_count(c, f)) * 56;
    const double mem = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGESIZE));
    const std::string m = message_of([&] { check_run(c, f, o); });
    EXPECT_EQ(has(m, "--snapshots"), bytes > 0.5 * mem) << m;
    o.snapshot_interval = 0.1;  // 13 snapshots: 1.7 MB
    EXPECT_EQ(message_of([&] { check_run(c, f, o); }), "");
}

// Item 10: command-line values that read badly before.
TEST(RunChecks, BadOptionValuesGetOneShortLine) {
    const fs::path dir = scratch_dir("checks_cli");
    const fs::path file = dir / "a_file";
    std::ofstream(file) << "x";
    const std::string base = "run mono-d10-a35-free --fidelity smoke --out " + dir.string();
    struct Bad {
        std::string args, says;
    };
    for (const Bad& b :
         {Bad{"--seed 0", "must be a whole number >= 1, got 0"},
          Bad{"--periods 2.5", "must be 1, 2 or 3, got 2.5"},
          Bad{"--young-modulus inf", "must be a finite number"},
          Bad{"--skin inf", "must be a finite number"}, Bad{"--dt nan", "must be a finite number"},
          Bad{"--threads -1", "must be a whole number"},
          Bad{"--cache " + file.string(), "is a file, not a folder"}}) {
        const std::string m = run_cli(base + " " + b.args);
        EXPECT_TRUE(has(m, b.says)) << b.args << ": " << m;
        EXPECT_LT(m.size(), 120u) << b.args << ": " << m;
    }
    EXPECT_TRUE(has(run_cli("run mono-d10-a35-free --out " + file.string()), "is a file"));
    fs::remove_all(dir);
}

// Item 10: --help names every profile, the test profile smoke too.
TEST(RunChecks, HelpListsEveryFidelityProfile) {
    CLI::App app;
    register_experiment_commands(app);
    const std::string help = app.get_subcommand("run")->help();
    for (const char* p : {"paper", "fast", "quick", "smoke"}) EXPECT_TRUE(has(help, p)) << p;
}

// Item 7: what cannot finish is refused up front, with its estimate.
TEST(RunChecks, RunsThatCannotFinishAreRefusedNamingMaxHours) {
    const fs::path dir = scratch_dir("checks_cost");
    for (const char* opt : {"--dt 1e-300", "--young-modulus 1e20 --force-dt"}) {
        std::string printed;
        const std::string m = run_cli(
            "run mono-d10-a35-free --fidelity smoke --out " + dir.string() + " " + opt, &printed);
        EXPECT_TRUE(has(m, "--max-hours")) << opt << ": " << m;
        EXPECT_TRUE(has(printed, "estimate:")) << opt << ": " << printed;
    }
    EXPECT_TRUE(fs::is_empty(dir)) << "nothing written";
    fs::remove_all(dir);
}

// Issue 13: the estimate is particles x T / dt at a measured rate, each from the stated source.
TEST(Estimates, ParticleStepsAndWallTimeFollowTheMeasuredRun) {
    const fs::path dir = scratch_dir("checks_estimate");
    const Case& c = find_case("mono-d10-a35-free");
    const Fidelity f = load_fidelity("smoke");
    Measurements m(dir.string());
    Measurements::Run r;
    r.case_name = c.name;
    r.variant = c.variant;
    r.profile = "smoke";
    r.source = "results/run-a.h5";
    r.from_results = true;
    r.particle_steps = 5e7;
    r.dt = 3e-5;
    r.particles = 2402;
    r.rate = 4e6;
    r.threads = 2;
    r.young = 5e7;
    m.add(r);
    RunOptions o;
    o.cache_dir = (dir / "no_cache").string();
    o.threads = 2;
    const Estimate e = estimate_run(c, f, o, m);
    const double T = 5e7 * 3e-5 / 2402;  // the measured run's particle-weighted time: 0.62 s
    EXPECT_NEAR(e.run_time, T, 1e-12);
    EXPECT_EQ(e.run_time_source, "results/run-a.h5");
    EXPECT_EQ(e.particles, particle_count(c, f));
    EXPECT_NEAR(e.particle_steps, double(e.particles) * T / f.time_step(), 1e-6 * e.particle_steps);
    // Not cached: settling the packing for at most settle_max_time at the nominal dt.
    EXPECT_NEAR(e.packing_particle_steps,
                double(e.particles) * f.settle_max_time / f.nominal_time_step(),
                1e-6 * e.packing_particle_steps);
    EXPECT_NEAR(e.wall_s, (e.particle_steps + e.packing_particle_steps) / 4e6, 1e-9 * e.wall_s);
    EXPECT_TRUE(has(e.rate.source, "results/run-a.h5")) << e.rate.source;
    // One thread where the measurement had two: half the rate; four: no credit beyond it.
    o.threads = 1;
    EXPECT_NEAR(estimate_run(c, f, o, m).rate.per_s, 2e6, 1e-6);
    o.threads = 4;
    EXPECT_NEAR(estimate_run(c, f, o, m).rate.per_s, 4e6, 1e-6);
    // The horizon bounds T: a run measured longer than this horizon counts to the horizon only.
    Fidelity short_f = f;
    short_f.max_time = 0.25;
    EXPECT_NEAR(estimate_run(c, short_f, o, m).run_time, 0.25, 1e-15);
    fs::remove_all(dir);
}

// Issue 13: with no result here, the committed trade study supplies the rate of the profile's
// own rung (quick on 10 mm at 35 deg with baffles: 852,489,595 particle-steps in 144.5 s).
TEST(Estimates, TheTradeStudysRungOfTheProfileIsTheRate) {
    const fs::path dir = scratch_dir("checks_trade_rate");
    const Measurements m(dir.string(), "");  // without the reference study
    const Case& c = find_case("mono-d10-a35-baffle");
    const Rate r = m.rate(c, load_fidelity("quick"), 1);
    // The committed quick rung: 841,633,138 particle-steps in 410.262556947 s (a contended
    // machine: the rate a user's estimate starts from is what was measured, not a benchmark).
    EXPECT_NEAR(r.per_s, 841633138 / 410.262556947, 1);
    EXPECT_TRUE(has(r.source, "rung 'quick' of mono-d10-a35-baffle")) << r.source;
    std::string source;
    // T of that run: 841,633,138 x 3.162e-5 s / 9,609 spheres = 2.8 s (of 5 s): the median of
    // the case's trade-study runs is near it.
    const double T = m.run_time(c, load_fidelity("quick"), source);
    EXPECT_GT(T, 2.0);
    EXPECT_LT(T, 4.0);
    EXPECT_TRUE(has(source, "trade-study runs of mono-d10-a35-baffle")) << source;
    fs::remove_all(dir);
}

// Issue 13: with no result here, the committed reference study (a whole study at quick) gives
// the rate, the median of its runs of the case's size distribution, and the case's own T.
TEST(Estimates, TheReferenceStudysRunsOfTheSizeDistributionAreTheRate) {
    const fs::path dir = scratch_dir("checks_reference_rate");
    const std::string ref = exp::default_reference_study_dir();
    const csv::Table t = csv::read_file(ref + "/cases.csv");
    std::vector<double> rates;
    double ps = 0;
    size_t row = 0;
    for (size_t i = 0; i < t.size(); ++i) {
        const std::string& n = t.field(i, "case");
        if (n.rfind("mono-d16-a", 0) != 0 || t.field(i, "state") != "current") continue;
        rates.push_back(t.number(i, "particle_steps") / t.number(i, "wall_time_s"));
        if (n == "mono-d16-a35-free") {
            ps = t.number(i, "particle_steps");
            row = i;
        }
    }
    ASSERT_EQ(rates.size(), 10u) << "the committed reference has all ten 16 mm runs";
    std::sort(rates.begin(), rates.end());
    const Measurements m(dir.string());
    const Case& c = find_case("mono-d16-a35-free");
    const Fidelity quick = load_fidelity("quick");
    const Rate r = m.rate(c, quick, 1);
    EXPECT_NEAR(r.per_s, 0.5 * (rates[4] + rates[5]), 1e-6 * r.per_s);
    EXPECT_TRUE(has(r.source, "reference study's 10 run(s) of mono-d16 at quick")) << r.source;
    std::string source;
    const double T = m.run_time(c, quick, source);
    // T = particle-steps x dt / spheres of the run's own width: the periods column of cases.csv,
    // or (a reference from before the width rule, without one) quick's one period, not the two
    // the rule gives 16 mm spheres now.
    Fidelity ran = quick;
    ran.periods = t.has_column("periods") ? static_cast<int>(t.number(row, "periods")) : 1;
    ran.periods_forced = true;
    EXPECT_NEAR(T, ps * quick.time_step() / double(particle_count(c, ran)), 1e-9 * T);
    EXPECT_TRUE(has(source, "reference study's run of it")) << source;
    // Another profile is not measured there: the trade study answers.
    EXPECT_TRUE(has(m.rate(c, load_fidelity("paper"), 1).source, "trade")) << "paper";
    fs::remove_all(dir);
}

// Items 8, 9: a sweep's threads are what the user asked, never more than the cores.
TEST(Sweep, ThreadsAreHonouredAndNeverOversubscribe) {
    EXPECT_EQ(threads_per_job(1, 0, 2), 2);
    EXPECT_EQ(threads_per_job(2, 0, 2), 1);
    EXPECT_EQ(threads_per_job(1, 1, 2), 1);
    EXPECT_TRUE(has(message_of([] { threads_per_job(2, 2, 2); }), "oversubscribed"));
    EXPECT_TRUE(has(message_of([] { threads_per_job(3, 0, 2); }), "at most 2"));
    const fs::path dir = scratch_dir("checks_sweep_threads");
    const std::string base =
        "sweep --set mono-d10-a35-free --fidelity smoke --dry-run --out " + dir.string();
    std::string printed;
    EXPECT_EQ(run_cli(base + " --threads 1", &printed), "");
    EXPECT_TRUE(has(printed, "1 job(s) x 1 thread(s)")) << printed;
    const int cores = available_cores();
    EXPECT_TRUE(has(run_cli(base + " --threads " + std::to_string(cores + 1)), "oversubscribed"));
    EXPECT_TRUE(has(run_cli(base + " --jobs " + std::to_string(cores + 1)), "oversubscribed"));
    EXPECT_TRUE(has(run_cli(base + " --threads-per-job -1"), "must be a whole number"));
    EXPECT_TRUE(has(run_cli(base + " --threads 1 --threads-per-job 2"), "disagree"));
    fs::remove_all(dir);
}

// Item 8 and issue 13: a bad option fails the sweep before any case starts; --dry-run prints
// the plan in its order with the estimate and starts nothing.
TEST(Sweep, ChecksEveryCaseFirstAndDryRunStartsNothing) {
    const fs::path dir = scratch_dir("checks_sweep_plan");
    const fs::path out = dir / "results";
    const std::string base = "sweep --set quick --fidelity smoke --out " + out.string();
    const std::string m = run_cli(base + " --dt 1");
    EXPECT_TRUE(has(m, "--force-dt")) << m;
    std::string printed;
    EXPECT_EQ(run_cli(base + " --dry-run", &printed), "");
    EXPECT_FALSE(fs::exists(out)) << "a dry run wrote into the results folder";
    EXPECT_TRUE(has(printed, "4 to run")) << printed;
    EXPECT_TRUE(has(printed, "particle-steps")) << printed;
    EXPECT_TRUE(has(printed, "rate for")) << printed;
    EXPECT_TRUE(has(printed, " 1. ")) << printed;
    EXPECT_TRUE(has(printed, " 4. ")) << printed;
    EXPECT_TRUE(has(printed, "shared approach: 2 baffle case(s) start from their free twin's"))
        << printed;
    // Costliest first, a free case counting its baffle twin's cost too (it saves the shared
    // approach the twin waits for), so a free case always comes before its twin.
    SweepOptions so;
    so.run.fidelity = "smoke";
    so.run.out_dir = out.string();
    so.set = {"quick"};
    const SweepPlan p = plan_sweep(so);
    ASSERT_EQ(p.entries.size(), 4u);
    std::map<std::string, size_t> at;
    for (size_t k = 0; k < p.entries.size(); ++k) at[p.entries[k].c->name] = k;
    auto chain = [&](const PlannedCase& e) {
        const auto t = at.find(e.c->twin());
        return e.estimate.wall_s +
               (!e.c->baffles() && t != at.end() ? p.entries[t->second].estimate.wall_s : 0);
    };
    for (size_t k = 1; k < p.entries.size(); ++k)
        EXPECT_GE(chain(p.entries[k - 1]), chain(p.entries[k]));
    for (const auto& e : p.entries) {
        if (!e.c->baffles() || !at.count(e.c->twin())) continue;
        EXPECT_LT(at[e.c->twin()], at[e.c->name]);
        // It starts from the approach its twin saves: N t_a / dt particle-steps fewer.
        EXPECT_NEAR(
            e.estimate.approach_particle_steps,
            static_cast<double>(e.estimate.particles) * kApproachTimeAssumed / e.estimate.dt, 1.0);
    }
    fs::remove_all(dir);
}

TEST(RunChecks, AMisspeltProfileKeyIsRefusedWithTheNearestName) {
    // A fidelity.json whose paper profile spells young_scale "young_scal":
    // loading it names the profile, the key and the nearest valid key instead of silently
    // running at the default stiffness (1.0, the paper's).
    const auto dir = bb::test::scratch_dir("fidelity_key");
    const std::string src = bb::exp::experiments_dir() + "/fidelity.json";
    std::string text = bb::test::read_all(src);
    const size_t at = text.find("\"young_scale\"", text.find("\"paper\": {"));
    ASSERT_NE(at, std::string::npos);
    text.replace(at, 13, "\"young_scal\"");
    std::ofstream(dir / "fidelity.json") << text;
    setenv("BAFFLEBENCH_EXPERIMENTS_DIR", dir.c_str(), 1);
    const std::string m = bb::test::message_of([] { bb::exp::load_fidelity("paper"); });
    unsetenv("BAFFLEBENCH_EXPERIMENTS_DIR");
    EXPECT_NE(m.find("young_scal"), std::string::npos) << m;
    EXPECT_NE(m.find("young_scale"), std::string::npos) << m;
    EXPECT_NE(m.find("fidelity.json"), std::string::npos) << m;
}

TEST(Estimates, TheMakespanIsTheGreedyScheduleInTheOrderGiven) {
    // Two slots, costliest first: 3 | 2, then 2 joins the 2 (4), then 1 joins the 3 (4).
    EXPECT_DOUBLE_EQ(makespan({3, 2, 2, 1}, 2), 4.0);
    EXPECT_DOUBLE_EQ(makespan({3, 2, 2, 1}, 1), 8.0);
    EXPECT_DOUBLE_EQ(makespan({3, 2, 2, 1}, 8), 3.0);  // more slots than jobs: the longest one
    EXPECT_DOUBLE_EQ(makespan({}, 2), 0.0);
}
