#include "io/h5.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "io/error.hpp"
#include "io/partial_files.hpp"

namespace bb::h5 {

namespace {
std::string with_reason(const std::string& what) {
    const std::string r = last_error();
    return r.empty() ? what : what + " (" + r + ")";
}
void check(herr_t status, const std::string& what) {
    if (status < 0) throw UserError("HDF5: " + with_reason(what + " failed"));
}
hid_t checked(hid_t id, const std::string& what) {
    if (id < 0) throw UserError("HDF5: " + with_reason(what + " failed"));
    return id;
}

herr_t collect_reason(unsigned, const H5E_error2_t* e, void* out) {
    auto& r = *static_cast<std::string*>(out);
    if (!r.empty() || !e->desc) return 0;
    // The sec2 driver's messages carry the system's: "..., errno = 28, error message = 'No space
    // left on device', ...".
    const std::string d = e->desc;
    const std::string tag = "error message = '";
    const auto k = d.find(tag);
    if (k != std::string::npos) {
        const auto end = d.find('\'', k + tag.size());
        r = d.substr(k + tag.size(), end == std::string::npos ? end : end - k - tag.size());
    }
    return 0;
}
herr_t first_desc(unsigned, const H5E_error2_t* e, void* out) {
    auto& r = *static_cast<std::string*>(out);
    if (r.empty() && e->desc) r = e->desc;
    return 0;
}
}  // namespace

std::string last_error() {
    std::string r;
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, collect_reason, &r);
    if (r.empty()) H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, first_desc, &r);
    return r;
}

