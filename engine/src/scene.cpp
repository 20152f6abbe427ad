#include "bb/engine/scene.hpp"

#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <random>

#include "io/error.hpp"
#include "io/h5.hpp"
#include "io/overlaps.hpp"

namespace bb::engine {

namespace {
constexpr double kMaxCoordinate = 1e6;  // m

Vec3 vec(const json::Value& v, const std::string& what) {
    const auto& a = v.array(what);
    if (a.size() != 3) throw UserError(what + ": expected [x, y, z]");
    return {a[0].number(what), a[1].number(what), a[2].number(what)};
}
Vec3 vec_or(const json::Value& obj, const std::string& key, const Vec3& fallback) {
    return obj.has(key) ? vec(obj.at(key), key) : fallback;
}
int material_index(const MaterialTable& mt, const json::Value& obj, const std::string& what) {
    const std::string name = obj.at("material").string(what + ".material");
    const int m = mt.find(name);
    if (m < 0) throw UserError(what + ": unknown material '" + name + "'");
    return m;
}

// The keys each part of a scene file may have (engine/scenes/README.md); anything else is a
// misspelling and an error.
const std::vector<std::string> kSceneKeys = {"dt",
                                             "duration",
                                             "gravity",
                                             "skin",
                                             "periodic_y",
                                             "outlet_x",
                                             "datum",
                                             "materials",
                                             "pairs",
                                             "particles",
                                             "blocks",
                                             "walls",
                                             "record",
                                             "output",
                                             "label",
                                             "force_dt",
                                             "max_overlap_ratio",
                                             "max_energy_growth",
                                             "energy_check_interval"};

// "particles[3]" etc.: which entry of a list an error is about.
std::string entry(const char* list, size_t k) {
    return std::string(list) + "[" + std::to_string(k) + "]";
}

// Sphere count of a block before any is made: a block of billions is refused up front.
long long block_count(const Vec3& lo, const Vec3& hi, double r, double s) {
    auto n = [&](double a, double b) {
        const double k = std::floor((b - a - 2 * r + 1e-12) / s) + 1;
        return k > 0 ? k : 0.0;
    };
    const double total = n(lo.x, hi.x) * n(lo.y, hi.y) * n(lo.z, hi.z);
    return total > 9e18 ? static_cast<long long>(9e18) : static_cast<long long>(total);
}
constexpr long long kMaxSceneParticles = 20'000'000;  // ~5 GB of particle and neighbour data

// Where each sphere of a scene came from, to name it in an error: particles[k], or sphere m of
// blocks[k].
struct Origin {
    bool block = false;
    size_t list = 0, index = 0;
};
std::string name_of(const Origin& o) {
    return o.block ? "sphere " + std::to_string(o.index) + " of " + entry("blocks", o.list)
                   : entry("particles", o.list);
}
std::string pct(double r) { return std::to_string(std::lround(100 * r)) + " %"; }

// The start state: spheres overlapping each other or reaching into a wall by more than the
// overlap watchdog's limit would stop the run at its first step with advice about stiffness and
// time step; name them instead.
void check_start_state(const Simulation& sim, const std::vector<double>& xyz,
                       const std::vector<double>& radius, const std::vector<Origin>& origin) {
    const SimulationConfig& cfg = sim.config();
    const double limit = cfg.max_overlap_ratio;
    if (!(limit > 0)) return;  // the watchdog is off: overlaps are the scene's intent
    const std::string hint = " (limit " + pct(limit) + ", max_overlap_ratio): move them apart";
    const auto o = io::find_overlaps({&xyz, &radius, cfg.periodic_y, cfg.y_lo, cfg.y_hi}, limit, 1);
    if (!o.empty())
        throw UserError(name_of(origin[o[0].i]) + " and " + name_of(origin[o[0].j]) +
                        " overlap by " + pct(o[0].ratio) + " of the smaller radius at the start" +
                        hint);
    for (size_t w = 0; w < sim.walls().size(); ++w)
        for (size_t i = 0; i < radius.size(); ++i) {
            const Vec3 c{xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]};
            double dist = 0;
            Vec3 n;
            if (!wall_gap(sim.walls()[w], c, radius[i], dist, n)) continue;
            const double ratio = (radius[i] - dist) / radius[i];
            if (ratio > limit)
                throw UserError(name_of(origin[i]) + " reaches " + pct(ratio) +
                                " of its radius into " + entry("walls", w) + " (" +
                                sim.walls()[w].tag + ") at the start" + hint);
        }
}
}  // namespace

