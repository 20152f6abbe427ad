// `bafflebench report` fails (after writing the report) when results files under their final
// names cannot be used, and names a --results that is a file as such (issue 15, item 10).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "cli_fixture.hpp"
#include "fixture.hpp"
#include "io/error.hpp"

namespace bb {
void register_report_commands(CLI::App& app);
}

namespace {

TEST(ReportExit, UnusableResultsFailTheCommandAfterTheReportIsWritten) {
    const auto root = bbtest::fresh_dir("exit");
    const auto ref = bbtest::make_reference(root);
    const auto res = root / "results";
    bbtest::write_case(res, "mono-d10-a35-free", {{"u_f_max", 3.78}}, 1);
    const std::string line = "report --no-plots --results " + res.string() + " --out " +
                             (root / "out").string() + " --reference-dir " + ref.string();
    EXPECT_EQ(bbtest::run_cli(line), "");
    // A truncated file (what a full disk used to leave) and one marked incomplete.
    std::ofstream(res / "mono-d10-a35-baffle.h5") << "not HDF5";
    bbtest::write_case(res, "mono-d7-a25-free", {{"u_f_max", 2.68}}, 0);
    const std::string m = bbtest::run_cli(line);
    EXPECT_NE(m.find("2 results file(s) could not be used"), std::string::npos) << m;
    EXPECT_NE(m.find("mono-d10-a35-baffle (unreadable"), std::string::npos) << m;
    EXPECT_NE(m.find("mono-d7-a25-free (incomplete"), std::string::npos) << m;
    EXPECT_TRUE(std::filesystem::exists(root / "out" / "index.html"));
    std::filesystem::remove_all(root);
}

TEST(ReportExit, ResultsNamingAFileSaysSo) {
    const auto root = bbtest::fresh_dir("exit_file");
    std::ofstream(root / "r.h5") << "x";
    const std::string m = bbtest::run_cli("report --results " + (root / "r.h5").string());
    EXPECT_NE(m.find("is a file, not a folder"), std::string::npos) << m;
    std::filesystem::remove_all(root);
}

}  // namespace

// Issue 28, item 7: a corrupt file (a summary value edited after the run) and a renamed one (a
// baffle result under its free twin's name) only read "not run" in the report, and the command
// exited 0. Each is now printed on its own line with its reason, and the command fails.
TEST(ReportExit, CorruptAndRenamedResultsAreNamedOneLineEachAndFailTheCommand) {
    const auto root = bbtest::fresh_dir("exit_set_aside");
    const auto ref = bbtest::make_reference(root);
    const auto res = root / "results";
    bbtest::write_case(res, "mono-d10-a35-free", {{"u_f_max", 3.78}}, 1);
    bbtest::write_case(res, "mono-d8-a30-free", {{"u_f_max", 3.123456789}}, 1);
    {  // edit that summary value in place, as a hand edit would
        const auto p = res / "mono-d8-a30-free.h5";
        std::ifstream in(p, std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        in.close();
        const double was = 3.123456789, edited = 3.2;
        const size_t at = bytes.find(std::string(reinterpret_cast<const char*>(&was), sizeof was));
        ASSERT_NE(at, std::string::npos);
        bytes.replace(at, sizeof edited, reinterpret_cast<const char*>(&edited), sizeof edited);
        std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
    }
    bbtest::write_case(res, "mono-d10-a35-baffle", {{"F_R1_peak", 100.0}}, 1);
    std::filesystem::rename(res / "mono-d10-a35-baffle.h5", res / "mono-d7-a25-baffle.h5");
    CLI::App app;
    bb::register_report_commands(app);
    testing::internal::CaptureStdout();
    std::string err;
    try {
        app.parse("report --no-plots --results " + res.string() + " --out " +
                      (root / "out").string() + " --reference-dir " + ref.string(),
                  false);
    } catch (const std::exception& e) {
        err = e.what();
    }
    const std::string out = testing::internal::GetCapturedStdout();
    EXPECT_NE(err.find("2 results file(s) could not be used"), std::string::npos) << err;
    EXPECT_NE(out.find("set aside " + (res / "mono-d8-a30-free.h5").string() +
                       ": corrupt: its data do not match its checksum"),
              std::string::npos)
        << out;
    EXPECT_NE(out.find("set aside " + (res / "mono-d7-a25-baffle.h5").string() +
                       ": wrong case: the file holds case 'mono-d10-a35-baffle'"),
              std::string::npos)
        << out;
    std::filesystem::remove_all(root);
}

// Issue 28, item 10: two `report`s into one --out mixed one study's text with the other's
// figures. The folder is locked while a report is written; a second one is refused, naming it.
TEST(ReportExit, ASecondReportIntoTheSameFolderIsRefused) {
    const auto root = bbtest::fresh_dir("exit_locked");
    const auto ref = bbtest::make_reference(root);
    const auto res = root / "results";
    bbtest::write_case(res, "mono-d10-a35-free", {{"u_f_max", 3.78}}, 1);
    const auto out = root / "out";
    const std::string line = "report --no-plots --results " + res.string() + " --out " +
                             out.string() + " --reference-dir " + ref.string();
    ASSERT_EQ(bbtest::run_cli(line), "");
    // Another report holding the folder's lock (a child process, as a second command would).
    int fds[2];
    ASSERT_EQ(pipe(fds), 0);
    const pid_t holder = fork();
    if (holder == 0) {
        const int fd = ::open((out / ".report.lock").c_str(), O_RDWR | O_CREAT, 0644);
        if (fd < 0 || flock(fd, LOCK_EX) != 0) _exit(1);
        if (write(fds[1], "x", 1) != 1) _exit(1);
        sleep(30);
        _exit(0);
    }
    char c = 0;
    ASSERT_EQ(read(fds[0], &c, 1), 1);
    const std::string m = bbtest::run_cli(line);
    kill(holder, SIGKILL);
    waitpid(holder, nullptr, 0);
    close(fds[0]);
    close(fds[1]);
    EXPECT_NE(m.find("another report is being written into " + out.string()), std::string::npos)
        << m;
    EXPECT_EQ(bbtest::run_cli(line), "") << "free again once the other has ended";
    std::filesystem::remove_all(root);
}
