#pragma once
// What the report needs of the jet model (Eqs. 9, 18–21) to redraw Fig. 13, 15 and 16, and the
// reading of the fit output (results/fit.json). The equations are fitting/jet_model.hpp's
// (bb::jet); this header only adapts them (coefficient slots, NaN instead of throwing).
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "io/json.hpp"
#include "jet_model.hpp"

namespace bb::report {

// Psi_e = e0 + e1 S_B/delta (Eq. 19); Psi_m = (m0 + m1 N_Fr)[1 + m2 (S_B/delta - 4.375)] (Eq. 20);
// alpha_0 = a0 N_Fr^a1 (Eq. 21). Defaults: the published values.
struct JetCoefficients {
    double e0 = 0.116, e1 = 0.0281;
    double m0 = 0.26, m1 = 0.0388, m2 = 0.11;
    double a0 = 9.3, a1 = -1.9;
};

// S_B (m), from the model's constants (kappa_f, kappa_o, gamma_r and B are used as defaulted
// there).
inline const double kSlitWidth = jet::Constants{}.slit_m;

double model_psi_e(const JetCoefficients& c, double sb_over_d);
double model_psi_m(const JetCoefficients& c, double n_fr, double sb_over_d);
double model_hr_over_hf(const JetCoefficients& c, double n_fr, double sb_over_d);  // Eq. 18
double model_alpha_dyn(const JetCoefficients& c, double n_fr, double sb_over_d,
                       bool with_alpha0);  // Eq. 9 with gamma_r = 0

// One fitted coefficient as shown in the fit section.
struct FitCoefficient {
    std::string equation, name;
    std::optional<double> ours, std_error, published;
};

struct FitSummary {
    bool present = false;
    std::string path, source, note;
    std::vector<FitCoefficient> coefficients;
    std::vector<std::pair<std::string, double>> rms;  // per section
    std::vector<std::pair<std::string, std::string>> assumptions;
    // alpha0.points of fit.json: (diameter_mm, N_Fr, measured alpha_dyn, phi_f used).
    struct AlphaPoint {
        double diameter_mm, froude, alpha_dyn, phi_f;
    };
    std::vector<AlphaPoint> alpha_points;
    // Every point of the psi_e, psi_m and alpha0 sections as fit.json lists it: the section, the
    // case it came from (`case`) and its numeric fields (e.g. sb_over_delta, psi_e; froude,
    // alpha0_error, force_r1_N). The refit claims judge the claim's cases from these.
    struct Point {
        std::string section, case_name;
        std::map<std::string, double> values;
    };
    std::vector<Point> points;
    // Our coefficients mapped onto the equations' slots, where the fit gives them.
    std::optional<JetCoefficients> ours;
};

// Reads fit.json; every part is optional. A missing file gives present = false.
FitSummary read_fit(const std::string& path);

}  // namespace bb::report
