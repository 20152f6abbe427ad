// "Ψ by normalisation" (reports/psi_normalisation.*): slope means per size of the fit's Ψe, Ψm
// and of the same-slab ratios, beside the published lines, from results files.
#include <gtest/gtest.h>

#include <filesystem>

#include "psi_normalisation.hpp"
#include "report.hpp"
#include "results_file.hpp"

namespace fs = std::filesystem;

namespace {

void write(const fs::path& dir, const std::string& name, std::map<std::string, double> summary,
           bb::metrics::Series series = {}) {
    bb::results::Result r;
    r.case_name = name;
    r.fidelity = "quick";
    r.summary = std::move(summary);
    r.series = std::move(series);
    bb::results::write(bb::results::path_for(dir.string(), name), r);
}

}  // namespace

TEST(PsiNormalisation, SlopeMeansPerSizeBesideThePublishedLines) {
    const fs::path d = fs::temp_directory_path() / "bb_psi_normalisation";
    fs::remove_all(d);
    fs::create_directories(d);
    // Two 16 mm pairs. Free twin: u 4, h 0.05, phi 0.5 -> rho_f 1325 kg/m3; rho_f u^3 h / 2 =
    // 2120 W/m, rho_f u^2 h = 1060 N/m. Its slab fluxes in the window [0.5, 1.0]: energy 400,
    // 600, 800 (mean 600), momentum 40, 60, 80 (mean 60).
    const bb::metrics::Series fs_ = {{"t", {0, 0.25, 0.5, 0.75, 1.0, 1.25}},
                                     {"flux/energy_out", {0, 100, 400, 600, 800, 5000}},
                                     {"flux/momentum_out", {0, 10, 40, 60, 80, 500}}};
    const std::vector<std::pair<const char*, double>> pairs = {{"25", 106.0}, {"35", 318.0}};
    for (const auto& [slope, energy] : pairs) {
        const std::string stem = std::string("mono-d16-a") + slope;
        write(d, stem + "-baffle",
              {{"t_front_at_M1", 0.5},
               {"t_runup_peak", 1.0},
               {"flux_energy_out_mean", energy},
               {"flux_momentum_out_mean", 53.0}});
        write(d, stem + "-free",
              {{"u_f_max", 4.0}, {"h_f_max", 0.05}, {"phi_f_max", 0.5}, {"N_Fr", 5.0}}, fs_);
    }
    std::map<std::string, bb::report::CaseData> cases;
    for (const auto& [slope, e] : pairs)
        for (const char* v : {"-baffle", "-free"}) {
            const std::string n = std::string("mono-d16-a") + slope + v;
            cases[n] = bb::report::read_case(d.string(), n);
            ASSERT_TRUE(cases[n].ok()) << n << ": " << cases[n].state << " " << cases[n].detail;
        }
    const auto rows = bb::report::psi_by_size(cases);
    ASSERT_EQ(rows.size(), 6u);
    const auto& r16 = rows.back();
    EXPECT_EQ(r16.size, "d16");
    EXPECT_EQ(r16.cases, 2);
    EXPECT_DOUBLE_EQ(r16.sb_over_delta, 0.070 / 0.016);
    // Ψe: 106 / 2120 = 0.05 and 318 / 2120 = 0.15 -> 0.10; same slab 106/600, 318/600 -> 0.35333.
    EXPECT_NEAR(*r16.psi_e, 0.10, 1e-12);
    EXPECT_NEAR(*r16.psi_e_plane, (106.0 + 318.0) / 2 / 600, 1e-12);
    // Ψm: 53 / 1060 = 0.05 (both); same slab 53 / 60.
    EXPECT_NEAR(*r16.psi_m, 0.05, 1e-12);
    EXPECT_NEAR(*r16.psi_m_plane, 53.0 / 60, 1e-12);
    // Eq. 19 at S_B/δ = 4.375: 0.116 + 0.0281 × 4.375 = 0.2389375; Eq. 20 at N_Fr 5 and x0:
    // 0.26 + 0.0388 × 5 = 0.454.
    EXPECT_NEAR(r16.eq19, 0.2389375, 1e-12);
    EXPECT_NEAR(*r16.eq20, 0.454, 1e-12);
    // Sizes without cases carry no values, and the summary reads the ratios: 0.35333 / 0.1.
    EXPECT_EQ(rows.front().cases, 0);
    EXPECT_FALSE(rows.front().psi_e);
    const std::string s = bb::report::psi_summary(rows);
    EXPECT_NE(s.find("gives 3.53× the fit's Ψe"), std::string::npos) << s;
    fs::remove_all(d);
}
