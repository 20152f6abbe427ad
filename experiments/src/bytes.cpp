#include "bytes.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>

namespace bb::exp {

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
