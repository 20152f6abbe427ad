#include "bytes.hpp"

#include <fstream>
#include <iterator>
#include <string>

#include "hash.hpp"

namespace bb::exp {

void open_frame(ByteWriter& w, const Frame& f) {
    w.bytes.append(f.magic, sizeof f.magic);
    w.pod(f.version);
}

namespace {
uint64_t checksum_of(const char* data, size_t n) {
    Fnv64 h;
    h.add(data, n);
    return h.value();
}
}  // namespace

void close_frame(ByteWriter& w, const Frame& f) {
    w.pod(checksum_of(w.bytes.data(), w.bytes.size()));
    w.bytes.append(f.trailer, sizeof f.trailer);
}

void open_frame(ByteReader& r, const Frame& f) {
    if (std::memcmp(r.take(sizeof f.magic), f.magic, sizeof f.magic) != 0)
        throw UserError(std::string("not ") + f.what);
    if (r.pod<uint32_t>() != f.version) throw UserError("another format version");
    const std::string& b = r.buffer();
    const size_t tail = sizeof(uint64_t) + sizeof f.trailer;
    if (b.size() < sizeof f.magic + sizeof(uint32_t) + tail ||
        std::memcmp(b.data() + b.size() - sizeof f.trailer, f.trailer, sizeof f.trailer) != 0)
        throw UserError("no trailer");
    uint64_t stored = 0;
    std::memcpy(&stored, b.data() + b.size() - tail, sizeof stored);
    if (checksum_of(b.data(), b.size() - tail) != stored)
        throw UserError("its data do not match its checksum: edited or damaged");
}

void close_frame(ByteReader& r, const Frame& f) {
    r.take(sizeof(uint64_t));  // the checksum, checked by open_frame
    if (std::memcmp(r.take(sizeof f.trailer), f.trailer, sizeof f.trailer) != 0 || !r.at_end())
        throw UserError("no trailer");
}

bool read_whole_file(const std::string& path, std::string& bytes) {
    std::ifstream f(path, std::ios::binary);
    if (!f) return false;
    bytes.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    return true;
}

}  // namespace bb::exp
