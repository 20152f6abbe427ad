#include "io/atomic_write.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include "io/error.hpp"
#include "io/partial_files.hpp"

namespace bb::io {

namespace {

std::string reason(int err) { return std::strerror(err); }

// The folder's entry of a renamed file reaches the disk with the folder (best effort: a folder
// that cannot be opened for reading still holds the renamed file).
void sync_folder_of(const std::string& path) {
    const auto parent = std::filesystem::path(path).parent_path();
    const int dfd = ::open(parent.empty() ? "." : parent.c_str(), O_RDONLY | O_DIRECTORY);
    if (dfd >= 0) {
        ::fsync(dfd);
        ::close(dfd);
    }
}

std::string temporary_path_for(const std::string& path) {
    static std::atomic<unsigned long> counter{0};
    return path + ".part." + std::to_string(::getpid()) + "." + std::to_string(++counter);
}

}  // namespace

void write_file_atomically(const std::string& path, std::string_view bytes, const std::string& what,
                           unsigned mode) {
    const std::string named = what.empty() ? "'" + path + "'" : what + " '" + path + "'";
    const std::string tmp = temporary_path_for(path);
    int fd = -1;
    // Deletes the temporary file and throws; `step` says what failed, `err` is its errno.
    const auto fail = [&](const std::string& step, int err) {
        if (fd >= 0) ::close(fd);
        ::unlink(tmp.c_str());
        drop_partial_file(tmp);
        std::error_code ec;
        const bool kept = std::filesystem::exists(path, ec);
        throw UserError("cannot write " + named + ": " + step + " (" + reason(err) + "); " +
                        (kept ? "the previous file is kept unchanged" : "no file was written") +
                        " (free disk space, or check the folder, and run again)");
    };
    add_partial_file(tmp);
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, static_cast<mode_t>(mode));
    if (fd < 0) fail("cannot create " + tmp, errno);
    size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0) {
            if (errno == EINTR) continue;
            fail("writing " + tmp + " failed after " + std::to_string(done) + " of " +
                     std::to_string(bytes.size()) + " bytes",
                 errno);
        }
        if (n == 0) fail("writing " + tmp + " made no progress", EIO);
        done += static_cast<size_t>(n);
    }
    // The kernel may still hold the data: a write error (disk full on a network file system, an
    // I/O error) shows in fsync or close, not before.
    if (::fsync(fd) != 0) fail("fsync of " + tmp + " failed", errno);
    const int closed = ::close(fd);
    fd = -1;
    if (closed != 0) fail("closing " + tmp + " failed", errno);
    if (::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot rename " + tmp + " to it", errno);
    drop_partial_file(tmp);
    sync_folder_of(path);
}

}  // namespace bb::io
