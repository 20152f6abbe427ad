#include "process.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <utility>

#include "io/error.hpp"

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
    return args;
}

pid_t spawn_logged(const std::vector<std::string>& args, const std::string& log) {
    const auto dir = std::filesystem::path(log).parent_path();
    if (!dir.empty()) std::filesystem::create_directories(dir);
    std::fflush(stdout);
    std::fflush(stderr);
    const pid_t pid = fork();
    if (pid < 0) throw UserError("cannot start a child process for " + args.at(0));
    if (pid == 0) {
        FILE* lf = std::fopen(log.c_str(), "w");
        if (lf) {
            dup2(fileno(lf), 1);
            dup2(fileno(lf), 2);
        }
        std::vector<char*> argv;
        for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        execv(argv[0], argv.data());
        _exit(127);
    }
    return pid;
}

}  // namespace bb::exp
