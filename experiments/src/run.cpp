#include "run.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <numeric>

#include "approach.hpp"
#include "bb/engine/simulation.hpp"
#include "end_criterion.hpp"
#include "flume.hpp"
#include "hash.hpp"
#include "io/error.hpp"
#include "plan.hpp"
#include "probes.hpp"
#include "rest_census.hpp"
#include "resume.hpp"
#include "scene.hpp"
#include "tradeoff.hpp"
#include "validate.hpp"

namespace bb::exp {

using engine::Vec3;
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Bump when the scene or a probe definition changes: results then read as stale.
constexpr int kProbeVersion = 3;
}  // namespace

std::string parameter_key(const Case& c, const Fidelity& f) {
    // measured_error is documentation: updating it must not make results stale.
    json::Value fj = f.to_json();
    fj.object_mut().erase("measured_error");
    return "case=" + c.name + " probes=" + std::to_string(kProbeVersion) +
           " fidelity=" + json::dump(fj, -1) + " choices=" + json::dump(f.choices.to_json(), -1);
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
        f.periods_forced = true;
    }
    if (opt.skin > 0) f.skin_override = opt.skin;
    if (opt.sample_interval > 0) f.sample_interval = opt.sample_interval;
    if (opt.young_floor > 0) f.young_floor = opt.young_floor;
    if (opt.seed > 0) f.seed = opt.seed;
    f.choices = Choices::parse(opt.choices);
    return f;
}

std::string result_path(const std::string& out_dir, const std::string& case_name) {
    return (std::filesystem::path(out_dir) / (case_name + ".h5")).string();
}

const char* build_revision();  // generated: experiments/build_revision.cmake

std::string git_revision() { return build_revision(); }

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

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Particle positions (wrapped into the periodic width), velocities and radii, 7 values each.
void take_snapshot(const engine::Simulation& sim, RunRecord& rec) {
    const auto& P = sim.particles();
    std::vector<double> v;
    v.reserve(7 * P.size());
    for (size_t i = 0; i < P.size(); ++i) {
        const Vec3 x = sim.wrapped(P.pos[i]);
        v.insert(v.end(), {x.x, x.y, x.z, P.vel[i].x, P.vel[i].y, P.vel[i].z, P.radius[i]});
    }
    rec.snapshot_t.push_back(sim.time());
    rec.snapshots.push_back(std::move(v));
}

// The progress line of a long run (every 0.5 s on a terminal, every 10 s into a log).
class Progress {
  public:
    Progress(bool on, std::chrono::steady_clock::time_point wall0, double packing_time)
        : on_(on), tty_(isatty(fileno(stdout))), wall0_(wall0), packing_(packing_time) {}
    // Particle-steps this process did not compute (a shared approach's).
    void set_steps_before(double s) { steps_before_ = s; }
    bool tty() const { return tty_; }
    void tick(const engine::Simulation& sim, double horizon) {
        const auto now = std::chrono::steady_clock::now();
        if (!on_ || std::chrono::duration<double>(now - last_).count() <= (tty_ ? 0.5 : 10)) return;
        last_ = now;
        const double wall = seconds_since(wall0_) - packing_;
        const double rate = (sim.stats().particle_steps - steps_before_) / std::max(wall, 1e-9);
        const double frac = sim.time() / horizon;
        const double eta = wall * (1 - frac) / std::max(frac, 1e-9);
        std::printf("%s  t = %.3f s  particles %zu  %.2e particle-steps/s  ETA <= %s%s",
                    tty_ ? "\r" : "", sim.time(), sim.particles().size(), rate,
                    fmt_time(eta).c_str(), tty_ ? "   " : "\n");
        std::fflush(stdout);
    }

  private:
    bool on_, tty_;
    std::chrono::steady_clock::time_point wall0_, last_ = std::chrono::steady_clock::now();
    double packing_, steps_before_ = 0;
};

