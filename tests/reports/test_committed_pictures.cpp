// The committed reference is readable where users open it: every file reports/reference/report.md
// links (its pictures under plots/) is committed, the folder stays small, and every picture it
// links, opened in headless Chromium, decodes (no broken image). Checked first on a hand-made
// report with one good picture, one missing and one that is not a picture.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "chromium.hpp"

namespace fs = std::filesystem;

namespace {

// The relative targets of every Markdown link and image in `md` ("](target)"), without anchors;
// web addresses and in-page anchors are not files.
std::vector<std::string> local_links(const std::string& md) {
    std::vector<std::string> out;
    static const std::regex link(R"(\]\(([^)\s]+)\))");
    for (auto it = std::sregex_iterator(md.begin(), md.end(), link); it != std::sregex_iterator();
         ++it) {
        std::string t = (*it)[1].str();
        if (t.empty() || t[0] == '#' || t.find("://") != std::string::npos ||
            t.rfind("mailto:", 0) == 0)
            continue;
        if (const auto hash = t.find('#'); hash != std::string::npos) t = t.substr(0, hash);
        out.push_back(t);
    }
    return out;
}

std::vector<std::string> image_links(const std::string& md) {
    std::vector<std::string> out;
    static const std::regex img(R"(!\[[^\]]*\]\(([^)\s]+)\))");
    for (auto it = std::sregex_iterator(md.begin(), md.end(), img); it != std::sregex_iterator();
         ++it)
        out.push_back((*it)[1].str());
    return out;
}

std::vector<std::string> broken_html_images(const fs::path& html, const fs::path& scratch);

// The images of `md_file` (its links relative to its folder) that headless Chromium cannot
// decode: one page holding them all, judged as any HTML page is. Empty when every image decodes.
std::vector<std::string> broken_images(const fs::path& md_file, const fs::path& scratch) {
    const std::vector<std::string> imgs = image_links(bbtest::slurp(md_file));
    if (imgs.empty()) return {};
    fs::create_directories(scratch);
    const fs::path page = scratch / "images.html";
    {
        std::ofstream h(page);
        h << "<!doctype html><html><body>\n";
        for (const std::string& im : imgs)
            h << "<img src='file://" << fs::absolute(md_file.parent_path() / im).string() << "'>\n";
        h << "</body></html>\n";
    }
    std::vector<std::string> broken;
    for (const std::string& k : broken_html_images(page, scratch / "page")) {
        if (k.rfind("image ", 0) != 0) return {k};  // Chromium failed: say so
        broken.push_back(imgs[std::stoul(k.substr(6))]);
    }
    return broken;
}

fs::path scratch(const char* name) {
    return fs::temp_directory_path() / (std::string(name) + "_" + std::to_string(::getpid()));
}

// A 1 x 1 PNG (one white pixel), written byte for byte.
void write_png(const fs::path& p) {
    static const unsigned char png[] = {
        0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48,
        0x44, 0x52, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x01, 0x08, 0x02, 0x00, 0x00,
        0x00, 0x90, 0x77, 0x53, 0xde, 0x00, 0x00, 0x00, 0x0c, 0x49, 0x44, 0x41, 0x54, 0x08,
        0xd7, 0x63, 0xf8, 0xff, 0xff, 0x3f, 0x00, 0x05, 0xfe, 0x02, 0xfe, 0xdc, 0xcc, 0x59,
        0xe7, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82};
    std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(png), sizeof png);
}

}  // namespace

TEST(CommittedPictures, LinkAndImageParsingOnAHandMadeReport) {
    const std::string md =
        "# r\n![Parity](plots/parity.png)\n\nsee [the fit](fit.json#psi) and "
        "[a paper](https://doi.org/x) and [below](#tables)\n![Fig. 4](plots/fig4.png)\n";
    EXPECT_EQ(local_links(md),
              (std::vector<std::string>{"plots/parity.png", "fit.json", "plots/fig4.png"}));
    EXPECT_EQ(image_links(md), (std::vector<std::string>{"plots/parity.png", "plots/fig4.png"}));
}

TEST(CommittedPictures, ABrokenOrMissingPictureIsFound) {
    if (!bbtest::chromium_available()) GTEST_SKIP() << "no /usr/bin/chromium";
    const fs::path dir = scratch("bb_pictures_fixture");
    fs::create_directories(dir / "plots");
    write_png(dir / "plots" / "good.png");
    std::ofstream(dir / "plots" / "text.png") << "not a picture\n";
    std::ofstream(dir / "report.md") << "![a](plots/good.png)\n![b](plots/missing.png)\n"
                                        "![c](plots/text.png)\n";
    EXPECT_EQ(broken_images(dir / "report.md", dir / "chromium"),
              (std::vector<std::string>{"plots/missing.png", "plots/text.png"}));
    fs::remove_all(dir);
}

