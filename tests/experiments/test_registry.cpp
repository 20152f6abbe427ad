// The registry's reductions on synthetic series whose every input is distinct and not 1, with
// the expected values worked out by hand below (not by the code under test). Hand values carry
// six significant digits, so they are compared at a relative 1e-5 (half a unit of the sixth
// digit is 5e-6 of the value; 1e-5 covers that with a factor two for the rounded intermediates).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

#include "catalog.hpp"
#include "registry.hpp"

using namespace bb;
using bb::metrics::kNaN;

namespace {

constexpr double kRel = 1e-5;
#define EXPECT_HAND(value, hand) EXPECT_NEAR(value, hand, kRel* std::fabs(hand))

double m(const metrics::CaseView& v, const char* name) { return v.metric(name); }

// A free run of 10 mm spheres at 35°: M1's upstream end is at x_R1 - 4 δ = 2.30 - 0.04 = 2.26 m.
metrics::Series free_series() {
    metrics::Series s;
    s["t"] = {0.0, 0.1, 0.2, 0.3, 0.4};
    s["m1/u_f"] = {kNaN, 3.0, 3.5, 3.2, kNaN};
    s["m1/h_f"] = {kNaN, 0.02, 0.03, 0.05, 0.01};
    s["m1/phi_f"] = {kNaN, 0.40, 0.55, 0.50, 0.30};
    s["m1/x_front"] = {0.5, 2.0, 2.27, 2.5, 3.0};  // the front reaches M1 at sample 2
    s["m1/h_front"] = {0.1, 0.02, 0.018, 0.03, 0.04};
    s["m1/n_particles"] = {5, 30, 60, 120, 8};
    s["m1/mass"] = {0.1, 0.6, 1.2, 2.4, 0.2};
    s["m1/u_mass"] = {kNaN, 2.9, 3.4, 3.3, kNaN};
    s["energy/E_k"] = {0.0, 10.0, 24.0, 18.0, 5.0};
    s["energy/E_p"] = {80.0, 60.0, 30.0, 10.0, 2.0};
    s["energy/E_d_pp"] = {0.0, 2.0, 5.0, 8.0, 9.6};
    s["energy/E_d_pf"] = {0.0, 6.0, 15.0, 25.0, 31.2};
    s["energy/E_d_pb"] = {0.0, 0.5, 1.2, 1.0, 1.1};
    s["energy/E_r"] = {0.0, 0.0, 3.0, 12.0, 20.0};
    return s;
}

}  // namespace

