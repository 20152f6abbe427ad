#include "process.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>
#include <utility>

#include "io/error.hpp"
#include "io/partial_files.hpp"

namespace bb::exp {

std::string self_exe() {
    std::error_code ec;
    std::string p = std::filesystem::read_symlink("/proc/self/exe", ec).string();
    const std::string gone = " (deleted)";
    if (p.size() > gone.size() && p.compare(p.size() - gone.size(), gone.size(), gone) == 0)
        p.resize(p.size() - gone.size());
    return ec || p.empty() ? "bafflebench" : p;
}

std::vector<std::string> run_command_line(const std::string& case_name, const RunOptions& o) {
    std::vector<std::string> args = {self_exe(),
                                     "run",
                                     case_name,
                                     "--fidelity",
                                     o.fidelity,
                                     "--threads",
                                     std::to_string(o.threads),
                                     "--out",
                                     o.out_dir,
                                     "--cache",
                                     o.cache_dir};
    if (o.force_dt) args.push_back("--force-dt");
    if (!o.early_stop) args.push_back("--no-early-stop");
    if (!o.share_approach) args.push_back("--no-shared-approach");
    for (const auto& [flag, v] : {std::pair<const char*, double>{"--dt", o.dt},
                                  {"--young-modulus", o.young},
                                  {"--max-time", o.max_time},
                                  {"--periods", o.periods},
                                  {"--skin", o.skin},
                                  {"--sample-interval", o.sample_interval},
                                  {"--young-floor", o.young_floor},
                                  {"--seed", o.seed}})
        if (v > 0) {
            char b[64];
            std::snprintf(b, sizeof b, "%.17g", v);
            args.insert(args.end(), {flag, b});
        }
    if (o.checkpoint_interval != RunOptions{}.checkpoint_interval) {
        char b[64];
        std::snprintf(b, sizeof b, "%.17g", o.checkpoint_interval / 60);
        args.insert(args.end(), {"--checkpoint-every", b});
    }
    for (const auto& c : o.choices) args.insert(args.end(), {"--choice", c});
    return args;
}

namespace {
// The live children of spawn_logged and whether a stopping signal has arrived. The mutex is held
// across fork in spawn_logged, so that the signal thread either sees a child or stops it from
// being started.
struct Children {
    std::mutex m;
    std::map<pid_t, std::string> live;  // pid -> label
    int stopping = 0;                   // the signal, once one arrived
};
Children& children() {
    static Children c;
    return c;
}

[[noreturn]] void park() {
    for (;;) pause();  // the signal thread ends the process
}

sigset_t stop_signals() {
    sigset_t s;
    sigemptyset(&s);
    sigaddset(&s, SIGINT);
    sigaddset(&s, SIGTERM);
    sigaddset(&s, SIGHUP);
    return s;
}

// Reaps what has ended of `live` (also those another thread reaped: ECHILD); true when none is
// left.
bool reap_ended(std::map<pid_t, std::string>& live) {
    for (auto it = live.begin(); it != live.end();) {
        int st = 0;
        const pid_t r = waitpid(it->first, &st, WNOHANG);
        it = r == it->first || (r < 0 && errno == ECHILD) ? live.erase(it) : std::next(it);
    }
    return live.empty();
}

[[noreturn]] void stop_process(int sig) {
    Children& c = children();
    std::string names;
    size_t n_children = 0;
    {
        const std::lock_guard<std::mutex> lock(c.m);
        c.stopping = sig;
        n_children = c.live.size();
        for (const auto& [pid, label] : c.live) {
            kill(pid, sig == SIGHUP ? SIGTERM : sig);
            if (!label.empty()) names += (names.empty() ? "" : ", ") + label;
        }
    }
    const auto t0 = std::chrono::steady_clock::now();
    bool killed = false;
    for (;;) {
        {
            const std::lock_guard<std::mutex> lock(c.m);
            if (reap_ended(c.live)) break;
            const double waited =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            if (!killed && waited > kStopGraceSeconds) {
                for (const auto& [pid, label] : c.live) kill(pid, SIGKILL);
                killed = true;
            }
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    const size_t removed = io::delete_partial_files();
    std::string what;
    if (n_children)
        what += "; stopped " + std::to_string(n_children) + " child run(s)" +
                (names.empty() ? "" : " (" + names + ")") +
                (killed ? ", killed after " + std::to_string(int(kStopGraceSeconds)) + " s" : "");
    if (removed) what += "; deleted " + std::to_string(removed) + " unfinished file(s)";
    std::fflush(stdout);
    const char* abbrev = sigabbrev_np(sig);
    const std::string name = abbrev ? "SIG" + std::string(abbrev) : "signal " + std::to_string(sig);
    std::fprintf(stderr, "\nbafflebench: stopped by %s%s; finished results are kept\n",
                 name.c_str(), what.c_str());
    std::fflush(stderr);
    _exit(128 + sig);
}
}  // namespace

FileLock::FileLock(const std::string& path, const std::string& waiting_note) {
    const auto dir = std::filesystem::path(path).parent_path();
    std::error_code ec;
    if (!dir.empty()) std::filesystem::create_directories(dir, ec);
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0)
        throw UserError("cannot create the lock file " + path + ": " + std::strerror(errno));
    if (flock(fd_, LOCK_EX | LOCK_NB) == 0) return;
    if (!waiting_note.empty()) {
        std::printf("%s\n", waiting_note.c_str());
        std::fflush(stdout);
    }
    while (flock(fd_, LOCK_EX) != 0)
        if (errno != EINTR) {
            const std::string err = std::strerror(errno);
            ::close(fd_);
            throw UserError("cannot lock " + path + ": " + err);
        }
}

FileLock::~FileLock() {
    if (fd_ >= 0) ::close(fd_);
}

namespace {
// The self-pipe: the handler only writes the signal's number to it; the stop thread reads it.
int g_stop_pipe[2] = {-1, -1};

extern "C" void on_stop_signal(int sig) {
    const int saved = errno;
    const auto b = static_cast<unsigned char>(sig);
    if (write(g_stop_pipe[1], &b, 1) < 0) {
        // nothing to do in a handler: the pipe is full only if a stop is already under way
    }
    errno = saved;
}

void default_signals() {
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    sigemptyset(&dfl.sa_mask);
    for (const int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &dfl, nullptr);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
}
}  // namespace

pid_t fork_child() {
    // The stop signals stay blocked across fork, so that the child never runs this process's
    // handler (it would report the signal to the parent's stop thread); the child then gets the
    // default handling before it unblocks them.
    const sigset_t stop = stop_signals();
    sigset_t old;
    pthread_sigmask(SIG_BLOCK, &stop, &old);
    const pid_t pid = fork();
    if (pid == 0) {
        default_signals();
        return 0;
    }
    pthread_sigmask(SIG_SETMASK, &old, nullptr);
    return pid;
}

void install_signal_handling() {
    static std::once_flag once;
    std::call_once(once, [] {
        if (pipe2(g_stop_pipe, O_CLOEXEC) != 0) return;  // no handling rather than no program
        std::thread([] {
            unsigned char sig = 0;
            while (read(g_stop_pipe[0], &sig, 1) != 1) {
            }
            stop_process(sig);
        }).detach();
        // Handlers rather than a blocked mask: children started by system() or popen() inherit
        // the mask, not the handlers, so they keep the default handling. SA_RESTART: the
        // interrupted thread's system calls resume. A signal ignored at start (nohup, a
        // background job of a script) stays ignored.
        struct sigaction sa {};
        sa.sa_handler = on_stop_signal;
        sigemptyset(&sa.sa_mask);
        sa.sa_flags = SA_RESTART;
        for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
            struct sigaction old {};
            sigaction(sig, nullptr, &old);
            if (old.sa_handler != SIG_IGN) sigaction(sig, &sa, nullptr);
        }
        // main returning while the stop thread stops the children must not exit with 0.
        std::atexit([] {
            bool stopping = false;
            {
                const std::lock_guard<std::mutex> lock(children().m);
                stopping = children().stopping != 0;
            }
            if (stopping) park();
        });
    });
}

pid_t spawn_logged(const std::vector<std::string>& args, const std::string& log,
                   const std::string& label) {
    const auto dir = std::filesystem::path(log).parent_path();
    std::error_code ec;
    if (!dir.empty()) std::filesystem::create_directories(dir, ec);
    if (ec) throw UserError("cannot create the log folder " + dir.string() + ": " + ec.message());
    // Everything the child needs is made before fork: between fork and exec it may only make
    // async-signal-safe calls (another thread may hold the allocator's lock).
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const pid_t parent = getpid();
    std::fflush(stdout);
    std::fflush(stderr);
    Children& c = children();
    std::unique_lock<std::mutex> lock(c.m);
    if (c.stopping) {
        lock.unlock();
        park();
    }
    const pid_t pid = fork_child();
    if (pid < 0) throw UserError("cannot start a child process for " + args.at(0));
    if (pid == 0) {
        // Die with the parent, however it ends (also SIGKILL); it may have ended already.
        prctl(PR_SET_PDEATHSIG, SIGTERM);
        if (getppid() != parent) _exit(128 + SIGTERM);
        // The log is truncated only under its lock: a second sweep's child of the same case
        // finds it held by the live one and leaves the log alone.
        const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT, 0644);
        if (fd >= 0) {
            if (flock(fd, LOCK_EX | LOCK_NB) != 0) _exit(kLogBusy);
            if (ftruncate(fd, 0) != 0) _exit(127);
            dup2(fd, 1);
            dup2(fd, 2);
            if (fd > 2) close(fd);  // 1 and 2 share its open file, so they keep the lock
        }
        execv(argv[0], argv.data());
        _exit(127);
    }
    c.live[pid] = label;
    return pid;
}

pid_t wait_child(int& status) {
    Children& c = children();
    for (;;) {
        {
            // Only our children are reaped (waitpid on each): others, such as popen's, belong to
            // whoever started them. The lock keeps the signal thread from signalling a pid that
            // was reaped (and could be reused) but is still listed.
            std::unique_lock<std::mutex> lock(c.m);
            if (c.stopping) {
                lock.unlock();
                park();
            }
            if (c.live.empty()) return -1;
            for (const auto& [pid, label] : c.live) {
                const pid_t r = waitpid(pid, &status, WNOHANG);
                if (r == pid || (r < 0 && errno == ECHILD)) {
                    c.live.erase(pid);
                    if (r == pid) return pid;
                    break;
                }
            }
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
}

}  // namespace bb::exp
