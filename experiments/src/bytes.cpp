#include "bytes.hpp"

#include <unistd.h>

#include <filesystem>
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

void write_file_atomically(const std::string& path, const std::string& bytes,
                           const std::string& what) {
    const std::string tmp = path + ".tmp." + std::to_string(::getpid());
    {
        std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
        if (!f) throw UserError("cannot write the " + what + " '" + tmp + "'");
        f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        if (!f) throw UserError("cannot write the " + what + " '" + tmp + "' (disk full?)");
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) throw UserError("cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
}

bool read_whole_file(const std::string& path, std::string& bytes) {
    std::ifstream f(path, std::ios::binary);
    if (!f) return false;
    bytes.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    return true;
}

}  // namespace bb::exp
