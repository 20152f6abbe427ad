// `bafflebench fit --source results`: fixture results files written here with known Psi_e, Psi_m
// and alpha_0 coefficients; the fit must return them, ignore .part and incomplete files, and
// report too few points as insufficient data without failing.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iterator>
#include <limits>
#include <map>
#include <string>

#include "fit_file.hpp"
#include "io/error.hpp"
#include "io/h5.hpp"
#include "io/json.hpp"
#include "jet_model.hpp"
#include "results_fit.hpp"

using namespace bb;
namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The "true" coefficients the fixture is generated from (deliberately not the published ones).
jet::Coefficients truth() {
    jet::Coefficients c;
    c.psi_e_a = 0.10;
    c.psi_e_b = 0.030;
    c.psi_m_c = 0.30;
    c.psi_m_d = 0.030;
    c.psi_m_k = 0.08;
    c.alpha0_p = 6.0;
    c.alpha0_q = -1.6;
    return c;
}

// A results file written through the typed writer, with the given /summary values (the fits
// read metrics; no series are needed).
void write_case(const std::string& dir, const std::string& name,
                const std::map<std::string, double>& summary) {
    results::Result r;
    r.case_name = name;
    r.fidelity = "quick";
    r.parameter_key = "test fixture";
    r.summary = summary;
    results::write(results::path_for(dir, name), r);
}

// The same with complete = 0 under the final name, and a .part file: both must be skipped.
void write_unfinished(const std::string& path, long long complete) {
    h5::File f = h5::File::create(path);
    f.attr("format_version", results::kFormatVersion);
    f.attr("complete", complete);
    f.attr("case", std::filesystem::path(path).stem().stem().string());
}

struct MonoCase {
    double d, slope, froude, u, h, phi;
};
const MonoCase kMono[] = {
    {7.0, 25, 4.2, 2.1, 0.030, 0.55},  {8.0, 30, 5.0, 2.5, 0.028, 0.53},
    {10.0, 35, 6.1, 2.9, 0.025, 0.52}, {12.5, 40, 7.0, 3.2, 0.023, 0.50},
    {14.0, 45, 8.3, 3.5, 0.021, 0.49}, {16.0, 40, 9.5, 3.9, 0.019, 0.47},
};

std::string mono_name(const MonoCase& c, const std::string& variant) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "mono-d%g-a%g-%s", c.d, c.slope, variant.c_str());
    return buf;
}

// rho_f u_f^2 h_f and rho_f u_f^3 h_f / 2 of a free flow, rho_f = phi rho_s (Eqs. 8, 13).
double momentum_in(double u, double h, double phi) { return phi * jet::kRhoS * u * u * h; }
double energy_in(double u, double h, double phi) { return 0.5 * phi * jet::kRhoS * u * u * u * h; }

// A baffle case and its free twin generated from truth(): the slit fluxes are Psi_e and Psi_m of
// Eqs. 19/20 (true coefficients) times the twin's incoming fluxes, and F_R1 such that
// alpha_meas - Eq. 9(alpha_0 = 0, published Eq. 20) equals the true p N_Fr^q exactly.
// The twin's phi_f_at_max (0.9 phi) must not be used: rho_f takes phi_f_max.
void write_mono_pair(const std::string& dir, const MonoCase& c) {
    const jet::Coefficients t = truth();
    const jet::Coefficients pub;
    const double sb = jet::slit_ratio(0.070, c.d);
    const double alpha = (1.0 - jet::psi_m(c.froude, sb, pub)) + 1.0 / (2.0 * c.froude * c.froude) +
                         jet::alpha0(c.froude, t);
    const double force = alpha * momentum_in(c.u, c.h, c.phi) * jet::kFlumeWidth;
    write_case(
        dir, mono_name(c, "baffle"),
        {{"u_f_max", 0.8 * c.u},  // the baffle run's own M1: must not be used
         {"h_f_max", 1.5 * c.h},
         {"N_Fr", 0.5 * c.froude},
         {"F_R1_peak", force},
         {"F_R2_peak", 0.3 * force},
         {"runup_R1_max", 3.0 * c.h},
         {"flux_momentum_out_mean", jet::psi_m(c.froude, sb, t) * momentum_in(c.u, c.h, c.phi)},
         {"flux_energy_out_mean", jet::psi_e(sb, t) * energy_in(c.u, c.h, c.phi)}});
    write_case(dir, mono_name(c, "free"),
               {{"u_f_max", c.u},
                {"h_f_max", c.h},
                {"N_Fr", c.froude},
                {"phi_f_max", c.phi},
                {"phi_f_at_max", 0.9 * c.phi}});
}

