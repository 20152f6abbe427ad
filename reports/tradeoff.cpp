// The trade study in the report: reading the per-case files, the Pareto front, the header text of
// a fidelity profile, and the diff.json / plot_data.json entries. Layout of the files:
// `bafflebench tradeoff` (experiments/src/tradeoff.cpp); the report only reads them.
#include "tradeoff.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "catalog.hpp"
#include "io/error.hpp"
#include "noise.hpp"
#include "report.hpp"

#ifndef BB_SOURCE_DIR
#define BB_SOURCE_DIR "."
#endif

namespace bb::report {

namespace fs = std::filesystem;

namespace {

std::optional<double> opt_num(const json::Value& o, const std::string& key) {
    if (!o.has(key)) return std::nullopt;
    const json::Value& v = o.at(key);
    if (!v.is_number() || !std::isfinite(v.number())) return std::nullopt;
    return v.number();
}

std::string opt_str(const json::Value& o, const std::string& key) {
    if (!o.has(key) || !o.at(key).is_string()) return "";
    return o.at(key).string();
}

std::map<std::string, double> num_map(const json::Value& o, const std::string& key) {
    std::map<std::string, double> out;
    if (!o.has(key) || !o.at(key).is_object()) return out;
    for (const auto& [k, v] : o.at(key).object())
        if (v.is_number() && std::isfinite(v.number())) out[k] = v.number();
    return out;
}

std::vector<std::string> str_list(const json::Value& o, const std::string& key) {
    std::vector<std::string> out;
    if (!o.has(key)) return out;
    for (const auto& v : o.at(key).array(key)) out.push_back(v.string(key));
    return out;
}

json::Value opt_json(std::optional<double> v) {
    if (!v || !std::isfinite(*v)) return nullptr;
    return *v;
}

std::string fmt(const char* f, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

}  // namespace

// ---- reading -----------------------------------------------------------------------------------

const TradeRung* TradeStudy::rung(const std::string& name) const {
    for (const auto& r : rungs)
        if (r.name == name) return &r;
    return nullptr;
}

namespace {
// The headline metric of largest |error|, with that |error|.
std::optional<std::pair<std::string, double>> worst_headline(const TradeStudy& s,
                                                             const TradeRung& r) {
    std::optional<std::pair<std::string, double>> worst;
    for (const auto& m : s.headline_metrics) {
        auto it = r.error_vs_reference.find(m);
        if (it == r.error_vs_reference.end()) continue;
        if (!worst || std::fabs(it->second) > worst->second) worst = {{m, std::fabs(it->second)}};
    }
    return worst;
}
}  // namespace

std::optional<double> TradeStudy::max_error(const TradeRung& r) const {
    if (!r.done()) return std::nullopt;
    if (r.max_abs_error) return r.max_abs_error;
    if (auto w = worst_headline(*this, r)) return w->second;
    if (is_reference(r)) return 0.0;  // its error against itself
    return std::nullopt;
}

std::string TradeStudy::max_error_metric(const TradeRung& r) const {
    const auto e = max_error(r);
    if (!e || *e == 0) return "";  // no worst metric where nothing differs (the reference)
    if (!r.max_abs_error_metric.empty()) return r.max_abs_error_metric;
    if (auto w = worst_headline(*this, r)) return w->first;
    return "";
}

TradeStudy read_tradeoff(const std::string& path, const std::string& source) {
    try {
        const json::Value v = json::parse_file(path);
        TradeStudy s;
        s.path = path;
        s.source = source;
        s.case_name = opt_str(v, "case");
        if (s.case_name.empty()) {
            // results/tradeoff/<case>/tradeoff.json or experiments/tradeoff/<case>.json
            const fs::path p(path);
            s.case_name = p.filename() == "tradeoff.json" ? p.parent_path().filename().string()
                                                          : p.stem().string();
        }
        s.generated = opt_str(v, "generated");
        s.revision = opt_str(v, "revision");
        s.machine = opt_str(v, "machine");
        s.reference = opt_str(v, "reference");
        s.reference_note = opt_str(v, "reference_note");
        s.metrics = str_list(v, "metrics");
        s.headline_metrics = str_list(v, "headline_metrics");
        for (const auto& rv : v.at("rungs").array("rungs")) {
            TradeRung r;
            r.name = rv.at("name").string("rungs[].name");
            r.ladder = opt_str(rv, "ladder");
            r.label = opt_str(rv, "label");
            r.base = opt_str(rv, "base");
            r.status = opt_str(rv, "status");
            if (r.status.empty()) r.status = "not run";
            r.young_modulus = opt_num(rv, "young_modulus");
            r.dt = opt_num(rv, "dt");
            r.dt_over_rayleigh = opt_num(rv, "dt_over_rayleigh");
            r.periods = opt_num(rv, "periods");
            r.skin_diameters = opt_num(rv, "skin_diameters");
            r.sample_interval = opt_num(rv, "sample_interval");
            r.seed = opt_num(rv, "seed");
            r.max_time = opt_num(rv, "max_time");
            r.wall_time = opt_num(rv, "wall_time");
            r.particle_steps = opt_num(rv, "particle_steps");
            r.speedup = opt_num(rv, "speedup");
            r.max_abs_error = opt_num(rv, "max_abs_error");
            r.max_abs_error_metric = opt_str(rv, "max_abs_error_metric");
            r.wall_includes_packing = rv.has("wall_time_includes_packing") &&
                                      rv.at("wall_time_includes_packing").is_bool() &&
                                      rv.at("wall_time_includes_packing").boolean();
            r.values = num_map(rv, "values");
            r.error_vs_reference = num_map(rv, "error_vs_reference");
            r.effect_vs_base = num_map(rv, "effect_vs_base");
            s.rungs.push_back(std::move(r));
        }
        // A file listing no metrics still shows the errors it has.
        if (s.metrics.empty()) {
            for (const auto& r : s.rungs)
                for (const auto& [m, e] : r.error_vs_reference)
                    if (std::find(s.metrics.begin(), s.metrics.end(), m) == s.metrics.end())
                        s.metrics.push_back(m);
        }
        if (s.headline_metrics.empty()) s.headline_metrics = s.metrics;
        return s;
    } catch (const UserError& e) {
        throw UserError(path + ": " + e.what());
    }
}

int TradeSet::from_results() const {
    return int(std::count_if(studies.begin(), studies.end(),
                             [](const TradeStudy& s) { return s.source == "results"; }));
}

int TradeSet::from_committed() const { return int(studies.size()) - from_results(); }

std::string TradeSet::source_text() const {
    const int r = from_results(), c = from_committed();
    if (r == 0 && c == 0) return "No trade-study file found.";
    const std::string rs = "this run's results (" + results_dir + "/<case>/tradeoff.json)";
    const std::string cs = "the committed copies (" + committed_dir + "/<case>.json)";
    if (c == 0) return "Source: " + rs + ", " + std::to_string(r) + " case(s).";
    if (r == 0)
        return "Source: " + cs + ", " + std::to_string(c) + " case(s); " + results_dir +
               " holds none.";
    return "Sources: " + rs + " for " + std::to_string(r) + " case(s), " + cs + " for " +
           std::to_string(c) + " case(s) the results lack.";
}

std::string default_committed_tradeoff_dir() {
    return (fs::path(BB_SOURCE_DIR) / "experiments" / "tradeoff").string();
}

TradeSet find_tradeoffs(const std::string& results_dir, const std::string& committed_dir) {
    TradeSet set;
    set.results_dir = (fs::path(results_dir) / "tradeoff").string();
    set.committed_dir = committed_dir.empty() ? default_committed_tradeoff_dir() : committed_dir;
    std::map<std::string, TradeStudy> by_case;
    auto scan = [&](const std::vector<fs::path>& files, const std::string& source) {
        for (const auto& p : files) {
            try {
                TradeStudy s = read_tradeoff(p.string(), source);
                if (!by_case.count(s.case_name)) by_case.emplace(s.case_name, std::move(s));
            } catch (const std::exception& e) {
                set.problems.push_back(std::string(e.what()) + " (" + source + " copy ignored)");
            }
        }
    };
    std::error_code ec;
    std::vector<fs::path> found;
    if (fs::is_directory(set.results_dir, ec))
        for (const auto& e : fs::directory_iterator(set.results_dir, ec))
            if (e.is_directory() && parse_case(e.path().filename().string()) &&
                fs::is_regular_file(e.path() / "tradeoff.json"))
                found.push_back(e.path() / "tradeoff.json");
    std::sort(found.begin(), found.end());
    scan(found, "results");
    found.clear();
    if (fs::is_directory(set.committed_dir, ec))
        for (const auto& e : fs::directory_iterator(set.committed_dir, ec))
            // <case>.json only: the folder also holds the ladder definitions (ladders.json).
            if (e.is_regular_file() && e.path().extension() == ".json" &&
                parse_case(e.path().stem().string()))
                found.push_back(e.path());
    std::sort(found.begin(), found.end());
    scan(found, "committed");
    for (auto& [c, s] : by_case) set.studies.push_back(std::move(s));
    return set;
}

// ---- the front -------------------------------------------------------------------------------

std::vector<std::string> pareto_front(const TradeStudy& study) {
    struct Point {
        std::string name;
        double wall, error;
    };
    std::vector<Point> pts;
    for (const auto& r : study.rungs) {
        if (!r.done() || r.ladder == "realisation" || !r.wall_time) continue;
        if (auto e = study.max_error(r)) pts.push_back({r.name, *r.wall_time, *e});
    }
    std::vector<Point> front;
    for (const auto& a : pts) {
        bool dominated = false;
        for (const auto& b : pts)
            if (b.wall <= a.wall && b.error <= a.error && (b.wall < a.wall || b.error < a.error))
                dominated = true;
        if (!dominated) front.push_back(a);
    }
    std::stable_sort(front.begin(), front.end(), [](const Point& x, const Point& y) {
        return x.wall < y.wall || (x.wall == y.wall && x.error < y.error);
    });
    std::vector<std::string> names;
    for (const auto& p : front) names.push_back(p.name);
    return names;
}

std::optional<double> realisation_scatter(const TradeStudy& study) {
    // Another seed of its base's settings: what differs from the base is the realisation alone,
    // so the scatter is the largest headline |effect_vs_base|, not the error against the reference
    // (which holds the settings' own error too).
    std::optional<double> s;
    for (const auto& r : study.rungs)
        if (r.ladder == "realisation" && r.done())
            for (const auto& m : study.headline_metrics)
                if (auto it = r.effect_vs_base.find(m); it != r.effect_vs_base.end())
                    s = std::max(s.value_or(0.0), std::fabs(it->second));
    return s;
}

std::optional<WallSpread> same_work_wall_spread(const TradeStudy& study) {
    std::optional<WallSpread> out;
    const auto timed = [](const TradeRung& r) {
        return r.done() && r.wall_time && *r.wall_time > 0 && r.particle_steps &&
               *r.particle_steps > 0 && !r.wall_includes_packing;
    };
    for (const auto& a : study.rungs)
        for (const auto& b : study.rungs) {
            if (!timed(a) || !timed(b) || *a.particle_steps != *b.particle_steps ||
                a.skin_diameters != b.skin_diameters || *a.wall_time <= *b.wall_time)
                continue;
            const double ratio = *a.wall_time / *b.wall_time;
            if (!out || ratio > out->ratio)
                out = WallSpread{ratio, a.name, b.name, *a.wall_time, *b.wall_time};
        }
    return out;
}

// ---- numbers as text ---------------------------------------------------------------------------

std::string percent(std::optional<double> fraction, bool sign) {
    if (!fraction || !std::isfinite(*fraction)) return "—";
    const double p = 100.0 * *fraction;
    if (p == 0.0) return "0 %";
    const double a = std::fabs(p);
    const char* f = a >= 100    ? (sign ? "%+.0f" : "%.0f")
                    : a >= 1    ? (sign ? "%+.1f" : "%.1f")
                    : a >= 0.01 ? (sign ? "%+.2f" : "%.2f")
                                : (sign ? "%+.1g" : "%.1g");
    return fmt(f, sign ? p : a) + " %";
}

std::string times(std::optional<double> factor) {
    if (!factor || !std::isfinite(*factor)) return "—";
    const double f = *factor;
    return fmt(f >= 10 ? "%.0f" : f >= 1 ? "%.1f" : "%.2f", f) + "×";
}

std::optional<double> two_sigma_d(const TradeSet& set, const std::string& case_name,
                                  const std::string& metric) {
    if (!set.noise) return std::nullopt;
    const auto dash = case_name.rfind('-');
    if (dash == std::string::npos) return std::nullopt;
    const noise::MetricNoise* mn = set.noise->find(case_name.substr(dash + 1), metric);
    if (!mn) return std::nullopt;
    const exp::Case& c = exp::find_case(case_name);
    return 2 * std::sqrt(2.0) * mn->sigma_for(c.mean_diameter(), c.slope_deg);
}

std::string profile_measurement(const std::string& profile, const TradeSet& set) {
    std::vector<std::string> measured, pending;
    for (const auto& s : set.studies) {
        const TradeRung* r = s.rung(profile);
        if (!r || !r->is_profile()) continue;
        const auto e = s.max_error(*r);
        if (!r->done() || !e) {
            pending.push_back(r->status + " on " + s.case_name);
            continue;
        }
        std::string t = "max headline error " + percent(e, false);
        const std::string m = s.max_error_metric(*r);
        const auto two = m.empty() ? std::nullopt : two_sigma_d(set, s.case_name, m);
        const auto signed_e = r->error_vs_reference.find(m);
        if (two && signed_e != r->error_vs_reference.end()) {
            // "F_R2_peak +11.8 ± 19.0 %": one run against one, 2σ_d from the noise model.
            const bool seen = std::fabs(signed_e->second) > *two;
            t = "max headline error " + m + " " + percent(signed_e->second) + " ± " +
                percent(two, false) + " (2σ of one run against one; " +
                (seen ? "beyond" : "within") + " the noise)";
        } else if (!m.empty()) {
            t += " (" + m + ")";
        }
        std::optional<double> sp = r->speedup;
        if (!sp) {
            const TradeRung* ref = s.rung(s.reference);
            if (ref && ref->wall_time && r->wall_time && *r->wall_time > 0)
                sp = *ref->wall_time / *r->wall_time;
        }
        if (!sp)
            t += ", speed-up not measured";
        else if (*sp >= 1)
            t += ", " + times(sp) + " faster than the reference";
        else
            t += ", " + times(1.0 / *sp) + " slower than the reference";
        measured.push_back(t + ", measured on " + s.case_name);
    }
    std::string out;
    for (const auto& m : measured) out += (out.empty() ? "" : "; ") + m;
    if (!out.empty()) return out;
    out = "not yet measured";
    if (!pending.empty()) {
        std::string p;
        for (const auto& x : pending) p += (p.empty() ? "" : ", ") + x;
        out += " (its trade-study rung: " + p + ")";
    }
    return out;
}

// ---- JSON entries ------------------------------------------------------------------------------

json::Value tradeoff_json(const TradeSet& set) {
    json::Object cases;
    for (const auto& s : set.studies) {
        json::Array rungs;
        for (const auto& r : s.rungs) {
            json::Object errors;
            for (const auto& [m, e] : r.error_vs_reference) errors[m] = e;
            rungs.push_back(json::Object{
                {"name", r.name},
                {"ladder", r.ladder},
                {"label", r.label},
                {"base", r.base.empty() ? json::Value(nullptr) : json::Value(r.base)},
                {"status", r.status},
                {"settings", json::Object{{"young_modulus", opt_json(r.young_modulus)},
                                          {"dt", opt_json(r.dt)},
                                          {"dt_over_rayleigh", opt_json(r.dt_over_rayleigh)},
                                          {"periods", opt_json(r.periods)},
                                          {"skin_diameters", opt_json(r.skin_diameters)},
                                          {"sample_interval", opt_json(r.sample_interval)},
                                          {"seed", opt_json(r.seed)},
                                          {"max_time", opt_json(r.max_time)}}},
                {"wall_time", opt_json(r.wall_time)},
                {"particle_steps", opt_json(r.particle_steps)},
                {"speedup", opt_json(r.speedup)},
                {"max_abs_error", opt_json(s.max_error(r))},
                {"max_abs_error_metric", s.max_error_metric(r)},
                {"error_vs_reference", errors}});
        }
        json::Array front, headline;
        for (const auto& n : pareto_front(s)) front.push_back(n);
        for (const auto& m : s.headline_metrics) headline.push_back(m);
        cases[s.case_name] = json::Object{{"reference", s.reference},
                                          {"reference_note", s.reference_note},
                                          {"source", s.source},
                                          {"file", s.path},
                                          {"revision", s.revision},
                                          {"generated", s.generated},
                                          {"headline_metrics", headline},
                                          {"pareto_front", front},
                                          {"rungs", rungs}};
    }
    json::Array problems;
    for (const auto& p : set.problems) problems.push_back(p);
    const std::string source = set.studies.empty()         ? "none"
                               : set.from_committed() == 0 ? "results"
                               : set.from_results() == 0   ? "committed"
                                                           : "results+committed";
    return json::Object{{"source", source},
                        {"results_dir", set.results_dir},
                        {"committed_dir", set.committed_dir},
                        {"problems", problems},
                        {"cases", cases}};
}

json::Value tradeoff_plot_data(const TradeSet& set) {
    json::Array out;
    for (const auto& s : set.studies) {
        const auto front = pareto_front(s);
        json::Array rungs, fr;
        for (const auto& n : front) fr.push_back(n);
        for (const auto& r : s.rungs) {
            const auto e = s.max_error(r);
            if (!r.done() || !e || !r.wall_time || *r.wall_time <= 0) continue;
            rungs.push_back(json::Object{
                {"name", r.name},
                {"ladder", r.ladder},
                {"label", r.label},
                {"profile", r.is_profile()},
                {"reference", s.is_reference(r)},
                {"wall_time", *r.wall_time},
                {"max_error_pct", 100.0 * *e},
                {"on_front", std::find(front.begin(), front.end(), r.name) != front.end()}});
        }
        const auto scatter = realisation_scatter(s);
        const auto spread = same_work_wall_spread(s);
        out.push_back(json::Object{
            {"case", s.case_name},
            {"reference", s.reference},
            {"front", fr},
            {"scatter_pct", scatter ? json::Value(100.0 * *scatter) : json::Value(nullptr)},
            {"same_work_wall_ratio", spread ? json::Value(spread->ratio) : json::Value(nullptr)},
            {"rungs", rungs}});
    }
    return out;
}

}  // namespace bb::report
