#include "run.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <numeric>

#include "bb/engine/simulation.hpp"
#include "flume.hpp"
#include "hash.hpp"
#include "io/error.hpp"
#include "tradeoff.hpp"
#include "validate.hpp"

namespace bb::exp {

using engine::Vec3;
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Bump when the scene or a probe definition changes: results then read as stale.
constexpr int kProbeVersion = 2;
// M1 averages need at least this many particles per baffle period (saltating front particles alone
// can set a spurious u_f maximum, DESIGN.md §1).
constexpr int kM1MinPerPeriod = 10;
// Run-up: the 99th percentile of particle tops in the 3δ zone upstream of a row's face, if the
// zone holds at least this many particles per period (robust to single saltating particles).
constexpr int kRunupMinPerPeriod = 10;
constexpr double kRunupPercentile = 0.99;
}  // namespace

std::string parameter_key(const Case& c, const Fidelity& f) {
    // measured_error is documentation: updating it must not make results stale.
    json::Value fj = f.to_json();
    fj.object_mut().erase("measured_error");
    return "case=" + c.name + " probes=" + std::to_string(kProbeVersion) +
           " fidelity=" + json::dump(fj, -1);
}

Fidelity fidelity_for(const RunOptions& opt) {
    Fidelity f = load_fidelity(opt.fidelity);
    if (opt.dt > 0) f.dt_override = opt.dt;
    if (opt.max_time > 0) f.max_time = opt.max_time;
    f.early_stop = opt.early_stop;
    if (opt.young > 0) f.young_override = opt.young;
    f.force_dt = opt.force_dt;
    if (opt.periods > 0) {
        if (opt.periods > 3) throw UserError("--periods must be 1, 2 or 3");
        f.periods = opt.periods;
    }
    if (opt.skin > 0) f.skin_override = opt.skin;
    if (opt.sample_interval > 0) f.sample_interval = opt.sample_interval;
    if (opt.young_floor > 0) f.young_floor = opt.young_floor;
    if (opt.seed > 0) f.seed = opt.seed;
    return f;
}

std::string result_path(const std::string& out_dir, const std::string& case_name) {
    return (std::filesystem::path(out_dir) / (case_name + ".h5")).string();
}

std::string git_revision() {
    const std::string cmd = "git -C \"" + std::string(BB_SOURCE_DIR) +
                            "\" describe --always --dirty --abbrev=12 2>/dev/null";
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return "unknown";
    char buf[128] = {0};
    std::string out;
    if (fgets(buf, sizeof buf, p)) out = buf;
    pclose(p);
    while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
    return out.empty() ? "unknown" : out;
}

RunLock::RunLock(const std::string& result) {
    std::filesystem::create_directories(std::filesystem::path(result).parent_path());
    const std::string path = result + ".lock";
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT, 0644);
    if (fd_ < 0) throw UserError("cannot create the lock file " + path);
    if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
        ::close(fd_);
        fd_ = -1;
        throw UserError("another run is writing " + result + " (lock " + path +
                        " is held): wait for it or stop it");
    }
}

RunLock::~RunLock() {
    if (fd_ >= 0) ::close(fd_);
}

bool RunLock::held_elsewhere(const std::string& result) {
    const std::string path = result + ".lock";
    const int fd = ::open(path.c_str(), O_RDONLY);
    if (fd < 0) return false;
    const bool busy = flock(fd, LOCK_EX | LOCK_NB) != 0;
    ::close(fd);
    return busy;
}

namespace {
// Reorders `v` (a scratch buffer).
double percentile(std::vector<double>& v, double q) {
    if (v.empty()) return kNaN;
    const size_t k = static_cast<size_t>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
    return v[k];
}

std::string fmt_time(double s) {
    char b[32];
    if (s < 120)
        std::snprintf(b, sizeof b, "%.0f s", s);
    else if (s < 7200)
        std::snprintf(b, sizeof b, "%.1f min", s / 60);
    else
        std::snprintf(b, sizeof b, "%.1f h", s / 3600);
    return b;
}
}  // namespace

