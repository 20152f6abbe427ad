// Outputs of the experiments stage under a full disk (issue 28, item 1): the XDMF beside a result
// and the caches of a results folder go through the one checked atomic writer (io/atomic_write),
// so a write that cannot reach the disk is refused with its reason, the previous file stays byte
// for byte and no temporary file is left.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "../limited_disk.hpp"
#include "approach.hpp"
#include "resume.hpp"
#include "run.hpp"
#include "scratch.hpp"
#include "smoke_runs.hpp"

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

// Item 3: a checkpoint or a shared approach is an optimisation. One that cannot be written (a full
// disk) used to kill the run and leave its temporary file, one more with every rerun; now the run
// warns once for each, leaves no temporary file and goes on.
TEST(OutputWrites, ACheckpointOrApproachThatCannotBeWrittenWarnsOnceAndTheRunGoesOn) {
    const fs::path dir = scratch_dir("checkpoint_full");
    const fs::path cache = dir / "cache";
    const Case& c = find_case("mono-d10-a35-free");
    // With room: the packing is settled and cached, and one checkpoint shows its size.
    RunOptions warm = smoke_options(dir / "warm", cache);
    warm.halt_after_checkpoint_at = 0.05;
    run_case(c, warm);
    const auto checkpoint = fs::file_size(resume_path(warm.out_dir, c));
    ASSERT_GT(checkpoint, 20000u);
    // Then a run that checkpoints at every sample and saves its approach (at ~0.78 s) on a disk
    // with room for half a checkpoint; it stops after the checkpoint at 0.8 s (tests only).
    RunOptions o = smoke_options(dir / "out", cache);
    o.checkpoint_interval = 1e-9;
    o.halt_after_checkpoint_at = 0.8;
    fs::create_directories(o.out_dir);
    const fs::path log = dir / "stdout";
    EXPECT_EQ(in_full_disk_child([&] { run_case(c, o); }, checkpoint / 2, {}, log.string()), kWrote)
        << read_all(log);
    const std::string out = read_all(log);
    const auto count = [&](const std::string& s) {
        size_t n = 0;
        for (size_t at = out.find(s); at != std::string::npos; at = out.find(s, at + 1)) ++n;
        return n;
    };
    EXPECT_EQ(count("warning: cannot write the run checkpoint"), 1u) << out;
    EXPECT_EQ(count("File too large"), 2u) << out;
    EXPECT_EQ(count("warning: cannot write the shared approach"), 1u) << out;
    for (const std::string& name : names_in(o.out_dir))  // the run's lock file stays, as always
        EXPECT_EQ(name, c.name + ".h5.lock") << "left behind";
    fs::remove_all(dir);
}