std::string fresh_dir(const std::string& tag) {
    const std::string d = std::string(BB_BINARY_DIR) + "/test_results_fit/" + tag;
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

// The full fixture: 6 mono pairs, a bi pair, a bi baffle case without twin, a .part and a
// complete = 0 file with absurd values.
std::string full_fixture() {
    const std::string dir = fresh_dir("full");
    for (const auto& m : kMono) write_mono_pair(dir, m);
    // bi PSD3: delta = 8*0.6 + 16*0.4 = 11.2 mm (Table 2 through the catalog).
    const jet::Coefficients t = truth();
    const double sb = jet::slit_ratio(0.070, 11.2);
    const double u = 3.0, h = 0.02, phi = 0.5, n = 7.7;
    write_case(dir, "bi-psd3-a45-baffle",
               {{"F_R1_peak", 500.0},
                {"runup_R1_max", 0.06},
                {"flux_momentum_out_mean", jet::psi_m(n, sb, t) * momentum_in(u, h, phi)},
                {"flux_energy_out_mean", jet::psi_e(sb, t) * energy_in(u, h, phi)}});
    write_case(dir, "bi-psd3-a45-free",
               {{"N_Fr", n}, {"u_f_max", u}, {"h_f_max", h}, {"phi_f_max", phi}});
    // A twinless baffle case gives no point.
    write_case(
        dir, "bi-psd5-a25-baffle",
        {{"F_R1_peak", 400.0}, {"flux_momentum_out_mean", 1e4}, {"flux_energy_out_mean", 1e4}});
    write_unfinished(dir + "/mono-d7-a45-baffle.h5.part", 1);
    write_unfinished(dir + "/mono-d12.5-a25-baffle.h5", 0);
    return dir;
}

fit::ResultsFit run(const std::string& dir) {
    fit::ResultsFitOptions opt;
    opt.results_dir = dir;
    return fit::fit_results(fit::load_results(dir), opt);
}

}  // namespace

