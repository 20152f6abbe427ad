#pragma once
// Headless Chromium for the report's render tests: whether it (and matplotlib) is there, and the
// DOM of a page after its scripts ran. Skipped by the tests when /usr/bin/chromium is absent
// (Debian: apt-get install chromium).
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace bbtest {

inline std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

inline bool chromium_available() { return std::filesystem::exists("/usr/bin/chromium"); }

inline bool plotting_available() {
    const char* env = std::getenv("BB_PYTHON");
    std::string py = env && *env                                   ? env
                     : std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3"
                                                                   : "python3";
    return std::system(("'" + py + "' -c 'import matplotlib, h5py' >/dev/null 2>&1").c_str()) == 0;
}

// Runs headless Chromium on `page` with a window of `width` x `height` px; `mode` is
// "--dump-dom" (the DOM goes to `out`) or "--screenshot=<file>". True when Chromium exited 0.
inline bool chromium(const std::filesystem::path& page, const std::filesystem::path& profile,
                     const std::string& mode, const std::filesystem::path& out, int width = 1400,
                     int height = 900) {
    std::filesystem::create_directories(profile);
    const std::string cmd =
        "timeout 60 /usr/bin/chromium --headless --no-sandbox --disable-gpu --disable-quic "
        "--no-first-run --disable-background-networking --disable-component-update "
        "--disable-sync --hide-scrollbars --window-size=" +
        std::to_string(width) + "," + std::to_string(height) + " --user-data-dir='" +
        profile.string() + "' " + mode + " 'file://" + std::filesystem::absolute(page).string() +
        "' > '" + out.string() + "' 2>/dev/null";
    return std::system(cmd.c_str()) == 0;
}

}  // namespace bbtest
