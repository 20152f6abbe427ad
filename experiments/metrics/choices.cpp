#include "choices.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "flume_geometry.hpp"
#include "io/error.hpp"
#include "paper.hpp"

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
    static const std::vector<std::string> n = {"gate_speed",
                                               "m1_min",
                                               "force_interval",
                                               "rolling",
                                               "runup_percentile",
                                               "runup_slab",
                                               "runup_min_per_period",
                                               "static_speed",
                                               "r2_layout",
                                               "packing",
                                               "m1_side",
                                               "velocity",
                                               "delta",
                                               "hfro",
                                               "runup_layer",
                                               "energy_at"};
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
    } else if (name == "m1_side") {
        m1_side = one_of(name, v, {"upstream", "downstream"});
    } else if (name == "velocity") {
        velocity = one_of(name, v, {"x", "speed"});
    } else if (name == "delta") {
        delta = one_of(name, v, {"mass", "number", "coarse"});
    } else if (name == "hfro") {
        hfro = one_of(name, v, {"arrival", "window_max"});
    } else if (name == "runup_layer") {
        runup_layer = one_of(name, v, {"deposit", "flowing"});
    } else if (name == "energy_at") {
        energy_at = one_of(name, v, {"run_end"});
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
                        {"packing", packing},
                        {"m1_side", m1_side},
                        {"velocity", velocity},
                        {"delta", delta},
                        {"hfro", hfro},
                        {"runup_layer", runup_layer},
                        {"energy_at", energy_at}};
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
    str("m1_side", m1_side, d.m1_side);
    str("velocity", velocity, d.velocity);
    str("delta", delta, d.delta);
    str("hfro", hfro, d.hfro);
    str("runup_layer", runup_layer, d.runup_layer);
    str("energy_at", energy_at, d.energy_at);
    return out;
}

int Choices::m1_min_count(const Case& c, int periods) const {
    // One layer: M1's base (4 delta by W) covered by spheres of diameter delta, 4 W / delta.
    if (m1_min == "layer")
        return static_cast<int>(std::ceil(4 * 0.1 * periods / c.mean_diameter() - 1e-9));
    return static_cast<int>(std::lround(std::stod(m1_min))) * periods;
}

ChosenView chosen_view(const Choices& ch, const Case& c, const metrics::Series& raw,
                       std::map<std::string, double> attrs) {
    ChosenView v{ch.metric_case(c), raw, std::move(attrs)};
    auto take = [&](const std::string& alt, const std::string& group) {
        bool any = false;
        for (const auto& [k, s] : raw)
            if (k.rfind(alt + group, 0) == 0) {
                v.series[k.substr(alt.size())] = s;
                any = true;
            }
        if (!any)
            throw UserError("the run recorded no series " + alt + group +
                            "*: it cannot be read with that choice (another family, or a "
                            "results file older than the alternative)");
    };
    const bool other_delta = c.family == "bi" && ch.delta != "mass";
    if (other_delta && ch.m1_side != "upstream")
        throw UserError("choices delta=" + ch.delta + " and m1_side=" + ch.m1_side +
                        " together: no run records that M1");
    if (other_delta) {
        take("alt/delta=" + ch.delta + "/", "m1/");
        if (c.baffles()) take("alt/delta=" + ch.delta + "/", "runup/");
    }
    if (ch.m1_side == "downstream") take("alt/m1_side=downstream/", "m1/");
    if (ch.velocity == "speed") {
        if (other_delta || ch.m1_side != "upstream")
            throw UserError("choice velocity=speed is recorded for the default M1 only");
        take("alt/velocity=speed/", "m1/u_f");
    }
    if (ch.runup_layer == "flowing" && c.baffles()) {
        if (other_delta)
            throw UserError("choice runup_layer=flowing is recorded for delta=mass only");
        take("alt/runup_layer=flowing/", "runup/");
    }
    const double delta = v.c.mean_diameter();
    const flume::Slab m1 =
        ch.m1_side == "downstream" ? flume::slit_slab(delta) : flume::m1_slab(delta);
    v.attrs["m1_entry_x"] = m1.lo;
    if (ch.hfro == "window_max") {
        // The largest front depth from each sample on while the front is short of one M1
        // length past M1's far end: read at the front's arrival, the maximum over its crossing.
        const auto xs = raw.find("m1/x_front");
        const auto hs = raw.find("m1/h_front");
        if (xs == raw.end() || hs == raw.end() || xs->second.size() != hs->second.size())
            throw UserError("choice hfro=window_max needs the series m1/x_front and m1/h_front");
        const auto& x = xs->second;
        const auto& h = hs->second;
        const double end = m1.hi + m1.length();
        std::vector<double> w(h.size(), metrics::kNaN);
        for (size_t k = 0; k < h.size(); ++k) {
            double best = metrics::kNaN;
            for (size_t j = k; j < h.size() && !(x[j] >= end); ++j)
                if (std::isfinite(h[j]) && !(h[j] <= best)) best = h[j];
            w[k] = best;
        }
        v.series["m1/h_front"] = std::move(w);
    }
    return v;
}

Case Choices::metric_case(const Case& c) const {
    Case m = c;
    m.delta = delta == "number"   ? c.number_mean_diameter()
              : delta == "coarse" ? c.max_diameter()
                                  : 0;
    return m;
}

}  // namespace bb::exp