TEST(Registry, FreeFlowMetricsFromTheM1Series) {
    const exp::Case& c = exp::find_case("mono-d10-a35-free");
    const auto s = free_series();
    const metrics::MemoryCase v(c, s, {{"E_0", 80.0}, {"periodic_width", 0.1}});
    EXPECT_EQ(m(v, "u_f_max"), 3.5);     // NaN samples are not maxima
    EXPECT_EQ(m(v, "h_f_max"), 0.05);    // at t = 0.3
    EXPECT_EQ(m(v, "phi_f_max"), 0.55);  // at t = 0.2: the maximum over time, not at h_f_max
    EXPECT_EQ(m(v, "phi_f_at_max"), 0.50);
    // N_Fr = u / sqrt(g h cos θ): cos 35° = 0.819152; 9.81 × 0.05 × 0.819152 = 0.401794;
    // sqrt = 0.633872; 3.5 / 0.633872 = 5.52162. (sin 35° = 0.573576 would give 6.59868.)
    EXPECT_HAND(m(v, "N_Fr"), 5.52162);
    EXPECT_EQ(m(v, "t_front_at_M1"), 0.2);
    EXPECT_EQ(m(v, "h_f_fro"), 0.018);
    // 9.81 × 0.018 × 0.819152 = 0.144646; sqrt = 0.380324; 3.5 / 0.380324 = 9.20268.
    EXPECT_HAND(m(v, "N_Fr_prime"), 9.20268);
    EXPECT_HAND(m(v, "N_Fr_prime_over_N_Fr"), 9.20268 / 5.52162);
    // Energy over E_0 = 80 J: max E_k 24 -> 0.3; last E_p 2 -> 0.025; last E_d_pp 9.6 -> 0.12;
    // last E_d_pf 31.2 -> 0.39; E_d_pb peaks at 1.2 -> 0.015 and ends at 1.1 -> 0.01375;
    // last E_r 20 -> 0.25.
    EXPECT_HAND(m(v, "E_k_max_frac"), 0.3);
    EXPECT_HAND(m(v, "E_p_final_frac"), 0.025);
    EXPECT_HAND(m(v, "E_d_pp_final_frac"), 0.12);
    EXPECT_HAND(m(v, "E_d_pf_final_frac"), 0.39);
    EXPECT_HAND(m(v, "E_d_pb_peak_frac"), 0.015);
    EXPECT_HAND(m(v, "E_d_pb_final_frac"), 0.01375);
    EXPECT_HAND(m(v, "E_r_final_frac"), 0.25);
    // The other M1 reductions (one period: periodic_width 0.1 m). At least 50 spheres: samples
    // 2 and 3, u max 3.5, h max 0.05; at least 100: sample 3 only, u 3.2, h 0.05, N_Fr
    // 3.2 / 0.633872 = 5.04834. u at the time of h_f_max (sample 3): 3.2. Passage means,
    // weighted by M1's mass: u (0.6·2.9 + 1.2·3.4 + 2.4·3.3) / 4.2 = 13.74 / 4.2 = 3.27143;
    // h (0.6·0.02 + 1.2·0.03 + 2.4·0.05 + 0.2·0.01) / 4.4 = 0.17 / 4.4 = 0.0386364; N_Fr
    // 3.27143 / sqrt(9.81 × 0.0386364 × 0.819152) = 3.27143 / 0.557206 = 5.87114.
    EXPECT_EQ(m(v, "u_f_max_n50"), 3.5);
    EXPECT_EQ(m(v, "h_f_max_n50"), 0.05);
    EXPECT_EQ(m(v, "u_f_max_n100"), 3.2);
    EXPECT_EQ(m(v, "h_f_max_n100"), 0.05);
    EXPECT_HAND(m(v, "N_Fr_n100"), 5.04834);
    EXPECT_HAND(m(v, "N_Fr_n50"), 5.52162);
    EXPECT_EQ(m(v, "u_f_at_h_f_max"), 3.2);
    EXPECT_HAND(m(v, "N_Fr_at_h_f_max"), 5.04834);
    EXPECT_HAND(m(v, "u_f_passage_mean"), 3.27143);
    EXPECT_HAND(m(v, "h_f_passage_mean"), 0.0386364);
    EXPECT_HAND(m(v, "N_Fr_passage_mean"), 5.87114);
    // A free case has no row forces: baffle metrics are not part of its summary.
    const auto sum = metrics::summarise(v);
    EXPECT_EQ(sum.count("F_R1_peak"), 0u);
    EXPECT_EQ(sum.count("u_f_max"), 1u);
}

namespace {

// A baffle run (10 mm, 35°), 200 samples 1 ms apart. The interval-mean R1 force (mean/, 1 ms
// intervals ending at (i + 1) ms) is 100 + 40 cos(2π 8 (i+½)/200) N: the 5-point window keeps
// 1 - (8·5/200)² = 0.96 of a bin-8 cosine (its end means are equal, so the detrending line is a
// constant); R2 is 0.45 of it. The instantaneous samples (force/) are 3 × that, so a metric
// reading the wrong group shows. The 0.1 ms fine series holds each 1 ms mean ten times.
metrics::Series baffle_series() {
    metrics::Series s;
    const int n = 200;
    for (int i = 0; i < n; ++i) {
        const double cosine = std::cos(2 * M_PI * 8 * (i + 0.5) / n);
        const double f1 = 100 + 40 * cosine;
        s["t"].push_back(1e-3 * i);
        s["mean/t"].push_back(1e-3 * (i + 1));
        s["mean/R1_total"].push_back(f1);
        s["mean/R1_static"].push_back(0.3 * f1);
        s["mean/R1_dynamic"].push_back(0.7 * f1);
        s["mean/R2_total"].push_back(0.45 * f1);
        s["mean/R2_static"].push_back(0.1 * f1);
        s["mean/R2_dynamic"].push_back(0.35 * f1);
        s["force/R1_total"].push_back(3 * f1);
        s["force/R2_total"].push_back(3 * 0.45 * f1);
        for (int k = 0; k < 10; ++k) {
            s["fine/R1_total"].push_back(f1);
            s["fine/R2_total"].push_back(0.45 * f1);
        }
        // Run-up: 0 until sample 50, rising 3 mm per sample to 0.15 m at sample 100, then
        // falling 2 mm per sample; R2 a third of it.
        const double ru = i < 50 ? 0.0 : i <= 100 ? 0.003 * (i - 50) : 0.15 - 0.002 * (i - 100);
        s["runup/R1"].push_back(ru);
        s["runup/R2"].push_back(ru / 3);
        s["m1/x_front"].push_back(i < 40 ? 1.0 : 3.0);  // the front reaches M1 at sample 40
        // Jet window: samples 40..100. Inside, the slit fluxes rise linearly; outside they are
        // large, so a wrong window shows.
        const bool jet = i >= 40 && i <= 100;
        s["flux/momentum_in"].push_back(100.0);
        s["flux/energy_in"].push_back(500.0);
        s["flux/momentum_out"].push_back(jet ? 0.5 * i : 1000.0);
        s["flux/energy_out"].push_back(jet ? 2.0 * i : 1000.0);
    }
    return s;
}

}  // namespace

