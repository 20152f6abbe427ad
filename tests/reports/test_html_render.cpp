// The HTML report renders in headless Chromium with every image an embedded PNG.
// Skipped when /usr/bin/chromium is absent (Debian: apt-get install chromium).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "chromium.hpp"
#include "fixture.hpp"
#include "report.hpp"

namespace {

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

TEST(ReportHtml, RendersInHeadlessChromiumWithEmbeddedPngs) {
    if (!bbtest::chromium_available()) GTEST_SKIP() << "/usr/bin/chromium absent";
    if (!bbtest::plotting_available()) GTEST_SKIP() << "python3 with matplotlib + h5py absent";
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

    const std::string html = bbtest::slurp(outcome.index_html);
    EXPECT_NE(html.find("Eq. 19 (Psi_e)"), std::string::npos) << "fit section missing";
    EXPECT_EQ(html.find("src=\"plots/"), std::string::npos) << "images must be embedded";

    const auto dom_path = root / "dom.html";
    ASSERT_TRUE(
        bbtest::chromium(outcome.index_html, root / "chromium-profile", "--dump-dom", dom_path));
    const std::string dom = bbtest::slurp(dom_path);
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
    // The fixture has data for the parity plot, all ten figures (2, 3, 4, 5, 6, 7, 8, 13, 15,
    // 16) and one trade study.
    EXPECT_EQ(images, 12);
    // Each figure stands beside the claims whose source names it: C3 ("Fig. 3b") by Fig. 3,
    // C7 ("Fig. 5") by Fig. 5, and not the other way round.
    auto block = [&](const std::string& id) {
        const size_t a = dom.find("id=\"plot-" + id + "\"");
        return a == std::string::npos ? std::string() : dom.substr(a, dom.find("</table>", a) - a);
    };
    EXPECT_NE(block("fig3").find(">C3</a>"), std::string::npos);
    EXPECT_EQ(block("fig3").find(">C7</a>"), std::string::npos);
    EXPECT_NE(block("fig5").find(">C7</a>"), std::string::npos);
    EXPECT_EQ(block("fig5").find(">C3</a>"), std::string::npos);
    // The Pareto plot sits in the trade-study section, after the case's table.
    const size_t pareto = dom.find("<img alt=\"Pareto plot, mono-d10-a35-baffle");
    ASSERT_NE(pareto, std::string::npos);
    EXPECT_GT(pareto, dom.find("id=\"tradeoff-mono-d10-a35-baffle\""));
    EXPECT_LT(pareto, dom.find("<h2>Fit (Eqs. 19–21)</h2>"));
}

}  // namespace
