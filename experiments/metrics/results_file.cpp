// The results file's writer and reader (experiments/RESULTS_FORMAT.md).
#include "results_file.hpp"

#include <algorithm>
#include <filesystem>
#include <set>

#include "hash.hpp"
#include "io/error.hpp"
#include "io/h5.hpp"

namespace bb::results {

namespace fs = std::filesystem;

namespace {

// Root attributes with a fixed meaning; Result::numbers and ::strings may not use these names.
const std::set<std::string> kReserved = {"format_version",
                                         "complete",
                                         "case",
                                         "family",
                                         "diameter_mm",
                                         "psd",
                                         "slope_deg",
                                         "variant",
                                         "fidelity",
                                         "fidelity_json",
                                         "parameter_key",
                                         "parameter_hash",
                                         "choices",
                                         "checksum",
                                         "checksum_covers",
                                         "checksum_attributes"};

constexpr const char* kCovers =
    "case, parameter_key, every /timeseries dataset (names and values), every /summary value";

// The checksum: FNV-1a over the case name, the parameter key, each series (sorted by name) and
// each summary value (sorted by name), doubles as their bytes. Writer and reader use this one.
class Checksum {
  public:
    Checksum(const std::string& case_name, const std::string& key) {
        h_.add("bafflebench results v" + std::to_string(kFormatVersion) + "\ncase=" + case_name +
               "\nkey=" + key + "\n");
    }
    void series(const std::string& name, const std::vector<double>& v) {
        h_.add("series " + name + " " + std::to_string(v.size()) + "\n");
        h_.add(v.data(), v.size() * sizeof(double));
    }
    void summary(const std::map<std::string, double>& s) {
        for (const auto& [k, v] : s) {
            h_.add("summary " + k + "\n");
            h_.add(&v, sizeof v);
        }
    }
    std::string hex() const { return h_.hex(); }

  private:
    exp::Fnv64 h_;
};

// The second checksum, over every root attribute but the checksums and `complete` (names sorted,
// each with its number's bytes or its text): fidelity, git_revision, dt, wall_time, ... are
// printed and used, and an edit of one went unnoticed. Computed from the file, by the writer on
// its part file as by the reader. Files written before it have none and are read as before.
std::string attributes_checksum(const h5::File& f) {
    std::vector<std::string> names = f.attr_names();
    std::sort(names.begin(), names.end());
    exp::Fnv64 h;
    for (const auto& a : names) {
        if (a == "checksum" || a == "checksum_covers" || a == "checksum_attributes" ||
            a == "complete")
            continue;
        h.add("attr " + a + "\n");
        try {
            const double v = f.attr_double(a);
            h.add(&v, sizeof v);
        } catch (const std::exception&) {
            h.add(f.attr_string(a) + "\n");
        }
    }
    return h.hex();
}

std::string join(const std::vector<std::string>& v) {
    std::string out;
    for (const auto& s : v) out += (out.empty() ? "" : "\n") + s;
    return out;
}

std::vector<std::string> split_lines(const std::string& s) {
    std::vector<std::string> out;
    size_t a = 0;
    while (a < s.size()) {
        const size_t b = std::min(s.find('\n', a), s.size());
        if (b > a) out.push_back(s.substr(a, b - a));
        a = b + 1;
    }
    return out;
}

void write_identity(const h5::File& f, const exp::Case& c, const Result& r) {
    f.attr("format_version", kFormatVersion);
    f.attr("case", c.name);
    f.attr("family", c.family);
    f.attr("diameter_mm", c.family == "mono" ? c.diameter_mm : metrics::kNaN);
    f.attr("psd", c.psd);
    f.attr("slope_deg", c.slope_deg);
    f.attr("variant", c.variant);
    f.attr("fidelity", r.fidelity);
    f.attr("fidelity_json", r.fidelity_json);
    f.attr("parameter_key", r.parameter_key);
    f.attr("parameter_hash", exp::hash_hex(r.parameter_key));
    f.attr("choices", r.choices_json.empty() ? "{}" : r.choices_json);
    for (const auto& [k, v] : r.numbers) f.attr(k, v);
    for (const auto& [k, v] : r.strings) f.attr(k, v);
}

void write_series(const h5::File& f, const Result& r) {
    const h5::Group ts = f.create_group("timeseries");
    std::vector<std::string> names;
    for (const auto& [k, v] : r.series) {
        // A name's path ("m1/u_f", "alt/m1_side=downstream/m1/u_f") as nested groups.
        std::vector<h5::Group> path;
        path.reserve(4);
        size_t start = 0, slash;
        while ((slash = k.find('/', start)) != std::string::npos) {
            h5::Group g =
                (path.empty() ? ts : path.back()).create_group(k.substr(start, slash - start));
            path.push_back(std::move(g));
            start = slash + 1;
        }
        (path.empty() ? ts : path.back()).write(k.substr(start), v);
        names.push_back(k);
    }
    ts.attr("series", join(names));
    if (ts.exists("energy") && r.numbers.count("E_0"))
        ts.open_group("energy").attr("E_0", r.numbers.at("E_0"));
}

void write_snapshots(const h5::File& f, const Result& r) {
    if (r.snapshots.empty()) return;
    const h5::Group pg = f.create_group("particles");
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
        const h5::Group g = pg.create_group(std::to_string(k));
        g.attr("t", r.snapshot_t.at(k));
        g.write2d("position", x, n, 3);
        g.write2d("velocity", u, n, 3);
        g.write("radius", rad);
    }
}

}  // namespace

