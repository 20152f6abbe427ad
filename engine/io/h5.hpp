#pragma once
// Thin RAII layer over the HDF5 C API: files, groups, 1-D/2-D double datasets, attributes.
// Writers go through AtomicFile, which writes `<path>.part` and renames it on commit(), so a
// killed run never leaves a file under the final name, and a failed write (disk full, quota, I/O
// error) never replaces a good file: commit() checks the flush, the close and an fsync, reopens
// the part file, and renames only then.
//
// The library's own exit-time clean-up is switched off (H5dont_atexit): after a failed close it
// flushed the broken file again at exit and crashed (rc 139). Files that are not committed are
// abandoned and their part files removed; nothing else is written at exit.
#include <hdf5.h>

#include <string>
#include <vector>

namespace bb::h5 {

class Handle {
  public:
    Handle() = default;
    explicit Handle(hid_t id, herr_t (*closer)(hid_t)) : id_(id), closer_(closer) {}
    Handle(Handle&& o) noexcept : id_(o.id_), closer_(o.closer_) { o.id_ = -1; }
    Handle& operator=(Handle&& o) noexcept;
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    ~Handle();
    hid_t id() const { return id_; }
    // Closes now and returns the library's status; the handle is empty afterwards either way
    // (a failed close is never retried).
    herr_t close();
    bool valid() const { return id_ >= 0; }

  private:
    hid_t id_ = -1;
    herr_t (*closer_)(hid_t) = nullptr;
};

// A location (file or group) to read and write under.
class Group {
  public:
    Group() = default;
    explicit Group(Handle h) : h_(std::move(h)) {}
    hid_t id() const { return h_.id(); }

    Group create_group(const std::string& name) const;  // creates if missing, opens otherwise
    Group open_group(const std::string& name) const;    // throws bb::UserError if missing
    bool exists(const std::string& path) const;

    void write(const std::string& name, const std::vector<double>& data) const;
    // Row-major rows x cols.
    void write2d(const std::string& name, const std::vector<double>& data, size_t rows,
                 size_t cols) const;
    void write_int(const std::string& name, const std::vector<long long>& data) const;
    // A text of any length (an attribute holds at most 64 kB) as a one-element string dataset.
    void write_text(const std::string& name, const std::string& text) const;
    std::vector<double> read(const std::string& name) const;
    std::vector<double> read2d(const std::string& name, size_t& rows, size_t& cols) const;
    std::vector<long long> read_int(const std::string& name) const;

    void attr(const std::string& name, double value) const;
    void attr(const std::string& name, long long value) const;
    void attr(const std::string& name, const std::string& value) const;
    void attr(const std::string& name, const char* value) const { attr(name, std::string(value)); }
    bool has_attr(const std::string& name) const;
    double attr_double(const std::string& name) const;
    std::string attr_string(const std::string& name) const;
    std::vector<std::string> attr_names() const;
    std::vector<std::string> children() const;

  protected:
    Handle h_;
};

class File : public Group {
  public:
    static File create(const std::string& path);  // truncates
    static File open(const std::string& path);    // read-only; throws bb::UserError on failure
    herr_t close() { return h_.close(); }         // the library's status (< 0: failed)
};

// Write to `<path>.part`; commit() flushes, closes, fsyncs, checks that the part file opens, then
// renames it to `path`. Any failure on the way throws bb::UserError naming the file and the
// system's reason, deletes the part file and leaves `path` as it was. Destroyed without commit(),
// it deletes the partial file. Part files are listed in bb::io's partial-file registry while they
// exist, so that a process stopped by a signal removes them (io/partial_files.hpp).
class AtomicFile {
  public:
    explicit AtomicFile(std::string path);
    ~AtomicFile();
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;
    File& file() { return file_; }
    void commit();
    const std::string& part_path() const { return part_; }

  private:
    [[noreturn]] void fail(const std::string& what);
    void abandon();
    std::string path_, part_;
    File file_;
    bool committed_ = false;
};

// The innermost system or library reason on HDF5's error stack of this thread (e.g. "No space
// left on device"), or "" when the stack is empty.
std::string last_error();

// Silence HDF5's own error stack printing; our callers report errors themselves.
void quiet();

}  // namespace bb::h5
