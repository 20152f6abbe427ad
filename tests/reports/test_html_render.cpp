// The HTML report renders in headless Chromium with every image an embedded PNG.
// Skipped when /usr/bin/chromium is absent (Debian: apt-get install chromium).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "fixture.hpp"
#include "report.hpp"

namespace {

std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::string unbase64(const std::string& s) {
    std::string out;
    int val = 0, bits = -8;
    for (char c : s) {
        int d;
        if (c >= 'A' && c <= 'Z')
            d = c - 'A';
        else if (c >= 'a' && c <= 'z')
            d = c - 'a' + 26;
        else if (c >= '0' && c <= '9')
            d = c - '0' + 52;
        else if (c == '+')
            d = 62;
        else if (c == '/')
            d = 63;
        else
            break;  // '=' padding or end
        val = (val << 6) + d;
        bits += 6;
        if (bits >= 0) {
            out.push_back(char((val >> bits) & 0xFF));
            bits -= 8;
        }
    }
    return out;
}

bool plotting_available() {
    const char* env = std::getenv("BB_PYTHON");
    std::string py = env && *env                                   ? env
                     : std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3"
                                                                   : "python3";
    return std::system(("'" + py + "' -c 'import matplotlib, h5py' >/dev/null 2>&1").c_str()) == 0;
}

TEST(ReportHtml, RendersInHeadlessChromiumWithEmbeddedPngs) {
    if (!std::filesystem::exists("/usr/bin/chromium")) GTEST_SKIP() << "/usr/bin/chromium absent";
    if (!plotting_available()) GTEST_SKIP() << "python3 with matplotlib + h5py absent";
    auto root = bbtest::fresh_dir("html");
    auto ref = bbtest::make_reference(root);
    bbtest::make_results(root / "results", true);
    bbtest::write_text(root / "results" / "fit.json",
                       R"({"source":"results","psi_e":{"coefficients":{"a":0.12,"b":0.03},)"
                       R"("std_errors":{"a":0.01,"b":0.002},"published":{"a":0.116,"b":0.0281}}})");
    bbtest::write_tradeoff(root / "results" / "tradeoff" / "mono-d10-a35-baffle" / "tradeoff.json",
                           "mono-d10-a35-baffle");
    bb::report::Options o;
    o.results_dir = (root / "results").string();
    o.out_dir = (root / "out").string();
    o.reference_dir = ref.string();
    o.committed_tradeoff_dir = (root / "no-committed-tradeoff").string();
    const auto outcome = bb::report::run(o);
    ASSERT_TRUE(outcome.plots_available);

    const std::string html = slurp(outcome.index_html);
    EXPECT_NE(html.find("Eq. 19 (Psi_e)"), std::string::npos) << "fit section missing";
    EXPECT_EQ(html.find("src=\"plots/"), std::string::npos) << "images must be embedded";

    auto profile = root / "chromium-profile";
    std::filesystem::create_directories(profile);
    const auto dom_path = root / "dom.html";
    const std::string cmd =
        "timeout 60 /usr/bin/chromium --headless --no-sandbox --disable-gpu --disable-quic "
        "--no-first-run --disable-background-networking --disable-component-update "
        "--disable-sync --user-data-dir='" +
        profile.string() + "' --dump-dom 'file://" +
        std::filesystem::absolute(outcome.index_html).string() + "' > '" + dom_path.string() +
        "' 2>/dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    const std::string dom = slurp(dom_path);
    ASSERT_NE(dom.find("id=\"summary\""), std::string::npos) << "DOM not rendered";

    // Plain string scanning: std::regex recurses per character and overflows on base64.
    int images = 0;
    for (size_t pos = dom.find("<img"); pos != std::string::npos; pos = dom.find("<img", pos + 4)) {
        ++images;
        const size_t close = dom.find('>', pos);
        ASSERT_NE(close, std::string::npos);
        const std::string tag = dom.substr(pos, close - pos);
        const size_t at = tag.find("src=\"");
        ASSERT_NE(at, std::string::npos) << tag.substr(0, 80);
        const size_t stop = tag.find('"', at + 5);
        ASSERT_NE(stop, std::string::npos);
        const std::string s = tag.substr(at + 5, stop - at - 5);
        const std::string prefix = "data:image/png;base64,";
        ASSERT_EQ(s.rfind(prefix, 0), 0u) << s.substr(0, 60);
        const std::string bytes = unbase64(s.substr(prefix.size()));
        ASSERT_GT(bytes.size(), 8u);
        EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    }
    // The fixture has data for all eight figures (2, 4, 5, 6, 8, 13, 15, 16) and one trade study.
    EXPECT_EQ(images, 9);
    // The Pareto plot sits in the trade-study section, after the case's table.
    const size_t pareto = dom.find("<img alt=\"Pareto plot, mono-d10-a35-baffle");
    ASSERT_NE(pareto, std::string::npos);
    EXPECT_GT(pareto, dom.find("id=\"tradeoff-mono-d10-a35-baffle\""));
    EXPECT_LT(pareto, dom.find("<h2>Fit (Eqs. 19–21)</h2>"));
}

}  // namespace
