// The engine's subcommands: `bench` (speed on the standard dense chute) and `scene` (run a scene
// described in a JSON file).
#include <omp.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "bb/engine/bench.hpp"
#include "bb/engine/scene.hpp"
#include "checks.hpp"
#include "io/error.hpp"
#include "io/json.hpp"

namespace bb {

namespace {
json::Value bench_json(const engine::BenchResult& r) {
    return json::Object{{"particles", r.particles},
                        {"steps", r.steps},
                        {"threads", r.threads},
                        {"wall_time_s", r.wall_time},
                        {"particle_steps_per_s", r.particle_steps_per_s},
                        {"cpu_time_s", r.cpu_time},
                        {"particle_steps_per_cpu_s", r.particle_steps_per_cpu_s},
                        {"share_force", r.share_force},
                        {"share_neighbor", r.share_neighbor},
                        {"share_integrate", r.share_integrate},
                        {"rebuilds", r.rebuilds},
                        {"contacts", r.contacts},
                        {"pairs_in_list", r.pairs},
                        {"halo_fraction", r.halo_fraction},
                        {"dt", r.dt},
                        {"start_time_s", r.start_time},
                        {"threads_used", r.threads_used}};
}
}  // namespace

void register_engine_commands(CLI::App& app) {
    auto* bench = app.add_subcommand(
        "bench",
        "Engine speed on the standard dense chute (10 mm spheres, 40 kg, 35 deg, y periodic "
        "0.3 m, dt 1e-6 s, skin 0.1 d): prints particle-steps per second, the time shares of "
        "force / neighbour / integration, and the speed-up over one thread. A quick-profile "
        "run's load: --young 5e7 --skin 0.4 --speed 4 --ledger. Warns when the machine is busy "
        "(load average >= cores): wall-clock rates then mislead.");
    auto opt = std::make_shared<engine::BenchOptions>();
    auto json_out = std::make_shared<bool>(false);
    opt->threads = 0;
    bench->add_option("--particles", opt->particles, "number of spheres (default: 40 kg worth)")
        ->check(bb::cli::positive());
    bench->add_option("--steps", opt->steps, "time steps to time")->check(bb::cli::positive());
    bench->add_option("--threads", opt->threads, "threads (default: all cores)")
        ->check(bb::cli::non_negative());
    bench->add_option("--from", opt->from_csv, "starting packing, CSV with id,x,y,z,radius (m)")
        ->check(CLI::ExistingFile);
    bench
        ->add_option("--state", opt->state_file,
                     "start from a saved engine state (`bafflebench run CASE --save-state FILE "
                     "--save-state-at T`): a flowing run's scene, materials, dt and skin; times "
                     "what a run spends (the other scene options do not apply)")
        ->check(CLI::ExistingFile);
    bench
        ->add_option("--young", opt->young,
                     "particle Young's modulus (Pa; the flume's scales with it), default 5e10")
        ->check(CLI::PositiveNumber);
    bench
        ->add_option("--dt", opt->dt,
                     "time step (s); default 1e-6 s * sqrt(5e10 / young), the paper's dt/T_R")
        ->check(CLI::PositiveNumber);
    bench->add_option("--skin", opt->skin_diameters, "Verlet skin (diameters), default 0.1")
        ->check(CLI::PositiveNumber);
    bench
        ->add_option("--speed", opt->speed,
                     "initial downslope speed of the block (m/s), default 0: a flowing run's "
                     "rebuild rate")
        ->check(CLI::NonNegativeNumber);
    bench->add_flag("--ledger", opt->ledger, "book the energy ledger (as monodisperse runs do)");
    auto fixed = std::make_shared<bool>(false);
    bench->add_flag("--fixed-threads", *fixed,
                    "every step on --threads threads (no thread guard: it times one thread "
                    "against all now and then and runs on the faster)");
    bench->add_flag("--json", *json_out, "print JSON");
    bench->callback([opt, json_out, fixed]() {
        engine::BenchOptions o = *opt;
        o.adaptive_threads = !*fixed;
        const int tmax = o.threads > 0 ? o.threads : omp_get_max_threads();
        o.threads = tmax;
        const engine::MachineLoad load = engine::machine_load();
        engine::BenchResult r = engine::run_bench(o);
        json::Value out = bench_json(r);
        out["load_average"] = load.load1;
        out["cores"] = load.cores;
        out["busy"] = load.busy();
        if (load.busy())
            std::fprintf(stderr,
                         "bench: warning: the machine is busy (load average %.2f on %d cores) "
                         "before the bench started: wall-clock rates are not comparable; the "
                         "per-CPU-second rate is less affected\n",
                         load.load1, load.cores);
        if (tmax > 1) {
            engine::BenchOptions o1 = o;
            o1.threads = 1;
            engine::BenchResult r1 = engine::run_bench(o1);
            out["one_thread"] = bench_json(r1);
            out["speedup"] = r.particle_steps_per_s / r1.particle_steps_per_s;
        }
        if (*json_out) {
            std::cout << json::dump(out);
            return;
        }
        if (o.state_file.empty())
            std::printf("dense chute: %lld particles, %lld steps of %.3g s, %d thread(s)\n",
                        r.particles, r.steps, r.dt, r.threads);
        else
            std::printf(
                "state %s (t = %.4f s): %lld particles, %lld steps of %.3g s, %d "
                "thread(s)\n",
                o.state_file.c_str(), r.start_time, r.particles, r.steps, r.dt, r.threads);
        std::printf("  particle-steps/s  %.3e  (%.3e per CPU second)\n", r.particle_steps_per_s,
                    r.particle_steps_per_cpu_s);
        std::printf("  time shares       force %.0f %%, neighbour %.0f %%, integration %.0f %%\n",
                    100 * r.share_force, 100 * r.share_neighbor, 100 * r.share_integrate);
        std::printf("  contacts %lld, list pairs %lld, rebuilds %lld, cross-chunk %.1f %%\n",
                    r.contacts, r.pairs, r.rebuilds, 100 * r.halo_fraction);
        if (r.threads > 1)
            std::printf("  thread guard      %s; last step on %d thread(s)\n",
                        o.adaptive_threads ? "on" : "off", r.threads_used);
        if (out.has("speedup"))
            std::printf("  one thread        %.3e particle-steps/s; speed-up %.2f\n",
                        out.at("one_thread").at("particle_steps_per_s").number(),
                        out.at("speedup").number());
    });

    auto* scene = app.add_subcommand(
        "scene",
        "Run a scene described in a JSON file (materials, particles, walls, gravity, dt, duration, "
        "what to record) and write HDF5 with the final particle states and requested time "
        "series. See engine/scenes/README.md.");
    auto file = std::make_shared<std::string>();
    auto out = std::make_shared<std::string>();
    auto threads = std::make_shared<int>(0);
    scene->add_option("FILE", *file, "scene file (JSON)")->required()->check(CLI::ExistingFile);
    scene->add_option("--out", *out, "output HDF5 (default: the scene's `output`, or FILE.h5)");
    scene->add_option("--threads", *threads, "threads (default: all cores)");
    scene->callback([file, out, threads]() {
        engine::SceneRun r = engine::run_scene_file(*file, *out, *threads);
        std::printf("%s: %lld steps, %zu particles, dt/T_R = %.3f, wrote %s\n", file->c_str(),
                    r.steps, r.particles, r.dt_over_rayleigh, r.output.c_str());
    });
}

}  // namespace bb
