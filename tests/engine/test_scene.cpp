// The `scene` command's file format: the shipped example runs and its single contact returns the
// restitution it asks for; malformed scenes are refused with a message naming the problem.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "bb/engine/scene.hpp"
#include "io/error.hpp"
#include "io/h5.hpp"

using namespace bb;
using namespace bb::engine;

TEST(Scene, ShippedImpactExampleReturnsItsRestitution) {
    const std::string src = std::string(BB_SOURCE_DIR) + "/engine/scenes/two_spheres_impact.json";
    const auto out = std::filesystem::temp_directory_path() / "bb_scene_impact.h5";
    const SceneRun r = run_scene_file(src, out.string(), 1);
    EXPECT_EQ(r.particles, 2u);
    h5::File f = h5::File::open(out.string());
    size_t rows = 0, cols = 0;
    const auto v = f.open_group("final").read2d("velocity", rows, cols);
    ASSERT_EQ(rows, 2u);
    // Head-on at 2 m/s relative speed with e = 0.5: the spheres separate at e·2 m/s. The EDEM
    // damping law returns e to within 1e-3 of its input at every speed (the restitution test
    // against the ODE measures −4.6e-4 at e = 0.5), and the contact (≈330 steps of 1e-7 s) is
    // over long before the 2e-4 s the scene runs.
    EXPECT_NEAR(std::fabs(v[0] - v[3]), 0.5 * 2.0, 2e-3);
    // Equal masses, opposite velocities: total momentum stays zero to round-off.
    EXPECT_NEAR(v[0] + v[3], 0.0, 1e-12);
    std::filesystem::remove(out);
}

TEST(Scene, MissingPairOrKeyIsAClearError) {
    const std::string base = R"({"dt": 1e-6, "duration": 1e-5,
      "materials": [{"name": "a", "density": 2650, "young": 5e10, "poisson": 0.12},
                    {"name": "b", "density": 2650, "young": 5e10, "poisson": 0.12}],
      "pairs": [{"a": "a", "b": "a"}],
      "particles": [{"pos": [0, 0, 0.01], "radius": 0.005, "material": "a"},
                    {"pos": [0, 0, 0.03], "radius": 0.005, "material": "b"}]})";
    try {
        build_scene(json::parse(base));
        FAIL() << "a pair without a `pairs` entry was accepted";
    } catch (const UserError& e) {
        EXPECT_NE(std::string(e.what()).find("no `pairs` entry"), std::string::npos) << e.what();
    }
    EXPECT_THROW(build_scene(json::parse(R"({"materials": []})")), UserError);  // no dt
}

namespace {
// The message of the UserError `f` throws ("" if none).
template <class F>
std::string error_of(F&& f) {
    try {
        f();
    } catch (const UserError& e) {
        return e.what();
    }
    return "";
}
const char* kOneMaterial =
    R"("materials": [{"name": "a", "density": 2650, "young": 5e10, "poisson": 0.12}])";
}  // namespace

TEST(Scene, MisspeltKeysAreRefusedWithTheNearestName) {
    const std::string top =
        std::string(R"({"dt": 1e-6, "duration": 1e-5, "gravty": [0, 0, 0], )") + kOneMaterial + "}";
    const std::string e1 = error_of([&] { build_scene(json::parse(top)); });
    EXPECT_NE(e1.find("unknown key 'gravty'"), std::string::npos) << e1;
    EXPECT_NE(e1.find("did you mean 'gravity'"), std::string::npos) << e1;
    const std::string particle = std::string(R"({"dt": 1e-6, "duration": 1e-5, )") + kOneMaterial +
                                 R"(, "particles": [{"pos": [0, 0, 1], "radius": 0.005,
        "material": "a"}, {"pos": [0, 0, 2], "radius": 0.005, "material": "a",
        "velocity": [1, 0, 0]}]})";
    const std::string e2 = error_of([&] { build_scene(json::parse(particle)); });
    EXPECT_NE(e2.find("particles[1]: unknown key 'velocity'"), std::string::npos) << e2;
    // "_comment" keys are documentation, not errors.
    const std::string commented =
        std::string(R"({"_comment": "x", "dt": 1e-6, "duration": 1e-5, )") + kOneMaterial + "}";
    EXPECT_EQ(error_of([&] { build_scene(json::parse(commented)); }), "");
}

