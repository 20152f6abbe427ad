#include "approach.hpp"

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "io/error.hpp"
#include "run.hpp"

namespace bb::exp {

namespace {
// Layout: magic, uint32 version, then the fields of write_approach in order (a string or a
// vector as its uint64 length and its bytes), then the trailer. This machine's byte layout:
// an approach is a cache of one results folder, not an exchange format.
constexpr char kMagic[8] = {'b', 'b', 'a', 'p', 'p', 'r', 'c', 'h'};
constexpr char kTrailer[8] = {'b', 'b', 'a', 'p', 'e', 'n', 'd', '\0'};
constexpr uint32_t kVersion = 1;

class Writer {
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
    std::string bytes;
};

class Reader {
  public:
    explicit Reader(const std::string& b) : b_(b) {}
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

  private:
    const std::string& b_;
    size_t pos_ = 0;
};
}  // namespace

std::string pair_name(const Case& c) { return c.name.substr(0, c.name.rfind('-')); }

std::string pair_key(const Case& c, const Fidelity& f) {
    std::string key = parameter_key(c, f);
    const std::string own = "case=" + c.name + " ";
    if (key.rfind(own, 0) == 0) key = "pair=" + pair_name(c) + " " + key.substr(own.size());
    return key;
}

std::string approach_path(const std::string& out_dir, const Case& c) {
    return (std::filesystem::path(out_dir) / (pair_name(c) + ".approach")).string();
}

std::optional<std::string> why_not_shared(const Fidelity& f, double snapshot_interval) {
    if (f.choices.gate_speed > 0) return "the gate is lifted (choice gate_speed)";
    if (snapshot_interval > 0) return "snapshots are taken";
    return std::nullopt;
}

void write_approach(const std::string& path, const Approach& a) {
    Writer w;
    w.bytes.append(kMagic, sizeof kMagic);
    w.pod(kVersion);
    w.str(a.key);
    w.str(a.revision);
    for (double v : {a.t_branch, a.ek_max, a.max_closure, a.wall_time, a.particle_steps,
                     a.time_force, a.time_neighbour, a.time_integrate, a.rebuilds})
        w.pod(v);
    w.pod(static_cast<uint64_t>(a.series.size()));
    for (const auto& [name, v] : a.series) {
        w.str(name);
        w.doubles(v);
    }
    std::vector<double> flat;
    for (const auto& s : a.samples) flat.insert(flat.end(), s.begin(), s.end());
    w.doubles(flat);
    w.str(a.engine_state);
    w.bytes.append(kTrailer, sizeof kTrailer);

    const std::string tmp = path + ".tmp." + std::to_string(::getpid());
    {
        std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
        if (!f) throw UserError("cannot write the shared approach '" + tmp + "'");
        f.write(w.bytes.data(), static_cast<std::streamsize>(w.bytes.size()));
        if (!f) throw UserError("cannot write the shared approach '" + tmp + "' (disk full?)");
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) throw UserError("cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
}

std::optional<Approach> read_approach(const std::string& path, const std::string& key,
                                      std::string& why) {
    why.clear();
    std::ifstream f(path, std::ios::binary);
    if (!f) return std::nullopt;
    const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    try {
        Reader r(bytes);
        if (std::memcmp(r.take(sizeof kMagic), kMagic, sizeof kMagic) != 0)
            throw UserError("not an approach file");
        if (r.pod<uint32_t>() != kVersion) throw UserError("another format version");
        Approach a;
        a.key = r.str();
        if (a.key != key) {
            why = "made with other parameters";
            return std::nullopt;
        }
        a.revision = r.str();
        for (double* v : {&a.t_branch, &a.ek_max, &a.max_closure, &a.wall_time, &a.particle_steps,
                          &a.time_force, &a.time_neighbour, &a.time_integrate, &a.rebuilds})
            *v = r.pod<double>();
        const auto n = r.length(16);
        for (uint64_t k = 0; k < n; ++k) {
            std::string name = r.str();
            a.series[name] = r.doubles();
        }
        const std::vector<double> flat = r.doubles();
        if (flat.size() % 3 != 0) throw UserError("corrupt end-criterion samples");
        for (size_t k = 0; k < flat.size(); k += 3)
            a.samples.push_back({flat[k], flat[k + 1], flat[k + 2]});
        a.engine_state = r.str();
        if (std::memcmp(r.take(sizeof kTrailer), kTrailer, sizeof kTrailer) != 0 || !r.at_end())
            throw UserError("no trailer");
        return a;
    } catch (const UserError& e) {
        why = std::string("unreadable (") + e.what() + ")";
        return std::nullopt;
    }
}

}  // namespace bb::exp
