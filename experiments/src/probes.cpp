#include "probes.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "paper.hpp"

namespace bb::exp {

using engine::Vec3;
using metrics::kNaN;

namespace {
// M1 averages need at least this many particles per baffle period (saltating front particles
// alone can set a spurious u_f maximum: experiments/README.md, "Probes").
constexpr int kM1MinPerPeriod = 10;
// Run-up: the 99th percentile of particle tops in the 3δ zone upstream of a row's face, if the
// zone holds at least this many particles per period (robust to single saltating particles).
constexpr int kRunupMinPerPeriod = 10;
constexpr double kRunupPercentile = 0.99;
constexpr double kRunupSlabDiameters = 3;

// Reorders `v` (a scratch buffer).
double percentile(std::vector<double>& v, double q) {
    if (v.empty()) return kNaN;
    const size_t k = static_cast<size_t>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
    return v[k];
}
}  // namespace

Probes::Probes(const Case& c, const Fidelity& f, const FlumeScene& scene)
    : c_(c),
      scene_(scene),
      sim_(*scene.sim),
      m1_(flume::m1_slab(c.mean_diameter())),
      slit_(flume::slit_slab(c.mean_diameter())),
      delta_(c.mean_diameter()),
      m1_min_(kM1MinPerPeriod * f.periods),
      runup_min_(kRunupMinPerPeriod * f.periods) {
    if (c.family == "bi")
        for (const auto& sp : c.mix) {
            char nm[32];
            std::snprintf(nm, sizeof nm, "_d%.0f", sp.diameter * 1e3);
            species_suffix_.push_back(nm);
        }
}

void Probes::sample() {
    s_["t"].push_back(sim_.time());
    s_["n_particles"].push_back(static_cast<double>(sim_.particles().size()));
    flow();
    front();
    if (c_.baffles())
        for (int r = 0; r < 2; ++r) row(r);
    energy();
}

void Probes::flow() {
    const auto& P = sim_.particles();
    const double W = scene_.width;
    double cnt = 0, sz = 0, su = 0, sm = 0, mom_in = 0, en_in = 0, mom_out = 0, en_out = 0;
    for (size_t i = 0; i < P.size(); ++i) {
        const Vec3& x = P.pos[i];
        const Vec3& v = P.vel[i];
        const double m = P.mass[i];
        const double ke = 0.5 * m * dot(v, v);
        if (m1_.contains(x.x)) {
            cnt += 1;
            sz += x.z;
            su += v.x;
            sm += m;
            mom_in += m * v.x * std::fabs(v.x);
            en_in += ke * v.x;
        }
        if (slit_.contains(x.x)) {
            mom_out += m * v.x * std::fabs(v.x);
            en_out += ke * v.x;
        }
    }
    const bool ok = cnt >= m1_min_;
    const double hf = ok ? 2 * sz / cnt : kNaN;
    s_["m1/n_particles"].push_back(cnt);
    s_["m1/mass"].push_back(sm * scene_.width_scale);
    s_["m1/h_f"].push_back(hf);
    s_["m1/u_f"].push_back(ok ? su / cnt : kNaN);
    s_["m1/phi_f"].push_back(ok ? sm / (flume::kDensity * hf * W * m1_.length()) : kNaN);
    // Fluxes per unit width through the M1 slab and the slab just past R1's slits:
    // momentum Σ m u|u| / Δl, kinetic energy Σ (½ m |v|²) u / Δl.
    s_["flux/momentum_in"].push_back(mom_in / m1_.length() / W);
    s_["flux/energy_in"].push_back(en_in / m1_.length() / W);
    s_["flux/momentum_out"].push_back(mom_out / slit_.length() / W);
    s_["flux/energy_out"].push_back(en_out / slit_.length() / W);
}

// The flow front: the front-most 5 % of the mass on the flume; its depth as h_f's definition.
void Probes::front() {
    const auto& P = sim_.particles();
    double mass_domain = 0;
    front_.clear();
    for (size_t i = 0; i < P.size(); ++i)
        if (P.pos[i].x < flume::kEndX) {
            mass_domain += P.mass[i];
            front_.emplace_back(P.pos[i].x, i);
        }
    std::sort(front_.begin(), front_.end(), [](auto& a, auto& b) { return a.first > b.first; });
    double acc = 0, fz = 0, fn = 0;
    for (const auto& [xx, i] : front_) {
        if (acc >= paper::kFrontMassShare * mass_domain) break;
        acc += P.mass[i];
        fz += P.pos[i].z;
        fn += 1;
    }
    s_["m1/x_front"].push_back(front_.empty() ? kNaN : front_.front().first);
    s_["m1/h_front"].push_back(fn > 0 ? 2 * fz / fn : kNaN);
}

// Row forces (x component: normal to the baffle faces), split static/dynamic and by species;
// the run-up at the row.
void Probes::row(int r) {
    const auto& P = sim_.particles();
    const double vstat2 = flume::kStaticSpeed * flume::kStaticSpeed;
    double total = 0, stat = 0, dyn = 0;
    std::vector<double> by_species(c_.mix.size(), 0.0);
    for (int w : scene_.rows[r]) total += sim_.wall_load(w).force.x;
    sim_.for_each_wall_contact([&](size_t i, int w, const Vec3& f) {
        if (scene_.row_of_wall[static_cast<size_t>(w)] != r) return;
        (dot(P.vel[i], P.vel[i]) < vstat2 ? stat : dyn) += f.x;
        by_species[static_cast<size_t>(P.species[i])] += f.x;
    });
    const std::string R = "force/R" + std::to_string(r + 1);
    s_[R + "_total"].push_back(total * scene_.width_scale);
    s_[R + "_static"].push_back(stat * scene_.width_scale);
    s_[R + "_dynamic"].push_back(dyn * scene_.width_scale);
    for (size_t k = 0; k < species_suffix_.size(); ++k)
        s_[R + species_suffix_[k]].push_back(by_species[k] * scene_.width_scale);
    const double face = r == 0 ? flume::kR1X : flume::kR2X;
    tops_.clear();
    for (size_t i = 0; i < P.size(); ++i)
        if (P.pos[i].x >= face - kRunupSlabDiameters * delta_ && P.pos[i].x < face)
            tops_.push_back(P.pos[i].z + P.radius[i]);
    const bool pile = static_cast<int>(tops_.size()) >= runup_min_;
    s_["runup/R" + std::to_string(r + 1)].push_back(pile ? percentile(tops_, kRunupPercentile)
                                                         : 0.0);
}

// The energy ledger (Figs. 2, 3).
void Probes::energy() {
    if (!scene_.ledger) {
        ek_max_ = std::max(ek_max_, sim_.kinetic_energy());
        return;
    }
    const auto& L = sim_.ledger();
    double pp = L.dissipated(0), pf = 0, pb = 0;
    for (size_t k = 1; k < L.class_names.size(); ++k)
        (L.class_names[k] == "baffle" ? pb : pf) += L.dissipated(k);
    const double ek = sim_.kinetic_energy(), ep = sim_.potential_energy();
    s_["energy/E_k"].push_back(ek);
    s_["energy/E_p"].push_back(ep);
    s_["energy/E_d_pp"].push_back(pp);
    s_["energy/E_d_pf"].push_back(pf);
    s_["energy/E_d_pb"].push_back(pb);
    s_["energy/E_r"].push_back(L.removed());
    s_["energy/E_s"].push_back(L.elastic);
    const double e0 = scene_.e0;
    const double closure = std::fabs(e0 - (ep + ek + pp + pf + pb + L.removed())) / e0;
    max_closure_ = std::max(max_closure_, closure);
    ek_max_ = std::max(ek_max_, ek);
}

}  // namespace bb::exp