TEST(Scene, OneParticleNeedsNoPairButTwoDo) {
    const std::string one =
        std::string(R"({"dt": 1e-6, "duration": 1e-5, )") + kOneMaterial +
        R"(, "particles": [{"pos": [0, 0, 1], "radius": 0.005, "material": "a"}]})";
    EXPECT_EQ(error_of([&] { build_scene(json::parse(one)); }), "");
    const std::string two = std::string(R"({"dt": 1e-6, "duration": 1e-5, )") + kOneMaterial +
                            R"(, "particles": [{"pos": [0, 0, 1], "radius": 0.005, "material": "a"},
                                {"pos": [0, 0, 2], "radius": 0.005, "material": "a"}]})";
    EXPECT_NE(error_of([&] { build_scene(json::parse(two)); }).find("no `pairs` entry"),
              std::string::npos);
}

TEST(Scene, BadParticleIsNamedByIndex) {
    const std::string s = std::string(R"({"dt": 1e-6, "duration": 1e-5, )") + kOneMaterial +
                          R"(, "pairs": [{"a": "a", "b": "a"}], "particles": [
        {"pos": [0, 0, 1], "radius": 0.005, "material": "a"},
        {"pos": [0, 0, 2], "radius": -1, "material": "a"}]})";
    const std::string e = error_of([&] { build_scene(json::parse(s)); });
    EXPECT_NE(e.find("particles[1]"), std::string::npos) << e;
    EXPECT_NE(e.find("radius must be > 0"), std::string::npos) << e;
}

// Found by scripts/mutation_fuzz.py: a coordinate of 1e308 asked the neighbour grid for more
// cells than a vector holds ("internal error: cannot create std::vector larger than max_size").
TEST(Scene, AParticleFarOutsideAnySceneIsRefusedByName) {
    const std::string s = std::string(R"({"dt": 1e-6, "duration": 1e-5, )") + kOneMaterial +
                          R"(, "pairs": [{"a": "a", "b": "a"}], "particles": [
        {"pos": [0, 0, 1], "radius": 0.005, "material": "a"},
        {"pos": [0, 1e308, 2], "radius": 0.005, "material": "a"}]})";
    const std::string e = error_of([&] { build_scene(json::parse(s)); });
    EXPECT_NE(e.find("particles[1]"), std::string::npos) << e;
    EXPECT_NE(e.find("within ±1000000 m"), std::string::npos) << e;
}

TEST(Scene, ABlockOfBillionsIsRefusedBeforeAllocation) {
    // A 10 m cube of 1 mm spheres on a 2.02 mm lattice: (10/2.02e-3)^3 ≈ 1.2e11 spheres.
    const std::string s = std::string(R"({"dt": 1e-7, "duration": 1e-6, )") + kOneMaterial +
                          R"(, "pairs": [{"a": "a", "b": "a"}], "blocks": [
        {"lo": [0, 0, 0], "hi": [10, 10, 10], "radius": 0.001, "material": "a"}]})";
    const std::string e = error_of([&] { build_scene(json::parse(s)); });
    EXPECT_NE(e.find("blocks[0] asks for"), std::string::npos) << e;
}

TEST(Scene, DurationShorterThanOneStepIsRefused) {
    const auto out = std::filesystem::temp_directory_path() / "bb_scene_zero_steps.h5";
    const std::string s =
        std::string(R"({"dt": 1e-3, "duration": 1e-4, "force_dt": true, )") + kOneMaterial +
        R"(, "particles": [{"pos": [0, 0, 1], "radius": 0.005, "material": "a"}]})";
    const std::string e = error_of([&] { run_scene(json::parse(s), out.string(), 1, "t"); });
    EXPECT_NE(e.find("shorter than one time step"), std::string::npos) << e;
    EXPECT_FALSE(std::filesystem::exists(out));
}
