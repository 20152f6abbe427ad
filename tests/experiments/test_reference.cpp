// reports/reference/ (the committed "what you should get"): current against the code and tables
// of now, and a change of a table, a tolerance or the probes' key is detected.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "bb/engine/physics_version.hpp"
#include "catalog.hpp"
#include "fidelity.hpp"
#include "io/error.hpp"
#include "io/json.hpp"
#include "reference.hpp"
#include "reference_tables.hpp"
#include "run.hpp"
#include "scene.hpp"
#include "scratch.hpp"

using namespace bb;
namespace fs = std::filesystem;

namespace {

// A copy of reference_tables/*.csv and a reference folder stamped against it.
struct Stamped {
    fs::path tables, ref;
};

Stamped stamped(const std::string& name) {
    const fs::path d = test::scratch_dir(name);
    Stamped s{d / "tables", d / "reference"};
    fs::create_directories(s.tables);
    fs::create_directories(s.ref);
    for (const auto& e : fs::directory_iterator(ref::reference_dir()))
        if (e.path().extension() == ".csv") fs::copy_file(e.path(), s.tables / e.path().filename());
    for (const char* f : {"report.md", "diff.json", "cases.csv"}) std::ofstream(s.ref / f) << "x";
    json::write_file(
        (s.ref / "stamp.json").string(),
        json::Object{{"depends_on", exp::reference_dependencies("quick", s.tables.string())}});
    return s;
}

// A quick results file of `case_name` made with packing seed `seed`, with these summary values.
void fake_quick_result(const fs::path& dir, const std::string& case_name, int seed,
                       const std::map<std::string, double>& summary) {
    const exp::Case& c = exp::find_case(case_name);
    exp::Fidelity f = exp::load_fidelity("quick");
    f.seed = seed;
    exp::RunRecord rec;
    rec.series["t"] = {0, 1e-3};
    rec.summary = summary;
    rec.attrs_num["wall_time"] = 10;
    rec.attrs_num["particle_steps"] = 1e9;
    rec.attrs_str["end_reason"] = "test";
    fs::create_directories(dir);
    exp::write_results(exp::result_path(dir.string(), c.name), c, f, rec);
}

}  // namespace

