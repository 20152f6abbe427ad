#include "reference.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "bb/engine/physics_version.hpp"
#include "catalog.hpp"
#include "fidelity.hpp"
#include "hash.hpp"
#include "io/atomic_write.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "reference_tables.hpp"
#include "registry.hpp"
#include "results_file.hpp"
#include "run.hpp"
#include "scene.hpp"

namespace bb::exp {
namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    if (!in) throw UserError("cannot read '" + p.string() + "'");
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// Hash of every CSV of the published tables, tolerances and claims, by file name.
std::string tables_hash(const std::string& reference_dir) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(reference_dir))
        if (e.path().extension() == ".csv") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    Fnv64 h;
    for (const auto& f : files) {
        h.add(f.filename().string());
        h.add(slurp(f));
    }
    return h.hex();
}

// The parameter key of a result at `f`, without the case name it starts with.
std::string probes_key(const Fidelity& f) {
    const std::string k = parameter_key(all_cases().front(), f);
    const size_t sp = k.find(' ');
    return sp == std::string::npos ? k : k.substr(sp + 1);
}

// Each dependency of a reference with what its change means; the keys pending.json may declare.
const std::vector<std::pair<std::string, std::string>>& dependency_reasons() {
    static const std::vector<std::pair<std::string, std::string>> what = {
        {"probes_key", "the probes, the profile or a choice's default changed"},
        {"definitions", "a metric's definition (registry) changed"},
        {"tables", "a published table, a tolerance or a claim (reference_tables/) changed"},
        {"scene",
         "what builds the scene changed (scene version, flume constants, width scaling, "
         "baffle layout, materials: experiments/src/scene.cpp)"},
        {"profile", "the fidelity profile (experiments/fidelity.json) changed"},
        {"engine_physics",
         "the engine's physics version (contact law or integrator, "
         "bb/engine/physics_version.hpp) changed"},
    };
    return what;
}

