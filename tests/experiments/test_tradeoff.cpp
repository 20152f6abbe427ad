// The trade study's driver: the ladder file, a rung's run options, and the comparison.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "bb/engine/simulation.hpp"
#include "catalog.hpp"
#include "fidelity.hpp"
#include "flume.hpp"
#include "io/error.hpp"
#include "run.hpp"
#include "tradeoff.hpp"

using namespace bb;
using namespace bb::exp;

namespace {
json::Value ladder_doc(const std::string& rungs) {
    return json::parse(R"({"cases": ["mono-d10-a35-baffle"], "reference": ["A", "B"],
        "metrics": ["F_R1_peak", "u_f_max"], "headline_metrics": ["F_R1_peak"],
        "rungs": [)" + rungs +
                       "]}");
}
const char* kTwoRungs =
    R"({"name": "A", "ladder": "reference", "overrides": {"periods": 1, "young": 5e7, "young_floor": 5e7}},
       {"name": "B", "ladder": "young", "base": "A", "overrides": {"periods": 1, "young": 5e8, "young_floor": 5e7}},
       {"name": "C", "ladder": "dt", "base": "B", "overrides": {"periods": 1, "young": 5e8, "young_floor": 5e7, "dt_over_rayleigh": 0.3}})";

// T_R of the case's smallest particle at the profile's stiffness (the engine's dt/T_R = 1).
double rayleigh_dt_limit_for_test(const Case& c, const Fidelity& f) {
    int mp, mf, mb;
    const engine::MaterialTable mt = table1_materials(f.young_factor(), f.young_floor, mp, mf, mb);
    return engine::rayleigh_time(0.5 * c.min_diameter(), mt.material(mp));
}

// A results file for rung r of case c with the given summary values, as a run writes it.
void fake_result(const Rung& r, const Case& c, const std::string& root, double f1, double uf,
                 double wall, double packing) {
    const RunOptions o = rung_options(r, c, root, "cache", 1);
    const Fidelity f = fidelity_for(o);
    RunRecord rec;
    rec.series["t"] = {0, 1e-3};
    rec.summary["F_R1_peak"] = f1;
    rec.summary["u_f_max"] = uf;
    rec.attrs_num["wall_time"] = wall;
    rec.attrs_num["packing_time"] = packing;
    rec.attrs_num["particle_steps"] = 1e9;
    rec.attrs_num["dt_over_rayleigh"] = 0.166;
    rec.attrs_str["end_reason"] = "test";
    write_results(result_path(o.out_dir, c.name), c, f, rec);
}
}  // namespace

TEST(Tradeoff, ShippedLaddersParseAndCoverTheIssuesKnobs) {
    const Ladders L = load_ladders();
    for (const char* n : {"paper", "E50GPa", "E5GPa", "E500MPa", "E50MPa", "dt0.05", "dt0.1",
                          "dt0.2", "dt0.3", "dt0.5", "W3-E50MPa", "fast", "quick"})
        EXPECT_NO_THROW(L.rung(n)) << n;
    EXPECT_EQ(L.reference.front(), "paper");
    // The stiffness ladder keeps the paper's dt/T_R: dt scales as E^-1/2 (no explicit dt).
    const Case& c = find_case("mono-d10-a35-baffle");
    const RunOptions o = rung_options(L.rung("E500MPa"), c, "out", "cache", 1);
    EXPECT_EQ(o.dt, 0);
    EXPECT_NEAR(fidelity_for(o).time_step(), 1e-6 / std::sqrt(0.01), 1e-18);
}

