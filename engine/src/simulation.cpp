#include "bb/engine/simulation.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

#include "bb/engine/contact.hpp"
#include "io/error.hpp"

namespace bb::engine {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}
}  // namespace

double EnergyLedger::dissipated_total() const {
    double s = 0;
    for (size_t c = 0; c < normal.size(); ++c) s += dissipated(c);
    return s;
}

Simulation::Simulation(MaterialTable materials, SimulationConfig config)
    : mats_(std::move(materials)), cfg_(config) {
    if (!(cfg_.dt > 0)) throw UserError("time step must be > 0");
    if (!(cfg_.skin > 0)) throw UserError("neighbour skin must be > 0");
    if (!(cfg_.max_overlap_ratio >= 0)) throw UserError("max_overlap_ratio must be >= 0");
    if (!(cfg_.max_energy_growth >= 0)) throw UserError("max_energy_growth must be >= 0");
    if (!(cfg_.energy_check_interval > 0)) throw UserError("energy_check_interval must be > 0");
    energy_check_every_ =
        std::max(1LL, static_cast<long long>(cfg_.energy_check_interval / cfg_.dt + 0.5));
    ledger_.class_names = {"particle-particle"};
    ledger_.normal.assign(1, 0.0);
    ledger_.tangential.assign(1, 0.0);
    ledger_.rolling.assign(1, 0.0);
    scratch_.resize(kChunks);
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
    max_radius_ = std::max(max_radius_, radius);
    need_rebuild_ = true;
    dt_checked_ = false;
    energy_ref_set_ = false;
    return next_id_++;
}

int Simulation::ledger_class_for(const std::string& tag) {
    for (size_t c = 1; c < ledger_.class_names.size(); ++c)
        if (ledger_.class_names[c] == tag) return static_cast<int>(c);
    ledger_.class_names.push_back(tag);
    ledger_.normal.push_back(0);
    ledger_.tangential.push_back(0);
    ledger_.rolling.push_back(0);
    return static_cast<int>(ledger_.class_names.size() - 1);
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
    w.ledger_class = ledger_class_for(tag);
    walls_.push_back(w);
    loads_.emplace_back();
    need_rebuild_ = true;
    return static_cast<int>(walls_.size() - 1);
}

void Simulation::remove_wall(int wall) {
    walls_.at(static_cast<size_t>(wall)).active = false;
    loads_[static_cast<size_t>(wall)] = WallLoad{};
    // Drop the contacts now so that no force from a removed wall is ever applied.
    for (size_t k = 0; k < p_.wall_id.size(); ++k)
        if (p_.wall_id[k] == wall) {
            p_.wall_id[k] = -1;
            p_.wall_xi[k] = Vec3{};
            p_.wall_force[k] = Vec3{};
        }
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
        // A particle may move half the skin before a rebuild and the wall the other half: a
        // contact that can start before the next build is then always in a wall slot.
        if (w.moved_distance() > half_skin) need_rebuild_ = true;
    }
}

Vec3 Simulation::wrapped(const Vec3& x) const {
    if (!cfg_.periodic_y) return x;
    const double L = cfg_.y_hi - cfg_.y_lo;
    Vec3 w = x;
    w.y -= L * std::floor((w.y - cfg_.y_lo) / L);
    return w;
}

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

std::string Simulation::watchdog_prefix() const {
    return cfg_.label.empty() ? std::string() : cfg_.label + ": ";
}

void Simulation::check_dt() {
    dt_checked_ = true;
    if (p_.size() == 0) return;
    const double tr = min_rayleigh_time();
    const double ratio = cfg_.dt / tr;
    if (ratio > cfg_.max_dt_over_rayleigh && !cfg_.force_dt) {
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "time step %.3g s is %.2f x the Rayleigh time T_R = %.3g s of the smallest "
                      "particle (limit %.2f); use a smaller dt or force it",
                      cfg_.dt, ratio, tr, cfg_.max_dt_over_rayleigh);
        throw UserError(watchdog_prefix() + buf);
    }
}

