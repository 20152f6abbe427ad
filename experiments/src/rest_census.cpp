#include "rest_census.hpp"

#include <algorithm>
#include <cmath>

#include "flume_geometry.hpp"

namespace bb::exp {

void RestCensus::observe(const engine::Simulation& sim, const std::string& phase, long long steps) {
    if (steps <= 0) return;
    if (!tally_.count(phase)) order_.push_back(phase);
    auto& t = tally_[phase];
    sim.rest_levels(levels_);
    const auto& P = sim.particles();
    const double w = static_cast<double>(steps);
    for (size_t i = 0; i < P.size(); ++i) {
        const double x = P.pos[i].x;
        const int region = x < flume::kGateX ? 0 : x < flume::kR1X ? 1 : 2;
        const double self =
            std::max(engine::norm(P.vel[i]), engine::norm(P.omega[i]) * P.radius[i]);
        for (Tally* a : {&t[static_cast<size_t>(region)], &t[kRegions]}) {
            a->steps += w;
            for (size_t k = 0; k < kSpeeds.size(); ++k) {
                if (self < kSpeeds[k]) a->still[k] += w;
                if (levels_[i] < kSpeeds[k]) a->rest[k] += w;
            }
        }
    }
}

void RestCensus::print(std::FILE* out) const {
    static const char* const names[] = {"release box", "gate to R1", "beyond R1", "all"};
    std::fprintf(out,
                 "rest census (share of particle-steps; still: |v| and |w| R below v; at rest: "
                 "still with every sphere it touches still and no moving wall)\n");
    std::fprintf(out, "  %-24s %-12s %10s", "phase", "region", "p-steps");
    for (double v : kSpeeds) std::fprintf(out, "   still<%-6g rest<%-6g", v, v);
    std::fprintf(out, "\n");
    auto row = [&](const std::string& phase, const char* region, const Tally& a) {
        std::fprintf(out, "  %-24s %-12s %10.3e", phase.c_str(), region, a.steps);
        for (size_t k = 0; k < kSpeeds.size(); ++k)
            std::fprintf(out, "   %11.4f %11.4f", a.steps > 0 ? a.still[k] / a.steps : 0.0,
                         a.steps > 0 ? a.rest[k] / a.steps : 0.0);
        std::fprintf(out, "\n");
    };
    Tally total;
    for (const auto& phase : order_) {
        const auto& t = tally_.at(phase);
        for (int r = 0; r <= kRegions; ++r)
            if (t[static_cast<size_t>(r)].steps > 0)
                row(phase, names[r], t[static_cast<size_t>(r)]);
        if (phase.rfind("packing", 0) == 0) continue;  // a separate simulation, cached
        total.steps += t[kRegions].steps;
        for (size_t k = 0; k < kSpeeds.size(); ++k) {
            total.still[k] += t[kRegions].still[k];
            total.rest[k] += t[kRegions].rest[k];
        }
    }
    if (total.steps > 0) row("run (every phase)", names[kRegions], total);
}

}  // namespace bb::exp
