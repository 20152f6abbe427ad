// Nothing lost, nothing silently wrong (issue 15): child processes, signals and logs, with real
// processes (fork, exec of /bin/sh and /bin/sleep, real signals).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <thread>

#include "io/h5.hpp"
#include "process.hpp"
#include "scratch.hpp"

namespace fs = std::filesystem;
using namespace bb;
using namespace bb::exp;
using namespace bb::test;

namespace {

// Polls waitpid for up to `seconds`; true with `status` set when `pid` ended in time.
bool wait_for(pid_t pid, int& status, double seconds) {
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds) {
        if (waitpid(pid, &status, WNOHANG) == pid) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
}

pid_t read_pid(int fd) {
    pid_t pid = -1;
    EXPECT_EQ(read(fd, &pid, sizeof pid), static_cast<ssize_t>(sizeof pid));
    return pid;
}

}  // namespace

// Item 2 and item 10: SIGTERM (what Slurm, `timeout` and `kill PID` send) or SIGINT (Ctrl-C) to a
// sweep-like process reaches its child, the process waits for it, deletes its partial file, says
// what it stopped and exits with 128 + the signal.
void expect_stop_by(int sig, const std::string& name) {
    const fs::path dir = scratch_dir("rel_stop_" + name);
    int fds[2];
    ASSERT_EQ(pipe(fds), 0);
    const pid_t sweep = fork();
    if (sweep == 0) {
        for (const int s : {SIGINT, SIGTERM, SIGHUP}) std::signal(s, SIG_DFL);  // as in a shell
        install_signal_handling();
        const int err = ::open((dir / "stderr").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        dup2(err, 2);
        const int out = ::open((dir / "stdout").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        dup2(out, 1);
        std::printf("a line still in stdio's buffer\n");     // a file: fully buffered, not flushed
        h5::AtomicFile partial((dir / "case.h5").string());  // a result being written
        const pid_t child =
            spawn_logged({"/bin/sleep", "30"}, (dir / "case.log").string(), "mono-d10-a35-free");
        if (write(fds[1], &child, sizeof child) != sizeof child) _exit(90);
        int st = 0;
        wait_child(st);  // the sweep's loop: never returns once the signal arrived
        _exit(91);
    }
    close(fds[1]);
    const pid_t child = read_pid(fds[0]);
    close(fds[0]);
    ASSERT_GT(child, 0);
    ASSERT_TRUE(fs::exists(dir / "case.h5.part"));
    ASSERT_EQ(kill(sweep, sig), 0);
    int st = 0;
    // sleep dies on the signal at once; the bound is the poll periods (20 ms) with a wide margin.
    ASSERT_TRUE(wait_for(sweep, st, 10)) << "the sweep did not stop";
    ASSERT_TRUE(WIFEXITED(st));
    EXPECT_EQ(WEXITSTATUS(st), 128 + sig);
    errno = 0;
    EXPECT_EQ(kill(child, 0), -1) << "the child outlived the sweep";
    EXPECT_EQ(errno, ESRCH) << "the child is not reaped";
    EXPECT_FALSE(fs::exists(dir / "case.h5.part"));
    const std::string msg = read_all(dir / "stderr");
    EXPECT_NE(msg.find("stopped by " + name), std::string::npos) << msg;
    EXPECT_NE(msg.find("mono-d10-a35-free"), std::string::npos) << msg;
    EXPECT_NE(read_all(dir / "stdout").find("a line still in stdio's buffer\n"), std::string::npos)
        << "buffered output was lost";
    fs::remove_all(dir);
}

TEST(Signals, SigtermStopsTheChildrenDeletesPartialFilesAndExits143) {
    expect_stop_by(SIGTERM, "SIGTERM");
}

TEST(Signals, SigintStopsTheChildrenAndExits130) { expect_stop_by(SIGINT, "SIGINT"); }

// Programs started through popen or system (git, the report's python) keep the default handling
// of the stop signals: neither blocked nor ignored (bit sig - 1 of SigBlk and SigIgn in their
// /proc status).
TEST(Signals, ProgramsStartedByPopenKeepTheDefaultHandling) {
    const pid_t p = fork();
    if (p == 0) {
        // A start with the default handling (a test runner in the background of a script would
        // hand SIGINT down ignored, and an ignored signal stays ignored by design).
        for (const int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, SIG_DFL);
        install_signal_handling();
        FILE* f = popen("grep -E '^Sig(Blk|Ign):' /proc/self/status", "r");
        if (!f) _exit(90);
        char line[128];
        int bad = 0, lines = 0;
        while (fgets(line, sizeof line, f)) {
            const unsigned long long mask = std::strtoull(line + 7, nullptr, 16);
            for (const int sig : {SIGINT, SIGTERM, SIGHUP}) bad += (mask >> (sig - 1)) & 1;
            ++lines;
        }
        pclose(f);
        _exit(lines == 2 && bad == 0 ? 0 : 1);
    }
    int st = 0;
    ASSERT_EQ(waitpid(p, &st, 0), p);
    ASSERT_TRUE(WIFEXITED(st));
    EXPECT_EQ(WEXITSTATUS(st), 0) << "a stop signal is blocked or ignored in a popen child";
}

// Item 2: SIGKILL cannot be caught, so the child must die by itself when its parent dies
// (PR_SET_PDEATHSIG): it gets SIGTERM. This test process adopts the orphan (child subreaper) to
// see how it ended.
TEST(Signals, AChildDiesWithItsKilledParent) {
    ASSERT_EQ(prctl(PR_SET_CHILD_SUBREAPER, 1), 0);
    const fs::path dir = scratch_dir("rel_sigkill");
    int fds[2];
    ASSERT_EQ(pipe(fds), 0);
    const pid_t sweep = fork();
    if (sweep == 0) {
        const pid_t child = spawn_logged({"/bin/sleep", "30"}, (dir / "case.log").string());
        if (write(fds[1], &child, sizeof child) != sizeof child) _exit(90);
        pause();
        _exit(91);
    }
    close(fds[1]);
    const pid_t child = read_pid(fds[0]);
    close(fds[0]);
    ASSERT_GT(child, 0);
    // Once the child runs sleep (a parent killed between fork and exec is seen by the child's
    // getppid check and ends it with 143 instead).
    ASSERT_TRUE(wait_until(
        [&] {
            return read_all("/proc/" + std::to_string(child) + "/cmdline").rfind("/bin/sleep", 0) ==
                   0;
        },
        10));
    ASSERT_EQ(kill(sweep, SIGKILL), 0);
    int st = 0;
    ASSERT_EQ(waitpid(sweep, &st, 0), sweep);
    ASSERT_TRUE(wait_for(child, st, 10)) << "the orphan is still running";
    ASSERT_TRUE(WIFSIGNALED(st));
    EXPECT_EQ(WTERMSIG(st), SIGTERM);
    prctl(PR_SET_CHILD_SUBREAPER, 0);
    fs::remove_all(dir);
}

// Item 3: a second launch of the same case (another sweep on the same folder) must not wipe the
// live child's log: it finds the log locked and exits with kLogBusy, leaving it as it was.
TEST(Logs, ALiveChildsLogIsNeverTruncatedByASecondLaunch) {
    const fs::path dir = scratch_dir("rel_log");
    const std::string log = (dir / "case.log").string();
    const pid_t first = spawn_logged({"/bin/sh", "-c", "echo first; exec sleep 30"}, log, "a");
    ASSERT_TRUE(wait_until([&] { return read_all(log) == "first\n"; }, 10));
    const pid_t second = spawn_logged({"/bin/sh", "-c", "echo second"}, log, "b");
    int st = 0;
    ASSERT_EQ(wait_child(st), second);
    ASSERT_TRUE(WIFEXITED(st));
    EXPECT_EQ(WEXITSTATUS(st), kLogBusy);
    EXPECT_EQ(read_all(log), "first\n");
    ASSERT_EQ(kill(first, SIGTERM), 0);
    ASSERT_EQ(wait_child(st), first);
    // The lock went with the first child: the next launch owns the log and starts it afresh.
    const pid_t third = spawn_logged({"/bin/sh", "-c", "echo third"}, log, "c");
    ASSERT_EQ(wait_child(st), third);
    EXPECT_EQ(WEXITSTATUS(st), 0);
    EXPECT_EQ(read_all(log), "third\n");
    fs::remove_all(dir);
}