TEST(Registry, RowForceRunUpAndJetMetrics) {
    const exp::Case& c = exp::find_case("mono-d10-a35-baffle");
    auto s = baffle_series();
    for (auto& [k, v] : metrics::derived_series(c, s)) s[k] = v;
    const metrics::MemoryCase v(c, s, {});
    // Intervals nearest the cosine's crest are i = 24 and 25 ((i+½)·8/200 = 0.98, 1.02):
    // cos(0.04π) = 0.992115. Smoothed peak 100 + 0.96·40·0.992115 = 138.097.
    EXPECT_HAND(m(v, "F_R1_peak"), 138.097);
    EXPECT_HAND(m(v, "F_R2_peak"), 0.45 * 138.097);
    // The instantaneous samples: smoothed 3 × 138.097, raw 3 × (100 + 40·0.992115) = 419.054.
    EXPECT_HAND(m(v, "F_R1_peak_instant"), 3 * 138.097);
    EXPECT_HAND(m(v, "F_R1_peak_raw"), 419.054);
    // The fine series re-binned to 1 ms is the mean/ series again: the same peak.
    EXPECT_HAND(m(v, "F_R1_peak_mean_1ms"), 138.097);
    // Re-binned to 10 ms (20 intervals), the cosine is still bin 8 (each 10 ms average is a
    // cosine at the group's centre, g + ½), above the 5-point cut-off 20/5 = 4 bins: removed,
    // with equal end means; the smoothed series is its mean, 100 N.
    EXPECT_HAND(m(v, "F_R1_peak_mean_10ms"), 100.0);
    // Instantaneous samples kept every interval: need the sampling interval (1 ms here); every
    // sample at 1 ms is the instantaneous peak again, 0.5 ms is no multiple of it.
    EXPECT_TRUE(std::isnan(m(v, "F_R1_peak_inst_1ms")));  // no sample_interval attribute
    const metrics::MemoryCase vi(c, s, {{"sample_interval", 1e-3}});
    EXPECT_HAND(m(vi, "F_R1_peak_inst_1ms"), 3 * 138.097);
    EXPECT_TRUE(std::isnan(m(vi, "F_R1_peak_inst_0.5ms")));
    EXPECT_HAND(m(v, "R2_over_R1_force"), 0.45);
    EXPECT_HAND(m(v, "force_attenuation_R2"), 0.55);
    EXPECT_HAND(m(v, "raw_over_smoothed_R1"), 419.054 / 138.097);
    EXPECT_HAND(m(v, "static_share_R1_at_peak"), 0.3);
    EXPECT_HAND(m(v, "dynamic_share_R1_at_peak"), 0.7);
    // Impulse: Σ mean × 1 ms; the cosine sums to zero over its 8 whole periods: 200 × 100 × 1e-3
    // = 20 N s.
    EXPECT_HAND(m(v, "impulse_R1"), 20.0);
    EXPECT_HAND(m(v, "impulse_R1_dynamic"), 14.0);
    EXPECT_HAND(m(v, "dynamic_share_R1_impulse"), 0.7);
    EXPECT_HAND(m(v, "impulse_R2"), 9.0);
    // Run-up: peak 0.15 m at sample 100; first above 2 δ = 0.02 m at sample 57 (0.021 m).
    EXPECT_HAND(m(v, "runup_R1_max"), 0.15);
    EXPECT_HAND(m(v, "runup_R2_max"), 0.05);
    EXPECT_HAND(m(v, "t_runup_peak"), 0.100);
    EXPECT_HAND(m(v, "t_runup_above_2delta"), 0.057);
    // Jet window 40..100 (61 samples): mean of 0.5 i is 0.5 × 70 = 35 N/m over a constant
    // 100 N/m in M1 -> 0.35; mean of 2 i is 140 W/m over 500 W/m -> 0.28.
    EXPECT_HAND(m(v, "flux_momentum_out_mean"), 35.0);
    EXPECT_HAND(m(v, "flux_energy_out_mean"), 140.0);
    EXPECT_HAND(m(v, "psi_m_own_m1"), 0.35);
    EXPECT_HAND(m(v, "psi_e_own_m1"), 0.28);
    // A monodisperse case has no species split.
    EXPECT_TRUE(std::isnan(m(v, "share_d16_R1_at_peak")));
}

