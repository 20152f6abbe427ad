#include "tradeoff.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <set>

#include "bb/engine/materials.hpp"
#include "flume.hpp"
#include "io/error.hpp"
#include "registry.hpp"
#include "results_file.hpp"

namespace bb::exp {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const std::set<std::string> kOverrideKeys = {
    "periods",         "young", "young_floor", "dt_over_rayleigh", "skin",
    "sample_interval", "seed",  "early_stop",  "choices"};

// A rung's scene choices as --choice items (choices.hpp): {"gate_speed": 1, "rolling": "none"}.
std::vector<std::string> choice_items(const json::Value& v) {
    std::vector<std::string> out;
    if (!v.is_object()) return out;
    for (const auto& [k, x] : v.object()) {
        char b[64];
        if (x.is_number()) std::snprintf(b, sizeof b, "%.10g", x.number());
        out.push_back(k + "=" + (x.is_number() ? std::string(b) : x.string("choice " + k)));
    }
    return out;
}

std::vector<std::string> strings(const json::Value& v, const std::string& what) {
    std::vector<std::string> out;
    for (const auto& s : v.array(what)) out.push_back(s.string(what));
    return out;
}

json::Value num_or_null(double v) { return std::isfinite(v) ? json::Value(v) : json::Value(); }

double num(const json::Value& v) { return v.is_number() ? v.number() : kNaN; }
}  // namespace

const Rung& Ladders::rung(const std::string& name) const {
    for (const auto& r : rungs)
        if (r.name == name) return r;
    std::string names;
    for (const auto& r : rungs) names += (names.empty() ? "" : ", ") + r.name;
    throw UserError("unknown rung '" + name + "' (rungs: " + names + ")");
}

Ladders parse_ladders(const json::Value& doc, const std::string& source) {
    Ladders L;
    for (const auto& v : doc.at("cases").array(source + ": cases")) {
        if (v.is_string()) {
            L.cases.push_back(v.string());
            continue;
        }
        const std::string name = v.at("name").string(source + ": case name");
        json::check_keys(v, {"name", "rungs", "max_time", "note"}, source + ": case " + name);
        L.cases.push_back(name);
        if (v.has("max_time")) {
            const json::Value& t = v.at("max_time");
            if (!t.is_number() || !(t.number() > 0))
                throw UserError(source + ": case " + name + ": max_time must be a positive number");
            L.case_max_time[name] = t.number();
        }
        if (v.has("rungs")) L.case_rungs[name] = strings(v.at("rungs"), source + ": " + name);
    }
    L.reference = strings(doc.at("reference"), source + ": reference");
    L.metrics = strings(doc.at("metrics"), source + ": metrics");
    for (const auto& m : L.metrics) {
        const metrics::Metric* def = metrics::find(m);
        if (!def)
            throw UserError(source + ": '" + m +
                            "' is not a metric of the registry (bafflebench metrics)");
    }
    const json::Value& h = doc.at("headline_metrics");
    if (h.is_array())
        L.headline[""] = strings(h, source + ": headline_metrics");
    else
        for (const auto& [variant, list] : h.object(source + ": headline_metrics"))
            L.headline[variant] = strings(list, source + ": headline_metrics." + variant);
    for (const auto& [variant, list] : L.headline)
        for (const auto& m : list)
            if (!std::count(L.metrics.begin(), L.metrics.end(), m))
                throw UserError(source + ": headline metric '" + m + "' is not in metrics");
    std::set<std::string> names;
    for (const auto& v : doc.at("rungs").array(source + ": rungs")) {
        Rung r;
        r.name = v.at("name").string("rung name");
        const std::string where = source + ": rung '" + r.name + "'";
        json::check_keys(v, {"name", "ladder", "label", "base", "profile", "overrides"}, where);
        if (!names.insert(r.name).second) throw UserError(where + " is defined twice");
        r.ladder = v.at("ladder").string(where + " ladder");
        r.label = v.get("label", r.name);
        r.base = v.get("base", std::string());
        r.profile = v.get("profile", std::string("paper"));
        r.overrides = v.has("overrides") ? v.at("overrides") : json::Value(json::Object{});
        for (const auto& [k, val] : r.overrides.object(where + " overrides")) {
            if (!kOverrideKeys.count(k))
                throw UserError(where + ": unknown override '" + k +
                                "' (known: periods, young, young_floor, dt_over_rayleigh, skin, "
                                "sample_interval, seed, early_stop, choices)");
            if (k == "choices") {
                if (!val.is_object())
                    throw UserError(where + ": override 'choices' must be an object");
                Choices::parse(choice_items(val));  // unknown names and bad values are errors
                continue;
            }
            if (k == "early_stop" ? !val.is_bool() : !(val.is_number() && val.number() > 0))
                throw UserError(where + ": override '" + k + "' must be " +
                                (k == "early_stop" ? "true or false" : "a positive number"));
        }
        load_fidelity(r.profile);  // throws for an unknown profile
        L.rungs.push_back(std::move(r));
    }
    for (const auto& r : L.rungs)
        if (!r.base.empty() && !names.count(r.base))
            throw UserError(source + ": rung '" + r.name + "' has unknown base '" + r.base + "'");
    for (const auto& n : L.reference)
        if (!names.count(n)) throw UserError(source + ": unknown reference rung '" + n + "'");
    for (const auto& c : L.cases) find_case(c);
    for (const auto& [c, list] : L.case_rungs)
        for (const auto& n : list)
            if (!names.count(n))
                throw UserError(source + ": case " + c + " lists unknown rung '" + n + "'");
    return L;
}

