#include "catalog.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "io/error.hpp"
#include "reference_tables.hpp"

namespace bb::exp {

namespace {
std::string num(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

size_t edit_distance(const std::string& a, const std::string& b) {
    std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
        cur[0] = i;
        for (size_t j = 1; j <= b.size(); ++j)
            cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
        std::swap(prev, cur);
    }
    return prev[b.size()];
}

// The entries of parent[key] (named `where` + key in messages), each checked: no duplicate, numbers
// finite and within (lo, hi), texts among `allowed` when it is given.
const json::Array& checked_list(const json::Value& parent, const std::string& key,
                                const std::string& where, double lo, double hi,
                                const std::vector<std::string>& allowed = {}) {
    const json::Array& list = parent.at(key).array(where + key);
    if (list.empty()) throw UserError(where + key + " is empty");
    for (size_t i = 0; i < list.size(); ++i) {
        const std::string at = where + key + "[" + std::to_string(i) + "]";
        if (list[i].is_number()) {
            const double v = list[i].number(at);
            if (!(std::isfinite(v) && v > lo && v < hi))
                throw UserError(at + ": " + num(v) + " is not within (" + num(lo) + ", " + num(hi) +
                                ")");
        } else {
            const std::string& s = list[i].string(at);
            if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), s) == allowed.end())
                throw UserError(at + ": '" + s + "' is not one of the known values");
        }
        for (size_t j = 0; j < i; ++j)
            if (json::dump(list[j], -1) == json::dump(list[i], -1))
                throw UserError(at + " repeats entry " + std::to_string(j) + " (" +
                                json::dump(list[i], -1) + "): it would make the same case twice");
    }
    return list;
}

std::vector<Case> build() {
    return load_catalog((std::filesystem::path(experiments_dir()) / "catalog.json").string());
}
}  // namespace

std::vector<Case> load_catalog(const std::string& path) {
    const json::Value cat = json::parse_file(path);
    json::check_keys(cat, {"mono", "bi", "variants", "sets"}, path);
    json::check_keys(cat.at("mono"), {"diameters_mm", "slopes_deg"}, path + ": mono");
    json::check_keys(cat.at("bi"), {"psds", "diameters_mm", "slopes_deg"}, path + ": bi");
    checked_list(cat.at("mono"), "diameters_mm", path + ": mono.", 0, 1000);
    checked_list(cat.at("mono"), "slopes_deg", path + ": mono.", 0, 90);
    checked_list(cat.at("bi"), "psds", path + ": bi.", 0, 0,
                 {"PSD1", "PSD2", "PSD3", "PSD4", "PSD5", "PSD6"});
    checked_list(cat.at("bi"), "diameters_mm", path + ": bi.", 0, 1000);
    checked_list(cat.at("bi"), "slopes_deg", path + ": bi.", 0, 90);
    checked_list(cat, "variants", path + ": ", 0, 0, {"baffle", "free"});
    std::vector<Case> out;
    const auto& mono = cat.at("mono");
    const auto& variants = cat.at("variants").array("variants");
    for (const auto& d : mono.at("diameters_mm").array("diameters_mm"))
        for (const auto& a : mono.at("slopes_deg").array("slopes_deg"))
            for (const auto& v : variants) {
                Case c;
                c.family = "mono";
                c.diameter_mm = d.number();
                c.slope_deg = a.number();
                c.variant = v.string();
                c.mix = {{c.diameter_mm * 1e-3, 1.0}};
                c.name = "mono-d" + num(c.diameter_mm) + "-a" + num(c.slope_deg) + "-" + c.variant;
                out.push_back(c);
            }
    const auto& bi = cat.at("bi");
    const auto rows = ref::load("table2_psd.csv", ref::reference_dir());
    for (const auto& p : bi.at("psds").array("psds"))
        for (const auto& a : bi.at("slopes_deg").array("slopes_deg"))
            for (const auto& v : variants) {
                Case c;
                c.family = "bi";
                c.psd = p.string();
                c.slope_deg = a.number();
                c.variant = v.string();
                double total = 0;
                for (const auto& d : bi.at("diameters_mm").array("diameters_mm")) {
                    const double f =
                        ref::value(rows, {"mass_fraction", "bi", d.number(), c.psd, {}, ""});
                    c.mix.push_back({d.number() * 1e-3, f});
                    total += f;
                }
                if (std::fabs(total - 1) > 1e-6)
                    throw UserError("Table 2 fractions of " + c.psd + " sum to " + num(total));
                std::string lower = c.psd;
                std::transform(lower.begin(), lower.end(), lower.begin(), ::tolower);
                c.name = "bi-" + lower + "-a" + num(c.slope_deg) + "-" + c.variant;
                out.push_back(c);
            }
    return out;
}

