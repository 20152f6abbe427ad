#pragma once
// Byte buffers of this machine's layout for the caches of a results folder (the shared approach,
// a run's checkpoint): scalars as their bytes, a string or a vector as its uint64 length and its
// elements. A cache is read back by the program that wrote it, never exchanged.
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "io/error.hpp"

namespace bb::exp {

class ByteWriter {
  public:
    template <class T>
    void pod(const T& v) {
        bytes.append(reinterpret_cast<const char*>(&v), sizeof(T));
    }
    void str(const std::string& s) {
        pod(static_cast<uint64_t>(s.size()));
        bytes.append(s);
    }
    void doubles(const std::vector<double>& v) {
        pod(static_cast<uint64_t>(v.size()));
        bytes.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
    }
    // Named series (a probe's): their count, then each name and its values.
    void named(const std::map<std::string, std::vector<double>>& m) {
        pod(static_cast<uint64_t>(m.size()));
        for (const auto& [name, v] : m) {
            str(name);
            doubles(v);
        }
    }
    std::string bytes;
};

// Reads what ByteWriter wrote; a buffer that ends early or a length that runs past its end is a
// bb::UserError.
class ByteReader {
  public:
    explicit ByteReader(const std::string& b) : b_(b) {}
    template <class T>
    T pod() {
        T v;
        std::memcpy(&v, take(sizeof(T)), sizeof(T));
        return v;
    }
    std::string str() {
        const uint64_t n = length(1);
        return std::string(take(n), n);
    }
    std::vector<double> doubles() {
        const uint64_t n = length(sizeof(double));
        std::vector<double> v(n);
        if (n) std::memcpy(v.data(), take(n * sizeof(double)), n * sizeof(double));
        return v;
    }
    std::map<std::string, std::vector<double>> named() {
        std::map<std::string, std::vector<double>> m;
        const uint64_t n = length(16);
        for (uint64_t k = 0; k < n; ++k) {
            std::string name = str();
            m[name] = doubles();
        }
        return m;
    }
    const char* take(size_t k) {
        if (k > b_.size() - pos_) throw UserError("truncated");
        const char* p = b_.data() + pos_;
        pos_ += k;
        return p;
    }
    uint64_t length(size_t min_size) {
        const auto n = pod<uint64_t>();
        if (n > (b_.size() - pos_) / min_size) throw UserError("a length runs past the end");
        return n;
    }
    bool at_end() const { return pos_ == b_.size(); }
    const std::string& buffer() const { return b_; }

  private:
    const std::string& b_;
    size_t pos_ = 0;
};

// The frame of a cache file: an 8-byte magic and a uint32 format version before its fields; after
// them the checksum of everything before it (FNV-1a 64, the results file's rule, as a uint64) and
// an 8-byte trailer (a file cut short has none). An edited or damaged byte anywhere, a sphere's
// radius in the engine state as much as a length, fails the checksum.
struct Frame {
    char magic[8];
    char trailer[8];
    uint32_t version;
    const char* what;  // "an approach file", "a run checkpoint": named in errors
};
void open_frame(ByteWriter& w, const Frame& f);
void close_frame(ByteWriter& w, const Frame& f);
// bb::UserError "not <what>" or "another format version"; "no trailer" when the trailer is
// not there; "its data do not match its checksum" when a byte was changed. open_frame checks the
// whole buffer before any field is read; close_frame checks that the fields end at the checksum.
void open_frame(ByteReader& r, const Frame& f);
void close_frame(ByteReader& r, const Frame& f);

// A cache file is written with io::write_file_atomically (io/atomic_write.hpp).

// The whole file; false when it cannot be opened.
bool read_whole_file(const std::string& path, std::string& bytes);

}  // namespace bb::exp
