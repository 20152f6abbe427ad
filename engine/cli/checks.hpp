#pragma once
// Command-line value checks with one short message (CLI11's own range checks print the whole
// double range).
#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <string>

namespace bb::cli {

// A number above 0 (strict) or at least 0.
inline CLI::Validator lower_bound_check(bool strict) {
    return CLI::Validator(
        [strict](std::string& s) -> std::string {
            double v = 0;
            size_t used = 0;
            try {
                v = std::stod(s, &used);
            } catch (const std::exception&) {
                used = 0;
            }
            if (used == 0 || used != s.size()) return "'" + s + "' is not a number";
            if (strict ? v > 0 : v >= 0) return std::string();
            return std::string(strict ? "must be > 0" : "must be >= 0") + ", got " + s;
        },
        strict ? "> 0" : ">= 0");
}
inline CLI::Validator positive() { return lower_bound_check(true); }
// Any finite number: an empty value ('' read as 0), nan, inf and 1e400 are refused.
inline CLI::Validator finite_number() {
    return CLI::Validator(
        [](std::string& s) -> std::string {
            double v = 0;
            size_t used = 0;
            try {
                v = std::stod(s, &used);
            } catch (const std::exception&) {
                used = 0;
            }
            if (used == 0 || used != s.size() || !std::isfinite(v))
                return "'" + s + "' is not a finite number";
            return std::string();
        },
        "number");
}
inline CLI::Validator non_negative() { return lower_bound_check(false); }

// A folder: a path naming a file is refused (`--out results.h5`); with must_exist, so is a
// missing one. A missing folder is otherwise created by whoever writes into it.
inline CLI::Validator folder(bool must_exist) {
    return CLI::Validator(
        [must_exist](std::string& s) -> std::string {
            if (s.empty()) return "an empty folder name";  // was an internal error
            std::error_code ec;
            const bool exists = std::filesystem::exists(s, ec);
            if (exists && !std::filesystem::is_directory(s, ec))
                return "'" + s + "' is a file, not a folder";
            if (must_exist && !exists) return "folder '" + s + "' does not exist";
            return std::string();
        },
        "folder");
}

}  // namespace bb::cli