// ---------------------------------------------------------------------------------------------
// Watchdogs (SimulationConfig): numerical trouble stops the run, naming its cause.
double Simulation::watched_energy() const {
    return kinetic_energy() + potential_energy() + ledger_.dissipated_total() + ledger_.removed() +
           ledger_.elastic - ledger_.wall_work;
}

void Simulation::throw_non_finite(const char* what) const {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "non-finite particle %s (NaN or inf) at t = %.6g s: a numerical instability "
                  "(time step too large? dt/T_R = %.3g%s) or a non-finite initial state",
                  what, time_, dt_over_rayleigh(), cfg_.force_dt ? ", forced" : "");
    throw UserError(watchdog_prefix() + buf);
}

void Simulation::check_overlap() const {
    const double ov = stats_.max_overlap_ratio;
    if (cfg_.max_overlap_ratio > 0 && ov > cfg_.max_overlap_ratio) {
        char buf[320];
        std::snprintf(buf, sizeof buf,
                      "overlap reached %.6g of a radius at t = %.6g s (limit %.3g): the contact "
                      "stiffness is too low or the time step too large (dt/T_R = %.3g); stiffen "
                      "the material or shorten dt",
                      ov, time_, cfg_.max_overlap_ratio, dt_over_rayleigh());
        throw UserError(watchdog_prefix() + buf);
    }
}

void Simulation::check_energy() {
    const double e = watched_energy();
    if (!energy_ref_set_) {
        energy_ref_ = e;
        energy_ref_set_ = true;
        return;
    }
    if (energy_ref_ != 0 && e > energy_ref_ + cfg_.max_energy_growth * std::fabs(energy_ref_)) {
        char buf[400];
        std::snprintf(buf, sizeof buf,
                      "energy grew by %.3g |E_0| (limit %.3g; E_0 = %.4g J, now %.4g J: E_k + E_p "
                      "+ E_d + E_r + E_s) at t = %.6g s in a system that can only lose it: the "
                      "time step is too large (dt/T_R = %.3g%s); use a smaller dt",
                      (e - energy_ref_) / std::fabs(energy_ref_), cfg_.max_energy_growth,
                      energy_ref_, e, time_, dt_over_rayleigh(), cfg_.force_dt ? ", forced" : "");
        throw UserError(watchdog_prefix() + buf);
    }
}

int Simulation::thread_count() const {
    // Below a few thousand particles a step is too short to pay for waking threads (and on a
    // machine with other work, an OpenMP barrier can cost a scheduler slice): run serially.
    // Chunking does not depend on this, so results stay identical either way.
    if (p_.size() < static_cast<size_t>(cfg_.parallel_min_particles)) return 1;
    return cfg_.threads > 0 ? cfg_.threads : omp_get_max_threads();
}

