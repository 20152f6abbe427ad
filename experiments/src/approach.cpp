#include "approach.hpp"

#include <cstring>
#include <filesystem>

#include "bytes.hpp"
#include "io/atomic_write.hpp"
#include "io/error.hpp"
#include "run.hpp"

namespace bb::exp {

namespace {
// The frame (bytes.hpp) around the fields of write_approach in order (a string or a
// vector as its uint64 length and its bytes), then the trailer. This machine's byte layout:
// an approach is a cache of one results folder, not an exchange format.
constexpr Frame kFrame = {{'b', 'b', 'a', 'p', 'p', 'r', 'c', 'h'},
                          {'b', 'b', 'a', 'p', 'e', 'n', 'd', '\0'},
                          2,  // 2: with the checksum
                          "an approach file"};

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

void put_approach(ByteWriter& w, const Approach& a) {
    w.str(a.key);
    w.str(a.revision);
    for (double v : {a.t_branch, a.ek_max, a.max_closure, a.wall_time, a.particle_steps,
                     a.time_force, a.time_neighbour, a.time_integrate, a.rebuilds})
        w.pod(v);
    w.named(a.series);
    std::vector<double> flat;
    for (const auto& s : a.samples) flat.insert(flat.end(), s.begin(), s.end());
    w.doubles(flat);
    w.str(a.engine_state);
}

Approach get_approach(ByteReader& r) {
    Approach a;
    a.key = r.str();
    a.revision = r.str();
    for (double* v : {&a.t_branch, &a.ek_max, &a.max_closure, &a.wall_time, &a.particle_steps,
                      &a.time_force, &a.time_neighbour, &a.time_integrate, &a.rebuilds})
        *v = r.pod<double>();
    a.series = r.named();
    const std::vector<double> flat = r.doubles();
    if (flat.size() % 3 != 0) throw UserError("corrupt end-criterion samples");
    for (size_t k = 0; k < flat.size(); k += 3)
        a.samples.push_back({flat[k], flat[k + 1], flat[k + 2]});
    a.engine_state = r.str();
    return a;
}

void write_approach(const std::string& path, const Approach& a) {
    ByteWriter w;
    open_frame(w, kFrame);
    put_approach(w, a);
    close_frame(w, kFrame);
    io::write_file_atomically(path, w.bytes, "the shared approach");
}

std::optional<Approach> read_approach(const std::string& path, const std::string& key,
                                      std::string& why) {
    why.clear();
    std::string bytes;
    if (!read_whole_file(path, bytes)) return std::nullopt;
    try {
        ByteReader r(bytes);
        open_frame(r, kFrame);
        Approach a = get_approach(r);
        if (a.key != key) {
            why = "made with other parameters";
            return std::nullopt;
        }
        close_frame(r, kFrame);
        return a;
    } catch (const UserError& e) {
        why = std::string("unreadable (") + e.what() + ")";
        return std::nullopt;
    }
}

}  // namespace bb::exp
