#pragma once
// The energy ledger (engine/README.md, "Energy ledger"; paper Eqs. 1–3 and Fig. 2): energy the
// contacts dissipate, by contact class (particle–particle, then one class per wall tag) and by
// mechanism, the energy removed at the outlet, the elastic energy stored in the contacts and the
// work moving walls do. The balance it keeps is
//     E_k + E_p + E_d + E_r + E_s = E_0 + W.
#include <string>
#include <vector>

namespace bb::engine {

struct EnergyLedger {
    std::vector<std::string> class_names;  // [0] particle-particle, then one per wall tag
    std::vector<double> normal, tangential, rolling;  // dissipated, per class (J)
    double removed_kinetic = 0, removed_potential = 0, removed_mass = 0;  // outlet (E_r = KE+PE)
    long long removed_count = 0;
    double elastic = 0;  // E_s: elastic energy stored in contacts at the last step
    // W: work moving walls did on the particles, Σ F_wall→particle · v_wall Δt over the
    // contacts of every step (ledger on).
    double wall_work = 0;

    EnergyLedger();  // with the particle-particle class
    double dissipated(size_t cls) const { return normal[cls] + tangential[cls] + rolling[cls]; }
    double dissipated_total() const;
    double removed() const { return removed_kinetic + removed_potential; }
    // The class of a wall tag (walls with the same tag share one class), added when new.
    int class_for(const std::string& tag);
    size_t classes() const { return class_names.size(); }
};

}  // namespace bb::engine