// A case entry's max_time is the horizon of every rung of that case, and only of that case.
TEST(Tradeoff, ACasesMaxTimeIsTheHorizonOfItsRungs) {
    const Ladders L = load_ladders();
    const Case& d7 = find_case("mono-d7-a45-baffle");
    const Case& d10 = find_case("mono-d10-a35-baffle");
    EXPECT_DOUBLE_EQ(L.max_time_for(d7.name), 1.3);
    EXPECT_EQ(L.max_time_for(d10.name), 0.0);
    const Rung& r = L.rung("E50GPa");
    EXPECT_DOUBLE_EQ(
        fidelity_for(rung_options(r, d7, "out", "cache", 1, L.max_time_for(d7.name))).max_time,
        1.3);
    EXPECT_DOUBLE_EQ(
        fidelity_for(rung_options(r, d10, "out", "cache", 1, L.max_time_for(d10.name))).max_time,
        load_fidelity("paper").max_time);
    const json::Value doc =
        json::parse(std::string(R"({"cases": [{"name": "mono-d10-a35-baffle", "max_time": -1}],
        "reference": ["A", "B"], "metrics": ["F_R1_peak", "u_f_max"],
        "headline_metrics": ["F_R1_peak"], "rungs": [)") +
                    kTwoRungs + "]}");
    try {
        parse_ladders(doc, "t");
        FAIL() << "a negative max_time was accepted";
    } catch (const UserError& e) {
        EXPECT_NE(std::string(e.what()).find("max_time"), std::string::npos) << e.what();
    }
}

TEST(Tradeoff, LadderFileErrorsNameTheRung) {
    EXPECT_THROW(parse_ladders(ladder_doc(R"({"name": "A", "ladder": "x", "overrides":
        {"young_modulus": 5e7}}, {"name": "B", "ladder": "x"})"),
                               "t"),
                 UserError);
    EXPECT_THROW(parse_ladders(ladder_doc(R"({"name": "A", "ladder": "x", "base": "Z"},
        {"name": "B", "ladder": "x"})"),
                               "t"),
                 UserError);
    EXPECT_THROW(parse_ladders(ladder_doc(R"({"name": "A", "ladder": "x", "overrides":
        {"periods": -1}}, {"name": "B", "ladder": "x"})"),
                               "t"),
                 UserError);
    try {
        parse_ladders(ladder_doc(R"({"name": "A", "ladder": "x", "overrides": {"skn": 0.2}},
            {"name": "B", "ladder": "x"})"),
                      "t");
        FAIL();
    } catch (const UserError& e) {
        EXPECT_NE(std::string(e.what()).find("rung 'A'"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("skn"), std::string::npos) << e.what();
    }
    EXPECT_NO_THROW(parse_ladders(ladder_doc(kTwoRungs), "t"));
}

TEST(Tradeoff, DtOverRayleighIsTheEnginesRatio) {
    // The rung's explicit dt, put into the engine with the rung's materials and the case's
    // smallest particle, gives back the requested dt/T_R.
    const Ladders L = parse_ladders(ladder_doc(kTwoRungs), "t");
    const Case& c = find_case("mono-d7-a45-baffle");
    const RunOptions o = rung_options(L.rung("C"), c, "out", "cache", 1);
    const Fidelity f = fidelity_for(o);
    int mp, mf, mb;
    engine::SimulationConfig cfg;
    cfg.dt = f.time_step();
    engine::Simulation sim(table1_materials(f.young_factor(), f.young_floor, mp, mf, mb), cfg);
    sim.add_particle({0, 0, 0}, 0.5 * c.min_diameter(), mp, 0);
    EXPECT_NEAR(sim.dt_over_rayleigh(), 0.3, 1e-12);
}

TEST(Tradeoff, ErrorsAreAgainstTheFirstReferenceThatRanAndEffectsAgainstTheBase) {
    const auto root = (std::filesystem::temp_directory_path() / "bb_test_tradeoff").string();
    std::filesystem::remove_all(root);
    const Ladders L = parse_ladders(ladder_doc(kTwoRungs), "t");
    const Case& c = find_case("mono-d10-a35-baffle");
    // Only B and C ran: the reference falls back from A to B, and the note says so.
    fake_result(L.rung("B"), c, root, 200, 4.0, 100, 30);
    fake_result(L.rung("C"), c, root, 230, 3.9, 35, 0);
    json::Value t = collect_tradeoff(L, c, root, "cache");
    EXPECT_EQ(t.at("reference").string(), "B");
    EXPECT_NE(t.at("reference_note").string().find("'A' has no current result"), std::string::npos);
    const auto& rungs = t.at("rungs").array();
    ASSERT_EQ(rungs.size(), 3u);
    EXPECT_EQ(rungs[0].at("status").string(), "not run");
    const json::Value& C = rungs[2];
    EXPECT_EQ(C.at("status").string(), "done");
    EXPECT_NEAR(C.at("error_vs_reference").at("F_R1_peak").number(), 0.15, 1e-12);
    EXPECT_NEAR(C.at("error_vs_reference").at("u_f_max").number(), -0.025, 1e-12);
    EXPECT_NEAR(C.at("effect_vs_base").at("F_R1_peak").number(), 0.15, 1e-12);
    // Headline metrics only: u_f_max is not one here.
    EXPECT_NEAR(C.at("max_abs_error").number(), 0.15, 1e-12);
    EXPECT_EQ(C.at("max_abs_error_metric").string(), "F_R1_peak");
    // Cost excludes the packing preparation: (100 - 30) / 35 = 2.
    EXPECT_NEAR(C.at("speedup").number(), 2.0, 1e-12);
    EXPECT_NEAR(rungs[1].at("wall_time").number(), 70.0, 1e-12);
    // Once A exists it is the reference.
    fake_result(L.rung("A"), c, root, 100, 4.0, 10, 0);
    t = collect_tradeoff(L, c, root, "cache");
    EXPECT_EQ(t.at("reference").string(), "A");
    EXPECT_NEAR(t.at("rungs").array()[2].at("error_vs_reference").at("F_R1_peak").number(), 1.3,
                1e-12);
    // The table prints the signed error in per cent.
    EXPECT_NE(tradeoff_table(t).find("+130.0%"), std::string::npos) << tradeoff_table(t);
    std::filesystem::remove_all(root);
}