// Every file report.md links is in the source tree and, in a git checkout, tracked by git (a
// picture drawn here but not added would pass on this machine and break on the repository page).
TEST(CommittedPictures, EveryLinkOfTheCommittedReportIsACommittedFile) {
    const fs::path ref = fs::path(BB_SOURCE_DIR) / "reports" / "reference";
    const std::string md = bbtest::slurp(ref / "report.md");
    ASSERT_FALSE(md.empty());
    const bool git = std::system(("git -C '" + ref.string() +
                                  "' rev-parse --is-inside-work-tree >/dev/null 2>&1")
                                     .c_str()) == 0;
    std::set<std::string> tracked;
    if (git) {
        FILE* p = popen(("git -C '" + ref.string() + "' ls-files").c_str(), "r");
        ASSERT_NE(p, nullptr);
        char line[4096];
        while (fgets(line, sizeof line, p)) {
            std::string s = line;
            while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
            tracked.insert(s);
        }
        pclose(p);
    }
    for (const std::string& l : local_links(md)) {
        EXPECT_TRUE(fs::exists(ref / l)) << "report.md links " << l << ", which is not there";
        if (git) {
            EXPECT_TRUE(tracked.count(l)) << "report.md links " << l << ", not committed";
        }
    }
    // The folder stays small enough to browse and clone: under 5 MB.
    std::uintmax_t bytes = 0;
    for (const auto& e : fs::recursive_directory_iterator(ref))
        if (e.is_regular_file()) bytes += e.file_size();
    EXPECT_LT(bytes, 5u << 20) << "reports/reference/ holds " << bytes << " bytes";
}

namespace {

// The images of an HTML page that do not decode, as "image <k>" (k in document order): the page
// copied with a script that writes every image's natural width into the DOM once it has loaded.
std::vector<std::string> broken_html_images(const fs::path& html, const fs::path& scratch) {
    std::string page = bbtest::slurp(html);
    const auto body = page.rfind("</body>");
    const std::string script =
        "<pre id='bb_out'></pre><script>window.addEventListener('load', () => {"
        "let s = ''; document.querySelectorAll('img').forEach((im, k) => {"
        "if (im.naturalWidth === 0) s += k + ';'; });"
        "document.getElementById('bb_out').textContent = 'BROKEN:' + s + ':END'; });</script>";
    page.insert(body == std::string::npos ? page.size() : body, script);
    fs::create_directories(scratch);
    std::ofstream(scratch / "index.html") << page;
    const fs::path dom = scratch / "dom.html";
    if (!bbtest::chromium(scratch / "index.html", scratch / "profile",
                          "--virtual-time-budget=10000 --dump-dom", dom))
        return {"chromium failed on " + html.string()};
    const std::string d = bbtest::slurp(dom);
    const auto a = d.find("BROKEN:"), b = d.find(":END");
    if (a == std::string::npos || b == std::string::npos) return {"no result in the DOM"};
    std::vector<std::string> out;
    std::stringstream ks(d.substr(a + 7, b - a - 7));
    for (std::string k; std::getline(ks, k, ';');) out.push_back("image " + k);
    return out;
}

}  // namespace

TEST(CommittedPictures, EveryPictureOfTheCommittedReportRenders) {
    if (!bbtest::chromium_available()) GTEST_SKIP() << "no /usr/bin/chromium";
    const fs::path ref = fs::path(BB_SOURCE_DIR) / "reports" / "reference";
    const fs::path dir = scratch("bb_pictures_committed");
    EXPECT_EQ(broken_images(ref / "report.md", dir / "md"), std::vector<std::string>{});
    if (fs::exists(ref / "index.html")) {
        EXPECT_EQ(broken_html_images(ref / "index.html", dir / "html"), std::vector<std::string>{});
    }
    fs::remove_all(dir);
}

TEST(CommittedPictures, ABrokenImageOfAnHtmlPageIsFound) {
    if (!bbtest::chromium_available()) GTEST_SKIP() << "no /usr/bin/chromium";
    const fs::path dir = scratch("bb_pictures_html");
    fs::create_directories(dir);
    std::ofstream(dir / "page.html")
        << "<html><body><img src='data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAIAAAC"
           "Qd1PeAAAADElEQVQI12P4//8/AAX+Av7czFnnAAAAAElFTkSuQmCC'>"
           "<img src='data:image/png;base64,bm90IGEgcGljdHVyZQ=='></body></html>";
    EXPECT_EQ(broken_html_images(dir / "page.html", dir / "s"),
              std::vector<std::string>{"image 1"});
    fs::remove_all(dir);
}
