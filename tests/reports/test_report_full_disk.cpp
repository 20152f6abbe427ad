// `report` on a full disk (issue 28, item 1): report.md, index.html and diff.json go through the
// one checked atomic writer, so a report that cannot be written whole is refused with the
// system's reason and the previous report stays byte for byte, with no temporary file beside it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "../limited_disk.hpp"
#include "fixture.hpp"
#include "report.hpp"

namespace {

std::string bytes_of(const std::filesystem::path& p) {
    std::ifstream f(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST(ReportFullDisk, APreviousReportIsKeptByteForByteAndNoTemporaryIsLeft) {
    using namespace bbtest_disk;
    const auto root = bbtest::fresh_dir("full_disk");
    const auto ref = bbtest::make_reference(root);
    const auto res = root / "results";
    bbtest::make_results(res);
    bb::report::Options o;
    o.results_dir = res.string();
    o.out_dir = (root / "out").string();
    o.reference_dir = ref.string();
    o.plots = false;
    o.committed_tradeoff_dir = (root / "no-committed-tradeoff").string();
    testing::internal::CaptureStdout();
    bb::report::run(o);
    testing::internal::GetCapturedStdout();
    const auto out = root / "out";
    std::map<std::string, std::string> good;
    for (const char* f : {"report.md", "index.html", "diff.json"}) good[f] = bytes_of(out / f);
    const auto names = names_in(out);
    // Limits below each file's size (the report is rendered from the same inputs, so a write
    // that went through would leave the same bytes). A file-size limit stops the first file that
    // outgrows it, diff.json here (the largest, written first); scripts/reliability_e2e.sh fills a
    // real tmpfs between the files.
    for (const auto& [name, bytes] : good) {
        ASSERT_GT(bytes.size(), 8192u) << name;
        const auto limit = static_cast<rlim_t>(bytes.size() - 1);
        SCOPED_TRACE(name + " limit " + std::to_string(limit));
        EXPECT_EQ(in_full_disk_child([&] { bb::report::run(o); }, limit,
                                     {"File too large", "previous file is kept"}),
                  kRefused);
        for (const auto& [n, b] : good) EXPECT_EQ(bytes_of(out / n), b) << n << " was replaced";
        EXPECT_EQ(names_in(out), names) << "a temporary file was left";
    }
    std::filesystem::remove_all(root);
}