// `reference --compare`: the same printed number, within the realisation band (twice the RMS of
// the trade study's seed-to-seed differences, per variant), outside it, or not judged.
TEST(Reference, CompareJudgesEachMetricAgainstTheRealisationBand) {
    const fs::path d = test::scratch_dir("ref_compare");
    const fs::path ref = d / "reference", trade = d / "tradeoff", mine = d / "results";
    fs::create_directories(ref);
    fs::create_directories(trade);
    json::write_file(
        (ref / "stamp.json").string(),
        json::Object{{"depends_on", exp::reference_dependencies("quick", ref::reference_dir())}});
    std::ofstream(ref / "cases.csv")
        << "case,state,fidelity,git_revision,wall_time_s,particle_steps,simulated_time_s,"
           "end_reason,u_f_max,F_R1_peak,F_R2_peak,runup_R1_max\n"
           "mono-d10-a35-baffle,current,quick,abc,1,1,1,\"a, b\",3.5,200,100,0.3\n"
           "mono-d10-a35-free,current,quick,abc,1,1,1,x,4,,,\n"
           "mono-d8-a35-free,current,quick,abc,1,1,1,x,4,,,\n";
    // Baffle: F_R1 differences +0.1 and 0 -> band 2 sqrt(0.005) = 0.1414; free: u_f 0.03 -> 0.06.
    auto rung = [](const char* name, json::Object effect) {
        return json::Object{{"name", name},
                            {"ladder", "realisation"},
                            {"status", "done"},
                            {"effect_vs_base", std::move(effect)}};
    };
    json::write_file(
        (trade / "mono-d10-a35-baffle.json").string(),
        json::Object{
            {"case", "mono-d10-a35-baffle"},
            {"rungs",
             json::Array{
                 rung("seed2", {{"F_R1_peak", 0.1}}),
                 rung("seed3", {{"F_R1_peak", 0.0}, {"F_R2_peak", nullptr}}),
                 json::Object{{"name", "E5GPa"}, {"ladder", "young"}, {"status", "done"}}}}});
    json::write_file((trade / "mono-d10-a35-free.json").string(),
                     json::Object{{"case", "mono-d10-a35-free"},
                                  {"rungs", json::Array{rung("seed2", {{"u_f_max", 0.03}})}}});
    const exp::Bands bands = exp::realisation_bands(trade.string());
    ASSERT_EQ(bands.at("baffle").size(), 1u);  // a null difference is no measurement
    EXPECT_NEAR(bands.at("baffle").at("F_R1_peak").band, 2 * std::sqrt(0.005), 1e-12);
    EXPECT_EQ(bands.at("baffle").at("F_R1_peak").rungs.size(), 2u);
    EXPECT_NEAR(bands.at("free").at("u_f_max").band, 0.06, 1e-12);

    // Seed 2: F_R1 +10 % (within 14.1 %), run-up the same, F_R2 +30 % (no band: not judged), u_f
    // of the baffle run +1 % (no baffle band for u_f: not judged); the free's u_f +10 % (outside
    // 6 %). mono-d8-a35-free has no result.
    fake_quick_result(
        mine, "mono-d10-a35-baffle", 2,
        {{"F_R1_peak", 220}, {"F_R2_peak", 130}, {"runup_R1_max", 0.3}, {"u_f_max", 3.535}});
    fake_quick_result(mine, "mono-d10-a35-free", 2, {{"u_f_max", 4.4}});
    exp::CompareRequest q;
    q.results_dir = mine.string();
    q.reference_out = ref.string();
    q.tradeoff_dir = trade.string();
    q.seed = 2;
    const exp::Comparison c = exp::compare_with_reference(q);
    EXPECT_EQ(c.cases, 2);
    EXPECT_EQ(c.cases_missing, 1);
    EXPECT_EQ(c.same, 1);
    EXPECT_EQ(c.within, 1);
    EXPECT_EQ(c.outside, 1);
    EXPECT_EQ(c.not_judged, 2);
    const size_t out = c.text.find("outside the band:\n");
    ASSERT_NE(out, std::string::npos) << c.text;
    const std::string line = c.text.substr(out + 18);
    EXPECT_EQ(line.rfind("  mono-d10-a35-free ", 0), 0u) << c.text;
    EXPECT_NE(line.find(" u_f_max "), std::string::npos) << c.text;
    EXPECT_NE(line.find("+10.0 % (band 6.0 %)"), std::string::npos) << c.text;
    EXPECT_EQ(c.text.find("pending rerun"), std::string::npos) << c.text;
    // A reference whose rerun is pending says so, and names the judge of a changed engine.
    std::ofstream(ref / "pending.json") << R"({"stale": {"engine_physics": "roundings"}})";
    const std::string pend = exp::compare_with_reference(q).text;
    EXPECT_NE(pend.find("stale until its pending rerun (pending.json): engine_physics;"),
              std::string::npos)
        << pend;
    EXPECT_NE(pend.find("noise --equivalence"), std::string::npos) << pend;
    fs::remove(ref / "pending.json");

    // The same, machine-readable: one record per metric with its verdict.
    EXPECT_EQ(c.json.at("counts").at("outside").number(), 1);
    int outside = 0;
    for (const auto& rec : c.json.at("metrics").array())
        if (rec.at("verdict").string() == "outside") {
            ++outside;
            EXPECT_EQ(rec.at("case").string(), "mono-d10-a35-free");
            EXPECT_EQ(rec.at("metric").string(), "u_f_max");
            EXPECT_NEAR(rec.at("difference").number(), 0.1, 1e-12);
            EXPECT_NEAR(rec.at("band").number(), 0.06, 1e-12);
        }
    EXPECT_EQ(outside, 1);
    EXPECT_EQ(c.json.at("metrics").array().size(), 5u);  // 1 same, 1 within, 1 outside, 2 not

    // The same results read as the profile's own seed are not current: nothing is compared.
    q.seed = 0;
    const exp::Comparison none = exp::compare_with_reference(q);
    EXPECT_EQ(none.cases, 0);
    EXPECT_NE(none.text.find("--seed"), std::string::npos) << none.text;

    q.reference_out = (d / "nowhere").string();
    const std::string m = test::message_of([&] { exp::compare_with_reference(q); });
    EXPECT_NE(m.find("is not a reference folder"), std::string::npos) << m;
}

