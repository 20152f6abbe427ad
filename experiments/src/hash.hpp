#pragma once
// FNV-1a 64-bit hash of a key string, as 16 hex digits: names cache and stale-result checks.
// The full key is stored beside the hash, so a collision can never pass for a match.
#include <cstdint>
#include <cstdio>
#include <string>

namespace bb::exp {

inline std::string hash_hex(const std::string& s) {
    uint64_t h = 1469598103934665603ULL;
    for (unsigned char c : s) {
        h ^= c;
        h *= 1099511628211ULL;
    }
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    return buf;
}

}  // namespace bb::exp
