// Every scene choice (choices.hpp) acts where it says, checked on a tiny hand-made scene: a
// column of twelve spheres in front of R1 (probes), a sphere against the gate (gate), the
// material table (rolling, packing), the baffle layout (R2) and the interval of the row force.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "catalog.hpp"
#include "choices.hpp"
#include "fidelity.hpp"
#include "flume.hpp"
#include "io/error.hpp"
#include "probes.hpp"
#include "scene.hpp"

using namespace bb;
using namespace bb::exp;

namespace {

// Twelve 10 mm spheres stacked 13 mm apart at x = 2.285 m (inside M1, [2.26, 2.30), and inside
// the 3 δ run-up slab [2.27, 2.30) but not the 1 δ one [2.29, 2.30)): tops z + r = 0.015 +
// 0.013 i, i = 0..11.
Packing column() {
    Packing p;
    for (int i = 0; i < 12; ++i) {
        p.pos.push_back({2.285, 0.0, 0.01 + 0.013 * i});
        p.radius.push_back(0.005);
        p.species.push_back(0);
    }
    p.height = 0.2;
    return p;
}

Fidelity smoke(const std::vector<std::string>& choices) {
    Fidelity f = load_fidelity("smoke");
    f.choices = Choices::parse(choices);
    return f;
}

// The t = 0 sample of one probe on the column.
double probe_at_start(const std::vector<std::string>& choices, const char* series) {
    const Case& c = find_case("mono-d10-a35-baffle");
    const Fidelity f = smoke(choices);
    const Packing p = column();
    FlumeScene scene = build_scene(c, f, p, 1);
    Probes probes(c, f, scene);
    probes.sample();
    return probes.series().at(series).at(0);
}

}  // namespace

TEST(Choices, RunUpPercentileSlabAndMinimumContent) {
    // 99th percentile of 12 tops: index floor(0.99 × 11) = 10, 0.015 + 0.130 = 0.145 m.
    EXPECT_NEAR(probe_at_start({}, "runup/R1"), 0.145, 1e-12);
    // Median: index floor(0.5 × 11) = 5, 0.015 + 0.065 = 0.080 m.
    EXPECT_NEAR(probe_at_start({"runup_percentile=0.5"}, "runup/R1"), 0.080, 1e-12);
    // A 1 δ slab holds none of them, and 20 per period is more than 12: no pile, 0.
    EXPECT_EQ(probe_at_start({"runup_slab=1"}, "runup/R1"), 0.0);
    EXPECT_EQ(probe_at_start({"runup_min_per_period=20"}, "runup/R1"), 0.0);
}

TEST(Choices, M1MinimumContent) {
    // 12 spheres in M1: h_f = 2 mean(z) = 2 (0.01 + 0.013 × 5.5) = 0.163 m with 10 per period;
    // NaN when 50 are needed, or one layer (the default), 4 W / δ = 4 × 0.1 / 0.01 = 40.
    EXPECT_NEAR(probe_at_start({"m1_min=10"}, "m1/h_f"), 0.163, 1e-12);
    EXPECT_TRUE(std::isnan(probe_at_start({"m1_min=50"}, "m1/h_f")));
    EXPECT_TRUE(std::isnan(probe_at_start({}, "m1/h_f")));
    EXPECT_TRUE(std::isnan(probe_at_start({"m1_min=layer"}, "m1/h_f")));
    EXPECT_EQ(Choices::parse({"m1_min=layer"}).m1_min_count(find_case("mono-d10-a35-free"), 1), 40);
    EXPECT_EQ(Choices::parse({"m1_min=layer"}).m1_min_count(find_case("mono-d8-a35-free"), 3),
              150);  // 4 × 0.3 / 0.008
}