namespace {

MaterialTable read_materials(const json::Value& scene) {
    MaterialTable mt;
    const auto& materials = scene.at("materials").array("materials");
    for (size_t k = 0; k < materials.size(); ++k) {
        const auto& m = materials[k];
        const std::string what = entry("materials", k);
        json::check_keys(m, {"name", "density", "young", "poisson"}, what);
        mt.add({m.at("name").string(what + ".name"), m.get("density", 0.0),
                m.at("young").number(what + ".young"), m.at("poisson").number(what + ".poisson")});
    }
    if (scene.has("pairs"))
        for (const auto& p : scene.at("pairs").array("pairs")) {
            json::check_keys(p, {"a", "b", "restitution", "friction", "rolling_friction"}, "pairs");
            const int a = material_index(mt, json::Object{{"material", p.at("a")}}, "pairs.a");
            const int b = material_index(mt, json::Object{{"material", p.at("b")}}, "pairs.b");
            mt.set_pair(a, b,
                        {p.get("restitution", 0.5), p.get("friction", 0.5),
                         p.get("rolling_friction", 0.0)});
        }
    return mt;
}

SimulationConfig read_config(const json::Value& scene) {
    if (scene.has("record"))
        json::check_keys(scene.at("record"), {"interval", "walls", "particles", "energy"},
                         "record");
    SimulationConfig cfg;
    cfg.dt = scene.at("dt").number("dt");
    cfg.gravity = vec_or(scene, "gravity", {0, 0, -9.81});
    cfg.skin = scene.get("skin", 1e-3);
    cfg.ledger = scene.has("record") && scene.at("record").get_bool("energy", false);
    cfg.force_dt = scene.get_bool("force_dt", false);
    cfg.datum = vec_or(scene, "datum", {0, 0, 0});
    cfg.label = scene.get("label", std::string());
    cfg.max_overlap_ratio = scene.get("max_overlap_ratio", cfg.max_overlap_ratio);
    cfg.max_energy_growth = scene.get("max_energy_growth", cfg.max_energy_growth);
    cfg.energy_check_interval = scene.get("energy_check_interval", cfg.energy_check_interval);
    if (scene.has("periodic_y")) {
        const auto& a = scene.at("periodic_y").array("periodic_y");
        if (a.size() != 2) throw UserError("periodic_y: expected [y_lo, y_hi]");
        cfg.periodic_y = true;
        cfg.y_lo = a[0].number("periodic_y");
        cfg.y_hi = a[1].number("periodic_y");
    }
    if (scene.has("outlet_x")) {
        cfg.outlet = true;
        cfg.outlet_x = scene.at("outlet_x").number("outlet_x");
    }
    return cfg;
}

// The spheres a scene placed: with how many particles each material is used (every pair of
// materials that can meet needs a `pairs` entry), and where each sphere came from, for the
// start-state check.
struct Placed {
    std::map<int, long long> materials;
    std::vector<double> xyz, radii;
    std::vector<Origin> origin;
    void add(const Vec3& x, double r, const Origin& o) {
        xyz.insert(xyz.end(), {x.x, x.y, x.z});
        radii.push_back(r);
        origin.push_back(o);
    }
};

void add_listed_particles(const json::Value& scene, const MaterialTable& mt, Simulation& sim,
                          Placed& placed) {
    if (!scene.has("particles")) return;
    const auto& list = scene.at("particles").array("particles");
    for (size_t k = 0; k < list.size(); ++k) {
        const auto& p = list[k];
        const std::string what = entry("particles", k);
        json::check_keys(p, {"pos", "radius", "material", "vel", "omega", "species"}, what);
        const int m = material_index(mt, p, what);
        placed.materials[m] += 1;
        try {
            const Vec3 x = vec(p.at("pos"), what + ".pos");
            // The neighbour grid spans the particles: a coordinate of 1e308 would ask it for more
            // cells than memory holds. No scene of this engine is a thousand kilometres wide.
            for (const double c : {x.x, x.y, x.z})
                if (!(std::fabs(c) <= kMaxCoordinate))
                    throw UserError(what + ".pos: each coordinate must lie within ±" +
                                    json::dump(kMaxCoordinate, -1) + " m");
            const double r = p.at("radius").number(what + ".radius");
            sim.add_particle(x, r, m, static_cast<int>(p.get("species", 0.0)), vec_or(p, "vel", {}),
                             vec_or(p, "omega", {}));
            placed.add(x, r, {false, k, 0});
        } catch (const UserError& e) {
            throw UserError(what + ": " + e.what());
        }
    }
}

void add_blocks(const json::Value& scene, const MaterialTable& mt, Simulation& sim,
                Placed& placed) {
    if (!scene.has("blocks")) return;
    const auto& list = scene.at("blocks").array("blocks");
    long long total = static_cast<long long>(sim.particles().size());
    for (size_t k = 0; k < list.size(); ++k) {
        const auto& b = list[k];
        const std::string what = entry("blocks", k);
        json::check_keys(
            b, {"lo", "hi", "radius", "material", "spacing", "jitter", "seed", "species"}, what);
        const int m = material_index(mt, b, what);
        const Vec3 lo = vec(b.at("lo"), what + ".lo"), hi = vec(b.at("hi"), what + ".hi");
        const double r = b.at("radius").number(what + ".radius");
        if (!(r > 0)) throw UserError(what + ".radius must be > 0");
        const double s = b.get("spacing", 2.02 * r);
        if (!(s >= 2 * r)) throw UserError(what + ".spacing must be >= the diameter");
        const double jit = b.get("jitter", 0.0);
        if (!(jit >= 0 && 2 * jit <= s - 2 * r))
            throw UserError(what + ".jitter must be in [0, (spacing - diameter)/2]");
        const long long count = block_count(lo, hi, r, s);
        total += count;
        if (total > kMaxSceneParticles)
            throw UserError(what + " asks for " + std::to_string(count) + " spheres (scene total " +
                            std::to_string(total) + ", limit " +
                            std::to_string(kMaxSceneParticles) +
                            "): enlarge the radius or spacing, or shrink the box");
        placed.materials[m] += count;
        std::mt19937_64 rng(static_cast<unsigned long>(b.get("seed", 1.0)));
        std::uniform_real_distribution<double> u(-jit, jit);
        const int species = static_cast<int>(b.get("species", 0.0));
        size_t made = 0;
        for (double z = lo.z + r; z <= hi.z - r + 1e-12; z += s)
            for (double x = lo.x + r; x <= hi.x - r + 1e-12; x += s)
                for (double y = lo.y + r; y <= hi.y - r + 1e-12; y += s) {
                    const Vec3 at{x + u(rng), y + u(rng), z};
                    try {
                        sim.add_particle(at, r, m, species);
                    } catch (const UserError& e) {
                        throw UserError("sphere " + std::to_string(made) + " of " + what + ": " +
                                        e.what());
                    }
                    placed.add(at, r, {true, k, made++});
                }
    }
}

void check_pair(const MaterialTable& mt, int a, int b, const std::string& what) {
    if (!mt.pair_set(a, b))
        throw UserError(what + ": no `pairs` entry for materials '" + mt.material(a).name +
                        "' and '" + mt.material(b).name + "'");
}

void add_walls(const json::Value& scene, const MaterialTable& mt, Simulation& sim,
               const Placed& placed) {
    if (!scene.has("walls")) return;
    for (const auto& w : scene.at("walls").array("walls")) {
        json::check_keys(w, {"type", "point", "normal", "lo", "hi", "material", "tag"}, "walls");
        const int m = material_index(mt, w, "walls");
        for (const auto& [pm, count] : placed.materials) check_pair(mt, pm, m, "walls");
        const std::string type = w.at("type").string("walls.type");
        const std::string tag = w.get("tag", std::string("wall"));
        if (type == "plane")
            sim.add_plane(vec(w.at("point"), "walls.point"), vec(w.at("normal"), "walls.normal"), m,
                          tag);
        else if (type == "box")
            sim.add_box(vec(w.at("lo"), "walls.lo"), vec(w.at("hi"), "walls.hi"), m, tag);
        else
            throw UserError("walls.type: '" + type + "' is not plane or box");
    }
}

}  // namespace

