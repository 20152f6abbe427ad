#pragma once
// Runs the program's report (and fitting) subcommands in-process on one command line, as the
// binary would parse it, and returns the error message ("" on success); stdout is swallowed.
#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <exception>
#include <string>

namespace bb {
void register_report_commands(CLI::App& app);
void register_fitting_commands(CLI::App& app);
}  // namespace bb

namespace bbtest {

inline std::string run_cli(const std::string& line) {
    CLI::App app;
    bb::register_report_commands(app);
    bb::register_fitting_commands(app);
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

}  // namespace bbtest