TEST(Choices, ALiftedGateHoldsTheBlockUntilItsEdgePasses) {
    // One sphere resting against the gate face (x = 0.4 - r) with its centre 0.1 m up. Removed at
    // once, the gate frees it at t = 0: rolling down the 35° slope it gains at least
    // ½ (5/7) g sin θ t² - friction ... more than 2 mm by t = 0.05 s (5/7 × 9.81 × 0.574 × 0.05² /
    // 2 = 5.0 mm without friction; the wall friction 0.364 can take at most μ g cos θ = 2.9 m/s²
    // of the 5.6 m/s² along the slope). Lifted at 1 m/s, the gate's lower edge is at 0.05 m then,
    // below the sphere (centre 0.1 - ½ g cos θ t² = 0.090 m, bottom 0.085 m): still held.
    const Case& c = find_case("mono-d10-a35-free");
    Packing p;
    p.pos = {{0.4 - 0.005, 0.0, 0.1}};
    p.radius = {0.005};
    p.species = {0};
    p.height = 0.105;
    auto x_at = [&](const std::vector<std::string>& ch, double t) {
        FlumeScene s = build_scene(c, smoke(ch), p, 1);
        while (s.sim->time() < t) s.sim->step(1);
        return s.sim->particles().pos[0].x;
    };
    EXPECT_GT(x_at({}, 0.05), 0.395 + 0.002);
    EXPECT_LT(x_at({"gate_speed=1"}, 0.05), 0.395 + 1e-4);  // an overlap of a few µm at most
    FlumeScene s = build_scene(c, smoke({"gate_speed=1"}), p, 1);
    ASSERT_GE(s.gate, 0);
    const auto& gate = s.sim->walls()[static_cast<size_t>(s.gate)];
    EXPECT_EQ(gate.velocity.z, 1.0);
    EXPECT_EQ(gate.lo.x, flume::kGateX);
    // Removed once its edge is a diameter above the block: (0.105 + 0.01) / 1 m/s = 0.115 s.
    EXPECT_NEAR(s.gate_clear_time, 0.115, 1e-12);
    EXPECT_FALSE(s.release_gate());
    while (s.sim->time() < 0.116) s.sim->step(1);
    const int g = s.gate;
    EXPECT_TRUE(s.release_gate());
    EXPECT_FALSE(s.sim->walls()[static_cast<size_t>(g)].active);
    EXPECT_EQ(build_scene(c, smoke({}), p, 1).gate, -1);
}

TEST(Choices, RollingFrictionAndFrictionlessPacking) {
    int mp, mf, mb;
    const auto a = table1_materials(1, 0, mp, mf, mb, true, true);
    EXPECT_EQ(a.pair(mp, mp).rolling_friction, 0.06);  // Table 1
    EXPECT_EQ(a.pair(mp, mf).rolling_friction, 0.01);
    const auto none = table1_materials(1, 0, mp, mf, mb, false, true);
    EXPECT_EQ(none.pair(mp, mp).rolling_friction, 0.0);
    EXPECT_EQ(none.pair(mp, mb).rolling_friction, 0.0);
    EXPECT_EQ(none.pair(mp, mp).friction, 0.7);
    const auto slick = table1_materials(1, 0, mp, mf, mb, true, false);
    EXPECT_EQ(slick.pair(mp, mp).friction, 0.0);
    EXPECT_EQ(slick.pair(mp, mf).friction, 0.364);  // the walls keep theirs
    // The run's scene takes the rolling choice; a frictionless packing is another cache file.
    const Case& c = find_case("mono-d10-a35-baffle");
    FlumeScene s = build_scene(c, smoke({"rolling=none"}), column(), 1);
    EXPECT_EQ(s.sim->materials().pair(0, 0).rolling_friction, 0.0);
    EXPECT_NE(packing_path(c, smoke({"packing=frictionless"}), "cache"),
              packing_path(c, smoke({}), "cache"));
    EXPECT_EQ(packing_path(c, smoke({"rolling=none"}), "cache"),
              packing_path(c, smoke({}), "cache"));  // the run's choice, not the packing's
}

TEST(Choices, SecondRowStaggeredOrAligned) {
    const auto r1 = baffle_centres(1, 3), staggered = baffle_centres(2, 3),
               aligned = baffle_centres(2, 3, true);
    for (size_t k = 0; k < 3; ++k) {
        EXPECT_NEAR(staggered[k] - r1[k], 0.05, 1e-12);  // half a 0.1 m period
        EXPECT_EQ(aligned[k], r1[k]);
    }
}

TEST(Choices, ForceIntervalSetsTheMeanSeries) {
    EXPECT_THROW(Choices::parse({"force_interval=0.00025"}), UserError);  // not 0.1 ms × n
    const Case& c = find_case("mono-d10-a35-baffle");
    const Fidelity f = smoke({"force_interval=0.002"});
    FlumeScene s = build_scene(c, f, column(), 1);
    Probes probes(c, f, s);
    while (s.sim->time() < 0.0065) {
        s.sim->step(1);
        probes.after_step();
    }
    probes.finish();
    const auto& t = probes.series().at("mean/t");
    ASSERT_EQ(t.size(), 3u);  // 2, 4, 6 ms
    EXPECT_NEAR(t[2], 0.006, 1e-12);
    EXPECT_EQ(probes.series().at("fine/t").size(), 65u);
}

