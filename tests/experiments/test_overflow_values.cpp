// Values that overflowed into "every step" (issue 28, item 11): --sample-interval 1e20 sampled
// every step (the step count overflowed), --checkpoint-every nan checkpointed about every 60
// steps. Both are refused before anything runs, naming the option.
#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>

#include "scratch.hpp"

namespace bb {
void register_experiment_commands(CLI::App& app);
}

using namespace bb::test;

namespace {
std::string run_cli(const std::string& line) {
    CLI::App app;
    app.require_subcommand(1);
    bb::register_experiment_commands(app);
    testing::internal::CaptureStdout();
    const std::string err = message_of([&] { app.parse(line, false); });
    testing::internal::GetCapturedStdout();
    return err;
}
}  // namespace

TEST(OverflowValues, ASamplingIntervalPastTheHorizonOrANanCheckpointIntervalIsRefused) {
    const auto dir = scratch_dir("overflow_values");
    const std::string base =
        "run mono-d10-a35-free --fidelity smoke --threads 1 --max-time 0.01 "
        "--no-shared-approach --out " +
        (dir / "r").string() + " --cache " + (dir / "c").string();
    const std::string sample = run_cli(base + " --sample-interval 1e20");
    EXPECT_TRUE(has(sample, "--sample-interval")) << sample;
    EXPECT_TRUE(has(sample, "longer than the horizon")) << sample;
    const std::string nan = run_cli(base + " --checkpoint-every nan");
    EXPECT_TRUE(has(nan, "--checkpoint-every")) << nan;
    EXPECT_TRUE(has(nan, "nan")) << nan;
    EXPECT_FALSE(std::filesystem::exists(dir / "r" / "mono-d10-a35-free.h5")) << "nothing ran";
    std::filesystem::remove_all(dir);
}

// Issue 28, item 14: `--out ''` was an internal error (a filesystem exception, exit 3).
TEST(OverflowValues, AnEmptyOutFolderIsAUserError) {
    CLI::App app;
    app.require_subcommand(1);
    bb::register_experiment_commands(app);
    testing::internal::CaptureStdout();
    std::string err;
    try {
        app.parse(std::vector<std::string>{"", "--out", "mono-d10-a35-free", "run"});
    } catch (const CLI::ParseError& e) {
        err = std::string("parse error: ") + e.what();
    } catch (const std::exception& e) {
        err = std::string("other: ") + e.what();
    }
    testing::internal::GetCapturedStdout();
    EXPECT_EQ(err.rfind("parse error: ", 0), 0u) << err;
    EXPECT_TRUE(has(err, "an empty folder name")) << err;
}
