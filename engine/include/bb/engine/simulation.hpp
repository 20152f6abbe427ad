#pragma once
// The DEM simulation (engine/README.md): particles, walls, boundaries, neighbour search and the
// integrator, put together. One step is
//     kick_drift (integrator.hpp) -> move walls -> [neighbour build] -> forces (force_loop.hpp)
//     -> half_kick -> watchdogs,
// where the neighbour build (when a particle or a moving wall has gone half the skin, or the
// scene changed) deletes the particles past the outlet (boundaries.hpp), wraps the periodic
// direction, sorts the particles by cell, rebuilds the half list with its springs
// (neighbor_list.hpp) and the wall-contact slots.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "bb/engine/boundaries.hpp"
#include "bb/engine/energy_ledger.hpp"
#include "bb/engine/force_loop.hpp"
#include "bb/engine/materials.hpp"
#include "bb/engine/neighbor_list.hpp"
#include "bb/engine/particles.hpp"
#include "bb/engine/thread_guard.hpp"
#include "bb/engine/vec3.hpp"
#include "bb/engine/walls.hpp"

namespace bb::engine {

struct SimulationConfig {
    double dt = 1e-6;
    Vec3 gravity{0, 0, -9.81};
    double skin = 1e-3;  // Verlet skin (m), absolute
    bool periodic_y = false;
    double y_lo = -0.15, y_hi = 0.15;
    bool outlet = false;
    double outlet_x = 0;  // particles with x > outlet_x are deleted (energy booked as E_r)
    bool ledger = false;  // book dissipated energy by contact class and mechanism
    Vec3 datum{0, 0, 0};  // potential energy datum: E_p = Σ m (−g)·(x − datum)
    // Δt above max_dt_over_rayleigh · T_R is refused unless force_dt is set.
    double max_dt_over_rayleigh = 1.0;
    bool force_dt = false;
    // Watchdogs. Each stops the run with a bb::UserError naming the cause, the value, the limit,
    // t and the likely remedy, prefixed with `label` (e.g. the case name) when it is not empty;
    // so are the Δt refusal above and the non-finite-state check (always on).
    std::string label;
    // Any contact's overlap δ / min(R_i, R_j) above this, checked after every force
    // evaluation (0 disables).
    double max_overlap_ratio = 0.3;
    // With the ledger on: E_k + E_p + E_d + E_r + E_s above E_0 + max_energy_growth · |E_0|,
    // where E_0 is that total at the end of the first step (taken again at the first step after
    // particles are added, gravity or the datum change, or invalidate()). The contacts can only
    // dissipate, so growth is numerical (0 disables; so does E_0 = 0). Checked once every
    // energy_check_interval of simulated time (at least every step; one O(N) pass per check).
    // Mid-contact the ledger's total runs ahead of E_0 by O(Δt): where one contact carries all
    // the energy (a single impact) it reads up to 5 % high at Δt = 0.24 T_R, e = 0.5, and 12 %
    // at e = 0.1 (22 % and 59 % at Δt = T_R); in a flow the contacts hold a small share of it.
    double max_energy_growth = 0.10;
    double energy_check_interval = 1e-3;  // s
    int threads = 0;                      // 0: OpenMP default
    // Scenes with fewer particles run on one thread (results are identical either way).
    int parallel_min_particles = 2048;
    // `threads` is the most a step uses: the guard (thread_guard.hpp) times one thread against
    // all now and then and runs on the faster (results are identical either way). Off: always
    // `threads`.
    bool adaptive_threads = true;
};

struct RunStats {
    long long steps = 0;
    double particle_steps = 0;
    long long rebuilds = 0;        // neighbour builds
    long long wall_refreshes = 0;  // wall-slot refreshes between them
    double time_force = 0, time_neighbor = 0, time_integrate = 0;  // seconds
    double max_overlap_ratio = 0;  // max δ / min(R_i, R_j) over the run
    double halo_fraction = 0;      // share of pair contributions buffered across chunks (last step)
    long long pairs_in_list = 0, contacts = 0;
    int threads_used = 1;  // threads of the last step
};

class Simulation {
  public:
    Simulation(MaterialTable materials, SimulationConfig config);

