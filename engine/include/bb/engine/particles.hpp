#pragma once
// Particle storage as structure of arrays: one array per quantity, index = particle slot.
// Slots are reordered (spatial sort) at every neighbour-list rebuild; `id` is the stable identity.
#include <cstdint>
#include <vector>

#include "bb/engine/vec3.hpp"

namespace bb::engine {

// Walls a particle may touch at once (e.g. base + baffle + gate); more is an error.
inline constexpr int kWallSlots = 4;

struct Particles {
    std::vector<Vec3> pos, vel, omega;
    std::vector<Vec3> force, torque;  // contact force and torque of the last evaluation
    std::vector<Vec3> omega_hat;      // unit ω at the half step (rolling friction)
    // v and ω predicted at the full step with the last forces (damping; integrator.hpp).
    std::vector<Vec3> vel_pred, omega_pred;
    std::vector<Vec3> pos_at_build;  // at the last neighbour build (the pair list's skin check)
    std::vector<Vec3> pos_at_walls;  // at the last wall-slot refresh (the wall slots' check)
    std::vector<double> radius, inv_radius, mass, inv_mass, inv_inertia;
    std::vector<int32_t> material, species;
    std::vector<int64_t> id;
    std::vector<uint8_t> leaving;  // crossed the outlet; removed at the next rebuild
    // Wall contact slots, kWallSlots per particle: wall index (-1 empty), spring, last force on
    // the wall from this particle.
    std::vector<int32_t> wall_id;
    std::vector<Vec3> wall_xi, wall_force;

    size_t size() const { return pos.size(); }
    void resize(size_t n);
    // Keep slots perm[0..m): new slot i takes old slot perm[i].
    void permute(const std::vector<int32_t>& perm);
};

}  // namespace bb::engine
