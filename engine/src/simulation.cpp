#include "bb/engine/simulation.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "bb/engine/contact.hpp"
#include "bb/engine/integrator.hpp"
#include "io/error.hpp"

namespace bb::engine {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}
}  // namespace

Simulation::Simulation(MaterialTable materials, SimulationConfig config)
    : mats_(std::move(materials)), cfg_(config) {
    if (!(cfg_.dt > 0)) throw UserError("time step must be > 0");
    if (!(cfg_.skin > 0)) throw UserError("neighbour skin must be > 0");
    if (!(cfg_.max_overlap_ratio >= 0)) throw UserError("max_overlap_ratio must be >= 0");
    if (!(cfg_.max_energy_growth >= 0)) throw UserError("max_energy_growth must be >= 0");
    if (!(cfg_.energy_check_interval > 0)) throw UserError("energy_check_interval must be > 0");
    energy_check_every_ =
        std::max(1LL, static_cast<long long>(cfg_.energy_check_interval / cfg_.dt + 0.5));
    rolling_ = mats_.any_rolling_friction();
    if (cfg_.periodic_y) set_periodic_y(true, cfg_.y_lo, cfg_.y_hi);
}

void Simulation::set_periodic_y(bool on, double y_lo, double y_hi) {
    if (on && !(y_hi > y_lo)) throw UserError("periodic bounds need y_hi > y_lo");
    cfg_.periodic_y = on;
    cfg_.y_lo = y_lo;
    cfg_.y_hi = y_hi;
    need_rebuild_ = true;
}

int64_t Simulation::add_particle(const Vec3& pos, double radius, int material, int species,
                                 const Vec3& vel, const Vec3& omega) {
    if (!(radius > 0)) throw UserError("particle radius must be > 0");
    if (material < 0 || material >= mats_.size()) throw UserError("particle material out of range");
    const Material& m = mats_.material(material);
    if (!(m.density > 0)) throw UserError("material '" + m.name + "' has no density");
    const size_t i = p_.size();
    p_.resize(i + 1);
    const double mass = m.density * 4.0 / 3.0 * M_PI * radius * radius * radius;
    p_.pos[i] = pos;
    p_.vel[i] = vel;
    p_.omega[i] = omega;
    p_.radius[i] = radius;
    p_.inv_radius[i] = 1.0 / radius;
    p_.mass[i] = mass;
    p_.inv_mass[i] = 1.0 / mass;
    p_.inv_inertia[i] = 1.0 / (0.4 * mass * radius * radius);
    p_.material[i] = material;
    p_.species[i] = species;
    p_.id[i] = next_id_;
    p_.pos_at_build[i] = pos;
    p_.pos_at_walls[i] = pos;
    max_radius_ = std::max(max_radius_, radius);
    need_rebuild_ = true;
    dt_checked_ = false;
    energy_ref_set_ = false;
    return next_id_++;
}

int Simulation::add_plane(const Vec3& point, const Vec3& normal, int material,
                          const std::string& tag) {
    if (material < 0 || material >= mats_.size()) throw UserError("wall material out of range");
    const double len = norm(normal);
    if (!(len > 0)) throw UserError("plane normal must be non-zero");
    Wall w;
    w.kind = Wall::Kind::Plane;
    w.point = point;
    w.normal = normal * (1.0 / len);
    w.ref = point;
    return add_wall(w, material, tag);
}

int Simulation::add_box(const Vec3& lo, const Vec3& hi, int material, const std::string& tag) {
    if (material < 0 || material >= mats_.size()) throw UserError("wall material out of range");
    if (!(hi.x > lo.x && hi.y > lo.y && hi.z > lo.z)) throw UserError("box needs hi > lo");
    Wall w;
    w.kind = Wall::Kind::Box;
    w.lo = lo;
    w.hi = hi;
    w.ref = (lo + hi) * 0.5;
    return add_wall(w, material, tag);
}