void quiet() {
    // Before the library's first call: no exit-time clean-up (see h5.hpp).
    static const bool no_atexit = H5dont_atexit() >= 0;
    (void)no_atexit;
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

Handle& Handle::operator=(Handle&& o) noexcept {
    if (this != &o) {
        if (id_ >= 0 && closer_) closer_(id_);
        id_ = o.id_;
        closer_ = o.closer_;
        o.id_ = -1;
    }
    return *this;
}

Handle::~Handle() { close(); }

herr_t Handle::close() {
    herr_t status = 0;
    if (id_ >= 0 && closer_) status = closer_(id_);
    id_ = -1;
    return status;
}

bool Group::exists(const std::string& path) const {
    return H5Lexists(id(), path.c_str(), H5P_DEFAULT) > 0;
}

Group Group::create_group(const std::string& name) const {
    if (exists(name)) return open_group(name);
    hid_t g = checked(H5Gcreate2(id(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                      "create group " + name);
    return Group(Handle(g, H5Gclose));
}

Group Group::open_group(const std::string& name) const {
    if (!exists(name)) throw UserError("HDF5: no group '" + name + "'");
    hid_t g = checked(H5Gopen2(id(), name.c_str(), H5P_DEFAULT), "open group " + name);
    return Group(Handle(g, H5Gclose));
}

static void write_dataset(hid_t loc, const std::string& name, hid_t type, const void* data,
                          int rank, const hsize_t* dims) {
    if (H5Lexists(loc, name.c_str(), H5P_DEFAULT) > 0) H5Ldelete(loc, name.c_str(), H5P_DEFAULT);
    Handle space(checked(H5Screate_simple(rank, dims, nullptr), "dataspace " + name), H5Sclose);
    Handle dset(checked(H5Dcreate2(loc, name.c_str(), type, space.id(), H5P_DEFAULT, H5P_DEFAULT,
                                   H5P_DEFAULT),
                        "create dataset " + name),
                H5Dclose);
    bool empty = false;
    for (int r = 0; r < rank; ++r) empty = empty || dims[r] == 0;
    if (!empty)
        check(H5Dwrite(dset.id(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "write " + name);
}

void Group::write(const std::string& name, const std::vector<double>& data) const {
    hsize_t dims[1] = {data.size()};
    write_dataset(id(), name, H5T_NATIVE_DOUBLE, data.data(), 1, dims);
}

void Group::write2d(const std::string& name, const std::vector<double>& data, size_t rows,
                    size_t cols) const {
    if (data.size() != rows * cols) throw UserError("HDF5: shape mismatch for " + name);
    hsize_t dims[2] = {rows, cols};
    write_dataset(id(), name, H5T_NATIVE_DOUBLE, data.data(), 2, dims);
}

void Group::write_int(const std::string& name, const std::vector<long long>& data) const {
    hsize_t dims[1] = {data.size()};
    write_dataset(id(), name, H5T_NATIVE_LLONG, data.data(), 1, dims);
}

void Group::write_text(const std::string& name, const std::string& text) const {
    Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(type.id(), std::max<size_t>(text.size(), 1));
    H5Tset_strpad(type.id(), H5T_STR_NULLPAD);
    H5Tset_cset(type.id(), H5T_CSET_UTF8);
    const std::string padded = text.empty() ? std::string(1, '\0') : text;
    hsize_t dims[1] = {1};
    write_dataset(id(), name, type.id(), padded.data(), 1, dims);
}

static std::vector<hsize_t> dataset_dims(hid_t dset) {
    Handle space(H5Dget_space(dset), H5Sclose);
    int rank = H5Sget_simple_extent_ndims(space.id());
    std::vector<hsize_t> dims(static_cast<size_t>(std::max(rank, 0)));
    if (rank > 0) H5Sget_simple_extent_dims(space.id(), dims.data(), nullptr);
    return dims;
}

std::vector<double> Group::read(const std::string& name) const {
    if (!exists(name)) throw UserError("HDF5: no dataset '" + name + "'");
    Handle dset(checked(H5Dopen2(id(), name.c_str(), H5P_DEFAULT), "open " + name), H5Dclose);
    auto dims = dataset_dims(dset.id());
    size_t n = 1;
    for (auto d : dims) n *= d;
    std::vector<double> out(n);
    if (n)
        check(H5Dread(dset.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()),
              "read " + name);
    return out;
}

std::vector<double> Group::read2d(const std::string& name, size_t& rows, size_t& cols) const {
    if (!exists(name)) throw UserError("HDF5: no dataset '" + name + "'");
    Handle dset(checked(H5Dopen2(id(), name.c_str(), H5P_DEFAULT), "open " + name), H5Dclose);
    auto dims = dataset_dims(dset.id());
    rows = dims.size() > 0 ? dims[0] : 0;
    cols = dims.size() > 1 ? dims[1] : 1;
    return read(name);
}

std::vector<long long> Group::read_int(const std::string& name) const {
    if (!exists(name)) throw UserError("HDF5: no dataset '" + name + "'");
    Handle dset(checked(H5Dopen2(id(), name.c_str(), H5P_DEFAULT), "open " + name), H5Dclose);
    auto dims = dataset_dims(dset.id());
    size_t n = dims.empty() ? 0 : dims[0];
    std::vector<long long> out(n);
    if (n)
        check(H5Dread(dset.id(), H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()),
              "read " + name);
    return out;
}

static void write_attr(hid_t loc, const std::string& name, hid_t type, const void* data,
                       hid_t space_id) {
    if (H5Aexists(loc, name.c_str()) > 0) H5Adelete(loc, name.c_str());
    Handle a(checked(H5Acreate2(loc, name.c_str(), type, space_id, H5P_DEFAULT, H5P_DEFAULT),
                     "attribute " + name),
             H5Aclose);
    check(H5Awrite(a.id(), type, data), "write attribute " + name);
}

void Group::attr(const std::string& name, double value) const {
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    write_attr(id(), name, H5T_NATIVE_DOUBLE, &value, space.id());
}

void Group::attr(const std::string& name, long long value) const {
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    write_attr(id(), name, H5T_NATIVE_LLONG, &value, space.id());
}

void Group::attr(const std::string& name, const std::string& value) const {
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(type.id(), std::max<size_t>(value.size(), 1));
    H5Tset_strpad(type.id(), H5T_STR_NULLPAD);
    H5Tset_cset(type.id(), H5T_CSET_UTF8);
    std::string padded = value.empty() ? std::string(1, '\0') : value;
    write_attr(id(), name, type.id(), padded.data(), space.id());
}

bool Group::has_attr(const std::string& name) const { return H5Aexists(id(), name.c_str()) > 0; }

double Group::attr_double(const std::string& name) const {
    if (!has_attr(name)) throw UserError("HDF5: no attribute '" + name + "'");
    Handle a(H5Aopen(id(), name.c_str(), H5P_DEFAULT), H5Aclose);
    double v = 0;
    check(H5Aread(a.id(), H5T_NATIVE_DOUBLE, &v), "read attribute " + name);
    return v;
}

std::string Group::attr_string(const std::string& name) const {
    if (!has_attr(name)) throw UserError("HDF5: no attribute '" + name + "'");
    Handle a(H5Aopen(id(), name.c_str(), H5P_DEFAULT), H5Aclose);
    Handle type(H5Aget_type(a.id()), H5Tclose);
    if (H5Tget_class(type.id()) != H5T_STRING)
        throw UserError("HDF5: attribute '" + name + "' is not a string");
    if (H5Tis_variable_str(type.id()) > 0) {
        char* s = nullptr;
        Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
        H5Tset_size(mem.id(), H5T_VARIABLE);
        check(H5Aread(a.id(), mem.id(), &s), "read attribute " + name);
        std::string out = s ? s : "";
        H5free_memory(s);
        return out;
    }
    size_t n = H5Tget_size(type.id());
    std::string out(n, '\0');
    check(H5Aread(a.id(), type.id(), out.data()), "read attribute " + name);
    while (!out.empty() && out.back() == '\0') out.pop_back();
    return out;
}

std::vector<std::string> Group::attr_names() const {
    std::vector<std::string> names;
    // HDF5 1.10: H5Oget_info2 (1.12 renamed it H5Oget_info3).
    H5O_info_t info;
    H5Oget_info2(id(), &info, H5O_INFO_NUM_ATTRS);
    for (hsize_t i = 0; i < info.num_attrs; ++i) {
        char buf[512];
        H5Aget_name_by_idx(id(), ".", H5_INDEX_NAME, H5_ITER_INC, i, buf, sizeof buf, H5P_DEFAULT);
        names.emplace_back(buf);
    }
    return names;
}

std::vector<std::string> Group::children() const {
    std::vector<std::string> names;
    H5G_info_t info;
    H5Gget_info(id(), &info);
    for (hsize_t i = 0; i < info.nlinks; ++i) {
        char buf[512];
        H5Lget_name_by_idx(id(), ".", H5_INDEX_NAME, H5_ITER_INC, i, buf, sizeof buf, H5P_DEFAULT);
        names.emplace_back(buf);
    }
    return names;
}

File File::create(const std::string& path) {
    quiet();
    hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (f < 0) throw UserError(with_reason("cannot create HDF5 file '" + path + "'"));
    File file;
    file.h_ = Handle(f, H5Fclose);
    return file;
}

File File::open(const std::string& path) {
    quiet();
    if (!std::filesystem::exists(path)) throw UserError("no such file '" + path + "'");
    hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) throw UserError(with_reason("'" + path + "' is not a readable HDF5 file"));
    File file;
    file.h_ = Handle(f, H5Fclose);
    return file;
}

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)), part_(path_ + ".part") {
    auto parent = std::filesystem::path(path_).parent_path();
    std::error_code ec;
    if (!parent.empty()) std::filesystem::create_directories(parent, ec);
    if (ec)
        throw UserError("cannot create the folder '" + parent.string() + "' for '" + path_ +
                        "': " + ec.message());
    io::add_partial_file(part_);
    try {
        file_ = File::create(part_);
    } catch (...) {
        std::remove(part_.c_str());  // a failed create may leave an empty file
        io::drop_partial_file(part_);
        throw;
    }
}

AtomicFile::~AtomicFile() {
    if (!committed_) abandon();
}

void AtomicFile::abandon() {
    file_ = File();  // a failed close is not retried (Handle::close)
    std::remove(part_.c_str());
    io::drop_partial_file(part_);
}

void AtomicFile::fail(const std::string& what) {
    abandon();
    committed_ = true;  // abandoned: nothing left for the destructor
    throw UserError("cannot write '" + path_ + "': " + what + "; " +
                    (std::filesystem::exists(path_) ? "the previous file is kept unchanged"
                                                    : "no file was written") +
                    " (free disk space, or check the folder, and run again)");
}

void AtomicFile::commit() {
    if (committed_) throw UserError("HDF5: '" + path_ + "' committed twice");
    // HDF5 buffers metadata and small raw writes: their write errors surface only here.
    if (H5Fflush(file_.id(), H5F_SCOPE_GLOBAL) < 0) fail(with_reason("flushing failed"));
    if (file_.close() < 0) fail(with_reason("closing failed"));
    // The kernel may still hold the data: a write error (disk full on a network file system, an
    // I/O error) shows in fsync, not before.
    const int fd = ::open(part_.c_str(), O_RDONLY);
    if (fd < 0 || ::fsync(fd) != 0) {
        const std::string err = std::strerror(errno);
        if (fd >= 0) ::close(fd);
        fail("fsync of " + part_ + " failed (" + err + ")");
    }
    ::close(fd);
    {
        const hid_t f = H5Fopen(part_.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
        if (f < 0) fail(with_reason("the written file does not open again"));
        if (H5Fclose(f) < 0) fail(with_reason("the written file does not close again"));
    }
    std::error_code ec;
    std::filesystem::rename(part_, path_, ec);
    if (ec) fail("cannot rename '" + part_ + "' to it: " + ec.message());
    committed_ = true;
    io::drop_partial_file(part_);
    // The rename itself reaches the disk with the folder's entry (best effort: a folder that
    // cannot be opened for reading still holds the renamed file).
    const auto parent = std::filesystem::path(path_).parent_path();
    const int dfd = ::open(parent.empty() ? "." : parent.c_str(), O_RDONLY | O_DIRECTORY);
    if (dfd >= 0) {
        ::fsync(dfd);
        ::close(dfd);
    }
}

}  // namespace bb::h5