TEST(Tradeoff, SkinAndDtOverridesShareThePacking) {
    // A skin or dt rung must measure its knob on the same packing, not on a new realisation.
    const Case& c = find_case("mono-d10-a35-baffle");
    RunOptions o;
    o.fidelity = "quick";
    const Fidelity base = fidelity_for(o);
    o.skin = 0.3;
    o.dt = 1e-5;
    const Fidelity knob = fidelity_for(o);
    EXPECT_EQ(packing_path(c, base, "cache"), packing_path(c, knob, "cache"));
    EXPECT_NE(parameter_key(c, base), parameter_key(c, knob));
    o.seed = 2;  // another seed is another packing
    EXPECT_NE(packing_path(c, base, "cache"), packing_path(c, fidelity_for(o), "cache"));
}

TEST(RunLock, ASecondRunIntoTheSameFileIsRefusedUntilTheFirstEnds) {
    const auto dir = std::filesystem::temp_directory_path() / "bb_test_runlock";
    std::filesystem::remove_all(dir);
    const std::string res = (dir / "case.h5").string();
    EXPECT_FALSE(RunLock::held_elsewhere(res));
    {
        const RunLock first(res);
        EXPECT_TRUE(RunLock::held_elsewhere(res));
        try {
            const RunLock second(res);
            FAIL() << "a second lock on the same results file was granted";
        } catch (const UserError& e) {
            EXPECT_NE(std::string(e.what()).find("another run is writing"), std::string::npos);
        }
    }
    EXPECT_FALSE(RunLock::held_elsewhere(res));  // released with its owner
    EXPECT_NO_THROW(RunLock{res});
    std::filesystem::remove_all(dir);
}

TEST(RunWatchdog, AnUnstableRunStopsNamingCaseAndCauseAndLeavesNoResult) {
    // The smoke profile's packing (prepared at its stable nominal dt), then the run forced to a dt
    // far past the Rayleigh limit: the engine's watchdog must stop it, name the case, and no
    // results file (nor a partial one) may remain.
    const auto dir = std::filesystem::temp_directory_path() / "bb_test_run_watchdog";
    std::filesystem::remove_all(dir);
    const Case& c = find_case("mono-d10-a35-baffle");
    RunOptions o;
    o.fidelity = "smoke";
    o.threads = 1;
    o.verbose = false;
    o.out_dir = (dir / "results").string();
    o.cache_dir = (dir / "cache").string();
    o.force_dt = true;
    o.dt = 3 * rayleigh_dt_limit_for_test(c, load_fidelity("smoke"));
    o.max_time = 0.2;
    try {
        run_case(c, o);
        FAIL() << "a run at 3x the Rayleigh limit finished";
    } catch (const UserError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find(c.name), std::string::npos) << m;
        EXPECT_TRUE(m.find("overlap") != std::string::npos ||
                    m.find("energy grew") != std::string::npos ||
                    m.find("non-finite") != std::string::npos)
            << m;
    }
    const std::string res = result_path(o.out_dir, c.name);
    EXPECT_FALSE(std::filesystem::exists(res));
    EXPECT_FALSE(std::filesystem::exists(res + ".part"));
    std::filesystem::remove_all(dir);
}

