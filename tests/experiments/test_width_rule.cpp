// The width rule (experiments/README.md, "The width rule"): a profile's min_width_diameters gives
// each case the smallest whole number of 0.1 m periods that holds that many diameters of its
// largest sphere. Checked by hand on quick's rule (10 diameters) over every size of the catalogue,
// and on what follows the width: the packing's sphere count, its key, the scene and the record.
#include <gtest/gtest.h>

#include <cmath>

#include "catalog.hpp"
#include "fidelity.hpp"
#include "flume.hpp"
#include "hash.hpp"
#include "io/error.hpp"
#include "plan.hpp"
#include "run.hpp"
#include "scene.hpp"

using namespace bb;
using namespace bb::exp;

// By hand, 10 diameters: 7 mm -> 70 mm, 8 mm -> 80 mm, 10 mm -> 100 mm fit one period; 12.5 mm
// -> 125 mm, 14 mm -> 140 mm, 16 mm -> 160 mm need two; the mixtures' largest sphere is 16 mm.
TEST(WidthRule, QuickGivesEachSizeTheSmallestWholeNumberOfPeriods) {
    const Fidelity q = load_fidelity("quick");
    ASSERT_EQ(q.min_width_diameters, 10.0);
    ASSERT_EQ(q.periods, 1);
    const std::pair<const char*, int> want[] = {
        {"mono-d7-a25-free", 1},      {"mono-d8-a35-baffle", 1}, {"mono-d10-a35-baffle", 1},
        {"mono-d12.5-a25-baffle", 2}, {"mono-d14-a45-free", 2},  {"mono-d16-a35-baffle", 2},
        {"bi-psd1-a25-baffle", 2},    {"bi-psd6-a45-free", 2}};
    for (const auto& [name, periods] : want) {
        const Case& c = find_case(name);
        EXPECT_EQ(q.periods_for(c), periods) << name;
        EXPECT_NEAR(q.width_for(c), 0.1 * periods, 1e-15) << name;
        EXPECT_GE(q.width_for(c), q.min_width_diameters * c.max_diameter() - 1e-12) << name;
        if (periods > 1) {  // the smallest: one period fewer would not hold them
            EXPECT_LT(0.1 * (periods - 1), q.min_width_diameters * c.max_diameter()) << name;
        }
    }
}

// A profile without the rule, and --periods (which overrides it), keep their fixed width; a rule
// asking for more than three periods is refused, naming the case.
TEST(WidthRule, FixedWidthsAndTheLimit) {
    const Case& big = find_case("mono-d16-a35-baffle");
    EXPECT_EQ(load_fidelity("fast").periods_for(big), 1);
    EXPECT_EQ(load_fidelity("paper").periods_for(big), 3);
    RunOptions o;
    o.fidelity = "quick";
    o.periods = 1;
    const Fidelity forced = fidelity_for(o);
    EXPECT_EQ(forced.periods_for(big), 1);
    EXPECT_TRUE(forced.to_json().get_bool("periods_forced", false));
    o.periods = 3;
    EXPECT_EQ(fidelity_for(o).periods_for(find_case("mono-d7-a25-free")), 3);
    Fidelity wide = load_fidelity("quick");
    wide.min_width_diameters = 20;  // 320 mm of 16 mm spheres: four periods
    try {
        (void)wide.periods_for(big);
        ADD_FAILURE() << "a rule beyond three periods was accepted";
    } catch (const UserError& e) {
        EXPECT_NE(std::string(e.what()).find("mono-d16-a35-baffle"), std::string::npos) << e.what();
    }
    EXPECT_EQ(wide.periods_for(find_case("mono-d10-a35-baffle")), 2);  // 200 mm
}

// What the width sets follows the case's width: the packing holds the mass of the simulated
// width (twice one period's for two periods, to the sphere), its key names the width, and the
// scene scales forces to the paper's 0.3 m by 0.3 / W.
TEST(WidthRule, ThePackingAndTheSceneFollowTheCaseWidth) {
    const Fidelity q = load_fidelity("quick");
    Fidelity one = q;
    one.periods_forced = true;  // one period, as quick was before the rule
    const Case& big = find_case("mono-d16-a35-baffle");
    const Case& small = find_case("mono-d10-a35-baffle");
    const double two = static_cast<double>(particle_count(big, q));
    const double single = static_cast<double>(particle_count(big, one));
    EXPECT_NEAR(two / single, 2.0, 1.0 / single);
    EXPECT_EQ(particle_count(small, q), particle_count(small, one));
    EXPECT_NE(packing_key(big, q).find("periods=2"), std::string::npos) << packing_key(big, q);
    EXPECT_NE(packing_key(big, q), packing_key(big, one));
    EXPECT_EQ(packing_key(small, q), packing_key(small, one));
    EXPECT_NEAR(plan_case(big, q).width_scale, 0.3 / 0.2, 1e-15);
    EXPECT_NEAR(plan_case(small, q).width_scale, 0.3 / 0.1, 1e-15);
}

// The plan of a case (plan.hpp) by hand: 16 mm at 35° at quick is two periods (0.2 m, forces x
// 0.3/0.2 = 1.5), 40 kg x 0.2/0.3 = 26.667 kg of spheres of 2650 kg/m³ x 4/3 π (8 mm)³ =
// 5.6833 g each: 4692 spheres; its packing key is the one the cache files are named by.
TEST(WidthRule, ThePlanHoldsTheHandCountedWidthMassAndSpheres) {
    const Case& c = find_case("mono-d16-a35-baffle");
    const Fidelity q = load_fidelity("quick");
    const CasePlan p = plan_case(c, q);
    EXPECT_EQ(p.periods, 2);
    EXPECT_NEAR(p.width, 0.2, 1e-15);
    EXPECT_NEAR(p.width_scale, 1.5, 1e-12);
    EXPECT_NEAR(p.mass, 40.0 * 0.2 / 0.3, 1e-12);
    ASSERT_EQ(p.counts.size(), 1u);
    EXPECT_EQ(p.counts[0], 4692);
    EXPECT_EQ(p.particles, 4692);
    EXPECT_EQ(p.packing_key, packing_key(c, q));
    EXPECT_NE(packing_path(p, "cache").find(hash_hex(p.packing_key)), std::string::npos);
    // Softened 1000x with a 50 MPa floor: spheres 50 MPa, flume 71 MPa, baffles at the floor.
    EXPECT_NEAR(p.scene.table.material(p.scene.particle).young, 5e7, 1);
    EXPECT_NEAR(p.scene.table.material(p.scene.flume).young, 7.1e7, 1);
    EXPECT_NEAR(p.scene.table.material(p.scene.barrier).young, 5e7, 1);
}