// The committed reference is current, or stale only in the ways its declared rerun
// (reports/reference/pending.json) says; a declaration that no longer holds fails too.
TEST(Reference, CommittedReferenceIsCurrentOrItsRerunIsDeclared) {
    const fs::path dir = fs::path(BB_SOURCE_DIR) / "reports" / "reference";
    const auto stale = exp::undeclared_staleness(dir.string(), ref::reference_dir());
    std::string why;
    for (const auto& s : stale) why += "\n  " + s;
    EXPECT_TRUE(stale.empty()) << dir.string() << " is stale:" << why
                               << "\nregenerate it: make reproduce FIDELITY=quick JOBS=2 && make "
                                  "reference FIDELITY=quick (or declare the rerun in "
                                  "pending.json)";
}

TEST(Reference, APendingRerunExcusesOnlyWhatItDeclares) {
    const Stamped s = stamped("ref_pending");
    auto pend = [&](const std::string& text) { std::ofstream(s.ref / "pending.json") << text; };
    // Current, nothing declared: nothing to say.
    EXPECT_TRUE(exp::undeclared_staleness(s.ref.string(), s.tables.string()).empty());
    // A changed tolerance, declared: excused.
    std::ofstream(s.tables / "tolerances.csv", std::ios::app) << "Table 3,u_f_max,0.5,,loosened\n";
    pend(R"({"stale": {"tables": "the claims of the rerun"}})");
    EXPECT_TRUE(exp::undeclared_staleness(s.ref.string(), s.tables.string()).empty());
    EXPECT_EQ(exp::reference_pending(s.ref.string()).at("tables"), "the claims of the rerun");
    // A declaration that does not hold (the probes are current) is a line of its own.
    pend(R"({"stale": {"tables": "claims", "probes_key": "new choices"}})");
    auto lines = exp::undeclared_staleness(s.ref.string(), s.tables.string());
    ASSERT_EQ(lines.size(), 1u);
    EXPECT_NE(lines[0].find("declares probes_key stale, but it is current"), std::string::npos)
        << lines[0];
    // Another staleness than the declared one is not excused.
    pend(R"({"stale": {"definitions": "a metric"}})");
    lines = exp::undeclared_staleness(s.ref.string(), s.tables.string());
    ASSERT_EQ(lines.size(), 2u);
    EXPECT_EQ(lines[0].rfind("tables:", 0), 0u) << lines[0];
    // A malformed declaration is refused by name.
    pend(R"({"stale": {"engine": "x"}})");
    std::string m = test::message_of([&] { exp::reference_pending(s.ref.string()); });
    EXPECT_NE(m.find("\"engine\" is not a dependency"), std::string::npos) << m;
    pend(R"({"stale": {"tables": ""}})");
    m = test::message_of([&] { exp::reference_pending(s.ref.string()); });
    EXPECT_NE(m.find("needs the reason"), std::string::npos) << m;
}

TEST(Reference, AFreshStampIsCurrent) {
    const Stamped s = stamped("ref_fresh");
    EXPECT_TRUE(exp::reference_staleness(s.ref.string(), s.tables.string()).empty());
}

TEST(Reference, AChangedToleranceIsStale) {
    const Stamped s = stamped("ref_tol");
    std::ofstream(s.tables / "tolerances.csv", std::ios::app) << "Table 3,u_f_max,0.5,,loosened\n";
    const auto stale = exp::reference_staleness(s.ref.string(), s.tables.string());
    ASSERT_EQ(stale.size(), 1u);
    EXPECT_EQ(stale[0].rfind("tables:", 0), 0u) << stale[0];
}

