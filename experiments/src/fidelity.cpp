#include "fidelity.hpp"

#include <cmath>
#include <filesystem>
#include <tuple>

#include "catalog.hpp"
#include "io/error.hpp"
#include "io/json.hpp"
#include "paper.hpp"

namespace bb::exp {

double Fidelity::young_factor() const {
    return young_override > 0 ? young_override / paper::kParticleYoung : young_scale;
}

double Fidelity::particle_young() const { return paper::kParticleYoung * young_factor(); }

double Fidelity::nominal_time_step() const { return dt / std::sqrt(young_factor()); }

double Fidelity::time_step() const { return dt_override > 0 ? dt_override : nominal_time_step(); }

int Fidelity::periods_for(const Case& c) const {
    if (periods_forced || !(min_width_diameters > 0)) return periods;
    // A relative slack of 1e-9 so that 10 diameters of 10 mm fit one period of 0.1 m.
    const double need = min_width_diameters * c.max_diameter() * (1 - 1e-9);
    for (int k = periods; k <= 3; ++k)
        if (0.1 * k >= need) return k;
    throw UserError("profile '" + name + "': min_width_diameters " +
                    json::dump(min_width_diameters, -1) + " asks for more than 3 periods for " +
                    c.name + " (largest sphere " + json::dump(1e3 * c.max_diameter(), -1) + " mm)");
}

json::Value Fidelity::to_json() const {
    json::Value j = json::Object{{"name", name},
                                 {"young_scale", young_scale},
                                 {"young_floor", young_floor},
                                 {"dt", dt},
                                 {"periods", periods},
                                 {"sample_interval", sample_interval},
                                 {"skin_diameters", skin_diameters},
                                 {"max_time", max_time},
                                 {"settle_max_time", settle_max_time},
                                 {"mass_scale", mass_scale},
                                 {"seed", seed},
                                 {"measured_error", measured_error},
                                 {"dt_override", dt_override},
                                 {"young_override", young_override},
                                 {"force_dt", force_dt},
                                 {"early_stop", early_stop},
                                 {"effective_dt", time_step()},
                                 {"effective_young_factor", young_factor()}};
    // Written only when set, so that adding the override left older results current.
    if (skin_override > 0) j.object_mut()["skin_override"] = skin_override;
    // Likewise the width rule (a profile without one keeps its results current) and --periods
    // where it overrides the rule.
    if (min_width_diameters > 0) {
        j.object_mut()["min_width_diameters"] = min_width_diameters;
        if (periods_forced) j.object_mut()["periods_forced"] = true;
    }
    return j;
}

Fidelity load_fidelity(const std::string& name) {
    const json::Value all =
        json::parse_file((std::filesystem::path(experiments_dir()) / "fidelity.json").string());
    if (!all.has(name) || name[0] == '_') {
        std::string names;
        for (const auto& [k, v] : all.object())
            if (k[0] != '_') names += (names.empty() ? "" : ", ") + k;
        throw UserError("unknown fidelity '" + name + "' (profiles: " + names + ")");
    }
    const json::Value& p = all.at(name);
    json::check_keys(
        p,
        {"young_scale", "young_floor", "dt", "periods", "min_width_diameters", "sample_interval",
         "skin_diameters", "max_time", "settle_max_time", "mass_scale", "seed", "measured_error"},
        "fidelity.json: profile '" + name + "'");
    Fidelity f;
    f.name = name;
    f.young_scale = p.get("young_scale", 1.0);
    f.young_floor = p.get("young_floor", 0.0);
    f.dt = p.get("dt", 1e-6);
    f.periods = static_cast<int>(p.get("periods", 3.0));
    f.min_width_diameters = p.get("min_width_diameters", 0.0);
    f.sample_interval = p.get("sample_interval", 1e-3);
    f.skin_diameters = p.get("skin_diameters", 0.1);
    f.max_time = p.get("max_time", 6.0);
    f.settle_max_time = p.get("settle_max_time", 1.5);
    f.mass_scale = p.get("mass_scale", 1.0);
    f.seed = static_cast<int>(p.get("seed", 1.0));
    f.measured_error = p.get("measured_error", std::string());
    // Each value within its range (mass_scale -0.25 ended in an internal error), and the horizon
    // given: a missing max_time silently meant 6 s.
    const std::string where = "fidelity.json: profile '" + name + "': ";
    if (!p.has("max_time"))
        throw UserError(where + "max_time (the simulated horizon, s) is missing");
    for (const auto& [key, v, lo, hi] :
         {std::tuple<const char*, double, double, double>{"young_scale", f.young_scale, 0, 1},
          {"dt", f.dt, 0, 1},
          {"sample_interval", f.sample_interval, 0, 1e3},
          {"skin_diameters", f.skin_diameters, 0, 1e3},
          {"max_time", f.max_time, 0, 1e6},
          {"settle_max_time", f.settle_max_time, 0, 1e6},
          {"mass_scale", f.mass_scale, 0, 1}})
        if (!(std::isfinite(v) && v > lo && v <= hi))
            throw UserError(where + key + " must be > " + json::dump(lo, -1) + " and at most " +
                            json::dump(hi, -1) + ", got " + json::dump(p.at(key), -1));
    if (!(std::isfinite(f.min_width_diameters) && f.min_width_diameters >= 0 &&
          f.min_width_diameters <= 30))
        throw UserError(where +
                        "min_width_diameters must be >= 0 and at most 30 (3 periods of "
                        "10 mm spheres), got " +
                        json::dump(p.at("min_width_diameters"), -1));
    if (!(std::isfinite(f.young_floor) && f.young_floor >= 0))
        throw UserError(where + "young_floor must be >= 0");
    for (const char* key : {"periods", "seed"})
        if (p.has(key) && p.at(key).number(key) != std::floor(p.at(key).number(key)))
            throw UserError(where + key + " must be a whole number, got " +
                            json::dump(p.at(key), -1));
    if (f.seed < 1) throw UserError(where + "seed must be >= 1");
    if (f.periods < 1 || f.periods > 3) throw UserError("fidelity periods must be 1, 2 or 3");
    return f;
}

}  // namespace bb::exp
