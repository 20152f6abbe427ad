#include "io/partial_files.hpp"

#include <unistd.h>

#include <algorithm>
#include <mutex>

namespace bb::io {

namespace {
std::mutex& registry_mutex() {
    static std::mutex m;
    return m;
}
std::vector<std::string>& registry() {
    static std::vector<std::string> files;
    return files;
}
}  // namespace

void add_partial_file(const std::string& path) {
    const std::lock_guard<std::mutex> lock(registry_mutex());
    registry().push_back(path);
}

void drop_partial_file(const std::string& path) {
    const std::lock_guard<std::mutex> lock(registry_mutex());
    auto& r = registry();
    const auto it = std::find(r.begin(), r.end(), path);
    if (it != r.end()) r.erase(it);
}

std::vector<std::string> partial_files() {
    const std::lock_guard<std::mutex> lock(registry_mutex());
    return registry();
}

size_t delete_partial_files() {
    const std::lock_guard<std::mutex> lock(registry_mutex());
    size_t n = 0;
    for (const auto& p : registry()) n += ::unlink(p.c_str()) == 0;
    registry().clear();
    return n;
}

}  // namespace bb::io
