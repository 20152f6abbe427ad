#pragma once
// FNV-1a 64-bit hash, as 16 hex digits: names cache files, keys stale-result checks and is the
// results file's checksum. Where it stands for a key, the full key is stored beside the hash, so
// a collision can never pass for a match.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

namespace bb::exp {

class Fnv64 {
  public:
    void add(const void* data, size_t n) {
        const auto* p = static_cast<const unsigned char*>(data);
        for (size_t i = 0; i < n; ++i) {
            h_ ^= p[i];
            h_ *= 1099511628211ULL;
        }
    }
    void add(const std::string& s) { add(s.data(), s.size()); }
    uint64_t value() const { return h_; }
    std::string hex() const {
        char buf[17];
        std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h_));
        return buf;
    }

  private:
    uint64_t h_ = 1469598103934665603ULL;
};

inline std::string hash_hex(const std::string& s) {
    Fnv64 h;
    h.add(s);
    return h.hex();
}

}  // namespace bb::exp
