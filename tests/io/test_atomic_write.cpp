// Output files under a full disk (issue 28, item 1): every text or binary output goes through one
// checked atomic writer. A write that cannot reach the disk is refused with the file, the step and
// the system's reason, keeps the previous file byte for byte and leaves no temporary file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "../limited_disk.hpp"
#include "io/atomic_write.hpp"
#include "io/error.hpp"
#include "io/json.hpp"

namespace fs = std::filesystem;
using namespace bb;
using namespace bbtest_disk;

namespace {

fs::path scratch(const std::string& name) {
    const fs::path d =
        fs::temp_directory_path() / ("bb_atomic_" + name + "_" + std::to_string(getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

std::string bytes_of(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// A fit.json- or diff.json-like value of about 200 kB; `v` tells one version from another.
json::Value big_value(double v) {
    json::Array rows;
    for (int i = 0; i < 4000; ++i) {
        json::Value row;
        row["key"] = "row " + std::to_string(i);
        row["value"] = v + i;
        rows.push_back(std::move(row));
    }
    json::Value all;
    all["rows"] = std::move(rows);
    return all;
}

}  // namespace

TEST(AtomicWrite, AJsonWriteOnAFullDiskKeepsThePreviousFileAndLeavesNoTemporary) {
    const fs::path dir = scratch("json");
    const fs::path path = dir / "diff.json";
    json::write_file(path.string(), big_value(1));
    const std::string good = bytes_of(path);
    ASSERT_GT(good.size(), 100000u);
    for (const rlim_t limit : {rlim_t{0}, rlim_t{4096}, rlim_t{good.size() / 2}}) {
        SCOPED_TRACE("limit " + std::to_string(limit));
        const int rc =
            in_full_disk_child([&] { json::write_file(path.string(), big_value(2)); }, limit,
                               {path.string(), "File too large", "previous file is kept"});
        EXPECT_EQ(rc, kRefused) << "2: refused, naming the file, the reason and the old file";
        EXPECT_EQ(bytes_of(path), good) << "the previous file was replaced";
        EXPECT_EQ(names_in(dir), std::set<std::string>{"diff.json"}) << "a temporary file was left";
    }
    // Without a previous file the message says none was written, and none is.
    const fs::path fresh = dir / "fit.json";
    EXPECT_EQ(in_full_disk_child([&] { json::write_file(fresh.string(), big_value(3)); }, 4096,
                                 {"no file was written", "File too large"}),
              kRefused);
    EXPECT_EQ(names_in(dir), std::set<std::string>{"diff.json"});
    // With room, the same write succeeds.
    EXPECT_EQ(in_full_disk_child([&] { json::write_file(path.string(), big_value(2)); },
                                 good.size() + 1000, {}),
              kWrote);
    EXPECT_EQ(json::parse_file(path.string()).at("rows").array().at(0).at("value").number(), 2.0);
    fs::remove_all(dir);
}

// The writer itself (new with item 1): binary bytes as given, a script's mode, and a folder that
// is not there named with the system's reason.
TEST(AtomicWrite, WritesBytesAsGivenAndNamesAMissingFolder) {
    const fs::path dir = scratch("direct");
    const std::string bytes("a\0b\nc", 5);
    io::write_file_atomically((dir / "cache.bin").string(), bytes, "the cache");
    EXPECT_EQ(bytes_of(dir / "cache.bin"), bytes);
    io::write_file_atomically((dir / "job.sh").string(), "#!/bin/sh\n", "", 0777);
    EXPECT_NE(fs::status(dir / "job.sh").permissions() & fs::perms::owner_exec, fs::perms::none);
    const std::string where = (dir / "none" / "x.json").string();
    std::string m;
    try {
        io::write_file_atomically(where, "{}", "the fit");
    } catch (const UserError& e) {
        m = e.what();
    }
    EXPECT_NE(m.find("cannot write the fit '" + where + "'"), std::string::npos) << m;
    EXPECT_NE(m.find("(No such file or directory); no file was written"), std::string::npos) << m;
    EXPECT_EQ(names_in(dir), (std::set<std::string>{"cache.bin", "job.sh"}));
    fs::remove_all(dir);
}
