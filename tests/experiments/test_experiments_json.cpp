// experiments/catalog.json and fidelity.json are checked when read (issue 28, item 12): the
// catalog took duplicate, zero and negative entries and unknown or duplicate keys, and invented
// cases (a slope of -45 made mono-d7-a-45-baffle); fidelity.json's mass_scale -0.25 ended in an
// internal error, a missing max_time silently meant 6 s, and 1e400 anywhere gave "number
// overflow" with no file or line. Each read runs in a child process (the catalog is read once
// per process) with $BAFFLEBENCH_EXPERIMENTS_DIR naming a damaged copy.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "catalog.hpp"
#include "fidelity.hpp"
#include "io/error.hpp"
#include "io/json.hpp"
#include "scratch.hpp"

namespace fs = std::filesystem;
using namespace bb;
using namespace bb::test;

namespace {

const std::string kCatalog = R"({"mono": {"diameters_mm": [7, 10], "slopes_deg": [35, 45]},
  "bi": {"psds": ["PSD3"], "diameters_mm": [8, 16], "slopes_deg": [35]},
  "variants": ["baffle", "free"], "sets": {"smoke": ["mono-d10-a35-free"]}})";

// What `reader` throws in a child whose experiments folder holds these two files: "ok" when
// nothing, "bb::UserError: <message>" or "other: <message>".
std::string in_child(const std::string& catalog, const std::string& fidelity,
                     const std::function<void()>& reader) {
    const fs::path dir = scratch_dir("experiments_json");
    std::ofstream(dir / "catalog.json") << catalog;
    std::ofstream(dir / "fidelity.json") << fidelity;
    int fds[2];
    if (pipe(fds) != 0) return "pipe failed";
    const pid_t pid = fork();
    if (pid == 0) {
        close(fds[0]);
        setenv("BAFFLEBENCH_EXPERIMENTS_DIR", dir.c_str(), 1);
        std::string m = "ok";
        try {
            reader();
        } catch (const UserError& e) {
            m = std::string("bb::UserError: ") + e.what();
        } catch (const std::exception& e) {
            m = std::string("other: ") + e.what();
        }
        if (write(fds[1], m.data(), m.size()) < 0) _exit(1);
        _exit(0);
    }
    close(fds[1]);
    std::string m;
    char buf[512];
    for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) m.append(buf, n);
    close(fds[0]);
    waitpid(pid, nullptr, 0);
    fs::remove_all(dir);
    return m;
}

std::string read_catalog(const std::string& catalog) {
    return in_child(catalog, "{}", [] { exp::all_cases(); });
}

std::string read_profile(const std::string& profile) {
    return in_child(kCatalog, R"({"p": )" + profile + "}", [] { exp::load_fidelity("p"); });
}

std::string with(std::string text, const std::string& from, const std::string& to) {
    text.replace(text.find(from), from.size(), to);
    return text;
}

}  // namespace

TEST(ExperimentsJson, TheCatalogRefusesRepeatedOutOfRangeAndUnknownEntries) {
    EXPECT_EQ(read_catalog(kCatalog), "ok");
    const std::pair<std::string, std::string> damages[] = {
        {with(kCatalog, "[7, 10]", "[7, 10, 7]"), "mono.diameters_mm[2] repeats entry 0"},
        {with(kCatalog, "[7, 10]", "[0, 10]"), "mono.diameters_mm[0]: 0 is not within"},
        {with(kCatalog, "[35, 45]", "[35, -45]"), "mono.slopes_deg[1]: -45 is not within"},
        {with(kCatalog, "\"PSD3\"", "\"PSD9\""), "bi.psds[0]: 'PSD9' is not one of"},
        {with(kCatalog, "\"slopes_deg\": [35, 45]", "\"slope_deg\": [35, 45]"),
         "unknown key 'slope_deg'"},
        {with(kCatalog, "\"slopes_deg\": [35, 45]",
              "\"slopes_deg\": [35, 45], \"slopes_deg\": [25]"),
         "the key 'slopes_deg' is given twice"},
    };
    for (const auto& [text, says] : damages) {
        SCOPED_TRACE(says);
        const std::string m = read_catalog(text);
        EXPECT_EQ(m.rfind("bb::UserError: ", 0), 0u) << m;
        EXPECT_TRUE(has(m, says)) << m;
    }
}

TEST(ExperimentsJson, AProfileRefusesOutOfRangeValuesAndAMissingHorizon) {
    const std::string good = R"({"dt": 1e-6, "max_time": 1.0})";
    EXPECT_EQ(read_profile(good), "ok");
    const std::pair<std::string, std::string> damages[] = {
        {R"({"dt": 1e-6, "max_time": 1.0, "mass_scale": -0.25})", "mass_scale must be > 0"},
        {R"({"dt": 1e-6})", "max_time (the simulated horizon, s) is missing"},
        {R"({"dt": 0, "max_time": 1.0})", "dt must be > 0"},
        {R"({"dt": 1e-6, "max_time": 1.0, "seed": 2.5})", "seed must be a whole number"},
        {R"({"dt": 1e-6, "max_time": 1e400})",
         "fidelity.json:1:32: the number '1e400' is out of range"},
    };
    for (const auto& [text, says] : damages) {
        SCOPED_TRACE(says);
        const std::string m = read_profile(text);
        EXPECT_EQ(m.rfind("bb::UserError: ", 0), 0u) << m;
        EXPECT_TRUE(has(m, says)) << m;
    }
}

// Issue 28, item 13: a case named twice in `sweep --set` ran twice with --jobs 1 and raced itself
// (a misleading rc 2) with --jobs 2. A set holds each case once, in the order first named.
TEST(ExperimentsJson, ACaseNamedTwiceInASetIsRunOnce) {
    const auto twice = exp::case_set({"mono-d10-a35-free", "mono-d10-a35-free"});
    ASSERT_EQ(twice.size(), 1u);
    const auto overlap = exp::case_set({"mono-d10-a35-free", "quick", "smoke"});
    ASSERT_EQ(overlap.size(), 4u);  // quick holds both smoke cases and mono-d10-a35-free
    EXPECT_EQ(overlap[0].name, "mono-d10-a35-free");
    EXPECT_EQ(exp::case_set({"full", "quick"}).size(), exp::all_cases().size());
}
