#pragma once
// Helpers of the reliability tests: a scratch folder per test and process, a file's bytes, an
// error's message, polling.
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <thread>

namespace bb::test {

// An empty folder <tmp>/bb_<name>_<pid> (removed first if it exists).
inline std::filesystem::path scratch_dir(const std::string& name) {
    const auto d =
        std::filesystem::temp_directory_path() / ("bb_" + name + "_" + std::to_string(getpid()));
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d;
}

inline std::string read_all(const std::filesystem::path& p) {
    std::ifstream f(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// The message of what `f` throws, "" when it throws nothing.
inline std::string message_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const std::exception& e) {
        return e.what();
    }
    return "";
}

inline bool has(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

// Polls `ok` every 20 ms for up to `seconds`.
inline bool wait_until(const std::function<bool()>& ok, double seconds) {
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds) {
        if (ok()) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
}

}  // namespace bb::test
