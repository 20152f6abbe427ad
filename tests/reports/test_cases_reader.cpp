// The report's facade over the metrics layer (reports/cases.cpp, case_metric): a renamed file
// is refused, and every metric is the registry's (one phi_f for alpha_dyn, the home variant).
#include <gtest/gtest.h>

#include <filesystem>

#include "report.hpp"
#include "results_file.hpp"

namespace fs = std::filesystem;

namespace {

fs::path fresh(const std::string& tag) {
    const fs::path d = fs::temp_directory_path() / ("bb_cases_reader_" + tag);
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

void write(const fs::path& dir, const std::string& name, std::map<std::string, double> summary) {
    bb::results::Result r;
    r.case_name = name;
    r.fidelity = "quick";
    r.summary = std::move(summary);
    bb::results::write(bb::results::path_for(dir.string(), name), r);
}

}  // namespace

TEST(CasesReader, ABaffleResultUnderTheFreeNameIsNotAFreeFlow) {
    const fs::path d = fresh("renamed");
    write(d, "mono-d10-a35-baffle", {{"u_f_max", 3.2}, {"h_f_max", 0.248}, {"F_R1_peak", 200.0}});
    fs::copy_file(d / "mono-d10-a35-baffle.h5", d / "mono-d10-a35-free.h5");
    const auto free = bb::report::read_case(d.string(), "mono-d10-a35-free");
    EXPECT_EQ(free.state, "wrong case");
    EXPECT_FALSE(free.ok());
    EXPECT_FALSE(free.get("u_f_max"));
    std::map<std::string, bb::report::CaseData> cases;
    for (const char* n : {"mono-d10-a35-baffle", "mono-d10-a35-free"})
        cases[n] = bb::report::read_case(d.string(), n);
    // u_f_max belongs to the free case (Table 3): the baffle run's own M1 is never taken for it.
    EXPECT_FALSE(bb::report::case_metric("u_f_max", "mono-d10-a35-baffle", cases));
    EXPECT_EQ(*bb::report::case_metric("F_R1_peak", "mono-d10-a35-free", cases), 200.0);
}

TEST(CasesReader, AlphaDynUsesTheFreeTwinsMaximumDensityInEveryPath) {
    const fs::path d = fresh("alpha");
    write(d, "mono-d10-a35-baffle", {{"F_R1_peak", 213.8}});
    write(d, "mono-d10-a35-free",
          {{"u_f_max", 3.78}, {"h_f_max", 0.05}, {"phi_f_max", 0.52}, {"phi_f_at_max", 0.47}});
    std::map<std::string, bb::report::CaseData> cases;
    for (const char* n : {"mono-d10-a35-baffle", "mono-d10-a35-free"})
        cases[n] = bb::report::read_case(d.string(), n);
    // (213.8 / 0.3) / (0.52 × 2650 × 3.78² × 0.05) = 712.667 / 984.471 = 0.723908.
    const auto a = bb::report::case_metric("alpha_dyn_R1", "mono-d10-a35-baffle", cases);
    ASSERT_TRUE(a);
    EXPECT_NEAR(*a, 0.723908, 1e-5 * 0.723908);
    // The same value through CaseData::get (the twin read from the same folder).
    EXPECT_EQ(cases["mono-d10-a35-baffle"].get("alpha_dyn_R1"), a);
}