std::string csv_field(const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

std::string num(double v, const char* f = "%.6g") {
    if (!std::isfinite(v)) return "";
    char b[64];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

void write_text(const fs::path& p, const std::string& text) {
    io::write_file_atomically(p.string(), text);
}

struct CasesTable {
    std::string csv;
    int current = 0, missing = 0;
    double wall = 0, particle_steps = 0;
    std::vector<std::string> revisions;
};

CasesTable cases_table(const ShipRequest& r, const Fidelity& f, const std::string& ref_dir) {
    const auto cols = metrics::compared(ref_dir);
    CasesTable t;
    std::string& csv = t.csv;
    csv =
        "case,state,fidelity,git_revision,wall_time_s,particle_steps,threads,periods,"
        "approach_particle_steps,simulated_time_s,end_reason";
    for (const auto* m : cols) csv += "," + m->name;
    csv += "\n";
    for (const Case& c : all_cases()) {
        const std::string path = results::path_for(r.results_dir, c.name);
        const results::Opened o = results::open(path, c.name);
        const bool current = o.ok() && result_is_current(path, c, f);
        csv += c.name + "," +
               (current  ? "current"
                : o.ok() ? "stale"
                         : results::state_name(o.state));
        if (!current) {
            ++t.missing;
            csv += std::string(9 + cols.size(), ',') + "\n";
            continue;
        }
        ++t.current;
        const auto& h = o.file->header();
        auto s = [&](const char* k) {
            const auto it = h.strings.find(k);
            return it == h.strings.end() ? std::string() : it->second;
        };
        const std::string rev = s("git_revision");
        if (std::find(t.revisions.begin(), t.revisions.end(), rev) == t.revisions.end())
            t.revisions.push_back(rev);
        t.wall += o.file->attr("wall_time");
        t.particle_steps += o.file->attr("particle_steps");
        std::vector<std::string> cells = {h.fidelity,
                                          csv_field(rev),
                                          num(o.file->attr("wall_time"), "%.1f"),
                                          num(o.file->attr("particle_steps"), "%.4g"),
                                          num(o.file->attr("threads"), "%.0f"),
                                          num(o.file->attr("periodic_width") / 0.1, "%.0f"),
                                          num(o.file->attr("approach_particle_steps"), "%.4g"),
                                          num(o.file->attr("simulated_time"), "%.4f"),
                                          csv_field(s("end_reason"))};
        for (const auto* m : cols) cells.push_back(num(o.file->metric(m->name)));
        for (const auto& x : cells) csv.append(",").append(x);
        csv += "\n";
    }
    return t;
}

}  // namespace

std::string portable_text(std::string text, const std::string& results_dir) {
    const auto replace_all = [&](const std::string& from, const std::string& to) {
        if (from.empty()) return;
        for (size_t at = text.find(from); at != std::string::npos;
             at = text.find(from, at + to.size()))
            text.replace(at, from.size(), to);
    };
    std::error_code ec;
    const std::string abs = fs::weakly_canonical(fs::absolute(results_dir), ec).string();
    for (const std::string& d : {results_dir, abs})
        if (!d.empty() && d[0] == '/') replace_all(d, "DIR_results");
    replace_all(std::string(BB_SOURCE_DIR) + "/", "");
    return text;
}

std::string profile_text(const Fidelity& f) {
    json::Value j = f.to_json();
    j.object_mut().erase("measured_error");
    return json::dump(j, -1);
}

json::Value reference_dependencies(const std::string& fidelity, const std::string& reference_dir) {
    return reference_dependencies(load_fidelity(fidelity), reference_dir);
}

json::Value reference_dependencies(const Fidelity& f, const std::string& reference_dir) {
    return json::Object{
        {"fidelity", f.name},
        {"probes_key", probes_key(f)},
        {"definitions", hash_hex(json::dump(metrics::registry_json(reference_dir), -1))},
        {"tables", tables_hash(reference_dir)},
        {"scene", hash_hex(json::dump(scene_parameters(f), -1))},
        {"profile", hash_hex(profile_text(f))},
        {"engine_physics", std::to_string(engine::kPhysicsVersion)},
    };
}

std::vector<std::string> reference_staleness(const std::string& dir,
                                             const std::string& reference_dir) {
    const fs::path stamp = fs::path(dir) / "stamp.json";
    if (!fs::exists(stamp)) return {"no " + stamp.string() + ": the reference was never made"};
    json::Value s;
    try {
        s = json::parse_file(stamp.string());
    } catch (const std::exception& e) {
        return {stamp.string() + " is unreadable: " + e.what()};
    }
    if (!s.has("depends_on") || !s.at("depends_on").has("fidelity"))
        return {stamp.string() + " has no depends_on.fidelity"};
    const json::Value& was = s.at("depends_on");
    const json::Value now = reference_dependencies(was.at("fidelity").string(), reference_dir);
    std::vector<std::string> out;
    for (const auto& [k, why] : dependency_reasons())
        if (!was.has(k) || !was.at(k).is_string() || was.at(k).string() != now.at(k).string())
            out.push_back(k + ": " + why);
    for (const char* file : {"report.md", "diff.json", "cases.csv"})
        if (!fs::exists(fs::path(dir) / file)) out.push_back(std::string("no ") + file);
    return out;
}

std::map<std::string, std::string> reference_pending(const std::string& dir) {
    const fs::path p = fs::path(dir) / "pending.json";
    std::map<std::string, std::string> out;
    if (!fs::exists(p)) return out;
    json::Value v;
    try {
        v = json::parse_file(p.string());
    } catch (const std::exception& e) {
        throw UserError(p.string() + " is unreadable: " + e.what());
    }
    if (!v.is_object() || !v.has("stale") || !v.at("stale").is_object())
        throw UserError(p.string() + " has no object \"stale\" (dependency -> why it changed)");
    std::string known;
    for (const auto& [k, why] : dependency_reasons()) known += (known.empty() ? "" : ", ") + k;
    for (const auto& [k, why] : v.at("stale").object()) {
        const auto& deps = dependency_reasons();
        const std::string& key = k;  // a structured binding is not captured by older clangs
        if (std::none_of(deps.begin(), deps.end(), [&](const auto& d) { return d.first == key; }))
            throw UserError(p.string() + ": \"" + k + "\" is not a dependency of a reference (" +
                            known + ")");
        if (!why.is_string() || why.string().empty())
            throw UserError(p.string() + ": \"" + k + "\" needs the reason it changed");
        out[k] = why.string();
    }
    return out;
}

std::vector<std::string> undeclared_staleness(const std::string& dir,
                                              const std::string& reference_dir) {
    const auto pending = reference_pending(dir);
    std::vector<std::string> out;
    std::map<std::string, bool> seen;
    for (const auto& line : reference_staleness(dir, reference_dir)) {
        const std::string key = line.substr(0, line.find(':'));
        if (pending.count(key)) {
            seen[key] = true;
            continue;
        }
        out.push_back(line);
    }
    for (const auto& [k, why] : pending)
        if (!seen.count(k))
            out.push_back("pending.json declares " + k +
                          " stale, but it is current: the rerun happened, delete pending.json");
    return out;
}

std::string ship_reference(const ShipRequest& r) {
    const std::string ref_dir = ref::reference_dir();
    const Fidelity f = load_fidelity(r.fidelity);
    const fs::path report_md = fs::path(r.report_dir) / "report.md";
    const fs::path diff = fs::path(r.report_dir) / "diff.json";
    const fs::path fit =
        r.fit_file.empty() ? fs::path(r.results_dir) / "fit.json" : fs::path(r.fit_file);
    for (const auto& p : {report_md, diff, fit})
        if (!fs::exists(p))
            throw UserError("'" + p.string() +
                            "' is missing: run `bafflebench fit` and `bafflebench report` on the "
                            "results first (make reference does)");
    // The report must be of these results: one made of another folder would not match cases.csv.
    const CasesTable t = cases_table(r, f, ref_dir);
    if (t.current == 0)
        throw UserError("no current result at fidelity '" + r.fidelity + "' in '" + r.results_dir +
                        "': nothing to ship");
    fs::create_directories(r.out_dir);
    const fs::path out(r.out_dir);
    // The pictures report.md links (plots/<id>.png): without them a repository page shows
    // broken images. Old ones go first, so that a picture the new report lacks is not kept.
    const fs::path plots_in = fs::path(r.report_dir) / "plots", plots_out = out / "plots";
    fs::remove_all(plots_out);
    if (fs::is_directory(plots_in))
        for (const auto& e : fs::directory_iterator(plots_in))
            if (e.path().extension() == ".png") {
                fs::create_directories(plots_out);
                io::write_file_atomically((plots_out / e.path().filename()).string(),
                                          slurp(e.path()), "a report picture");
            }
    const auto portable = [&](const std::string& text) {
        return portable_text(text, r.results_dir);
    };
    // The self-contained index.html (pictures embedded) too, while it is small enough to commit.
    constexpr std::uintmax_t kIndexLimit = 3u << 20;
    const fs::path index_in = fs::path(r.report_dir) / "index.html";
    fs::remove(out / "index.html");
    if (fs::exists(index_in) && fs::file_size(index_in) <= kIndexLimit)
        write_text(out / "index.html", portable(slurp(index_in)));
    // A new reference is the rerun a pending.json waited for.
    fs::remove(out / "pending.json");
    write_text(out / "report.md", portable(slurp(report_md)));
    write_text(out / "diff.json", portable(slurp(diff)));
    write_text(out / "fit.json", portable(slurp(fit)));
    write_text(out / "cases.csv", t.csv);
    json::Array revs;
    for (const auto& v : t.revisions) revs.push_back(v);
    const json::Value stamp = json::Object{
        {"_comment",
         "What this reference depends on. `ctest -R Reference` fails when any of depends_on "
         "differs from the code and tables of now; regenerate with `make reference`."},
        {"generated", now_utc()},
        {"revisions", revs},
        {"machine", machine()},
        {"cases_current", t.current},
        {"cases_missing", t.missing},
        {"wall_time_s", t.wall},
        {"particle_steps", t.particle_steps},
        {"depends_on", reference_dependencies(r.fidelity, ref_dir)},
    };
    write_text(out / "stamp.json", json::dump(stamp) + "\n");
    char line[256];
    std::snprintf(line, sizeof line,
                  "wrote %s: %d of %zu cases current at '%s', %.2f h of runs, %.3g particle-steps",
                  r.out_dir.c_str(), t.current, all_cases().size(), r.fidelity.c_str(),
                  t.wall / 3600, t.particle_steps);
    return line;
}

Bands realisation_bands(const std::string& tradeoff_dir) {
    std::map<std::string, std::map<std::string, std::vector<double>>> diffs;
    Bands out;
    std::vector<fs::path> files;
    if (fs::is_directory(tradeoff_dir))
        for (const auto& e : fs::directory_iterator(tradeoff_dir))
            if (e.path().extension() == ".json" && e.path().filename() != "ladders.json")
                files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& file : files) {
        const json::Value t = json::parse_file(file.string());
        if (!t.has("rungs")) continue;
        const std::string case_name = t.get("case", file.stem().string());
        const std::string variant = case_name.substr(case_name.rfind('-') + 1);
        for (const auto& rung : t.at("rungs").array()) {
            if (rung.get("ladder", "") != "realisation" || rung.get("status", "") != "done" ||
                !rung.has("effect_vs_base"))
                continue;
            const std::string who = case_name + " " + rung.get("name", "?");
            for (const auto& [m, v] : rung.at("effect_vs_base").object()) {
                if (!v.is_number() || !std::isfinite(v.number())) continue;
                diffs[variant][m].push_back(v.number());
                out[variant][m].rungs.push_back(who);
            }
        }
    }
    for (auto& [variant, by_metric] : out)
        for (auto& [m, b] : by_metric) {
            const auto& d = diffs[variant][m];
            double ss = 0;
            for (double x : d) ss += x * x;
            b.band = 2 * std::sqrt(ss / static_cast<double>(d.size()));
        }
    return out;
}

