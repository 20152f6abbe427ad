#pragma once
// The paper's flume ("Numerical model based on the DEM", Fig. 1; experiments/README.md), in model
// coordinates: base z = 0, x downslope, y across. Block from x = 0 (back wall) to the gate at
// x = 0.4 m; R1's upstream face 1.9 m downstream of the gate; R2 L_B = 0.21 m behind R1; distal
// end (outlet) at x = 4.0 m; energy datum at the distal end (x = 4, z = 0), as the paper's Eq. 3.
// Used by the scene (experiments/src) and by the probe windows of the registry alike.
#include "paper.hpp"

namespace bb::exp {

namespace flume {
inline constexpr double kGateX = paper::kBlockLength;
inline constexpr double kR1X = kGateX + paper::kGateToR1;  // upstream face of R1
inline constexpr double kRowSpacing = paper::kRowSpacing;  // L_B, face to face
inline constexpr double kR2X = kR1X + kRowSpacing;
inline constexpr double kBaffleSize = paper::kBaffleSize;  // 30 x 30 mm blocks
inline constexpr double kSlit = paper::kSlit;              // S_B
inline constexpr double kPeriod = kSlit + kBaffleSize;
inline constexpr double kBaffleHeight = 1.0;  // never overtopped (run-up < 0.55 m)
inline constexpr double kEndX = paper::kFlumeLength;
inline constexpr double kPaperWidth = paper::kFlumeWidth;    // W_F
inline constexpr double kPaperMass = paper::kReleaseMass;    // kg for W_F
inline constexpr double kDensity = paper::kParticleDensity;  // ρ_s
// W_F / W: what a scene of simulated width W multiplies its row forces and masses by, to report
// them per the paper's width.
inline constexpr double width_scale(double W) { return kPaperWidth / W; }

// A slab of the flume, x in [lo, hi), over the whole depth and width.
struct Slab {
    double lo, hi;
    double length() const { return hi - lo; }
    bool contains(double x) const { return x >= lo && x < hi; }
};
// M1: 4 δ long, immediately behind (upstream of) R1's face, at R1's position in free-flow runs
// ("Free-flow properties"); δ is the mass-weighted mean diameter for mixtures.
inline Slab m1_slab(double delta) { return {kR1X - paper::kM1LengthDiameters * delta, kR1X}; }
// The slab just past R1's slits, as long as M1: what crosses it has passed the first row.
inline Slab slit_slab(double delta) {
    return {kR1X + kBaffleSize, kR1X + kBaffleSize + paper::kM1LengthDiameters * delta};
}
}  // namespace flume

}  // namespace bb::exp