TEST(Choices, ParsedNamedRecordedAndRoundTripped) {
    EXPECT_THROW(Choices::parse({"gate=fast"}), UserError);
    EXPECT_THROW(Choices::parse({"rolling=type B"}), UserError);
    EXPECT_THROW(Choices::parse({"gate_speed"}), UserError);
    const Choices c =
        Choices::parse({"gate_speed=0.5", "m1_min=50", "r2_layout=aligned", "static_speed=0.05"});
    EXPECT_EQ(c.non_default().size(), 4u);
    EXPECT_EQ(json::dump(Choices::parse(c.non_default()).to_json(), -1),
              json::dump(c.to_json(), -1));
    EXPECT_TRUE(Choices{}.non_default().empty());
    EXPECT_EQ(c.to_json().object().size(), choice_names().size());
}

TEST(Choices, StaticSpeedSplitsTheRowForce) {
    // A sphere at rest pressed 0.1 mm into R1's face (a baffle centred at y = -0.025 m on one
    // period): after one step it is still far slower than 0.1 m/s, so its whole push on R1 is
    // static; with static_speed 0 nothing is static.
    const Case& c = find_case("mono-d10-a35-baffle");
    Packing p;
    p.pos = {{flume::kR1X - 0.005 + 1e-4, -0.025, 0.05}};
    p.radius = {0.005};
    p.species = {0};
    p.height = 0.06;
    auto split = [&](const std::vector<std::string>& ch) {
        const Fidelity f = smoke(ch);
        FlumeScene s = build_scene(c, f, p, 1);
        Probes probes(c, f, s);
        s.sim->step(1);
        probes.sample();
        const auto& S = probes.series();
        return std::array<double, 3>{S.at("force/R1_total")[0], S.at("force/R1_static")[0],
                                     S.at("force/R1_dynamic")[0]};
    };
    const auto slow = split({});
    ASSERT_GT(slow[0], 0.0);  // the sphere pushes R1 downstream (+x)
    EXPECT_NEAR(slow[1], slow[0], 1e-12 * slow[0]);
    EXPECT_EQ(slow[2], 0.0);
    const auto none = split({"static_speed=0"});
    EXPECT_EQ(none[1], 0.0);
    EXPECT_NEAR(none[2], none[0], 1e-12 * none[0]);
}

namespace {

// The t = 0 series of the column, its spheres moving at `v` (m/s) each, with these choices.
metrics::Series column_sample(const std::vector<std::string>& choices, const engine::Vec3& v) {
    const Case& c = find_case("mono-d10-a35-baffle");
    const Fidelity f = smoke(choices);
    FlumeScene scene = build_scene(c, f, column(), 1);
    for (auto& u : scene.sim->particles_mut().vel) u = v;
    scene.sim->invalidate();
    Probes probes(c, f, scene);
    probes.sample();
    return probes.series();
}

}  // namespace

// Every run records the metric choices' alternatives beside the defaults (choices.hpp): on the
// column, upstream of R1, the downstream M1 is empty; the speed is |v| where u_f is v.x; the
// flowing layer is the whole column while it moves and nothing while it rests.
TEST(Choices, EveryRunRecordsTheMetricAlternatives) {
    const auto moving = column_sample({"m1_min=10"}, {-0.6, 0.8, 0.0});
    EXPECT_NEAR(moving.at("m1/u_f")[0], -0.6, 1e-12);
    EXPECT_NEAR(moving.at("alt/velocity=speed/m1/u_f")[0], 1.0, 1e-12);  // |(-0.6, 0.8, 0)|
    EXPECT_EQ(moving.at("alt/m1_side=downstream/m1/n_particles")[0], 0.0);
    EXPECT_TRUE(std::isnan(moving.at("alt/m1_side=downstream/m1/h_f")[0]));
    EXPECT_NEAR(moving.at("m1/h_f")[0], 0.163, 1e-12);
    // 1 m/s is faster than static_speed (0.1): the flowing top is the deposit's, 0.145 m.
    EXPECT_NEAR(moving.at("alt/runup_layer=flowing/runup/R1")[0], 0.145, 1e-12);
    const auto resting = column_sample({"m1_min=10"}, {0.0, 0.0, 0.0});
    EXPECT_NEAR(resting.at("runup/R1")[0], 0.145, 1e-12);
    EXPECT_EQ(resting.at("alt/runup_layer=flowing/runup/R1")[0], 0.0);
    // A monodisperse case records no delta alternative.
    EXPECT_EQ(resting.count("alt/delta=number/m1/h_f"), 0u);
}