    // Particles and walls. Indices returned by add_particle are slots at the time of adding
    // only (slots are reordered later); use the returned id.
    int64_t add_particle(const Vec3& pos, double radius, int material, int species = 0,
                         const Vec3& vel = {}, const Vec3& omega = {});
    int add_plane(const Vec3& point, const Vec3& normal, int material, const std::string& tag);
    int add_box(const Vec3& lo, const Vec3& hi, int material, const std::string& tag);
    // A wall added to a running simulation out of every particle's reach (farther than its
    // radius plus the skin from where each was at the last wall-slot refresh) leaves the run
    // bitwise as if the wall had been there from the start; within reach, the wall slots are
    // refreshed before the next force evaluation.
    void remove_wall(int wall);
    // The pair list or the wall slots will be rebuilt before the next force evaluation.
    bool wall_slots_pending() const { return need_rebuild_ || need_wall_slots_; }
    // The wall (plane or box) translates rigidly at v from the next step on (v = 0 stops it):
    // its point, corners and torque reference move by v Δt per step, its contacts see v as the
    // partner's velocity, and the ledger books the work it does (EnergyLedger::wall_work). The
    // neighbour data are rebuilt when a wall has moved more than half the skin since the last
    // build (a plane: along its normal).
    void set_wall_velocity(int wall, const Vec3& v);
    void set_gravity(const Vec3& g) {
        cfg_.gravity = g;
        energy_ref_set_ = false;
    }
    void set_periodic_y(bool on, double y_lo, double y_hi);
    void set_outlet(bool on, double x) {
        cfg_.outlet = on;
        cfg_.outlet_x = x;
    }
    void set_threads(int t) { cfg_.threads = t; }
    void set_datum(const Vec3& d) {
        cfg_.datum = d;
        energy_ref_set_ = false;
    }
    // Prefix of every watchdog message (SimulationConfig::label).
    void set_label(const std::string& label) { cfg_.label = label; }

    // Advances n steps. The first call checks Δt against the Rayleigh time; every step runs the
    // watchdogs of SimulationConfig (bb::UserError when one fires).
    void step(long long n = 1);

    double time() const { return time_; }
    double dt() const { return cfg_.dt; }
    const SimulationConfig& config() const { return cfg_; }
    const MaterialTable& materials() const { return mats_; }
    const Particles& particles() const { return p_; }
    // Particle positions may stray past the periodic bounds by up to half the skin between
    // rebuilds; this wraps one into [y_lo, y_hi).
    Vec3 wrapped(const Vec3& x) const;
    const std::vector<Wall>& walls() const { return walls_; }
    const WallLoad& wall_load(int wall) const { return loads_.at(static_cast<size_t>(wall)); }
    // Every particle-wall contact of the last force evaluation, in particle-slot order:
    // fn(particle slot, wall index, force on the wall from that particle). Probes read
    // per-contact loads (split by particle speed or species, say) through this view.
    template <class Fn>
    void for_each_wall_contact(Fn&& fn) const {
        constexpr auto slots = static_cast<size_t>(kWallSlots);
        for (size_t i = 0; i < p_.size(); ++i)
            for (size_t s = 0; s < slots; ++s)
                if (const int32_t w = p_.wall_id[i * slots + s]; w >= 0)
                    fn(i, static_cast<int>(w), p_.wall_force[i * slots + s]);
    }
    const EnergyLedger& ledger() const { return ledger_; }
    const RunStats& stats() const { return stats_; }
    RunStats& stats_mut() { return stats_; }

    // The rest level of every particle slot after the last step (a read-only census for
    // measuring how much of a run is at rest; it changes nothing): the largest of |v| and
    // |ω| R over the particle and every particle it touches (overlap > 0 at the current
    // positions), +inf when it touches a moving wall. A sphere whose level is below a speed v
    // is at rest with all of its contacts static up to v. Before the first step (no pair list
    // yet) only the particle's own |v| and |ω| R count.
    void rest_levels(std::vector<double>& out) const;

