// reports/reference/ (the committed "what you should get"): current against the code and tables
// of now, and a change of a table, a tolerance or the probes' key is detected.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "io/error.hpp"
#include "io/json.hpp"
#include "reference.hpp"
#include "reference_tables.hpp"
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

}  // namespace

TEST(Reference, CommittedReferenceIsCurrent) {
    const fs::path dir = fs::path(BB_SOURCE_DIR) / "reports" / "reference";
    const auto stale = exp::reference_staleness(dir.string(), ref::reference_dir());
    std::string why;
    for (const auto& s : stale) why += "\n  " + s;
    EXPECT_TRUE(stale.empty()) << dir.string() << " is stale:" << why
                               << "\nregenerate it: make reproduce FIDELITY=quick JOBS=2 && make "
                                  "reference FIDELITY=quick";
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
