#pragma once
// The case catalog: experiments/catalog.json expanded into the paper's 96 named cases.
#include <string>
#include <vector>

#include "io/json.hpp"

namespace bb::exp {

struct Species {
    double diameter = 0;       // m
    double mass_fraction = 1;  // Table 2 read as mass fractions
};

struct Case {
    std::string name;        // mono-d10-a35-baffle, bi-psd3-a45-free
    std::string family;      // mono | bi
    double diameter_mm = 0;  // mono only (0 for bi)
    std::string psd;         // PSD1..6 for bi
    double slope_deg = 0;
    std::string variant;  // baffle | free
    std::vector<Species> mix;
    // > 0: the diameter delta as the choice `delta` reads it (experiments/CHOICES.md); 0: the
    // mass-weighted mean, the default. mean_diameter() returns it.
    double delta = 0;
    bool baffles() const { return variant == "baffle"; }
    std::string twin() const;  // the other variant's name
    double max_diameter() const;
    double min_diameter() const;
    double mean_diameter() const;            // delta: mass-weighted unless `delta` says otherwise
    double mass_mean_diameter() const;       // sum w_k d_k, w the mass fractions
    double number_mean_diameter() const;     // sum n_k d_k, n_k proportional to w_k / d_k^3
    std::string size_key() const;            // d10 or psd3: what the settled packing depends on
    std::vector<std::string> feeds() const;  // published table cells this case feeds
};

// experiments/ folder (the source tree's, recorded at build time; $BAFFLEBENCH_EXPERIMENTS_DIR
// overrides).
std::string experiments_dir();

const std::vector<Case>& all_cases();
// The cases of a catalog file (all_cases reads <experiments_dir>/catalog.json once). Throws
// bb::UserError naming the entry for an unknown or repeated key, a repeated, non-finite or
// out-of-range diameter or slope (a slope of -45 made "mono-d7-a-45-baffle"), an unknown PSD or
// variant.
std::vector<Case> load_catalog(const std::string& path);
// Throws bb::UserError naming the nearest valid names for an unknown case.
const Case& find_case(const std::string& name);
// A named set from catalog.json ("quick", "smoke"), "full" (all 96), or explicit names; each case
// once, in the order first named.
std::vector<Case> case_set(const std::vector<std::string>& names_or_set);

json::Value case_json(const Case& c);

}  // namespace bb::exp