// The shared approach of this run (approach.hpp): a free run saves it for its baffle twin, a
// baffle run starts from it.
struct Sharing {
    const Approach* from = nullptr;              // baffle run: the approach it continues
    std::string save_path, key;                  // free run: where to save it ("" = do not)
    std::vector<std::array<double, 3>> samples;  // free run: what the end criterion saw so far
    std::chrono::steady_clock::time_point wall0;
    double packing_time = 0;
};

// This run's checkpoints (resume.hpp).
struct Checkpoints {
    std::string path, key, revision;  // path "": none are written
    double interval = 0;              // wall-clock seconds from one to the next
    double halt_at = 0;  // tests: save one at the first sample at or after this time, then stop
    int resumes = 0;     // how often this run was resumed so far
    // A branched run: the approach it continues, without the state, series and samples it
    // was started from (what the run needs to its end: the approach's cost and time).
    std::optional<Approach> branched_from;
    std::chrono::steady_clock::time_point last = std::chrono::steady_clock::now();
    bool warned = false;  // a checkpoint could not be written (said once)
};
constexpr const char* kHalted = "halted after a checkpoint (tests)";

// After a sample: a checkpoint once `interval` of wall clock has passed since the last one (or,
// in tests, once halt_at is reached). True when the run is to stop here (tests).
bool maybe_checkpoint(Checkpoints& ck, const FlumeScene& scene, const Probes& probes,
                      const EndCriterion& end, const Sharing& sh) {
    if (ck.path.empty()) return false;
    const engine::Simulation& sim = *scene.sim;
    const bool halt = ck.halt_at > 0 && sim.time() >= ck.halt_at - 0.5 * sim.dt();
    if (!halt && seconds_since(ck.last) < ck.interval) return false;
    RunCheckpoint k;
    k.key = ck.key;
    k.revision = ck.revision;
    k.t = sim.time();
    k.wall = seconds_since(sh.wall0);
    k.packing_time = sh.packing_time;
    k.resumes = ck.resumes;
    k.gate_released = scene.gate < 0;
    k.engine_state = sim.save_state();
    k.probes_state = probes.save_state();
    k.end_state = end.save_state();
    k.approach_pending = !sh.save_path.empty();
    k.approach_samples = sh.samples;
    k.branched_from = ck.branched_from;
    // A checkpoint only saves time on a rerun: one that cannot be written (a full disk) never
    // stops the run. The writer has removed its temporary file; the next interval tries again.
    try {
        write_checkpoint(ck.path, k);
    } catch (const UserError& e) {
        if (!ck.warned)
            std::printf(
                "  warning: %s; the run goes on without it (a rerun after a kill starts "
                "from an earlier checkpoint or the release)\n",
                e.what());
        ck.warned = true;
    }
    ck.last = std::chrono::steady_clock::now();
    return halt;
}

// The largest x + r of any particle (the front, saltating particles included).
double front_reach(const engine::Simulation& sim) {
    const auto& P = sim.particles();
    double x = -std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < P.size(); ++i) x = std::max(x, P.pos[i].x + P.radius[i]);
    return x;
}

