// The atomic commit of bb::h5 under a failing disk (issue 15, item 1): a write that cannot reach
// the disk must never replace a good file. The failure is real, not simulated: a child process
// lowers its file-size limit (RLIMIT_FSIZE, the kernel then refuses writes past it with EFBIG as
// a full disk refuses them with ENOSPC; both reach HDF5 as failed write() calls), and writes.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "io/error.hpp"
#include "io/h5.hpp"
#include "io/partial_files.hpp"

namespace fs = std::filesystem;
using namespace bb;

namespace {

fs::path scratch(const char* name) {
    const fs::path d = fs::temp_directory_path() / ("bb_h5_commit_" + std::to_string(getpid()));
    fs::create_directories(d);
    return d / name;
}

std::string bytes_of(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// A results-like file: attributes, a group, ten series of 8,000 values (as many as the issue's
// lost time series). `value` tells one version of the file from another.
void write_file(const fs::path& path, double value) {
    h5::AtomicFile out(path.string());
    out.file().attr("complete", 1LL);
    const h5::Group g = out.file().create_group("timeseries");
    for (const char* name : {"s0", "s1", "s2", "s3", "s4", "s5", "s6", "s7", "s8", "s9"})
        g.write(name, std::vector<double>(8000, value));
    out.commit();
}

// Runs write_file(path, 2.0) in a child limited to `limit` bytes per file. Returns the child's
// wait status; its exit code is 2 when the write was refused with bb::UserError, 0 when it
// committed, 3 on any other exception.
int write_in_limited_child(const fs::path& path, rlim_t limit) {
    const pid_t pid = fork();
    if (pid == 0) {
        std::signal(SIGXFSZ, SIG_IGN);  // else the kernel kills the writer instead of failing
        const rlimit rl{limit, limit};
        setrlimit(RLIMIT_FSIZE, &rl);
        int code = 0;
        try {
            write_file(path, 2.0);
        } catch (const UserError& e) {
            const std::string m = e.what();
            // The message names the file and says the old one is kept.
            code = m.find(path.string()) != std::string::npos &&
                           m.find("previous file is kept") != std::string::npos
                       ? 2
                       : 4;
        } catch (...) {
            code = 3;
        }
        std::exit(code);  // a normal exit: the library's exit-time clean-up would run here
    }
    int st = 0;
    waitpid(pid, &st, 0);
    return st;
}

}  // namespace

TEST(AtomicCommit, AFailedWriteKeepsThePreviousFileAndLeavesNoPart) {
    const fs::path path = scratch("result.h5");
    write_file(path, 1.0);
    const std::string good = bytes_of(path);
    const auto full = static_cast<rlim_t>(good.size());
    ASSERT_GT(full, 10 * 8000 * sizeof(double));  // the raw data alone is 640,000 bytes
    // Limits from a few kB (the first metadata write fails) to one byte short of the file's own
    // size: the same writes produce a file of the same size, so the last limit must fail too.
    for (const rlim_t limit : {rlim_t{4096}, rlim_t{65536}, full / 2, full - 4096, full - 1}) {
        SCOPED_TRACE("limit " + std::to_string(limit) + " of " + std::to_string(full) + " bytes");
        const int st = write_in_limited_child(path, limit);
        ASSERT_TRUE(WIFEXITED(st)) << "the writer died of signal " << WTERMSIG(st);
        EXPECT_EQ(WEXITSTATUS(st), 2) << "2: refused with a message naming the file";
        EXPECT_EQ(bytes_of(path), good) << "the good file was replaced";
        EXPECT_FALSE(fs::exists(path.string() + ".part"));
    }
    // With room for the whole file (the limit is the file's size), the same write succeeds.
    const int st = write_in_limited_child(path, full);
    ASSERT_TRUE(WIFEXITED(st));
    EXPECT_EQ(WEXITSTATUS(st), 0);
    h5::File f = h5::File::open(path.string());
    EXPECT_EQ(f.open_group("timeseries").read("s9").at(7999), 2.0);
    fs::remove_all(path.parent_path());
}

TEST(AtomicCommit, PartFilesAreRegisteredWhileTheyExist) {
    const fs::path path = scratch("registered.h5");
    {
        h5::AtomicFile out(path.string());
        const auto listed = io::partial_files();
        EXPECT_NE(std::find(listed.begin(), listed.end(), out.part_path()), listed.end());
        out.file().attr("complete", 1LL);
        out.commit();
    }
    EXPECT_TRUE(io::partial_files().empty());
    {
        h5::AtomicFile abandoned(path.string() + "2");
        EXPECT_EQ(io::partial_files().size(), 1u);
        // What a process stopped by a signal does: delete what is listed.
        EXPECT_EQ(io::delete_partial_files(), 1u);
        EXPECT_FALSE(fs::exists(abandoned.part_path()));
    }
    EXPECT_TRUE(io::partial_files().empty());
    fs::remove_all(path.parent_path());
}

TEST(AtomicCommit, AFolderThatIsAFileIsAClearError) {
    const fs::path file = scratch("plain_file");
    std::ofstream(file) << "x";
    try {
        h5::AtomicFile out((file / "result.h5").string());
        FAIL() << "no error";
    } catch (const UserError& e) {
        EXPECT_NE(std::string(e.what()).find("cannot create the folder"), std::string::npos)
            << e.what();
    }
    fs::remove_all(file.parent_path());
}

// Issue 28, item 1: on a disk already full the HDF5 library creates the part file and then fails
// to write its superblock; the empty part file used to stay beside the result.
TEST(AtomicCommit, ACreateThatFailsLeavesNoEmptyPart) {
    const fs::path path = scratch("full_at_create.h5");
    const pid_t pid = fork();
    if (pid == 0) {
        std::signal(SIGXFSZ, SIG_IGN);
        const rlimit rl{0, 0};
        setrlimit(RLIMIT_FSIZE, &rl);
        int code = 0;
        try {
            h5::AtomicFile out(path.string());
            out.file().attr("complete", 1LL);
            out.commit();
        } catch (const UserError&) {
            code = 2;
        }
        _exit(code);
    }
    int st = 0;
    waitpid(pid, &st, 0);
    ASSERT_TRUE(WIFEXITED(st));
    EXPECT_EQ(WEXITSTATUS(st), 2);
    EXPECT_FALSE(fs::exists(path.string() + ".part"));
    EXPECT_FALSE(fs::exists(path));
    fs::remove_all(path.parent_path());
}
