#include "bb/engine/boundaries.hpp"

#include <string>

#include "io/error.hpp"

namespace bb::engine {

std::vector<int32_t> take_leaving(const Particles& p, const Vec3& gravity, const Vec3& datum,
                                  double dt, EnergyLedger& ledger,
                                  std::vector<RemovedParticle>& removed) {
    const size_t n_old = p.size();
    std::vector<int32_t> keep;
    keep.reserve(n_old);
    for (size_t i = 0; i < n_old; ++i) {
        if (!p.leaving[i]) {
            keep.push_back(static_cast<int32_t>(i));
            continue;
        }
        RemovedParticle r;
        r.id = p.id[i];
        r.species = p.species[i];
        r.mass = p.mass[i];
        // Complete the particle's velocity to the full step (with the last forces) before
        // booking its energy.
        const double h = 0.5 * dt;
        const Vec3 v = p.vel[i] + (p.force[i] * p.inv_mass[i] + gravity) * h;
        const Vec3 w = p.omega[i] + p.torque[i] * (p.inv_inertia[i] * h);
        r.kinetic = 0.5 * p.mass[i] * dot(v, v) + 0.5 / p.inv_inertia[i] * dot(w, w);
        r.potential = -p.mass[i] * dot(gravity, p.pos[i] - datum);
        r.pos = p.pos[i];
        r.vel = v;
        ledger.removed_kinetic += r.kinetic;
        ledger.removed_potential += r.potential;
        ledger.removed_mass += r.mass;
        ledger.removed_count += 1;
        removed.push_back(r);
    }
    return keep;
}

void refresh_wall_slots(Particles& p, const std::vector<Wall>& walls, double skin, int nthreads) {
    const size_t n = p.size();
    const Vec3* pos = p.pos.data();
    const double* rad = p.radius.data();
    int overflow = 0;
#pragma omp parallel for schedule(dynamic, 256) num_threads(nthreads) if (nthreads > 1) reduction(+ : overflow)
    for (size_t i = 0; i < n; ++i) {
        int32_t ids[kWallSlots];
        Vec3 xs[kWallSlots];
        int m = 0;
        for (size_t w = 0; w < walls.size(); ++w) {
            if (!walls[w].active) continue;
            double dist;
            Vec3 nn;
            if (!wall_gap(walls[w], pos[i], rad[i] + skin, dist, nn)) continue;
            if (m == kWallSlots) {
                ++overflow;
                break;
            }
            Vec3 keepxi{};
            for (int s = 0; s < kWallSlots; ++s)
                if (p.wall_id[i * kWallSlots + static_cast<size_t>(s)] == static_cast<int32_t>(w))
                    keepxi = p.wall_xi[i * kWallSlots + static_cast<size_t>(s)];
            ids[m] = static_cast<int32_t>(w);
            xs[m] = keepxi;
            ++m;
        }
        for (int s = 0; s < kWallSlots; ++s) {
            const size_t k = i * kWallSlots + static_cast<size_t>(s);
            p.wall_id[k] = s < m ? ids[s] : -1;
            p.wall_xi[k] = s < m ? xs[s] : Vec3{};
            p.wall_force[k] = Vec3{};
        }
    }
    if (overflow)
        throw UserError("a particle is within reach of more than " + std::to_string(kWallSlots) +
                        " walls at once; walls overlap too much");
}

void drop_wall_contacts(Particles& p, int wall) {
    for (size_t k = 0; k < p.wall_id.size(); ++k)
        if (p.wall_id[k] == wall) {
            p.wall_id[k] = -1;
            p.wall_xi[k] = Vec3{};
            p.wall_force[k] = Vec3{};
        }
}

}  // namespace bb::engine
