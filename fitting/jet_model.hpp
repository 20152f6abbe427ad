#pragma once
// The jet impact model of the paper ("Analytical model and verification"), written once:
//   Eq. 9   alpha_dyn = (1 - psi_m) + (kappa_f - gamma_r B kappa_o (h_r/h_f)^2) / (2 N_Fr^2)
//                       + alpha_0
//   Eq. 18  h_r/h_f   = sqrt((kappa_f + (1 - psi_e)(N_Fr^2 + 2)) / (psi_u B kappa_o))
//   Eq. 19  psi_e     = a + b S_B/delta                       (a = 0.116, b = 0.0281)
//   Eq. 20  psi_m     = (c + d N_Fr)(1 + k (S_B/delta - x0))  (0.26, 0.0388, 0.11, x0 = 4.375)
//   Eq. 21  alpha_0   = p N_Fr^q                              (p = 9.3, q = -1.9)
//   psi_u = psi_e / psi_m.
// The empirical forms are templates (*_form) so that the Ceres fits in fits.cpp evaluate the very
// same expressions with automatic differentiation; everything else is plain double functions.
// Invalid input (non-positive N_Fr or diameter, a negative radicand in Eq. 18, ...) throws
// bb::UserError with one line saying which quantity is wrong.
#include <cmath>
#include <optional>

#include "paper.hpp"

namespace bb::jet {

// Coefficients of the empirical Eqs. 19-21; the defaults are the published values (paper.hpp).
struct Coefficients {
    double psi_e_a = paper::kPsiEA;     // Eq. 19 intercept
    double psi_e_b = paper::kPsiEB;     // Eq. 19 slope in S_B/delta
    double psi_m_c = paper::kPsiMC;     // Eq. 20
    double psi_m_d = paper::kPsiMD;     // Eq. 20, per unit N_Fr
    double psi_m_k = paper::kPsiMK;     // Eq. 20, S_B/delta correction ("subjectively given")
    double psi_m_x0 = paper::kPsiMX0;   // Eq. 20, reference S_B/delta (70 mm / 16 mm)
    double alpha0_p = paper::kAlpha0P;  // Eq. 21 prefactor
    double alpha0_q = paper::kAlpha0Q;  // Eq. 21 exponent
};

// Geometry and earth-pressure constants of Eqs. 9 and 18; defaults are the paper's.
struct Constants {
    double kappa_f = paper::kKappaF;              // longitudinal stress coefficient, incoming flow
    double kappa_o = paper::kKappaO;              // same for the outflow through the slits
    double gamma_r = paper::kGammaR;              // run-up correction in Eq. 9
    double opening_ratio = paper::kOpeningRatio;  // B = sum S_B / W_F
    double slit_m = paper::kSlit;                 // S_B, slit width [m]
};

// Fixed facts of the set-up used to normalise forces ("Numerical model based on the DEM").
inline constexpr double kRhoS = paper::kParticleDensity;   // particle density [kg/m^3]
inline constexpr double kFlumeWidth = paper::kFlumeWidth;  // W_F, width the row force acts on [m]

// --- empirical forms, templated for Ceres (T = double or ceres::Jet) ---
// ab = {a, b}
template <typename T>
T psi_e_form(const T* ab, double sb_over_delta) {
    return ab[0] + ab[1] * sb_over_delta;
}
// cdk = {c, d, k}
template <typename T>
T psi_m_form(const T* cdk, double froude, double sb_over_delta, double x0) {
    return (cdk[0] + cdk[1] * froude) * (1.0 + cdk[2] * (sb_over_delta - x0));
}
// pq = {p, q}
template <typename T>
T alpha0_form(const T* pq, double froude) {
    using std::pow;
    return pq[0] * pow(T(froude), pq[1]);
}

// --- the model, plain functions ---
// S_B/delta from the slit [m] and the particle diameter [mm]; diameter must be > 0.
double slit_ratio(double slit_m, double diameter_mm);
double psi_e(double sb_over_delta, const Coefficients& c = {});                 // Eq. 19
double psi_m(double froude, double sb_over_delta, const Coefficients& c = {});  // Eq. 20
double alpha0(double froude, const Coefficients& c = {});                       // Eq. 21
double psi_u(double psi_e, double psi_m);                                       // psi_e / psi_m
// Eq. 18. Throws if psi_u B kappa_o <= 0 or the radicand is negative.
double runup_ratio(double froude, double psi_e, double psi_u, const Constants& k = {});
// Eq. 9 with the given alpha_0 (pass 0 for the paper's uncorrected model).
double alpha_dyn(double froude, double psi_m, double runup_ratio, double alpha0,
                 const Constants& k = {});
// Eq. 18 solved for psi_e with psi_u = psi_e/psi_m substituted. Squaring Eq. 18 gives
//   R^2 psi_e B kappa_o / psi_m = kappa_f + (1 - psi_e)(N^2 + 2),
// which is linear in psi_e:  psi_e = (kappa_f + N^2 + 2) / (R^2 B kappa_o / psi_m + N^2 + 2).
double psi_e_from_runup(double froude, double runup_ratio, double psi_m, const Constants& k = {});
// Measured alpha_dyn = F_n / (rho_f u_f^2 h_f), F_n = force / width per unit width,
// rho_f = phi_f rho_s.
double measured_alpha_dyn(double force_n, double u_f, double h_f, double phi_f,
                          double rho_s = kRhoS, double width = kFlumeWidth);

struct Inputs {
    double diameter_mm = 10.0;
    double froude = 1.0;
    Constants constants{};
    std::optional<double> alpha0;  // empty: Eq. 21
};
struct Prediction {
    double sb_over_delta, psi_e, psi_m, psi_u, runup_ratio, alpha0, alpha_dyn;
    bool alpha0_from_eq21;
};
// Everything at once, as `bafflebench model` prints it.
Prediction predict(const Inputs& in, const Coefficients& c = {});

}  // namespace bb::jet