TEST(Registry, SplitsAreReadInTheIntervalOfTheSmoothedPeak) {
    // One symmetric bump, 50 + 100 exp(-((i - 130)/12)²) N in 1 ms intervals: its smoothed peak
    // stays at i = 130 (the window and the detrending are symmetric about it to 1e-5: the end
    // means differ by 100 e^-45), which ends at 131 ms. The static part grows linearly, i / 200
    // of the total: 0.65 there; a share read at another interval would differ.
    const exp::Case& c = exp::find_case("mono-d10-a35-baffle");
    metrics::Series s;
    for (int i = 0; i < 200; ++i) {
        const double f = 50 + 100 * std::exp(-std::pow((i - 130) / 12.0, 2));
        s["mean/t"].push_back(1e-3 * (i + 1));
        s["mean/R1_total"].push_back(f);
        s["mean/R1_static"].push_back(f * i / 200.0);
    }
    for (auto& [k, v] : metrics::derived_series(c, s)) s[k] = v;
    const metrics::MemoryCase v(c, s, {});
    EXPECT_HAND(m(v, "t_F_R1_peak"), 0.131);
    EXPECT_HAND(m(v, "static_share_R1_at_peak"), 0.65);
}

TEST(Registry, SpeciesShareOfABidisperseCase) {
    const exp::Case& c = exp::find_case("bi-psd4-a45-baffle");
    auto s = baffle_series();
    for (const std::string R : {"R1", "R2"}) {
        s["mean/" + R + "_d8"] = s["mean/" + R + "_total"];
        s["mean/" + R + "_d16"] = s["mean/" + R + "_total"];
        for (auto& x : s["mean/" + R + "_d8"]) x *= 0.62;
        for (auto& x : s["mean/" + R + "_d16"]) x *= 0.38;
    }
    for (auto& [k, v] : metrics::derived_series(c, s)) s[k] = v;
    const metrics::MemoryCase v(c, s, {});
    EXPECT_HAND(m(v, "share_d16_R1_at_peak"), 0.38);
    EXPECT_HAND(m(v, "share_d8_R1_at_peak"), 0.62);
    EXPECT_HAND(m(v, "share_d16_R2_at_peak"), 0.38);
}

