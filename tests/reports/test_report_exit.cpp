// `bafflebench report` fails (after writing the report) when results files under their final
// names cannot be used, and names a --results that is a file as such (issue 15, item 10).
#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "fixture.hpp"
#include "io/error.hpp"

namespace bb {
void register_report_commands(CLI::App& app);
}

namespace {

// The command's error message ("" on success).
std::string report_cli(const std::string& line) {
    CLI::App app;
    bb::register_report_commands(app);
    testing::internal::CaptureStdout();
    std::string err;
    try {
        app.parse(line, false);
    } catch (const std::exception& e) {
        err = e.what();
    }
    testing::internal::GetCapturedStdout();
    return err;
}

TEST(ReportExit, UnusableResultsFailTheCommandAfterTheReportIsWritten) {
    const auto root = bbtest::fresh_dir("exit");
    const auto ref = bbtest::make_reference(root);
    const auto res = root / "results";
    bbtest::write_case(res, "mono-d10-a35-free", {{"u_f_max", 3.78}}, 1);
    const std::string line = "report --no-plots --results " + res.string() + " --out " +
                             (root / "out").string() + " --reference-dir " + ref.string();
    EXPECT_EQ(report_cli(line), "");
    // A truncated file (what a full disk used to leave) and one marked incomplete.
    std::ofstream(res / "mono-d10-a35-baffle.h5") << "not HDF5";
    bbtest::write_case(res, "mono-d7-a25-free", {{"u_f_max", 2.68}}, 0);
    const std::string m = report_cli(line);
    EXPECT_NE(m.find("2 results file(s) could not be used"), std::string::npos) << m;
    EXPECT_NE(m.find("mono-d10-a35-baffle (unreadable"), std::string::npos) << m;
    EXPECT_NE(m.find("mono-d7-a25-free (incomplete"), std::string::npos) << m;
    EXPECT_TRUE(std::filesystem::exists(root / "out" / "index.html"));
    std::filesystem::remove_all(root);
}

TEST(ReportExit, ResultsNamingAFileSaysSo) {
    const auto root = bbtest::fresh_dir("exit_file");
    std::ofstream(root / "r.h5") << "x";
    const std::string m = report_cli("report --results " + (root / "r.h5").string());
    EXPECT_NE(m.find("is a file, not a folder"), std::string::npos) << m;
    std::filesystem::remove_all(root);
}

}  // namespace