// Free run, after a sample: book what the end criterion saw; once the front is within
// kBranchMargin of R1's face, save the approach (once).
void maybe_save_approach(Sharing& sh, const FlumeScene& scene, Probes& probes,
                         const EndCriterion::Sample& s) {
    if (sh.save_path.empty()) return;
    sh.samples.push_back({s.t, s.ek, s.ed});
    const engine::Simulation& sim = *scene.sim;
    if (front_reach(sim) < flume::kR1X - kBranchMargin) return;
    Approach a;
    a.key = sh.key;
    a.revision = git_revision();
    a.t_branch = sim.time();
    a.engine_state = sim.save_state();
    a.series = probes.series();
    a.samples = std::move(sh.samples);
    a.ek_max = probes.ek_max();
    a.max_closure = probes.max_closure();
    const auto& st = sim.stats();
    a.wall_time = seconds_since(sh.wall0) - sh.packing_time;
    a.particle_steps = st.particle_steps;
    a.time_force = st.time_force;
    a.time_neighbour = st.time_neighbor;
    a.time_integrate = st.time_integrate;
    a.rebuilds = static_cast<double>(st.rebuilds);
    // The approach only saves the twin's time: one that cannot be written (a full disk) never
    // stops this run; the twin then runs from the release.
    try {
        write_approach(sh.save_path, a);
        std::printf("  saved the shared approach at t = %.3f s for the baffle twin: %s\n",
                    a.t_branch, sh.save_path.c_str());
    } catch (const UserError& e) {
        std::printf(
            "  warning: %s; the run goes on, and its baffle twin will start from the "
            "release\n",
            e.what());
    }
    sh.save_path.clear();
}

// Feeds the end criterion the approach's samples, as this run would have seen them (the rows not
// yet reached: their watched values are zero). True when one of them would have stopped it.
bool replay(EndCriterion& end, const Approach& a) {
    bool stop = false;
    for (const auto& s : a.samples) stop = end.observe({s[0], s[1], s[2], {}}).has_value() || stop;
    return stop;
}

// What the end criterion sees at a sample.
EndCriterion::Sample end_sample(const FlumeScene& scene, const Probes& probes) {
    const engine::Simulation& sim = *scene.sim;
    EndCriterion::Sample s;
    s.t = sim.time();
    s.ek = sim.kinetic_energy();
    s.ed = scene.ledger ? sim.ledger().dissipated_total() : kNaN;
    s.watched = probes.watched();
    return s;
}

// The time loop: a sample every `every` steps until the horizon, an empty domain or the stated
// end criterion (end_criterion.hpp). Returns why it stopped.
std::string time_loop(const Case& c, FlumeScene& scene, Probes& probes, const Fidelity& f,
                      const RunOptions& opt, long long every, Progress& progress, RunRecord& rec,
                      Sharing& share, Checkpoints& ck, const RunCheckpoint* resumed,
                      RestCensus* census) {
    engine::Simulation& sim = *scene.sim;
    const double dt = sim.dt();
    EndCriterion end(c.baffles(), scene.ledger, scene.e0);
    if (resumed) {
        end.restore_state(resumed->end_state);  // the first sample is in the probes' series
    } else if (share.from) {
        replay(end, *share.from);  // checked not to stop before the save (stops_before_save)
    } else {
        probes.sample();
        const auto s0 = end_sample(scene, probes);
        end.observe(s0);
        maybe_save_approach(share, scene, probes, s0);
    }
    const long long snap_every =
        opt.snapshot_interval > 0 ? std::max(1LL, std::llround(opt.snapshot_interval / dt)) : 0;
    if (snap_every) take_snapshot(sim, rec);
    long long steps_done = 0;
    bool state_saved = false;
    bool front_at_r1 = false;  // the rest census's phase
    while (sim.time() < f.max_time - 0.5 * dt) {
        // One step at a time (as fast as step(every)): the row forces are accumulated into
        // their interval means after every step.
        for (long long k = 0; k < every; ++k) {
            sim.step(1);
            if (c.baffles()) probes.after_step();
        }
        steps_done += every;
        if (census) {
            // The phase of the steps just done: the front (front_reach) has reached R1's face
            // at a sample before this one, or not.
            census->observe(sim, front_at_r1 ? "after the front at R1" : "before the front at R1",
                            every);
            front_at_r1 = front_at_r1 || front_reach(sim) >= flume::kR1X;
        }
        scene.release_gate();
        probes.sample();
        if (snap_every && steps_done % snap_every < every) take_snapshot(sim, rec);
        if (sim.particles().size() == 0) return "domain empty";
        const auto es = end_sample(scene, probes);
        const auto why = end.observe(es);
        maybe_save_approach(share, scene, probes, es);
        if (!opt.state_file.empty() && !state_saved && sim.time() >= opt.state_at - 0.5 * dt) {
            sim.save_state_file(opt.state_file);
            state_saved = true;
            if (opt.verbose)
                std::printf("%s: engine state at t = %.4f s written to %s\n", c.name.c_str(),
                            sim.time(), opt.state_file.c_str());
        }
        if (f.early_stop && why) return *why;
        progress.tick(sim, f.max_time);
        if (maybe_checkpoint(ck, scene, probes, end, share)) return kHalted;
    }
    return "max_time reached";
}