TEST(ResultsFit, RecoversKnownCoefficientsAndIgnoresPartialFiles) {
    const std::string dir = full_fixture();
    const fit::ResultsFit r = run(dir);
    EXPECT_EQ(r.scan.cases.size(), 15u);   // 6 + 6 mono, the bi pair and the twinless bi case
    EXPECT_EQ(r.scan.skipped.size(), 2u);  // the .part and the complete = 0 file
    for (const auto& c : r.scan.cases) {
        EXPECT_NE(c.name, "mono-d7-a45-baffle");
        EXPECT_NE(c.name, "mono-d12.5-a25-baffle");
    }

    const jet::Coefficients t = truth();
    ASSERT_TRUE(r.psi_e.result) << r.psi_e.reason;
    ASSERT_TRUE(r.psi_m.result) << r.psi_m.reason;
    ASSERT_TRUE(r.alpha0.result) << r.alpha0.reason;
    EXPECT_EQ(r.psi_e.result->n, 7);  // 6 mono + the bi pair; the twinless case gives none
    EXPECT_EQ(r.psi_m.result->n, 7);
    EXPECT_EQ(r.alpha0.result->n, 6);  // mono with twin only
    EXPECT_NEAR(r.psi_e.result->coefficients[0], t.psi_e_a, 1e-7);
    EXPECT_NEAR(r.psi_e.result->coefficients[1], t.psi_e_b, 1e-8);
    EXPECT_NEAR(r.psi_m.result->coefficients[0], t.psi_m_c, 1e-6);
    EXPECT_NEAR(r.psi_m.result->coefficients[1], t.psi_m_d, 1e-7);
    EXPECT_NEAR(r.psi_m.result->coefficients[2], t.psi_m_k, 1e-6);
    EXPECT_NEAR(r.alpha0.result->coefficients[0], t.alpha0_p, 1e-5);
    EXPECT_NEAR(r.alpha0.result->coefficients[1], t.alpha0_q, 1e-6);

    // N_Fr and h_f from the twin; bi delta from Table 2 through the catalog; phi_f_max. Each
    // baffle case is checked once: the twinless bi case, the bi pair's, the six mono pairs'.
    int twinless = 0, bi = 0, mono = 0;
    for (const auto& d : r.derived) {
        const auto& c = r.scan.cases[static_cast<size_t>(d.baffle)];
        if (c.name == "bi-psd5-a25-baffle") {
            ++twinless;
            EXPECT_EQ(d.twin, -1);
            EXPECT_FALSE(d.psi_e_point || d.psi_m_point || d.alpha0_point);
        } else if (c.family == "bi") {
            ++bi;
            EXPECT_EQ(d.froude_from, "free twin");
            EXPECT_DOUBLE_EQ(d.froude, 7.7);
            EXPECT_NEAR(d.delta_mm, 11.2, 1e-12);
            EXPECT_FALSE(d.alpha0_point);
        } else {
            ++mono;
            EXPECT_EQ(d.froude_from, "free twin");
            EXPECT_TRUE(d.alpha0_point);
            EXPECT_EQ(d.phi_f_from, "phi_f_max");
            EXPECT_NEAR(d.runup_meas, 3.0, 1e-12);  // over the twin's h_f_max
            EXPECT_NEAR(d.alpha_model_refit, d.alpha_meas, 1e-6);
            EXPECT_TRUE(std::isfinite(d.runup_eq18_published));
            EXPECT_TRUE(std::isfinite(d.runup_eq18_refit));
        }
    }
    EXPECT_EQ(twinless, 1);
    EXPECT_EQ(bi, 1);
    EXPECT_EQ(mono, static_cast<int>(std::size(kMono)));

    const json::Value j = json::parse(json::dump(fit::to_json(r)));
    EXPECT_EQ(j.at("source").string(), "results");
    for (const char* f : {"psi_e", "psi_m", "alpha0"}) {
        EXPECT_EQ(j.at(f).at("status").string(), "fitted") << f;
        EXPECT_TRUE(j.at(f).has("coefficients"));
        EXPECT_TRUE(j.at(f).has("std_errors"));
        EXPECT_TRUE(j.at(f).has("published"));
        EXPECT_TRUE(j.at(f).has("rms"));
    }
    EXPECT_EQ(j.at("alpha0").at("points").array().size(), 6u);
    EXPECT_EQ(j.at("cases").array().size(), 15u);
    EXPECT_EQ(j.at("skipped").array().size(), 2u);
    EXPECT_NEAR(j.at("alpha0").at("coefficients").at("q").number(), t.alpha0_q, 1e-6);
    const std::string text = fit::to_text(r);
    EXPECT_NE(text.find("15 usable file(s)"), std::string::npos);
}

TEST(ResultsFit, ARenamedOrDuplicatedResultIsNotCounted) {
    const std::string dir = fresh_dir("renamed");
    for (size_t i = 0; i < 3; ++i) write_mono_pair(dir, kMono[i]);
    const size_t points = run(dir).psi_e_points.size();
    ASSERT_EQ(points, 3u);
    // A copy of a baffle result under its free twin's name, and a second copy of a baffle case
    // under an extra file name: neither may add a case or replace the real twin.
    const std::string b = results::path_for(dir, mono_name(kMono[0], "baffle"));
    fs::copy_file(b, results::path_for(dir, mono_name(kMono[1], "free")),
                  fs::copy_options::overwrite_existing);
    fs::copy_file(b, dir + "/" + mono_name(kMono[0], "baffle") + "-copy.h5");
    const fit::ResultsFit r = run(dir);
    EXPECT_EQ(r.scan.skipped.size(), 2u);
    for (const auto& s : r.scan.skipped) EXPECT_NE(s.find("wrong case"), std::string::npos) << s;
    // The d8 pair lost its twin (the impostor is refused), so it gives no point.
    EXPECT_EQ(r.psi_e_points.size(), 2u);
    EXPECT_EQ(r.scan.cases.size(), 5u);
}