// ---------------------------------------------------------------------------------------------
// Neighbour list: remove leaving particles, wrap, sort by cell, build the half list, carry the
// contact history over, rebuild the wall-contact slots.
void Simulation::rebuild() {
    const auto t0 = Clock::now();
    const size_t n_old = p_.size();
    const double L = cfg_.y_hi - cfg_.y_lo;

    // 1. Outlet deletions, booked as E_r.
    std::vector<int32_t> keep;
    keep.reserve(n_old);
    for (size_t i = 0; i < n_old; ++i) {
        if (p_.leaving[i]) {
            RemovedParticle r;
            r.id = p_.id[i];
            r.species = p_.species[i];
            r.mass = p_.mass[i];
            // Rebuilds run between the drift and the second half kick: complete the particle's
            // velocity to the full step (with the last forces) before booking its energy.
            const double h = 0.5 * cfg_.dt;
            const Vec3 v = p_.vel[i] + (p_.force[i] * p_.inv_mass[i] + cfg_.gravity) * h;
            const Vec3 w = p_.omega[i] + p_.torque[i] * (p_.inv_inertia[i] * h);
            r.kinetic = 0.5 * p_.mass[i] * dot(v, v) + 0.5 / p_.inv_inertia[i] * dot(w, w);
            r.potential = -p_.mass[i] * dot(cfg_.gravity, p_.pos[i] - cfg_.datum);
            r.pos = p_.pos[i];
            r.vel = v;
            ledger_.removed_kinetic += r.kinetic;
            ledger_.removed_potential += r.potential;
            ledger_.removed_mass += r.mass;
            ledger_.removed_count += 1;
            removed_.push_back(r);
        } else {
            keep.push_back(static_cast<int32_t>(i));
        }
    }

    // 2. Wrap into the periodic cell; bounding box.
    if (cfg_.periodic_y)
        for (int32_t i : keep)
            p_.pos[static_cast<size_t>(i)] = wrapped(p_.pos[static_cast<size_t>(i)]);
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    double rmax = 0;
    for (int32_t i : keep) {
        const Vec3& x = p_.pos[static_cast<size_t>(i)];
        if (!(std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z)))
            throw_non_finite("position");
        lo = {std::min(lo.x, x.x), std::min(lo.y, x.y), std::min(lo.z, x.z)};
        hi = {std::max(hi.x, x.x), std::max(hi.y, x.y), std::max(hi.z, x.z)};
        rmax = std::max(rmax, p_.radius[static_cast<size_t>(i)]);
    }
    max_radius_ = rmax;
    const size_t n = keep.size();

    // 3. Cell grid: edge >= the largest pair cutoff; capped in count for sparse, spread-out sets.
    double h = 2 * rmax + cfg_.skin;
    long nx = 1, ny = 1, nz = 1;
    double hy = h;
    auto dims = [&]() {
        nx = n ? static_cast<long>((hi.x - lo.x) / h) + 1 : 1;
        nz = n ? static_cast<long>((hi.z - lo.z) / h) + 1 : 1;
        if (cfg_.periodic_y) {
            ny = static_cast<long>(L / h);
            if (ny < 3) ny = 1;
            hy = L / static_cast<double>(ny);
        } else {
            ny = n ? static_cast<long>((hi.y - lo.y) / h) + 1 : 1;
            hy = h;
        }
    };
    dims();
    const double cap = 4.0 * static_cast<double>(n) + 1024;
    while (static_cast<double>(nx) * ny * nz > cap) {
        h *= 1.25;
        dims();
    }
    const double ylo = cfg_.periodic_y ? cfg_.y_lo : lo.y;
    auto cell_of = [&](const Vec3& x) {
        long ix = std::clamp(static_cast<long>((x.x - lo.x) / h), 0L, nx - 1);
        long iy = std::clamp(static_cast<long>((x.y - ylo) / hy), 0L, ny - 1);
        long iz = std::clamp(static_cast<long>((x.z - lo.z) / h), 0L, nz - 1);
        return (ix * ny + iy) * nz + iz;
    };
    const size_t ncell = static_cast<size_t>(nx * ny * nz);
    std::vector<int64_t> cell_start(ncell + 1, 0);
    std::vector<int64_t> cell(n);
    for (size_t k = 0; k < n; ++k) {
        cell[k] = cell_of(p_.pos[static_cast<size_t>(keep[k])]);
        cell_start[static_cast<size_t>(cell[k]) + 1]++;
    }
    for (size_t c = 0; c < ncell; ++c) cell_start[c + 1] += cell_start[c];
    std::vector<int32_t> perm(n);  // new slot -> old slot
    {
        std::vector<int64_t> fill(cell_start.begin(), cell_start.end() - 1);
        for (size_t k = 0; k < n; ++k)
            perm[static_cast<size_t>(fill[static_cast<size_t>(cell[k])]++)] = keep[k];
    }

    // 4. Reorder particles; keep the old list for the history carry-over.
    std::vector<int64_t> old_start = std::move(row_start_);
    std::vector<int32_t> old_nbr = std::move(nbr_);
    std::vector<Vec3> old_xi = std::move(xi_);
    const size_t old_rows = old_start.empty() ? 0 : old_start.size() - 1;
    p_.permute(perm);
    std::fill(p_.leaving.begin(), p_.leaving.end(), 0);

    for (int c = 0; c <= kChunks; ++c)
        chunk_begin_[static_cast<size_t>(c)] = n * static_cast<size_t>(c) / kChunks;

    const int nthreads = thread_count();
    const Vec3* pos = p_.pos.data();
    const double* rad = p_.radius.data();
    const double skin = cfg_.skin;
    const bool periodic = cfg_.periodic_y;
    const double invL = periodic ? 1.0 / L : 0.0;

    // Visit the neighbour candidates j > i of new slot i.
    auto for_candidates = [&](size_t i, auto&& emit) {
        const Vec3 xi = pos[i];
        const long c = cell_of(xi);
        const long iz0 = c % nz, iy0 = (c / nz) % ny, ix0 = c / (nz * ny);
        const long dy_lo = ny == 1 ? 0 : -1, dy_hi = ny == 1 ? 0 : 1;
        for (long dx = -1; dx <= 1; ++dx) {
            const long ix = ix0 + dx;
            if (ix < 0 || ix >= nx) continue;
            for (long dy = dy_lo; dy <= dy_hi; ++dy) {
                long iy = iy0 + dy;
                if (periodic) {
                    iy = (iy + ny) % ny;
                } else if (iy < 0 || iy >= ny) {
                    continue;
                }
                for (long dz = -1; dz <= 1; ++dz) {
                    const long iz = iz0 + dz;
                    if (iz < 0 || iz >= nz) continue;
                    const size_t cc = static_cast<size_t>((ix * ny + iy) * nz + iz);
                    for (int64_t j = std::max<int64_t>(cell_start[cc], static_cast<int64_t>(i) + 1);
                         j < cell_start[cc + 1]; ++j) {
                        Vec3 d = xi - pos[j];
                        if (periodic) d.y -= L * std::nearbyint(d.y * invL);
                        const double cut = rad[i] + rad[j] + skin;
                        if (dot(d, d) < cut * cut) emit(static_cast<int32_t>(j));
                    }
                }
            }
        }
    };

    // 5. Half list, two passes (count, fill).
    row_start_.assign(n + 1, 0);
