#pragma once
// results/fit.json as a typed file: the fit's source, the cases it used and each coefficient of
// Eqs. 19-21 by name with its standard error and published value. Written by `bafflebench fit`
// (both sources), read by the report; a coefficient is known by its name (psi_e a, b; psi_m c,
// d, k; alpha0 p, q: fits.hpp), never by its value.
#include <string>
#include <vector>

#include "io/json.hpp"
#include "jet_model.hpp"

namespace bb::fit {

inline constexpr int kFitFormatVersion = 2;

// One named coefficient slot of the jet model.
struct CoefficientSlot {
    const char* section;  // "psi_e", "psi_m", "alpha0" (the fit.json section)
    const char* name;     // "a", "b", ... (fits.hpp's names)
    const char* meaning;  // "Eq. 19 constant", ...
    double jet::Coefficients::*field;
};
const std::vector<CoefficientSlot>& coefficient_slots();

struct NamedCoefficient {
    std::string section, name, meaning;
    double value = 0, std_error = 0, published = 0;
    bool has_std_error = false, has_published = false;
};

struct FitFile {
    int format_version = 0;  // 0: a hand-written file without one
    std::string source;      // "results" or "published"
    std::vector<std::string> cases_used;
    std::vector<NamedCoefficient> coefficients;  // the fitted ones, in slot order
    std::vector<std::string> problems;           // what could not be read (unknown names, ...)
    json::Value body;                            // the whole file (points, assumptions, ...)
    // `base` with every fitted coefficient put in its slot.
    jet::Coefficients apply(jet::Coefficients base = {}) const;
};

// The fit's JSON with the typed header added (format_version, source, cases_used).
json::Value with_header(json::Value fit, const std::string& source,
                        const std::vector<std::string>& cases_used);
// Reads a fit.json document. Throws bb::UserError for another format_version.
FitFile read_fit_file(const json::Value& doc);

}  // namespace bb::fit
