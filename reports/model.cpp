#include "model.hpp"

#include <cmath>
#include <filesystem>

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

// Maps a section's coefficient names onto equation slots by matching its "published" values to
// the paper's numbers; without "published", the keys are taken in order (a, b, c, ...).
void map_section(const json::Value& sec, const std::vector<double>& paper,
                 const std::vector<std::string>& slot_names, const std::string& equation,
                 FitSummary& fs, std::vector<std::optional<double>>& slots, bool& complete) {
    const json::Value* coeffs = sec.has("coefficients") ? &sec.at("coefficients") : nullptr;
    const json::Value* errs = sec.has("std_errors") ? &sec.at("std_errors") : nullptr;
    const json::Value* pub = sec.has("published") ? &sec.at("published") : nullptr;
    if (sec.has("rms") && sec.at("rms").is_number())
        fs.rms.push_back({equation, sec.at("rms").number()});
    slots.assign(paper.size(), std::nullopt);
    if (!coeffs || !coeffs->is_object()) {
        complete = false;
        return;
    }
    size_t order = 0;
    for (const auto& [k, v] : coeffs->object()) {
        FitCoefficient fc;
        fc.equation = equation;
        fc.name = k;
        if (v.is_number()) fc.ours = v.number();
        if (errs && errs->is_object() && errs->has(k) && errs->at(k).is_number())
            fc.std_error = errs->at(k).number();
        if (pub && pub->is_object() && pub->has(k) && pub->at(k).is_number())
            fc.published = pub->at(k).number();
        // Which slot?
        int slot = -1;
        bool flip = false;
        if (fc.published) {
            for (size_t i = 0; i < paper.size(); ++i) {
                const double p = paper[i];
                if (std::fabs(*fc.published - p) <= 1e-3 * std::fabs(p)) slot = int(i);
                if (std::fabs(*fc.published + p) <= 1e-3 * std::fabs(p)) {
                    slot = int(i);
                    flip = true;
                }
            }
        } else if (order < paper.size()) {
            slot = int(order);
        }
        ++order;
        if (slot >= 0 && fc.ours) slots[slot] = flip ? -*fc.ours : *fc.ours;
        if (slot >= 0 && !fc.published) fc.published = paper[slot];
        if (slot >= 0) fc.name += " (" + slot_names[slot] + ")";
        fs.coefficients.push_back(fc);
    }
    for (const auto& s : slots) complete = complete && s.has_value();
}

}  // namespace

FitSummary read_fit(const std::string& path) {
    FitSummary fs;
    fs.path = path;
    if (path.empty() || !std::filesystem::exists(path)) {
        fs.note = "no fit output at " + path + " (run `bafflebench fit`)";
        return fs;
    }
    json::Value v;
    try {
        v = json::parse_file(path);
    } catch (const std::exception& e) {
        fs.note = std::string("fit output unreadable: ") + e.what();
        return fs;
    }
    if (!v.is_object()) {
        fs.note = "fit output is not a JSON object";
        return fs;
    }
    fs.present = true;
    fs.source = v.get("source", std::string());
    JetCoefficients ours;
    bool any = false;
    std::vector<std::optional<double>> slots;
    if (v.has("psi_e") && v.at("psi_e").is_object()) {
        bool complete = true;
        map_section(v.at("psi_e"), {0.116, 0.0281}, {"Eq. 19 constant", "Eq. 19 slope of S_B/d"},
                    "Eq. 19 (Psi_e)", fs, slots, complete);
        if (slots[0]) ours.e0 = *slots[0], any = true;
        if (slots[1]) ours.e1 = *slots[1], any = true;
    }
    if (v.has("psi_m") && v.at("psi_m").is_object()) {
        bool complete = true;
        map_section(v.at("psi_m"), {0.26, 0.0388, 0.11},
                    {"Eq. 20 constant", "Eq. 20 slope of N_Fr", "Eq. 20 S_B/d factor"},
                    "Eq. 20 (Psi_m)", fs, slots, complete);
        if (slots[0]) ours.m0 = *slots[0], any = true;
        if (slots[1]) ours.m1 = *slots[1], any = true;
        if (slots[2]) ours.m2 = *slots[2], any = true;
    }
    if (v.has("alpha0") && v.at("alpha0").is_object()) {
        bool complete = true;
        // Exponent -1.9: a published +1.9 is read as alpha_0 = a N^-b and flipped.
        map_section(v.at("alpha0"), {9.3, -1.9}, {"Eq. 21 factor", "Eq. 21 exponent"},
                    "Eq. 21 (alpha_0)", fs, slots, complete);
        if (slots[0]) ours.a0 = *slots[0], any = true;
        if (slots[1]) ours.a1 = *slots[1], any = true;
    }
    if (any) fs.ours = ours;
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
