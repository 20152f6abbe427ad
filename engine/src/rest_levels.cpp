// Simulation::rest_levels: a read-only census of the particles at rest (simulation.hpp).
#include <algorithm>
#include <cmath>
#include <limits>

#include "bb/engine/simulation.hpp"

namespace bb::engine {

void Simulation::rest_levels(std::vector<double>& out) const {
    const size_t n = p_.size();
    out.resize(n);
    for (size_t i = 0; i < n; ++i)
        out[i] = std::max(norm(p_.vel[i]), norm(p_.omega[i]) * p_.radius[i]);
    // The particle's own level, before its partners' raise it.
    std::vector<double> self(out);
    const auto& rows = list_.row_start();
    const auto& nbr = list_.neighbors();
    if (rows.size() == n + 1) {
        const double L = cfg_.y_hi - cfg_.y_lo;
        for (size_t i = 0; i < n; ++i)
            for (int64_t k = rows[i]; k < rows[i + 1]; ++k) {
                const auto j = static_cast<size_t>(nbr[static_cast<size_t>(k)]);
                Vec3 d = p_.pos[i] - p_.pos[j];
                if (cfg_.periodic_y) d.y -= L * std::nearbyint(d.y / L);
                const double cut = p_.radius[i] + p_.radius[j];
                if (dot(d, d) >= cut * cut) continue;
                out[i] = std::max(out[i], self[j]);
                out[j] = std::max(out[j], self[i]);
            }
    }
    constexpr auto slots = static_cast<size_t>(kWallSlots);
    for (size_t i = 0; i < n; ++i)
        for (size_t s = 0; s < slots; ++s) {
            const int32_t w = p_.wall_id[i * slots + s];
            if (w < 0) continue;
            const Vec3& f = p_.wall_force[i * slots + s];
            const bool touching = f.x != 0 || f.y != 0 || f.z != 0;
            if (touching && walls_[static_cast<size_t>(w)].moving())
                out[i] = std::numeric_limits<double>::infinity();
        }
}

}  // namespace bb::engine
