#include "fit_file.hpp"

#include <set>

#include "io/error.hpp"

namespace bb::fit {

const std::vector<CoefficientSlot>& coefficient_slots() {
    static const std::vector<CoefficientSlot> s = {
        {"psi_e", "a", "Eq. 19 constant", &jet::Coefficients::psi_e_a},
        {"psi_e", "b", "Eq. 19 slope of S_B/d", &jet::Coefficients::psi_e_b},
        {"psi_m", "c", "Eq. 20 constant", &jet::Coefficients::psi_m_c},
        {"psi_m", "d", "Eq. 20 slope of N_Fr", &jet::Coefficients::psi_m_d},
        {"psi_m", "k", "Eq. 20 S_B/d factor", &jet::Coefficients::psi_m_k},
        {"alpha0", "p", "Eq. 21 factor", &jet::Coefficients::alpha0_p},
        {"alpha0", "q", "Eq. 21 exponent", &jet::Coefficients::alpha0_q},
    };
    return s;
}

jet::Coefficients FitFile::apply(jet::Coefficients base) const {
    for (const auto& c : coefficients)
        for (const auto& s : coefficient_slots())
            if (c.section == s.section && c.name == s.name) base.*(s.field) = c.value;
    return base;
}

json::Value with_header(json::Value fit, const std::string& source,
                        const std::vector<std::string>& cases_used) {
    json::Array used;
    for (const auto& c : cases_used) used.push_back(c);
    fit["format_version"] = kFitFormatVersion;
    fit["source"] = source;
    fit["cases_used"] = used;
    return fit;
}

namespace {
const json::Value* member(const json::Value& v, const std::string& key) {
    return v.is_object() && v.has(key) ? &v.at(key) : nullptr;
}
}  // namespace

FitFile read_fit_file(const json::Value& doc) {
    FitFile f;
    f.body = doc;
    if (!doc.is_object()) throw UserError("fit output is not a JSON object");
    if (const auto* v = member(doc, "format_version"); v && v->is_number()) {
        f.format_version = static_cast<int>(v->number());
        if (f.format_version != kFitFormatVersion)
            throw UserError("fit output has format " + std::to_string(f.format_version) +
                            ", this program reads " + std::to_string(kFitFormatVersion) +
                            ": run `bafflebench fit` again");
    }
    f.source = doc.get("source", std::string());
    if (const auto* u = member(doc, "cases_used"); u && u->is_array())
        for (const auto& c : u->array())
            if (c.is_string()) f.cases_used.push_back(c.string());
    for (const std::string section : {"psi_e", "psi_m", "alpha0"}) {
        const json::Value* sec = member(doc, section);
        const json::Value* coef = sec ? member(*sec, "coefficients") : nullptr;
        if (!coef || !coef->is_object()) continue;
        std::set<std::string> known;
        for (const auto& s : coefficient_slots()) {
            if (section != s.section) continue;
            known.insert(s.name);
            const json::Value* v = member(*coef, s.name);
            if (!v || !v->is_number()) continue;
            NamedCoefficient c{section, s.name, s.meaning, v->number()};
            if (const auto* e = member(*sec, "std_errors"); e && member(*e, s.name))
                if (const auto& x = e->at(s.name); x.is_number())
                    c.std_error = x.number(), c.has_std_error = true;
            if (const auto* p = member(*sec, "published"); p && member(*p, s.name))
                if (const auto& x = p->at(s.name); x.is_number())
                    c.published = x.number(), c.has_published = true;
            f.coefficients.push_back(c);
        }
        for (const auto& [k, v] : coef->object())
            if (!known.count(k))
                f.problems.push_back(section + " coefficient '" + k + "' is not one of its names");
    }
    return f;
}

}  // namespace bb::fit