void write(const std::string& path, const Result& r) {
    const exp::Case& c = exp::find_case(r.case_name);
    for (const auto& [k, v] : r.series)
        if (!metrics::find_probe(k))
            throw UserError("results file: series '" + k + "' is not a registry probe");
    for (const auto& [k, v] : r.numbers)
        if (kReserved.count(k)) throw UserError("results file: '" + k + "' is a reserved name");
    for (const auto& [k, v] : r.strings)
        if (kReserved.count(k)) throw UserError("results file: '" + k + "' is a reserved name");
    Checksum sum(c.name, r.parameter_key);
    for (const auto& [k, v] : r.series) sum.series(k, v);
    sum.summary(r.summary);

    h5::AtomicFile out(path);
    const h5::File& f = out.file();
    write_identity(f, c, r);
    write_series(f, r);
    const h5::Group sm = f.create_group("summary");
    for (const auto& [k, v] : r.summary) sm.attr(k, v);
    write_snapshots(f, r);
    f.attr("checksum", sum.hex());
    f.attr("checksum_covers", kCovers);
    f.attr("checksum_attributes", attributes_checksum(f));
    f.attr("complete", 1LL);
    out.commit();
}

const char* state_name(State s) {
    switch (s) {
        case State::ok:
            return "ok";
        case State::missing:
            return "missing";
        case State::partial:
            return "partial";
        case State::incomplete:
            return "incomplete";
        case State::unreadable:
            return "unreadable";
        case State::old_format:
            return "old format";
        case State::wrong_case:
            return "wrong case";
        case State::corrupt:
            return "corrupt";
    }
    return "?";
}

std::string path_for(const std::string& dir, const std::string& case_name) {
    return (fs::path(dir) / (case_name + ".h5")).string();
}

bool set_aside(State state) {
    return state != State::ok && state != State::missing && state != State::partial;
}

std::vector<std::string> set_aside_files(const std::string& dir) {
    std::vector<std::string> out;
    for (const exp::Case& c : exp::all_cases()) {
        const std::string path = path_for(dir, c.name);
        const Opened o = open(path, c.name);
        if (set_aside(o.state)) out.push_back(path + ": " + state_name(o.state) + ": " + o.detail);
    }
    return out;
}

File::File(std::string path, const exp::Case& c, Result header, std::vector<std::string> names)
    : metrics::EvaluatingCase(header.summary),
      path_(std::move(path)),
      case_(c),
      header_(std::move(header)),
      names_(std::move(names)) {}

bool File::has_series(const std::string& name) const {
    return std::find(names_.begin(), names_.end(), name) != names_.end();
}