int Simulation::add_wall(Wall w, int material, const std::string& tag) {
    w.material = material;
    w.tag = tag;
    w.ledger_class = ledger_.class_for(tag);
    walls_.push_back(w);
    loads_.emplace_back();
    // Into a running simulation (list and wall slots built), a wall that no particle could have
    // had in a wall slot at the last refresh (every particle, at its position then, farther from
    // it than its radius plus the skin) changes nothing until the next refresh, exactly as if it
    // had been there all along: the slots stay. That is how a baffle row is added in front of an
    // approaching flow (the harness's shared approach) without perturbing the run. A wall within
    // reach needs the slots refreshed, not the pair list rebuilt.
    if (!need_rebuild_ && within_reach_at_last_refresh(w)) need_wall_slots_ = true;
    return static_cast<int>(walls_.size() - 1);
}

bool Simulation::within_reach_at_last_refresh(const Wall& w) const {
    for (size_t i = 0; i < p_.size(); ++i) {
        double dist;
        Vec3 nn;
        if (wall_gap(w, p_.pos_at_walls[i], p_.radius[i] + cfg_.skin, dist, nn)) return true;
    }
    return false;
}

void Simulation::remove_wall(int wall) {
    walls_.at(static_cast<size_t>(wall)).active = false;
    loads_[static_cast<size_t>(wall)] = WallLoad{};
    drop_wall_contacts(p_, wall);
    need_rebuild_ = true;
    note_wall_motion();
}

void Simulation::set_wall_velocity(int wall, const Vec3& v) {
    if (wall < 0 || static_cast<size_t>(wall) >= walls_.size())
        throw UserError("set_wall_velocity: no wall " + std::to_string(wall) + " (there are " +
                        std::to_string(walls_.size()) + ")");
    if (!(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z)))
        throw UserError("set_wall_velocity: the velocity of wall " + std::to_string(wall) +
                        " must be finite");
    walls_[static_cast<size_t>(wall)].velocity = v;
    note_wall_motion();
}

void Simulation::note_wall_motion() {
    moving_walls_ = false;
    for (const Wall& w : walls_) moving_walls_ = moving_walls_ || (w.active && w.moving());
}

// Walls move with the particles' drift, so that the forces of step n+1 see both at t_{n+1}.
void Simulation::move_walls() {
    const double half_skin = 0.5 * cfg_.skin;
    for (Wall& w : walls_) {
        if (!w.active || !w.moving()) continue;
        w.translate(w.velocity * cfg_.dt);
        // A particle may move half the skin before its wall slots are refreshed and the wall
        // the other half: a contact that can start before then is always in a wall slot.
        if (w.moved_distance() > half_skin) need_wall_slots_ = true;
    }
}

Vec3 Simulation::wrapped(const Vec3& x) const { return periodic().wrap(x); }

double Simulation::kinetic_energy() const {
    double e = 0;
    for (size_t i = 0; i < p_.size(); ++i)
        e += 0.5 * p_.mass[i] * dot(p_.vel[i], p_.vel[i]) +
             0.5 / p_.inv_inertia[i] * dot(p_.omega[i], p_.omega[i]);
    return e;
}

double Simulation::potential_energy() const {
    double e = 0;
    for (size_t i = 0; i < p_.size(); ++i)
        e -= p_.mass[i] * dot(cfg_.gravity, p_.pos[i] - cfg_.datum);
    return e;
}

double Simulation::min_rayleigh_time() const {
    double t = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < p_.size(); ++i)
        t = std::min(t, rayleigh_time(p_.radius[i], mats_.material(p_.material[i])));
    return t;
}

std::vector<RemovedParticle> Simulation::take_removed() {
    std::vector<RemovedParticle> out;
    out.swap(removed_);
    return out;
}

int Simulation::thread_count() const {
    // Below a few thousand particles a step is too short to pay for waking threads (and on a
    // machine with other work, an OpenMP barrier can cost a scheduler slice): run serially.
    // Chunking does not depend on this, so results stay identical either way.
    if (p_.size() < static_cast<size_t>(cfg_.parallel_min_particles)) return 1;
    return cfg_.threads > 0 ? cfg_.threads : omp_get_max_threads();
}

