#pragma once
// A small results set written through bb::h5, with summary values chosen from the published
// tables times known factors, so the expected status of every row is known.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "catalog.hpp"
#include "io/h5.hpp"
#include "io/json.hpp"
#include "registry.hpp"
#include "results_file.hpp"

namespace bbtest {

namespace fs = std::filesystem;

inline fs::path fresh_dir(const std::string& name) {
    fs::path p =
        fs::temp_directory_path() / ("bb_reports_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
}

inline void write_root(bb::h5::File& f, const std::string& name, long long complete) {
    f.attr("format_version", 1LL);
    f.attr("complete", complete);
    f.attr("case", name);
    f.attr("family", name.rfind("mono", 0) == 0 ? "mono" : "bi");
    f.attr("variant", name.find("-baffle") != std::string::npos ? "baffle" : "free");
    f.attr("fidelity", "quick");
    f.attr("git_revision", "abc1234-test");
    f.attr("machine", "fixture-host, 2 cores");
    f.attr("wall_time", 12.5);
}

inline bb::metrics::Series series(bool baffle, bool bi) {
    const int n = 200;
    bb::metrics::Series out;
    std::vector<double> t(n), a(n), b(n), c(n), d(n);
    for (int i = 0; i < n; ++i) t[i] = 2.0 * i / (n - 1);
    out["t"] = t;
    for (int i = 0; i < n; ++i) {
        const double s = 1.0 - std::exp(-2.0 * t[i]);
        a[i] = 100.0 * (1 - s);
        b[i] = 30.0 * s * std::exp(-t[i]);
        c[i] = 12.0 * s;
        d[i] = 39.0 * s;
    }
    out["energy/E_p"] = a;
    out["energy/E_k"] = b;
    out["energy/E_d_pp"] = c;
    out["energy/E_d_pf"] = d;
    if (!baffle) return out;
    std::vector<double> tot(n), sm(n), st(n), dy(n);
    for (int i = 0; i < n; ++i) {
        sm[i] = 200.0 * std::exp(-std::pow((t[i] - 1.0) / 0.2, 2));
        tot[i] = sm[i] * (1.0 + 0.3 * std::sin(37.0 * t[i]));
        st[i] = 0.2 * tot[i];
        dy[i] = 0.8 * tot[i];
    }
    out["force/R1_total"] = tot;
    out["force/R1_smoothed"] = sm;
    out["force/R1_static"] = st;
    out["force/R1_dynamic"] = dy;
    if (bi) {
        out["force/R1_d8"] = st;
        out["force/R1_d16"] = dy;
    }
    return out;
}

inline void write_case(const fs::path& dir, const std::string& name,
                       const std::map<std::string, double>& summary, long long complete = 1,
                       bool part_only = false) {
    const std::string path = (dir / (name + ".h5")).string();
    if (part_only) {
        bb::h5::File f = bb::h5::File::create(path + ".part");
        write_root(f, name, 0);
        return;
    }
    if (complete != 1) {  // an unfinished run under the final name: not a valid results file
        bb::h5::AtomicFile af(path);
        write_root(af.file(), name, complete);
        af.commit();
        return;
    }
    // A finished run goes through the typed writer (experiments/metrics/results_file.hpp).
    bb::results::Result r;
    r.case_name = name;
    r.fidelity = "quick";
    r.strings = {{"git_revision", "abc1234-test"}, {"machine", "fixture-host, 2 cores"}};
    r.numbers = {{"wall_time", 12.5}, {"E_0", 100.0}};
    r.series = series(name.find("-baffle") != std::string::npos, name.rfind("bi", 0) == 0);
    // As a run does: every metric the registry reduces from the series is stored (a results
    // file's reader never re-reduces series), then the values this fixture sets by hand.
    for (const auto& c : bb::exp::all_cases())
        if (c.name == name)
            for (const auto& [k, v] :
                 bb::metrics::summarise(bb::metrics::MemoryCase(c, r.series, r.numbers, {})))
                if (std::isfinite(v)) r.summary[k] = v;
    for (const auto& [k, v] : summary) r.summary[k] = v;
    bb::results::write(path, r);
}

inline void write_text(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

// Reference folder: the real Tables 3–8 plus our own tolerances.csv and claims.csv.
inline fs::path make_reference(const fs::path& root) {
    fs::path ref = root / "ref";
    fs::create_directories(ref);
    const fs::path src = fs::path(BB_SOURCE_DIR) / "reference_tables";
    for (const auto& e : fs::directory_iterator(src))
        if (e.path().filename().string().rfind("table", 0) == 0 && e.path().extension() == ".csv")
            fs::copy_file(e.path(), ref / e.path().filename());
    write_text(ref / "tolerances.csv",
               "source,quantity,relative,absolute,reason\n"
               "Table 3,,0.10,,test\nTable 4,,0.10,,test\nTable 5,,0.10,,test\n"
               "Table 6,F_peak,0.10,,test\nTable 7,h_r_peak,,0.01,test\nTable 8,,0.10,,test\n");
    write_text(ref / "claims.csv",
               "id,source,statement,cases,metric,comparison,published,lower,upper,unit,"
               "tolerance_reason,how_compared\n"
               "C1,Text,R2 force below half of R1,mono-d10-a35-baffle,R2_over_R1_force,less_than,"
               "0.5,,,-,test,\n"
               "C2,Text,E_d_pb below 2%,mono-d10-a35-baffle,E_d_pb_final_frac,less_than,0.02,,,-,"
               "test,\n"
               "C3,Fig. 3b,E_d_pb in 0.5-2.5%,mono-d10-a35-baffle;bi-psd3-a35-baffle,"
               "E_d_pb_final_frac,range,,0.005,0.025,-,test,\n"
               "C4,Text,E_k max about 30%,mono-d8-a30-free,E_k_max_frac,approx,0.3,0.25,0.35,-,"
               "test,\n"
               "C5,Text,impulse larger for big particles,mono-d10-a35-baffle,impulse_R1,"
               "greater_than,1,,,-,test,\n"
               "C6,Text,E_k max about 30%,mono-d10-a35-free,E_k_max_frac,approx,0.3,0.25,0.35,-,"
               "test,\n"
               "C7,Fig. 5,force grows with N_Fr,bi-psd3-a35-baffle mono-d10-a35-baffle,"
               "F_R1_peak vs N_Fr,trend,1,,,-,test,\n");
    return ref;
}

// Published values used below (Tables 3–8): mono 10 mm 35°, bi PSD3 35°.
// `with_series_only`: also cases with time series but an empty summary (for the plots).
inline void make_results(const fs::path& res, bool with_series_only = false) {
    fs::create_directories(res);
    write_case(res, "mono-d10-a35-free",
               {{"u_f_max", 3.78},
                {"h_f_max", 0.050 * 1.02},
                {"N_Fr", 5.98 * 1.5},
                {"h_f_fro", 0.023},
                {"N_Fr_prime", 8.80},
                {"phi_f_at_max", 0.55},
                {"E_k_max_frac", 0.29}});
    write_case(res, "mono-d10-a35-baffle",
               {{"F_R1_peak", 213.80 * 1.05},
                {"F_R2_peak", 86.27 * 2.0},
                {"runup_R1_max", 0.260},
                {"runup_R2_max", 0.262 * 0.5},
                {"E_d_pb_final_frac", 0.01},
                {"static_share_R1_at_peak", 0.2}});
    write_case(res, "bi-psd3-a35-free",
               {{"u_f_max", 3.81}, {"h_f_max", 0.06}, {"N_Fr", 5.47}, {"phi_f_at_max", 0.55}});
    write_case(res, "bi-psd3-a35-baffle",
               {{"F_R1_peak", 215.55},
                {"F_R2_peak", 79.33},
                {"runup_R1_max", 0.282},
                {"E_d_pb_final_frac", 0.015},
                {"share_d16_R1_at_peak", 0.5}});
    // Incomplete and unfinished files: both must read `not run`.
    write_case(res, "mono-d7-a25-free", {{"u_f_max", 2.68}, {"h_f_max", 0.035}, {"N_Fr", 4.81}}, 0);
    write_case(res, "mono-d16-a45-baffle", {}, 1, true);
    if (with_series_only)
        for (const char* c : {"mono-d7-a35-baffle", "mono-d16-a25-baffle", "bi-psd5-a45-baffle"})
            write_case(res, c, {});
}

// ---- a trade study (results/tradeoff/<case>/tradeoff.json, docs in /tmp/tradeoff_format.md) --

// Wall times of the fixture's rungs (s): the reference, E5GPa, skin0.3 and quick are done,
// dt0.5 was not run. Front: quick (190 s, 24 %) -> E5GPa (300 s, 5.2 %) -> E50GPa (1000 s, 0).
// skin0.3 (450 s, 7 %) is dominated by E5GPa.
inline constexpr double kTradeWallRef = 1000, kTradeWallE5 = 300, kTradeWallSkin = 450,
                        kTradeWallQuick = 190;

inline bb::json::Value trade_rung(const std::string& name, const std::string& ladder,
                                  const std::string& status, double young, double dt_tr,
                                  bb::json::Value wall, const std::map<std::string, double>& err,
                                  const std::string& worst) {
    static const std::map<std::string, double> ref = {{"F_R1_peak", 250.0},
                                                      {"F_R2_peak", 90.0},
                                                      {"runup_R1_max", 0.26},
                                                      {"u_f_max", 3.9},
                                                      {"h_f_max", 0.05},
                                                      {"N_Fr", 5.6},
                                                      {"E_k_max_frac", 0.30},
                                                      {"E_d_pp_final_frac", 0.43},
                                                      {"E_d_pf_final_frac", 0.31},
                                                      {"E_d_pb_final_frac", 0.012},
                                                      {"psi_e", 0.31},
                                                      {"psi_m", 0.52}};
    bb::json::Object values, errors;
    for (const auto& [m, v] : ref) {
        const bool done = status == "done";
        auto it = err.find(m);
        const double e = it == err.end() ? 0.0 : it->second;
        values[m] = done ? bb::json::Value(v * (1 + e)) : bb::json::Value(nullptr);
        errors[m] = done ? bb::json::Value(e) : bb::json::Value(nullptr);
    }
    double max_abs = 0;
    for (const char* m : {"F_R1_peak", "F_R2_peak", "runup_R1_max", "u_f_max", "h_f_max", "N_Fr"})
        if (err.count(m)) max_abs = std::max(max_abs, std::fabs(err.at(m)));
    const bool done = status == "done";
    const bool has_wall = wall.is_number();
    bb::json::Object r{
        {"name", name},
        {"ladder", ladder},
        {"label", name + " (" + ladder + ")"},
        {"base", ladder == "reference" ? bb::json::Value(nullptr) : bb::json::Value("E50GPa")},
        {"status", status},
        {"young_modulus", young},
        {"dt", 1e-6 * std::sqrt(5e10 / young)},
        {"dt_over_rayleigh", dt_tr},
        {"periods", 1},
        {"skin_diameters", name == "skin0.3" ? 0.3 : 0.1},
        {"sample_interval", 0.001},
        {"seed", 1},
        {"wall_time", wall},
        {"particle_steps", has_wall ? bb::json::Value(wall.number() * 6.0e7) : nullptr},
        {"speedup", has_wall ? bb::json::Value(kTradeWallRef / wall.number()) : nullptr},
        {"values", values},
        {"error_vs_reference", errors},
        {"effect_vs_base", errors},
        {"max_abs_error", done ? bb::json::Value(max_abs) : nullptr},
        {"max_abs_error_metric", done && !worst.empty() ? bb::json::Value(worst) : nullptr}};
    return r;
}

inline void write_tradeoff(const fs::path& file, const std::string& case_name,
                           const std::string& reference = "E50GPa",
                           const std::string& note = "paper physics at 1 baffle period") {
    using bb::json::Array;
    using bb::json::Value;
    Array metrics, headline;
    for (const char* m :
         {"F_R1_peak", "F_R2_peak", "runup_R1_max", "u_f_max", "h_f_max", "N_Fr", "E_k_max_frac",
          "E_d_pp_final_frac", "E_d_pf_final_frac", "E_d_pb_final_frac", "psi_e", "psi_m"})
        metrics.push_back(m);
    for (size_t i = 0; i < 6; ++i) headline.push_back(metrics[i]);
    Array rungs{
        // As the writer does: the first headline metric named at a max error of 0.
        trade_rung(reference, "reference", "done", 5e10, 0.166, kTradeWallRef, {}, "F_R1_peak"),
        trade_rung("E5GPa", "young", "done", 5e9, 0.166, kTradeWallE5,
                   {{"F_R1_peak", 0.052},
                    {"F_R2_peak", -0.031},
                    {"runup_R1_max", 0.012},
                    {"u_f_max", 0.004},
                    {"h_f_max", -0.0035},
                    {"N_Fr", 0.008},
                    {"E_k_max_frac", 0.021},
                    {"psi_e", -0.15}},
                   "F_R1_peak"),
        trade_rung("skin0.3", "skin", "done", 5e10, 0.166, kTradeWallSkin,
                   {{"F_R1_peak", 0.02}, {"N_Fr", -0.07}}, "N_Fr"),
        trade_rung("quick", "profile", "done", 5e7, 0.166, kTradeWallQuick,
                   {{"F_R1_peak", 0.24}, {"F_R2_peak", 0.18}, {"N_Fr", -0.11}}, "F_R1_peak"),
        trade_rung("dt0.5", "dt", "not run", 5e10, 0.083, Value(nullptr), {}, "")};
    fs::create_directories(file.parent_path());
    bb::json::write_file(file.string(), bb::json::Object{{"case", case_name},
                                                         {"generated", "2026-12-14T06:10:00Z"},
                                                         {"revision", "abc1234-trade"},
                                                         {"machine", "fixture-host, 2 cores"},
                                                         {"reference", reference},
                                                         {"reference_note", note},
                                                         {"metrics", metrics},
                                                         {"headline_metrics", headline},
                                                         {"rungs", rungs}});
}

}  // namespace bbtest
