#include "probes.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "bytes.hpp"
#include "paper.hpp"

namespace bb::exp {

using engine::Vec3;
using metrics::kNaN;

namespace {
// Reorders `v` (a scratch buffer).
double percentile(std::vector<double>& v, double q) {
    if (v.empty()) return kNaN;
    const size_t k = static_cast<size_t>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
    return v[k];
}
}  // namespace

Probes::M1Window::M1Window(const std::string& prefix, flume::Slab s, int min)
    : slab(s), min_count(min), keys{prefix + "n_particles", prefix + "mass",   prefix + "h_f",
                                    prefix + "u_f",         prefix + "u_mass", prefix + "phi_f"} {}

Probes::RunupWindow::RunupWindow(const std::string& prefix, double s, bool f)
    : slab(s), flowing(f), keys{prefix + "R1", prefix + "R2"} {}

Probes::Probes(const Case& c, const Fidelity& f, const FlumeScene& scene)
    : c_(c),
      scene_(scene),
      sim_(*scene.sim),
      m1_(flume::m1_slab(c.mean_diameter())),
      slit_(flume::slit_slab(c.mean_diameter())),
      delta_(c.mean_diameter()),
      // M1 averages need a minimum content (saltating front particles alone can set a spurious
      // u_f maximum), the run-up slab too (robust to single saltating particles): choices.hpp.
      m1_min_(f.choices.m1_min_count(c, f.periods_for(c))),
      runup_min_(static_cast<int>(std::lround(f.choices.runup_min_per_period)) * f.periods_for(c)),
      runup_percentile_(f.choices.runup_percentile),
      runup_slab_(f.choices.runup_slab),
      static_speed_(f.choices.static_speed),
      per_row_(3 + (c.family == "bi" ? c.mix.size() : 0)),
      mean_(f.choices.force_interval, 2 * per_row_),
      fine_(kFineInterval, 2) {
    if (c.family == "bi")
        for (const auto& sp : c.mix) {
            char nm[32];
            std::snprintf(nm, sizeof nm, "_d%.0f", sp.diameter * 1e3);
            species_suffix_.push_back(nm);
        }
    // The default windows, then those of the recorded alternatives (choices.hpp): M1 past R1;
    // for a mixture, M1 and the run-up slab of the number-weighted mean and the coarse diameter.
    m1_windows_.emplace_back("m1/", m1_, m1_min_);
    m1_windows_.emplace_back("alt/m1_side=downstream/m1/", slit_, m1_min_);
    runup_windows_.emplace_back("runup/", runup_slab_, false);
    runup_windows_.emplace_back("alt/runup_layer=flowing/runup/", runup_slab_, true);
    if (c.family == "bi")
        for (const char* d : {"number", "coarse"}) {
            Choices ch = f.choices;
            ch.delta = d;
            const Case alt = ch.metric_case(c);
            const double da = alt.mean_diameter();
            const std::string pre = std::string("alt/delta=") + d + "/";
            m1_windows_.emplace_back(pre + "m1/", flume::m1_slab(da),
                                     ch.m1_min_count(alt, f.periods_for(c)));
            runup_windows_.emplace_back(pre + "runup/", runup_slab_ * da / delta_, false);
        }
    // flow() sums every window in one pass over the spheres, into a fixed array.
    if (m1_windows_.size() > kMaxM1Windows) throw std::logic_error("probes: too many M1 windows");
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
    struct Sums {
        double cnt = 0, sz = 0, su = 0, speed = 0, sm = 0, smu = 0;
    };
    std::array<Sums, kMaxM1Windows> acc{};  // one per M1 window
    const size_t nw = m1_windows_.size();
    double mom_in = 0, en_in = 0, mom_out = 0, en_out = 0;
    for (size_t i = 0; i < P.size(); ++i) {
        const Vec3& x = P.pos[i];
        const Vec3& v = P.vel[i];
        const double m = P.mass[i];
        const double ke = 0.5 * m * dot(v, v);
        for (size_t k = 0; k < nw; ++k)
            if (m1_windows_[k].slab.contains(x.x)) {
                Sums& a = acc[k];
                a.cnt += 1;
                a.sz += x.z;
                a.su += v.x;
                a.speed += std::sqrt(dot(v, v));
                a.sm += m;
                a.smu += m * v.x;
            }
        if (m1_.contains(x.x)) {
            mom_in += m * v.x * std::fabs(v.x);
            en_in += ke * v.x;
        }
        if (slit_.contains(x.x)) {
            mom_out += m * v.x * std::fabs(v.x);
            en_out += ke * v.x;
        }
    }
    for (size_t k = 0; k < nw; ++k) {
        const M1Window& w = m1_windows_[k];
        const Sums& a = acc[k];
        const bool ok = a.cnt >= w.min_count;
        const double hf = ok ? 2 * a.sz / a.cnt : kNaN;
        s_[w.keys[0]].push_back(a.cnt);
        s_[w.keys[1]].push_back(a.sm * scene_.width_scale);
        s_[w.keys[2]].push_back(hf);
        s_[w.keys[3]].push_back(ok ? a.su / a.cnt : kNaN);
        s_[w.keys[4]].push_back(ok ? a.smu / a.sm : kNaN);
        s_[w.keys[5]].push_back(ok ? a.sm / (flume::kDensity * hf * W * w.slab.length()) : kNaN);
        static const std::string speed_key = "alt/velocity=speed/m1/u_f";
        if (k == 0) s_[speed_key].push_back(ok ? a.speed / a.cnt : kNaN);
    }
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

void Probes::row_loads(std::vector<double>& out, bool split) const {
    out.assign(2 * per_row_, 0.0);
    const auto& P = sim_.particles();
    const double vstat2 = static_speed_ * static_speed_;
    bool loaded = false;
    for (int r = 0; r < 2; ++r)
        for (int w : scene_.rows[r]) {
            const Vec3& f = sim_.wall_load(w).force;
            out[r * per_row_] += f.x;
            loaded = loaded || f.x != 0 || f.y != 0 || f.z != 0;
        }
    if (split && loaded)
        sim_.for_each_wall_contact([&](size_t i, int w, const Vec3& f) {
            const int r = scene_.row_of_wall[static_cast<size_t>(w)];
            if (r < 0) return;
            double* row = &out[static_cast<size_t>(r) * per_row_];
            (dot(P.vel[i], P.vel[i]) < vstat2 ? row[1] : row[2]) += f.x;
            if (per_row_ > 3) row[3 + static_cast<size_t>(P.species[i])] += f.x;
        });
    for (double& x : out) x *= scene_.width_scale;
}

void Probes::after_step() {
    const double t1 = sim_.time(), t0 = t1 - sim_.dt();
    row_loads(loads_, true);
    mean_.add(t0, t1, loads_.data());
    fine_loads_ = {loads_[0], loads_[per_row_]};
    fine_.add(t0, t1, fine_loads_.data());
}

void Probes::adopt(const Approach& a) {
    s_ = a.series;
    const size_t n = s_["t"].size();
    if (c_.baffles()) {
        for (int r = 0; r < 2; ++r) {
            const std::string R = "force/R" + std::to_string(r + 1);
            for (const char* k : {"_total", "_static", "_dynamic"}) s_[R + k].assign(n, 0.0);
            for (const auto& sfx : species_suffix_) s_[R + sfx].assign(n, 0.0);
            for (const RunupWindow& w : runup_windows_)
                s_[w.keys[static_cast<size_t>(r)]].assign(n, 0.0);
        }
        mean_.advance_to(a.t_branch);
        fine_.advance_to(a.t_branch);
    }
    ek_max_ = a.ek_max;
    max_closure_ = a.max_closure;
}

std::string Probes::save_state() const {
    ByteWriter w;
    w.named(s_);
    w.pod(ek_max_);
    w.pod(max_closure_);
    for (const metrics::IntervalMeans* m : {&mean_, &fine_}) {
        w.pod(static_cast<uint64_t>(m->impulses().size()));
        for (const auto& v : m->impulses()) w.doubles(v);
    }
    return w.bytes;
}

void Probes::restore_state(const std::string& bytes) {
    ByteReader r(bytes);
    s_ = r.named();
    ek_max_ = r.pod<double>();
    max_closure_ = r.pod<double>();
    for (metrics::IntervalMeans* m : {&mean_, &fine_}) {
        std::vector<std::vector<double>> impulse(r.length(8));
        for (auto& v : impulse) v = r.doubles();
        try {
            m->set_impulses(std::move(impulse));
        } catch (const std::invalid_argument& e) {
            throw UserError(std::string("probe state: ") + e.what());
        }
    }
    if (!r.at_end()) throw UserError("probe state: bytes after its end");
}

std::array<double, 4> Probes::watched() const {
    if (!c_.baffles()) return {};
    const double t = sim_.time();
    auto last = [&](const char* k) {
        const auto it = s_.find(k);
        return it == s_.end() || it->second.empty() ? 0.0 : it->second.back();
    };
    return {mean_.recent(0, t, 5), mean_.recent(per_row_, t, 5), last("runup/R1"),
            last("runup/R2")};
}

void Probes::finish() {
    if (!c_.baffles()) return;
    const double t = sim_.time();
    s_["mean/t"] = mean_.ends(t);
    s_["fine/t"] = fine_.ends(t);
    for (int r = 0; r < 2; ++r) {
        const std::string R = r == 0 ? "R1" : "R2";
        const size_t base = static_cast<size_t>(r) * per_row_;
        s_["mean/" + R + "_total"] = mean_.means(base, t);
        s_["mean/" + R + "_static"] = mean_.means(base + 1, t);
        s_["mean/" + R + "_dynamic"] = mean_.means(base + 2, t);
        for (size_t k = 0; k < species_suffix_.size(); ++k)
            s_["mean/" + R + species_suffix_[k]] = mean_.means(base + 3 + k, t);
        s_["fine/" + R + "_total"] = fine_.means(static_cast<size_t>(r), t);
    }
}

// Row forces at the sample instant (x component: normal to the baffle faces), split static /
// dynamic and by species; the run-up at the row.
void Probes::row(int r) {
    const auto& P = sim_.particles();
    const double vstat2 = static_speed_ * static_speed_;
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
    for (const RunupWindow& w : runup_windows_)
        s_[w.keys[static_cast<size_t>(r)]].push_back(runup(r, w));
}

// The run-up at row r in window w: the choice runup_percentile of the sphere tops z + r in the
// slab x in [face - slab delta, face), 0 while it holds fewer than runup_min spheres.
double Probes::runup(int r, const RunupWindow& w) {
    const auto& P = sim_.particles();
    const double vstat2 = static_speed_ * static_speed_;
    const double face = r == 0 ? flume::kR1X : flume::kR2X;
    tops_.clear();
    for (size_t i = 0; i < P.size(); ++i)
        if (P.pos[i].x >= face - w.slab * delta_ && P.pos[i].x < face &&
            (!w.flowing || dot(P.vel[i], P.vel[i]) >= vstat2))
            tops_.push_back(P.pos[i].z + P.radius[i]);
    const bool pile = static_cast<int>(tops_.size()) >= runup_min_;
    return pile ? percentile(tops_, runup_percentile_) : 0.0;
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