TEST(ResultsFit, OneBaffleCaseIsInsufficientDataNotAnError) {
    const std::string dir = fresh_dir("one");
    write_mono_pair(dir, kMono[2]);
    fit::ResultsFit r;
    ASSERT_NO_THROW(r = run(dir));
    for (const fit::FitOutcome* o : {&r.psi_e, &r.psi_m, &r.alpha0}) {
        EXPECT_FALSE(o->result);
        EXPECT_EQ(o->status, "insufficient data");
    }
    EXPECT_EQ(r.psi_e.reason, "not enough points (n = 1; needs ≥ 3)");
    EXPECT_EQ(r.psi_m.reason, "not enough points (n = 1; needs ≥ 4)");
    const std::string file = dir + "/fit.json";
    json::write_file(file, fit::to_json(r));
    const json::Value j = json::parse_file(file);
    for (const char* f : {"psi_e", "psi_m", "alpha0"}) {
        EXPECT_EQ(j.at(f).at("status").string(), "insufficient data");
        ASSERT_EQ(j.at(f).at("points").array().size(), 1u);
    }
    EXPECT_NEAR(j.at("alpha0").at("points").array()[0].at("alpha0_error").number(),
                jet::alpha0(kMono[2].froude, truth()), 1e-9);
    const auto& c = j.at("cases").array();
    ASSERT_EQ(c.size(), 2u);
    EXPECT_NE(fit::to_text(r).find("insufficient data: not enough points (n = 1"),
              std::string::npos);
}

TEST(ResultsFit, DegenerateDataIsReportedNotThrown) {
    // Four baffle cases of one diameter: psi_e and psi_m cannot separate their S_B/delta terms;
    // alpha_0 fits.
    const std::string dir = fresh_dir("same_d");
    write_mono_pair(dir, {10.0, 25, 4.5, 2.2, 0.03, 0.55});
    write_mono_pair(dir, {10.0, 35, 6.0, 2.9, 0.025, 0.52});
    write_mono_pair(dir, {10.0, 40, 8.0, 3.4, 0.021, 0.49});
    write_mono_pair(dir, {10.0, 45, 9.0, 3.7, 0.020, 0.48});
    const fit::ResultsFit r = run(dir);
    EXPECT_EQ(r.psi_e.status, "degenerate data");  // one S_B/delta: the slope b is undetermined
    EXPECT_EQ(r.psi_m.status, "degenerate data");
    ASSERT_TRUE(r.alpha0.result) << r.alpha0.reason;
    EXPECT_NEAR(r.alpha0.result->coefficients[1], truth().alpha0_q, 1e-6);
}

TEST(ResultsFit, NoCompleteFileIsAUserError) {
    const std::string dir = fresh_dir("empty");
    EXPECT_THROW(fit::load_results(dir), UserError);
    write_unfinished(dir + "/mono-d10-a35-baffle.h5", 0);
    EXPECT_THROW(fit::load_results(dir), UserError);
    EXPECT_THROW(fit::load_results(dir + "/missing"), UserError);
}

TEST(ResultsFit, FitJsonIsTypedByCoefficientName) {
    const std::string dir = fresh_dir("typed");
    for (const auto& m : kMono) write_mono_pair(dir, m);
    const fit::ResultsFit r = run(dir);
    const fit::FitFile f = fit::read_fit_file(json::parse(json::dump(fit::to_json(r))));
    EXPECT_EQ(f.format_version, fit::kFitFormatVersion);
    EXPECT_EQ(f.source, "results");
    EXPECT_EQ(f.cases_used.size(), 12u);  // 6 baffle cases and their 6 twins
    EXPECT_TRUE(f.problems.empty());
    ASSERT_EQ(f.coefficients.size(), 7u);  // a, b; c, d, k; p, q
    for (const auto& c : f.coefficients) {
        EXPECT_TRUE(c.has_std_error && c.has_published) << c.name;
        EXPECT_GE(c.std_error, 0.0) << c.name;
    }
    // Put in their slots by name, the coefficients are the truth the fixture was made from.
    const jet::Coefficients got = f.apply(), t = truth();
    EXPECT_NEAR(got.psi_e_b, t.psi_e_b, 1e-8);
    EXPECT_NEAR(got.psi_m_k, t.psi_m_k, 1e-6);
    EXPECT_NEAR(got.alpha0_q, t.alpha0_q, 1e-6);
    // A coefficient whose value happens to be the paper's is still found by its name only.
    json::Value doc = json::parse(
        R"({"format_version":2,"source":"x","psi_m":{"coefficients":{"c":0.0388,"d":0.26}}})");
    const fit::FitFile swapped = fit::read_fit_file(doc);
    EXPECT_DOUBLE_EQ(swapped.apply().psi_m_c, 0.0388);
    EXPECT_DOUBLE_EQ(swapped.apply().psi_m_d, 0.26);
    EXPECT_THROW(fit::read_fit_file(json::parse(R"({"format_version":1})")), UserError);
    EXPECT_FALSE(
        fit::read_fit_file(json::parse(R"({"alpha0":{"coefficients":{"a":9}}})")).problems.empty());
}