TEST(Registry, PairMetricsUseTheFreeTwinsMaximaAndMaximumDensity) {
    const exp::Case& b = exp::find_case("mono-d10-a35-baffle");
    const exp::Case& f = exp::find_case("mono-d10-a35-free");
    const metrics::Series none;
    const metrics::MemoryCase baffle(b, none, {},
                                     {{"F_R1_peak", 213.8},
                                      {"runup_R1_max", 0.26},
                                      {"flux_momentum_out_mean", 300.0},
                                      {"flux_energy_out_mean", 2000.0},
                                      {"E_d_pp_final_frac", 0.43},
                                      {"E_d_pf_final_frac", 0.31},
                                      {"E_k_max_frac", 0.18},
                                      {"u_f_max", 2.0},  // the baffle run's own M1: never used
                                      {"h_f_max", 0.2},
                                      {"N_Fr", 1.1}});
    const metrics::MemoryCase free(f, none, {},
                                   {{"u_f_max", 3.78},
                                    {"h_f_max", 0.050},
                                    {"h_f_fro", 0.023},
                                    {"phi_f_max", 0.52},
                                    {"phi_f_at_max", 0.47},
                                    {"N_Fr", 4.2},
                                    {"E_d_pp_final_frac", 0.12},
                                    {"E_d_pf_final_frac", 0.39},
                                    {"E_k_max_frac", 0.30}});
    const metrics::CaseLookup lookup = [&](const std::string& n) -> const metrics::CaseView* {
        return n == b.name ? &baffle : n == f.name ? &free : nullptr;
    };
    auto val = [&](const char* metric, const std::string& name) {
        return metrics::value(metric, name, lookup).value_or(kNaN);
    };
    // ρ_f = 0.52 × 2650 = 1378 kg/m³ (phi_f_max, not phi_f_at_max); u² h = 14.2884 × 0.05 =
    // 0.71442; ρ_f u² h = 984.471 N/m. F_n = 213.8 / 0.3 = 712.667 N/m. α = 0.723908.
    EXPECT_HAND(val("alpha_dyn_R1", b.name), 0.723908);
    EXPECT_HAND(val("alpha_dyn_R1", f.name), 0.723908);  // a stem names the pair either way
    // Armanini: 1 + 1/(2 × 4.2²) = 1 + 1/35.28 = 1.028345; 0.723908 / 1.028345 = 0.703955.
    EXPECT_HAND(val("alpha_dyn_over_armanini", b.name), 0.703955);
    EXPECT_HAND(val("runup_ratio_R1", b.name), 5.2);          // 0.26 / 0.050
    EXPECT_HAND(val("runup_ratio_R1_fro", b.name), 11.3043);  // 0.26 / 0.023
    // Ψm = 300 / 984.471 = 0.304732; Ψe = 2000 / (½ × 1378 × 3.78³ × 0.05): 3.78³ = 54.0102,
    // × 0.05 × 689 = 1860.65; 2000 / 1860.65 = 1.07489.
    EXPECT_HAND(val("psi_m", b.name), 0.304732);
    EXPECT_HAND(val("psi_e", b.name), 1.07489);
    EXPECT_HAND(val("dE_d_pp_baffle_minus_free", b.name), 0.31);
    EXPECT_HAND(val("dE_d_pf_free_minus_baffle", b.name), 0.08);
    EXPECT_HAND(val("dE_d_pf_baffle_minus_free", b.name), -0.08);
    EXPECT_HAND(val("E_k_max_drop_free_minus_baffle", b.name), 0.12);
    // Home rules: Table 3 quantities come from the free case even when the baffle case is named;
    // forces from the baffle case even when the free case is named.
    EXPECT_EQ(val("u_f_max", b.name), 3.78);
    EXPECT_EQ(val("N_Fr", b.name), 4.2);
    EXPECT_EQ(val("F_R1_peak", f.name), 213.8);
    // Energy fractions belong to the case named.
    EXPECT_EQ(val("E_d_pp_final_frac", b.name), 0.43);
    EXPECT_EQ(val("E_d_pp_final_frac", f.name), 0.12);
    // Aliases of claims.csv resolve to the same metric.
    EXPECT_EQ(val("energy_Ed_pp_increase", b.name), val("dE_d_pp_baffle_minus_free", b.name));
    // Without the twin there is no pair value.
    const metrics::CaseLookup only_baffle = [&](const std::string& n) -> const metrics::CaseView* {
        return n == b.name ? &baffle : nullptr;
    };
    EXPECT_FALSE(metrics::value("alpha_dyn_R1", b.name, only_baffle));
    EXPECT_FALSE(metrics::value("no_such_metric", b.name, lookup));
}

// psi_e_plane, psi_m_plane: the baffle case's slit flux over the free twin's flux through the
// same slab, in the baffle case's jet window.
TEST(Registry, PlaneRatiosDivideBySameSlabFluxOfTheFreeTwinInTheJetWindow) {
    const exp::Case& b = exp::find_case("mono-d10-a35-baffle");
    const exp::Case& f = exp::find_case("mono-d10-a35-free");
    const metrics::Series none;
    const metrics::MemoryCase baffle(b, none, {},
                                     {{"t_front_at_M1", 0.5},
                                      {"t_runup_peak", 1.0},
                                      {"flux_energy_out_mean", 150.0},
                                      {"flux_momentum_out_mean", 24.0}});
    // The window [0.5, 1.0] holds the samples at 0.5, 0.75 and 1.0: energy 400, 600, 800 (mean
    // 600), momentum 40, 60, 80 (mean 60), the others outside it.
    const metrics::Series fs = {{"t", {0, 0.25, 0.5, 0.75, 1.0, 1.25}},
                                {"flux/energy_out", {0, 100, 400, 600, 800, 5000}},
                                {"flux/momentum_out", {0, 10, 40, 60, 80, 500}}};
    const metrics::MemoryCase free(f, fs, {});
    const metrics::CaseLookup lookup = [&](const std::string& n) -> const metrics::CaseView* {
        return n == b.name ? &baffle : n == f.name ? &free : nullptr;
    };
    EXPECT_DOUBLE_EQ(metrics::value("psi_e_plane", b.name, lookup).value_or(kNaN), 150.0 / 600);
    EXPECT_DOUBLE_EQ(metrics::value("psi_m_plane", b.name, lookup).value_or(kNaN), 24.0 / 60);
    const metrics::CaseLookup only_baffle = [&](const std::string& n) -> const metrics::CaseView* {
        return n == b.name ? &baffle : nullptr;
    };
    EXPECT_FALSE(metrics::value("psi_e_plane", b.name, only_baffle));
}

