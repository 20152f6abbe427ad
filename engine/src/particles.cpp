#include "bb/engine/particles.hpp"

namespace bb::engine {

void Particles::resize(size_t n) {
    pos.resize(n);
    vel.resize(n);
    omega.resize(n);
    force.resize(n);
    torque.resize(n);
    omega_hat.resize(n);
    vel_pred.resize(n);
    omega_pred.resize(n);
    pos_at_build.resize(n);
    pos_at_walls.resize(n);
    radius.resize(n);
    inv_radius.resize(n);
    mass.resize(n);
    inv_mass.resize(n);
    inv_inertia.resize(n);
    material.resize(n);
    species.resize(n);
    id.resize(n);
    leaving.resize(n);
    wall_id.resize(n * kWallSlots, -1);
    wall_xi.resize(n * kWallSlots);
    wall_force.resize(n * kWallSlots);
}

namespace {
template <class T>
void gather(std::vector<T>& v, const std::vector<int32_t>& perm) {
    std::vector<T> out(perm.size());
    for (size_t i = 0; i < perm.size(); ++i) out[i] = v[static_cast<size_t>(perm[i])];
    v.swap(out);
}
template <class T>
void gather_slots(std::vector<T>& v, const std::vector<int32_t>& perm) {
    std::vector<T> out(perm.size() * kWallSlots);
    for (size_t i = 0; i < perm.size(); ++i)
        for (int s = 0; s < kWallSlots; ++s)
            out[i * kWallSlots + s] = v[static_cast<size_t>(perm[i]) * kWallSlots + s];
    v.swap(out);
}
}  // namespace

void Particles::permute(const std::vector<int32_t>& perm) {
    gather(pos, perm);
    gather(vel, perm);
    gather(omega, perm);
    gather(force, perm);
    gather(torque, perm);
    gather(omega_hat, perm);
    gather(vel_pred, perm);
    gather(omega_pred, perm);
    gather(pos_at_build, perm);
    gather(pos_at_walls, perm);
    gather(radius, perm);
    gather(inv_radius, perm);
    gather(mass, perm);
    gather(inv_mass, perm);
    gather(inv_inertia, perm);
    gather(material, perm);
    gather(species, perm);
    gather(id, perm);
    gather(leaving, perm);
    gather_slots(wall_id, perm);
    gather_slots(wall_xi, perm);
    gather_slots(wall_force, perm);
}

}  // namespace bb::engine
