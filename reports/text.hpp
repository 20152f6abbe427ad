#pragma once
// Small text helpers shared by the table and claim comparisons (reports/ only).
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <string>

namespace bb::report::text {

inline std::string trim(const std::string& s) {
    const size_t a = s.find_first_not_of(" \t\r\n"), b = s.find_last_not_of(" \t\r\n");
    return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

// "%.4g": how every number of a comparison row is shown.
inline std::string num(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.4g", v);
    return buf;
}

// 100 v by the printf format `f` (a per-cent figure), `none` when v is absent or not finite.
inline std::string percent(std::optional<double> v, const char* f = "%+.1f %%",
                           const char* none = "—") {
    if (!v || !std::isfinite(*v)) return none;
    char buf[48];
    std::snprintf(buf, sizeof buf, f, 100 * *v);
    return buf;
}

// The whole (trimmed) text as one number, else nullopt.
inline std::optional<double> parse_num(const std::string& s) {
    const std::string t = trim(s);
    if (t.empty()) return std::nullopt;
    try {
        size_t pos = 0;
        const double v = std::stod(t, &pos);
        if (pos != t.size()) return std::nullopt;
        return v;
    } catch (const std::exception&) {
        return std::nullopt;
    }
}

// Half a unit of the last printed digit of a number as printed ("0.0281" -> 5e-5, "9.3" ->
// 0.05, "96" -> 0.5): the rounding the printed value carries. nullopt if `s` is not a number.
inline std::optional<double> half_unit_of_last_digit(const std::string& s) {
    const std::string t = trim(s);
    if (!parse_num(t)) return std::nullopt;
    if (t.find_first_of("eE") != std::string::npos) return std::nullopt;
    const size_t dot = t.find('.');
    const int decimals = dot == std::string::npos ? 0 : int(t.size() - dot - 1);
    double unit = 1.0;
    for (int i = 0; i < decimals; ++i) unit /= 10.0;
    return 0.5 * unit;
}

inline std::string field(const std::map<std::string, std::string>& r, const std::string& k) {
    auto it = r.find(k);
    return it == r.end() ? "" : trim(it->second);
}

}  // namespace bb::report::text
