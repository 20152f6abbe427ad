// The report on a fixture results set: statuses in diff.json are as designed.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "fixture.hpp"
#include "io/error.hpp"
#include "io/json.hpp"
#include "model.hpp"
#include "report.hpp"

namespace {

using bbtest::fs::path;

struct Fixture {
    path root, ref, res, out;
    bb::report::Outcome outcome;
    bb::json::Value diff;
    explicit Fixture(const std::string& name, bool plots) {
        root = bbtest::fresh_dir(name);
        ref = bbtest::make_reference(root);
        res = root / "results";
        out = root / "out";
        bbtest::make_results(res);
        bb::report::Options o;
        o.results_dir = res.string();
        o.out_dir = out.string();
        o.reference_dir = ref.string();
        o.plots = plots;
        o.committed_tradeoff_dir = (root / "no-committed-tradeoff").string();
        outcome = bb::report::run(o);
        diff = bb::json::parse_file((out / "diff.json").string());
    }
    std::string status(const std::string& key) const {
        for (const auto& r : diff.at("rows").array())
            if (r.at("key").string() == key) return r.at("status").string();
        return "<absent>";
    }
    const bb::json::Value& row(const std::string& key) const {
        for (const auto& r : diff.at("rows").array())
            if (r.at("key").string() == key) return r;
        throw std::runtime_error("no row " + key);
    }
};

TEST(Report, TableStatusesAsDesigned) {
    Fixture f("tables", false);
    EXPECT_EQ(f.status("mono-d10-a35 u_f_max"), "pass");  // Table 3 and Table 4 both have it
    EXPECT_EQ(f.status("mono-d10-a35 h_f_max"), "pass");  // +2 % within 10 %
    EXPECT_EQ(f.status("mono-d10-a35 N_Fr"), "fail");     // +50 %
    EXPECT_EQ(f.status("mono-d10-a35 h_f_fro"), "pass");
    EXPECT_EQ(f.status("mono-d10-a35 N_Fr_prime"), "pass");
    EXPECT_EQ(f.status("mono-d10-a35 R1 F_peak"), "pass");  // +5 %
    EXPECT_EQ(f.status("mono-d10-a35 R2 F_peak"), "fail");  // x2
    EXPECT_EQ(f.status("mono-d10-a35 R1 h_r_peak"), "pass");
    EXPECT_EQ(f.status("mono-d10-a35 R2 h_r_peak"), "fail");
    EXPECT_EQ(f.status("bi-psd3-a35 N_Fr"), "pass");
    EXPECT_EQ(f.status("bi-psd3-a35 R1 F_peak"), "pass");
    EXPECT_EQ(f.status("bi-psd3-a35 R2 F_peak"), "pass");
    EXPECT_EQ(f.status("bi-psd3-a35 R1 h_r_peak"), "pass");
    // complete == 0, a .part file and a missing case: never pass.
    EXPECT_EQ(f.status("mono-d7-a25 u_f_max"), "not run");
    EXPECT_EQ(f.status("mono-d16-a45 R1 F_peak"), "not run");
    EXPECT_EQ(f.status("mono-d8-a30 R1 F_peak"), "not run");
    EXPECT_EQ(f.status("bi-psd1-a45 R2 F_peak"), "not run");

    // Relative tolerance gives a relative difference; absolute an absolute one.
    const auto& r = f.row("mono-d10-a35 R1 F_peak");
    EXPECT_EQ(r.at("source").string(), "Table 6");
    EXPECT_EQ(r.at("case").string(), "mono-d10-a35-baffle");
    EXPECT_NEAR(r.at("difference").number(), 0.05, 1e-9);
    EXPECT_NEAR(r.at("tolerance").number(), 0.10, 1e-12);
    EXPECT_NEAR(f.row("mono-d10-a35 R2 h_r_peak").at("difference").number(), -0.131, 1e-9);
}

// A row giving a relative and an absolute tolerance passes within either (tolerances.csv: the
// absolute part is the printed rounding's floor). Table 5's h_f_max band (4 % rel or 0.005 m,
// the half step of a depth printed to 0.01 m) on a printed 0.06 m: 0.064 m is 6.7 % off, outside
// the relative band, but 0.004 m is within the rounding, so only the floor makes it pass; 0.0655 m
// (9.2 %, 0.0055 m) is outside both.
TEST(Report, AbsoluteRoundingFloorAlonePassesARow) {
    bb::report::Tolerance tol;
    tol.relative = 0.04;
    tol.absolute = 0.005;
    tol.found = true;
    auto judged = [&](double ours) {
        bb::report::Row row;
        row.published = 0.06;
        row.ours = ours;
        bb::report::judge(row, tol);
        return row;
    };
    const bb::report::Row floor = judged(0.064);
    EXPECT_EQ(floor.status, bb::report::status::kPass);
    ASSERT_TRUE(floor.difference);
    EXPECT_NEAR(*floor.difference, 0.004 / 0.06, 1e-12);  // still shown relative
    EXPECT_GT(std::fabs(*floor.difference), tol.relative);
    EXPECT_EQ(floor.tolerance, "±4 % rel or ±0.005 abs");
    EXPECT_EQ(judged(0.056).status, bb::report::status::kPass);  // below: -6.7 %, -0.004 m
    EXPECT_EQ(judged(0.0655).status, bb::report::status::kFail);
    EXPECT_EQ(judged(0.0545).status, bb::report::status::kFail);
    // Without the absolute part the same 0.064 m fails.
    tol.absolute = -1;
    EXPECT_EQ(judged(0.064).status, bb::report::status::kFail);
}

TEST(Report, SummaryCountsAndRunConditions) {
    Fixture f("summary", false);
    const auto& s = f.diff.at("summary");
    // Expected counts by hand from fixture.hpp. Cases that ran: mono-d10-a35 and bi-psd3-a35
    // (free + baffle); mono-d7-a25-free is complete = 0 and mono-d16-a45-baffle a .part: not run.
    //  Table 3 (30 x 3): d10-a35 u_f_max, h_f_max pass (+0 %, +2 %), N_Fr fails (+50 %).
    //  Table 4 (30 x 3): d10-a35 u_f_max, h_f_fro (0.023), N_Fr_prime (8.80) pass.
    //  Table 5 (18 x 3): psd3-a35 u_f_max 3.81, h_f_max 0.06, N_Fr 5.47 pass.
    //  Table 6 (30 x 2): R1 +5 % passes, R2 x2 fails.  Table 7: R1 0.260 passes, R2 x0.5 fails.
    //  Table 8 (18 x 3): psd3-a35 R1, R2 F_peak and h_r pass.
    //  Claims C1-C7: C1 fail, C2 C3 C6 C7 pass, C4 not run (case missing), C5 not judged.
    struct Want {
        const char* group;
        int pass, fail, not_run, no_data, not_judged, total;
    };
    for (const Want& w :
         {Want{"Table 3", 2, 1, 87, 0, 0, 90}, Want{"Table 4", 3, 0, 87, 0, 0, 90},
          Want{"Table 5", 3, 0, 51, 0, 0, 54}, Want{"Table 6", 1, 1, 58, 0, 0, 60},
          Want{"Table 7", 1, 1, 58, 0, 0, 60}, Want{"Table 8", 3, 0, 51, 0, 0, 54},
          Want{"Claims", 4, 1, 1, 0, 1, 7}, Want{"overall", 17, 4, 393, 0, 1, 415}}) {
        ASSERT_TRUE(s.has(w.group)) << w.group;
        const auto& c = s.at(w.group);
        EXPECT_EQ(c.at("pass").number(), w.pass) << w.group;
        EXPECT_EQ(c.at("fail").number(), w.fail) << w.group;
        EXPECT_EQ(c.at("not_run").number(), w.not_run) << w.group;
        EXPECT_EQ(c.at("no_data").number(), w.no_data) << w.group;
        EXPECT_EQ(c.at("not_judged").number(), w.not_judged) << w.group;
        EXPECT_EQ(c.at("total").number(), w.total) << w.group;
    }
    // The summary counts are the rows' statuses, counted again here.
    std::map<std::string, int> by_status;
    for (const auto& r : f.diff.at("rows").array()) ++by_status[r.at("status").string()];
    EXPECT_EQ(by_status["pass"], 17);
    EXPECT_EQ(by_status["fail"], 4);
    EXPECT_EQ(by_status["not run"], 393);
    EXPECT_EQ(by_status["not judged"], 1);
    EXPECT_EQ(f.diff.at("rows").array().size(), 415u);
    // The top-level layout of diff.json (reports/README.md), and nothing else.
    std::vector<std::string> keys;
    for (const auto& [k, v] : f.diff.object()) keys.push_back(k);
    const std::vector<std::string> layout = {"conditions", "force_convergence", "psi_normalisation",
                                             "rows",       "summary",           "summary_stats",
                                             "tradeoff",   "why_we_differ"};
    EXPECT_EQ(keys, layout);
    EXPECT_EQ(f.diff.at("tradeoff").at("source").string(), "none");

    std::string all;
    for (const auto& l : f.outcome.summary_lines) all += l + "\n";
    EXPECT_NE(all.find("Cases run: 4 of 96 (reduced set"), std::string::npos) << all;
    EXPECT_NE(all.find("1 unfinished (.part)"), std::string::npos) << all;
    EXPECT_NE(all.find("1 incomplete"), std::string::npos) << all;
    EXPECT_NE(all.find("Fidelity profile(s): quick"), std::string::npos) << all;
    EXPECT_NE(all.find("abc1234-test"), std::string::npos) << all;
    EXPECT_NE(all.find("fixture-host"), std::string::npos) << all;
    EXPECT_NE(all.find("Total wall time: 50.0 s"), std::string::npos) << all;
    std::ifstream md(f.out / "report.md");
    std::stringstream ss;
    ss << md.rdbuf();
    EXPECT_NE(ss.str().find("Cases run: 4 of 96"), std::string::npos);
    EXPECT_NE(ss.str().find("plots not requested"), std::string::npos);
}

TEST(Report, ClaimStatuses) {
    Fixture f("claims", false);
    EXPECT_EQ(f.status("C1 R2_over_R1_force"), "fail");
    EXPECT_EQ(f.status("C2 E_d_pb_final_frac"), "pass");
    EXPECT_EQ(f.status("C3 E_d_pb_final_frac"), "pass");
    EXPECT_EQ(f.status("C4 E_k_max_frac"), "not run");   // case missing
    EXPECT_EQ(f.status("C5 impulse_R1"), "not judged");  // metric not supported
    EXPECT_EQ(f.status("C6 E_k_max_frac"), "pass");
    EXPECT_EQ(f.status("C7 F_R1_peak vs N_Fr"), "pass");
    EXPECT_NEAR(f.row("C1 R2_over_R1_force").at("ours").number(), 2 * 86.27 / (1.05 * 213.80),
                1e-9);
}

TEST(Report, MissingResultsFolderIsAUserError) {
    bb::report::Options o;
    o.results_dir = "/nonexistent/results";
    o.out_dir = (bbtest::fresh_dir("nores") / "out").string();
    o.plots = false;
    EXPECT_THROW(bb::report::run(o), bb::UserError);
}

TEST(Report, ModelMatchesPublishedForm) {
    // Eq. 19 and 20 at S_B/delta = 7 (10 mm), N_Fr = 5.98.
    bb::report::JetCoefficients c;
    EXPECT_NEAR(bb::report::model_psi_e(c, 7.0), 0.116 + 0.0281 * 7.0, 1e-12);
    const double pm = (0.26 + 0.0388 * 5.98) * (1 + 0.11 * (7.0 - 4.375));
    EXPECT_NEAR(bb::report::model_psi_m(c, 5.98, 7.0), pm, 1e-12);
    const double pe = 0.116 + 0.0281 * 7.0;
    const double hr = std::sqrt((1.0 + (1 - pe) * (5.98 * 5.98 + 2)) / (pe / pm * 0.7 * 2.5));
    EXPECT_NEAR(bb::report::model_hr_over_hf(c, 5.98, 7.0), hr, 1e-12);
    EXPECT_NEAR(bb::report::model_alpha_dyn(c, 5.98, 7.0, true),
                1 - pm + 1.0 / (2 * 5.98 * 5.98) + 9.3 * std::pow(5.98, -1.9), 1e-12);
}

TEST(Report, FitSectionReadsOptionalParts) {
    path dir = bbtest::fresh_dir("fit");
    bbtest::write_text(dir / "fit.json",
                       R"({"source":"fixture","psi_e":{"coefficients":{"a":0.12,"b":0.03},)"
                       R"("std_errors":{"a":0.01,"b":0.002},"published":{"a":0.116,"b":0.0281},)"
                       R"("rms":0.02},"alpha0":{"coefficients":{"p":9.0,"q":-1.8},)"
                       R"("published":{"p":9.3,"q":-1.9}}})");
    auto fit = bb::report::read_fit((dir / "fit.json").string());
    ASSERT_TRUE(fit.present);
    ASSERT_TRUE(fit.ours.has_value());
    EXPECT_DOUBLE_EQ(fit.ours->e0, 0.12);
    EXPECT_DOUBLE_EQ(fit.ours->e1, 0.03);
    EXPECT_DOUBLE_EQ(fit.ours->a1, -1.8);  // by name (q), not by matching the paper's value
    EXPECT_DOUBLE_EQ(fit.ours->m0, 0.26);  // psi_m absent: published value kept
    EXPECT_EQ(fit.coefficients.size(), 4u);
    EXPECT_FALSE(bb::report::read_fit((dir / "none.json").string()).present);
}

TEST(Report, Base64) {
    EXPECT_EQ(bb::report::base64(""), "");
    EXPECT_EQ(bb::report::base64("f"), "Zg==");
    EXPECT_EQ(bb::report::base64("fo"), "Zm8=");
    EXPECT_EQ(bb::report::base64("foobar"), "Zm9vYmFy");
}

}  // namespace