std::vector<const Rung*> Ladders::rungs_for(const std::string& case_name) const {
    std::vector<const Rung*> out;
    const auto it = case_rungs.find(case_name);
    for (const auto& r : rungs)
        if (it == case_rungs.end() || std::count(it->second.begin(), it->second.end(), r.name))
            out.push_back(&r);
    return out;
}

const std::vector<std::string>& Ladders::headline_for(const Case& c) const {
    const auto it = headline.find(c.variant);
    if (it != headline.end()) return it->second;
    const auto all = headline.find("");
    if (all != headline.end()) return all->second;
    throw UserError("the ladder file has no headline metrics for " + c.variant + " cases");
}

Ladders load_ladders() {
    const std::string path =
        (std::filesystem::path(experiments_dir()) / "tradeoff" / "ladders.json").string();
    return parse_ladders(json::parse_file(path), path);
}

RunOptions rung_options(const Rung& r, const Case& c, const std::string& out_root,
                        const std::string& cache_dir, int threads, double max_time) {
    RunOptions o;
    o.max_time = max_time;
    o.fidelity = r.profile;
    o.threads = threads;
    o.cache_dir = cache_dir;
    o.out_dir = (std::filesystem::path(out_root) / c.name / r.name).string();
    const json::Value& v = r.overrides;
    o.periods = static_cast<int>(v.get("periods", 0.0));
    o.young = v.get("young", 0.0);
    o.young_floor = v.get("young_floor", 0.0);
    o.skin = v.get("skin", 0.0);
    o.sample_interval = v.get("sample_interval", 0.0);
    o.seed = static_cast<int>(v.get("seed", 0.0));
    o.early_stop = v.get_bool("early_stop", true);
    if (v.has("choices")) o.choices = choice_items(v.at("choices"));
    const double ratio = v.get("dt_over_rayleigh", 0.0);
    if (ratio > 0) {
        const Fidelity f = fidelity_for(o);
        int mp, mf, mb;
        const engine::MaterialTable mt =
            table1_materials(f.young_factor(), f.young_floor, mp, mf, mb);
        o.dt = ratio * engine::rayleigh_time(0.5 * c.min_diameter(), mt.material(mp));
    }
    return o;
}

