// Summary peaks and the results file (experiments/RESULTS_FORMAT.md).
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
#include "io/error.hpp"
#include "io/h5.hpp"
#include "registry.hpp"
#include "run.hpp"

namespace bb::exp {

void summarise(const Case& c, const Fidelity& f, RunRecord& r) {
    // The registry derives the smoothed row forces from the probes and reduces every metric
    // that applies to the case (experiments/metrics/registry_defs.cpp).
    for (auto& [k, v] : metrics::derived_series(c, r.series)) r.series[k] = std::move(v);
    const metrics::MemoryCase view(c, r.series, r.attrs_num);
    r.summary = metrics::summarise(view);
    (void)f;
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

void write_results(const std::string& path, const Case& c, const Fidelity& f, const RunRecord& r) {
    h5::AtomicFile out(path);
    h5::File& file = out.file();
    file.attr("format_version", 1LL);
    file.attr("case", c.name);
    file.attr("family", c.family);
    file.attr("diameter_mm", c.family == "mono" ? c.diameter_mm : metrics::kNaN);
    file.attr("psd", c.psd);
    file.attr("slope_deg", c.slope_deg);
    file.attr("variant", c.variant);
    file.attr("fidelity", f.name);
    file.attr("fidelity_json", json::dump(f.to_json(), -1));
    const std::string key = parameter_key(c, f);
    file.attr("parameter_key", key);
    file.attr("parameter_hash", hash_hex(key));
    file.attr("git_revision", git_revision());
    file.attr("created_utc", now_utc());
    file.attr("machine", machine());
    for (const auto& [k, v] : r.attrs_num) file.attr(k, v);
    for (const auto& [k, v] : r.attrs_str) file.attr(k, v);
    file.attr(
        "choices",
        "M1: x in [x_R1 - 4*delta, x_R1), delta = mass-weighted mean diameter, >= 10 particles "
        "per 0.1 m period else NaN; h_f = 2*mean(z); N_Fr from max u_f and max h_f; h_f_fro: "
        "2*mean(z) of the front-most 5% of the mass on the flume when the front reaches M1; "
        "static force: baffle-contact particles slower than 0.1 m/s; run-up: 99th percentile "
        "of particle tops within 3*delta upstream of a row's face (>= 10 particles per period); "
        "smoothing: FFT filter, parabolic window, f_c = 1/(5*sample_interval); forces and "
        "masses scaled to the paper's 0.3 m width; R2 staggered by half a period.");
    h5::Group ts = file.create_group("timeseries");
    for (const auto& [k, v] : r.series) {
        const auto slash = k.find('/');
        if (slash == std::string::npos) {
            ts.write(k, v);
        } else {
            ts.create_group(k.substr(0, slash)).write(k.substr(slash + 1), v);
        }
    }
    if (ts.exists("force")) {
        h5::Group fg = ts.open_group("force");
        fg.attr("static_ke_threshold", "particle speed < 0.1 m/s (kinetic energy < m*0.005 J/kg)");
        fg.attr("smoothing", "5-point FFT filter (parabolic low-pass, f_c = 1/(5*dt_sample))");
    }
    if (ts.exists("runup"))
        ts.open_group("runup").attr(
            "definition", "99th percentile of z + r within 3 delta upstream of the row face");
    if (ts.exists("energy") && r.attrs_num.count("E_0"))
        ts.open_group("energy").attr("E_0", r.attrs_num.at("E_0"));
    h5::Group sm = file.create_group("summary");
    for (const auto& [k, v] : r.summary) sm.attr(k, v);
    if (!r.snapshots.empty()) {
        h5::Group pg = file.create_group("particles");
        for (size_t k = 0; k < r.snapshots.size(); ++k) {
            const auto& v = r.snapshots[k];
            const size_t n = v.size() / 7;
            std::vector<double> x(3 * n), u(3 * n), rad(n);
            for (size_t i = 0; i < n; ++i) {
                for (int d = 0; d < 3; ++d) {
                    x[3 * i + d] = v[7 * i + d];
                    u[3 * i + d] = v[7 * i + 3 + d];
                }
                rad[i] = v[7 * i + 6];
            }
            h5::Group g = pg.create_group(std::to_string(k));
            g.attr("t", r.snapshot_t[k]);
            g.write2d("position", x, n, 3);
            g.write2d("velocity", u, n, 3);
            g.write("radius", rad);
        }
    }
    file.attr("complete", 1LL);
    out.commit();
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
    FILE* f = std::fopen(path.c_str(), "w");
    if (!f) throw UserError("cannot write " + path);
    std::fputs(x.c_str(), f);
    std::fclose(f);
}

bool result_is_current(const std::string& path, const Case& c, const Fidelity& f) {
    if (!std::filesystem::exists(path)) return false;
    try {
        h5::File file = h5::File::open(path);
        return file.has_attr("complete") && file.attr_double("complete") == 1 &&
               file.attr_string("parameter_key") == parameter_key(c, f);
    } catch (const UserError&) {
        return false;
    }
}

}  // namespace bb::exp
