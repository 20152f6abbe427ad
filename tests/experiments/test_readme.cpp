// experiments/README.md carries the registry's probe and metric tables between its markers: they
// must be what `bafflebench metrics --markdown` prints now (a changed definition, unit or feed
// must show in the README too).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "reference_tables.hpp"
#include "registry.hpp"

TEST(Readme, RegistryTablesAreCurrent) {
    const std::string path = std::string(BB_SOURCE_DIR) + "/experiments/README.md";
    std::ifstream in(path);
    ASSERT_TRUE(in) << path;
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    const std::string begin = "<!-- registry:begin -->\n", end = "<!-- registry:end -->";
    const auto a = text.find(begin), b = text.find(end);
    ASSERT_NE(a, std::string::npos) << "no registry:begin marker in " << path;
    ASSERT_NE(b, std::string::npos) << "no registry:end marker in " << path;
    const std::string have = text.substr(a + begin.size(), b - a - begin.size());
    const std::string want = bb::metrics::registry_markdown(bb::ref::reference_dir());
    // The first line that differs, not the whole tables.
    std::istringstream h(have), w(want);
    std::string lh, lw;
    int line = 0;
    while (std::getline(w, lw)) {
        ++line;
        if (!std::getline(h, lh) || lh != lw) break;
        lw.clear();
    }
    EXPECT_TRUE(have == want) << "experiments/README.md's registry tables are stale (table line "
                              << line << ": want\n"
                              << lw << "\nhave\n"
                              << lh
                              << "): replace the lines between its markers by `bafflebench "
                                 "metrics --markdown`";
}
