#include "plan.hpp"

#include <cmath>

#include "flume.hpp"
#include "flume_geometry.hpp"

namespace bb::exp {

CasePlan plan_case(const Case& c, const Fidelity& f) {
    CasePlan p;
    p.c = c;
    p.f = f;
    p.periods = f.periods_for(c);
    p.width = f.width_for(c);
    p.width_scale = flume::width_scale(p.width);
    // Table 2 read as mass fractions of the simulated width's share of the paper's 40 kg.
    p.mass = flume::kPaperMass * p.width / flume::kPaperWidth * f.mass_scale;
    for (const auto& s : c.mix) {
        const double r = 0.5 * s.diameter;
        p.counts.push_back(std::lround(p.mass * s.mass_fraction /
                                       (flume::kDensity * 4.0 / 3.0 * M_PI * r * r * r)));
        p.particles += p.counts.back();
    }
    p.packing.table =
        table1_materials(f.young_factor(), f.young_floor, p.packing.particle, p.packing.flume,
                         p.packing.barrier, true, f.choices.packing != "frictionless");
    p.scene.table =
        table1_materials(f.young_factor(), f.young_floor, p.scene.particle, p.scene.flume,
                         p.scene.barrier, f.choices.rolling == "type A", true);
    p.packing_key = packing_key(p);
    return p;
}

}  // namespace bb::exp
