#include "bytes.hpp"

#include <fstream>
#include <iterator>

namespace bb::exp {

void open_frame(ByteWriter& w, const Frame& f) {
    w.bytes.append(f.magic, sizeof f.magic);
    w.pod(f.version);
}

void close_frame(ByteWriter& w, const Frame& f) { w.bytes.append(f.trailer, sizeof f.trailer); }

void open_frame(ByteReader& r, const Frame& f) {
    if (std::memcmp(r.take(sizeof f.magic), f.magic, sizeof f.magic) != 0)
        throw UserError(std::string("not ") + f.what);
    if (r.pod<uint32_t>() != f.version) throw UserError("another format version");
}

void close_frame(ByteReader& r, const Frame& f) {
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
