// The definitions: every probe a run samples and every metric reduced from them, each once.
// Equations and sections cited are the paper's (Zhang & Huang).
#include <cmath>

#include "flume_geometry.hpp"
#include "interval_means.hpp"
#include "paper.hpp"
#include "registry.hpp"
#include "smoothing.hpp"

namespace bb::metrics {

namespace {

// ---- probes --------------------------------------------------------------------------------

std::vector<Probe> flow_probes() {
    const std::string m1 = "M1: x in [x_R1 - 4 delta, x_R1), the whole depth and width";
    const std::string slit = "the slab x in [x_R1 + 30 mm, x_R1 + 30 mm + 4 delta) just past R1";
    return {
        {"t", "s", "-", "time since the gate opened (t = 0 at gate activation)", Scope::all},
        {"n_particles", "-", "domain", "spheres in the domain (outlet deletions leave it)",
         Scope::all},
        {"m1/n_particles", "-", m1, "N_p, spheres in M1", Scope::all},
        {"m1/mass", "kg", m1, "mass in M1, per the paper's 0.3 m width", Scope::all},
        {"m1/h_f", "m", m1,
         "flow depth h_f = (2/N_p) sum z_i (\"Free-flow properties\"); NaN where M1 holds fewer "
         "spheres than the choice m1_min (one layer, 4 W / delta: saltating front particles alone)",
         Scope::all},
        {"m1/u_f", "m/s", m1, "flow velocity u_f = mean of the spheres' x velocities; NaN as h_f",
         Scope::all},
        {"m1/u_mass", "m/s", m1, "mass-weighted mean x velocity sum m_i u_i / sum m_i; NaN as h_f",
         Scope::all},
        {"m1/phi_f", "-", m1,
         "volume fraction phi_f = sum m_i / (rho_s h_f W Delta_l), W the simulated width; NaN as "
         "h_f",
         Scope::all},
        {"m1/x_front", "m", "the flume (x < 4 m)", "x of the front-most sphere", Scope::all},
        {"m1/h_front", "m", "the front-most 5 % of the mass on the flume",
         "frontal depth 2 mean(z) of the front-most 5 % of the flow (Ng et al. 2019; Table 4)",
         Scope::all},
        {"flux/momentum_in", "N/m", m1,
         "momentum flux per unit width sum m u |u| / (Delta_l W) through M1", Scope::all},
        {"flux/energy_in", "W/m", m1,
         "kinetic-energy flux per unit width sum (m |v|^2 / 2) u / (Delta_l W) through M1",
         Scope::all},
        {"flux/momentum_out", "N/m", slit,
         "momentum flux per unit width through R1's slits (free runs: past R1's position)",
         Scope::all},
        {"flux/energy_out", "W/m", slit,
         "kinetic-energy flux per unit width through R1's slits (free runs: past R1's position)",
         Scope::all},
    };
}

std::vector<Probe> row_probes() {
    std::vector<Probe> out;
    const std::string mean_doc =
        "interval mean over (t - D, t], D the choice force_interval (5 ms by default): the impulse "
        "of every step's force on the row (held over the step, split at bin edges) over D, per "
        "the paper's 0.3 m width";
    out.push_back({"mean/t", "s", "-",
                   "end of each comparison interval D (force_interval): the time of the mean/ "
                   "series",
                   Scope::baffle});
    out.push_back(
        {"fine/t", "s", "-", "end of each 0.1 ms fine interval: the time of fine/", Scope::baffle});
    for (const std::string R : {"R1", "R2"}) {
        const std::string row = "the " + R + " baffles (x component, normal to their faces)";
        out.push_back({"force/" + R + "_total", "N", row,
                       "total force on the row at the sample instant (instantaneous, for raw "
                       "plots), per the paper's 0.3 m width",
                       Scope::baffle});
        out.push_back({"force/" + R + "_static", "N", row,
                       "instantaneous share of the total from contacts of spheres slower than the "
                       "choice static_speed (0.1 m/s: the dead zone, Fig. 6)",
                       Scope::baffle});
        out.push_back({"force/" + R + "_dynamic", "N", row,
                       "instantaneous share from spheres at or above static_speed (moving)",
                       Scope::baffle});
        out.push_back(
            {"force/" + R + "_d8", "N", row, "instantaneous share of the 8 mm spheres", Scope::bi});
        out.push_back({"force/" + R + "_d16", "N", row, "instantaneous share of the 16 mm spheres",
                       Scope::bi});
        out.push_back({"force/" + R + "_smoothed", "N", row,
                       "force/" + R + "_total after the 5-point FFT smooth (for plots)",
                       Scope::baffle});
        out.push_back(
            {"mean/" + R + "_total", "N", row, "total force, " + mean_doc, Scope::baffle});
        out.push_back({"mean/" + R + "_static", "N", row,
                       "static part (spheres slower than static_speed), " + mean_doc,
                       Scope::baffle});
        out.push_back(
            {"mean/" + R + "_dynamic", "N", row, "dynamic part, " + mean_doc, Scope::baffle});
        out.push_back(
            {"mean/" + R + "_d8", "N", row, "8 mm spheres' part, " + mean_doc, Scope::bi});
        out.push_back(
            {"mean/" + R + "_d16", "N", row, "16 mm spheres' part, " + mean_doc, Scope::bi});
        out.push_back({"mean/" + R + "_smoothed", "N", row,
                       "mean/" + R + "_total after the 5-point FFT smooth (Fig. 4 caption)",
                       Scope::baffle});
        out.push_back({"fine/" + R + "_total", "N", row,
                       "total force, interval mean over 0.1 ms (re-binned to any whole multiple "
                       "without re-running)",
                       Scope::baffle});
        out.push_back({"runup/" + R, "m", "x in [x_face - s delta, x_face) upstream of " + R,
                       "run-up height: the choice runup_percentile (99th) of the sphere tops "
                       "z + r in a slab of runup_slab (s = 3) delta, 0 while the slab holds fewer "
                       "than runup_min_per_period (10) spheres per period",
                       Scope::baffle});
    }
    return out;
}

// The series of the recorded alternatives of the metric choices (experiments/CHOICES.md, "How a
// metric reads the probes"): each is its default's definition in another window or of another
// subset, so that an alternative's effect is measured on the very run of the default.
std::vector<Probe> alternative_probes() {
    std::vector<Probe> out;
    const std::vector<std::pair<std::string, std::string>> m1_windows = {
        {"alt/m1_side=downstream/",
         "M1 past R1: x in [x_R1 + 30 mm, x_R1 + 30 mm + 4 delta) (choice m1_side=downstream)"},
        {"alt/delta=number/",
         "M1 of 4 delta, delta the number-weighted mean diameter (choice delta=number; mixtures "
         "only)"},
        {"alt/delta=coarse/",
         "M1 of 4 delta, delta the coarse species' diameter (choice delta=coarse; mixtures "
         "only)"},
    };
    for (const auto& [pre, where] : m1_windows)
        // The M1 group of the default (its units), each in this window.
        for (const auto& p : flow_probes())
            for (const char* q : {"n_particles", "mass", "h_f", "u_f", "u_mass", "phi_f"})
                if (p.name == std::string("m1/") + q)
                    out.push_back(
                        {pre + p.name, p.unit, where, p.name + " in this window", Scope::all});
    out.push_back({"alt/velocity=speed/m1/u_f", "m/s", "M1",
                   "mean of the spheres' speeds |v| (choice velocity=speed); NaN as m1/h_f",
                   Scope::all});
    for (const char* R : {"R1", "R2"}) {
        const std::string r = R;
        out.push_back({"alt/runup_layer=flowing/runup/" + r, "m", "the run-up slab of " + r,
                       "runup/" + r +
                           " of the spheres faster than static_speed only (choice "
                           "runup_layer=flowing: the flowing layer's top)",
                       Scope::baffle});
        for (const char* d : {"number", "coarse"})
            out.push_back({std::string("alt/delta=") + d + "/runup/" + r, "m",
                           "a slab of 3 delta upstream of " + r,
                           "runup/" + r + " with delta the " +
                               (std::string(d) == "number" ? "number-weighted mean" : "coarse") +
                               " diameter (choice delta=" + d + "; mixtures only)",
                           Scope::bi});
    }
    return out;
}

std::vector<Probe> energy_probes() {
    const std::string all = "every sphere in the domain; datum at the distal end (Eq. 3)";
    return {
        {"energy/E_k", "J", all, "kinetic energy, translation and rotation (Eq. 2)", Scope::ledger},
        {"energy/E_p", "J", all, "potential energy (Eq. 3)", Scope::ledger},
        {"energy/E_d_pp", "J", "particle-particle contacts",
         "energy dissipated (Eq. 1: damping, friction, rolling)", Scope::ledger},
        {"energy/E_d_pf", "J", "particle-flume contacts", "energy dissipated (Eq. 1)",
         Scope::ledger},
        {"energy/E_d_pb", "J", "particle-baffle contacts", "energy dissipated (Eq. 1)",
         Scope::ledger},
        {"energy/E_r", "J", "the outlet at x = 4 m",
         "kinetic + potential energy carried out by deleted spheres", Scope::ledger},
        {"energy/E_s", "J", "every contact", "elastic energy stored in the contacts",
         Scope::ledger},
    };
}

// ---- metric definitions ------------------------------------------------------------------------

struct Def {
    Metric m;
    Def(const char* name, const char* unit, const char* reduction, const char* doc) {
        m.name = name;
        m.unit = unit;
        m.reduction = reduction;
        m.doc = doc;
    }
    Def& scope(Scope s) { return m.scope = s, *this; }
    Def& home(Home h) { return m.home = h, *this; }
    Def& reads(std::vector<std::string> r) { return m.reads = std::move(r), *this; }
    Def& cell(const char* source, const char* quantity, const char* row = "") {
        return m.cells.push_back({source, quantity, row}), *this;
    }
    Def& alias(std::vector<std::string> a) { return m.aliases = std::move(a), *this; }
    Def& of(double (*fn)(const CaseView&)) { return m.of_case = fn, *this; }
    Def& of(double (*fn)(const PairView&)) { return m.of_pair = fn, *this; }
};

bool positive(double v) { return std::isfinite(v) && v > 0; }
double ratio(double a, double b) { return std::isfinite(a) && b != 0 ? a / b : kNaN; }
double cos_slope(const CaseView& v) { return std::cos(v.spec().slope_deg * M_PI / 180); }
double froude(double u, double h, const CaseView& v) {
    return u / std::sqrt(paper::kGravity * h * cos_slope(v));
}

// Index of the first sample at which the flow front has reached M1's upstream end, -1 if never.
long front_at_m1(const CaseView& v) {
    const auto& x = v.s("m1/x_front");
    // Where M1 begins under the run's choices (m1_side, delta), as the run recorded it.
    const double recorded = v.attr("m1_entry_x");
    const double entry =
        std::isfinite(recorded) ? recorded : exp::flume::m1_slab(v.spec().mean_diameter()).lo;
    for (size_t i = 0; i < x.size(); ++i)
        if (x[i] >= entry) return static_cast<long>(i);
    return -1;
}

std::vector<Metric> m1_metrics() {
    std::vector<Def> d;
    d.emplace_back("u_f_max", "m/s", "maximum", "largest M1 flow velocity over time (Table 3)")
        .home(Home::free)
        .reads({"series:m1/u_f"})
        .cell("Table 3", "u_f_max")
        .cell("Table 4", "u_f_max")
        .cell("Table 5", "u_f_max")
        .of([](const CaseView& v) { return max_finite(v.s("m1/u_f")); });
    d.emplace_back("h_f_max", "m", "maximum", "largest M1 flow depth over time (Table 3)")
        .home(Home::free)
        .reads({"series:m1/h_f"})
        .cell("Table 3", "h_f_max")
        .cell("Table 5", "h_f_max")
        .of([](const CaseView& v) { return max_finite(v.s("m1/h_f")); });
    d.emplace_back("phi_f_max", "-", "maximum",
                   "largest M1 volume fraction over time: the phi_f of rho_f = phi_f rho_s in "
                   "alpha_dyn, Psi_e and Psi_m (Fig. 13 caption: \"maximum flow density\")")
        .home(Home::free)
        .reads({"series:m1/phi_f"})
        .of([](const CaseView& v) { return max_finite(v.s("m1/phi_f")); });
    d.emplace_back("phi_f_at_max", "-", "value at",
                   "M1 volume fraction at the time of the largest depth (for information)")
        .home(Home::free)
        .reads({"series:m1/phi_f", "series:m1/h_f"})
        .of([](const CaseView& v) { return at(v.s("m1/phi_f"), argmax(v.s("m1/h_f"))); });
    d.emplace_back("N_Fr", "-", "ratio",
                   "Froude number u_f_max / sqrt(g h_f_max cos theta) (\"Free-flow properties\")")
        .home(Home::free)
        .reads({"u_f_max", "h_f_max"})
        .cell("Table 3", "N_Fr")
        .cell("Table 5", "N_Fr")
        .of([](const CaseView& v) { return froude(v.metric("u_f_max"), v.metric("h_f_max"), v); });
    d.emplace_back("t_front_at_M1", "s", "first crossing",
                   "first time the front-most sphere is inside M1 (x >= x_R1 - 4 delta)")
        .home(Home::free)
        .reads({"series:m1/x_front", "series:t"})
        .of([](const CaseView& v) { return at(v.s("t"), front_at_m1(v)); });
    d.emplace_back("h_f_fro", "m", "value at",
                   "frontal depth of the front-most 5 % of the flow when the front reaches M1 "
                   "(Ng et al. 2019; Table 4)")
        .home(Home::free)
        .reads({"series:m1/h_front", "series:m1/x_front"})
        .cell("Table 4", "h_f_fro")
        .of([](const CaseView& v) { return at(v.s("m1/h_front"), front_at_m1(v)); });
    d.emplace_back("N_Fr_prime", "-", "ratio", "u_f_max / sqrt(g h_f_fro cos theta) (Table 4)")
        .home(Home::free)
        .reads({"u_f_max", "h_f_fro"})
        .cell("Table 4", "N_Fr_prime")
        .of([](const CaseView& v) { return froude(v.metric("u_f_max"), v.metric("h_f_fro"), v); });
    d.emplace_back("N_Fr_prime_over_N_Fr", "-", "ratio", "N_Fr_prime / N_Fr")
        .home(Home::free)
        .reads({"N_Fr_prime", "N_Fr"})
        .of([](const CaseView& v) { return ratio(v.metric("N_Fr_prime"), v.metric("N_Fr")); });
    std::vector<Metric> out;
    for (auto& x : d) out.push_back(std::move(x.m));
    return out;
}

// ---- M1 reductions other than the maxima (the choice of issue 12: all from one run) --------

// Periods of the simulated width (0.1 m each).
double periods_of(const CaseView& v) { return std::round(v.attr("periodic_width") / 0.1); }

// The maximum of an M1 series over the samples where M1 holds at least `per_period` spheres per
// period (on top of the probe's own minimum, choice m1_min).
template <int PerPeriod>
double max_with(const CaseView& v, const char* series) {
    const auto& x = v.s(series);
    const auto& n = v.s("m1/n_particles");
    const double need = PerPeriod * periods_of(v);
    double best = kNaN;
    for (size_t i = 0; i < x.size() && i < n.size(); ++i)
        if (n[i] >= need && std::isfinite(x[i]) && !(x[i] <= best)) best = x[i];
    return best;
}

// The mass-weighted mean over the passage: sum M_t x_t / sum M_t over the samples with a value.
double passage_mean(const CaseView& v, const char* series) {
    const auto& x = v.s(series);
    const auto& m = v.s("m1/mass");
    double sx = 0, sm = 0;
    for (size_t i = 0; i < x.size() && i < m.size(); ++i)
        if (std::isfinite(x[i])) sx += m[i] * x[i], sm += m[i];
    return sm > 0 ? sx / sm : kNaN;
}

template <int PerPeriod>
void add_min_count(std::vector<Def>& d, const char* u, const char* h, const char* n) {
    d.emplace_back(u, "m/s", "maximum",
                   "largest M1 u_f over the samples with at least the stated spheres per period "
                   "(a stricter minimum content than the probe's)")
        .home(Home::free)
        .reads({"series:m1/u_f", "series:m1/n_particles", "attr:periodic_width"})
        .of([](const CaseView& v) { return max_with<PerPeriod>(v, "m1/u_f"); });
    d.emplace_back(h, "m", "maximum", "largest M1 h_f with that minimum content")
        .home(Home::free)
        .reads({"series:m1/h_f", "series:m1/n_particles", "attr:periodic_width"})
        .of([](const CaseView& v) { return max_with<PerPeriod>(v, "m1/h_f"); });
    d.emplace_back(n, "-", "ratio", "N_Fr from those two maxima")
        .home(Home::free)
        .reads({u, h})
        .of([](const CaseView& v) {
            return froude(max_with<PerPeriod>(v, "m1/u_f"), max_with<PerPeriod>(v, "m1/h_f"), v);
        });
}

std::vector<Metric> m1_variant_metrics() {
    std::vector<Def> d;
    add_min_count<50>(d, "u_f_max_n50", "h_f_max_n50", "N_Fr_n50");
    add_min_count<100>(d, "u_f_max_n100", "h_f_max_n100", "N_Fr_n100");
    d.emplace_back("u_f_at_h_f_max", "m/s", "value at", "M1 u_f at the time of the largest h_f")
        .home(Home::free)
        .reads({"series:m1/u_f", "series:m1/h_f"})
        .of([](const CaseView& v) { return at(v.s("m1/u_f"), argmax(v.s("m1/h_f"))); });
    d.emplace_back("N_Fr_at_h_f_max", "-", "ratio", "N_Fr from u_f_at_h_f_max and h_f_max")
        .home(Home::free)
        .reads({"u_f_at_h_f_max", "h_f_max"})
        .of([](const CaseView& v) {
            return froude(v.metric("u_f_at_h_f_max"), v.metric("h_f_max"), v);
        });
    d.emplace_back("u_f_passage_mean", "m/s", "mass-weighted mean",
                   "mass-weighted mean of M1's mass-weighted velocity over the passage: "
                   "sum_t M_t u_t / sum_t M_t")
        .home(Home::free)
        .reads({"series:m1/u_mass", "series:m1/mass"})
        .of([](const CaseView& v) { return passage_mean(v, "m1/u_mass"); });
    d.emplace_back("h_f_passage_mean", "m", "mass-weighted mean",
                   "mass-weighted mean of M1's h_f over the passage")
        .home(Home::free)
        .reads({"series:m1/h_f", "series:m1/mass"})
        .of([](const CaseView& v) { return passage_mean(v, "m1/h_f"); });
    d.emplace_back("N_Fr_passage_mean", "-", "ratio", "N_Fr from the two passage means")
        .home(Home::free)
        .reads({"u_f_passage_mean", "h_f_passage_mean"})
        .of([](const CaseView& v) {
            return froude(v.metric("u_f_passage_mean"), v.metric("h_f_passage_mean"), v);
        });
    std::vector<Metric> out;
    for (auto& x : d) out.push_back(std::move(x.m));
    return out;
}

// ---- row forces and run-up -------------------------------------------------------------------
// Tables 6 and 8, the static/dynamic and species splits use the interval-mean row force at the
// comparison interval (mean/: choice force_interval); the instantaneous samples (force/) are kept
// for raw plots and for comparison with the earlier definition.

template <int Row>
std::string rs(const char* group, const char* what) {
    return std::string(group) + "/R" + char('0' + Row) + what;
}

template <int Row>
double smoothed_peak(const CaseView& v) {
    return max_finite(v.s(rs<Row>("mean", "_smoothed")));
}
template <int Row>
double instant_smoothed_peak(const CaseView& v) {
    return max_finite(v.s(rs<Row>("force", "_smoothed")));
}
template <int Row>
double raw_peak(const CaseView& v) {
    return max_finite(v.s(rs<Row>("force", "_total")));
}
template <int Row>
double runup_max(const CaseView& v) {
    return max_finite(v.s(std::string("runup/R") + char('0' + Row)));
}
// Σ mean × D: the row's impulse up to the last completed interval.
double impulse_of(const CaseView& v, const std::string& mean_series) {
    const auto& t = v.s("mean/t");
    const auto& f = v.s(mean_series);
    if (t.empty() || f.size() != t.size()) return kNaN;
    double s = 0;
    for (double x : f) s += x;
    return s * t.front();
}
template <int Row>
double impulse(const CaseView& v) {
    return impulse_of(v, rs<Row>("mean", "_total"));
}
// A part of the interval-mean row force over its total in the interval of the smoothed peak.
template <int Row>
double share_at_peak(const CaseView& v, const char* part) {
    const long k = argmax(v.s(rs<Row>("mean", "_smoothed")));
    const double tot = at(v.s(rs<Row>("mean", "_total")), k);
    return tot > 0 ? at(v.s(rs<Row>("mean", part)), k) / tot : kNaN;
}
// The 5-point smoothed peak of the fine 0.1 ms means re-binned to `Tenths` tenths of a ms.
template <int Row, int Tenths>
double peak_at(const CaseView& v) {
    const auto coarse = rebin(v.s(rs<Row>("fine", "_total")), Tenths);
    return coarse.size() < 4 ? kNaN : max_finite(exp::fft_smooth(coarse, paper::kSmoothPoints));
}

// The 5-point smoothed peak of the instantaneous samples kept every `Tenths` tenths of a ms: NaN
// when that is not a whole multiple of the run's sampling interval.
template <int Row, int Tenths>
double instant_peak_at(const CaseView& v) {
    const double every = Tenths * 1e-4 / v.attr("sample_interval");
    if (!std::isfinite(every) || every < 0.5) return kNaN;
    const long k = std::lround(every);
    if (std::fabs(every - static_cast<double>(k)) > 1e-6) return kNaN;
    const auto& f = v.s(rs<Row>("force", "_total"));
    std::vector<double> kept;
    for (size_t i = 0; i < f.size(); i += static_cast<size_t>(k)) kept.push_back(f[i]);
    return kept.size() < 4 ? kNaN : max_finite(exp::fft_smooth(kept, paper::kSmoothPoints));
}

// F_R<n>_peak_mean_<interval> and F_R<n>_peak_inst_<interval>: the peak's sampling sensitivity
// (the trade study's convergence table and the report's "A force that converges").
template <int Row, int Tenths>
void add_interval_peak(std::vector<Def>& d, const char* interval) {
    const std::string row = Row == 1 ? "F_R1" : "F_R2";
    d.emplace_back((row + "_peak_mean_" + interval).c_str(), "N", "maximum",
                   "peak of the 5-point FFT smoothed row force, interval means over the stated "
                   "interval re-binned from the 0.1 ms fine series (the peak's sampling "
                   "sensitivity)")
        .scope(Scope::baffle)
        .home(Home::baffle)
        .reads({"series:" + rs<Row>("fine", "_total")})
        .of(peak_at<Row, Tenths>);
    d.emplace_back((row + "_peak_inst_" + interval).c_str(), "N", "maximum",
                   "peak of the 5-point FFT smoothed instantaneous samples kept every stated "
                   "interval (NaN unless a whole multiple of the sampling interval)")
        .scope(Scope::baffle)
        .home(Home::baffle)
        .reads({"series:" + rs<Row>("force", "_total")})
        .of(instant_peak_at<Row, Tenths>);
}

template <int Row>
void add_row(std::vector<Def>& d) {
    const bool r1 = Row == 1;
    d.emplace_back(r1 ? "F_R1_peak" : "F_R2_peak", "N", "maximum",
                   "peak of the 5-point FFT smoothed interval-mean row force at the comparison "
                   "interval (choice force_interval; Table 6, Table 8, Fig. 5)")
        .scope(Scope::baffle)
        .home(Home::baffle)
        .reads({"series:" + rs<Row>("mean", "_smoothed")})
        .cell("Table 6", "F_peak", r1 ? "R1" : "R2")
        .cell("Table 8", "F_peak", r1 ? "R1" : "R2")
        .of(smoothed_peak<Row>);
    d.emplace_back(r1 ? "F_R1_peak_instant" : "F_R2_peak_instant", "N", "maximum",
                   "peak of the 5-point FFT smoothed instantaneous samples (the definition "
                   "before interval means; for comparison)")
        .scope(Scope::baffle)
        .home(Home::baffle)
        .reads({"series:" + rs<Row>("force", "_smoothed")})
        .of(instant_smoothed_peak<Row>);
    d.emplace_back(r1 ? "F_R1_peak_raw" : "F_R2_peak_raw", "N", "maximum",
                   "peak of the raw instantaneous samples (no smoothing, no interval mean)")
        .scope(Scope::baffle)
        .home(Home::baffle)
        .reads({"series:" + rs<Row>("force", "_total")})
        .of(raw_peak<Row>);
    d.emplace_back(r1 ? "runup_R1_max" : "runup_R2_max", "m", "maximum",
                   "peak run-up height at the row (Table 7, Table 8)")
        .scope(Scope::baffle)
        .home(Home::baffle)
        .reads({std::string("series:runup/R") + char('0' + Row)})
        .cell("Table 7", "h_r_peak", r1 ? "R1" : "R2")
        .of(runup_max<Row>);
    if (r1) d.back().cell("Table 8", "h_r_peak", "R1");  // Table 8 prints one run-up, read as R1
    d.emplace_back(r1 ? "impulse_R1" : "impulse_R2", "N s", "impulse",
                   "time integral of the row force: the sum of its interval means times the "
                   "interval (Fig. 4, Fig. 7 insets)")
        .scope(Scope::baffle)
        .home(Home::baffle)
        .reads({"series:" + rs<Row>("mean", "_total"), "series:mean/t"})
        .alias({r1 ? "ts_impulse_R1" : "ts_impulse_R2"})
        .of(impulse<Row>);
    d.emplace_back(r1 ? "share_d16_R1_at_peak" : "share_d16_R2_at_peak", "-", "value at",
                   "16 mm spheres' share of the interval-mean row force in the interval of the "
                   "smoothed peak (Fig. 8)")
        .scope(Scope::bi)
        .home(Home::baffle)
        .reads({"series:" + rs<Row>("mean", "_d16"), "series:" + rs<Row>("mean", "_total"),
                "series:" + rs<Row>("mean", "_smoothed")})
        .alias(r1 ? std::vector<std::string>{"force_species16_share_R1_at_peak",
                                             "ts_share_d16_R1_at_peak"}
                  : std::vector<std::string>{"force_species16_share_R2_at_peak",
                                             "ts_share_d16_R2_at_peak"})
        .of([](const CaseView& v) { return share_at_peak<Row>(v, "_d16"); });
    add_interval_peak<Row, 5>(d, "0.5ms");
    add_interval_peak<Row, 10>(d, "1ms");
    add_interval_peak<Row, 20>(d, "2ms");
    add_interval_peak<Row, 50>(d, "5ms");
    add_interval_peak<Row, 100>(d, "10ms");
}

double psi_window(const CaseView& v, const char* in, const char* out, bool mean);

std::vector<Metric> force_metrics() {
    std::vector<Def> d;
    add_row<1>(d);
    add_row<2>(d);
    d.emplace_back("t_F_R1_peak", "s", "time of",
                   "end of the interval of the smoothed interval-mean R1 peak")
        .scope(Scope::baffle)
        .home(Home::baffle)
        .reads({"series:mean/R1_smoothed", "series:mean/t"})
        .of([](const CaseView& v) { return at(v.s("mean/t"), argmax(v.s("mean/R1_smoothed"))); });
    d.emplace_back("static_share_R1_at_peak", "-", "value at",
                   "F_n^s / F_n on R1 (interval means) in the interval of the smoothed peak "
                   "(Fig. 6)")
        .scope(Scope::baffle)
        .home(Home::baffle)
        .reads({"series:mean/R1_static", "series:mean/R1_total", "series:mean/R1_smoothed"})
        .of([](const CaseView& v) { return share_at_peak<1>(v, "_static"); });
    d.emplace_back("dynamic_share_R1_at_peak", "-", "ratio", "1 - static_share_R1_at_peak")
        .scope(Scope::baffle)
        .home(Home::baffle)
        .reads({"static_share_R1_at_peak"})
        .of([](const CaseView& v) { return 1.0 - v.metric("static_share_R1_at_peak"); });
    d.emplace_back("share_d8_R1_at_peak", "-", "ratio", "1 - share_d16_R1_at_peak (Fig. 8)")
        .scope(Scope::bi)
        .home(Home::baffle)
        .reads({"share_d16_R1_at_peak"})
        .alias({"force_species8_share_R1_at_peak"})
        .of([](const CaseView& v) { return 1.0 - v.metric("share_d16_R1_at_peak"); });
    d.emplace_back("impulse_R1_dynamic", "N s", "impulse",
                   "time integral of the dynamic part of the R1 force (interval means)")
        .scope(Scope::baffle)
        .home(Home::baffle)
        .reads({"series:mean/R1_dynamic", "series:mean/t"})
        .alias({"ts_impulse_R1_dynamic"})
        .of([](const CaseView& v) { return impulse_of(v, "mean/R1_dynamic"); });
    d.emplace_back("dynamic_share_R1_impulse", "-", "ratio",
                   "impulse_R1_dynamic / impulse_R1 (Fig. 6: \"the dynamic force is dominant\")")
        .scope(Scope::baffle)
        .home(Home::baffle)
        .reads({"impulse_R1_dynamic", "impulse_R1"})
        .of([](const CaseView& v) {
            return ratio(v.metric("impulse_R1_dynamic"), v.metric("impulse_R1"));
        });
    d.emplace_back("R2_over_R1_force", "-", "ratio", "F_R2_peak / F_R1_peak (Fig. 5b)")
        .scope(Scope::baffle)
        .home(Home::baffle)
        .reads({"F_R2_peak", "F_R1_peak"})
        .alias({"force_R2_over_R1_peak"})
        .of([](const CaseView& v) { return ratio(v.metric("F_R2_peak"), v.metric("F_R1_peak")); });
    d.emplace_back("force_attenuation_R2", "-", "ratio", "1 - F_R2_peak / F_R1_peak")
        .scope(Scope::baffle)
        .home(Home::baffle)
        .reads({"R2_over_R1_force"})
        .of([](const CaseView& v) { return 1.0 - v.metric("R2_over_R1_force"); });
    d.emplace_back("raw_over_smoothed_R1", "-", "ratio",
                   "F_R1_peak_raw / F_R1_peak (instantaneous raw peak over the Table 6 peak)")
        .scope(Scope::baffle)
        .home(Home::baffle)
        .reads({"F_R1_peak_raw", "F_R1_peak"})
        .of([](const CaseView& v) {
            return ratio(v.metric("F_R1_peak_raw"), v.metric("F_R1_peak"));
        });
    std::vector<Metric> out;
    for (auto& x : d) out.push_back(std::move(x.m));
    return out;
}

// ---- run-up timing and the jet window ---------------------------------------------------------

// Slit flux statistics over the jet phase (front at M1 until the R1 run-up peak): with `in`,
// the time-mean slit flux over the time-mean M1 flux; without, the time mean of `out`.
// The sum and count of the finite samples of y at times t in [t0, t1].
struct WindowSum {
    double sum = 0, n = 0;
    double mean() const { return n > 0 ? sum / n : kNaN; }
};
WindowSum window_sum(const std::vector<double>& t, const std::vector<double>& y, double t0,
                     double t1) {
    WindowSum w;
    for (size_t i = 0; i < t.size() && i < y.size(); ++i)
        if (t[i] >= t0 && t[i] <= t1 && std::isfinite(y[i])) {
            w.sum += y[i];
            w.n += 1;
        }
    return w;
}

double psi_window(const CaseView& v, const char* in, const char* out, bool mean) {
    const double t0 = v.metric("t_front_at_M1"), t1 = v.metric("t_runup_peak");
    if (!std::isfinite(t0) || argmax(v.s("runup/R1")) <= 0) return kNaN;
    const auto& t = v.s("t");
    const WindowSum so = window_sum(t, v.s(std::string("flux/") + out), t0, t1);
    if (mean) return so.mean();
    const WindowSum si = window_sum(t, v.s(std::string("flux/") + in), t0, t1);
    return si.sum > 0 ? so.sum / si.sum : kNaN;
}

std::vector<Metric> jet_metrics() {
    std::vector<Def> d;
    d.emplace_back("t_runup_peak", "s", "time of", "time of the largest R1 run-up (Fig. 9 b1)")
        .scope(Scope::baffle)
        .home(Home::baffle)
        .reads({"series:runup/R1", "series:t"})
        .alias({"runup_peak_time"})
        .of([](const CaseView& v) { return at(v.s("t"), argmax(v.s("runup/R1"))); });
    d.emplace_back("t_runup_above_2delta", "s", "first crossing",
                   "first time the R1 run-up exceeds 2 delta (for information; the run-up start "
                   "of Fig. 9 is the pair metric t_runup_start)")
        .scope(Scope::baffle)
        .home(Home::baffle)
        .reads({"series:runup/R1", "series:t"})
        .of([](const CaseView& v) {
            return at(v.s("t"), first_above(v.s("runup/R1"), 2 * v.spec().mean_diameter()));
        });
    d.emplace_back("psi_m_own_m1", "-", "ratio",
                   "time-mean R1 slit momentum flux over the same case's M1 momentum flux, over "
                   "the jet phase [t_front_at_M1, t_runup_peak] (for information: the paper's "
                   "Psi_m is psi_m, over the free twin's flow)")
        .scope(Scope::baffle)
        .home(Home::baffle)
        .reads({"series:flux/momentum_out", "series:flux/momentum_in", "t_front_at_M1",
                "t_runup_peak"})
        .of([](const CaseView& v) { return psi_window(v, "momentum_in", "momentum_out", false); });
    d.emplace_back("psi_e_own_m1", "-", "ratio",
                   "as psi_m_own_m1 for the kinetic-energy fluxes (for information)")
        .scope(Scope::baffle)
        .home(Home::baffle)
        .reads({"series:flux/energy_out", "series:flux/energy_in", "t_front_at_M1", "t_runup_peak"})
        .of([](const CaseView& v) { return psi_window(v, "energy_in", "energy_out", false); });
    d.emplace_back("flux_momentum_out_mean", "N/m", "time mean",
                   "time-mean R1 slit momentum flux per unit width over the jet phase")
        .scope(Scope::baffle)
        .home(Home::baffle)
        .reads({"series:flux/momentum_out", "t_front_at_M1", "t_runup_peak"})
        .of([](const CaseView& v) { return psi_window(v, nullptr, "momentum_out", true); });
    d.emplace_back("flux_energy_out_mean", "W/m", "time mean",
                   "time-mean R1 slit kinetic-energy flux per unit width over the jet phase")
        .scope(Scope::baffle)
        .home(Home::baffle)
        .reads({"series:flux/energy_out", "t_front_at_M1", "t_runup_peak"})
        .of([](const CaseView& v) { return psi_window(v, nullptr, "energy_out", true); });
    std::vector<Metric> out;
    for (auto& x : d) out.push_back(std::move(x.m));
    return out;
}

// ---- energy (Figs. 2, 3) ----------------------------------------------------------------------

double of_e0(const CaseView& v, double x) {
    const double e0 = v.attr("E_0");
    return positive(e0) && v.series("energy/E_k") ? x / e0 : kNaN;
}

std::vector<Metric> energy_metrics() {
    std::vector<Def> d;
    d.emplace_back("E_k_max_frac", "-", "maximum", "max over time of E_k / E_0 (Fig. 2)")
        .scope(Scope::ledger)
        .reads({"series:energy/E_k", "attr:E_0"})
        .alias({"energy_Ek_peak_frac"})
        .of([](const CaseView& v) { return of_e0(v, max_finite(v.s("energy/E_k"))); });
    d.emplace_back("E_p_final_frac", "-", "final", "E_p / E_0 at the end of the run (Fig. 2)")
        .scope(Scope::ledger)
        .reads({"series:energy/E_p", "attr:E_0"})
        .alias({"energy_Ep_final_frac", "ts_E_p_final_frac"})
        .of([](const CaseView& v) { return of_e0(v, last(v.s("energy/E_p"))); });
    d.emplace_back("E_d_pp_final_frac", "-", "final", "E_d^{p-p} / E_0 at the end (Figs. 2, 3a)")
        .scope(Scope::ledger)
        .reads({"series:energy/E_d_pp", "attr:E_0"})
        .alias({"energy_Ed_pp_final_frac"})
        .of([](const CaseView& v) { return of_e0(v, last(v.s("energy/E_d_pp"))); });
    d.emplace_back("E_d_pf_final_frac", "-", "final", "E_d^{p-f} / E_0 at the end (Figs. 2, 3a)")
        .scope(Scope::ledger)
        .reads({"series:energy/E_d_pf", "attr:E_0"})
        .alias({"energy_Ed_pf_final_frac"})
        .of([](const CaseView& v) { return of_e0(v, last(v.s("energy/E_d_pf"))); });
    d.emplace_back("E_d_pb_final_frac", "-", "final", "E_d^{p-b} / E_0 at the end (Fig. 2)")
        .scope(Scope::ledger)
        .reads({"series:energy/E_d_pb", "attr:E_0"})
        .alias({"energy_Ed_pb_final_frac"})
        .of([](const CaseView& v) { return of_e0(v, last(v.s("energy/E_d_pb"))); });
    d.emplace_back("E_d_pb_peak_frac", "-", "maximum",
                   "max over time of E_d^{p-b} / E_0 (Fig. 3b); E_d is cumulative, so without "
                   "its series this is E_d_pb_final_frac")
        .scope(Scope::ledger)
        .reads({"series:energy/E_d_pb", "attr:E_0", "E_d_pb_final_frac"})
        .alias({"energy_Ed_pb_peak_frac", "ts_E_d_pb_peak_frac"})
        .of([](const CaseView& v) {
            const double peak = of_e0(v, max_finite(v.s("energy/E_d_pb")));
            return std::isfinite(peak) ? peak : v.metric("E_d_pb_final_frac");
        });
    d.emplace_back("E_r_final_frac", "-", "final", "E_r / E_0 at the end (carried out)")
        .scope(Scope::ledger)
        .reads({"series:energy/E_r", "attr:E_0"})
        .of([](const CaseView& v) { return of_e0(v, last(v.s("energy/E_r"))); });
    std::vector<Metric> out;
    for (auto& x : d) out.push_back(std::move(x.m));
    return out;
}

// ---- pair metrics: a baffle case and its free twin --------------------------------------------

// rho_f = phi_f rho_s of the free flow, with phi_f its maximum over time (Fig. 13 caption).
double rho_f(const PairView& p) { return p.f("phi_f_max") * paper::kParticleDensity; }

double alpha_dyn(const PairView& p) {
    const double u = p.f("u_f_max"), h = p.f("h_f_max"), rho = rho_f(p);
    if (!positive(u) || !positive(h) || !positive(rho)) return kNaN;
    return (p.b("F_R1_peak") / paper::kFlumeWidth) / (rho * u * u * h);
}

// psi_e_plane, psi_m_plane: the slit flux over the free twin's flux through the same slab in
// the baffle case's jet window: the fraction of what would have passed that plane without
// baffles that passes the slits. Not the paper's stated normalisation (rho_f u_f^n h_f of the
// free flow's maxima, which occur at different times); for information, beside psi_e and psi_m.
double psi_plane(const PairView& p, const char* flux) {
    if (!p.baffle() || !p.free()) return kNaN;
    const CaseView& b = *p.baffle();
    const double t0 = b.metric("t_front_at_M1"), t1 = b.metric("t_runup_peak");
    const double out = b.metric(std::string("flux_") + flux + "_out_mean");
    const CaseView& f = *p.free();
    const WindowSum q = window_sum(f.s("t"), f.s(std::string("flux/") + flux + "_out"), t0, t1);
    return q.sum > 0 ? out / q.mean() : kNaN;
}

std::vector<Metric> pair_metrics() {
    std::vector<Def> d;
    d.emplace_back("alpha_dyn_R1", "-", "pair ratio",
                   "measured alpha_dyn = F_n / (rho_f u_f^2 h_f) (Eq. 9): F_n = F_R1_peak per unit "
                   "width (over W_F = 0.3 m); u_f_max, h_f_max and rho_f = phi_f_max rho_s of the "
                   "free twin (Fig. 13 caption)")
        .reads({"F_R1_peak (baffle)", "u_f_max (free)", "h_f_max (free)", "phi_f_max (free)"})
        .of(alpha_dyn);
    d.emplace_back("alpha_dyn_over_armanini", "-", "pair ratio",
                   "alpha_dyn_R1 / (1 + 1/(2 N_Fr^2)), N_Fr of the free twin (Fig. 13b text)")
        .reads({"alpha_dyn_R1", "N_Fr (free)"})
        .of([](const PairView& p) {
            const double n = p.f("N_Fr");
            return positive(n) ? alpha_dyn(p) / (1.0 + 1.0 / (2.0 * n * n)) : kNaN;
        });
    d.emplace_back("runup_ratio_R1", "-", "pair ratio",
                   "h_r_max / h_f_max: runup_R1_max of the baffle case over the free twin's "
                   "h_f_max (Fig. 13a)")
        .reads({"runup_R1_max (baffle)", "h_f_max (free)"})
        .of([](const PairView& p) {
            return positive(p.f("h_f_max")) ? p.b("runup_R1_max") / p.f("h_f_max") : kNaN;
        });
    d.emplace_back("runup_ratio_R1_fro", "-", "pair ratio",
                   "runup_R1_max over the free twin's h_f_fro (Fig. 16)")
        .reads({"runup_R1_max (baffle)", "h_f_fro (free)"})
        .of([](const PairView& p) {
            return positive(p.f("h_f_fro")) ? p.b("runup_R1_max") / p.f("h_f_fro") : kNaN;
        });
    d.emplace_back("t_runup_start", "s", "pair first crossing",
                   "the beginning of the run-up (Fig. 9 a1, t = 0.86 s at 10 mm 35 deg): the "
                   "first time the baffle case's R1 run-up exceeds the free twin's h_f_max, the "
                   "free-flow depth at M1 (claims.csv fig9_runup_start_time)")
        .reads({"series:runup/R1 (baffle)", "series:t (baffle)", "h_f_max (free)"})
        .alias({"runup_start_time"})
        .of([](const PairView& p) {
            const double h = p.f("h_f_max");
            if (!p.baffle() || !positive(h)) return kNaN;
            const CaseView& b = *p.baffle();
            return at(b.s("t"), first_above(b.s("runup/R1"), h));
        });
    d.emplace_back("psi_m", "-", "pair ratio",
                   "Psi_m (Eq. 8): the time-mean slit momentum flux of the baffle case over the "
                   "free twin's rho_f u_f^2 h_f (u_f_max, h_f_max, rho_f = phi_f_max rho_s)")
        .reads({"flux_momentum_out_mean (baffle)", "u_f_max (free)", "h_f_max (free)",
                "phi_f_max (free)"})
        .of([](const PairView& p) {
            const double u = p.f("u_f_max"), q = rho_f(p) * u * u * p.f("h_f_max");
            return positive(q) ? p.b("flux_momentum_out_mean") / q : kNaN;
        });
    d.emplace_back("psi_e", "-", "pair ratio",
                   "Psi_e (Eq. 13, kinetic energy as the paper estimates it): the time-mean slit "
                   "kinetic-energy flux over the free twin's rho_f u_f^3 h_f / 2")
        .reads({"flux_energy_out_mean (baffle)", "u_f_max (free)", "h_f_max (free)",
                "phi_f_max (free)"})
        .of([](const PairView& p) {
            const double u = p.f("u_f_max"), q = 0.5 * rho_f(p) * u * u * u * p.f("h_f_max");
            return positive(q) ? p.b("flux_energy_out_mean") / q : kNaN;
        });
    // The same slit fluxes over the free twin's flux through the same slab in the same window:
    // the fraction of what would have passed that plane without baffles that passes the slits.
    // Not the paper's stated normalisation (rho_f u_f^n h_f of the free flow's maxima), which
    // the maxima of u_f and h_f at different times make larger than any flux the free twin
    // carries; for information, beside psi_e and psi_m.
    d.emplace_back("psi_m_plane", "-", "pair ratio",
                   "the time-mean R1 slit momentum flux of the baffle case over the free twin's "
                   "time-mean momentum flux through the same slab, both over the baffle case's "
                   "jet window [t_front_at_M1, t_runup_peak] (for information: psi_m is "
                   "normalised by the free flow's maxima)")
        .reads({"flux_momentum_out_mean (baffle)", "t_front_at_M1 (baffle)",
                "t_runup_peak (baffle)", "series:flux/momentum_out (free)", "series:t (free)"})
        .of([](const PairView& p) { return psi_plane(p, "momentum"); });
    d.emplace_back("psi_e_plane", "-", "pair ratio",
                   "as psi_m_plane for the kinetic-energy fluxes (for information: psi_e is "
                   "normalised by the free flow's maxima)")
        .reads({"flux_energy_out_mean (baffle)", "t_front_at_M1 (baffle)", "t_runup_peak (baffle)",
                "series:flux/energy_out (free)", "series:t (free)"})
        .of([](const PairView& p) { return psi_plane(p, "energy"); });
    std::vector<Metric> out;
    for (auto& x : d) out.push_back(std::move(x.m));
    return out;
}

std::vector<Metric> energy_pair_metrics() {
    std::vector<Def> d;
    d.emplace_back("dE_d_pp_baffle_minus_free", "-", "pair difference",
                   "E_d_pp_final_frac (baffle) - E_d_pp_final_frac (free) (Fig. 3a)")
        .reads({"E_d_pp_final_frac (baffle)", "E_d_pp_final_frac (free)"})
        .alias({"energy_Ed_pp_final_frac_increase", "energy_Ed_pp_increase"})
        .of([](const PairView& p) { return p.b("E_d_pp_final_frac") - p.f("E_d_pp_final_frac"); });
    d.emplace_back("dE_d_pf_baffle_minus_free", "-", "pair difference",
                   "E_d_pf_final_frac (baffle) - E_d_pf_final_frac (free) (Fig. 3a)")
        .reads({"E_d_pf_final_frac (baffle)", "E_d_pf_final_frac (free)"})
        .of([](const PairView& p) { return p.b("E_d_pf_final_frac") - p.f("E_d_pf_final_frac"); });
    d.emplace_back("dE_d_pf_free_minus_baffle", "-", "pair difference",
                   "E_d_pf_final_frac (free) - E_d_pf_final_frac (baffle) (Fig. 3a)")
        .reads({"E_d_pf_final_frac (free)", "E_d_pf_final_frac (baffle)"})
        .alias({"energy_Ed_pf_final_frac_decrease", "energy_Ed_pf_decrease"})
        .of([](const PairView& p) { return p.f("E_d_pf_final_frac") - p.b("E_d_pf_final_frac"); });
    d.emplace_back("E_k_max_drop_free_minus_baffle", "-", "pair difference",
                   "E_k_max_frac (free) - E_k_max_frac (baffle) (Fig. 2)")
        .reads({"E_k_max_frac (free)", "E_k_max_frac (baffle)"})
        .alias({"energy_Ek_peak_frac_drop"})
        .of([](const PairView& p) { return p.f("E_k_max_frac") - p.b("E_k_max_frac"); });
    std::vector<Metric> out;
    for (auto& x : d) out.push_back(std::move(x.m));
    return out;
}

}  // namespace

const std::vector<Probe>& probes() {
    static const std::vector<Probe> all = [] {
        std::vector<Probe> v = flow_probes();
        for (auto* part : {row_probes, energy_probes, alternative_probes}) {
            auto more = part();
            v.insert(v.end(), more.begin(), more.end());
        }
        return v;
    }();
    return all;
}

const std::vector<Metric>& all() {
    static const std::vector<Metric> list = [] {
        std::vector<Metric> v;
        for (auto* part : {m1_metrics, m1_variant_metrics, force_metrics, jet_metrics,
                           energy_metrics, pair_metrics, energy_pair_metrics}) {
            auto more = part();
            v.insert(v.end(), more.begin(), more.end());
        }
        return v;
    }();
    return list;
}

Series derived_series(const exp::Case& c, const Series& raw) {
    Series out;
    if (!c.baffles()) return out;
    for (const std::string g : {"force", "mean"})
        for (const std::string R : {"R1", "R2"})
            if (const auto it = raw.find(g + "/" + R + "_total"); it != raw.end())
                out[g + "/" + R + "_smoothed"] = exp::fft_smooth(it->second, paper::kSmoothPoints);
    return out;
}

}  // namespace bb::metrics
