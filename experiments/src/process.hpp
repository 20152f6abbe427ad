#pragma once
// Child runs of this program, shared by `sweep` and `tradeoff`: the command line that reproduces a
// RunOptions exactly, and a fork/exec with the child's output in a log file.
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

// Starts `args` with stdout and stderr to `log` (created, with its folder); returns the pid.
pid_t spawn_logged(const std::vector<std::string>& args, const std::string& log);

}  // namespace bb::exp