#pragma omp parallel for schedule(static) num_threads(nthreads) if (nthreads > 1)
    for (size_t i = 0; i < n; ++i) {
        int64_t cnt = 0;
        for_candidates(i, [&](int32_t) { ++cnt; });
        row_start_[i + 1] = cnt;
    }
    for (size_t i = 0; i < n; ++i) row_start_[i + 1] += row_start_[i];
    nbr_.assign(static_cast<size_t>(row_start_[n]), 0);
    xi_.assign(static_cast<size_t>(row_start_[n]), Vec3{});
#pragma omp parallel for schedule(static) num_threads(nthreads) if (nthreads > 1)
    for (size_t i = 0; i < n; ++i) {
        int64_t k = row_start_[i];
        for_candidates(i, [&](int32_t j) { nbr_[static_cast<size_t>(k++)] = j; });
        // Carry the tangential springs over (looked up by old slots; the pair may have been
        // stored in the partner's row, from its side: then the spring changes sign).
        const size_t oi = static_cast<size_t>(perm[i]);
        for (int64_t kk = row_start_[i]; kk < row_start_[i + 1]; ++kk) {
            const size_t oj =
                static_cast<size_t>(perm[static_cast<size_t>(nbr_[static_cast<size_t>(kk)])]);
            bool found = false;
            if (oi < old_rows)
                for (int64_t q = old_start[oi]; q < old_start[oi + 1]; ++q)
                    if (static_cast<size_t>(old_nbr[static_cast<size_t>(q)]) == oj) {
                        xi_[static_cast<size_t>(kk)] = old_xi[static_cast<size_t>(q)];
                        found = true;
                        break;
                    }
            if (!found && oj < old_rows)
                for (int64_t q = old_start[oj]; q < old_start[oj + 1]; ++q)
                    if (static_cast<size_t>(old_nbr[static_cast<size_t>(q)]) == oi) {
                        xi_[static_cast<size_t>(kk)] = -old_xi[static_cast<size_t>(q)];
                        break;
                    }
        }
    }

    // 6. Wall-contact slots: walls within reach, keeping the springs of walls still in reach.
    int overflow = 0;
