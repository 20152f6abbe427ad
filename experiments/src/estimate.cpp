#include "estimate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "flume.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/json.hpp"
#include "paper.hpp"
#include "plan.hpp"
#include "results_file.hpp"
#include "tradeoff.hpp"
#include "validate.hpp"

namespace bb::exp {

namespace fs = std::filesystem;

namespace {
std::string fmt_g(double v) { return fmt::format("{:.3g}", v); }

double median(std::vector<double> v) {
    if (v.empty()) return std::nan("");
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

bool close_to(double a, double b) {
    return std::fabs(a - b) <= 1e-6 * std::max(std::fabs(a), std::fabs(b));
}

double number_or(const json::Value& o, const char* key, double fallback) {
    return o.has(key) && o.at(key).is_number() ? o.at(key).number() : fallback;
}

// The results files of a folder: one Run each, with what its root attributes recorded.
void read_results(const std::string& dir, std::vector<Measurements::Run>& out) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return;
    for (const auto& c : all_cases()) {
        const fs::path p = fs::path(dir) / (c.name + ".h5");
        if (!fs::exists(p, ec)) continue;
        const results::Opened opened = results::open(p.string(), c.name);
        if (!opened.ok()) continue;  // unfinished, of another format or another case
        const results::File& f = *opened.file;
        Measurements::Run r;
        r.case_name = c.name;
        r.variant = c.variant;
        r.from_results = true;
        r.source = p.string();
        r.profile = f.header().fidelity;
        r.particle_steps = f.attr("particle_steps");
        // T is the whole run's, the shared approach included, so it does not depend on sharing.
        const double approach = f.attr("approach_particle_steps");
        if (std::isfinite(approach)) {
            r.particle_steps += approach;
            r.approach_time = f.attr("approach_time");
        }
        r.dt = f.attr("dt");
        r.particles = f.attr("particles_initial");
        r.rate = f.attr("particle_steps_per_s");
        r.threads = f.attr("threads");
        if (!(r.threads > 0)) r.threads = available_cores();  // 0 was "all cores"
        r.young = f.attr("young_modulus");
        r.periods = static_cast<int>(std::lround(f.attr("periodic_width") / 0.1));
        out.push_back(r);
    }
}

// The done rungs of the committed trade study (run at the trade study's default of one thread
// per rung).
void read_trade_study(std::vector<Measurements::Run>& out) {
    for (const json::Value& t : committed_trade_studies()) {
        if (!t.has("rungs") || !t.has("case") || !t.at("case").is_string()) continue;
        const std::string case_name = t.at("case").string();
        const Case* c = nullptr;
        for (const auto& k : all_cases())
            if (k.name == case_name) c = &k;
        if (!c) continue;
        for (const auto& r : t.at("rungs").array()) {
            const double ps = number_or(r, "particle_steps", 0),
                         wall = number_or(r, "wall_time", 0);
            if (r.get("status", std::string()) != "done" || !(ps > 0) || !(wall > 0)) continue;
            Measurements::Run m;
            m.case_name = case_name;
            m.variant = c->variant;
            const std::string name = r.get("name", std::string());
            m.profile = r.get("ladder", std::string()) == "profile" ? name : "";
            m.source = "trade study rung '" + name + "' of " + case_name;
            m.particle_steps = ps;
            m.rate = ps / wall;
            m.dt = number_or(r, "dt", 0);
            m.young = number_or(r, "young_modulus", 0);
            m.skin = number_or(r, "skin_diameters", 0);
            m.periods = static_cast<int>(number_or(r, "periods", 0));
            Fidelity f = load_fidelity(r.get("profile", std::string("paper")));
            if (m.periods >= 1 && m.periods <= 3) {
                f.periods = m.periods;
                f.periods_forced = true;
            }
            m.particles = static_cast<double>(particle_count(*c, f));
            out.push_back(m);
        }
    }
}

// "mono-d7-a45-baffle" -> "mono-d7": the size distribution, which sets the rate per
// particle-step through the particle count and the contact count per particle.
std::string size_group(const std::string& case_name) {
    const size_t a = case_name.rfind("-a");
    return a == std::string::npos ? case_name : case_name.substr(0, a);
}

// The current cases of the committed reference study (cases.csv), at its stamp's fidelity. Its
// runs were one thread each unless the file has a threads column. A missing or unreadable folder
// adds nothing: estimates then come from elsewhere.
void read_reference(const std::string& dir, std::vector<Measurements::Run>& out) {
    std::error_code ec;
    const fs::path stamp = fs::path(dir) / "stamp.json", table = fs::path(dir) / "cases.csv";
    if (dir.empty() || !fs::exists(stamp, ec) || !fs::exists(table, ec)) return;
    std::string fid;
    csv::Table t;
    Fidelity f;
    try {
        fid = json::parse_file(stamp.string()).at("depends_on").at("fidelity").string();
        f = load_fidelity(fid);
        t = csv::read_file(table.string());
    } catch (const UserError&) {
        return;
    }
    std::map<std::string, const Case*> cases;
    for (const auto& c : all_cases()) cases[c.name] = &c;
    for (size_t i = 0; i < t.size(); ++i) {
        const auto c = cases.find(t.field(i, "case"));
        if (c == cases.end() || t.field(i, "state") != "current") continue;
        Measurements::Run r;
        r.case_name = c->first;
        r.variant = c->second->variant;
        r.group = size_group(r.case_name);
        r.profile = fid;
        r.from_reference = true;
        r.source = "the reference study (" + fid + ")";
        const double ps = t.number_or(i, "particle_steps", 0),
                     wall = t.number_or(i, "wall_time_s", 0);
        if (!(ps > 0) || !(wall > 0)) continue;
        r.rate = ps / wall;
        // T counts a branched run's shared approach, as for results here.
        r.particle_steps = ps + (t.has_column("approach_particle_steps")
                                     ? t.number_or(i, "approach_particle_steps", 0)
                                     : 0.0);
        r.threads = t.has_column("threads") ? t.number_or(i, "threads", 1) : 1;
        // Its width: the periods column, or (a reference from before the width rule, which has
        // none) the profile's fixed width.
        Fidelity fc = f;
        if (t.has_column("periods") && t.number_or(i, "periods", 0) >= 1)
            fc.periods = static_cast<int>(t.number_or(i, "periods", 1));
        fc.periods_forced = true;
        r.dt = f.time_step();
        r.particles = static_cast<double>(particle_count(*c->second, fc));
        r.young = paper::kParticleYoung * f.young_factor();
        r.skin = f.run_skin_diameters();
        r.periods = fc.periods;
        out.push_back(r);
    }
}

std::string thread_note(double threads) {
    const int t = static_cast<int>(std::lround(threads));
    return std::to_string(t) + (t == 1 ? " thread" : " threads");
}
}  // namespace

std::string default_reference_study_dir() {
    return (fs::path(BB_SOURCE_DIR) / "reports" / "reference").string();
}

Measurements::Measurements(const std::string& results_dir, const std::string& reference_dir) {
    read_results(results_dir, runs_);
    read_reference(reference_dir, runs_);
    read_trade_study(runs_);
}

Rate Measurements::rate(const Case& c, const Fidelity& f, int threads) const {
    const double E = paper::kParticleYoung * f.young_factor();
    // A rate per particle-step depends on the stiffness (through Δt, how far particles move
    // between rebuilds) and the skin, not on the width (which sets how many particles there are).
    auto same_profile = [&](const Run& r) {
        if (r.from_results || r.from_reference) return r.profile == f.name && close_to(r.young, E);
        return r.profile == f.name ||
               (close_to(r.young, E) && close_to(r.skin, f.run_skin_diameters()));
    };
    enum class From { results, reference, trade };
    auto from = [](const Run& r) {
        return r.from_results ? From::results : r.from_reference ? From::reference : From::trade;
    };
    const std::string group = size_group(c.name);
    // Results here first (this machine, the case's own runs first), then the reference study's
    // runs of the case's size distribution, then the trade study (the case's own rungs first).
    struct Tier {
        From from;
        bool own_case, own_group;
    };
    for (const Tier tier : {Tier{From::results, true, false}, Tier{From::results, false, false},
                            Tier{From::reference, false, true}, Tier{From::trade, true, false},
                            Tier{From::trade, false, false}}) {
        const bool from_results = tier.from == From::results;
        std::vector<const Run*> pick;
        for (const auto& r : runs_)
            if (from(r) == tier.from && (!tier.own_case || r.case_name == c.name) &&
                (!tier.own_group || r.group == group) && r.rate > 0 && same_profile(r))
                pick.push_back(&r);
        if (pick.empty()) continue;
        std::vector<double> rates, th;
        for (const Run* r : pick) {
            rates.push_back(r->rate);
            th.push_back(r->threads);
        }
        const double measured_threads = median(th);
        const double job_threads = threads > 0 ? threads : available_cores();
        Rate out;
        out.per_s = median(rates) * std::min(1.0, job_threads / measured_threads);
        char b[96];
        std::snprintf(b, sizeof b, "%.3g particle-steps/s", out.per_s);
        const std::string what =
            tier.from == From::reference
                ? "the median of the reference study's " + std::to_string(pick.size()) +
                      " run(s) of " + group + " at " + f.name
            : pick.size() == 1 ? pick[0]->source
            : from_results     ? "the median of " + std::to_string(pick.size()) + " results at " +
                                 f.name + " in this folder"
                           : "the median of " + std::to_string(pick.size()) +
                                 " trade-study rungs with " + f.name + "'s stiffness and skin";
        out.source = std::string(b) + " from " + what + ", " + thread_note(measured_threads);
        if (job_threads < measured_threads) out.source += ", scaled to " + thread_note(job_threads);
        return out;
    }
    Rate out;
    char b[160];
    std::snprintf(b, sizeof b,
                  "an assumed %.3g particle-steps/s (nothing measured at %s on this machine)",
                  kAssumedRate, f.name.c_str());
    out.source = b;
    return out;
}

double Measurements::run_time(const Case& c, const Fidelity& f, std::string& source) const {
    if (!f.early_stop) {
        source = "the horizon: the early stop is off";
        return f.max_time;
    }
    auto T = [](const Run& r) { return r.particle_steps * r.dt / r.particles; };
    for (const auto& r : runs_)
        if (r.from_results && r.case_name == c.name && r.particles > 0 && r.dt > 0) {
            source = r.source;
            return std::min(T(r), f.max_time);
        }
    // The median T of the trade study's runs of this case (own_case) or of its variant.
    auto trade_median = [&](bool own_case) -> std::optional<double> {
        std::vector<double> ts;
        std::string names;
        for (const auto& r : runs_)
            if (!r.from_results && !r.from_reference && r.particles > 0 && r.dt > 0 &&
                (own_case ? r.case_name == c.name : r.variant == c.variant)) {
                ts.push_back(T(r));
                if (names.find(r.case_name) == std::string::npos)
                    names += (names.empty() ? "" : ", ") + r.case_name;
            }
        if (ts.empty()) return std::nullopt;
        source = "median of " + std::to_string(ts.size()) + " trade-study runs of " + names;
        return std::min(median(ts), f.max_time);
    };
    if (const auto t = trade_median(true)) return *t;
    for (const auto& r : runs_)
        if (r.from_reference && r.case_name == c.name && r.particles > 0 && r.dt > 0) {
            source = "the reference study's run of it at " + r.profile;
            return std::min(T(r), f.max_time);
        }
    if (const auto t = trade_median(false)) return *t;
    source = "the horizon, an upper bound: no " + c.variant + " case measured";
    return f.max_time;
}

Estimate estimate_run(const CasePlan& plan, const RunOptions& o, const Measurements& m) {
    const Case& c = plan.c;
    const Fidelity& f = plan.f;
    Estimate e;
    e.particles = plan.particles;
    e.dt = f.time_step();
    e.horizon = f.max_time;
    e.steps = std::ceil(f.max_time / e.dt);
    e.run_time = m.run_time(c, f, e.run_time_source);
    e.particle_steps = static_cast<double>(e.particles) * e.run_time / e.dt;
    std::error_code ec;
    if (!fs::exists(packing_path(plan, o.cache_dir), ec))
        e.packing_particle_steps =
            static_cast<double>(e.particles) * f.settle_max_time / f.nominal_time_step();
    e.rate = m.rate(c, f, o.threads);
    e.wall_s = (e.particle_steps + e.packing_particle_steps) / e.rate.per_s;
    return e;
}

Estimate estimate_run(const Case& c, const Fidelity& f, const RunOptions& o,
                      const Measurements& m) {
    return estimate_run(plan_case(c, f), o, m);
}

double Measurements::approach_time(std::string& source) const {
    std::vector<double> t;
    for (const Run& r : runs_)
        if (r.approach_time > 0) t.push_back(r.approach_time);
    if (t.empty()) {
        source = "the earliest of the quick study's pairs (45 deg), before any was shared here";
        return kApproachTimeAssumed;
    }
    std::sort(t.begin(), t.end());
    source = "the median of " + std::to_string(t.size()) + " shared approaches here";
    return t[t.size() / 2];
}

void credit_shared_approach(Estimate& e, double t_approach, const std::string& source) {
    e.approach_particle_steps = static_cast<double>(e.particles) * t_approach / e.dt;
    e.particle_steps = std::max(0.0, e.particle_steps - e.approach_particle_steps);
    e.approach_source = source;
    e.wall_s = (e.particle_steps + e.packing_particle_steps) / e.rate.per_s;
}

std::string human_time(double s) {
    char b[48];
    if (!std::isfinite(s)) return "forever";
    if (s < 120)
        std::snprintf(b, sizeof b, "%.0f s", s);
    else if (s < 7200)
        std::snprintf(b, sizeof b, "%.1f min", s / 60);
    else if (s < 3 * 86400)
        std::snprintf(b, sizeof b, "%.1f h", s / 3600);
    else if (s < 365.25 * 86400)
        std::snprintf(b, sizeof b, "%.0f days", s / 86400);
    else
        std::snprintf(b, sizeof b, "%.2g years", s / (365.25 * 86400));
    return b;
}

std::string describe(const Estimate& e) {
    std::string out = "estimate: " + std::to_string(e.particles) + " spheres, " + fmt_g(e.steps) +
                      " steps of " + fmt_g(e.dt) + " s to the " + fmt_g(e.horizon) +
                      " s horizon; expected run " + fmt_g(e.run_time) + " s particle-weighted (" +
                      e.run_time_source + "): " + fmt_g(e.particle_steps) + " particle-steps";
    if (e.approach_particle_steps > 0)
        out += " (" + fmt_g(e.approach_particle_steps) + " fewer: the shared approach, " +
               e.approach_source + ")";
    if (e.packing_particle_steps > 0)
        out += " + at most " + fmt_g(e.packing_particle_steps) + " to settle the packing";
    return out + "; ~" + human_time(e.wall_s) + " at " + e.rate.source;
}

void check_cost(const Case& c, const Estimate& e, double max_hours) {
    if (e.wall_s <= max_hours * 3600) return;
    throw UserError(c.name + ": would take ~" + human_time(e.wall_s) + " (" +
                    fmt_g(e.particle_steps + e.packing_particle_steps) + " particle-steps at " +
                    fmt_g(e.rate.per_s) + "/s), more than --max-hours " + fmt_g(max_hours) +
                    ": lengthen --dt, lower --young-modulus or shorten --max-time, or raise "
                    "--max-hours to run it anyway");
}

double makespan(const std::vector<double>& costs, int jobs) {
    std::vector<double> slot(static_cast<size_t>(std::max(1, jobs)), 0.0);
    for (double c : costs) *std::min_element(slot.begin(), slot.end()) += c;
    return *std::max_element(slot.begin(), slot.end());
}

}  // namespace bb::exp
