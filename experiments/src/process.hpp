#pragma once
// Child runs of this program, shared by `sweep` and `tradeoff`: the command line that reproduces a
// RunOptions exactly, a fork/exec with the child's output in a log file, and what happens to
// them when this process is stopped by a signal or killed.
#include <sys/types.h>

#include <string>
#include <vector>

#include "run.hpp"

namespace bb::exp {

// This executable (a rebuilt binary leaves the running one as "<path> (deleted)": the new one).
std::string self_exe();

// `bafflebench run CASE ...` with every option of `o` that differs from its default; numbers are
// written with 17 significant digits so the child's doubles, hence its parameter hash, are ours.
std::vector<std::string> run_command_line(const std::string& case_name, const RunOptions& o);

// Exit status of a child that found its log file locked by another live child (the same case run
// by another sweep): it exits at once, leaving the log as it was.
inline constexpr int kLogBusy = 75;

// Starts `args` (args[0] an absolute path) with stdout and stderr to `log` (created with its
// folder). The child holds an exclusive lock (flock) on the log for its whole life and truncates
// the log only once it has the lock; it dies with this process (SIGTERM through
// PR_SET_PDEATHSIG, also when this process is killed with SIGKILL); its signal mask is cleared.
// `label` (e.g. the case) names it in the stop message. Returns the pid. Once a stopping signal
// has arrived (install_signal_handling) it starts nothing and never returns: the signal thread
// ends the process.
pid_t spawn_logged(const std::vector<std::string>& args, const std::string& log,
                   const std::string& label = "");

// Waits for any child started by spawn_logged to end and reaps it: returns its pid and wait
// status, or -1 when there is none. Never returns once a stopping signal has arrived.
pid_t wait_child(int& status);

// An exclusive advisory lock (flock) on `path` (created), held for the object's life and
// released when the process ends, however it ends. Blocks while another process holds it,
// printing `waiting_note` first when that is not empty.
class FileLock {
  public:
    FileLock(const std::string& path, const std::string& waiting_note);
    ~FileLock();
    FileLock(const FileLock&) = delete;
    FileLock& operator=(const FileLock&) = delete;

  private:
    int fd_ = -1;
};

// Signals: call first in main, before any other thread exists. SIGINT, SIGTERM and SIGHUP get a
// handler that hands them to a stop thread (one ignored at start stays ignored). On the first
// one the stop thread: starts no more children; sends the signal to every child of
// spawn_logged and SIGKILL to those still alive after kStopGraceSeconds; waits for them; deletes
// the partial files of atomic writes (io/partial_files.hpp); prints one line naming the signal and
// what it stopped; flushes stdout and stderr; exits with 128 + the signal's number (130 for
// SIGINT, 143 for SIGTERM). Programs this one starts keep the default handling.
void install_signal_handling();
inline constexpr double kStopGraceSeconds = 20;

// fork() for a child that will exec: in the child (0 returned) SIGINT, SIGTERM and SIGHUP have
// their default handling and no signal is blocked.
pid_t fork_child();

}  // namespace bb::exp