#pragma omp parallel for schedule(static) num_threads(nthreads) if (nthreads > 1) reduction(+ : overflow)
    for (size_t i = 0; i < n; ++i) {
        int32_t ids[kWallSlots];
        Vec3 xs[kWallSlots];
        int m = 0;
        for (size_t w = 0; w < walls_.size(); ++w) {
            if (!walls_[w].active) continue;
            double dist;
            Vec3 nn;
            if (!wall_gap(walls_[w], pos[i], rad[i] + skin, dist, nn)) continue;
            if (m == kWallSlots) {
                ++overflow;
                break;
            }
            Vec3 keepxi{};
            for (int s = 0; s < kWallSlots; ++s)
                if (p_.wall_id[i * kWallSlots + static_cast<size_t>(s)] == static_cast<int32_t>(w))
                    keepxi = p_.wall_xi[i * kWallSlots + static_cast<size_t>(s)];
            ids[m] = static_cast<int32_t>(w);
            xs[m] = keepxi;
            ++m;
        }
        for (int s = 0; s < kWallSlots; ++s) {
            const size_t k = i * kWallSlots + static_cast<size_t>(s);
            p_.wall_id[k] = s < m ? ids[s] : -1;
            p_.wall_xi[k] = s < m ? xs[s] : Vec3{};
            p_.wall_force[k] = Vec3{};
        }
    }
    if (overflow)
        throw UserError("a particle is within reach of more than " + std::to_string(kWallSlots) +
                        " walls at once; walls overlap too much");

    std::copy(p_.pos.begin(), p_.pos.end(), p_.pos_at_build.begin());
    for (Wall& w : walls_) w.moved = Vec3{};
    stats_.rebuilds++;
    stats_.pairs_in_list = static_cast<long long>(nbr_.size());
    need_rebuild_ = false;
    steps_since_build_ = 0;
    stats_.time_neighbor += seconds_since(t0);
}