TEST(Reference, AnotherProbeKeyOrAMissingFileIsStale) {
    const Stamped s = stamped("ref_key");
    json::Value st = json::parse_file((s.ref / "stamp.json").string());
    st.object_mut()["depends_on"].object_mut()["probes_key"] = "probes=2 fidelity={} choices={}";
    json::write_file((s.ref / "stamp.json").string(), st);
    fs::remove(s.ref / "cases.csv");
    const auto stale = exp::reference_staleness(s.ref.string(), s.tables.string());
    ASSERT_EQ(stale.size(), 2u);
    EXPECT_EQ(stale[0].rfind("probes_key:", 0), 0u) << stale[0];
    EXPECT_EQ(stale[1], "no cases.csv");
}

// What the reference ships names no machine's path: a results folder outside the checkout
// becomes DIR_results (given absolute, or as written), the source tree's paths become relative.
TEST(Reference, ShippedTextNamesNoMachinePath) {
    const std::string src = std::string(BB_SOURCE_DIR) + "/";
    const std::string text = "results: /srv/studies/seed1, tables: " + src +
                             "reference_tables; File: `" + src +
                             "experiments/tradeoff/a.json`; /srv/studies/seed1/tradeoff holds none";
    EXPECT_EQ(exp::portable_text(text, "/srv/studies/seed1"),
              "results: DIR_results, tables: reference_tables; File: "
              "`experiments/tradeoff/a.json`; DIR_results/tradeoff holds none");
    EXPECT_EQ(exp::portable_text("results: results", "results"), "results: results");
}