Comparison compare_with_reference(const CompareRequest& r) {
    const fs::path ref_out(r.reference_out);
    const fs::path stamp_path = ref_out / "stamp.json";
    const fs::path ref_csv = ref_out / "cases.csv";
    for (const auto& p : {stamp_path, ref_csv})
        if (!fs::exists(p))
            throw UserError("'" + p.string() + "' is missing: '" + r.reference_out +
                            "' is not a reference folder (bafflebench reference writes one)");
    const json::Value stamp = json::parse_file(stamp_path.string());
    const std::string fidelity = stamp.at("depends_on").at("fidelity").string("fidelity");
    if (!fs::is_directory(r.results_dir))
        throw UserError("no results folder '" + r.results_dir + "'");

    Fidelity f = load_fidelity(fidelity);
    if (r.seed > 0) f.seed = r.seed;
    ShipRequest ship;
    ship.results_dir = r.results_dir;
    const CasesTable mine_t = cases_table(ship, f, ref::reference_dir());
    const csv::Table ref = csv::read_file(ref_csv.string());
    const csv::Table mine = csv::parse(mine_t.csv, r.results_dir + " (its cases table)");

    const std::string tdir = r.tradeoff_dir.empty()
                                 ? (fs::path(experiments_dir()) / "tradeoff").string()
                                 : r.tradeoff_dir;
    const auto bands = realisation_bands(tdir);
    static const std::map<std::string, MetricBand> none;
    auto bands_of = [&](const std::string& case_name) -> const std::map<std::string, MetricBand>& {
        const auto v = bands.find(case_name.substr(case_name.rfind('-') + 1));
        return v == bands.end() ? none : v->second;
    };

    std::map<std::string, size_t> mine_row;
    for (size_t i = 0; i < mine.size(); ++i) mine_row[mine.field(i, "case")] = i;
    // The metric columns: those after end_reason that both tables have.
    std::vector<std::string> cols;
    bool after = false;
    for (const auto& h : ref.header) {
        if (after && mine.has_column(h)) cols.push_back(h);
        if (h == "end_reason") after = true;
    }

    Comparison c;
    std::string per_case, outside_lines;
    char b[512];
    json::Array records;
    // One metric's verdict; the values as the tables hold them (an empty cell: NaN, written null).
    auto record = [&](const std::string& name, const std::string& m, size_t i, size_t j, double d,
                      double band, const char* verdict) {
        records.push_back(json::Object{{"case", name},
                                       {"metric", m},
                                       {"reference", ref.number_or(i, m, kNaN)},
                                       {"ours", mine.number_or(j, m, kNaN)},
                                       {"difference", d},
                                       {"band", band},
                                       {"verdict", verdict}});
    };
    for (size_t i = 0; i < ref.size(); ++i) {
        if (ref.field(i, "state") != "current") continue;
        const std::string name = ref.field(i, "case");
        const auto it = mine_row.find(name);
        if (it == mine_row.end() || mine.field(it->second, "state") != "current") {
            ++c.cases_missing;
            const std::string path = results::path_for(r.results_dir, name);
            const results::Opened o = results::open(path, name);
            if (results::set_aside(o.state))
                c.set_aside.push_back(path + ": " + results::state_name(o.state) + ": " + o.detail);
            continue;
        }
        ++c.cases;
        const size_t j = it->second;
        const auto& vb = bands_of(name);
        int same = 0, within = 0, outside = 0, nj = 0;
        double worst = -1;
        std::string worst_m;
        for (const auto& m : cols) {
            const std::string& a_s = ref.field(i, m);
            const std::string& b_s = mine.field(j, m);
            if (a_s.empty() && b_s.empty()) continue;
            if (a_s == b_s) {
                ++same;
                record(name, m, i, j, 0.0, kNaN, "same");
                continue;
            }
            const auto band = vb.find(m);
            const double bw = band == vb.end() ? kNaN : band->second.band;
            if (a_s.empty() || b_s.empty() || band == vb.end()) {
                ++nj;
                record(name, m, i, j, kNaN, bw, "not judged");
                continue;
            }
            const double a = ref.number(i, m), v = mine.number(j, m);
            if (a == 0) {
                ++nj;
                record(name, m, i, j, kNaN, bw, "not judged");
                continue;
            }
            const double d = (v - a) / std::fabs(a);
            if (std::fabs(d) > worst) {
                worst = std::fabs(d);
                worst_m = m;
            }
            const bool in = std::fabs(d) <= band->second.band;
            record(name, m, i, j, d, bw, in ? "within" : "outside");
            if (in) {
                ++within;
            } else {
                ++outside;
                std::snprintf(b, sizeof b,
                              "  %-24s %-24s %12.6g -> %-12.6g %+7.1f %% (band %.1f %%)\n",
                              name.c_str(), m.c_str(), a, v, 100 * d, 100 * band->second.band);
                outside_lines += b;
            }
        }
        c.same += same;
        c.within += within;
        c.outside += outside;
        c.not_judged += nj;
        std::snprintf(b, sizeof b, "  %-24s %3d same, %3d within, %3d outside, %3d not judged",
                      name.c_str(), same, within, outside, nj);
        per_case += b;
        if (worst >= 0) {
            std::snprintf(b, sizeof b, "; largest difference %s %.1f %%", worst_m.c_str(),
                          100 * worst);
            per_case += b;
        }
        per_case += "\n";
    }

    c.json = json::Object{
        {"results", r.results_dir},
        {"reference", r.reference_out},
        {"fidelity", fidelity},
        {"seed", r.seed},
        {"counts", json::Object{{"cases", c.cases},
                                {"cases_missing", c.cases_missing},
                                {"same", c.same},
                                {"within", c.within},
                                {"outside", c.outside},
                                {"not_judged", c.not_judged}}},
        {"metrics", records},
    };
    std::string& t = c.text;
    t = "results '" + r.results_dir + "'" +
        (r.seed > 0 ? " (packing seed " + std::to_string(r.seed) + ")" : std::string()) +
        " against the reference '" + r.reference_out + "' (" + fidelity + "):\n";
    // A reference whose rerun is pending was made by another engine or other definitions: its
    // numbers are another realisation, to be met within the noise, not the same numbers.
    if (const auto pending = reference_pending(r.reference_out); !pending.empty()) {
        t += "  NOTE: this reference is stale until its pending rerun (pending.json):";
        for (const auto& [k, why] : pending) t += " " + k + ";";
        t += " expect \"within\", not \"the same number\"; the judge of a changed engine is "
             "`bafflebench noise --equivalence reference=" +
             (fs::path(r.reference_out) / "cases.csv").string() + " new=" + r.results_dir + "`\n";
    }
    std::snprintf(b, sizeof b,
                  "  %d case(s) compared; %d of the reference's cases have no current result "
                  "there\n",
                  c.cases, c.cases_missing);
    t += b;
    for (const auto& s : c.set_aside) t += "  set aside " + s + "\n";
    std::snprintf(b, sizeof b,
                  "  metrics: %d the same number, %d within the realisation band, %d outside, %d "
                  "not judged (no band measured for the metric, or a zero reference)\n",
                  c.same, c.within, c.outside, c.not_judged);
    t += b;
    // The committed folder as the source tree names it (no machine's path in a printed report).
    const std::string src = std::string(BB_SOURCE_DIR) + "/";
    const std::string shown = tdir.rfind(src, 0) == 0 ? tdir.substr(src.size()) : tdir;
    t += "  band: twice the RMS relative seed-to-seed difference of the committed trade study's "
         "realisation rungs (" +
         shown + ")";
    if (bands.empty()) {
        t += ": none found, nothing can be judged";
    } else {
        std::vector<std::string> from;
        for (const auto& [variant, by_metric] : bands)
            for (const auto& [m, band] : by_metric)
                for (const auto& w : band.rungs)
                    if (std::find(from.begin(), from.end(), w) == from.end()) from.push_back(w);
        t += ": ";
        for (size_t k = 0; k < from.size(); ++k) t += (k ? ", " : "") + from[k];
    }
    t += "\n";
    if (c.cases == 0) {
        t += "  nothing to compare: no case is current in both (another fidelity? another seed: "
             "--seed)\n";
        return c;
    }
    t += "per case:\n" + per_case;
    if (!outside_lines.empty()) t += "outside the band:\n" + outside_lines;
    return c;
}

}  // namespace bb::exp