TEST(Tradeoff, CommittedMeasurementsAreOfTheProfilesAsShipped) {
    // run, sweep and the report quote experiments/tradeoff/<case>.json for fast and quick: the
    // quote is only true while the measured rung ran the profile as it is now. Change a profile
    // and this fails until the trade study is re-run and re-committed.
    const auto path =
        std::filesystem::path(experiments_dir()) / "tradeoff" / "mono-d10-a35-baffle.json";
    const json::Value t = json::parse_file(path.string());
    for (const char* name : {"fast", "quick"}) {
        const Fidelity f = load_fidelity(name);
        const json::Value* rung = nullptr;
        for (const auto& r : t.at("rungs").array())
            if (r.at("name").string() == name) rung = &r;
        ASSERT_NE(rung, nullptr) << name;
        EXPECT_EQ(rung->at("status").string(), "done") << name;
        EXPECT_DOUBLE_EQ(rung->at("young_modulus").number(), 50e9 * f.young_factor()) << name;
        EXPECT_DOUBLE_EQ(rung->at("young_floor").number(), f.young_floor) << name;
        // The JSON writer keeps 9 significant digits: a relative 1e-9 is its rounding.
        EXPECT_NEAR(rung->at("dt").number(), f.time_step(), 1e-9 * f.time_step()) << name;
        EXPECT_EQ(rung->at("periods").number(), f.periods) << name;
        EXPECT_DOUBLE_EQ(rung->at("skin_diameters").number(), f.skin_diameters) << name;
        EXPECT_DOUBLE_EQ(rung->at("sample_interval").number(), f.sample_interval) << name;
        EXPECT_EQ(profile_measurement(f).rfind("measured: ", 0), 0u) << profile_measurement(f);
    }
}

TEST(Tradeoff, APairMetricReadsTheTwinsRunOfTheSameRung) {
    const auto root = (std::filesystem::temp_directory_path() / "bb_test_tradeoff_pair").string();
    std::filesystem::remove_all(root);
    json::Value doc = ladder_doc(kTwoRungs);
    doc.object_mut()["metrics"] = json::parse(R"(["F_R1_peak", "u_f_max", "runup_ratio_R1"])");
    const Ladders L = parse_ladders(doc, "t");
    const Case& baffle = find_case("mono-d10-a35-baffle");
    const Case& free_twin = find_case("mono-d10-a35-free");
    auto result = [&](const Rung& r, const Case& c, const char* metric, double v) {
        const RunOptions o = rung_options(r, c, root, "cache", 1);
        RunRecord rec;
        rec.series["t"] = {0, 1e-3};
        rec.summary[metric] = v;
        rec.attrs_num["wall_time"] = 10;
        rec.attrs_num["particle_steps"] = 1e9;
        rec.attrs_str["end_reason"] = "test";
        write_results(result_path(o.out_dir, c.name), c, fidelity_for(o), rec);
    };
    // B ran on both sides, C on the baffle case only.
    result(L.rung("B"), baffle, "runup_R1_max", 0.3);
    result(L.rung("B"), free_twin, "h_f_max", 0.05);
    result(L.rung("C"), baffle, "runup_R1_max", 0.33);
    const json::Value t = collect_tradeoff(L, baffle, root, "cache");
    const auto& rungs = t.at("rungs").array();
    ASSERT_EQ(rungs.size(), 3u);
    // runup_R1_max of B's baffle run over h_f_max of B's free run.
    EXPECT_NEAR(rungs[1].at("values").at("runup_ratio_R1").number(), 6.0, 1e-12);
    EXPECT_TRUE(rungs[2].at("values").at("runup_ratio_R1").is_null())
        << "C's twin has no run of C: no pair value";
    std::filesystem::remove_all(root);
}

TEST(Tradeoff, AnUnknownMetricInTheLadderFileIsNamed) {
    json::Value doc = ladder_doc(kTwoRungs);
    doc.object_mut()["metrics"] = json::parse(R"(["F_R1_peak", "no_such_metric"])");
    try {
        parse_ladders(doc, "t");
        FAIL() << "an unknown metric was accepted";
    } catch (const UserError& e) {
        EXPECT_NE(std::string(e.what()).find("'no_such_metric' is not a metric"), std::string::npos)
            << e.what();
    }
}