// The committed reference's text files name no machine's path (pictures embedded in index.html
// aside: base64 may spell anything).
TEST(Reference, CommittedReferenceNamesNoMachinePath) {
    const fs::path dir = fs::path(BB_SOURCE_DIR) / "reports" / "reference";
    for (const auto& e : fs::directory_iterator(dir)) {
        const std::string ext = e.path().extension().string();
        if (ext != ".md" && ext != ".json" && ext != ".txt" && ext != ".csv" && ext != ".html")
            continue;
        std::ifstream in(e.path());
        std::string t((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        for (size_t a = t.find("base64,"); a != std::string::npos; a = t.find("base64,", a)) {
            const size_t b = t.find_first_of("\"')", a);
            t.erase(a, (b == std::string::npos ? t.size() : b) - a);
        }
        EXPECT_EQ(t.find(BB_SOURCE_DIR), std::string::npos) << e.path();
        for (const char* prefix : {"/home/", "/root/", "/tmp/", "/work/", "/Users/"})
            EXPECT_EQ(t.find(prefix), std::string::npos) << e.path() << " names " << prefix;
    }
}

TEST(Reference, NoStampIsStaleAndShippingWithoutAReportIsRefused) {
    const fs::path d = test::scratch_dir("ref_none");
    const auto stale = exp::reference_staleness(d.string(), ref::reference_dir());
    ASSERT_EQ(stale.size(), 1u);
    EXPECT_NE(stale[0].find("never made"), std::string::npos) << stale[0];
    exp::ShipRequest r;
    r.results_dir = d.string();
    r.report_dir = (d / "no-report").string();
    r.out_dir = (d / "out").string();
    const std::string m = test::message_of([&] { exp::ship_reference(r); });
    EXPECT_NE(m.find("report.md' is missing"), std::string::npos) << m;
    EXPECT_FALSE(fs::exists(d / "out"));
}

// What makes a number is in the stamp: another scene, profile or engine physics than the stamp's
// is a staleness line of its own, and pending.json may declare each.
TEST(Reference, AnotherSceneProfileOrEnginePhysicsIsStale) {
    const Stamped s = stamped("ref_scene");
    const fs::path stamp = s.ref / "stamp.json";
    const json::Value fresh = json::parse_file(stamp.string());
    for (const char* k : {"scene", "profile", "engine_physics"}) {
        json::Value st = fresh;
        st.object_mut()["depends_on"].object_mut()[k] = "another";
        json::write_file(stamp.string(), st);
        const auto stale = exp::reference_staleness(s.ref.string(), s.tables.string());
        ASSERT_EQ(stale.size(), 1u) << k;
        EXPECT_EQ(stale[0].rfind(std::string(k) + ":", 0), 0u) << stale[0];
        std::ofstream(s.ref / "pending.json")
            << "{\"stale\": {\"" << k << "\": \"a planned rerun\"}}";
        EXPECT_TRUE(exp::undeclared_staleness(s.ref.string(), s.tables.string()).empty()) << k;
        fs::remove(s.ref / "pending.json");
    }
    // A stamp made before these fields existed is stale in each.
    json::Value old = fresh;
    for (const char* k : {"scene", "profile", "engine_physics"})
        old.object_mut()["depends_on"].object_mut().erase(k);
    json::write_file(stamp.string(), old);
    EXPECT_EQ(exp::reference_staleness(s.ref.string(), s.tables.string()).size(), 3u);
}

// The stamp's scene and profile follow what build_scene and the profile are made of: the width
// rule and every width it can pick with its scaling (by hand: quick's narrowest width is one
// 0.1 m period of the paper's 0.3 m flume, so 3; its widest three periods, so 1), the baffle
// layout and the stiffness; the engine's physics version is the engine's.
TEST(Reference, TheStampFollowsTheSceneTheProfileAndThePhysics) {
    const exp::Fidelity q = exp::load_fidelity("quick");
    const json::Value scene = exp::scene_parameters(q);
    EXPECT_EQ(scene.at("min_width_diameters").number(), q.min_width_diameters);
    const json::Array& widths = scene.at("widths").array();
    ASSERT_EQ(widths.size(), 3u);
    EXPECT_NEAR(widths.front().at("width_scale").number(), 0.3 / 0.1, 1e-15);
    EXPECT_NEAR(widths.front().at("width").number(), 0.1, 1e-15);
    EXPECT_NEAR(widths.back().at("width_scale").number(), 1.0, 1e-15);
    const json::Value base = exp::reference_dependencies(q, ref::reference_dir());
    auto differs = [&](const exp::Fidelity& f, const char* k) {
        return exp::reference_dependencies(f, ref::reference_dir()).at(k).string() !=
               base.at(k).string();
    };
    exp::Fidelity wide = q;  // three periods forced: width 0.3 m, width_scale 1, no rule
    wide.periods = 3;
    wide.periods_forced = true;
    ASSERT_EQ(exp::scene_parameters(wide).at("widths").array().size(), 1u);
    EXPECT_NEAR(exp::scene_parameters(wide).at("widths").array()[0].at("width_scale").number(), 1.0,
                1e-15);
    EXPECT_TRUE(differs(wide, "scene"));
    EXPECT_TRUE(differs(wide, "profile"));
    exp::Fidelity rule = q;  // another width rule
    rule.min_width_diameters = q.min_width_diameters + 5;
    EXPECT_TRUE(differs(rule, "scene"));
    EXPECT_TRUE(differs(rule, "profile"));
    exp::Fidelity aligned = q;  // a choice of the scene, not of the profile
    aligned.choices.r2_layout = "aligned";
    EXPECT_TRUE(differs(aligned, "scene"));
    EXPECT_FALSE(differs(aligned, "profile"));
    exp::Fidelity soft = q;  // another floor of the softened moduli: other materials
    soft.young_floor = 1e7;
    EXPECT_TRUE(differs(soft, "scene"));
    exp::Fidelity later = q;  // a profile field the scene does not read
    later.max_time = 4;
    EXPECT_FALSE(differs(later, "scene"));
    EXPECT_TRUE(differs(later, "profile"));
    EXPECT_EQ(base.at("engine_physics").string(), std::to_string(engine::kPhysicsVersion));
}