// ---------------------------------------------------------------------------------------------
// Forces. One loop for every scene; the rolling term and the energy ledger are compiled in only
// where the scene uses them.
template <bool Periodic, bool Rolling, bool Ledger>
void Simulation::compute_forces() {
    const size_t ncls = ledger_.class_names.size();
    const size_t nwalls = walls_.size();
    const double dt = cfg_.dt;
    const double L = cfg_.y_hi - cfg_.y_lo;
    const double halfL = 0.5 * L;
    const int nthreads = thread_count();

    // Restrict-qualified views: the kernel's stores never alias its loads, and saying so lets
    // the compiler keep particle i's state in registers across the pair loop.
    Vec3* __restrict F = p_.force.data();
    Vec3* __restrict T = p_.torque.data();
    const Vec3* __restrict X = p_.pos.data();
    const Vec3* __restrict V = p_.vel.data();
    const Vec3* __restrict W = p_.omega.data();
    const Vec3* __restrict WH = p_.omega_hat.data();
    const double* __restrict R = p_.radius.data();
    const double* __restrict IR = p_.inv_radius.data();
    const double* __restrict IM = p_.inv_mass.data();
    const double* __restrict M = p_.mass.data();
    const double* __restrict II = p_.inv_inertia.data();
    const int32_t* __restrict MAT = p_.material.data();
    const int64_t* __restrict RS = row_start_.data();
    const int32_t* __restrict NB = nbr_.data();
    Vec3* __restrict XI = xi_.data();
    const int32_t* __restrict WID = p_.wall_id.data();
    Vec3* __restrict WXI = p_.wall_xi.data();
    Vec3* __restrict WF = p_.wall_force.data();
    const Wall* __restrict WALLS = walls_.data();
    const MaterialTable& mats = mats_;

#pragma omp parallel for schedule(dynamic, 1) num_threads(nthreads) if (nthreads > 1)
    for (int c = 0; c < kChunks; ++c) {
        ChunkScratch& S = scratch_[static_cast<size_t>(c)];
        S.halo.clear();
        S.loads.assign(nwalls, WallLoad{});
        if constexpr (Ledger) {
            S.diss_n.assign(ncls, 0.0);
            S.diss_t.assign(ncls, 0.0);
            S.diss_r.assign(ncls, 0.0);
            S.elastic = 0;
        }
        double max_ov = 0;
        long long contacts = 0;
        const size_t a = chunk_begin_[static_cast<size_t>(c)];
        const size_t b = chunk_begin_[static_cast<size_t>(c) + 1];
        for (size_t i = a; i < b; ++i) {
            F[i] = Vec3{};
            T[i] = Vec3{};
        }
        StepDissipation pp_diss;
        double pp_roll = 0, elastic = 0, wall_work = 0;
        for (size_t i = a; i < b; ++i) {
            const Vec3 xi = X[i], vi = V[i], wi = W[i];
            const double ri = R[i], iri = IR[i], imi = IM[i];
            const int mi = MAT[i];
            Vec3 fi{}, ti{};
            for (int64_t k = RS[i]; k < RS[i + 1]; ++k) {
                const size_t j = static_cast<size_t>(NB[k]);
                Vec3 d = xi - X[j];
                if constexpr (Periodic) {
                    // Minimum image; positions stray at most half a skin out of the cell.
                    if (d.y > halfL) {
                        d.y -= L;
                    } else if (d.y < -halfL) {
                        d.y += L;
                    }
                }
                const double r2 = dot(d, d);
                const double rs = ri + R[j];
                if (r2 >= rs * rs) {
                    XI[k] = Vec3{};
                    continue;
                }
                ++contacts;
                const double r = std::sqrt(r2);
                const Vec3 nn = d * (1.0 / r);
                const double delta = rs - r;
                // R* = 1/(1/R_i + 1/R_j), m* = 1/(1/m_i + 1/m_j), with one division.
                const double sr = iri + IR[j], sm = imi + IM[j];
                const double inv = 1.0 / (sr * sm);
                const double rstar = sm * inv, mstar = sr * inv;
                const double li = ri - 0.5 * delta, lj = R[j] - 0.5 * delta;
                const Vec3 vrel = vi - V[j] - cross(li * wi + lj * W[j], nn);
                const PairConstants& P = mats.pair(mi, MAT[j]);
                const ContactForce cf = hertz_mindlin<Ledger>(P, nn, delta, rstar, mstar, vrel,
                                                              XI[k], dt, &pp_diss, &elastic);
                const Vec3 nxt = cross(nn, cf.tangential);
                Vec3 tqi = -li * nxt, tqj = -lj * nxt;
                if constexpr (Rolling) {
                    if (P.rolling_friction > 0) {
                        const Vec3 ri_t = rolling_torque(P.rolling_friction, cf.fn, li, WH[i],
                                                         dot(WH[i], wi), 1.0 / II[i], dt);
                        const Vec3 rj_t = rolling_torque(P.rolling_friction, cf.fn, lj, WH[j],
                                                         dot(WH[j], W[j]), 1.0 / II[j], dt);
                        tqi += ri_t;
                        tqj += rj_t;
                        if constexpr (Ledger) pp_roll -= (dot(ri_t, wi) + dot(rj_t, W[j])) * dt;
                    }
                }
                max_ov = std::max(max_ov, delta * std::max(iri, IR[j]));
                fi += cf.force;
                ti += tqi;
                if (j < b) {
                    F[j] -= cf.force;
                    T[j] += tqj;
                } else {
                    S.halo.push_back({static_cast<int32_t>(j), -cf.force, tqj});
                }
            }
            // Walls.
            for (int s = 0; s < kWallSlots; ++s) {
                const size_t slot = i * kWallSlots + static_cast<size_t>(s);
                const int32_t w = WID[slot];
                if (w < 0) continue;
                const Wall& wall = WALLS[w];
                double dist;
                Vec3 nn;
                if (!wall_gap(wall, xi, ri, dist, nn)) {
                    WXI[slot] = Vec3{};
                    WF[slot] = Vec3{};
                    continue;
                }
                ++contacts;
                const double delta = ri - dist;
                const double li = ri - 0.5 * delta;
                // A moving wall's surface point moves at its velocity (rigid translation).
                const Vec3 vrel = vi - wall.velocity - cross(li * wi, nn);
                const PairConstants& P = mats.pair(mi, wall.material);
                StepDissipation wd;
                double wel = 0;
                const ContactForce cf =
                    hertz_mindlin<Ledger>(P, nn, delta, ri, M[i], vrel, WXI[slot], dt, &wd, &wel);
                Vec3 tq = -li * cross(nn, cf.tangential);
                if constexpr (Rolling) {
                    if (P.rolling_friction > 0) {
                        const Vec3 rt = rolling_torque(P.rolling_friction, cf.fn, li, WH[i],
                                                       dot(WH[i], wi), 1.0 / II[i], dt);
                        tq += rt;
                        if constexpr (Ledger)
                            S.diss_r[static_cast<size_t>(wall.ledger_class)] -= dot(rt, wi) * dt;
                    }
                }
                if constexpr (Ledger) {
                    // Power of the wall's force on the particle at the wall's velocity.
                    wall_work += dot(cf.force, wall.velocity) * dt;
                    S.diss_n[static_cast<size_t>(wall.ledger_class)] += wd.normal;
                    S.diss_t[static_cast<size_t>(wall.ledger_class)] += wd.tangential;
                    elastic += wel;
                }
                max_ov = std::max(max_ov, delta * iri);
                fi += cf.force;
                ti += tq;
                WF[slot] = -cf.force;
                WallLoad& ld = S.loads[static_cast<size_t>(w)];
                ld.force -= cf.force;
                ld.torque += cross(xi - li * nn - wall.ref, -cf.force);
            }
            F[i] += fi;
            T[i] += ti;
        }
        if constexpr (Ledger) {
            S.diss_n[0] += pp_diss.normal;
            S.diss_t[0] += pp_diss.tangential;
            S.diss_r[0] += pp_roll;
            S.elastic = elastic;
            S.wall_work = wall_work;
        }
        S.max_overlap = max_ov;
        S.contacts = contacts;
    }

    // Cross-chunk contributions and reductions, always in chunk order (thread-count independent).
    size_t halo = 0;
    long long contacts = 0;
    for (auto& L2 : loads_) L2 = WallLoad{};
    double elastic = 0;
    for (int c = 0; c < kChunks; ++c) {
        const ChunkScratch& S = scratch_[static_cast<size_t>(c)];
        for (const Halo& hh : S.halo) {
            F[hh.j] += hh.f;
            T[hh.j] += hh.t;
        }
        halo += S.halo.size();
        contacts += S.contacts;
        for (size_t w = 0; w < nwalls; ++w) {
            loads_[w].force += S.loads[w].force;
            loads_[w].torque += S.loads[w].torque;
        }
        if constexpr (Ledger) {
            for (size_t k = 0; k < ncls; ++k) {
                ledger_.normal[k] += S.diss_n[k];
                ledger_.tangential[k] += S.diss_t[k];
                ledger_.rolling[k] += S.diss_r[k];
            }
            elastic += S.elastic;
            ledger_.wall_work += S.wall_work;
        }
        stats_.max_overlap_ratio = std::max(stats_.max_overlap_ratio, S.max_overlap);
    }
    if constexpr (Ledger) ledger_.elastic = elastic;
    stats_.contacts = contacts;
    stats_.halo_fraction =
        nbr_.empty() ? 0.0 : static_cast<double>(halo) / static_cast<double>(nbr_.size());
}