    double kinetic_energy() const;    // translational + rotational
    double potential_energy() const;  // Σ m (−g)·(x − datum)
    double min_rayleigh_time() const;
    double dt_over_rayleigh() const { return cfg_.dt / min_rayleigh_time(); }
    // Outlet deletions since the last call.
    std::vector<RemovedParticle> take_removed();
    // Forces a neighbour-list rebuild at the next step (e.g. after editing particle state) and
    // takes the energy watchdog's E_0 again at the next step.
    void invalidate() {
        need_rebuild_ = true;
        energy_ref_set_ = false;
    }
    // Checkpoints (engine/README.md, "Checkpoints"): everything that determines the future of
    // the run — materials, the physical configuration, particles (every array, ids, springs),
    // walls, the neighbour list with its springs and build positions, time, step counters,
    // ledger, stats, the energy watchdog's reference and the rebuild schedule — as bytes or a
    // file. restore_state() replaces this Simulation's state with a saved one; it keeps this
    // Simulation's label, thread settings and watchdog limits. Continuing a restored run is
    // bitwise identical to continuing the saved one, walls added after the restore included.
    // A state that is not one (truncated, corrupt, another version) is a bb::UserError.
    std::string save_state() const;
    void restore_state(std::string_view bytes);
    void save_state_file(const std::string& path) const;  // atomically (temporary + rename)
    void restore_state_file(const std::string& path);

    // Direct access for scene set-up (e.g. to zero velocities after settling). Call invalidate()
    // after changing positions or velocities.
    Particles& particles_mut() { return p_; }

  private:
    friend struct StateAccess;  // checkpoints (checkpoint.cpp)
    void dispatch_forces();
    void rebuild();
    // Steps of rebuild(): the particles that stay, wrapped, with their bounding box.
    std::vector<int32_t> keep_and_wrap(Vec3& lo, Vec3& hi, double& rmax);
    void move_walls();
    void refresh_walls();     // wall slots only (and the periodic wrap)
    void note_wall_motion();  // sets moving_walls_
    PeriodicY periodic() const { return {cfg_.periodic_y, cfg_.y_lo, cfg_.y_hi}; }
    // Watchdogs (watchdogs.cpp).
    void check_dt();
    double watched_energy() const;  // E_k + E_p + E_d + E_r + E_s − W (ledger on)
    void check_overlap() const;
    [[noreturn]] void throw_non_finite(const char* what) const;
    void check_energy();
    std::string watchdog_prefix() const;
    int thread_count() const;  // the most a step of this scene may use
    int threads_now_ = 1;      // what this step uses (the guard's choice)
    int add_wall(Wall w, int material, const std::string& tag);
    bool within_reach_at_last_refresh(const Wall& w) const;

    MaterialTable mats_;
    SimulationConfig cfg_;
    Particles p_;
    std::vector<Wall> walls_;
    std::vector<WallLoad> loads_;
    EnergyLedger ledger_;
    RunStats stats_;
    double time_ = 0;
    int64_t next_id_ = 0;
    bool need_rebuild_ = true;
    bool need_wall_slots_ = false;  // the wall slots need refreshing (the pair list does not)
    Vec3 shift_;                    // the skin check's common displacement u (integrator.hpp)
    bool dt_checked_ = false;
    bool energy_ref_set_ = false;
    double energy_ref_ = 0;  // E_0 of the energy watchdog
    long long energy_check_every_ = 1, steps_since_energy_check_ = 0;
    bool rolling_ = false;
    bool moving_walls_ = false;  // any active wall with a velocity
    double max_radius_ = 0;
    long long steps_since_build_ = 0;

    CellGrid grid_;
    NeighborList list_;
    ForceLoop forces_;
    ThreadGuard guard_;
    std::vector<RemovedParticle> removed_;
};

}  // namespace bb::engine