// The run's attributes (RESULTS_FORMAT.md, "Root attributes").
void record_run(const FlumeScene& scene, const Probes& probes, const Packing& pk, const Fidelity& f,
                const RunOptions& opt, long long every, double wall, double packing_time,
                const Approach* from, int resumes, RunRecord& rec) {
    const engine::Simulation& sim = *scene.sim;
    // A branched run's counters continue the approach's: the run's own are the difference.
    engine::RunStats st = sim.stats();
    auto& a = rec.attrs_num;
    if (from) {
        st.particle_steps -= from->particle_steps;
        st.time_force -= from->time_force;
        st.time_neighbor -= from->time_neighbour;
        st.time_integrate -= from->time_integrate;
        st.rebuilds -= static_cast<long long>(from->rebuilds);
        a["approach_time"] = from->t_branch;
        a["approach_wall_time"] = from->wall_time;
        a["approach_particle_steps"] = from->particle_steps;
        rec.attrs_str["approach"] = "branched from the free twin's approach saved at t = " +
                                    fmt::format("{:.4f}", from->t_branch) + " s by " +
                                    from->revision;
    }
    a["resumes"] = resumes;
    a["E_0"] = scene.e0;
    a["dt"] = sim.dt();
    a["dt_over_rayleigh"] = scene.dt_over_rayleigh;
    a["young_modulus"] = f.particle_young();
    a["periodic_width"] = scene.width;
    a["width_scale"] = scene.width_scale;
    a["sample_interval"] = sim.dt() * static_cast<double>(every);
    a["simulated_time"] = sim.time();
    a["wall_time"] = wall;
    a["packing_time"] = packing_time;
    a["particle_steps"] = st.particle_steps;
    a["particle_steps_per_s"] = st.particle_steps / std::max(wall - packing_time, 1e-9);
    a["max_overlap_ratio"] = st.max_overlap_ratio;
    // Where the run's time went (the skin trades neighbour rebuilds against pairs per step).
    a["neighbour_rebuilds"] = static_cast<double>(st.rebuilds);
    a["time_force"] = st.time_force;
    a["time_neighbour"] = st.time_neighbor;
    a["time_integrate"] = st.time_integrate;
    a["energy_closure_error"] = scene.ledger ? probes.max_closure() : kNaN;
    a["threads"] = opt.threads;
    a["particles_initial"] = static_cast<double>(pk.pos.size());
    a["packing_height"] = pk.height;
    // The block's solid fraction: the spheres' volume over 0.4 m x W x its settled height.
    double volume = 0;
    for (double r : pk.radius) volume += 4.0 / 3.0 * M_PI * r * r * r;
    a["packing_solid_fraction"] = volume / (flume::kGateX * scene.width * pk.height);
    a["m1_length"] = probes.m1_length();
}
// Whether the end criterion, fed the approach's samples, would have stopped the run before the
// save (possible in principle: the run then starts from the release).
bool stops_before_save(const Approach& a, const Case& c, const FlumeScene& scene,
                       const Fidelity& f) {
    if (!f.early_stop) return false;
    EndCriterion end(c.baffles(), scene.ledger, scene.e0);
    return replay(end, a);
}