TEST(Choices, DeltaOfAMixtureByMassNumberOrCoarse) {
    const Case& c = find_case("bi-psd3-a35-free");
    // PSD3: 60 % 8 mm, 40 % 16 mm by mass. By number n_k ~ w_k / d_k^3: (0.6/512 × 8 +
    // 0.4/4096 × 16) / (0.6/512 + 0.4/4096) = 112/13 mm.
    EXPECT_NEAR(c.mean_diameter(), 0.0112, 1e-12);
    EXPECT_NEAR(Choices::parse({"delta=number"}).metric_case(c).mean_diameter(), 0.112 / 13, 1e-12);
    EXPECT_NEAR(Choices::parse({"delta=coarse"}).metric_case(c).mean_diameter(), 0.016, 1e-12);
    EXPECT_NEAR(Choices{}.metric_case(c).mean_diameter(), 0.0112, 1e-12);
    EXPECT_THROW(Choices::parse({"delta=median"}), UserError);
    EXPECT_THROW(Choices::parse({"energy_at=empty"}), UserError);
}

// What the metrics read under a choice: the alternative's series in place of the default's, the
// M1 entry it starts at, the front depth's window maximum; refused where nothing was recorded.
TEST(Choices, TheChosenViewReadsTheAlternativeSeries) {
    const Case& c = find_case("mono-d10-a35-free");
    metrics::Series raw;
    raw["m1/u_f"] = {1, 2};
    raw["m1/h_f"] = {0.01, 0.02};
    raw["alt/m1_side=downstream/m1/u_f"] = {3, 4};
    raw["alt/m1_side=downstream/m1/h_f"] = {0.03, 0.04};
    raw["alt/velocity=speed/m1/u_f"] = {5, 6};
    const ChosenView def = chosen_view(Choices{}, c, raw, {});
    EXPECT_EQ(def.series.at("m1/u_f"), (std::vector<double>{1, 2}));
    EXPECT_NEAR(def.attrs.at("m1_entry_x"), flume::kR1X - 0.04, 1e-15);
    const ChosenView down = chosen_view(Choices::parse({"m1_side=downstream"}), c, raw, {});
    EXPECT_EQ(down.series.at("m1/u_f"), (std::vector<double>{3, 4}));
    EXPECT_EQ(down.series.at("m1/h_f"), (std::vector<double>{0.03, 0.04}));
    EXPECT_NEAR(down.attrs.at("m1_entry_x"), flume::kR1X + 0.03, 1e-15);
    EXPECT_EQ(chosen_view(Choices::parse({"velocity=speed"}), c, raw, {}).series.at("m1/u_f"),
              (std::vector<double>{5, 6}));
    EXPECT_THROW(chosen_view(Choices::parse({"m1_side=downstream", "velocity=speed"}), c, raw, {}),
                 UserError);
    raw.erase("alt/velocity=speed/m1/u_f");
    EXPECT_THROW(chosen_view(Choices::parse({"velocity=speed"}), c, raw, {}), UserError);

    // The front reaches M1 (x >= x_R1 - 0.04) at sample 1 and is one M1 length past its far end
    // (x >= x_R1 + 0.04) at sample 4: the window of sample 1 is samples 1-3, maximum 0.05.
    const double r1 = flume::kR1X;
    raw["m1/x_front"] = {r1 - 0.1, r1 - 0.03, r1, r1 + 0.03, r1 + 0.05, r1 + 0.2};
    raw["m1/h_front"] = {0.01, 0.02, 0.05, 0.03, 0.09, 0.2};
    const ChosenView w = chosen_view(Choices::parse({"hfro=window_max"}), c, raw, {});
    EXPECT_EQ(w.series.at("m1/h_front")[1], 0.05);
    const ChosenView d2 = chosen_view(Choices{}, c, raw, {});
    const metrics::MemoryCase at_arrival(d2.c, d2.series, d2.attrs);
    const metrics::MemoryCase at_max(w.c, w.series, w.attrs);
    EXPECT_EQ(at_arrival.metric("h_f_fro"), 0.02);
    EXPECT_EQ(at_max.metric("h_f_fro"), 0.05);
}