TEST(Registry, EveryMetricIsDocumentedAndEveryReadIsKnown) {
    for (const auto& mt : metrics::all()) {
        EXPECT_FALSE(mt.doc.empty()) << mt.name;
        EXPECT_FALSE(mt.unit.empty()) << mt.name;
        EXPECT_TRUE((mt.of_case != nullptr) != (mt.of_pair != nullptr)) << mt.name;
        for (const auto& r : mt.reads) {
            if (r.rfind("series:", 0) == 0) {
                const std::string probe = r.substr(7, r.find(' ') - 7);
                EXPECT_TRUE(metrics::find_probe(probe)) << mt.name << " reads " << r;
            } else if (r.rfind("attr:", 0) != 0) {
                const std::string name = r.substr(0, r.find(' '));
                EXPECT_TRUE(metrics::find(name)) << mt.name << " reads " << r;
            }
        }
    }
    // The table cells every published quantity of Tables 3–8 is compared with have a metric.
    for (const char* q : {"u_f_max", "h_f_max", "N_Fr", "h_f_fro", "N_Fr_prime"}) {
        bool found = false;
        for (const auto& mt : metrics::all())
            for (const auto& cell : mt.cells) found = found || cell.quantity == q;
        EXPECT_TRUE(found) << q;
    }
}

TEST(Registry, RunUpStartIsTheFirstRunUpAboveTheFreeTwinsDepth) {
    // Baffle run-up rising 12 mm per 0.1 s sample from t = 0; the free twin's h_f_max 0.050 m:
    // the first sample above it is t = 0.5 s (0.060 m; 0.048 m at 0.4 s). The 2 δ rule
    // (0.020 m: first above at t = 0.2 s, 0.024 m) is the information metric, not this one.
    const exp::Case& b = exp::find_case("mono-d10-a35-baffle");
    const exp::Case& f = exp::find_case("mono-d10-a35-free");
    metrics::Series s;
    for (int i = 0; i <= 10; ++i) {
        s["t"].push_back(0.1 * i);
        s["runup/R1"].push_back(0.012 * i);
    }
    const metrics::MemoryCase baffle(b, s, {}, {});
    const metrics::MemoryCase free(f, {}, {}, {{"h_f_max", 0.050}});
    const metrics::CaseLookup lookup = [&](const std::string& n) -> const metrics::CaseView* {
        return n == b.name ? &baffle : n == f.name ? &free : nullptr;
    };
    EXPECT_HAND(metrics::value("t_runup_start", b.name, lookup).value_or(kNaN), 0.5);
    EXPECT_HAND(baffle.metric("t_runup_above_2delta"), 0.2);
    // No free twin, or a run-up that never reaches its depth: no start.
    const metrics::CaseLookup alone = [&](const std::string& n) -> const metrics::CaseView* {
        return n == b.name ? &baffle : nullptr;
    };
    EXPECT_TRUE(std::isnan(metrics::value("t_runup_start", b.name, alone).value_or(kNaN)));
    const metrics::MemoryCase deep(f, {}, {}, {{"h_f_max", 0.5}});
    const metrics::CaseLookup deep_twin = [&](const std::string& n) -> const metrics::CaseView* {
        return n == b.name ? &baffle : n == f.name ? &deep : nullptr;
    };
    EXPECT_TRUE(std::isnan(metrics::value("t_runup_start", b.name, deep_twin).value_or(kNaN)));
}
