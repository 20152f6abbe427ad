// Checks of reference_tables/: the published numbers of Tables 1–8 as loaded by bb::ref, their
// internal consistency (the paper prints some numbers twice or derives them from others), and the
// schemas of claims.csv and tolerances.csv. Where the paper disagrees with itself the test prints
// the cases and compares them with a known list, so that a transcription change is caught.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "io/csv.hpp"
#include "reference_tables.hpp"

namespace {

using bb::ref::Key;
using bb::ref::Row;

const std::vector<double> kSizes = {7, 8, 10, 12.5, 14, 16};
const std::vector<double> kMonoSlopes = {25, 30, 35, 40, 45};
const std::vector<double> kBiSlopes = {25, 35, 45};
const std::vector<std::string> kPsds = {"PSD1", "PSD2", "PSD3", "PSD4", "PSD5", "PSD6"};
constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.81;

std::string dir() { return bb::ref::reference_dir(BB_SOURCE_DIR "/reference_tables"); }

const std::vector<Row>& all_rows() {
    static const std::vector<Row> rows = bb::ref::load_all(dir());
    return rows;
}

std::string fmt(double v, int digits = 3) {
    std::ostringstream s;
    s.precision(digits);
    s << std::fixed << v;
    return s.str();
}

std::string size_name(double d) {
    std::ostringstream s;
    s << d << " mm";
    return s.str();
}

std::string deg(double a) {
    std::ostringstream s;
    s << a << "°";
    return s.str();
}

// The value as printed (the CSV text), keyed by file path and line.
const std::string& printed(const Row& r) {
    static std::map<std::string, bb::csv::Table> cache;
    auto it = cache.find(r.file);
    if (it == cache.end()) it = cache.emplace(r.file, bb::csv::read_file(r.file)).first;
    const bb::csv::Table& t = it->second;
    for (size_t i = 0; i < t.size(); ++i)
        if (t.line_of_row[i] == r.line) return t.field(i, "value");
    throw std::runtime_error("no line " + std::to_string(r.line) + " in " + r.file);
}

// Half a unit of the last printed digit of a plain decimal ("0.035" -> 0.0005, "4" -> 0.5).
double half_step(const std::string& text) {
    const auto dot = text.find('.');
    const int decimals = dot == std::string::npos ? 0 : static_cast<int>(text.size() - dot - 1);
    return 0.5 * std::pow(10.0, -decimals);
}

const Row& get(const Key& k) {
    const Row* r = bb::ref::find(all_rows(), k);
    if (!r) throw std::runtime_error("missing reference row for " + k.quantity);
    return *r;
}

Key mono(const std::string& q, double d, double slope, const std::string& row = "") {
    return Key{q, "mono", d, "", slope, row};
}
Key param(const std::string& q) { return Key{q, "", std::nullopt, "", std::nullopt, ""}; }
Key fraction(double d, const std::string& psd) {
    return Key{"mass_fraction", "bi", d, psd, std::nullopt, ""};
}
Key bi(const std::string& q, const std::string& psd, double slope, const std::string& row = "") {
    return Key{q, "bi", std::nullopt, psd, slope, row};
}

std::string key_string(const Row& r) {
    std::ostringstream s;
    s << r.source << "|" << r.family << "|" << r.diameter_mm << "|" << r.psd << "|" << r.slope_deg
      << "|" << r.row << "|" << r.quantity;
    return s.str();
}

void expect_same_list(const std::string& what, std::vector<std::string> found,
                      std::vector<std::string> known) {
    std::sort(found.begin(), found.end());
    std::sort(known.begin(), known.end());
    std::cout << what << ": " << found.size() << " case(s)\n";
    EXPECT_EQ(found, known) << what << ": the list of paper-internal disagreements changed";
}

// ---------------------------------------------------------------------------------------------
// Tables as loaded

TEST(ReferenceTables, RowCountsPerTable) {
    const std::map<std::string, size_t> expected = {
        {"table1_dem_parameters.csv", 17},   // 17 parameters
        {"table2_psd.csv", 12},              // 2 sizes x 6 PSDs
        {"table3_free_flow_mono.csv", 90},   // 6 sizes x 5 slopes x 3 quantities
        {"table4_frontal_mono.csv", 90},     // 6 sizes x 5 slopes x 3 quantities
        {"table5_free_flow_bi.csv", 54},     // 6 PSDs x 3 slopes x 3 quantities
        {"table6_peak_force_mono.csv", 60},  // 6 sizes x 5 slopes x 2 rows
        {"table7_runup_mono.csv", 60},       // 6 sizes x 5 slopes x 2 rows
        {"table8_bi_force_runup.csv", 54}};  // 6 PSDs x 3 slopes x (2 forces + 1 run-up)
    ASSERT_EQ(bb::ref::table_files().size(), expected.size());
    size_t total = 0;
    for (const auto& f : bb::ref::table_files()) {
        ASSERT_TRUE(expected.count(f)) << f;
        const auto rows = bb::ref::load(f, dir());
        EXPECT_EQ(rows.size(), expected.at(f)) << f;
        total += rows.size();
        const std::string source = "Table " + f.substr(5, 1);
        for (const auto& r : rows) {
            EXPECT_EQ(r.source, source) << r.file << ":" << r.line;
            EXPECT_FALSE(r.note.empty()) << r.file << ":" << r.line;
            EXPECT_TRUE(std::isfinite(r.value)) << r.file << ":" << r.line;
        }
    }
    EXPECT_EQ(all_rows().size(), total);
}

TEST(ReferenceTables, EveryKeyOnce) {
    std::set<std::string> seen;
    for (const auto& r : all_rows())
        EXPECT_TRUE(seen.insert(key_string(r)).second)
            << "duplicate key " << key_string(r) << " at " << r.file << ":" << r.line;

    // And every expected key is there (with the counts above this is exact coverage).
    for (const char* q :
         {"particle_diameter_min", "particle_diameter_max", "particle_density",
          "particle_young_modulus", "particle_poisson_ratio", "restitution", "particle_friction",
          "particle_rolling_friction", "wall_friction", "wall_rolling_friction", "barrier_density",
          "flume_density", "barrier_young_modulus", "flume_young_modulus", "wall_poisson_ratio",
          "gravity", "time_step"})
        EXPECT_NE(bb::ref::find(all_rows(), param(q)), nullptr) << q;
    for (const std::string& p : kPsds)
        for (double d : {8.0, 16.0}) EXPECT_NE(bb::ref::find(all_rows(), fraction(d, p)), nullptr);
    for (double d : kSizes)
        for (double a : kMonoSlopes) {
            for (const char* q : {"h_f_max", "N_Fr", "h_f_fro", "N_Fr_prime"})
                EXPECT_NE(bb::ref::find(all_rows(), mono(q, d, a)), nullptr) << q << d << " " << a;
            int u_rows = 0;  // u_f_max is printed in Table 3 and again in Table 4
            for (const auto& r : all_rows())
                if (r.quantity == "u_f_max" && r.family == "mono" && r.diameter_mm == d &&
                    r.slope_deg == a)
                    ++u_rows;
            EXPECT_EQ(u_rows, 2) << d << " " << a;
            for (const char* rr : {"R1", "R2"}) {
                EXPECT_NE(bb::ref::find(all_rows(), mono("F_peak", d, a, rr)), nullptr);
                EXPECT_NE(bb::ref::find(all_rows(), mono("h_r_peak", d, a, rr)), nullptr);
            }
        }
    for (const std::string& p : kPsds)
        for (double a : kBiSlopes) {
            for (const char* q : {"u_f_max", "h_f_max", "N_Fr"})
                EXPECT_NE(bb::ref::find(all_rows(), bi(q, p, a)), nullptr) << q << p << a;
            EXPECT_NE(bb::ref::find(all_rows(), bi("F_peak", p, a, "R1")), nullptr);
            EXPECT_NE(bb::ref::find(all_rows(), bi("F_peak", p, a, "R2")), nullptr);
            EXPECT_NE(bb::ref::find(all_rows(), bi("h_r_peak", p, a, "R1")), nullptr);
            EXPECT_EQ(bb::ref::find(all_rows(), bi("h_r_peak", p, a, "R2")), nullptr);
        }
}

TEST(ReferenceTables, UnitsConsistent) {
    const std::map<std::string, std::string> unit = {{"u_f_max", "m/s"},
                                                     {"h_f_max", "m"},
                                                     {"h_f_fro", "m"},
                                                     {"N_Fr", "-"},
                                                     {"N_Fr_prime", "-"},
                                                     {"F_peak", "N"},
                                                     {"h_r_peak", "m"},
                                                     {"mass_fraction", "-"},
                                                     {"particle_diameter_min", "m"},
                                                     {"particle_diameter_max", "m"},
                                                     {"particle_density", "kg/m3"},
                                                     {"barrier_density", "kg/m3"},
                                                     {"flume_density", "kg/m3"},
                                                     {"particle_young_modulus", "Pa"},
                                                     {"barrier_young_modulus", "Pa"},
                                                     {"flume_young_modulus", "Pa"},
                                                     {"particle_poisson_ratio", "-"},
                                                     {"wall_poisson_ratio", "-"},
                                                     {"restitution", "-"},
                                                     {"particle_friction", "-"},
                                                     {"particle_rolling_friction", "-"},
                                                     {"wall_friction", "-"},
                                                     {"wall_rolling_friction", "-"},
                                                     {"gravity", "m/s2"},
                                                     {"time_step", "s"}};
    for (const auto& r : all_rows()) {
        ASSERT_TRUE(unit.count(r.quantity))
            << "unknown quantity " << r.quantity << " at " << r.file << ":" << r.line;
        EXPECT_EQ(r.unit, unit.at(r.quantity)) << r.file << ":" << r.line;
        EXPECT_GT(r.value, 0.0) << r.file << ":" << r.line;
        if (r.source == "Table 1") {
            EXPECT_TRUE(r.family.empty()) << r.file << ":" << r.line;
        } else {
            EXPECT_TRUE(r.family == "mono" || r.family == "bi") << r.file << ":" << r.line;
        }
        if (r.family == "mono") {
            EXPECT_TRUE(r.psd.empty() && std::isfinite(r.diameter_mm)) << r.file << ":" << r.line;
        }
    }
    // A few Table 1 cells the engine relies on, in SI units.
    EXPECT_DOUBLE_EQ(bb::ref::value(all_rows(), param("wall_friction")), 0.364);
    EXPECT_DOUBLE_EQ(bb::ref::value(all_rows(), param("particle_young_modulus")), 50e9);
    EXPECT_DOUBLE_EQ(bb::ref::value(all_rows(), param("flume_young_modulus")), 71e9);
    EXPECT_DOUBLE_EQ(bb::ref::value(all_rows(), param("time_step")), 1e-6);
    EXPECT_DOUBLE_EQ(bb::ref::value(all_rows(), param("gravity")), kG);
}

TEST(ReferenceTables, Table2FractionsSumToOne) {
    double previous8 = 2.0;
    for (const std::string& p : kPsds) {
        const double f8 = bb::ref::value(all_rows(), fraction(8.0, p));
        const double f16 = bb::ref::value(all_rows(), fraction(16.0, p));
        EXPECT_NEAR(f8 + f16, 1.0, 1e-12) << p;
        EXPECT_LT(f8, previous8) << p << ": 8 mm share must fall from PSD1 to PSD6";
        previous8 = f8;
    }
}

// ---------------------------------------------------------------------------------------------
// The paper against itself

struct FroudeCheck {
    std::string name;
    const Row* u;
    const Row* h;
    const Row* n;
    double slope;
};

// Recomputes N = u / sqrt(g h cos theta) and returns the cases outside the rounding bound
// |dN/du| du + |dN/dh| dh + dN_printed (half a unit of each last printed digit).
std::vector<std::string> froude_disagreements(const std::string& table,
                                              const std::vector<FroudeCheck>& cells) {
    std::vector<std::string> keys;
    double worst = 0.0;
    std::string worst_name;
    for (const auto& c : cells) {
        const double u = c.u->value, h = c.h->value;
        const double n = u / std::sqrt(kG * h * std::cos(c.slope * kPi / 180.0));
        const double bound = n / u * half_step(printed(*c.u)) +
                             0.5 * n / h * half_step(printed(*c.h)) + half_step(printed(*c.n));
        const double diff = std::fabs(n - c.n->value);
        if (diff / bound > worst) {
            worst = diff / bound;
            worst_name = c.name;
        }
        if (diff > bound) {
            keys.push_back(c.name);
            std::cout << c.name << ": printed " << printed(*c.n) << ", recomputed " << fmt(n, 2)
                      << " from u=" << printed(*c.u) << " h=" << printed(*c.h) << " (bound ±"
                      << fmt(bound, 3) << ")\n";
        }
    }
    std::cout << table << ": " << cells.size()
              << " cells, largest |printed - recomputed| / bound = " << fmt(worst, 2) << " ("
              << worst_name << ")\n";
    return keys;
}

TEST(PaperConsistency, FroudeNumbersRecompute) {
    std::vector<FroudeCheck> t3, t4, t5;
    for (double a : kMonoSlopes)
        for (double d : kSizes) {
            const std::string name = size_name(d) + " " + deg(a);
            const Row* u3 = nullptr;
            const Row* u4 = nullptr;
            for (const auto& r : all_rows())
                if (r.quantity == "u_f_max" && r.family == "mono" && r.diameter_mm == d &&
                    r.slope_deg == a)
                    (r.source == "Table 3" ? u3 : u4) = &r;
            ASSERT_TRUE(u3 && u4);
            t3.push_back(
                {"Table 3 " + name, u3, &get(mono("h_f_max", d, a)), &get(mono("N_Fr", d, a)), a});
            t4.push_back({"Table 4 " + name, u4, &get(mono("h_f_fro", d, a)),
                          &get(mono("N_Fr_prime", d, a)), a});
        }
    for (double a : kBiSlopes)
        for (const std::string& p : kPsds)
            t5.push_back({"Table 5 " + p + " " + deg(a), &get(bi("u_f_max", p, a)),
                          &get(bi("h_f_max", p, a)), &get(bi("N_Fr", p, a)), a});
    // Known paper-internal disagreements beyond the rounding bound: none in any of the three
    // tables (Table 5's depths, printed to 0.01 m, give bounds of ±0.2–0.4).
    expect_same_list("Table 3 N_Fr beyond rounding", froude_disagreements("Table 3", t3), {});
    expect_same_list("Table 4 N'_Fr beyond rounding", froude_disagreements("Table 4", t4), {});
    expect_same_list("Table 5 N_Fr beyond rounding", froude_disagreements("Table 5", t5), {});
}

TEST(PaperConsistency, VelocityPrintedTwiceAgrees) {
    std::vector<std::string> differ;
    for (double d : kSizes)
        for (double a : kMonoSlopes) {
            std::vector<const Row*> u;
            for (const auto& r : all_rows())
                if (r.quantity == "u_f_max" && r.family == "mono" && r.diameter_mm == d &&
                    r.slope_deg == a)
                    u.push_back(&r);
            ASSERT_EQ(u.size(), 2u);
            if (printed(*u[0]) != printed(*u[1])) {
                differ.push_back(size_name(d) + " " + deg(a));
                std::cout << size_name(d) << " " << deg(a) << ": " << u[0]->source << " "
                          << printed(*u[0]) << " vs " << u[1]->source << " " << printed(*u[1])
                          << "\n";
            }
        }
    expect_same_list("Table 3 vs Table 4 u_f_max", differ, {});
}

TEST(PaperConsistency, TextClaimsAgainstTables) {
    // "the force acting on R2 is reduced by more than 50%" (Fig. 5b, Conclusion 5).
    std::vector<std::string> r2_not_halved;
    for (double d : kSizes)
        for (double a : kMonoSlopes) {
            const double q =
                get(mono("F_peak", d, a, "R2")).value / get(mono("F_peak", d, a, "R1")).value;
            if (q >= 0.5) {
                r2_not_halved.push_back("Table 6 " + size_name(d) + " " + deg(a));
                std::cout << "Table 6 " << size_name(d) << " " << deg(a) << ": R2/R1 = " << fmt(q)
                          << " (text: reduced by more than 50%)\n";
            }
        }
    for (const std::string& p : kPsds)
        for (double a : kBiSlopes) {
            const double q =
                get(bi("F_peak", p, a, "R2")).value / get(bi("F_peak", p, a, "R1")).value;
            if (q >= 0.5) {
                r2_not_halved.push_back("Table 8 " + p + " " + deg(a));
                std::cout << "Table 8 " << p << " " << deg(a) << ": R2/R1 = " << fmt(q) << "\n";
            }
        }
    expect_same_list("R2 force not reduced by more than 50%", r2_not_halved,
                     {"Table 6 7 mm 30°", "Table 6 8 mm 30°"});

    // "N'_Fr is larger than N_Fr" (Table 4 discussion).
    std::vector<std::string> not_larger;
    for (double d : kSizes)
        for (double a : kMonoSlopes)
            if (!(get(mono("N_Fr_prime", d, a)).value > get(mono("N_Fr", d, a)).value))
                not_larger.push_back(size_name(d) + " " + deg(a));
    expect_same_list("N'_Fr not larger than N_Fr", not_larger, {});

    // "the impact force of bidisperse granular flows is bound by the force of 8- and 16-mm
    // particle flows" (Fig. 7a), R1 peaks of Table 8 against Table 6.
    std::vector<std::string> outside;
    for (const std::string& p : kPsds)
        for (double a : kBiSlopes) {
            const double f = get(bi("F_peak", p, a, "R1")).value;
            const double f8 = get(mono("F_peak", 8, a, "R1")).value;
            const double f16 = get(mono("F_peak", 16, a, "R1")).value;
            if (f < std::min(f8, f16) || f > std::max(f8, f16)) outside.push_back(p + " " + deg(a));
        }
    expect_same_list("bidisperse R1 force outside [8 mm, 16 mm]", outside, {});

    // "for a slope of 25°, the force exerted by 16-mm particles is almost twice that exerted by
    // 7-mm particles": the tables give 1.73.
    const double ratio =
        get(mono("F_peak", 16, 25, "R1")).value / get(mono("F_peak", 7, 25, "R1")).value;
    std::cout << "Table 6 R1 16 mm / 7 mm at 25°: " << fmt(ratio) << " (text: almost twice)\n";
    EXPECT_NEAR(ratio, 1.725, 0.001);

    // A force value printed twice in one column of Table 6 (four significant digits).
    std::vector<std::string> repeated;
    for (double d : kSizes)
        for (const char* rr : {"R1", "R2"})
            for (size_t i = 0; i < kMonoSlopes.size(); ++i)
                for (size_t j = i + 1; j < kMonoSlopes.size(); ++j) {
                    const Row& a = get(mono("F_peak", d, kMonoSlopes[i], rr));
                    const Row& b = get(mono("F_peak", d, kMonoSlopes[j], rr));
                    if (printed(a) == printed(b)) {
                        repeated.push_back(size_name(d) + " " + rr + " " + deg(kMonoSlopes[i]) +
                                           "=" + deg(kMonoSlopes[j]));
                        std::cout << "Table 6 " << size_name(d) << " " << rr << ": " << printed(a)
                                  << " printed at both " << deg(kMonoSlopes[i]) << " and "
                                  << deg(kMonoSlopes[j]) << "\n";
                    }
                }
    expect_same_list("Table 6 value repeated in one column", repeated, {"10 mm R2 35°=40°"});
}

// ---------------------------------------------------------------------------------------------
// claims.csv and tolerances.csv

bool parses_as_number(const std::string& s, double& out) {
    if (s.empty()) return false;
    char* end = nullptr;
    out = std::strtod(s.c_str(), &end);
    return end != s.c_str() && *end == '\0';
}

bool valid_case(const std::string& c) {
    static const std::set<std::string> groups = {
        "all", "all-mono-baffle", "all-mono-free", "all-bi-baffle", "all-bi-free", "model"};
    static const std::regex mono_re(
        R"(mono-d(7|8|10|12\.5|14|16)-a(25|30|35|40|45)-(baffle|free))");
    static const std::regex bi_re(R"(bi-psd[1-6]-a(25|35|45)-(baffle|free))");
    return groups.count(c) || std::regex_match(c, mono_re) || std::regex_match(c, bi_re);
}

TEST(Claims, SchemaAndBounds) {
    const auto t = bb::csv::read_file((std::filesystem::path(dir()) / "claims.csv").string());
    const std::vector<std::string> header = {
        "id",        "source", "statement", "cases", "metric",           "comparison",
        "published", "lower",  "upper",     "unit",  "tolerance_reason", "how_compared"};
    ASSERT_EQ(t.header, header);
    ASSERT_GT(t.size(), 0u);
    // refit: our refit's 95 % interval around the published coefficient (reports/README.md);
    // none: shown, never judged (the row's tolerance_reason says why).
    // noise_approx / noise_less_than: the band is our measured scatter of one run (the noise
    // model), around the printed number or beyond the stated bound.
    const std::set<std::string> comparisons = {"approx", "less_than",    "greater_than",
                                               "range",  "trend",        "refit",
                                               "none",   "noise_approx", "noise_less_than"};
    // snake_case; capitals are kept where they name a symbol (Ek, R2, NFr), as in the lead's ids.
    const std::regex id_re("[a-z][A-Za-z0-9]*(_[A-Za-z0-9]+)*");
    const std::regex metric_re("[A-Za-z0-9]+(_[A-Za-z0-9]+)*");
    std::set<std::string> ids;
    for (size_t i = 0; i < t.size(); ++i) {
        ASSERT_EQ(t.rows[i].size(), header.size()) << "claims.csv:" << t.line_of_row[i];
        const std::string where = "claims.csv:" + std::to_string(t.line_of_row[i]);
        const std::string& id = t.field(i, "id");
        EXPECT_TRUE(std::regex_match(id, id_re)) << where << " id '" << id << "'";
        EXPECT_TRUE(ids.insert(id).second) << where << " duplicate id " << id;
        for (const char* col :
             {"source", "statement", "cases", "metric", "tolerance_reason", "how_compared"})
            EXPECT_FALSE(t.field(i, col).empty()) << where << " empty " << col;
        EXPECT_TRUE(std::regex_match(t.field(i, "metric"), metric_re)) << where;
        std::istringstream cases(t.field(i, "cases"));
        for (std::string c; cases >> c;) {
            EXPECT_TRUE(valid_case(c)) << where << " case '" << c << "'";
        }

        const std::string& cmp = t.field(i, "comparison");
        EXPECT_TRUE(comparisons.count(cmp)) << where << " comparison '" << cmp << "'";
        double lo = 0, hi = 0;
        const bool has_lo = parses_as_number(t.field(i, "lower"), lo);
        const bool has_hi = parses_as_number(t.field(i, "upper"), hi);
        EXPECT_TRUE(has_lo || t.field(i, "lower").empty()) << where << " lower not a number";
        EXPECT_TRUE(has_hi || t.field(i, "upper").empty()) << where << " upper not a number";
        if (has_lo && has_hi) {
            EXPECT_LE(lo, hi) << where;
        }
        if (cmp == "approx" || cmp == "range") {
            EXPECT_TRUE(has_lo && has_hi) << where;
        }
        if (cmp == "less_than" || cmp == "noise_less_than") {
            EXPECT_TRUE(has_hi) << where;
        }
        if (cmp == "greater_than") {
            EXPECT_TRUE(has_lo) << where;
        }
        double pub = 0;
        if (cmp == "approx" && parses_as_number(t.field(i, "published"), pub)) {
            EXPECT_TRUE(lo <= pub && pub <= hi) << where << " published outside its own bounds";
        }
    }
    // The claims the project lead requires.
    for (const char* id :
         {"fig2_free_Ek_peak",           "fig2_free_Ed_pp_final",     "fig2_free_Ed_pf_final",
          "fig2_baffle_Ek_peak_drop",    "fig2_baffle_Ed_pp_final",   "fig2_baffle_Ed_pf_final",
          "fig2_baffle_Ed_pb_final",     "fig3_Ed_pb_range",          "fig3_Ed_pf_decrease_max",
          "fig3_Ed_pp_increase_range",   "fig5b_R2_over_R1",          "fig5a_d16_over_d7_a25",
          "fig5a_R1_linear_NFr",         "fig6_static_share_d7_a25",  "fig6_static_share_d16_a25",
          "fig6_dynamic_dominant",       "eq19_max_rel_error",        "eq9_no_alpha0_max_rel_error",
          "alpha_dyn_over_armanini_a25", "table4_Nfr_prime_gt_Nfr",   "fig7_bi_bounded",
          "fig9_runup_start_time",       "fig9_runup_peak_time",      "fig8_psd2_fine_dominates",
          "fig8_psd4_fine_dominates",    "fig8_psd5_coarse_dominates"})
        EXPECT_TRUE(ids.count(id)) << "claims.csv lacks " << id;
    std::cout << "claims.csv: " << t.size() << " claims\n";
}

TEST(Tolerances, CoverTables3To8AndRespectRounding) {
    const auto t = bb::csv::read_file((std::filesystem::path(dir()) / "tolerances.csv").string());
    ASSERT_EQ(t.header,
              (std::vector<std::string>{"source", "quantity", "relative", "absolute", "reason"}));
    std::map<std::pair<std::string, std::string>, std::pair<double, double>> tol;
    for (size_t i = 0; i < t.size(); ++i) {
        const auto k = std::make_pair(t.field(i, "source"), t.field(i, "quantity"));
        EXPECT_TRUE(
            tol.emplace(k, std::make_pair(t.number(i, "relative"), t.number(i, "absolute"))).second)
            << "duplicate tolerance " << k.first << " " << k.second;
        EXPECT_FALSE(t.field(i, "reason").empty());
    }
    std::set<std::pair<std::string, std::string>> needed;
    for (const auto& r : all_rows()) {
        if (r.source == "Table 1" || r.source == "Table 2") continue;
        const auto k = std::make_pair(r.source, r.quantity);
        needed.insert(k);
        ASSERT_TRUE(tol.count(k)) << "no tolerance for " << k.first << " " << k.second;
        const auto [rel, abs] = tol.at(k);
        EXPECT_GE(rel, 0.0);
        EXPECT_LT(rel, 0.5);
        // The printing bounds the tolerance from below: a value cannot be judged more finely
        // than half a unit of its last printed digit.
        EXPECT_GE(std::max(rel * r.value, abs), half_step(printed(r)) * (1 - 1e-9))
            << r.file << ":" << r.line;
        EXPECT_GE(abs, half_step(printed(r)) * (1 - 1e-9)) << r.file << ":" << r.line;
    }
    for (const auto& [k, v] : tol)
        EXPECT_TRUE(needed.count(k))
            << "tolerance for a quantity no table has: " << k.first << " " << k.second;
    EXPECT_EQ(needed.size(), 13u);
}

}  // namespace
