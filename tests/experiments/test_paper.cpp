// The paper's constants are typed once in code (paper.hpp) and once as transcribed data
// (reference_tables/table1_dem_parameters.csv, table2_psd.csv): the two must agree exactly.
#include <gtest/gtest.h>

#include <string>

#include "catalog.hpp"
#include "paper.hpp"
#include "reference_tables.hpp"

using namespace bb;

TEST(PaperConstants, Table1InCodeIsTable1AsTranscribed) {
    const auto rows = ref::load("table1_dem_parameters.csv", ref::reference_dir());
    auto v = [&](const std::string& q) { return ref::value(rows, {q, "", {}, "", {}, ""}); };
    EXPECT_EQ(paper::kGravity, v("gravity"));
    EXPECT_EQ(paper::kParticleDensity, v("particle_density"));
    EXPECT_EQ(paper::kParticleYoung, v("particle_young_modulus"));
    EXPECT_EQ(paper::kParticlePoisson, v("particle_poisson_ratio"));
    EXPECT_EQ(paper::kBarrierDensity, v("barrier_density"));
    EXPECT_EQ(paper::kFlumeDensity, v("flume_density"));
    EXPECT_EQ(paper::kBarrierYoung, v("barrier_young_modulus"));
    EXPECT_EQ(paper::kFlumeYoung, v("flume_young_modulus"));
    EXPECT_EQ(paper::kWallPoisson, v("wall_poisson_ratio"));
    EXPECT_EQ(paper::kRestitution, v("restitution"));
    EXPECT_EQ(paper::kParticleFriction, v("particle_friction"));
    EXPECT_EQ(paper::kParticleRolling, v("particle_rolling_friction"));
    EXPECT_EQ(paper::kWallFriction, v("wall_friction"));
    EXPECT_EQ(paper::kWallRolling, v("wall_rolling_friction"));
    EXPECT_EQ(paper::kTimeStep, v("time_step"));
}

TEST(PaperConstants, OpeningRatioIsThreeSlitsInTheFlumeWidth) {
    // B = Σ S_B / W_F: 0.3 m holds three 0.1 m periods (70 mm slit + 30 mm baffle).
    const double periods = paper::kFlumeWidth / (paper::kSlit + paper::kBaffleSize);
    EXPECT_NEAR(periods, 3.0, 1e-12);
    EXPECT_NEAR(3 * paper::kSlit / paper::kFlumeWidth, paper::kOpeningRatio, 1e-12);
    // Eq. 20's reference S_B/δ is 70 mm over the largest size, 16 mm.
    EXPECT_NEAR(paper::kSlit / 0.016, paper::kPsiMX0, 1e-12);
}

TEST(PaperConstants, CatalogMixturesAreTable2) {
    // PSD5 is printed 20 % 8 mm, 80 % 16 mm (Table 2); δ = 0.2·8 + 0.8·16 = 14.4 mm.
    const exp::Case& c = exp::find_case("bi-psd5-a35-free");
    ASSERT_EQ(c.mix.size(), 2u);
    EXPECT_DOUBLE_EQ(c.mix[0].mass_fraction, 0.2);
    EXPECT_DOUBLE_EQ(c.mix[1].mass_fraction, 0.8);
    EXPECT_NEAR(c.mean_diameter(), 0.0144, 1e-15);
}
