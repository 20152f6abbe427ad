#include "resume.hpp"

#include <cstdio>
#include <cstring>
#include <filesystem>

#include "bytes.hpp"
#include "io/atomic_write.hpp"
#include "io/error.hpp"
#include "run.hpp"

namespace bb::exp {

namespace {
// The frame (bytes.hpp) around the fields of write_checkpoint in order: this machine's layout, a
// cache of one results folder.
constexpr Frame kFrame = {{'b', 'b', 'r', 'e', 's', 'u', 'm', 'e'},
                          {'b', 'b', 'r', 's', 'e', 'n', 'd', '\0'},
                          2,  // 2: with the checksum
                          "a run checkpoint"};
}  // namespace

std::string resume_path(const std::string& out_dir, const Case& c) {
    return (std::filesystem::path(out_dir) / (c.name + ".resume")).string();
}

void write_checkpoint(const std::string& path, const RunCheckpoint& k) {
    ByteWriter w;
    open_frame(w, kFrame);
    w.str(k.key);
    w.str(k.revision);
    for (double v : {k.t, k.wall, k.packing_time}) w.pod(v);
    w.pod(static_cast<int32_t>(k.resumes));
    w.pod(static_cast<uint8_t>(k.gate_released));
    w.str(k.engine_state);
    w.str(k.probes_state);
    w.str(k.end_state);
    w.pod(static_cast<uint8_t>(k.approach_pending));
    std::vector<double> flat;
    for (const auto& s : k.approach_samples) flat.insert(flat.end(), s.begin(), s.end());
    w.doubles(flat);
    w.pod(static_cast<uint8_t>(k.branched_from.has_value()));
    if (k.branched_from) put_approach(w, *k.branched_from);
    close_frame(w, kFrame);
    io::write_file_atomically(path, w.bytes, "the run checkpoint");
}

std::optional<RunCheckpoint> read_checkpoint(const std::string& path, const std::string& key,
                                             const std::string& revision, std::string& why) {
    why.clear();
    std::string bytes;
    if (!read_whole_file(path, bytes)) return std::nullopt;
    try {
        ByteReader r(bytes);
        open_frame(r, kFrame);
        RunCheckpoint k;
        k.key = r.str();
        if (k.key != key) {
            why = "made with other parameters";
            return std::nullopt;
        }
        k.revision = r.str();
        if (k.revision != revision) {
            why =
                "saved by another program revision (" + k.revision + ", this is " + revision + ")";
            return std::nullopt;
        }
        for (double* v : {&k.t, &k.wall, &k.packing_time}) *v = r.pod<double>();
        k.resumes = r.pod<int32_t>();
        k.gate_released = r.pod<uint8_t>() != 0;
        k.engine_state = r.str();
        k.probes_state = r.str();
        k.end_state = r.str();
        k.approach_pending = r.pod<uint8_t>() != 0;
        const std::vector<double> flat = r.doubles();
        if (flat.size() % 3 != 0) throw UserError("corrupt end-criterion samples");
        for (size_t i = 0; i < flat.size(); i += 3)
            k.approach_samples.push_back({flat[i], flat[i + 1], flat[i + 2]});
        if (r.pod<uint8_t>() != 0) k.branched_from = get_approach(r);
        close_frame(r, kFrame);
        return k;
    } catch (const UserError& e) {
        why = std::string("unreadable (") + e.what() + ")";
        return std::nullopt;
    }
}

std::string resume_note(const std::string& out_dir, const Case& c, const Fidelity& f) {
    const std::string path = resume_path(out_dir, c);
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) return "";
    std::string why;
    const auto k = read_checkpoint(path, parameter_key(c, f), git_revision(), why);
    if (!k) return "";
    char b[64];
    std::snprintf(b, sizeof b, "resumes at t = %.2f s", k->t);
    return b;
}

}  // namespace bb::exp
