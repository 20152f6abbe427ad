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
#include "io/overlaps.hpp"
#include "plan.hpp"
#include "process.hpp"
#include "rest_census.hpp"

namespace bb::exp {

using engine::Vec3;

engine::MaterialTable table1_materials(double yf, double floor, int& particle, int& flume_m,
                                       int& barrier) {
    return table1_materials(yf, floor, particle, flume_m, barrier, true, true);
}

engine::MaterialTable table1_materials(double yf, double floor, int& particle, int& flume_m,
                                       int& barrier, bool rolling, bool sphere_friction) {
    auto E = [&](double e) { return yf < 1 ? std::max(e * yf, floor) : e * yf; };
    engine::MaterialTable mt;
    using namespace paper;
    particle = mt.add({"particle", kParticleDensity, E(kParticleYoung), kParticlePoisson});
    flume_m = mt.add({"flume", kFlumeDensity, E(kFlumeYoung), kWallPoisson});
    barrier = mt.add({"barrier", kBarrierDensity, E(kBarrierYoung), kWallPoisson});
    // Table 1: e_c = 0.5 for every pair (the paper gives one value); μ_s 0.7 and μ_r 0.06
    // between particles; flume/barrier friction 0.364 and rolling friction 0.01.
    const double mu_pp = sphere_friction ? kParticleFriction : 0.0;
    const double mr_pp = rolling && sphere_friction ? kParticleRolling : 0.0;
    const double mr_w = rolling ? kWallRolling : 0.0;
    mt.set_pair(particle, particle, {kRestitution, mu_pp, mr_pp});
    mt.set_pair(particle, flume_m, {kRestitution, kWallFriction, mr_w});
    mt.set_pair(particle, barrier, {kRestitution, kWallFriction, mr_w});
    return mt;
}

std::vector<double> baffle_centres(int row, int periods, bool aligned) {
    std::vector<double> y;
    const double w = flume::kPeriod * periods;
    const double first = -0.5 * w + 0.025 + (row == 2 && !aligned ? 0.5 * flume::kPeriod : 0.0);
    for (int k = 0; k < periods; ++k) y.push_back(first + k * flume::kPeriod);
    return y;
}

namespace {
// Bump when the preparation procedure changes: old cache files then no longer match.
constexpr int kPrepVersion = 3;

Packing make_packing(const CasePlan& plan, int threads, bool verbose, RestCensus* census) {
    const Case& c = plan.c;
    const Fidelity& f = plan.f;
    const int mf = plan.packing.flume, mp = plan.packing.particle;
    engine::SimulationConfig cfg;
    cfg.dt = f.nominal_time_step();
    cfg.gravity = {0, 0, -paper::kGravity};
    cfg.skin = f.skin_diameters * c.min_diameter();
    cfg.threads = threads;
    cfg.force_dt = f.force_dt;
    cfg.label = c.name + " (packing)";
    engine::Simulation sim(plan.packing.table, cfg);
    const double W = plan.width;
    sim.add_plane({0, 0, 0}, {0, 0, 1}, mf, "flume");
    sim.add_plane({0, 0, 0}, {1, 0, 0}, mf, "flume");              // back wall
    sim.add_plane({flume::kGateX, 0, 0}, {-1, 0, 0}, mf, "gate");  // trigger gate
    sim.add_plane({0, -0.5 * W, 0}, {0, 1, 0}, mf, "side");
    sim.add_plane({0, 0.5 * W, 0}, {0, -1, 0}, mf, "side");

    const double mass = plan.mass;
    std::vector<int> species;
    const std::vector<long>& counts = plan.counts;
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
        if (census) census->observe(sim, "packing: settling", chunk);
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

std::string packing_key(const CasePlan& plan) {
    const Case& c = plan.c;
    const Fidelity& f = plan.f;
    char buf[512];
    std::string mix;
    for (const auto& s : c.mix) {
        std::snprintf(buf, sizeof buf, "%.6g:%.6g;", s.diameter, s.mass_fraction);
        mix += buf;
    }
    std::snprintf(buf, sizeof buf,
                  "prep=%d mix=%s periods=%d mass_scale=%.6g young=%.6g dt=%.6g skin=%.6g "
                  "settle_max=%.6g seed=%d",
                  kPrepVersion, mix.c_str(), plan.periods, f.mass_scale, f.young_factor(),
                  f.nominal_time_step(), f.skin_diameters, f.settle_max_time, f.seed);
    std::string key = buf;
    if (f.choices.packing != "table1") key += " packing=" + f.choices.packing;
    // The packing touches particles and the flume's walls: the floor matters only where it lifts
    // one of their moduli.
    const engine::MaterialTable& mt = plan.packing.table;
    int bp, bf, bb;
    const engine::MaterialTable bare = table1_materials(f.young_factor(), 0, bp, bf, bb);
    for (int m : {plan.packing.particle, plan.packing.flume})
        if (mt.material(m).young != bare.material(m).young) {
            std::snprintf(buf, sizeof buf, " %s_young=%.6g", mt.material(m).name.c_str(),
                          mt.material(m).young);
            key += buf;
        }
    return key;
}

std::string packing_key(const Case& c, const Fidelity& f) { return plan_case(c, f).packing_key; }

long particle_count(const Case& c, const Fidelity& f) { return plan_case(c, f).particles; }

std::string packing_path(const CasePlan& plan, const std::string& cache_dir) {
    return (std::filesystem::path(cache_dir) /
            ("packing-" + plan.c.size_key() + "-" + hash_hex(plan.packing_key) + ".h5"))
        .string();
}

std::string packing_path(const Case& c, const Fidelity& f, const std::string& cache_dir) {
    return packing_path(plan_case(c, f), cache_dir);
}

namespace {
// The hash of the three arrays' bytes and the key (a few MB at most for the paper's 84,000
// spheres, hashed once per load).
std::string packing_checksum(const std::vector<double>& x, const std::vector<double>& radius,
                             const std::vector<long long>& species, const std::string& key) {
    auto bytes = [](const auto& v) {
        return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(v[0]));
    };
    return hash_hex(bytes(x) + bytes(radius) + bytes(species) + key);
}

// The block's height and settling time, which the checksum above does not cover (they were added
// later), hashed with it: an edited height moved the release and went unnoticed.
std::string meta_checksum(double height, double settle_time, const std::string& checksum) {
    const auto bytes = [](double v) { return std::string(reinterpret_cast<const char*>(&v), 8); };
    return hash_hex(bytes(height) + bytes(settle_time) + checksum);
}

std::string pct(double ratio) { return std::to_string(std::lround(100 * ratio)) + " %"; }

// The deepest reach of a sphere into the block's walls, as a share of its radius, or "".
std::string wall_problem(const Packing& p, double W, double limit) {
    for (size_t i = 0; i < p.pos.size(); ++i) {
        const Vec3& x = p.pos[i];
        const double r = p.radius[i];
        const std::pair<const char*, double> gaps[] = {{"the base", x.z},
                                                       {"the back wall", x.x},
                                                       {"the gate", flume::kGateX - x.x},
                                                       {"a side wall", x.y + 0.5 * W},
                                                       {"a side wall", 0.5 * W - x.y}};
        for (const auto& [wall, gap] : gaps)
            if ((r - gap) / r > limit)
                return "sphere " + std::to_string(i) + " reaches " + pct((r - gap) / r) +
                       " of its radius into " + wall + " (limit " + pct(limit) + ")";
    }
    return "";
}
}  // namespace

std::string packing_problem(const Packing& p, const CasePlan& plan) {
    const Case& c = plan.c;
    const size_t n = p.pos.size();
    if (p.radius.size() != n || p.species.size() != n) return "its arrays differ in length";
    const std::vector<long>& want = plan.counts;
    std::vector<long> have(want.size(), 0);
    for (size_t i = 0; i < n; ++i) {
        const int k = p.species[i];
        if (k < 0 || static_cast<size_t>(k) >= want.size())
            return "sphere " + std::to_string(i) + " has species " + std::to_string(k) +
                   ", the case has " + std::to_string(want.size());
        ++have[static_cast<size_t>(k)];
        const double r = 0.5 * c.mix[static_cast<size_t>(k)].diameter;
        if (!(std::fabs(p.radius[i] - r) <= 1e-9 * r))
            return "sphere " + std::to_string(i) + " has radius " + std::to_string(p.radius[i]) +
                   " m, its species " + std::to_string(r) + " m";
        if (!std::isfinite(p.pos[i].x) || !std::isfinite(p.pos[i].y) || !std::isfinite(p.pos[i].z))
            return "sphere " + std::to_string(i) + " has a non-finite position";
    }
    for (size_t k = 0; k < want.size(); ++k)
        if (have[k] != want[k])
            return "it holds " + std::to_string(have[k]) + " spheres of species " +
                   std::to_string(k) + ", the case " + std::to_string(want[k]);
    const double limit = engine::SimulationConfig{}.max_overlap_ratio;
    if (std::string w = wall_problem(p, plan.width, limit); !w.empty()) return w;
    std::vector<double> xyz;
    xyz.reserve(3 * n);
    for (const Vec3& x : p.pos) xyz.insert(xyz.end(), {x.x, x.y, x.z});
    const auto o = io::find_overlaps({&xyz, &p.radius}, limit, 1);
    if (!o.empty())
        return "spheres " + std::to_string(o[0].i) + " and " + std::to_string(o[0].j) +
               " overlap by " + pct(o[0].ratio) + " of the smaller radius (limit " + pct(limit) +
               ")";
    return "";
}

std::string packing_problem(const Packing& p, const Case& c, const Fidelity& f) {
    return packing_problem(p, plan_case(c, f));
}

void write_packing_cache(const std::string& path, const Packing& p) {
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
    file.attr("key", p.key);
    file.attr("height", p.height);
    file.attr("settle_time", p.settle_time);
    const std::string sum = packing_checksum(x, p.radius, sp, p.key);
    file.attr("checksum", sum);
    file.attr("checksum_meta", meta_checksum(p.height, p.settle_time, sum));
    file.attr("complete", 1.0);
    out.commit();
}

bool read_packing_cache(const std::string& path, const CasePlan& plan, Packing& out,
                        std::string& why, bool& no_checksum) {
    no_checksum = false;
    if (!std::filesystem::exists(path)) {
        why = "does not exist";
        return false;
    }
    Packing p;
    p.key = plan.packing_key;
    try {
        h5::File file = h5::File::open(path);
        if (!file.has_attr("complete") || file.attr_double("complete") != 1) {
            why = "is partial";
            return false;
        }
        if (file.attr_string("key") != p.key) {
            why = "is stale (prepared for other settings)";
            return false;
        }
        size_t rows = 0, cols = 0;
        const auto x = file.read2d("position", rows, cols);
        p.radius = file.read("radius");
        const auto sp = file.read_int("species");
        if (cols != 3 || rows != p.radius.size() || rows != sp.size()) {
            why = "is malformed (its arrays differ in shape)";
            return false;
        }
        no_checksum = !file.has_attr("checksum");
        if (!no_checksum &&
            file.attr_string("checksum") != packing_checksum(x, p.radius, sp, p.key)) {
            why = "is corrupt: its data changed after it was written (checksum mismatch)";
            return false;
        }
        for (size_t i = 0; i < rows; ++i) {
            p.pos.push_back({x[3 * i], x[3 * i + 1], x[3 * i + 2]});
            p.species.push_back(static_cast<int>(sp[i]));
        }
        p.height = file.attr_double("height");
        p.settle_time = file.attr_double("settle_time");
        // A file of before the height's checksum is checked and given one, as one without any.
        if (!no_checksum && !file.has_attr("checksum_meta")) no_checksum = true;
        if (!no_checksum &&
            file.attr_string("checksum_meta") !=
                meta_checksum(p.height, p.settle_time, file.attr_string("checksum"))) {
            why =
                "is corrupt: its height or settling time changed after it was written (checksum "
                "mismatch)";
            return false;
        }
    } catch (const UserError& e) {
        why = std::string("cannot be read (") + e.what() + ")";
        return false;
    }
    if (const std::string bad = packing_problem(p, plan); !bad.empty()) {
        why = "is not a valid start: " + bad;
        return false;
    }
    out = std::move(p);
    return true;
}

bool read_packing_cache(const std::string& path, const Case& c, const Fidelity& f, Packing& out,
                        std::string& why, bool& no_checksum) {
    return read_packing_cache(path, plan_case(c, f), out, why, no_checksum);
}

Packing settled_packing(const CasePlan& plan, const std::string& cache_dir, int threads,
                        bool verbose, RestCensus* census) {
    const Case& c = plan.c;
    const std::string path = packing_path(plan, cache_dir);
    auto loaded = [&](const Packing& p) {
        if (verbose)
            std::printf("packing %s: from cache %s (%zu spheres)\n", c.size_key().c_str(),
                        path.c_str(), p.pos.size());
        return p;
    };
    std::string why;
    bool no_checksum = false;
    Packing p;
    if (read_packing_cache(path, plan, p, why, no_checksum) && !no_checksum) return loaded(p);
    // Preparing (or upgrading) a cache file: one process at a time; whoever waited finds the
    // file the other one wrote.
    const FileLock lock(path + ".lock", verbose ? "packing " + c.size_key() +
                                                      ": another process is preparing " + path +
                                                      "; waiting for it"
                                                : "");
    if (read_packing_cache(path, plan, p, why, no_checksum)) {
        if (no_checksum) {
            write_packing_cache(path, p);
            if (verbose)
                std::printf("packing cache %s: checked and given a checksum\n", path.c_str());
        }
        return loaded(p);
    }
    if (verbose && why != "does not exist")
        std::printf("packing cache %s %s: rebuilding it\n", path.c_str(), why.c_str());
    p = make_packing(plan, threads, verbose, census);
    p.key = plan.packing_key;
    if (const std::string bad = packing_problem(p, plan); !bad.empty())
        throw UserError(c.name + ": the packing just prepared is not a valid start (" + bad +
                        "); nothing was cached");
    write_packing_cache(path, p);
    return p;
}

Packing settled_packing(const Case& c, const Fidelity& f, const std::string& cache_dir, int threads,
                        bool verbose, RestCensus* census) {
    return settled_packing(plan_case(c, f), cache_dir, threads, verbose, census);
}

}  // namespace bb::exp
