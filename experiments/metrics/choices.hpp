#pragma once
// What the paper leaves open, as named options of the case scene (experiments/CHOICES.md for the
// rule behind each default). Every choice is part of a result's parameter key and is written to
// the results file's `choices` attribute; `--choice name=value` (run, sweep) and a trade rung's
// "choices" override set them. The defaults are the ones CHOICES.md's rules pick.
#include <string>
#include <vector>

#include "catalog.hpp"
#include "io/json.hpp"
#include "registry.hpp"

namespace bb::exp {

struct Choices {
    // Gate removal: 0 removes the gate at once; > 0 lifts it vertically at this speed (m/s).
    // t = 0 is the gate's activation ("the trigger gate is then opened").
    double gate_speed = 0;
    // M1's minimum content for h_f, u_f, phi_f: spheres per 0.1 m period, or "layer" for one
    // particle layer over M1's base, N >= 4 W / delta (W the simulated width).
    std::string m1_min = "layer";
    // The interval of the interval-mean row force whose 5-point smoothed peak is Tables 6 and 8
    // (s); a multiple of the 0.1 ms fine base interval. 5 ms: the smallest interval at which the
    // peak moved by <= 10 % from 5 to 50 GPa (CHOICES.md, "force sampling").
    double force_interval = 5e-3;
    // Rolling friction of the run: "type A" (EDEM's constant torque, Eq. 24) or "none" (mu_r = 0).
    std::string rolling = "type A";
    // Run-up: this percentile of the sphere tops z + r in a slab of `runup_slab` delta upstream of
    // the row face, once the slab holds `runup_min_per_period` spheres per period (else 0).
    double runup_percentile = 0.99, runup_slab = 3, runup_min_per_period = 10;
    // Dead zone: a baffle-contact sphere slower than this is static (m/s).
    double static_speed = 0.1;
    // R2: "staggered" by half a period behind R1's slits, or "aligned" with R1.
    std::string r2_layout = "staggered";
    // The release packing: settled with Table 1's friction ("table1") or without friction
    // between spheres ("frictionless", a denser block).
    std::string packing = "table1";

    // Choices of how a metric reads the probes (CHOICES.md, second table). Every run records the
    // series of each alternative (alt/...), so an alternative's effect is measured on the same
    // run; a non-default value makes the run's summary read that alternative's series.
    // M1 "immediately behind the baffle R1": "upstream" x in [x_R1 - 4 delta, x_R1), or
    // "downstream" x in [x_R1 + 30 mm, x_R1 + 30 mm + 4 delta), past the row.
    std::string m1_side = "upstream";
    // The flow velocity u_i: "x", the downslope component, or "speed", |v|.
    std::string velocity = "x";
    // delta of a mixture: "mass" (mass-weighted mean), "number" (number-weighted mean) or
    // "coarse" (the largest species); it sets M1's length, M1's one-layer count and the run-up
    // slab. Monodisperse cases have one diameter whatever it says.
    std::string delta = "mass";
    // When h_f,fro is read: "arrival", as the front reaches M1, or "window_max", the largest
    // front depth while the front crosses M1 and one M1 length past it.
    std::string hfro = "arrival";
    // The run-up's spheres: "deposit", every sphere in the slab, or "flowing", those moving
    // faster than static_speed (the top of the flowing layer, not of a static heel).
    std::string runup_layer = "deposit";
    // When the energy fractions are read: "run_end", when the run stops (with spheres still on
    // the flume). The paper's runs end when the flume is empty; that alternative needs runs to
    // an empty flume and is not offered yet (the budget bounds its effect by the energy left).
    std::string energy_at = "run_end";

    // Sets one choice from text; throws bb::UserError naming the choice and what it accepts.
    void set(const std::string& name, const std::string& value);
    // `name=value` items (the --choice option).
    static Choices parse(const std::vector<std::string>& items);
    json::Value to_json() const;
    // name=value of each choice that is not its default (for a child's command line).
    std::vector<std::string> non_default() const;
    // The M1 minimum count for a case on `periods` baffle periods.
    int m1_min_count(const Case& c, int periods) const;
    // The case as the metrics read it under these choices: delta set as `delta` says.
    Case metric_case(const Case& c) const;
};

// What the metrics of a run read under `ch` (summaries of a run, an alternative's effect in the
// error budget): the case with delta as `ch.delta` says, the raw series with every non-default
// metric choice's alternative (alt/<choice>=<value>/...) in place of the default series, and the
// attributes with M1's entry x (m1_entry_x, where h_f,fro is read). Throws bb::UserError naming
// the alternative when the run did not record it (another family, two alternatives of one
// window at once, a results file older than the alternative).
struct ChosenView {
    Case c;
    metrics::Series series;
    std::map<std::string, double> attrs;
};
ChosenView chosen_view(const Choices& ch, const Case& c, const metrics::Series& raw,
                       std::map<std::string, double> attrs);

// The names, in the order to_json writes them.
const std::vector<std::string>& choice_names();

}  // namespace bb::exp