namespace {

// What one rung's result holds (or why there is none).
struct Got {
    std::string status = "not run";
    std::map<std::string, double> values;
    double wall = kNaN, psteps = kNaN;
    json::Object settings;
};

// The free twin's (or baffle twin's) run of rung `r`, for the rung's pair metrics (e.g.
// t_runup_start: the baffle run's R1 run-up against the free twin's depth); nothing when the twin
// has no current result of it.
results::Opened twin_run(const Ladders& L, const Rung& r, const Case& c,
                         const std::string& out_root, const std::string& cache_dir) {
    const Case& twin = find_case(c.twin());
    const RunOptions o = rung_options(r, twin, out_root, cache_dir, 1, L.max_time_for(twin.name));
    const std::string path = result_path(o.out_dir, twin.name);
    if (!result_is_current(path, twin, fidelity_for(o))) return {};
    return results::open(path, twin.name);
}

Got read_rung(const Ladders& L, const Rung& r, const Case& c, const std::string& out_root,
              const std::string& cache_dir) {
    Got g;
    const RunOptions o = rung_options(r, c, out_root, cache_dir, 1, L.max_time_for(c.name));
    const Fidelity f = fidelity_for(o);
    g.settings =
        json::Object{{"young_modulus", f.particle_young()},  {"max_time", f.max_time},
                     {"young_floor", f.young_floor},         {"dt", f.time_step()},
                     {"periods", f.periods_for(c)},          {"skin_diameters", f.skin_diameters},
                     {"sample_interval", f.sample_interval}, {"seed", f.seed},
                     {"early_stop", f.early_stop},           {"profile", r.profile}};
    const std::string path = result_path(o.out_dir, c.name);
    if (result_is_current(path, c, f)) {
        const results::Opened opened = results::open(path, c.name);
        const results::File& file = *opened.file;
        std::optional<results::Opened> twin;  // opened at the first pair metric
        const metrics::CaseLookup lookup =
            [&](const std::string& name) -> const metrics::CaseView* {
            if (name == c.name) return &file;
            return twin && twin->ok() && name == c.twin() ? twin->file.get() : nullptr;
        };
        for (const auto& m : L.metrics) {
            if (!metrics::get(m).pair()) {
                g.values[m] = file.metric(m);
                continue;
            }
            if (!twin) twin = twin_run(L, r, c, out_root, cache_dir);
            g.values[m] = metrics::value(m, c.name, lookup).value_or(kNaN);
        }
        const double pack = file.attr("packing_time");
        g.wall = file.attr("wall_time") - (std::isfinite(pack) ? pack : 0);
        g.psteps = file.attr("particle_steps");
        g.settings["dt_over_rayleigh"] = file.attr("dt_over_rayleigh");
        const auto& strings = file.header().strings;
        g.settings["end_reason"] =
            strings.count("end_reason") ? strings.at("end_reason") : std::string();
        g.settings["wall_time_includes_packing"] = !std::isfinite(pack);
        g.status = "done";
    } else if (RunLock::held_elsewhere(path)) {
        g.status = "running";
    } else if (std::filesystem::exists(path)) {
        g.status = "stale";
    } else if (const std::string log =
                   (std::filesystem::path(o.out_dir) / (c.name + ".log")).string();
               std::filesystem::exists(log)) {
        // The run's own words: a watchdog's message says why (e.g. energy growth at a dt
        // past the stability limit), which is the rung's result.
        g.status = "failed (see log)";
        std::ifstream in(log);
        for (std::string line; std::getline(in, line);)
            if (const auto k = line.find("error: "); k != std::string::npos)
                g.status = "failed: " + line.substr(k + 7);
    }
    return g;
}

double rel(double v, double r) {
    return std::isfinite(v) && std::isfinite(r) && r != 0 ? (v - r) / std::fabs(r) : kNaN;
}

// One rung of tradeoff.json: its settings, values and errors against the reference and base.
json::Object rung_json(const Rung& r, const Got& g, const Got* gr, const Got* gb,
                       const std::vector<std::string>& metrics,
                       const std::vector<std::string>& headline) {
    json::Object o{{"name", r.name},
                   {"ladder", r.ladder},
                   {"label", r.label},
                   {"base", r.base.empty() ? json::Value() : json::Value(r.base)},
                   {"status", g.status}};
    for (const auto& [k, v] : g.settings) o[k] = v;
    const bool done = g.status == "done";
    o["wall_time"] = done ? num_or_null(g.wall) : json::Value();
    o["particle_steps"] = done ? num_or_null(g.psteps) : json::Value();
    o["speedup"] = done && gr ? num_or_null(gr->wall / g.wall) : json::Value();
    json::Object values, err, eff;
    double max_err = -1;
    std::string max_metric;
    for (const auto& m : metrics) {
        const double v = done ? g.values.at(m) : kNaN;
        values[m] = num_or_null(v);
        const double e = gr && gr->status == "done" ? rel(v, gr->values.at(m)) : kNaN;
        err[m] = num_or_null(e);
        eff[m] = num_or_null(gb && gb->status == "done" ? rel(v, gb->values.at(m)) : kNaN);
        if (std::isfinite(e) && std::count(headline.begin(), headline.end(), m) &&
            std::fabs(e) > max_err) {
            max_err = std::fabs(e);
            max_metric = m;
        }
    }
    o["values"] = values;
    o["error_vs_reference"] = err;
    o["effect_vs_base"] = eff;
    o["max_abs_error"] = max_err >= 0 ? json::Value(max_err) : json::Value();
    o["max_abs_error_metric"] = max_err >= 0 ? json::Value(max_metric) : json::Value();
    return o;
}

std::string reference_note(const Ladders& L, const std::string& ref) {
    if (ref.empty()) return "no reference rung has a current result: errors cannot be computed";
    if (ref == L.reference.front())
        return "reference is rung '" + ref + "' (" + L.rung(ref).label + ")";
    std::string missing;
    for (const auto& n : L.reference) {
        if (n == ref) break;
        missing += (missing.empty() ? "'" : ", '") + n + "'";
    }
    return "reference is rung '" + ref + "' (" + L.rung(ref).label + "): " + missing + " ha" +
           (missing.find(',') == std::string::npos ? "s" : "ve") + " no current result";
}

}  // namespace

