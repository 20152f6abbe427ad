#include "scene.hpp"

#include <cmath>

#include "paper.hpp"
#include "plan.hpp"

namespace bb::exp {

namespace {
// Bump when build_scene changes what it builds (walls, rows, gate, gravity, outlet, datum, the
// width scaling): a committed reference made with the old scene then reads as stale.
constexpr int kSceneVersion = 1;

engine::SimulationConfig scene_config(const Case& c, const Fidelity& f, int threads, double W) {
    engine::SimulationConfig cfg;
    cfg.dt = f.time_step();
    const double th = c.slope_deg * M_PI / 180;
    const double g = paper::kGravity;
    cfg.gravity = {g * std::sin(th), 0, -g * std::cos(th)};
    cfg.skin = f.run_skin_diameters() * c.min_diameter();
    cfg.periodic_y = true;
    cfg.y_lo = -0.5 * W;
    cfg.y_hi = 0.5 * W;
    cfg.outlet = true;
    cfg.outlet_x = flume::kEndX;
    // Energy ledger only where a metric needs it: the energy figures (2, 3) use monodisperse runs.
    cfg.ledger = c.family == "mono";
    cfg.datum = {flume::kEndX, 0, 0};
    cfg.threads = threads;
    cfg.force_dt = f.force_dt;
    // The engine's watchdogs at their default limits (overlap 0.3 R, energy growth 10 % of E_0,
    // non-finite state) stop the run naming the case; the energy is checked as often as sampled.
    // Nothing is written then: the results file is written only at the end.
    cfg.label = c.name;
    cfg.energy_check_interval = f.sample_interval;
    return cfg;
}

// The two rows of baffles (R1, R2) as boxes, R2 staggered or aligned (choice r2_layout).
std::array<std::vector<int>, 2> add_rows(engine::Simulation& sim, const Fidelity& f, int periods,
                                         int mb) {
    std::array<std::vector<int>, 2> rows;
    for (int row = 0; row < 2; ++row) {
        const double x0 = row == 0 ? flume::kR1X : flume::kR2X;
        for (double yc : baffle_centres(row + 1, periods, f.choices.r2_layout == "aligned"))
            rows[row].push_back(sim.add_box(
                {x0, yc - 0.5 * flume::kBaffleSize, 0},
                {x0 + flume::kBaffleSize, yc + 0.5 * flume::kBaffleSize, flume::kBaffleHeight}, mb,
                "baffle"));
    }
    return rows;
}
}  // namespace

namespace {
engine::MaterialTable scene_materials(const Fidelity& f, int& mp, int& mf, int& mb) {
    return table1_materials(f.young_factor(), f.young_floor, mp, mf, mb,
                            f.choices.rolling == "type A", true);
}
}  // namespace

json::Value scene_parameters(const Fidelity& f) {
    // Every width the profile can give a case (the width rule picks one per case).
    int mp, mf, mb;
    const engine::MaterialTable mt = scene_materials(f, mp, mf, mb);
    json::Array materials, pairs;
    for (int i = 0; i < mt.size(); ++i) {
        const engine::Material& m = mt.material(i);
        materials.push_back(json::Object{
            {"name", m.name}, {"density", m.density}, {"young", m.young}, {"poisson", m.poisson}});
        for (int j = i; j < mt.size(); ++j)
            if (mt.pair_set(i, j)) {
                const engine::PairConstants& p = mt.pair(i, j);
                pairs.push_back(json::Array{i, j, p.restitution, p.friction, p.rolling_friction});
            }
    }
    json::Array widths;
    const int most = f.min_width_diameters > 0 && !f.periods_forced ? 3 : f.periods;
    for (int k = f.periods; k <= most; ++k) {
        json::Array rows;
        for (int row = 1; row <= 2; ++row) {
            json::Array y;
            for (double c : baffle_centres(row, k, f.choices.r2_layout == "aligned"))
                y.push_back(c);
            rows.push_back(y);
        }
        const double w = 0.1 * k;
        widths.push_back(json::Object{
            {"width", w}, {"width_scale", flume::width_scale(w)}, {"baffle_centres", rows}});
    }
    return json::Object{
        {"scene_version", kSceneVersion},
        {"flume", json::Array{flume::kGateX, flume::kR1X, flume::kR2X, flume::kBaffleSize,
                              flume::kSlit, flume::kPeriod, flume::kBaffleHeight, flume::kEndX,
                              flume::kPaperWidth, flume::kPaperMass, flume::kDensity}},
        {"gravity", paper::kGravity},
        {"min_width_diameters", f.periods_forced ? 0.0 : f.min_width_diameters},
        {"widths", widths},
        {"materials", materials},
        {"pairs", pairs},
    };
}

FlumeScene build_scene(const CasePlan& plan, const Packing& pk, int threads) {
    const Case& c = plan.c;
    const Fidelity& f = plan.f;
    const int mp = plan.scene.particle, mf = plan.scene.flume, mb = plan.scene.barrier;
    FlumeScene s;
    s.width = plan.width;
    const engine::SimulationConfig cfg = scene_config(c, f, threads, s.width);
    s.ledger = cfg.ledger;
    s.sim = std::make_unique<engine::Simulation>(plan.scene.table, cfg);
    engine::Simulation& sim = *s.sim;
    sim.add_box({-0.05, -1, -0.05}, {flume::kEndX, 1, 0}, mf, "flume");  // base, ends at the outlet
    sim.add_plane({0, 0, 0}, {1, 0, 0}, mf, "flume");                    // back wall
    s.baffle_material = mb;
    if (c.baffles()) s.rows = add_rows(sim, f, plan.periods, mb);
    if (f.choices.gate_speed > 0) {
        // The gate as a box 20 mm thick at the packing's gate face (x = 0.4 m), across every y,
        // taller than the block, lifted vertically.
        s.gate = sim.add_box({flume::kGateX, -1, 0}, {flume::kGateX + 0.02, 1, 1.0}, mf, "gate");
        sim.set_wall_velocity(s.gate, {0, 0, f.choices.gate_speed});
        s.gate_clear_time = (pk.height + c.max_diameter()) / f.choices.gate_speed;
    }
    s.row_of_wall.assign(sim.walls().size(), -1);
    for (int row = 0; row < 2; ++row)
        for (int w : s.rows[row]) s.row_of_wall[static_cast<size_t>(w)] = row;
    for (size_t i = 0; i < pk.pos.size(); ++i)
        sim.add_particle(pk.pos[i], pk.radius[i], mp, pk.species[i]);
    s.dt_over_rayleigh = sim.dt_over_rayleigh();
    s.width_scale = plan.width_scale;
    s.e0 = sim.potential_energy() + sim.kinetic_energy();
    return s;
}

FlumeScene build_scene(const Case& c, const Fidelity& f, const Packing& pk, int threads) {
    return build_scene(plan_case(c, f), pk, threads);
}

bool branch_scene(FlumeScene& s, const Case& c, const Fidelity& f, const std::string& state) {
    if (!c.baffles()) return false;
    engine::Simulation& sim = *s.sim;
    sim.restore_state(state);  // the free twin's walls: the flume's, no rows
    const bool pending = sim.wall_slots_pending();
    const auto rows = add_rows(sim, f, f.periods_for(c), s.baffle_material);
    // Out of reach, the rows leave the state untouched (Simulation::add_box); within reach
    // their slots would be refreshed now, which the unshared run would not do.
    return rows == s.rows && (pending || !sim.wall_slots_pending());
}

bool FlumeScene::release_gate() {
    if (gate < 0 || sim->time() < gate_clear_time) return false;
    sim->remove_wall(gate);
    gate = -1;
    return true;
}

}  // namespace bb::exp
