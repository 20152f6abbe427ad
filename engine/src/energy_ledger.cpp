#include "bb/engine/energy_ledger.hpp"

namespace bb::engine {

EnergyLedger::EnergyLedger()
    : class_names{"particle-particle"}, normal(1, 0.0), tangential(1, 0.0), rolling(1, 0.0) {}

double EnergyLedger::dissipated_total() const {
    double s = 0;
    for (size_t c = 0; c < normal.size(); ++c) s += dissipated(c);
    return s;
}

int EnergyLedger::class_for(const std::string& tag) {
    for (size_t c = 1; c < class_names.size(); ++c)
        if (class_names[c] == tag) return static_cast<int>(c);
    class_names.push_back(tag);
    normal.push_back(0);
    tangential.push_back(0);
    rolling.push_back(0);
    return static_cast<int>(class_names.size() - 1);
}

}  // namespace bb::engine
