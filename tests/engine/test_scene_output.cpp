// Scene output that used to be lost after the whole run (issue 28, item 9): a scene listing more
// than about 1,000 particles failed at the write with "object header message is too large" (the
// scene's JSON did not fit in an HDF5 attribute), and a particle leaving through outlet_x with
// record.particles on failed with "shape mismatch". Both now write their file.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "bb/engine/bench.hpp"
#include "bb/engine/scene.hpp"
#include "io/error.hpp"
#include "io/h5.hpp"
#include "io/json.hpp"

using namespace bb;
using namespace bb::engine;

namespace {

std::string out_path(const char* name) {
    return (std::filesystem::temp_directory_path() /
            (std::string("bb_scene_out_") + name + "_" + std::to_string(getpid()) + ".h5"))
        .string();
}

const char* kMaterials = R"("materials": [{"name": "p", "density": 2650, "young": 5e10,
  "poisson": 0.12}], "pairs": [{"a": "p", "b": "p", "restitution": 0.5, "friction": 0.5}])";

}  // namespace

TEST(SceneOutput, ASceneListingThousandsOfParticlesIsWritten) {
    std::string particles;
    for (int i = 0; i < 1500; ++i) {  // a 50 x 30 sheet of spheres 1 cm apart, at rest
        if (i) particles += ",";
        particles += "{\"pos\": [" + std::to_string(0.01 * (i % 50)) + ", " +
                     std::to_string(0.01 * (i / 50)) +
                     ", 0.5], \"radius\": 0.004, \"material\": \"p\", \"vel\": [0, 0, 0]}";
    }
    const std::string scene =
        std::string(R"({"dt": 1e-6, "duration": 1e-5, "gravity": [0, 0, 0], )") + kMaterials +
        ", \"particles\": [" + particles + "]}";
    ASSERT_GT(scene.size(), 70000u);
    const std::string out = out_path("many");
    std::string err;
    try {
        run_scene(json::parse(scene), out, 1, "many.json");
    } catch (const std::exception& e) {
        err = e.what();
    }
    ASSERT_EQ(err, "");
    h5::File f = h5::File::open(out);
    size_t rows = 0, cols = 0;
    EXPECT_EQ(f.open_group("final").read2d("position", rows, cols).size(), 1500u * 3);
    EXPECT_TRUE(f.exists("scene")) << "the scene's JSON is kept";
    std::filesystem::remove(out);
}

TEST(SceneOutput, AParticleLeavingThroughTheOutletIsRecordedUntilItLeft) {
    const std::string scene = std::string(R"({"dt": 1e-6, "duration": 2e-4, "gravity": [0, 0, 0],
      "outlet_x": 0.02, "record": {"interval": 1e-5, "particles": true, "walls": false}, )") +
                              kMaterials + R"(, "particles": [
        {"pos": [0.0, 0, 0], "radius": 0.004, "material": "p", "vel": [0, 0, 0]},
        {"pos": [0.015, 0.5, 0], "radius": 0.004, "material": "p", "vel": [100, 0, 0]}]})";
    const std::string out = out_path("outlet");
    std::string err;
    try {
        run_scene(json::parse(scene), out, 1, "outlet.json");
    } catch (const std::exception& e) {
        err = e.what();
    }
    ASSERT_EQ(err, "");
    h5::File f = h5::File::open(out);
    const h5::Group ts = f.open_group("timeseries");
    const size_t n = ts.read("t").size();
    size_t rows = 0, cols = 0;
    const auto stay = ts.open_group("particles").open_group("0").read2d("position", rows, cols);
    EXPECT_EQ(rows, n);
    const auto left = ts.open_group("particles").open_group("1").read2d("position", rows, cols);
    ASSERT_EQ(rows, n) << "every particle's series has one row per sample";
    EXPECT_TRUE(std::isfinite(left[0])) << "recorded while it was there";
    EXPECT_TRUE(std::isnan(left[3 * (n - 1)])) << "NaN once it has left";
    std::filesystem::remove(out);
}

// Issue 28, item 11: a record.interval of 1e300 overflowed the step count and recorded every
// step, and a negative one did the same. Both are refused, naming the key.
TEST(SceneOutput, ARecordIntervalThatIsNotWithinTheDurationIsRefused) {
    for (const char* interval : {"1e300", "-1", "0"}) {
        SCOPED_TRACE(interval);
        const std::string scene =
            std::string(R"({"dt": 1e-6, "duration": 1e-4, "gravity": [0, 0, 0],
          "record": {"interval": )") +
            interval + "}, " + kMaterials +
            R"(, "particles": [{"pos": [0, 0, 0], "radius": 0.004,
          "material": "p"}]})";
        std::string err;
        try {
            run_scene(json::parse(scene), out_path("interval"), 1, "interval.json");
        } catch (const std::exception& e) {
            err = e.what();
        }
        EXPECT_NE(err.find("record.interval"), std::string::npos) << "'" << err << "'";
        std::filesystem::remove(out_path("interval"));
    }
}

// Issue 28, item 11: `bench --particles 1e20` had no cap and added spheres until bad_alloc.
// Checked in a child limited to 2 GB of address space, so the old behaviour fails fast.
TEST(SceneOutput, ABenchOfAnAbsurdCountIsRefusedBeforeAllocation) {
    const pid_t pid = fork();
    if (pid == 0) {
        const rlimit rl{rlim_t{2} << 30, rlim_t{2} << 30};
        setrlimit(RLIMIT_AS, &rl);
        BenchOptions o;
        o.particles = 1000000000000000000LL;
        int code = 0;
        try {
            make_bench_scene(o);
        } catch (const UserError& e) {
            code = std::string(e.what()).find("--particles") != std::string::npos ? 2 : 4;
        } catch (...) {
            code = 3;
        }
        _exit(code);
    }
    int st = 0;
    waitpid(pid, &st, 0);
    ASSERT_TRUE(WIFEXITED(st));
    EXPECT_EQ(WEXITSTATUS(st), 2) << "2: refused naming --particles; 3: another exception";
}

// Issue 28, item 14: `scene f.json --out f.json` replaced the scene with its HDF5 output. An
// output naming the scene file itself is refused and the scene kept.
TEST(SceneOutput, AnOutputNamingTheSceneItselfIsRefused) {
    const auto scene = std::filesystem::temp_directory_path() /
                       ("bb_scene_self_" + std::to_string(getpid()) + ".json");
    std::filesystem::copy_file(
        std::string(BB_SOURCE_DIR) + "/engine/scenes/two_spheres_impact.json", scene,
        std::filesystem::copy_options::overwrite_existing);
    const auto size = std::filesystem::file_size(scene);
    std::string err;
    try {
        run_scene_file(scene.string(), scene.string(), 1);
    } catch (const std::exception& e) {
        err = e.what();
    }
    EXPECT_NE(err.find("the scene file itself"), std::string::npos) << "'" << err << "'";
    EXPECT_EQ(std::filesystem::file_size(scene), size);
    std::filesystem::remove(scene);
}
