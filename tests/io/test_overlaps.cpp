// The start-state overlap check (io/overlaps.hpp) against closed forms and a brute-force search.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "io/overlaps.hpp"

using bb::io::find_overlaps;
using bb::io::SphereSet;

TEST(Overlaps, TwoSpheresByHand) {
    // Radii 1 and 0.5 at distance 1.2: overlap 1.5 - 1.2 = 0.3 of the smaller radius 0.5.
    const std::vector<double> x = {0, 0, 0, 1.2, 0, 0}, r = {1, 0.5};
    const auto o = find_overlaps({&x, &r}, 0.5);
    ASSERT_EQ(o.size(), 1u);
    EXPECT_EQ(o[0].i, 0u);
    EXPECT_EQ(o[0].j, 1u);
    EXPECT_NEAR(o[0].ratio, 0.3 / 0.5, 1e-15);
    EXPECT_TRUE(find_overlaps({&x, &r}, 0.61).empty());
}

TEST(Overlaps, AcrossThePeriodicBoundaryOnly) {
    // y = -0.14 and +0.14 in a period [-0.15, 0.15): 0.02 apart through the boundary, 0.28
    // directly. Radii 0.015: overlap 0.03 - 0.02 = 0.01 = 2/3 of a radius.
    const std::vector<double> x = {0, -0.14, 0, 0, 0.14, 0}, r = {0.015, 0.015};
    EXPECT_TRUE(find_overlaps({&x, &r}, 0).empty());
    SphereSet s{&x, &r, true, -0.15, 0.15};
    const auto o = find_overlaps(s, 0);
    ASSERT_EQ(o.size(), 1u);
    EXPECT_NEAR(o[0].ratio, 0.01 / 0.015, 1e-12);
}

TEST(Overlaps, SameAsEveryPairChecked) {
    // 600 spheres of radii 1-3 mm in a 5 cm box (many overlaps) and in a 1 m box (few), with
    // and without a periodic y: the grid must find exactly what checking all pairs finds.
    std::mt19937_64 rng(7);
    for (const double box : {0.05, 1.0})
        for (const bool periodic : {false, true}) {
            std::uniform_real_distribution<double> pos(0, box), rad(0.001, 0.003);
            std::vector<double> x(1800), r(600);
            for (auto& v : x) v = pos(rng);
            for (auto& v : r) v = rad(rng);
            size_t expected = 0;
            double worst = 0;
            for (size_t i = 0; i < r.size(); ++i)
                for (size_t j = i + 1; j < r.size(); ++j) {
                    double d[3] = {x[3 * j] - x[3 * i], x[3 * j + 1] - x[3 * i + 1],
                                   x[3 * j + 2] - x[3 * i + 2]};
                    if (periodic) d[1] -= box * std::round(d[1] / box);
                    const double ratio =
                        (r[i] + r[j] - std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])) /
                        std::min(r[i], r[j]);
                    if (ratio > 0.1) {
                        ++expected;
                        worst = std::max(worst, ratio);
                    }
                }
            const auto o = find_overlaps({&x, &r, periodic, 0, box}, 0.1, 1'000'000);
            EXPECT_EQ(o.size(), expected) << "box " << box << " periodic " << periodic;
            if (box < 0.1) {
                EXPECT_GT(expected, 100u);  // the dense box overlaps a lot
            }
            if (!o.empty()) {
                EXPECT_DOUBLE_EQ(o[0].ratio, worst);
            }
            for (size_t k = 1; k < o.size(); ++k) {
                EXPECT_GE(o[k - 1].ratio, o[k].ratio);
            }
        }
}
