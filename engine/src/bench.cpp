#include "bb/engine/bench.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>

#include "io/csv.hpp"
#include "io/error.hpp"

namespace bb::engine {

Simulation make_bench_scene(const BenchOptions& opt) {
    if (!opt.state_file.empty()) {
        if (!opt.from_csv.empty() || opt.particles > 0)
            throw UserError(
                "bench: --state takes the scene from the state; not with --from or "
                "--particles");
        SimulationConfig cfg;
        cfg.threads = opt.threads;
        cfg.adaptive_threads = opt.adaptive_threads;
        cfg.label = "bench";
        Simulation sim(MaterialTable{}, cfg);
        sim.restore_state_file(opt.state_file);  // keeps threads, thread guard and label
        return sim;
    }
    if (!(opt.young > 0) || !(opt.dt >= 0) || !(opt.skin_diameters > 0) || !(opt.speed >= 0))
        throw UserError("bench: young and skin must be > 0, dt and speed >= 0");
    MaterialTable mt;
    // Table 1 of the paper, every modulus scaled by young / 50 GPa.
    const double stiff = opt.young / 50e9;
    const int grain = mt.add({"particle", 2650, opt.young, 0.12});
    const int flume = mt.add({"flume", 2800, 71e9 * stiff, 0.2});
    mt.set_pair(grain, grain, {0.5, 0.7, 0.06});
    mt.set_pair(grain, flume, {0.5, 0.364, 0.01});
    SimulationConfig cfg;
    cfg.dt = opt.dt > 0 ? opt.dt : 1e-6 / std::sqrt(stiff);
    const double th = opt.slope_deg * M_PI / 180;
    cfg.gravity = {9.81 * std::sin(th), 0, -9.81 * std::cos(th)};
    cfg.skin = opt.skin_diameters * opt.diameter;
    cfg.ledger = opt.ledger;
    cfg.adaptive_threads = opt.adaptive_threads;
    cfg.periodic_y = true;
    cfg.y_lo = -0.15;
    cfg.y_hi = 0.15;
    cfg.threads = opt.threads;
    cfg.label = "bench";  // watchdog messages start "bench: "; the limits keep their defaults
    Simulation sim(mt, cfg);
    sim.add_plane({0, 0, 0}, {0, 0, 1}, flume, "flume");

    const Vec3 v0{opt.speed, 0, 0};
    if (!opt.from_csv.empty()) {
        csv::Table t = csv::read_file(opt.from_csv);
        for (size_t i = 0; i < t.size(); ++i)
            sim.add_particle({t.number(i, "x"), t.number(i, "y"), t.number(i, "z")},
                             t.number(i, "radius"), grain, 0, v0);
        if (opt.particles > 0 && static_cast<long long>(t.size()) != opt.particles)
            throw UserError("--particles and --from disagree: the file has " +
                            std::to_string(t.size()) + " particles");
        return sim;
    }
    // The spheres are added one by one: an absurd count (1e20) ran until bad_alloc.
    constexpr long long kMaxParticles = 10'000'000;
    if (opt.particles > kMaxParticles)
        throw UserError("bench: --particles " + std::to_string(opt.particles) +
                        " is more than this benchmark builds (at most " +
                        std::to_string(kMaxParticles) +
                        " spheres; the paper's largest case has about 84,000)");
    const double r = 0.5 * opt.diameter;
    const long long n = opt.particles > 0
                            ? opt.particles
                            : static_cast<long long>(40.0 / (2650 * 4.0 / 3.0 * M_PI * r * r * r));
    // A simple cubic lattice of touching spheres (spacing d): 6 contacts per sphere and a solid
    // fraction of 0.52, close to the paper's settled block (40 kg in 0.4 x 0.3 x 0.23 m: 0.55).
    // The block is 0.3 m wide (periodic) and 0.4 m long for 40 kg; other counts scale the length.
    // For a true settled packing use --from.
    const double s = opt.diameter;
    const long ny = std::max(1L, std::lround(0.3 / s));
    const double sy = 0.3 / static_cast<double>(ny);
    const double scale = static_cast<double>(n) / 28829.0;
    const long nx = std::max(1L, std::lround(0.4 / s * scale));
    long long made = 0;
    for (long iz = 0; made < n; ++iz)
        for (long ix = 0; ix < nx && made < n; ++ix)
            for (long iy = 0; iy < ny && made < n; ++iy, ++made)
                sim.add_particle(
                    {(static_cast<double>(ix) + 0.5) * s,
                     -0.15 + (static_cast<double>(iy) + 0.5) * sy, r + static_cast<double>(iz) * s},
                    r, grain, 0, v0);
    return sim;
}

BenchResult run_bench(const BenchOptions& opt) {
    Simulation sim = make_bench_scene(opt);
    // Settle the start-up transient (first list build, first contacts) outside the timing.
    sim.step(50);
    RunStats before = sim.stats();
    auto cpu_now = []() {
        timespec ts{};
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
        return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
    };
    const double t_start = sim.time();
    const double c0 = cpu_now();
    const auto t0 = std::chrono::steady_clock::now();
    sim.step(opt.steps);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = cpu_now() - c0;
    const RunStats& st = sim.stats();
    BenchResult r;
    r.particles = static_cast<long long>(sim.particles().size());
    r.steps = opt.steps;
    r.threads = opt.threads;
    r.wall_time = wall;
    r.particle_steps_per_s = (st.particle_steps - before.particle_steps) / wall;
    r.cpu_time = cpu;
    r.particle_steps_per_cpu_s = (st.particle_steps - before.particle_steps) / cpu;
    const double tf = st.time_force - before.time_force;
    const double tn = st.time_neighbor - before.time_neighbor;
    const double ti = st.time_integrate - before.time_integrate;
    r.share_force = tf / wall;
    r.share_neighbor = tn / wall;
    r.share_integrate = ti / wall;
    r.rebuilds = st.rebuilds - before.rebuilds;
    r.contacts = st.contacts;
    r.pairs = st.pairs_in_list;
    r.halo_fraction = st.halo_fraction;
    r.start_time = t_start;
    r.dt = sim.dt();
    r.threads_used = st.threads_used;
    return r;
}

MachineLoad machine_load() {
    MachineLoad m;
    double l[1] = {0};
    if (getloadavg(l, 1) == 1) m.load1 = l[0];
    m.cores = std::max(1, static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN)));
    return m;
}

}  // namespace bb::engine
