#include "model.hpp"

#include <cmath>
#include <filesystem>

#include "fit_file.hpp"
#include "jet_model.hpp"

namespace bb::report {

namespace {
jet::Coefficients to_jet(const JetCoefficients& c) {
    jet::Coefficients j;
    j.psi_e_a = c.e0;
    j.psi_e_b = c.e1;
    j.psi_m_c = c.m0;
    j.psi_m_d = c.m1;
    j.psi_m_k = c.m2;
    j.alpha0_p = c.a0;
    j.alpha0_q = c.a1;
    return j;
}
}  // namespace

// The equations themselves are fitting/jet_model.hpp's; invalid inputs give NaN here (a point
// the model cannot evaluate is left off the plot rather than stopping the report).
double model_psi_e(const JetCoefficients& c, double sb_over_d) {
    return jet::psi_e(sb_over_d, to_jet(c));
}

double model_psi_m(const JetCoefficients& c, double n_fr, double sb_over_d) {
    return jet::psi_m(n_fr, sb_over_d, to_jet(c));
}

double model_hr_over_hf(const JetCoefficients& c, double n_fr, double sb_over_d) {
    try {
        const auto j = to_jet(c);
        return jet::runup_ratio(
            n_fr, jet::psi_e(sb_over_d, j),
            jet::psi_u(jet::psi_e(sb_over_d, j), jet::psi_m(n_fr, sb_over_d, j)));
    } catch (const std::exception&) {
        return NAN;
    }
}

double model_alpha_dyn(const JetCoefficients& c, double n_fr, double sb_over_d, bool with_alpha0) {
    try {
        const auto j = to_jet(c);
        const double hr = model_hr_over_hf(c, n_fr, sb_over_d);
        return jet::alpha_dyn(n_fr, jet::psi_m(n_fr, sb_over_d, j), std::isfinite(hr) ? hr : 0.0,
                              with_alpha0 ? jet::alpha0(n_fr, j) : 0.0);
    } catch (const std::exception&) {
        return NAN;
    }
}

namespace {
const char* equation_of(const std::string& section) {
    return section == "psi_e"   ? "Eq. 19 (Psi_e)"
           : section == "psi_m" ? "Eq. 20 (Psi_m)"
                                : "Eq. 21 (alpha_0)";
}
}  // namespace

FitSummary read_fit(const std::string& path) {
    FitSummary fs;
    fs.path = path;
    if (path.empty() || !std::filesystem::exists(path)) {
        fs.note = "no fit output at " + path + " (run `bafflebench fit`)";
        return fs;
    }
    fit::FitFile f;
    try {
        f = fit::read_fit_file(json::parse_file(path));
    } catch (const std::exception& e) {
        fs.note = std::string("fit output unreadable: ") + e.what();
        return fs;
    }
    const json::Value& v = f.body;
    fs.present = true;
    fs.source = f.source;
    fs.cases_used = f.cases_used;
    for (const auto& p : f.problems) fs.note += (fs.note.empty() ? "" : "; ") + p;
    // Each coefficient by its name (fit_file.hpp), never by its value.
    for (const auto& c : f.coefficients) {
        FitCoefficient fc;
        fc.equation = equation_of(c.section);
        fc.name = c.name + " (" + c.meaning + ")";
        fc.ours = c.value;
        if (c.has_std_error) fc.std_error = c.std_error;
        if (c.has_published) fc.published = c.published;
        fs.coefficients.push_back(fc);
    }
    for (const char* section : {"psi_e", "psi_m", "alpha0"})
        if (v.has(section) && v.at(section).is_object() && v.at(section).has("rms") &&
            v.at(section).at("rms").is_number())
            fs.rms.push_back({equation_of(section), v.at(section).at("rms").number()});
    if (!f.coefficients.empty()) {
        const jet::Coefficients j = f.apply();
        fs.ours = JetCoefficients{j.psi_e_a, j.psi_e_b,  j.psi_m_c, j.psi_m_d,
                                  j.psi_m_k, j.alpha0_p, j.alpha0_q};
    }
    if (v.has("alpha0") && v.at("alpha0").is_object() && v.at("alpha0").has("points") &&
        v.at("alpha0").at("points").is_array()) {
        for (const auto& p : v.at("alpha0").at("points").array()) {
            if (!p.is_object()) continue;
            const double d = p.get("diameter_mm", NAN), n = p.get("froude", NAN);
            const double a = p.get("alpha_dyn_measured", NAN), phi = p.get("phi_f", NAN);
            if (std::isfinite(d) && std::isfinite(n) && std::isfinite(a))
                fs.alpha_points.push_back({d, n, a, phi});
        }
    }
    for (const char* section : {"psi_e", "psi_m", "alpha0"}) {
        if (!v.has(section) || !v.at(section).is_object() || !v.at(section).has("points") ||
            !v.at(section).at("points").is_array())
            continue;
        for (const auto& p : v.at(section).at("points").array()) {
            if (!p.is_object()) continue;
            FitSummary::Point pt{section, p.get("case", std::string()), {}};
            for (const auto& [k, x] : p.object())
                if (x.is_number()) pt.values[k] = x.number();
            fs.points.push_back(std::move(pt));
        }
    }
    if (v.has("assumptions") && v.at("assumptions").is_object()) {
        for (const auto& [k, a] : v.at("assumptions").object())
            fs.assumptions.push_back({k, a.is_string() ? a.string() : json::dump(a, -1)});
    }
    return fs;
}

}  // namespace bb::report
