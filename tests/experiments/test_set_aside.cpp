// Results files that a reader refuses are named, never silent (issue 28, item 7): a baffle result
// renamed to its free twin's name was skipped by `reference --compare` with exit 0 (only the
// count of cases without a current result said anything), and `sweep` reran the case without
// saying why.
#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "catalog.hpp"
#include "fidelity.hpp"
#include "io/json.hpp"
#include "reference.hpp"
#include "reference_tables.hpp"
#include "run.hpp"
#include "scratch.hpp"

namespace bb {
void register_experiment_commands(CLI::App& app);
}

namespace fs = std::filesystem;
using namespace bb;
using namespace bb::exp;
using namespace bb::test;

namespace {

std::string run_cli(const std::string& line, std::string* out) {
    CLI::App app;
    app.require_subcommand(1);
    register_experiment_commands(app);
    testing::internal::CaptureStdout();
    const std::string err = message_of([&] { app.parse(line, false); });
    *out = testing::internal::GetCapturedStdout();
    return err;
}

// The baffle case's result, made at `fidelity`, written under the free twin's file name.
std::string renamed_result(const fs::path& dir, const std::string& fidelity) {
    RunRecord rec;
    rec.series["t"] = {0, 1e-3};
    rec.summary = {{"u_f_max", 4.0}};
    rec.attrs_num["wall_time"] = 10;
    rec.attrs_str["end_reason"] = "test";
    fs::create_directories(dir);
    const std::string path = result_path(dir.string(), "mono-d10-a35-free");
    write_results(path, find_case("mono-d10-a35-baffle"), load_fidelity(fidelity), rec);
    return path;
}

}  // namespace

TEST(SetAside, CompareNamesARenamedResultAndFails) {
    const fs::path d = scratch_dir("set_aside_compare");
    const fs::path ref = d / "reference";
    fs::create_directories(ref);
    json::write_file(
        (ref / "stamp.json").string(),
        json::Object{{"depends_on", reference_dependencies("quick", ref::reference_dir())}});
    std::ofstream(ref / "cases.csv")
        << "case,state,fidelity,git_revision,wall_time_s,particle_steps,simulated_time_s,"
           "end_reason,u_f_max\n"
           "mono-d10-a35-free,current,quick,abc,1,1,1,x,4\n";
    const std::string path = renamed_result(d / "results", "quick");
    std::string out;
    const std::string err = run_cli(
        "reference --compare --results " + (d / "results").string() + " --out " + ref.string(),
        &out);
    EXPECT_TRUE(has(out, "set aside " + path +
                             ": wrong case: the file holds case "
                             "'mono-d10-a35-baffle'"))
        << out;
    EXPECT_TRUE(has(err, "1 results file(s) of the reference's cases were set aside")) << err;
    fs::remove_all(d);
}

TEST(SetAside, SweepSaysWhyItRerunsACase) {
    const fs::path d = scratch_dir("set_aside_sweep");
    const std::string path = renamed_result(d / "results", "smoke");
    std::string out;
    const std::string err =
        run_cli("sweep --set mono-d10-a35-free --fidelity smoke --dry-run --out " +
                    (d / "results").string() + " --cache " + (d / "cache").string(),
                &out);
    EXPECT_EQ(err, "");
    EXPECT_TRUE(has(out, "rerun: its result " + path +
                             " is set aside (wrong case: the file "
                             "holds case 'mono-d10-a35-baffle'"))
        << out;
    fs::remove_all(d);
}
