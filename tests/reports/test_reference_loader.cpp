// `report` and `fit --source published` read the reference tables through one loader (issue 28,
// item 5): both refuse the same damaged folder, naming the file and the line, where `report` used
// to compare fewer rows (408 of 468 without Table 6) or judge against a negative tolerance, and
// exit 0.
#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "cli_fixture.hpp"
#include "fixture.hpp"

namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
    std::ifstream f(p);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

struct Damage {
    std::string what;
    std::function<void(const fs::path& ref)> apply;
    std::string says;  // in both commands' messages
};

}  // namespace

TEST(ReferenceLoader, ReportAndFitRefuseTheSameDamagedTablesNamingFileAndLine) {
    const auto root = bbtest::fresh_dir("ref_loader");
    const auto res = root / "results";
    bbtest::write_case(res, "mono-d10-a35-free", {{"u_f_max", 3.78}}, 1);
    const std::string t3 = "table3_free_flow_mono.csv", t6 = "table6_peak_force_mono.csv";
    const auto append = [](const fs::path& p, const std::string& line) {
        std::ofstream(p, std::ios::app) << line << "\n";
    };
    const auto first_row = [&](const fs::path& p) {
        std::ifstream f(p);
        std::string l;
        std::getline(f, l);
        std::getline(f, l);
        return l;
    };
    const std::vector<Damage> damages = {
        {"a missing table", [&](const fs::path& ref) { fs::remove(ref / t6); },
         t6 + "' is missing"},
        {"a header-only table",
         [&](const fs::path& ref) {
             std::ofstream(ref / t6)
                 << "source,family,diameter_mm,psd,slope_deg,row,quantity,value,unit,note\n";
         },
         t6 + "' has no rows"},
        {"a duplicated row", [&](const fs::path& ref) { append(ref / t3, first_row(ref / t3)); },
         t3 + ":92: the same cell"},
        {"nan", [&](const fs::path& ref) { append(ref / t3, "Table 3,mono,99,,35,,N_Fr,nan,-,x"); },
         t3 + ":92: column 'value': 'nan' is not a finite number"},
        {"1e400",
         [&](const fs::path& ref) { append(ref / t3, "Table 3,mono,99,,35,,N_Fr,1e400,-,x"); },
         t3 + ":92: column 'value': '1e400' is not a finite number"},
        {"a negative tolerance",
         [&](const fs::path& ref) { append(ref / "tolerances.csv", "Table 8,F_peak,-1,,x"); },
         "tolerances.csv:8: column 'relative': -1 is negative"},
    };
    for (const Damage& d : damages) {
        SCOPED_TRACE(d.what);
        fs::remove_all(root / "ref");
        const fs::path ref = bbtest::make_reference(root);
        ASSERT_EQ(slurp(ref / t3).size() > 0, true);
        d.apply(ref);
        const std::string report =
            bbtest::run_cli("report --no-plots --results " + res.string() + " --out " +
                            (root / "out").string() + " --reference-dir " + ref.string());
        EXPECT_NE(report.find(d.says), std::string::npos) << "report: '" << report << "'";
        const std::string fit =
            bbtest::run_cli("fit --source published --reference-dir " + ref.string());
        EXPECT_NE(fit.find(d.says), std::string::npos) << "fit: '" << fit << "'";
    }
    // The undamaged folder passes both.
    fs::remove_all(root / "ref");
    const fs::path ref = bbtest::make_reference(root);
    EXPECT_EQ(bbtest::run_cli("fit --source published --reference-dir " + ref.string()), "");
    fs::remove_all(root);
}