json::Value collect_tradeoff(const Ladders& L, const Case& c, const std::string& out_root,
                             const std::string& cache_dir) {
    std::map<std::string, Got> got;
    const std::vector<const Rung*> mine = L.rungs_for(c.name);
    const std::vector<std::string>& headline_metrics = L.headline_for(c);
    for (const Rung* r : mine) got[r->name] = read_rung(L, *r, c, out_root, cache_dir);
    std::string ref;
    for (const auto& n : L.reference)
        if (got[n].status == "done") {
            ref = n;
            break;
        }
    json::Array rungs;
    for (const Rung* r : mine) {
        const Got* gr = ref.empty() ? nullptr : &got[ref];
        const Got* gb = r->base.empty() ? nullptr : &got[r->base];
        rungs.push_back(rung_json(*r, got[r->name], gr, gb, L.metrics, headline_metrics));
    }
    json::Array metrics, headline;
    for (const auto& m : L.metrics) metrics.push_back(m);
    for (const auto& m : headline_metrics) headline.push_back(m);
    return json::Object{{"case", c.name},
                        {"generated", now_utc()},
                        {"revision", git_revision()},
                        {"machine", machine()},
                        {"reference", ref.empty() ? json::Value() : json::Value(ref)},
                        {"reference_note", reference_note(L, ref)},
                        {"metrics", metrics},
                        {"headline_metrics", headline},
                        {"rungs", rungs}};
}

std::vector<json::Value> committed_trade_studies() {
    std::error_code ec;
    const auto dir = std::filesystem::path(experiments_dir()) / "tradeoff";
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec))
        if (e.path().extension() == ".json" && e.path().filename() != "ladders.json")
            files.push_back(e.path());
    std::sort(files.begin(), files.end());
    std::vector<json::Value> out;
    for (const auto& path : files) {
        try {
            out.push_back(json::parse_file(path.string()));
        } catch (const UserError&) {
            // a broken trade file must not stop a run; the report flags it
        }
    }
    return out;
}

