#pragma once
// In-memory cases and one-claim judging for the claim-metric tests, and the paper's equations
// typed out again for the expectations (never the code under test).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

#include "claim_metrics.hpp"
#include "model.hpp"
#include "noise.hpp"
#include "report.hpp"

namespace bbclaims {

using bb::report::CaseData;
using bb::report::Cases;
using bb::report::FitSummary;
using bb::report::Records;
using bb::report::Row;
namespace st = bb::report::status;

inline void put(Cases& c, const std::string& name, std::map<std::string, double> summary) {
    CaseData d;
    d.name = name;
    d.state = "ok";
    d.summary = std::move(summary);
    c[name] = d;
}

struct Claim {
    std::string cases, metric, comparison;
    std::string published = "", lower = "", upper = "";
};

inline Row judge(const Claim& k, const Cases& cases, const FitSummary* fit = nullptr,
                 const Records& tolerances = {}, const bb::report::noise::Model* noise = nullptr) {
    const std::map<std::string, std::string> rec = {{"id", "T"},
                                                    {"source", "test"},
                                                    {"statement", "s"},
                                                    {"cases", k.cases},
                                                    {"metric", k.metric},
                                                    {"comparison", k.comparison},
                                                    {"published", k.published},
                                                    {"lower", k.lower},
                                                    {"upper", k.upper},
                                                    {"unit", "-"},
                                                    {"tolerance_reason", "why"},
                                                    {"how_compared", "how"}};
    const auto rows = bb::report::claim_rows({rec}, cases, tolerances, fit, noise);
    EXPECT_EQ(rows.size(), 1u);
    return rows.at(0);
}

// ---- the paper's equations, typed out for the expectations ----------------------------------
// S_B = 70 mm, B = 0.7, kappa_f = 1.0, kappa_o = 2.5, gamma_r = 0 (Figs. 13, 15).
inline double sd(double d_mm) { return 70.0 / d_mm; }
inline double psi_e(double x) { return 0.116 + 0.0281 * x; }  // Eq. 19
inline double psi_m(double n, double x) {
    return (0.26 + 0.0388 * n) * (1 + 0.11 * (x - 4.375));
}  // 20
inline double hr(double n, double x) {  // Eq. 18, Psi_u = Psi_e / Psi_m
    const double pe = psi_e(x), pu = pe / psi_m(n, x);
    return std::sqrt((1.0 + (1 - pe) * (n * n + 2)) / (pu * 0.7 * 2.5));
}
inline double alpha(double n, double x, bool a0) {  // Eq. 9 (gamma_r = 0), alpha_0 = Eq. 21 or 0
    return 1 - psi_m(n, x) + 1.0 / (2 * n * n) + (a0 ? 9.3 * std::pow(n, -1.9) : 0.0);
}
// F_R1_peak (N over the 0.3 m width) that makes the measured alpha_dyn = a:
// alpha = (F / 0.3) / (phi 2650 u^2 h).
inline double force_for_alpha(double a, double phi, double u, double h) {
    return a * 0.3 * phi * 2650 * u * u * h;
}

// A free twin with u, h (N_Fr as given, it is read, not recomputed) and phi_f.
inline void free_case(Cases& c, const std::string& stem, double n, double u = 3.0, double h = 0.05,
                      double phi = 0.55, std::map<std::string, double> more = {}) {
    more.insert(
        {{"N_Fr", n}, {"u_f_max", u}, {"h_f_max", h}, {"phi_f_at_max", phi}, {"phi_f_max", phi}});
    put(c, stem + "-free", more);
}

}  // namespace bbclaims
