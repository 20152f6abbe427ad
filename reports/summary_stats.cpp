// Per-table error statistics of the report (summary_stats.hpp).
#include "summary_stats.hpp"

#include <algorithm>
#include <cmath>

#include "noise.hpp"
#include "tradeoff.hpp"

namespace bb::report {

std::optional<double> quantile(std::vector<double> v, double p) {
    if (v.empty()) return std::nullopt;
    std::sort(v.begin(), v.end());
    const double h = (double(v.size()) - 1.0) * std::clamp(p, 0.0, 1.0);
    const size_t lo = size_t(std::floor(h));
    if (lo + 1 >= v.size()) return v.back();
    return v[lo] + (h - double(lo)) * (v[lo + 1] - v[lo]);
}

namespace {

bool is_table_group(const std::string& g) { return g.rfind("Table ", 0) == 0; }

// The signed relative error of a judged row, from its published and our values (a row's
// `difference` is absolute where its tolerance is absolute only).
std::optional<double> relative_error(const Row& r) {
    if (r.status != status::kPass && r.status != status::kFail) return std::nullopt;
    if (!r.ours || !r.published || *r.published == 0) return std::nullopt;
    const double e = (*r.ours - *r.published) / std::fabs(*r.published);
    return std::isfinite(e) ? std::optional<double>(e) : std::nullopt;
}

json::Value opt(std::optional<double> v) {
    if (!v || !std::isfinite(*v)) return nullptr;
    return *v;
}

}  // namespace

std::vector<ErrorStats> summary_stats(const std::vector<Row>& rows) {
    std::vector<ErrorStats> out;
    std::vector<std::vector<double>> errors, sigma_d;
    for (const auto& r : rows) {
        if (!is_table_group(r.group)) continue;
        const std::string q = r.quantity.empty() ? r.key : r.quantity;
        auto it = std::find_if(out.begin(), out.end(), [&](const ErrorStats& s) {
            return s.group == r.group && s.quantity == q;
        });
        if (it == out.end()) {
            ErrorStats s;
            s.group = r.group, s.quantity = q, s.unit = r.unit, s.band = r.tolerance;
            s.metric = r.metric;
            s.variant =
                r.case_name.size() > 5 && r.case_name.substr(r.case_name.size() - 5) == "-free"
                    ? "free"
                    : "baffle";
            if (r.tolerance.find("% rel") != std::string::npos && r.tolerance_value)
                s.tolerance_rel = r.tolerance_value;
            out.push_back(s);
            errors.emplace_back();
            sigma_d.emplace_back();
            it = out.end() - 1;
        }
        const size_t i = size_t(it - out.begin());
        ++it->cells;
        if (const auto e = relative_error(r)) {
            ++it->compared;
            it->within += r.status == status::kPass;
            errors[i].push_back(*e);
        }
        if (r.noise_verdict == noise::kConsistent || r.noise_verdict == noise::kDiffers) {
            ++it->noise_judged;
            it->consistent += r.noise_verdict == noise::kConsistent;
            it->differs += r.noise_verdict == noise::kDiffers;
            if (r.sigma_d) sigma_d[i].push_back(*r.sigma_d);
        }
    }
    for (size_t i = 0; i < out.size(); ++i) {
        auto& s = out[i];
        const auto& e = errors[i];
        s.median = quantile(e, 0.5), s.q1 = quantile(e, 0.25), s.q3 = quantile(e, 0.75);
        s.min = quantile(e, 0.0), s.max = quantile(e, 1.0);
        if (const auto t = noise::t_interval(e))
            s.mean = t->mean, s.ci_low = t->low, s.ci_high = t->high;
        s.sigma_d_median = quantile(sigma_d[i], 0.5);
    }
    return out;
}

json::Value summary_stats_json(const std::vector<ErrorStats>& stats) {
    json::Array out;
    for (const auto& s : stats)
        out.push_back(
            json::Object{{"group", s.group},
                         {"quantity", s.quantity},
                         {"unit", s.unit},
                         {"band", s.band},
                         {"cells", s.cells},
                         {"compared", s.compared},
                         {"within", s.within},
                         {"median", opt(s.median)},
                         {"q1", opt(s.q1)},
                         {"q3", opt(s.q3)},
                         {"iqr", opt(s.iqr())},
                         {"min", opt(s.min)},
                         {"max", opt(s.max)},
                         {"mean", opt(s.mean)},
                         {"ci_low", opt(s.ci_low)},
                         {"ci_high", opt(s.ci_high)},
                         {"ci", "95 % Student-t interval of the mean over the compared cells"},
                         {"noise_judged", s.noise_judged},
                         {"consistent", s.consistent},
                         {"differs", s.differs},
                         {"sigma_d_median", opt(s.sigma_d_median)},
                         {"verdict", noise::quantity_verdict(s)}});
    return out;
}

std::string within_text(const ErrorStats& s) {
    if (s.compared == 0) return "none compared (" + std::to_string(s.cells) + " cells)";
    std::string t = std::to_string(s.within) + " of " + std::to_string(s.compared) + " within " +
                    (s.band.empty() ? std::string("the band") : s.band);
    if (s.compared < s.cells) t += " (" + std::to_string(s.cells) + " cells)";
    return t;
}

std::string spread_text(const ErrorStats& s) {
    if (!s.median) return "—";
    return "median " + percent(s.median) + ", IQR " + percent(s.q1) + " … " + percent(s.q3);
}

}  // namespace bb::report