// Which side of the shared approach this run is on: a baffle run returns its twin's saved
// approach when one of these parameters is there; a free run whose baffle twin has no current
// result is told where to save one.
std::optional<Approach> find_approach(const Case& c, const Fidelity& f, const RunOptions& opt,
                                      Sharing& share) {
    if (!opt.share_approach) return std::nullopt;
    if (const auto why = why_not_shared(f, opt.snapshot_interval)) {
        if (opt.verbose) std::printf("  no shared approach: %s\n", why->c_str());
        return std::nullopt;
    }
    const std::string path = approach_path(opt.out_dir, c);
    if (!c.baffles()) {
        const Case& twin = find_case(c.twin());
        if (!result_is_current(result_path(opt.out_dir, twin.name), twin, f)) {
            share.save_path = path;
            share.key = pair_key(c, f);
        }
        return std::nullopt;
    }
    std::string why;
    std::optional<Approach> a = read_approach(path, pair_key(c, f), why);
    if (opt.verbose) {
        if (a)
            std::printf("  starting from the shared approach %s (t = %.3f s, saved by %s)\n",
                        path.c_str(), a->t_branch, a->revision.c_str());
        else if (!why.empty())
            std::printf("  not using the shared approach %s: %s; starting from the release\n",
                        path.c_str(), why.c_str());
    }
    return a;
}
// This run's checkpoints, and the checkpoint it continues when there is one of it.
std::optional<RunCheckpoint> find_checkpoint(const Case& c, const Fidelity& f,
                                             const RunOptions& opt, Checkpoints& ck) {
    if (opt.checkpoint_interval <= 0) return std::nullopt;
    if (opt.snapshot_interval > 0) {
        if (opt.verbose) std::printf("  no checkpoints: snapshots are taken\n");
        return std::nullopt;
    }
    ck.path = resume_path(opt.out_dir, c);
    ck.key = parameter_key(c, f);
    ck.revision = git_revision();
    ck.interval = opt.checkpoint_interval;
    ck.halt_at = opt.halt_after_checkpoint_at;
    std::string why;
    std::optional<RunCheckpoint> k = read_checkpoint(ck.path, ck.key, ck.revision, why);
    if (opt.verbose) {
        if (k)
            std::printf("  resuming from the checkpoint %s (t = %.3f s, %s of wall clock so far)\n",
                        ck.path.c_str(), k->t, fmt_time(k->wall).c_str());
        else if (!why.empty())
            std::printf("  not resuming from %s: %s; starting from the release\n", ck.path.c_str(),
                        why.c_str());
    }
    if (k) ck.resumes = k->resumes + 1;
    return k;
}

// The scene, probes and bookkeeping moved to the checkpoint `k` of this run.
void resume_from(const RunCheckpoint& k, const Case& c, const Fidelity& f, const RunOptions& opt,
                 FlumeScene& scene, Probes& probes, Sharing& share) {
    try {
        scene.sim->restore_state(k.engine_state);
        probes.restore_state(k.probes_state);
    } catch (const UserError& e) {
        throw UserError(c.name + ": the checkpoint " + resume_path(opt.out_dir, c) +
                        " does not restore (" + e.what() +
                        "): delete it to run the case from the release");
    }
    if (k.gate_released) scene.gate = -1;
    share.wall0 -= std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(k.wall));
    share.packing_time += k.packing_time;
    if (k.approach_pending) {
        share.save_path = approach_path(opt.out_dir, c);
        share.key = pair_key(c, f);
        share.samples = k.approach_samples;
    }
}
}  // namespace