std::string run_case(const Case& c, const RunOptions& opt, RunRecord* record_out) {
    const Fidelity f = fidelity_for(opt);
    check_run(c, f, opt);  // validate.hpp: at least one step, dt against T_R, ... (issue 15)
    // One run per results file at a time: a second sweep or trade study on the same folder is
    // refused instead of racing on the file (the lock goes with the process, however it ends).
    const RunLock lock(result_path(opt.out_dir, c.name));
    const auto wall0 = std::chrono::steady_clock::now();
    Packing pk = settled_packing(c, f, opt.cache_dir, opt.threads, opt.verbose);
    // Preparing a packing is paid once per size distribution and fidelity (it is cached): the
    // run's own cost is wall_time - packing_time.
    const double packing_time =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

    // --- Scene: side walls and gate gone, y periodic, gravity turned to θ, outlet at the end.
    int mp, mf, mb;
    engine::MaterialTable mt = table1_materials(f.young_factor(), f.young_floor, mp, mf, mb);
    engine::SimulationConfig cfg;
    cfg.dt = f.time_step();
    const double th = c.slope_deg * M_PI / 180;
    const double g = 9.81;
    cfg.gravity = {g * std::sin(th), 0, -g * std::cos(th)};
    cfg.skin = f.run_skin_diameters() * c.min_diameter();
    const double W = f.width();
    cfg.periodic_y = true;
    cfg.y_lo = -0.5 * W;
    cfg.y_hi = 0.5 * W;
    cfg.outlet = true;
    cfg.outlet_x = flume::kEndX;
    // Energy ledger only where a metric needs it: the energy figures (2, 3) use monodisperse runs.
    cfg.ledger = c.family == "mono";
    cfg.datum = {flume::kEndX, 0, 0};
    cfg.threads = opt.threads;
    cfg.force_dt = f.force_dt;
    // The engine's watchdogs at their default limits (overlap 0.3 R, energy growth 10 % of E_0,
    // non-finite state) stop the run naming the case; the energy is checked as often as sampled.
    // Nothing is written then: the results file is written only at the end.
    cfg.label = c.name;
    cfg.energy_check_interval = f.sample_interval;
    engine::Simulation sim(mt, cfg);
    sim.add_box({-0.05, -1, -0.05}, {flume::kEndX, 1, 0}, mf, "flume");  // base, ends at the outlet
    sim.add_plane({0, 0, 0}, {1, 0, 0}, mf, "flume");                    // back wall
    std::vector<int> row_walls[3];
    if (c.baffles()) {
        for (int row = 1; row <= 2; ++row) {
            const double x0 = row == 1 ? flume::kR1X : flume::kR2X;
            for (double yc : baffle_centres(row, f.periods))
                row_walls[row].push_back(sim.add_box(
                    {x0, yc - 0.5 * flume::kBaffleSize, 0},
                    {x0 + flume::kBaffleSize, yc + 0.5 * flume::kBaffleSize, flume::kBaffleHeight},
                    mb, "baffle"));
        }
    }
    for (size_t i = 0; i < pk.pos.size(); ++i)
        sim.add_particle(pk.pos[i], pk.radius[i], mp, pk.species[i]);
    const double dt_tr = sim.dt_over_rayleigh();
    const double width_scale = flume::kPaperWidth / W;
    const double e0 = sim.potential_energy() + sim.kinetic_energy();

    // --- Probes.
    const double delta = c.mean_diameter();  // δ: mass-weighted mean diameter for mixtures
    const double m1_lo = flume::kR1X - 4 * delta, m1_hi = flume::kR1X;
    const double slit_lo = flume::kR1X + flume::kBaffleSize, slit_hi = slit_lo + 4 * delta;
    const int m1_min = kM1MinPerPeriod * f.periods;
    RunRecord rec;
    auto& S = rec.series;
    const long long every = std::max(1LL, std::llround(f.sample_interval / cfg.dt));
    const double vstat2 = flume::kStaticSpeed * flume::kStaticSpeed;
    double ek_max = 0;
    double max_closure = 0;
    // Scratch buffers reused by every sample (no allocation per sample once grown).
    std::vector<std::pair<double, size_t>> front;
    std::vector<double> tops;
    auto sample = [&]() {
        const auto& P = sim.particles();
        const size_t n = P.size();
        S["t"].push_back(sim.time());
        S["n_particles"].push_back(static_cast<double>(n));
        // M1
        double cnt = 0, sz = 0, su = 0, sm = 0, mom_in = 0, en_in = 0, mom_out = 0, en_out = 0;
        double mass_domain = 0;
        front.clear();
        for (size_t i = 0; i < n; ++i) {
            const Vec3& x = P.pos[i];
            const Vec3& v = P.vel[i];
            const double m = P.mass[i];
            if (x.x < flume::kEndX) {
                mass_domain += m;
                front.emplace_back(x.x, i);
            }
            const double ke = 0.5 * m * dot(v, v);
            if (x.x >= m1_lo && x.x < m1_hi) {
                cnt += 1;
                sz += x.z;
                su += v.x;
                sm += m;
                mom_in += m * v.x * std::fabs(v.x);
                en_in += ke * v.x;
            }
            if (x.x >= slit_lo && x.x < slit_hi) {
                mom_out += m * v.x * std::fabs(v.x);
                en_out += ke * v.x;
            }
        }
        const bool ok = cnt >= m1_min;
        const double hf = ok ? 2 * sz / cnt : kNaN;
        S["m1/n_particles"].push_back(cnt);
        S["m1/mass"].push_back(sm * width_scale);
        S["m1/h_f"].push_back(hf);
        S["m1/u_f"].push_back(ok ? su / cnt : kNaN);
        S["m1/phi_f"].push_back(ok ? sm / (flume::kDensity * hf * W * (m1_hi - m1_lo)) : kNaN);
        // Fluxes per unit width through the M1 slab and the slab just past R1's slits:
        // momentum Σ m u|u| / Δl, kinetic energy Σ (½ m |v|²) u / Δl.
        S["flux/momentum_in"].push_back(mom_in / (m1_hi - m1_lo) / W);
        S["flux/energy_in"].push_back(en_in / (m1_hi - m1_lo) / W);
        S["flux/momentum_out"].push_back(mom_out / (slit_hi - slit_lo) / W);
        S["flux/energy_out"].push_back(en_out / (slit_hi - slit_lo) / W);
        // Flow front: the front-most 5 % of the mass on the flume; its depth as h_f's definition.
        std::sort(front.begin(), front.end(), [](auto& a, auto& b) { return a.first > b.first; });
        double acc = 0, fz = 0, fn = 0;
        for (const auto& [xx, i] : front) {
            if (acc >= 0.05 * mass_domain) break;
            acc += P.mass[i];
            fz += P.pos[i].z;
            fn += 1;
        }
        S["m1/x_front"].push_back(front.empty() ? kNaN : front.front().first);
        S["m1/h_front"].push_back(fn > 0 ? 2 * fz / fn : kNaN);
        // Row forces (x component: normal to the baffle faces), split static/dynamic and by
        // species.
        if (c.baffles()) {
            for (int row = 1; row <= 2; ++row) {
                double total = 0, stat = 0, dyn = 0;
                std::vector<double> by_species(c.mix.size(), 0.0);
                for (int w : row_walls[row]) total += sim.wall_load(w).force.x;
                sim.for_each_wall_contact([&](size_t i, int w, const Vec3& f) {
                    if (std::find(row_walls[row].begin(), row_walls[row].end(), w) ==
                        row_walls[row].end())
                        return;
                    (dot(P.vel[i], P.vel[i]) < vstat2 ? stat : dyn) += f.x;
                    by_species[static_cast<size_t>(P.species[i])] += f.x;
                });
                const std::string R = "force/R" + std::to_string(row);
                S[R + "_total"].push_back(total * width_scale);
                S[R + "_static"].push_back(stat * width_scale);
                S[R + "_dynamic"].push_back(dyn * width_scale);
                if (c.family == "bi")
                    for (size_t k = 0; k < c.mix.size(); ++k) {
                        char nm[32];
                        std::snprintf(nm, sizeof nm, "_d%.0f", c.mix[k].diameter * 1e3);
                        S[R + nm].push_back(by_species[k] * width_scale);
                    }
                // Run-up at the row.
                const double face = row == 1 ? flume::kR1X : flume::kR2X;
                tops.clear();
                for (size_t i = 0; i < n; ++i)
                    if (P.pos[i].x >= face - 3 * delta && P.pos[i].x < face)
                        tops.push_back(P.pos[i].z + P.radius[i]);
                const bool pile = static_cast<int>(tops.size()) >= kRunupMinPerPeriod * f.periods;
                S["runup/R" + std::to_string(row)].push_back(
                    pile ? percentile(tops, kRunupPercentile) : 0.0);
            }
        }
        // Energy ledger (Fig. 2, 3).
        if (cfg.ledger) {
            const auto& L = sim.ledger();
            double pp = L.dissipated(0), pf = 0, pb = 0;
            for (size_t k = 1; k < L.class_names.size(); ++k)
                (L.class_names[k] == "baffle" ? pb : pf) += L.dissipated(k);
            const double ek = sim.kinetic_energy(), ep = sim.potential_energy();
            S["energy/E_k"].push_back(ek);
            S["energy/E_p"].push_back(ep);
            S["energy/E_d_pp"].push_back(pp);
            S["energy/E_d_pf"].push_back(pf);
            S["energy/E_d_pb"].push_back(pb);
            S["energy/E_r"].push_back(L.removed());
            S["energy/E_s"].push_back(L.elastic);
            const double closure = std::fabs(e0 - (ep + ek + pp + pf + pb + L.removed())) / e0;
            max_closure = std::max(max_closure, closure);
            ek_max = std::max(ek_max, ek);
        } else {
            ek_max = std::max(ek_max, sim.kinetic_energy());
        }
    };

    if (opt.verbose)
        std::printf("%s: %zu spheres, fidelity %s (%s), dt %.3g s, dt/T_R %.3f, width %.1f m\n",
                    c.name.c_str(), pk.pos.size(), f.name.c_str(), profile_measurement(f).c_str(),
                    cfg.dt, dt_tr, W);
    std::fflush(stdout);  // a log being followed (tail -f, a sweep's job log) shows the start now
    const bool tty = isatty(fileno(stdout));
    auto last_print = std::chrono::steady_clock::now();
    sample();
    const long long snap_every =
        opt.snapshot_interval > 0 ? std::max(1LL, std::llround(opt.snapshot_interval / cfg.dt)) : 0;
    auto snapshot = [&]() {
        const auto& P = sim.particles();
        std::vector<double> v;
        v.reserve(7 * P.size());
        for (size_t i = 0; i < P.size(); ++i) {
            const Vec3 x = sim.wrapped(P.pos[i]);
            v.insert(v.end(), {x.x, x.y, x.z, P.vel[i].x, P.vel[i].y, P.vel[i].z, P.radius[i]});
        }
        rec.snapshot_t.push_back(sim.time());
        rec.snapshots.push_back(std::move(v));
    };
    if (snap_every) snapshot();
    long long steps_done = 0;
    std::string end_reason = "max_time reached";
    while (sim.time() < f.max_time - 0.5 * cfg.dt) {
        sim.step(every);
        steps_done += every;
        sample();
        if (snap_every && steps_done % snap_every < every) snapshot();
        const size_t n = sim.particles().size();
        if (n == 0) {
            end_reason = "domain empty";
            break;
        }
        // Stated end criterion: after 0.5 s, kinetic energy below 0.2 % of E_0 and below 1 % of
        // its own peak: the flow has stopped or left and the peaks have passed.
        const double ek = sim.kinetic_energy();
        if (f.early_stop && sim.time() > 0.5 && ek < 0.002 * e0 && ek < 0.01 * ek_max) {
            end_reason = "kinetic energy decayed (E_k < 0.2 % E_0 and < 1 % of its peak)";
            break;
        }
        const auto now = std::chrono::steady_clock::now();
        if (opt.verbose &&
            std::chrono::duration<double>(now - last_print).count() > (tty ? 0.5 : 10)) {
            last_print = now;
            const double wall = std::chrono::duration<double>(now - wall0).count() - packing_time;
            const double rate = sim.stats().particle_steps / std::max(wall, 1e-9);
            const double frac = sim.time() / f.max_time;
            const double eta = wall * (1 - frac) / std::max(frac, 1e-9);
            std::printf("%s  t = %.3f s  particles %zu  %.2e particle-steps/s  ETA <= %s%s",
                        tty ? "\r" : "", sim.time(), n, rate, fmt_time(eta).c_str(),
                        tty ? "   " : "\n");
            std::fflush(stdout);
        }
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    if (opt.verbose)
        std::printf("%s%s: %s at t = %.3f s after %s\n", tty ? "\n" : "", c.name.c_str(),
                    end_reason.c_str(), sim.time(), fmt_time(wall).c_str());

    rec.attrs_num["E_0"] = e0;
    rec.attrs_num["dt"] = cfg.dt;
    rec.attrs_num["dt_over_rayleigh"] = dt_tr;
    rec.attrs_num["young_modulus"] = 50e9 * f.young_factor();
    rec.attrs_num["periodic_width"] = W;
    rec.attrs_num["width_scale"] = width_scale;
    rec.attrs_num["sample_interval"] = cfg.dt * static_cast<double>(every);
    rec.attrs_num["simulated_time"] = sim.time();
    rec.attrs_num["wall_time"] = wall;
    rec.attrs_num["packing_time"] = packing_time;
    rec.attrs_num["particle_steps"] = sim.stats().particle_steps;
    rec.attrs_num["particle_steps_per_s"] =
        sim.stats().particle_steps / std::max(wall - packing_time, 1e-9);
    rec.attrs_num["max_overlap_ratio"] = sim.stats().max_overlap_ratio;
    // Where the run's time went (the skin trades neighbour rebuilds against pairs per step).
    rec.attrs_num["neighbour_rebuilds"] = static_cast<double>(sim.stats().rebuilds);
    rec.attrs_num["time_force"] = sim.stats().time_force;
    rec.attrs_num["time_neighbour"] = sim.stats().time_neighbor;
    rec.attrs_num["time_integrate"] = sim.stats().time_integrate;
    rec.attrs_num["energy_closure_error"] = cfg.ledger ? max_closure : kNaN;
    rec.attrs_num["threads"] = opt.threads;
    rec.attrs_num["particles_initial"] = static_cast<double>(pk.pos.size());
    rec.attrs_num["packing_height"] = pk.height;
    rec.attrs_num["m1_length"] = m1_hi - m1_lo;
    rec.attrs_str["end_reason"] = end_reason;
    summarise(c, f, rec);
    const std::string path = result_path(opt.out_dir, c.name);
    write_results(path, c, f, rec);
    if (record_out) *record_out = rec;
    return path;
}

}  // namespace bb::exp
