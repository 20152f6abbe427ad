// Summary metrics (by the registry) and the results file of a run (written by results_file).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <limits>
#include <thread>

#include "flume.hpp"
#include "hash.hpp"
#include "io/atomic_write.hpp"
#include "io/error.hpp"
#include "io/h5.hpp"
#include "paper.hpp"
#include "registry.hpp"
#include "results_file.hpp"
#include "run.hpp"

namespace bb::exp {

void summarise(const Case& c, const Fidelity& f, RunRecord& r) {
    // The registry derives the smoothed row forces from the probes and reduces every metric
    // that applies to the case (experiments/metrics/registry_defs.cpp).
    for (auto& [k, v] : metrics::derived_series(c, r.series)) r.series[k] = std::move(v);
    // The metric choices (choices.hpp) decide which recorded series the metrics read.
    const ChosenView ch = chosen_view(f.choices, c, r.series, r.attrs_num);
    const metrics::MemoryCase view(ch.c, ch.series, ch.attrs);
    r.summary = metrics::summarise(view);
}

std::string machine() {
    char host[256] = {0};
    gethostname(host, sizeof host - 1);
    return std::string(host) + ", " + std::to_string(std::thread::hardware_concurrency()) +
           " cores";
}
std::string now_utc() {
    std::time_t t = std::time(nullptr);
    char b[32];
    std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
    return b;
}

namespace {
// The scene's choices (choices.hpp, experiments/CHOICES.md) and the definitions fixed by the
// paper's words that go with them: recorded in every results file.
std::string choices_json(const Case& c, const Fidelity& f) {
    json::Value o = f.choices.to_json();
    o["m1_length_diameters"] = paper::kM1LengthDiameters;
    o["front_mass_share"] = paper::kFrontMassShare;
    o["smoothing_points"] = paper::kSmoothPoints;
    o["periods"] = f.periods_for(c);
    o["width_scaling"] = "forces and masses x 0.3 m / simulated width";
    return json::dump(o, -1);
}
}  // namespace

void write_results(const std::string& path, const Case& c, const Fidelity& f, const RunRecord& r) {
    results::Result out;
    out.case_name = c.name;
    out.fidelity = f.name;
    out.fidelity_json = json::dump(f.to_json(), -1);
    out.parameter_key = parameter_key(c, f);
    out.choices_json = choices_json(c, f);
    out.numbers = r.attrs_num;
    out.strings = r.attrs_str;
    out.strings["git_revision"] = git_revision();
    out.strings["created_utc"] = now_utc();
    out.strings["machine"] = machine();
    out.series = r.series;
    out.summary = r.summary;
    out.snapshot_t = r.snapshot_t;
    out.snapshots = r.snapshots;
    results::write(path, out);
    if (!r.snapshots.empty()) write_xdmf(path, r);
}

void write_xdmf(const std::string& h5_path, const RunRecord& r) {
    // XDMF 3 temporal collection of point clouds, each pointing into the results file, so that
    // ParaView opens the flow (colour by radius or velocity; Glyph filter with sphere, scale by
    // radius).
    const std::string h5 = std::filesystem::path(h5_path).filename().string();
    std::string x =
        "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n<Domain>\n"
        "<Grid Name=\"flow\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (size_t k = 0; k < r.snapshots.size(); ++k) {
        const size_t n = r.snapshots[k].size() / 7;
        const std::string g = "/particles/" + std::to_string(k);
        const std::string N = std::to_string(n);
        x +=
            "<Grid Name=\"t" + std::to_string(k) + "\" GridType=\"Uniform\">\n<Time Value=\"" +
            std::to_string(r.snapshot_t[k]) +
            "\"/>\n<Topology TopologyType=\"Polyvertex\" NodesPerElement=\"1\" "
            "NumberOfElements=\"" +
            N +
            "\"/>\n<Geometry GeometryType=\"XYZ\"><DataItem "
            "Dimensions=\"" +
            N + " 3\" Format=\"HDF\" NumberType=\"Float\" Precision=\"8\">" + h5 + ":" + g +
            "/position</DataItem></Geometry>\n<Attribute Name=\"velocity\" "
            "AttributeType=\"Vector\" Center=\"Node\"><DataItem Dimensions=\"" +
            N + " 3\" Format=\"HDF\" NumberType=\"Float\" Precision=\"8\">" + h5 + ":" + g +
            "/velocity</DataItem></Attribute>\n<Attribute Name=\"radius\" AttributeType=\"Scalar\" "
            "Center=\"Node\"><DataItem Dimensions=\"" +
            N +
            "\" Format=\"HDF\" NumberType=\"Float\" "
            "Precision=\"8\">" +
            h5 + ":" + g + "/radius</DataItem></Attribute>\n</Grid>\n";
    }
    x += "</Grid>\n</Domain>\n</Xdmf>\n";
    const std::string path = std::filesystem::path(h5_path).replace_extension(".xdmf").string();
    io::write_file_atomically(path, x, "the XDMF");
}

bool result_is_current(const std::string& path, const Case& c, const Fidelity& f) {
    const results::Opened r = results::open(path, c.name);
    return r.ok() && r.file->header().parameter_key == parameter_key(c, f);
}

}  // namespace bb::exp
