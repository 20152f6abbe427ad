// The width scaling (experiments/README.md, "The flume"): a scene of one or three 0.1 m baffle
// periods reports its row forces and M1 mass per the paper's 0.3 m width. Checked on a tiny
// hand-made scene tiled across the periods, so that three periods hold three copies of one
// period's spheres: scaled to 0.3 m, both must give the same force and mass, and the mass must be
// the hand-counted one.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "catalog.hpp"
#include "fidelity.hpp"
#include "flume.hpp"
#include "probes.hpp"
#include "scene.hpp"

using namespace bb;
using namespace bb::exp;

namespace {

// One period's spheres (10 mm): a column of twelve at x = 2.285 m, y = 0 (inside M1, [2.26,
// 2.30), 13 mm apart, none touching) and one pressed 0.1 mm into R1's face at the centre of the
// period's baffle (y = -0.025 m: -W/2 + 0.025 for W = 0.1 m), also inside M1. `periods` copies
// of them, shifted by k × 0.1 m so that each copy sits where the one-period scene has it
// relative to its own baffle: R1's centres are -W/2 + 0.025 + k × 0.1.
Packing tiled(int periods) {
    Packing p;
    const double y0 = -0.05 * (periods - 1);  // the first copy's offset: -0.1 for three
    for (int k = 0; k < periods; ++k) {
        const double dy = y0 + 0.1 * k;
        for (int i = 0; i < 12; ++i) p.pos.push_back({2.285, dy, 0.01 + 0.013 * i});
        p.pos.push_back({flume::kR1X - 0.005 + 1e-4, -0.025 + dy, 0.05});
    }
    p.radius.assign(p.pos.size(), 0.005);
    p.species.assign(p.pos.size(), 0);
    p.height = 0.2;
    return p;
}

struct Sampled {
    double raw_r1 = 0;  // Σ of R1's wall loads along x, as the engine has them (the simulated W)
    double r1 = 0;      // force/R1_total: scaled to the paper's width
    double m1_mass = 0;
    double width = 0, width_scale = 0;
};

// One step (the pressed sphere's push on R1 is then in the wall loads), then one sample.
Sampled one_step(int periods) {
    const Case& c = find_case("mono-d10-a35-baffle");
    Fidelity f = load_fidelity("smoke");
    f.periods = periods;
    f.periods_forced = true;
    const Packing p = tiled(periods);
    FlumeScene s = build_scene(c, f, p, 1);
    Probes probes(c, f, s);
    s.sim->step(1);
    probes.sample();
    Sampled out;
    for (int w : s.rows[0]) out.raw_r1 += s.sim->wall_load(w).force.x;
    out.r1 = probes.series().at("force/R1_total").at(0);
    out.m1_mass = probes.series().at("m1/mass").at(0);
    out.width = s.width;
    out.width_scale = s.width_scale;
    return out;
}

}  // namespace

TEST(WidthScale, OnePeriodScaledToThePaperWidthMatchesThreePeriods) {
    const Sampled one = one_step(1), three = one_step(3);
    // By hand: the paper's flume is 0.3 m wide, one period 0.1 m: a factor 3; three periods are
    // the paper's width: 1.
    EXPECT_EQ(one.width, 0.1);
    EXPECT_NEAR(one.width_scale, 0.3 / 0.1, 1e-15);
    EXPECT_NEAR(three.width, 0.3, 1e-15);
    EXPECT_NEAR(three.width_scale, 1.0, 1e-15);

    // Three copies push three baffles alike: the engine's R1 force is three times one period's
    // (each copy has one contact, with its own baffle face, at the same depth; the tiles differ
    // only in y, which the face contact does not read). Rounding: the three-term sum and the
    // product by 3 round at most twice each, 4 ε relative in all.
    const double eps = std::numeric_limits<double>::epsilon();
    ASSERT_GT(one.raw_r1, 0.0);  // the pressed sphere pushes R1 downstream (+x)
    EXPECT_NEAR(three.raw_r1, 3 * one.raw_r1, 4 * eps * three.raw_r1);
    // So per the paper's width both scenes report the same force: one period's × 3.
    EXPECT_NEAR(one.r1, 3 * one.raw_r1, 2 * eps * one.r1);
    EXPECT_NEAR(three.r1, three.raw_r1, 2 * eps * three.r1);
    EXPECT_NEAR(one.r1, three.r1, 4 * eps * three.r1);

    // M1's mass per the paper's width, counted by hand: 13 spheres of 10 mm per period at
    // 2650 kg/m³ (Table 1), times 3 periods in 0.3 m, whichever width was simulated. A sum of at
    // most 39 positive masses rounds by at most 39 ε relative, each sphere's mass and the scaling
    // a few ε more: 48 ε.
    const double sphere = 2650 * 4.0 / 3.0 * M_PI * std::pow(0.005, 3);
    const double hand = 13 * sphere * 3;
    EXPECT_NEAR(one.m1_mass, hand, 48 * eps * hand);
    EXPECT_NEAR(three.m1_mass, hand, 48 * eps * hand);
}
