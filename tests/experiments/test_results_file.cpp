// The typed results file: what is written is what is read; a file under another case's name,
// an edited file, an older format, a partial and an unfinished file are refused with the reason.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "catalog.hpp"
#include "fidelity.hpp"
#include "io/error.hpp"
#include "io/h5.hpp"
#include "results_file.hpp"
#include "run.hpp"

using namespace bb;
namespace fs = std::filesystem;

namespace {

fs::path fresh(const std::string& tag) {
    const fs::path d = fs::temp_directory_path() / ("bb_results_file_" + tag);
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

// A baffle result with distinct values everywhere.
results::Result baffle_result() {
    results::Result r;
    r.case_name = "mono-d10-a35-baffle";
    r.fidelity = "quick";
    r.fidelity_json = R"({"name":"quick"})";
    r.parameter_key = "case=mono-d10-a35-baffle probes=test";
    r.choices_json = R"({"gate":"instant"})";
    r.numbers = {{"dt", 3.2e-5}, {"E_0", 72.5}};
    r.strings = {{"end_reason", "domain empty"}, {"machine", "test"}};
    r.series["t"] = {0.0, 0.001, 0.002};
    r.series["force/R1_total"] = {1.5, 250.25, 3.75};
    r.series["m1/u_f"] = {std::nan(""), 3.2, 3.1};
    r.summary = {{"F_R1_peak", 211.5}, {"runup_R1_max", 0.2475}, {"u_f_max", 3.2}};
    return r;
}

// Rewrites the samples of one series in place with the HDF5 C API (as an editor would).
void edit_series(const std::string& path, const char* name, std::vector<double> v) {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hid_t ds = H5Dopen2(f, name, H5P_DEFAULT);
    ASSERT_GE(ds, 0);
    EXPECT_GE(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0);
    H5Dclose(ds);
    H5Fclose(f);
}

}  // namespace

TEST(ResultsFile, WhatIsWrittenIsRead) {
    const fs::path d = fresh("roundtrip");
    const results::Result w = baffle_result();
    const std::string path = results::path_for(d.string(), w.case_name);
    results::write(path, w);
    EXPECT_FALSE(fs::exists(path + ".part"));  // written atomically
    const results::Opened r = results::open(path);
    ASSERT_TRUE(r.ok()) << r.detail;
    const results::Result& h = r.file->header();
    EXPECT_EQ(h.case_name, w.case_name);
    EXPECT_EQ(h.parameter_key, w.parameter_key);
    EXPECT_EQ(h.choices_json, w.choices_json);
    EXPECT_EQ(h.fidelity_json, w.fidelity_json);
    EXPECT_EQ(h.numbers, w.numbers);
    EXPECT_EQ(h.strings, w.strings);
    EXPECT_EQ(h.summary, w.summary);
    EXPECT_EQ(r.file->spec().name, w.case_name);
    ASSERT_TRUE(r.file->series("force/R1_total"));
    EXPECT_EQ(*r.file->series("force/R1_total"), w.series.at("force/R1_total"));
    EXPECT_TRUE(std::isnan(r.file->series("m1/u_f")->at(0)));
    EXPECT_EQ(r.file->series("runup/R1"), nullptr);  // not written
    EXPECT_EQ(r.file->metric("F_R1_peak"), 211.5);   // as stored, not recomputed
    EXPECT_EQ(r.file->attr("E_0"), 72.5);
}

TEST(ResultsFile, ABaffleResultRenamedToItsFreeTwinIsRefused) {
    // Today's bug: the report took such a file as the free flow (u_f 3.2, h_f 0.248).
    const fs::path d = fresh("renamed");
    const results::Result w = baffle_result();
    const std::string baffle = results::path_for(d.string(), w.case_name);
    const std::string free = results::path_for(d.string(), "mono-d10-a35-free");
    results::write(baffle, w);
    fs::copy_file(baffle, free);
    const results::Opened r = results::open(free);
    EXPECT_EQ(r.state, results::State::wrong_case);
    EXPECT_NE(r.detail.find("mono-d10-a35-baffle"), std::string::npos) << r.detail;
    EXPECT_FALSE(r.file);
    // Asked for by its case, the original still opens.
    EXPECT_TRUE(results::open(baffle, w.case_name).ok());
    EXPECT_EQ(results::open(baffle, "mono-d10-a35-free").state, results::State::wrong_case);
}

TEST(ResultsFile, AnEditedValueBreaksTheChecksum) {
    const fs::path d = fresh("edited");
    const results::Result w = baffle_result();
    const std::string path = results::path_for(d.string(), w.case_name);
    results::write(path, w);
    edit_series(path, "/timeseries/force/R1_total", {1.5, 260.25, 3.75});
    const results::Opened r = results::open(path);
    EXPECT_EQ(r.state, results::State::corrupt);
    EXPECT_NE(r.detail.find("checksum"), std::string::npos) << r.detail;
}

TEST(ResultsFile, OlderFormatsPartialAndUnfinishedFilesAreRefused) {
    const fs::path d = fresh("states");
    const std::string missing = results::path_for(d.string(), "mono-d7-a25-free");
    EXPECT_EQ(results::open(missing).state, results::State::missing);
    {
        h5::File f = h5::File::create(missing + ".part");
        f.attr("complete", 0LL);
    }
    EXPECT_EQ(results::open(missing).state, results::State::partial);
    const std::string old = results::path_for(d.string(), "mono-d8-a25-free");
    {
        h5::File f = h5::File::create(old);
        f.attr("format_version", 1LL);
        f.attr("complete", 1LL);
        f.attr("case", "mono-d8-a25-free");
    }
    const results::Opened o = results::open(old);
    EXPECT_EQ(o.state, results::State::old_format);
    EXPECT_NE(o.detail.find("re-run"), std::string::npos) << o.detail;
    const std::string unfinished = results::path_for(d.string(), "mono-d8-a30-free");
    {
        h5::File f = h5::File::create(unfinished);
        f.attr("format_version", results::kFormatVersion);
        f.attr("complete", 0LL);
    }
    EXPECT_EQ(results::open(unfinished).state, results::State::incomplete);
    {
        std::FILE* f = std::fopen((d / "mono-d8-a35-free.h5").c_str(), "w");
        std::fputs("not hdf5", f);
        std::fclose(f);
    }
    EXPECT_EQ(results::open((d / "mono-d8-a35-free.h5").string()).state,
              results::State::unreadable);
}

TEST(ResultsFile, TheWriterRefusesWhatTheRegistryDoesNotKnow) {
    const fs::path d = fresh("refuse");
    results::Result w = baffle_result();
    w.series["force/R1_made_up"] = {1.0, 2.0, 3.0};
    EXPECT_THROW(results::write(results::path_for(d.string(), w.case_name), w), UserError);
    w = baffle_result();
    w.case_name = "mono-d11-a35-baffle";  // not a catalog case
    EXPECT_THROW(results::write(results::path_for(d.string(), w.case_name), w), UserError);
    w = baffle_result();
    w.numbers["case"] = 1.0;  // a reserved root attribute
    EXPECT_THROW(results::write(results::path_for(d.string(), "mono-d10-a35-baffle"), w),
                 UserError);
}

TEST(ResultsFile, AResultIsStaleWhenWhatItDependsOnChanges) {
    const fs::path d = fresh("stale");
    const exp::Case& c = exp::find_case("mono-d10-a35-baffle");
    exp::Fidelity f = exp::load_fidelity("quick");
    exp::RunRecord rec;
    rec.series = baffle_result().series;
    const std::string path = exp::result_path(d.string(), c.name);
    exp::write_results(path, c, f, rec);
    EXPECT_TRUE(exp::result_is_current(path, c, f));
    f.dt_override = 2e-5;  // another time step: the result no longer answers this run
    EXPECT_FALSE(exp::result_is_current(path, c, f));
    // Under another case's name a result is never current, whatever its key.
    const exp::Case& twin = exp::find_case(c.twin());
    fs::copy_file(path, exp::result_path(d.string(), twin.name));
    EXPECT_FALSE(exp::result_is_current(exp::result_path(d.string(), twin.name), twin,
                                        exp::load_fidelity("quick")));
}

// Issue 28, item 8: the root attributes `fidelity` and `git_revision` (printed and used by the
// report and the reference) were outside the checksum; an edit of either went unnoticed.
TEST(ResultsFile, AnEditedFidelityOrRevisionAttributeIsCorrupt) {
    const fs::path d = fresh("edited_attributes");
    for (const std::string& was :
         {std::string("fidelity-unique-28"), std::string("rev-unique-28")}) {
        SCOPED_TRACE(was);
        results::Result w = baffle_result();
        w.fidelity = "fidelity-unique-28";
        w.strings["git_revision"] = "rev-unique-28";
        const std::string path = (d / "mono-d10-a35-baffle.h5").string();
        results::write(path, w);
        ASSERT_TRUE(results::open(path).ok()) << results::open(path).detail;
        // A hand edit of the attribute's text, same length (an HDF5 string attribute in place).
        std::string bytes;
        {
            std::ifstream in(path, std::ios::binary);
            bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
        }
        const size_t at = bytes.find(was);
        ASSERT_NE(at, std::string::npos);
        ASSERT_EQ(bytes.find(was, at + 1), std::string::npos);  // the attribute only
        bytes[at + was.size() - 1] = '9';
        std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
        const results::Opened o = results::open(path);
        EXPECT_EQ(o.state, results::State::corrupt) << o.detail;
        EXPECT_NE(o.detail.find("attributes"), std::string::npos) << o.detail;
    }
    fs::remove_all(d);
}