std::string profile_measurement(const Fidelity& f) {
    std::string out;
    for (const json::Value& t : committed_trade_studies()) {
        if (!t.has("rungs") || !t.at("reference").is_string()) continue;
        for (const auto& r : t.at("rungs").array()) {
            if (r.get("ladder", std::string()) != "profile" ||
                r.get("name", std::string()) != f.name || r.get("status", std::string()) != "done")
                continue;
            char b[256];
            std::snprintf(
                b, sizeof b, "%s%.0f%% max headline error (%s), %.1fx faster than %s, on %s",
                out.empty() ? "measured: " : "; ", 100 * num(r.at("max_abs_error")),
                r.get("max_abs_error_metric", std::string("?")).c_str(), num(r.at("speedup")),
                t.at("reference").string().c_str(), t.at("case").string().c_str());
            out += b;
        }
    }
    return out.empty() ? f.measured_error : out;
}

std::string tradeoff_table(const json::Value& t) {
    std::string out;
    char b[512];
    std::snprintf(b, sizeof b, "%s: %s\n", t.at("case").string().c_str(),
                  t.at("reference_note").string().c_str());
    out += b;
    const std::vector<std::pair<std::string, std::string>> cols = {
        {"F_R1_peak", "F_R1"},        {"F_R2_peak", "F_R2"},        {"runup_R1_max", "h_r1"},
        {"u_f_max", "u_f"},           {"h_f_max", "h_f"},           {"N_Fr", "N_Fr"},
        {"E_d_pp_final_frac", "Epp"}, {"E_d_pf_final_frac", "Epf"}, {"psi_e_own_m1", "Psi_e"},
        {"psi_m_own_m1", "Psi_m"}};
    std::snprintf(b, sizeof b, "%-12s %-11s %8s %7s %2s %8s %9s %7s", "rung", "ladder", "E (Pa)",
                  "dt/T_R", "W", "wall (s)", "p-steps", "speedup");
    out += b;
    for (const auto& [k, h] : cols) {
        std::snprintf(b, sizeof b, " %6s", h.c_str());
        out += b;
    }
    out += "   max|err| (headline)\n";
    for (const auto& r : t.at("rungs").array()) {
        const bool done = r.at("status").string() == "done";
        std::snprintf(b, sizeof b, "%-12s %-11s %8.2g %7s %2.0f ", r.at("name").string().c_str(),
                      r.at("ladder").string().c_str(), num(r.at("young_modulus")),
                      r.has("dt_over_rayleigh")
                          ? (std::to_string(num(r.at("dt_over_rayleigh"))).substr(0, 5)).c_str()
                          : "-",
                      num(r.at("periods")));
        out += b;
        if (!done) {
            out += "  " + r.at("status").string() + "\n";
            continue;
        }
        std::snprintf(b, sizeof b, "%8.0f %9.2e %7.2f", num(r.at("wall_time")),
                      num(r.at("particle_steps")), num(r.at("speedup")));
        out += b;
        for (const auto& [k, h] : cols) {
            const json::Value& ev = r.at("error_vs_reference");
            const double e = ev.has(k) ? num(ev.at(k)) : kNaN;
            if (std::isfinite(e))
                std::snprintf(b, sizeof b, " %+5.1f%%", 100 * e);
            else
                std::snprintf(b, sizeof b, " %6s", "-");
            out += b;
        }
        const double me = num(r.at("max_abs_error"));
        if (std::isfinite(me))
            std::snprintf(b, sizeof b, "   %.1f%% (%s)\n", 100 * me,
                          r.at("max_abs_error_metric").string().c_str());
        else
            std::snprintf(b, sizeof b, "   -\n");
        out += b;
    }
    return out;
}

}  // namespace bb::exp
