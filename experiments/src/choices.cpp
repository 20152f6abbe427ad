#include "choices.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "io/error.hpp"

namespace bb::exp {

namespace {

double number(const std::string& name, const std::string& v, double lo, double hi) {
    size_t used = 0;
    double x = std::numeric_limits<double>::quiet_NaN();
    try {
        x = std::stod(v, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used == 0 || used != v.size() || !std::isfinite(x) || x < lo || x > hi) {
        char b[160];
        std::snprintf(b, sizeof b, "choice %s: '%s' is not a number in [%g, %g]", name.c_str(),
                      v.c_str(), lo, hi);
        throw UserError(b);
    }
    return x;
}

std::string one_of(const std::string& name, const std::string& v,
                   const std::vector<std::string>& allowed) {
    for (const auto& a : allowed)
        if (v == a) return v;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    throw UserError("choice " + name + ": '" + v + "' is not one of " + list);
}

std::string fmt(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.10g", v);
    return b;
}

}  // namespace

const std::vector<std::string>& choice_names() {
    static const std::vector<std::string> n = {
        "gate_speed",       "m1_min",     "force_interval",       "rolling",
        "runup_percentile", "runup_slab", "runup_min_per_period", "static_speed",
        "r2_layout",        "packing"};
    return n;
}

void Choices::set(const std::string& name, const std::string& v) {
    if (name == "gate_speed") {
        gate_speed = number(name, v, 0, 100);
    } else if (name == "m1_min") {
        if (v != "layer") number(name, v, 1, 1e6);
        m1_min = v;
    } else if (name == "force_interval") {
        // A whole number of 0.1 ms fine intervals (the fine series re-bins to it exactly).
        const double x = number(name, v, 1e-4, 1);
        if (std::fabs(x / 1e-4 - std::round(x / 1e-4)) > 1e-9)
            throw UserError("choice force_interval: " + v + " s is not a multiple of 0.1 ms");
        force_interval = x;
    } else if (name == "rolling") {
        rolling = one_of(name, v, {"type A", "none"});
    } else if (name == "runup_percentile") {
        runup_percentile = number(name, v, 0.5, 1);
    } else if (name == "runup_slab") {
        runup_slab = number(name, v, 0.5, 20);
    } else if (name == "runup_min_per_period") {
        runup_min_per_period = number(name, v, 1, 1e6);
    } else if (name == "static_speed") {
        static_speed = number(name, v, 0, 10);
    } else if (name == "r2_layout") {
        r2_layout = one_of(name, v, {"staggered", "aligned"});
    } else if (name == "packing") {
        packing = one_of(name, v, {"table1", "frictionless"});
    } else {
        std::string list;
        for (const auto& n : choice_names()) list += (list.empty() ? "" : ", ") + n;
        throw UserError("unknown choice '" + name + "' (choices: " + list + ")");
    }
}

Choices Choices::parse(const std::vector<std::string>& items) {
    Choices c;
    for (const auto& it : items) {
        const auto eq = it.find('=');
        if (eq == std::string::npos || eq == 0)
            throw UserError("--choice '" + it + "': write name=value (e.g. gate_speed=1)");
        c.set(it.substr(0, eq), it.substr(eq + 1));
    }
    return c;
}

json::Value Choices::to_json() const {
    return json::Object{{"gate_speed", gate_speed},
                        {"m1_min", m1_min},
                        {"force_interval", force_interval},
                        {"rolling", rolling},
                        {"runup_percentile", runup_percentile},
                        {"runup_slab", runup_slab},
                        {"runup_min_per_period", runup_min_per_period},
                        {"static_speed", static_speed},
                        {"r2_layout", r2_layout},
                        {"packing", packing}};
}

std::vector<std::string> Choices::non_default() const {
    const Choices d;
    std::vector<std::string> out;
    auto num = [&](const char* n, double a, double b) {
        if (a != b) out.push_back(std::string(n) + "=" + fmt(a));
    };
    auto str = [&](const char* n, const std::string& a, const std::string& b) {
        if (a != b) out.push_back(std::string(n) + "=" + a);
    };
    num("gate_speed", gate_speed, d.gate_speed);
    str("m1_min", m1_min, d.m1_min);
    num("force_interval", force_interval, d.force_interval);
    str("rolling", rolling, d.rolling);
    num("runup_percentile", runup_percentile, d.runup_percentile);
    num("runup_slab", runup_slab, d.runup_slab);
    num("runup_min_per_period", runup_min_per_period, d.runup_min_per_period);
    num("static_speed", static_speed, d.static_speed);
    str("r2_layout", r2_layout, d.r2_layout);
    str("packing", packing, d.packing);
    return out;
}

int Choices::m1_min_count(const Case& c, int periods) const {
    // One layer: M1's base (4 delta by W) covered by spheres of diameter delta, 4 W / delta.
    if (m1_min == "layer")
        return static_cast<int>(std::ceil(4 * 0.1 * periods / c.mean_diameter() - 1e-9));
    return static_cast<int>(std::lround(std::stod(m1_min))) * periods;
}

}  // namespace bb::exp