// ---------------------------------------------------------------------------------------------
// Neighbour build: remove leaving particles, wrap, sort by cell, build the half list with the
// springs carried over, rebuild the wall-contact slots.
std::vector<int32_t> Simulation::keep_and_wrap(Vec3& lo, Vec3& hi, double& rmax) {
    std::vector<int32_t> keep =
        take_leaving(p_, cfg_.gravity, cfg_.datum, cfg_.dt, ledger_, removed_);
    const PeriodicY per = periodic();
    if (per.on)
        for (int32_t i : keep)
            p_.pos[static_cast<size_t>(i)] = per.wrap(p_.pos[static_cast<size_t>(i)]);
    lo = {1e300, 1e300, 1e300};
    hi = {-1e300, -1e300, -1e300};
    rmax = 0;
    for (int32_t i : keep) {
        const Vec3& x = p_.pos[static_cast<size_t>(i)];
        if (!(std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z)))
            throw_non_finite("position");
        lo = {std::min(lo.x, x.x), std::min(lo.y, x.y), std::min(lo.z, x.z)};
        hi = {std::max(hi.x, x.x), std::max(hi.y, x.y), std::max(hi.z, x.z)};
        rmax = std::max(rmax, p_.radius[static_cast<size_t>(i)]);
    }
    return keep;
}

void Simulation::rebuild() {
    const auto t0 = Clock::now();
    Vec3 lo, hi;
    double rmax;
    const std::vector<int32_t> keep = keep_and_wrap(lo, hi, rmax);
    max_radius_ = rmax;
    const size_t n = keep.size();
    grid_.size(lo, hi, rmax, cfg_.skin, n, periodic());
    const std::vector<int32_t> perm = grid_.sort(keep, p_.pos.data());
    p_.permute(perm);
    std::fill(p_.leaving.begin(), p_.leaving.end(), 0);
    forces_.set_chunks(n);
    list_.build(grid_, p_.pos.data(), p_.radius.data(), n, cfg_.skin, perm, threads_now_);
    refresh_wall_slots(p_, walls_, cfg_.skin, threads_now_);
    std::copy(p_.pos.begin(), p_.pos.end(), p_.pos_at_build.begin());
    std::copy(p_.pos.begin(), p_.pos.end(), p_.pos_at_walls.begin());
    for (Wall& w : walls_) w.moved = Vec3{};
    shift_ = Vec3{};
    need_wall_slots_ = false;
    stats_.rebuilds++;
    stats_.pairs_in_list = static_cast<long long>(list_.pairs());
    need_rebuild_ = false;
    steps_since_build_ = 0;
    stats_.time_neighbor += seconds_since(t0);
}

// Between neighbour builds the wall slots follow the particles' absolute motion (the pair list
// only their relative motion): refresh them, wrapping the periodic direction on the way (the
// build positions move with the particles, so the skin check does not see the wrap).
void Simulation::refresh_walls() {
    const auto t0 = Clock::now();
    const PeriodicY per = periodic();
    if (per.on)
        for (size_t i = 0; i < p_.size(); ++i) {
            const Vec3 w = per.wrap(p_.pos[i]);
            p_.pos_at_build[i].y += w.y - p_.pos[i].y;
            p_.pos[i] = w;
        }
    refresh_wall_slots(p_, walls_, cfg_.skin, threads_now_);
    std::copy(p_.pos.begin(), p_.pos.end(), p_.pos_at_walls.begin());
    for (Wall& w : walls_) w.moved = Vec3{};
    need_wall_slots_ = false;
    stats_.wall_refreshes++;
    stats_.time_neighbor += seconds_since(t0);
}

// ---------------------------------------------------------------------------------------------
// Forces, integration, the step.
void Simulation::dispatch_forces() {
    const ForceInputs in{p_,         list_,    walls_,      mats_,       cfg_.dt,
                         periodic(), rolling_, cfg_.ledger, threads_now_};
    const ForceSummary s = forces_.run<HertzMindlin>(in, loads_, ledger_);
    stats_.max_overlap_ratio = std::max(stats_.max_overlap_ratio, s.max_overlap);
    stats_.contacts = s.contacts;
    stats_.halo_fraction = s.halo_fraction;
}

