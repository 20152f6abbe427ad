#pragma once
// FNV-1a 64-bit hash of a key string, as 16 hex digits: names cache and stale-result checks.
// The full key is stored beside the hash, so a collision can never pass for a match.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

namespace bb::exp {

inline constexpr uint64_t kFnvOffset = 1469598103934665603ULL;

// FNV-1a over `n` bytes, continuing from `h` (chain calls to hash several buffers as one).
inline uint64_t fnv1a(const void* data, size_t n, uint64_t h = kFnvOffset) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) {
        h ^= p[i];
        h *= 1099511628211ULL;
    }
    return h;
}

inline std::string hex16(uint64_t h) {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    return buf;
}

inline std::string hash_hex(const std::string& s) { return hex16(fnv1a(s.data(), s.size())); }

}  // namespace bb::exp