Simulation build_scene(const json::Value& scene) {
    json::check_keys(scene, kSceneKeys, "scene");
    const MaterialTable mt = read_materials(scene);
    Simulation sim(mt, read_config(scene));
    Placed placed;
    add_listed_particles(scene, mt, sim, placed);
    add_blocks(scene, mt, sim, placed);
    // Every pair of particle materials that can meet (two particles of one material, or one of
    // each of two) needs a `pairs` entry; a single particle needs none.
    for (const auto& [a, na] : placed.materials)
        for (const auto& [b, nb] : placed.materials)
            if (a != b || na > 1) check_pair(mt, a, b, "particles");
    add_walls(scene, mt, sim, placed);
    check_start_state(sim, placed.xyz, placed.radii, placed.origin);
    return sim;
}

SceneRun run_scene(const json::Value& scene, const std::string& output, int threads,
                   const std::string& label) {
    Simulation sim = build_scene(scene);
    if (threads > 0) sim.set_threads(threads);
    if (!scene.has("label") && !label.empty()) sim.set_label(label);
    const double duration = scene.at("duration").number("duration");
    if (!(duration > 0)) throw UserError("duration must be > 0");
    const long long steps = static_cast<long long>(std::llround(duration / sim.dt()));
    if (steps < 1)
        throw UserError("duration " + json::dump(duration, -1) +
                        "s is shorter than one time step (" + json::dump(sim.dt(), -1) +
                        "s): nothing would be simulated");
    const json::Value rec = scene.has("record") ? scene.at("record") : json::Value(json::Object{});
    const double interval = rec.get("interval", duration / 100);
    // Past the duration (1e300) the step count between samples overflowed, and recorded every
    // step, as a negative interval did.
    if (!(interval > 0) || !(interval <= duration))
        throw UserError("record.interval must be > 0 and at most the duration (" +
                        json::dump(duration, -1) + " s), got " + json::dump(interval, -1));
    const long long every =
        std::max(1LL, static_cast<long long>(std::llround(interval / sim.dt())));
    const bool rec_walls = rec.get_bool("walls", true);
    const bool rec_particles = rec.get_bool("particles", false);
    const bool rec_energy = rec.get_bool("energy", false);
    if (rec_particles && sim.particles().size() > 1000)
        throw UserError("record.particles is for small scenes (<= 1000 particles)");

    std::vector<double> t;
    std::vector<std::vector<double>> wall_f(sim.walls().size());
    std::map<int64_t, std::vector<double>> pf, px, pv, pw;
    std::map<std::string, std::vector<double>> energy;
    auto sample = [&]() {
        t.push_back(sim.time());
        if (rec_walls)
            for (size_t w = 0; w < sim.walls().size(); ++w) {
                const Vec3 f = sim.wall_load(static_cast<int>(w)).force;
                wall_f[w].insert(wall_f[w].end(), {f.x, f.y, f.z});
            }
        if (rec_particles) {
            const Particles& P = sim.particles();
            for (size_t i = 0; i < P.size(); ++i) {
                // One row per sample: NaN rows for the samples before a particle was there.
                auto put = [&](std::map<int64_t, std::vector<double>>& m, const Vec3& v) {
                    std::vector<double>& s = m[P.id[i]];
                    if (s.size() < 3 * (t.size() - 1))
                        s.resize(3 * (t.size() - 1), std::numeric_limits<double>::quiet_NaN());
                    s.insert(s.end(), {v.x, v.y, v.z});
                };
                put(pf, P.force[i]);
                put(px, P.pos[i]);
                put(pv, P.vel[i]);
                put(pw, P.omega[i]);
            }
        }
        if (rec_energy) {
            const EnergyLedger& L = sim.ledger();
            energy["E_k"].push_back(sim.kinetic_energy());
            energy["E_p"].push_back(sim.potential_energy());
            energy["E_r"].push_back(L.removed());
            energy["E_s"].push_back(L.elastic);
            for (size_t c = 0; c < L.class_names.size(); ++c) {
                energy["E_d_" + L.class_names[c] + "_normal"].push_back(L.normal[c]);
                energy["E_d_" + L.class_names[c] + "_tangential"].push_back(L.tangential[c]);
                energy["E_d_" + L.class_names[c] + "_rolling"].push_back(L.rolling[c]);
            }
        }
    };
    sample();
    for (long long s = 0; s < steps; s += every) {
        sim.step(std::min(every, steps - s));
        sample();
    }

    h5::AtomicFile out(output);
    h5::File& f = out.file();
    f.attr("dt", sim.dt());
    f.attr("dt_over_rayleigh", sim.dt_over_rayleigh());
    f.attr("steps", steps);
    f.attr("time", sim.time());
    f.attr("max_overlap_ratio", sim.stats().max_overlap_ratio);
    // The scene's JSON as a string dataset: an attribute holds at most 64 kB, and a scene listing
    // about 1,000 particles failed here, after the whole run.
    f.write_text("scene", json::dump(scene, -1));
    const Particles& P = sim.particles();
    std::vector<long long> ids(P.size());
    std::vector<double> x, v, w, r;
    for (size_t i = 0; i < P.size(); ++i) {
        ids[i] = P.id[i];
        const Vec3 pw2 = sim.wrapped(P.pos[i]);
        x.insert(x.end(), {pw2.x, pw2.y, pw2.z});
        v.insert(v.end(), {P.vel[i].x, P.vel[i].y, P.vel[i].z});
        w.insert(w.end(), {P.omega[i].x, P.omega[i].y, P.omega[i].z});
        r.push_back(P.radius[i]);
    }
    h5::Group fin = f.create_group("final");
    fin.write_int("id", ids);
    fin.write2d("position", x, P.size(), 3);
    fin.write2d("velocity", v, P.size(), 3);
    fin.write2d("omega", w, P.size(), 3);
    fin.write("radius", r);
    h5::Group ts = f.create_group("timeseries");
    ts.write("t", t);
    if (rec_walls) {
        h5::Group wg = ts.create_group("walls");
        for (size_t k = 0; k < wall_f.size(); ++k) {
            const std::string name = std::to_string(k) + "_" + sim.walls()[k].tag;
            wg.write2d(name + "_force", wall_f[k], t.size(), 3);
        }
    }
    if (rec_particles) {
        h5::Group pg = ts.create_group("particles");
        for (auto& [id, data] : pf) {
            // A particle that left (outlet_x) has NaN rows for the samples after it left.
            for (auto* s : {&data, &px[id], &pv[id], &pw[id]})
                s->resize(3 * t.size(), std::numeric_limits<double>::quiet_NaN());
            h5::Group g = pg.create_group(std::to_string(id));
            g.write2d("force", data, t.size(), 3);
            g.write2d("position", px[id], t.size(), 3);
            g.write2d("velocity", pv[id], t.size(), 3);
            g.write2d("omega", pw[id], t.size(), 3);
        }
    }
    if (rec_energy) {
        h5::Group eg = ts.create_group("energy");
        for (auto& [k, data] : energy) eg.write(k, data);
    }
    out.commit();
    SceneRun res;
    res.steps = steps;
    res.particles = P.size();
    res.dt_over_rayleigh = sim.dt_over_rayleigh();
    res.output = output;
    return res;
}

SceneRun run_scene_file(const std::string& path, const std::string& output_override, int threads) {
    json::Value scene = json::parse_file(path);
    std::string out = output_override;
    if (out.empty()) out = scene.get("output", std::string());
    if (out.empty()) out = std::filesystem::path(path).replace_extension(".h5").string();
    // `scene f.json --out f.json` replaced the scene with its HDF5 output.
    std::error_code ec;
    if (std::filesystem::equivalent(path, out, ec))
        throw UserError("the output " + out + " is the scene file itself: give another --out");
    return run_scene(scene, out, threads, path);
}

}  // namespace bb::engine