namespace {

// The project's own reference_tables/ (tolerances.csv and claims.csv as published with the
// project) on the same fixture: the designed factors fall on the same side of those tolerances.
TEST(Report, ProjectReferenceTablesOnFixture) {
    const bbtest::fs::path ref = bbtest::fs::path(BB_SOURCE_DIR) / "reference_tables";
    ASSERT_TRUE(bbtest::fs::exists(ref / "claims.csv") &&
                bbtest::fs::exists(ref / "tolerances.csv"));
    auto root = bbtest::fresh_dir("projref");
    bbtest::make_results(root / "results", true);
    bb::report::Options o;
    o.results_dir = (root / "results").string();
    o.out_dir = (root / "out").string();
    o.reference_dir = ref.string();
    o.plots = false;
    bb::report::run(o);
    auto diff = bb::json::parse_file((root / "out" / "diff.json").string());
    std::map<std::string, std::string> st, group;
    int counted = 0;
    for (const auto& r : diff.at("rows").array()) {
        st[r.at("key").string()] = r.at("status").string();
        group[r.at("key").string()] = r.at("group").string();
        counted += r.at("group").string() != "Model properties" &&
                   r.at("group").string() != "Run conditions";
    }
    // What was run is a run condition: neither a claim nor in the overall count.
    EXPECT_EQ(group["setup_case_count case_count"], "Run conditions");
    EXPECT_EQ(diff.at("summary").at("Run conditions").at("total").number(), 1);
    EXPECT_EQ(diff.at("summary").at("overall").at("total").number(), counted);
    EXPECT_EQ(st["mono-d10-a35 R1 F_peak"], "pass");  // +5 % within Table 6's 6 %
    EXPECT_EQ(st["mono-d10-a35 R2 F_peak"], "fail");
    EXPECT_EQ(st["mono-d10-a35 N_Fr"], "fail");
    EXPECT_EQ(st["mono-d10-a35 h_f_max"], "pass");  // +2 % within 4 %
    EXPECT_EQ(st["mono-d7-a25 u_f_max"], "not run");
    // A case that ran with an empty /summary: no data, not "not run".
    EXPECT_EQ(st["bi-psd5-a45 R1 F_peak"], "no data");
    EXPECT_EQ(st["fig2_free_Ek_peak energy_Ek_peak_frac"], "pass");      // 0.29 in [0.25, 0.35]
    EXPECT_EQ(st["fig5b_R2_over_R1 force_R2_over_R1_peak"], "not run");  // needs 30 baffle cases
    EXPECT_EQ(st["setup_case_count case_count"], "not run");             // 7 of 96 ran
    EXPECT_EQ(st["eq19_refit_intercept eq19_refit_a"], "not run");       // no fit.json
    EXPECT_EQ(st["table4_Nfr_prime_gt_Nfr N_Fr_prime_over_N_Fr"], "not judged");
    EXPECT_EQ(st["fig11_kappa_sensitivity model_kappa_sensitivity"], "holds");
    const std::set<std::string> words = {"pass",       "fail",  "not run",      "no data",
                                         "not judged", "holds", "does not hold"};
    for (const auto& [k, s] : st) EXPECT_TRUE(words.count(s)) << k << ": " << s;
}

// A report a reader trusts has no pass that no run earned: on an empty results folder, and on a
// folder holding only a fit.json (as `fit --source published` writes it, or one with only Psi_e),
// every row of the project's own tables and claims is something other than a pass.
TEST(Report, NoRunsNoPasses) {
    const bbtest::fs::path ref = bbtest::fs::path(BB_SOURCE_DIR) / "reference_tables";
    auto root = bbtest::fresh_dir("nopass");
    const std::vector<std::pair<std::string, std::string>> folders = {
        {"empty", ""},
        {"psi_e_only",
         R"({"source":"results","psi_e":{"coefficients":{"a":0.116,"b":0.0281},)"
         R"("std_errors":{"a":0.001,"b":0.0001},"published":{"a":0.116,"b":0.0281}}})"},
        {"published_fit",
         R"({"source":"published","psi_e":{"coefficients":{"a":0.116,)"
         R"("b":0.0281},"published":{"a":0.116,"b":0.0281}},"alpha0":)"
         R"({"coefficients":{"p":9.3,"q":-1.9},"published":{"p":9.3,"q":-1.9}}})"}};
    for (const auto& [name, fit] : folders) {
        const auto res = root / name;
        bbtest::fs::create_directories(res);
        if (!fit.empty()) bbtest::write_text(res / "fit.json", fit);
        bb::report::Options o;
        o.results_dir = res.string();
        o.out_dir = (root / ("out_" + name)).string();
        o.reference_dir = ref.string();
        o.plots = false;
        o.committed_tradeoff_dir = (root / "none").string();
        const auto out = bb::report::run(o);
        EXPECT_EQ(out.overall.pass, 0) << name;
        EXPECT_EQ(out.overall.fail, 0) << name;
        for (const auto& r : out.rows) EXPECT_NE(r.status, "pass") << name << ": " << r.key;
        // The model's own properties are shown apart and never counted with the simulations.
        ASSERT_TRUE(out.per_group.count(bb::report::kModelGroup));
        const auto& m = out.per_group.at(bb::report::kModelGroup);
        EXPECT_EQ(m.holds, 2) << name;
        int simulated_rows = 0;
        for (const auto& r : out.rows)
            simulated_rows +=
                r.group != bb::report::kModelGroup && r.group != bb::report::kRunConditionGroup;
        EXPECT_EQ(out.overall.total(), simulated_rows);
        EXPECT_EQ(out.overall.holds, 0);
    }
}

// A summary value written as NaN reads as no data in the table and in the claims that use it.
TEST(Report, NaNSummaryValueIsNoData) {
    auto root = bbtest::fresh_dir("nan");
    auto ref = bbtest::make_reference(root);
    bbtest::make_results(root / "results");
    bbtest::write_case(
        root / "results", "mono-d8-a30-free",
        {{"u_f_max", NAN}, {"h_f_max", 0.042}, {"N_Fr", NAN}, {"E_k_max_frac", NAN}});
    bb::report::Options o;
    o.results_dir = (root / "results").string();
    o.out_dir = (root / "out").string();
    o.reference_dir = ref.string();
    o.plots = false;
    o.committed_tradeoff_dir = (root / "none").string();
    bb::report::run(o);
    auto diff = bb::json::parse_file((root / "out" / "diff.json").string());
    std::map<std::string, bb::json::Value> rows;
    for (const auto& r : diff.at("rows").array()) rows[r.at("key").string()] = r;
    EXPECT_EQ(rows.at("mono-d8-a30 u_f_max").at("status").string(), "no data");
    EXPECT_TRUE(rows.at("mono-d8-a30 u_f_max").at("ours").is_null());
    EXPECT_EQ(rows.at("mono-d8-a30 h_f_max").at("status").string(), "pass");  // 0.042 = Table 3
    EXPECT_EQ(rows.at("C4 E_k_max_frac").at("status").string(), "no data");
}

TEST(Report, FitJsonAsWrittenByFitting) {
    // Key names of fitting/fits.cpp: psi_e {a,b}, psi_m {c,d,k}, alpha0 {p,q}.
    auto dir = bbtest::fresh_dir("fit2");
    bbtest::write_text(
        dir / "fit.json",
        R"({"psi_m":{"coefficients":{"c":0.3,"d":0.04,"k":0.1},"std_errors":{"c":0.01,"d":0.001,)"
        R"("k":0.02},"published":{"c":0.26,"d":0.0388,"k":0.11}},"alpha0":{"coefficients":)"
        R"({"p":8.0,"q":-1.7},"published":{"p":9.3,"q":-1.9}},"assumptions":{"kappa_f":1.0}})");
    auto fit = bb::report::read_fit((dir / "fit.json").string());
    ASSERT_TRUE(fit.ours.has_value());
    EXPECT_DOUBLE_EQ(fit.ours->m0, 0.3);
    EXPECT_DOUBLE_EQ(fit.ours->m1, 0.04);
    EXPECT_DOUBLE_EQ(fit.ours->m2, 0.1);
    EXPECT_DOUBLE_EQ(fit.ours->a0, 8.0);
    EXPECT_DOUBLE_EQ(fit.ours->a1, -1.7);
    EXPECT_DOUBLE_EQ(fit.ours->e0, 0.116);
    ASSERT_EQ(fit.assumptions.size(), 1u);
}

}  // namespace

namespace {

TEST(Report, WithoutPythonTheTablesStillComeOut) {
    auto root = bbtest::fresh_dir("nopy");
    auto ref = bbtest::make_reference(root);
    bbtest::make_results(root / "results");
    bb::report::Options o;
    o.results_dir = (root / "results").string();
    o.out_dir = (root / "out").string();
    o.reference_dir = ref.string();
    o.python = "/nonexistent/python3";
    const auto out = bb::report::run(o);
    EXPECT_FALSE(out.plots_available);
    std::ifstream in(out.index_html);
    std::stringstream ss;
    ss << in.rdbuf();
    EXPECT_NE(ss.str().find("plots unavailable"), std::string::npos);
    EXPECT_EQ(ss.str().find("<img"), std::string::npos);
    EXPECT_NE(ss.str().find("mono-d10-a35 R1 F_peak"), std::string::npos);
}

}  // namespace
