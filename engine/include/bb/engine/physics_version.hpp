#pragma once
// The version of what the engine computes for a given scene: the contact law (contact.hpp,
// force_loop.cpp: Hertz-Mindlin with damping, Coulomb friction, type A rolling friction), the
// wall contacts and the integrator (integrator.hpp). Bump it in the same commit that changes any
// of them in a way that moves a result (not for speed-ups that keep results bit for bit): a
// committed reference made by the old physics then reads as stale (experiments/src/reference.cpp).
namespace bb::engine {

// 2: no floating-point contraction (-ffp-contract=off) and no vectorised FFT smoothing: the
// same law, other roundings.
inline constexpr int kPhysicsVersion = 2;

}  // namespace bb::engine
