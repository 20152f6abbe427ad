// The caches of a results folder carry the results file's checksum rule (issue 28, item 4): one
// sphere's radius changed by 1 % in an .approach file moved a baffle twin's F_R1 by +6.8 % with
// nothing in the log, and an edited .resume was resumed silently. Any changed byte now makes the
// file "unreadable (its data do not match its checksum ...)", and the run starts from the release.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "approach.hpp"
#include "resume.hpp"
#include "scratch.hpp"

namespace fs = std::filesystem;
using namespace bb;
using namespace bb::exp;
using namespace bb::test;

namespace {

// Changes the byte of `path` at the first occurrence of `marker` (as an edit of one value would).
void edit_byte(const fs::path& path, const std::string& marker) {
    std::string bytes = read_all(path);
    const size_t at = bytes.find(marker);
    ASSERT_NE(at, std::string::npos);
    bytes[at] ^= 0x01;
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

}  // namespace

TEST(CacheChecksum, AnEditedApproachIsNotUsed) {
    const fs::path dir = scratch_dir("approach_checksum");
    const std::string path = (dir / "mono-d10-a35.approach").string();
    Approach a;
    a.key = "pair=mono-d10-a35 probes=3";
    a.revision = "abc";
    a.engine_state = "state: radius 0.00500000";
    write_approach(path, a);
    std::string why;
    ASSERT_TRUE(read_approach(path, a.key, why)) << why;
    edit_byte(path, "radius 0.005");
    EXPECT_FALSE(read_approach(path, a.key, why)) << "an edited approach was used";
    EXPECT_NE(why.find("unreadable (its data do not match its checksum"), std::string::npos) << why;
    fs::remove_all(dir);
}

TEST(CacheChecksum, AnEditedOrFlippedCheckpointIsNotResumed) {
    const fs::path dir = scratch_dir("resume_checksum");
    const std::string path = (dir / "mono-d10-a35-free.resume").string();
    RunCheckpoint k;
    k.key = "case=mono-d10-a35-free probes=3";
    k.revision = "abc";
    k.t = 0.5;
    k.engine_state = "state: radius 0.00500000";
    k.probes_state = "probes";
    for (const std::string& marker : {std::string("radius 0.005"), std::string("probes")}) {
        SCOPED_TRACE(marker);
        write_checkpoint(path, k);
        std::string why;
        ASSERT_TRUE(read_checkpoint(path, k.key, k.revision, why)) << why;
        edit_byte(path, marker);
        EXPECT_FALSE(read_checkpoint(path, k.key, k.revision, why)) << "an edited checkpoint";
        EXPECT_NE(why.find("unreadable (its data do not match its checksum"), std::string::npos)
            << why;
    }
    // A flipped byte in a number of the header (the time of the save) as much.
    write_checkpoint(path, k);
    std::string bytes = read_all(path);
    const double t = 0.5;
    const size_t at = bytes.find(std::string(reinterpret_cast<const char*>(&t), sizeof t));
    ASSERT_NE(at, std::string::npos);
    bytes[at + 7] ^= 0x10;
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
    std::string why;
    EXPECT_FALSE(read_checkpoint(path, k.key, k.revision, why));
    EXPECT_NE(why.find("checksum"), std::string::npos) << why;
    fs::remove_all(dir);
}
