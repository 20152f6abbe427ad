#include "flume.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include "hash.hpp"
#include "io/error.hpp"
#include "io/h5.hpp"

namespace bb::exp {

using engine::Vec3;

engine::MaterialTable table1_materials(double yf, double floor, int& particle, int& flume_m,
                                       int& barrier) {
    auto E = [&](double e) { return yf < 1 ? std::max(e * yf, floor) : e * yf; };
    engine::MaterialTable mt;
    using namespace paper;
    particle = mt.add({"particle", kParticleDensity, E(kParticleYoung), kParticlePoisson});
    flume_m = mt.add({"flume", kFlumeDensity, E(kFlumeYoung), kWallPoisson});
    barrier = mt.add({"barrier", kBarrierDensity, E(kBarrierYoung), kWallPoisson});
    // Table 1: e_c = 0.5 for every pair (the paper gives one value); μ_s 0.7 and μ_r 0.06
    // between particles; flume/barrier friction 0.364 and rolling friction 0.01.
    mt.set_pair(particle, particle, {kRestitution, kParticleFriction, kParticleRolling});
    mt.set_pair(particle, flume_m, {kRestitution, kWallFriction, kWallRolling});
    mt.set_pair(particle, barrier, {kRestitution, kWallFriction, kWallRolling});
    return mt;
}

std::vector<double> baffle_centres(int row, int periods) {
    std::vector<double> y;
    const double w = flume::kPeriod * periods;
    const double first = -0.5 * w + 0.025 + (row == 2 ? 0.5 * flume::kPeriod : 0.0);
    for (int k = 0; k < periods; ++k) y.push_back(first + k * flume::kPeriod);
    return y;
}

namespace {
// Bump when the preparation procedure changes: old cache files then no longer match.
constexpr int kPrepVersion = 3;

std::string packing_key(const Case& c, const Fidelity& f) {
    char buf[512];
    std::string mix;
    for (const auto& s : c.mix) {
        std::snprintf(buf, sizeof buf, "%.6g:%.6g;", s.diameter, s.mass_fraction);
        mix += buf;
    }
    std::snprintf(buf, sizeof buf,
                  "prep=%d mix=%s periods=%d mass_scale=%.6g young=%.6g dt=%.6g skin=%.6g "
                  "settle_max=%.6g seed=%d",
                  kPrepVersion, mix.c_str(), f.periods, f.mass_scale, f.young_factor(),
                  f.nominal_time_step(), f.skin_diameters, f.settle_max_time, f.seed);
    std::string key = buf;
    // The packing touches particles and the flume's walls: the floor matters only where it lifts
    // one of their moduli.
    int mp, mf, mb;
    const engine::MaterialTable mt = table1_materials(f.young_factor(), f.young_floor, mp, mf, mb);
    const engine::MaterialTable bare = table1_materials(f.young_factor(), 0, mp, mf, mb);
    for (int m : {mp, mf})
        if (mt.material(m).young != bare.material(m).young) {
            std::snprintf(buf, sizeof buf, " %s_young=%.6g", mt.material(m).name.c_str(),
                          mt.material(m).young);
            key += buf;
        }
    return key;
}

Packing make_packing(const Case& c, const Fidelity& f, int threads, bool verbose) {
    int mp, mf, mb;
    engine::MaterialTable mt = table1_materials(f.young_factor(), f.young_floor, mp, mf, mb);
    engine::SimulationConfig cfg;
    cfg.dt = f.nominal_time_step();
    cfg.gravity = {0, 0, -paper::kGravity};
    cfg.skin = f.skin_diameters * c.min_diameter();
    cfg.threads = threads;
    cfg.force_dt = f.force_dt;
    cfg.label = c.name + " (packing)";
    engine::Simulation sim(mt, cfg);
    const double W = f.width();
    sim.add_plane({0, 0, 0}, {0, 0, 1}, mf, "flume");
    sim.add_plane({0, 0, 0}, {1, 0, 0}, mf, "flume");              // back wall
    sim.add_plane({flume::kGateX, 0, 0}, {-1, 0, 0}, mf, "gate");  // trigger gate
    sim.add_plane({0, -0.5 * W, 0}, {0, 1, 0}, mf, "side");
    sim.add_plane({0, 0.5 * W, 0}, {0, -1, 0}, mf, "side");

    const double mass = flume::kPaperMass * W / flume::kPaperWidth * f.mass_scale;
    std::vector<int> species;
    const std::vector<long> counts = species_counts(c, f);
    for (size_t k = 0; k < counts.size(); ++k)
        species.insert(species.end(), static_cast<size_t>(counts[k]), static_cast<int>(k));
    std::mt19937_64 rng(static_cast<unsigned long>(f.seed));
    std::shuffle(species.begin(), species.end(), rng);
    // A loose, disordered start without overlap: lattice sites 1.2 × the largest diameter apart,
    // each sphere moved by up to ±0.08 site spacings in x, y and z (2 × 0.08 × 1.2 d < 0.2 d: no
    // two spheres touch). A tighter, barely jittered lattice stays locked as a lattice at the
    // paper's stiffness (block 0.26 m high instead of the paper's 0.23 m); this one falls and
    // settles into a random packing at every fidelity.
    const double s = 1.2 * c.max_diameter();
    const long nx = static_cast<long>(flume::kGateX / s);
    const long ny = static_cast<long>(W / s);
    std::uniform_real_distribution<double> jit(-0.08 * s, 0.08 * s);
    size_t k = 0;
    for (long iz = 0; k < species.size(); ++iz)
        for (long ix = 0; ix < nx && k < species.size(); ++ix)
            for (long iy = 0; iy < ny && k < species.size(); ++iy, ++k) {
                const double r = 0.5 * c.mix[static_cast<size_t>(species[k])].diameter;
                sim.add_particle({(ix + 0.5) * s + jit(rng), -0.5 * W + (iy + 0.5) * s + jit(rng),
                                  0.5 * s + iz * s + jit(rng)},
                                 r, mp, species[k]);
            }
    if (verbose)
        std::printf("preparing %s packing: %zu spheres (%.2f kg), dt %.3g s\n",
                    c.size_key().c_str(), species.size(), mass, cfg.dt);
    // Settle until the mean speed has stayed below 5 mm/s for 0.1 s (ten checks in a row: the
    // lattice collapses in waves, and one quiet instant between two waves is not rest), or until
    // settle_max_time.
    const long chunk = std::max(1L, std::lround(0.01 / cfg.dt));
    double t_settled = 0;
    int quiet = 0;
    const bool tty = isatty(fileno(stdout));
    while (sim.time() < f.settle_max_time) {
        sim.step(chunk);
        const double ek = sim.kinetic_energy();
        double m = 0;
        for (double mm : sim.particles().mass) m += mm;
        const double v = std::sqrt(2 * ek / m);
        if (verbose && (tty || static_cast<long>(std::lround(sim.time() / 0.01)) % 10 == 0)) {
            std::printf("  settling t = %.2f s, mean speed %.4f m/s%s", sim.time(), v,
                        tty ? "\r" : "\n");
            std::fflush(stdout);
        }
        quiet = v < 0.005 ? quiet + 1 : 0;
        if (quiet >= 10) {
            t_settled = sim.time();
            break;
        }
    }
    if (verbose && tty) std::printf("\n");
    if (t_settled == 0) t_settled = sim.time();
    Packing p;
    const auto& P = sim.particles();
    std::vector<double> tops;
    for (size_t i = 0; i < P.size(); ++i) {
        p.pos.push_back(P.pos[i]);
        p.radius.push_back(P.radius[i]);
        p.species.push_back(P.species[i]);
        tops.push_back(P.pos[i].z + P.radius[i]);
    }
    std::sort(tops.begin(), tops.end());
    p.height =
        tops.empty() ? 0 : tops[static_cast<size_t>(0.95 * static_cast<double>(tops.size() - 1))];
    p.settle_time = t_settled;
    return p;
}
}  // namespace

std::vector<long> species_counts(const Case& c, const Fidelity& f) {
    const double mass = flume::kPaperMass * f.width() / flume::kPaperWidth * f.mass_scale;
    std::vector<long> n;
    for (const auto& s : c.mix) {
        const double r = 0.5 * s.diameter;
        n.push_back(
            std::lround(mass * s.mass_fraction / (flume::kDensity * 4.0 / 3.0 * M_PI * r * r * r)));
    }
    return n;
}

long particle_count(const Case& c, const Fidelity& f) {
    long n = 0;
    for (long k : species_counts(c, f)) n += k;
    return n;
}

std::string packing_path(const Case& c, const Fidelity& f, const std::string& cache_dir) {
    return (std::filesystem::path(cache_dir) /
            ("packing-" + c.size_key() + "-" + hash_hex(packing_key(c, f)) + ".h5"))
        .string();
}

Packing settled_packing(const Case& c, const Fidelity& f, const std::string& cache_dir, int threads,
                        bool verbose) {
    const std::string key = packing_key(c, f);
    const std::string path = packing_path(c, f, cache_dir);
    if (std::filesystem::exists(path)) {
        try {
            h5::File file = h5::File::open(path);
            if (file.has_attr("complete") && file.attr_double("complete") == 1 &&
                file.attr_string("key") == key) {
                Packing p;
                p.key = key;
                size_t rows = 0, cols = 0;
                auto x = file.read2d("position", rows, cols);
                p.radius = file.read("radius");
                auto sp = file.read_int("species");
                if (cols != 3 || rows != p.radius.size() || rows != sp.size())
                    throw UserError("malformed packing cache");
                for (size_t i = 0; i < rows; ++i) {
                    p.pos.push_back({x[3 * i], x[3 * i + 1], x[3 * i + 2]});
                    p.species.push_back(static_cast<int>(sp[i]));
                }
                p.height = file.attr_double("height");
                p.settle_time = file.attr_double("settle_time");
                if (verbose)
                    std::printf("packing %s: from cache %s (%zu spheres)\n", c.size_key().c_str(),
                                path.c_str(), p.pos.size());
                return p;
            }
        } catch (const UserError&) {
            // fall through: rebuild a cache we cannot trust
        }
        if (verbose)
            std::printf("packing cache %s is stale or partial: rebuilding\n", path.c_str());
    }
    Packing p = make_packing(c, f, threads, verbose);
    p.key = key;
    h5::AtomicFile out(path);
    h5::File& file = out.file();
    std::vector<double> x;
    std::vector<long long> sp;
    for (size_t i = 0; i < p.pos.size(); ++i) {
        x.insert(x.end(), {p.pos[i].x, p.pos[i].y, p.pos[i].z});
        sp.push_back(p.species[i]);
    }
    file.write2d("position", x, p.pos.size(), 3);
    file.write("radius", p.radius);
    file.write_int("species", sp);
    file.attr("key", key);
    file.attr("height", p.height);
    file.attr("settle_time", p.settle_time);
    file.attr("complete", 1.0);
    out.commit();
    return p;
}

}  // namespace bb::exp
