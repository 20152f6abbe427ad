// Outputs of the experiments stage under a full disk (issue 28, item 1): the XDMF beside a result
// and the caches of a results folder go through the one checked atomic writer (io/atomic_write),
// so a write that cannot reach the disk is refused with its reason, the previous file stays byte
// for byte and no temporary file is left.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "../limited_disk.hpp"
#include "approach.hpp"
#include "run.hpp"
#include "scratch.hpp"

namespace fs = std::filesystem;
using namespace bb;
using namespace bb::exp;
using namespace bb::test;
using namespace bbtest_disk;

namespace {

// A record with `k` snapshots: an XDMF of about 1 kB per snapshot.
RunRecord with_snapshots(int k) {
    RunRecord r;
    for (int i = 0; i < k; ++i) {
        r.snapshot_t.push_back(0.01 * i);
        r.snapshots.push_back(std::vector<double>(7 * 100, 0.0));
    }
    return r;
}

}  // namespace

TEST(OutputWrites, AnXdmfOnAFullDiskKeepsThePreviousOneAndLeavesNoTemporary) {
    const fs::path dir = scratch_dir("xdmf_full");
    const std::string h5 = (dir / "mono-d10-a35-free.h5").string();
    write_xdmf(h5, with_snapshots(50));
    const fs::path xdmf = dir / "mono-d10-a35-free.xdmf";
    const std::string good = read_all(xdmf);
    ASSERT_GT(good.size(), 20000u);
    for (const rlim_t limit : {rlim_t{0}, rlim_t{4096}, rlim_t{good.size() - 100}}) {
        SCOPED_TRACE("limit " + std::to_string(limit));
        EXPECT_EQ(in_full_disk_child([&] { write_xdmf(h5, with_snapshots(60)); }, limit,
                                     {xdmf.string(), "File too large", "previous file is kept"}),
                  kRefused);
        EXPECT_EQ(read_all(xdmf), good) << "the previous XDMF was replaced";
        EXPECT_EQ(names_in(dir), std::set<std::string>{xdmf.filename().string()});
    }
    fs::remove_all(dir);
}

TEST(OutputWrites, AnApproachOnAFullDiskIsRefusedWithItsReasonAndLeavesNoTemporary) {
    const fs::path dir = scratch_dir("approach_full");
    const std::string path = (dir / "mono-d10-a35.approach").string();
    Approach a;
    a.key = "pair=mono-d10-a35";
    a.engine_state = std::string(200000, 's');
    EXPECT_EQ(in_full_disk_child([&] { write_approach(path, a); }, 65536,
                                 {path, "File too large", "no file was written"}),
              kRefused);
    EXPECT_TRUE(names_in(dir).empty()) << "a temporary file was left: " << *names_in(dir).begin();
    fs::remove_all(dir);
}