std::string run_case(const Case& c, const RunOptions& opt, RunRecord* record_out) {
    const Fidelity f = fidelity_for(opt);
    check_run(c, f, opt);  // validate.hpp: at least one step, dt against T_R, ... (issue 15)
    // One run per results file at a time: a second sweep or trade study on the same folder is
    // refused instead of racing on the file (the lock goes with the process, however it ends).
    const RunLock lock(result_path(opt.out_dir, c.name));
    const auto wall0 = std::chrono::steady_clock::now();
    // The rest census (off by default) reads the state and changes nothing.
    const auto census = opt.rest_census ? std::make_unique<RestCensus>() : nullptr;
    // The case at its profile, resolved once (plan.hpp): the packing and the scene read it.
    const CasePlan plan = plan_case(c, f);
    const Packing pk = settled_packing(plan, opt.cache_dir, opt.threads, opt.verbose, census.get());
    // Preparing a packing is paid once per size distribution and fidelity (it is cached): the
    // run's own cost is wall_time - packing_time.
    const double packing_time = seconds_since(wall0);

    Sharing share;
    share.wall0 = wall0;
    share.packing_time = packing_time;
    Checkpoints ck;
    const std::optional<RunCheckpoint> resumed = find_checkpoint(c, f, opt, ck);
    std::optional<Approach> from;
    if (resumed)
        from = resumed->branched_from;
    else
        from = find_approach(c, f, opt, share);
    FlumeScene scene = build_scene(plan, pk, opt.threads);
    if (!resumed && from && stops_before_save(*from, c, scene, f)) {
        if (opt.verbose) std::printf("  (its samples stop the run before the save: not used)\n");
        from.reset();
    }
    if (!resumed && from && !branch_scene(scene, c, f, from->engine_state))
        throw UserError(c.name + ": the shared approach " + approach_path(opt.out_dir, c) +
                        " does not branch cleanly (the rows are within reach at its save); "
                        "delete it, or run with --no-shared-approach");
    Probes probes(c, f, scene);
    if (resumed)
        resume_from(*resumed, c, f, opt, scene, probes, share);
    else if (from)
        probes.adopt(*from);
    share.from = from ? &*from : nullptr;
    if (from) {
        Approach lean = *from;
        lean.engine_state.clear();
        lean.series.clear();
        lean.samples.clear();
        ck.branched_from = std::move(lean);
    }
    const long long every = std::max(1LL, std::llround(f.sample_interval / scene.sim->dt()));
    if (opt.verbose)
        std::printf("%s: %zu spheres, fidelity %s (%s), dt %.3g s, dt/T_R %.3f, width %.1f m\n",
                    c.name.c_str(), pk.pos.size(), f.name.c_str(), profile_measurement(f).c_str(),
                    scene.sim->dt(), scene.dt_over_rayleigh, scene.width);
    std::fflush(stdout);  // a log being followed (tail -f, a sweep's job log) shows the start now
    Progress progress(opt.verbose, share.wall0, share.packing_time);
    if (from) progress.set_steps_before(from->particle_steps);
    RunRecord rec;
    const std::string end_reason = time_loop(c, scene, probes, f, opt, every, progress, rec, share,
                                             ck, resumed ? &*resumed : nullptr, census.get());
    if (end_reason == kHalted) return {};
    const double wall = seconds_since(share.wall0);
    if (opt.verbose)
        std::printf("%s%s: %s at t = %.3f s after %s\n", progress.tty() ? "\n" : "", c.name.c_str(),
                    end_reason.c_str(), scene.sim->time(), fmt_time(wall).c_str());
    if (census) census->print(stdout);

    probes.finish();
    rec.series = std::move(probes.series());
    record_run(scene, probes, pk, f, opt, every, wall, share.packing_time, share.from, ck.resumes,
               rec);
    rec.attrs_str["end_reason"] = end_reason;
    summarise(c, f, rec);
    std::string path = result_path(opt.out_dir, c.name);
    write_results(path, c, f, rec);
    // The approach served its one purpose; the free twin saves another when it runs again.
    if (share.from) std::filesystem::remove(approach_path(opt.out_dir, c));
    // The run is whole: its checkpoint has nothing left to resume.
    if (!ck.path.empty()) {
        std::error_code ec;
        std::filesystem::remove(ck.path, ec);
    }
    if (record_out) *record_out = rec;
    return path;
}

}  // namespace bb::exp
