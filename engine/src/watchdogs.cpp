// The run watchdogs of a Simulation (SimulationConfig; engine/README.md, "Watchdogs"):
// numerical trouble stops the run with a bb::UserError naming its cause.
#include <cmath>
#include <cstdio>

#include "bb/engine/simulation.hpp"
#include "io/error.hpp"

namespace bb::engine {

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
                      "+ E_d + E_r + E_s - W) at t = %.6g s in a system that can only lose it: "
                      "the time step is too large (dt/T_R = %.3g%s); use a smaller dt",
                      (e - energy_ref_) / std::fabs(energy_ref_), cfg_.max_energy_growth,
                      energy_ref_, e, time_, dt_over_rayleigh(), cfg_.force_dt ? ", forced" : "");
        throw UserError(watchdog_prefix() + buf);
    }
}

}  // namespace bb::engine