const std::vector<double>* File::series(const std::string& name) const {
    if (const auto it = loaded_.find(name); it != loaded_.end()) return &it->second;
    if (!has_series(name)) return nullptr;
    h5::quiet();
    const h5::File f = h5::File::open(path_);
    return &(loaded_[name] = f.open_group("timeseries").read(name));
}

double File::attr(const std::string& name) const {
    const auto it = header_.numbers.find(name);
    return it == header_.numbers.end() ? metrics::kNaN : it->second;
}

namespace {

// Root attributes into the header; the identity ones into their fields.
void read_root(const h5::File& f, Result& r) {
    for (const auto& a : f.attr_names()) {
        std::string text;
        double number = 0;
        bool is_number = true;
        try {
            number = f.attr_double(a);
        } catch (const std::exception&) {
            is_number = false;
            text = f.attr_string(a);
        }
        if (a == "case") r.case_name = text;
        if (a == "fidelity") r.fidelity = text;
        if (a == "fidelity_json") r.fidelity_json = text;
        if (a == "parameter_key") r.parameter_key = text;
        if (a == "choices") r.choices_json = text;
        if (kReserved.count(a)) continue;
        if (is_number)
            r.numbers[a] = number;
        else
            r.strings[a] = text;
    }
}

Opened refuse(State s, const std::string& detail) { return {s, detail, nullptr}; }

Opened open_checked(const std::string& path, const std::string& expected) {
    const h5::File f = h5::File::open(path);
    if (!f.has_attr("complete") || f.attr_double("complete") != 1)
        return refuse(State::incomplete, "root attribute complete != 1 (the run did not finish)");
    const double version = f.has_attr("format_version") ? f.attr_double("format_version") : 0;
    if (version != static_cast<double>(kFormatVersion))
        return refuse(State::old_format,
                      "results format " + std::to_string(static_cast<long long>(version)) +
                          ", this program reads " + std::to_string(kFormatVersion) +
                          ": re-run the case (bafflebench sweep redoes it)");
    Result r;
    read_root(f, r);
    if (r.case_name != expected)
        return refuse(State::wrong_case, "the file holds case '" + r.case_name + "', not '" +
                                             expected + "' (renamed or copied?): refused");
    const exp::Case* c = nullptr;
    try {
        c = &exp::find_case(r.case_name);
    } catch (const UserError&) {
        return refuse(State::wrong_case, "'" + r.case_name + "' is not a case of the catalog");
    }
    const h5::Group ts = f.open_group("timeseries");
    std::vector<std::string> names =
        split_lines(ts.has_attr("series") ? ts.attr_string("series") : "");
    std::sort(names.begin(), names.end());
    Checksum sum(r.case_name, r.parameter_key);
    for (const auto& n : names) sum.series(n, ts.read(n));
    const h5::Group sm = f.open_group("summary");
    for (const auto& a : sm.attr_names()) r.summary[a] = sm.attr_double(a);
    sum.summary(r.summary);
    const std::string stored = f.has_attr("checksum") ? f.attr_string("checksum") : "";
    if (stored != sum.hex())
        return refuse(State::corrupt,
                      "its data do not match its checksum (edited or damaged): re-run the case");
    if (f.has_attr("checksum_attributes") &&
        f.attr_string("checksum_attributes") != attributes_checksum(f))
        return refuse(State::corrupt,
                      "its attributes (fidelity, git_revision, ...) do not match their checksum "
                      "(edited or damaged): re-run the case");
    auto file = std::make_shared<const File>(path, *c, std::move(r), std::move(names));
    return {State::ok, "", std::move(file)};
}

}  // namespace

Opened open(const std::string& path, const std::string& expected_case) {
    const std::string expected =
        expected_case.empty() ? fs::path(path).stem().string() : expected_case;
    if (!fs::exists(path)) {
        if (fs::exists(path + ".part"))
            return refuse(State::partial, "only " + fs::path(path).filename().string() +
                                              ".part exists (run unfinished or killed)");
        return refuse(State::missing, "no results file");
    }
    h5::quiet();
    try {
        return open_checked(path, expected);
    } catch (const std::exception& e) {
        return refuse(State::unreadable, e.what());
    }
}

}  // namespace bb::results