std::string experiments_dir() {
    if (const char* env = std::getenv("BAFFLEBENCH_EXPERIMENTS_DIR")) return env;
    return std::string(BB_SOURCE_DIR) + "/experiments";
}

std::string Case::twin() const {
    return name.substr(0, name.rfind('-') + 1) + (baffles() ? "free" : "baffle");
}
double Case::max_diameter() const {
    double d = 0;
    for (const auto& s : mix) d = std::max(d, s.diameter);
    return d;
}
double Case::min_diameter() const {
    double d = 1e9;
    for (const auto& s : mix) d = std::min(d, s.diameter);
    return d;
}
double Case::mean_diameter() const { return delta > 0 ? delta : mass_mean_diameter(); }
double Case::mass_mean_diameter() const {
    double d = 0;
    for (const auto& s : mix) d += s.mass_fraction * s.diameter;
    return d;
}
double Case::number_mean_diameter() const {
    double n = 0, nd = 0;
    for (const auto& s : mix) {
        const double k = s.mass_fraction / (s.diameter * s.diameter * s.diameter);
        n += k;
        nd += k * s.diameter;
    }
    return n > 0 ? nd / n : 0;
}
std::string Case::size_key() const { return family == "mono" ? "d" + num(diameter_mm) : psd; }

std::vector<std::string> Case::feeds() const {
    const std::string slope = num(slope_deg) + " deg";
    if (family == "mono") {
        const std::string col = num(diameter_mm) + " mm";
        if (baffles())
            return {"Table 6 " + col + " " + slope + " R1, R2",
                    "Table 7 " + col + " " + slope + " R1, R2"};
        return {"Table 3 " + col + " " + slope, "Table 4 " + col + " " + slope};
    }
    if (baffles()) return {"Table 8 " + psd + " " + slope + " F R1, R2, h_r"};
    return {"Table 5 " + psd + " " + slope};
}

const std::vector<Case>& all_cases() {
    static const std::vector<Case> cases = build();
    return cases;
}

const Case& find_case(const std::string& name) {
    const auto& cases = all_cases();
    for (const auto& c : cases)
        if (c.name == name) return c;
    std::vector<std::pair<size_t, std::string>> d;
    for (const auto& c : cases) d.emplace_back(edit_distance(name, c.name), c.name);
    std::sort(d.begin(), d.end());
    std::string msg = "unknown case '" + name + "'; nearest: ";
    for (size_t i = 0; i < 3 && i < d.size(); ++i) msg += (i ? ", " : "") + d[i].second;
    throw UserError(msg + " (bafflebench list shows all 96)");
}

std::vector<Case> case_set(const std::vector<std::string>& names) {
    std::vector<Case> out;
    // Each case once, where first named: a case named twice ran twice, or raced itself.
    const auto add = [&out](const Case& c) {
        for (const Case& o : out)
            if (o.name == c.name) return;
        out.push_back(c);
    };
    const json::Value cat =
        json::parse_file((std::filesystem::path(experiments_dir()) / "catalog.json").string());
    for (const auto& n : names) {
        if (n == "full") {
            for (const Case& c : all_cases()) add(c);
        } else if (cat.at("sets").has(n)) {
            for (const auto& c : cat.at("sets").at(n).array(n)) add(find_case(c.string()));
        } else {
            add(find_case(n));
        }
    }
    return out;
}

json::Value case_json(const Case& c) {
    json::Array mix;
    for (const auto& s : c.mix)
        mix.push_back(json::Object{{"diameter_m", s.diameter}, {"mass_fraction", s.mass_fraction}});
    json::Array feeds;
    for (const auto& f : c.feeds()) feeds.push_back(f);
    json::Object o{{"name", c.name},       {"family", c.family}, {"slope_deg", c.slope_deg},
                   {"variant", c.variant}, {"mix", mix},         {"feeds", feeds}};
    if (c.family == "mono") o["diameter_mm"] = c.diameter_mm;
    if (c.family == "bi") o["psd"] = c.psd;
    return o;
}

}  // namespace bb::exp
