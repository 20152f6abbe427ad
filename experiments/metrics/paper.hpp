#pragma once
// The paper's fixed numbers, defined once for every stage (Zhang & Huang). Table 1 values are
// also transcribed in reference_tables/table1_dem_parameters.csv; tests/experiments checks that
// the two agree, so neither can drift. Everything here is as printed; what the paper leaves
// open (how the gate opens, how M1 is reduced, ...) is a recorded
// choice of the scene (experiments/README.md), not here.
namespace bb::paper {

// ---- Table 1: DEM input parameters -----------------------------------------------------------
inline constexpr double kGravity = 9.81;          // g (m/s²)
inline constexpr double kParticleDensity = 2650;  // ρ_s (kg/m³)
inline constexpr double kParticleYoung = 50e9;    // E_s (Pa)
inline constexpr double kParticlePoisson = 0.12;  // ν_s
inline constexpr double kBarrierDensity = 900;    // ρ_0 of the baffles (kg/m³)
inline constexpr double kFlumeDensity = 2800;     // ρ_0 of the flume (kg/m³)
inline constexpr double kBarrierYoung = 1e9;      // E_0 of the baffles (Pa)
inline constexpr double kFlumeYoung = 71e9;       // E_0 of the flume (Pa)
inline constexpr double kWallPoisson = 0.2;       // ν_0, baffles and flume
inline constexpr double kRestitution = 0.5;       // e_c, one value for every contact
inline constexpr double kParticleFriction = 0.7;  // μ_s
inline constexpr double kParticleRolling = 0.06;  // μ_rs (EDEM type A rolling friction, Eq. 24)
inline constexpr double kWallFriction = 0.364;    // μ_0, flume and baffles
inline constexpr double kWallRolling = 0.01;      // μ_r0, flume and baffles
inline constexpr double kTimeStep = 1e-6;         // Δt (s)

// ---- The set-up ("Numerical model based on the DEM", Fig. 1) ----------------------------------
inline constexpr double kFlumeWidth = 0.3;    // W_F (m): the released block's width and the period
inline constexpr double kReleaseMass = 40.0;  // kg of spheres in the block (for W_F)
inline constexpr double kBlockLength = 0.4;   // block 0.4 m (x) × 0.3 m (y) × ≈ 0.23 m (z)
inline constexpr double kBlockHeight = 0.23;  // m, as printed ("0.4m × 0.3m × 0.23m")
inline constexpr double kFlumeLength = 4.0;   // m, open distal end
inline constexpr double kGateToR1 = 1.9;      // R1 stands 1.9 m downstream of the gate (m)
inline constexpr double kRowSpacing = 0.21;   // L_B between R1 and R2 (m)
inline constexpr double kBaffleSize = 0.030;  // baffles are 30 mm × 30 mm blocks (m)
inline constexpr double kSlit = 0.070;        // S_B (m)
inline constexpr double kOpeningRatio = 0.7;  // B = Σ S_B / W_F (3 slits of 70 mm in 0.3 m)

// ---- Measurements ("Free-flow properties", Fig. 4, Table 4) ----------------------------------
inline constexpr double kM1LengthDiameters = 4.0;  // M1 is 4 δ long
inline constexpr double kFrontMassShare = 0.05;    // front-most 5 % (Ng et al. 2019; Table 4)
inline constexpr int kSmoothPoints = 5;            // "5 pts FFT smooth" (Fig. 4 caption)

// ---- The jet model (Eqs. 9, 18) and its published empirical coefficients (Eqs. 19–21) --------
inline constexpr double kKappaF = 1.0;    // κ_f (Fig. 13 caption)
inline constexpr double kKappaO = 2.5;    // κ_o
inline constexpr double kGammaR = 0.0;    // γ_r
inline constexpr double kPsiEA = 0.116;   // Eq. 19: Ψ_e = a + b S_B/δ
inline constexpr double kPsiEB = 0.0281;  //
inline constexpr double kPsiMC = 0.26;    // Eq. 20: Ψ_m = (c + d N_Fr)[1 + k (S_B/δ − x0)]
inline constexpr double kPsiMD = 0.0388;  //
inline constexpr double kPsiMK = 0.11;    //
inline constexpr double kPsiMX0 = 4.375;  //   x0 = 70 mm / 16 mm
inline constexpr double kAlpha0P = 9.3;   // Eq. 21: α_0 = p N_Fr^q
inline constexpr double kAlpha0Q = -1.9;  //

}  // namespace bb::paper