void Simulation::dispatch_forces() {
    const bool per = cfg_.periodic_y, led = cfg_.ledger, rol = rolling_;
    if (per) {
        if (rol) {
            led ? compute_forces<true, true, true>() : compute_forces<true, true, false>();
        } else {
            led ? compute_forces<true, false, true>() : compute_forces<true, false, false>();
        }
    } else {
        if (rol) {
            led ? compute_forces<false, true, true>() : compute_forces<false, true, false>();
        } else {
            led ? compute_forces<false, false, true>() : compute_forces<false, false, false>();
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Integrator.
void Simulation::half_kick() {
    const double h = 0.5 * cfg_.dt;
    const Vec3 g = cfg_.gravity;
    const size_t n = p_.size();
    const int nthreads = thread_count();
#pragma omp parallel for schedule(static) num_threads(nthreads) if (nthreads > 1)
    for (size_t i = 0; i < n; ++i) {
        p_.vel[i] += (p_.force[i] * p_.inv_mass[i] + g) * h;
        p_.omega[i] += p_.torque[i] * (p_.inv_inertia[i] * h);
    }
}

void Simulation::drift() {
    const double dt = cfg_.dt;
    const double h = 0.5 * dt;
    const Vec3 g = cfg_.gravity;
    const size_t n = p_.size();
    const int nthreads = thread_count();
    const bool outlet = cfg_.outlet;
    const double xout = cfg_.outlet_x;
    const bool rolling = rolling_;
    double maxd2 = 0;
    long long leaving = 0, bad = 0;
#pragma omp parallel for schedule(static) num_threads(nthreads) if (nthreads > 1) reduction(max : maxd2) \
    reduction(+ : leaving, bad)
    for (size_t i = 0; i < n; ++i) {
        Vec3 v = p_.vel[i] + (p_.force[i] * p_.inv_mass[i] + g) * h;
        Vec3 w = p_.omega[i] + p_.torque[i] * (p_.inv_inertia[i] * h);
        p_.vel[i] = v;
        p_.omega[i] = w;
        if (rolling) {
            const double wn = norm(w);
            p_.omega_hat[i] = wn > 0 ? w * (1.0 / wn) : Vec3{};
        }
        Vec3 x = p_.pos[i] + v * dt;
        p_.pos[i] = x;
        const Vec3 d = x - p_.pos_at_build[i];
        const double d2 = dot(d, d);
        if (!(d2 <= 1e300)) ++bad;  // NaN or inf
        maxd2 = std::max(maxd2, d2);
        if (outlet && x.x > xout) {
            p_.leaving[i] = 1;
            ++leaving;
        }
    }
    if (bad) throw_non_finite("state");
    const double half_skin = 0.5 * cfg_.skin;
    if (maxd2 > half_skin * half_skin) need_rebuild_ = true;
    // Deleting at once would rebuild every step while the flow drains; a particle past the
    // outlet is in free flight beyond the flume, so deferring its deletion changes nothing.
    if (leaving > 0 && (steps_since_build_ >= 200 || leaving * 100 > static_cast<long long>(n)))
        need_rebuild_ = true;
}

void Simulation::step(long long nsteps) {
    // Forces of the previous step drive the first half kick; before the first step they are
    // zero (a run starts without contact forces evaluated).
    if (!dt_checked_) check_dt();
    const bool watch_energy = cfg_.ledger && cfg_.max_energy_growth > 0;
    for (long long s = 0; s < nsteps; ++s) {
        auto t0 = Clock::now();
        drift();  // first half kick + drift
        if (moving_walls_) move_walls();
        stats_.time_integrate += seconds_since(t0);
        if (need_rebuild_) rebuild();
        t0 = Clock::now();
        dispatch_forces();
        const auto t1 = Clock::now();
        stats_.time_force += std::chrono::duration<double>(t1 - t0).count();
        half_kick();
        stats_.time_integrate += seconds_since(t1);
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
