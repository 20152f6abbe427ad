// A scene's start state (issue 15, item 10): spheres placed into each other or into a wall are
// refused by name before the run, instead of reaching the overlap watchdog at step 1 with advice
// about stiffness and time step.
#include <gtest/gtest.h>

#include <string>

#include "bb/engine/scene.hpp"
#include "io/error.hpp"
#include "io/json.hpp"

using namespace bb;

namespace {
// A scene of 10 mm spheres of one material over a base plane at z = 0.
std::string scene(const std::string& particles, const std::string& extra = "") {
    return R"({"dt": 1e-6, "duration": 1e-5,
      "materials": [{"name": "p", "density": 2650, "young": 5e10, "poisson": 0.12}],
      "pairs": [{"a": "p", "b": "p"}],
      "walls": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "material": "p",
                 "tag": "base"}],
      "particles": [)" +
           particles + "]" + extra + "}";
}
std::string sphere(double x, double z) {
    return R"({"pos": [)" + std::to_string(x) + ", 0, " + std::to_string(z) +
           R"(], "radius": 0.005, "material": "p"})";
}
std::string error_of(const std::string& text) {
    try {
        engine::build_scene(json::parse(text));
    } catch (const UserError& e) {
        return e.what();
    }
    return "";
}
bool has(const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
}
}  // namespace

TEST(SceneStart, OverlappingSpheresAreNamed) {
    // Centres 6 mm apart, radii 5 mm: overlap 4 mm = 80 % of a radius (limit 30 %).
    const std::string m =
        error_of(scene(sphere(0, 0.02) + "," + sphere(0.1, 0.02) + "," + sphere(0.006, 0.02)));
    EXPECT_TRUE(has(m, "particles[0] and particles[2] overlap by 80 % of the smaller radius")) << m;
    EXPECT_TRUE(has(m, "max_overlap_ratio")) << m;
    // 8.6 mm apart: 1.4 mm = 28 %, under the limit: a start the watchdog accepts.
    EXPECT_EQ(error_of(scene(sphere(0, 0.02) + "," + sphere(0.0086, 0.02))), "");
    // With the watchdog off the scene's overlaps are its intent.
    EXPECT_EQ(
        error_of(scene(sphere(0, 0.02) + "," + sphere(0.006, 0.02), R"(, "max_overlap_ratio": 0)")),
        "");
}

TEST(SceneStart, ASphereInsideAWallIsNamed) {
    // Centre 1 mm above the base: (5 - 1) / 5 = 80 % of its radius into it.
    const std::string m = error_of(scene(sphere(0, 0.02) + "," + sphere(0.1, 0.001)));
    EXPECT_TRUE(has(m, "particles[1] reaches 80 % of its radius into walls[0] (base)")) << m;
    EXPECT_EQ(error_of(scene(sphere(0, 0.0049))), "");  // 2 % into it: a resting contact
}

TEST(SceneStart, BlockSpheresAreNamedByBlock) {
    // A block of 10 mm spheres 10 mm apart from x = 0.005 and a listed sphere at x = 0.007, in the
    // first block sphere's place: 2 mm apart, overlap 8 mm = 160 %.
    const std::string m =
        error_of(scene(sphere(0.007, 0.005),
                       R"(, "blocks": [{"lo": [0, -0.005, 0], "hi": [0.03, 0.005, 0.01],
                                             "radius": 0.005, "spacing": 0.01, "material": "p"}])"));
    EXPECT_TRUE(has(m, "particles[0] and sphere 0 of blocks[0] overlap by 160 %")) << m;
}
