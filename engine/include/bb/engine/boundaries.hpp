#pragma once
// Boundaries (engine/README.md, "Boundaries"): the periodic y direction, the outlet (particles
// past x = outlet_x are deleted at the next neighbour build, their energy booked as E_r) and the
// wall-contact slots (the walls within reach of each particle, with their tangential springs).
#include <cmath>
#include <cstdint>
#include <vector>

#include "bb/engine/energy_ledger.hpp"
#include "bb/engine/particles.hpp"
#include "bb/engine/vec3.hpp"
#include "bb/engine/walls.hpp"

namespace bb::engine {

// y periodic on [lo, hi).
struct PeriodicY {
    bool on = false;
    double lo = 0, hi = 0;
    double length() const { return hi - lo; }
    // x with y wrapped into [lo, hi) (x unchanged when not periodic).
    Vec3 wrap(const Vec3& x) const {
        if (!on) return x;
        const double L = hi - lo;
        Vec3 w = x;
        w.y -= L * std::floor((w.y - lo) / L);
        return w;
    }
};

struct RemovedParticle {
    int64_t id;
    int32_t species;
    double mass, kinetic, potential;
    Vec3 pos, vel;
};

// The outlet's deletions. Books every particle marked `leaving` in the ledger (E_r) and in
// `removed`, and returns the slots of the particles that stay, in slot order. Called by the
// neighbour build, between the drift and the second half kick: the velocities are completed to
// the full step with the last forces before the energy is booked.
std::vector<int32_t> take_leaving(const Particles& p, const Vec3& gravity, const Vec3& datum,
                                  double dt, EnergyLedger& ledger,
                                  std::vector<RemovedParticle>& removed);

// Refills the wall-contact slots of every particle: the active walls within reach (radius +
// skin), keeping the spring of a wall that was already in a slot. Throws bb::UserError when a
// particle is within reach of more than kWallSlots walls.
void refresh_wall_slots(Particles& p, const std::vector<Wall>& walls, double skin, int nthreads);

// Drops every contact with `wall` (a removed wall): no force from it is ever applied again.
void drop_wall_contacts(Particles& p, int wall);

}  // namespace bb::engine