void Simulation::step(long long nsteps) {
    // Forces of the previous step drive the first half kick; before the first step they are
    // zero (a run starts without contact forces evaluated).
    if (!dt_checked_) check_dt();
    const bool watch_energy = cfg_.ledger && cfg_.max_energy_growth > 0;
    bool kick_due = false;  // this step's second half kick is deferred into the next kick_drift
    for (long long s = 0; s < nsteps; ++s) {
        guard_.configure(thread_count(), cfg_.adaptive_threads);
        threads_now_ = guard_.threads();
        auto t0 = Clock::now();
        DriftOptions drift;
        drift.dt = cfg_.dt;
        drift.gravity = cfg_.gravity;
        drift.rolling = rolling_;
        drift.outlet = cfg_.outlet;
        drift.outlet_x = cfg_.outlet_x;
        drift.threads = threads_now_;
        drift.finish_half_kick = kick_due;
        drift.shift = shift_;
        const DriftReport d = kick_drift(p_, drift);
        if (d.bad) throw_non_finite("state");
        // The pair list holds while every pair's separation has changed by less than the skin:
        // |Δx_i − u| ≤ skin/2 for all i, with u any common displacement (the midpoint of the
        // last step's range, so a flow moving as a whole does not rebuild). The wall slots hold
        // while every particle has moved less than half the skin.
        const double half_skin = 0.5 * cfg_.skin;
        if (d.max_rel2 > half_skin * half_skin) need_rebuild_ = true;
        if (d.max_wall2 > half_skin * half_skin) need_wall_slots_ = true;
        if (p_.size() > 0) shift_ = (d.disp_lo + d.disp_hi) * 0.5;
        // Deleting at once would rebuild every step while the flow drains; a particle past the
        // outlet is in free flight beyond the flume, so deferring its deletion changes nothing.
        if (d.leaving > 0 &&
            (steps_since_build_ >= 200 || d.leaving * 100 > static_cast<long long>(p_.size())))
            need_rebuild_ = true;
        if (moving_walls_) move_walls();
        double timed = seconds_since(t0);
        stats_.time_integrate += timed;
        const bool rebuilt = need_rebuild_;
        if (need_rebuild_) {
            rebuild();
        } else if (need_wall_slots_) {
            refresh_walls();
        }
        t0 = Clock::now();
        dispatch_forces();
        const auto t1 = Clock::now();
        stats_.time_force += std::chrono::duration<double>(t1 - t0).count();
        // The second half kick waits for the next step's kick_drift unless this is the last
        // step, the energy is checked now (it needs the full-step velocities) or a watchdog is
        // about to stop the run (it leaves the state complete).
        const bool check_now = watch_energy && (!energy_ref_set_ || steps_since_energy_check_ + 1 >=
                                                                        energy_check_every_);
        const bool stopping =
            cfg_.max_overlap_ratio > 0 && stats_.max_overlap_ratio > cfg_.max_overlap_ratio;
        kick_due = s + 1 < nsteps && !check_now && !stopping;
        if (!kick_due) half_kick(p_, cfg_.dt, cfg_.gravity, threads_now_);
        const double rest = seconds_since(t1);
        stats_.time_integrate += rest;
        timed += std::chrono::duration<double>(t1 - t0).count() + rest;
        guard_.step_done(timed, rebuilt);
        stats_.threads_used = threads_now_;
        time_ += cfg_.dt;
        ++steps_since_build_;
        stats_.steps++;
        stats_.particle_steps += static_cast<double>(p_.size());
        check_overlap();
        // E_0 at the end of the first step (or of the first after an edit), then every
        // energy_check_every_ steps.
        if (watch_energy &&
            (!energy_ref_set_ || ++steps_since_energy_check_ >= energy_check_every_)) {
            steps_since_energy_check_ = 0;
            check_energy();
        }
    }
}

}  // namespace bb::engine
