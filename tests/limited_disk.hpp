#pragma once
// A write under a disk that fills up, for real: `in_full_disk_child` runs a function in a child
// process whose file-size limit is `limit` bytes (RLIMIT_FSIZE; with SIGXFSZ ignored the kernel
// refuses writes past it with EFBIG, "File too large", as a full disk refuses them with ENOSPC).
// Shared by the test programs of several stages (issue 28, items 1-3).
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <set>
#include <string>

#include "io/error.hpp"

namespace bbtest_disk {

// What the child did.
enum Outcome {
    kWrote = 0,       // `write` returned
    kRefused = 2,     // bb::UserError whose message holds every one of `must_say`
    kVague = 4,       // bb::UserError without one of them
    kOtherError = 3,  // any other exception
};

// Runs `write` in a child limited to `limit` bytes per file; returns the Outcome, or 100 + the
// signal when the child died of one. The child's stdout goes to `output` (keep it small: the
// limit applies to it too).
inline int in_full_disk_child(const std::function<void()>& write, rlim_t limit,
                              const std::set<std::string>& must_say,
                              const std::string& output = "/dev/null") {
    const pid_t pid = fork();
    if (pid == 0) {
        std::signal(SIGXFSZ, SIG_IGN);
        const rlimit rl{limit, limit};
        setrlimit(RLIMIT_FSIZE, &rl);
        if (!std::freopen(output.c_str(), "w", stdout)) _exit(5);
        int code = kWrote;
        try {
            write();
        } catch (const bb::UserError& e) {
            const std::string m = e.what();
            code = kRefused;
            for (const auto& s : must_say)
                if (m.find(s) == std::string::npos) code = kVague;
        } catch (...) {
            code = kOtherError;
        }
        std::fflush(stdout);
        _exit(code);  // no exit-time clean-up of the parent's state
    }
    int st = 0;
    waitpid(pid, &st, 0);
    return WIFEXITED(st) ? WEXITSTATUS(st) : 100 + WTERMSIG(st);
}

// The names of the files in `dir` (no recursion): a failed write must leave no temporary file.
inline std::set<std::string> names_in(const std::filesystem::path& dir) {
    std::set<std::string> s;
    for (const auto& e : std::filesystem::directory_iterator(dir))
        s.insert(e.path().filename().string());
    return s;
}

}  // namespace bbtest_disk
