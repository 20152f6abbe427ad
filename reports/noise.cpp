// The noise model and the noise verdict (noise.hpp).
#include "noise.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <set>

#include "catalog.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "reference_tables.hpp"
#include "registry.hpp"
#include "text.hpp"

namespace bb::report::noise {

namespace fs = std::filesystem;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double mean_of(const std::vector<double>& x) {
    double s = 0;
    for (double v : x) s += v;
    return s / double(x.size());
}

}  // namespace

// ---- statistics ---------------------------------------------------------------------------------

std::optional<MeanInterval> t_interval(const std::vector<double>& x, double level) {
    if (x.size() < 2) return std::nullopt;
    MeanInterval m;
    m.n = int(x.size());
    m.mean = mean_of(x);
    double ss = 0;
    for (double v : x) ss += (v - m.mean) * (v - m.mean);
    m.sd = std::sqrt(ss / double(m.n - 1));
    const boost::math::students_t t(double(m.n - 1));
    const double q = boost::math::quantile(t, 1 - (1 - level) / 2);
    const double half = q * m.sd / std::sqrt(double(m.n));
    m.low = m.mean - half, m.high = m.mean + half;
    return m;
}

std::optional<double> Replicas::rel_variance() const {
    if (values.size() < 2) return std::nullopt;
    const double m = mean_of(values);
    if (m == 0 || !std::isfinite(m)) return std::nullopt;
    double ss = 0;
    for (double v : values) ss += (v - m) * (v - m);
    return ss / (double(values.size() - 1) * m * m);
}

std::optional<Pooled> pooled_sigma(const std::vector<Replicas>& groups, double level) {
    double num = 0;
    Pooled p;
    for (const auto& g : groups)
        if (const auto s2 = g.rel_variance()) {
            num += g.dof() * *s2;
            p.dof += g.dof();
            ++p.groups;
        }
    if (p.dof == 0) return std::nullopt;
    p.sigma = std::sqrt(num / p.dof);
    const boost::math::chi_squared chi(p.dof);
    const double a = 1 - level;
    p.low = p.sigma * std::sqrt(p.dof / boost::math::quantile(chi, 1 - a / 2));
    p.high = p.sigma * std::sqrt(p.dof / boost::math::quantile(chi, a / 2));
    return p;
}

double TrendFit::sigma_at(double delta_m, double slope_deg) const {
    return std::sqrt(std::exp(a + b_log_delta * (std::log(delta_m) - mean_log_delta) +
                              c_slope * (slope_deg - mean_slope)));
}

std::optional<TrendFit> fit_trend(const std::vector<Replicas>& groups) {
    struct Obs {
        double k, y;
        Eigen::Vector3d x;
    };
    std::vector<Obs> obs;
    double kw = 0, ld = 0, sl = 0;
    for (const auto& g : groups)
        if (const auto v = g.rel_variance()) {
            const double k = g.dof() / 2.0;
            obs.push_back({k, *v, Eigen::Vector3d(1.0, g.log_delta, g.slope_deg)});
            kw += k, ld += k * g.log_delta, sl += k * g.slope_deg;
        }
    if (obs.size() < 5) return std::nullopt;  // three coefficients need some freedom left
    TrendFit f;
    f.groups = int(obs.size());
    f.mean_log_delta = ld / kw, f.mean_slope = sl / kw;
    for (auto& o : obs) o.x[1] -= f.mean_log_delta, o.x[2] -= f.mean_slope;
    // ℓ of the gamma model up to a constant: Σ k (−η − y e^{−η}).
    auto loglik = [&](const Eigen::Vector3d& beta) {
        double l = 0;
        for (const auto& o : obs) {
            const double eta = o.x.dot(beta);
            l += o.k * (-eta - o.y * std::exp(-eta));
        }
        return l;
    };
    // The constant model's MLE is the weighted mean of s², the pooled variance.
    double mu0 = 0;
    for (const auto& o : obs) mu0 += o.k * o.y;
    mu0 /= kw;
    if (!(mu0 > 0)) return std::nullopt;
    const double l0 = loglik(Eigen::Vector3d(std::log(mu0), 0, 0));
    // Fisher scoring; the information Σ k x xᵀ does not depend on β under the log link.
    Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
    for (const auto& o : obs)
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) info(i, j) += o.k * o.x[i] * o.x[j];
    const Eigen::LDLT<Eigen::Matrix3d> solve(info);
    if (solve.info() != Eigen::Success || !(solve.vectorD().minCoeff() > 0)) return std::nullopt;
    Eigen::Vector3d beta(std::log(mu0), 0, 0);
    for (int it = 0; it < 200; ++it) {
        Eigen::Vector3d score = Eigen::Vector3d::Zero();
        for (const auto& o : obs) score += o.k * (o.y * std::exp(-o.x.dot(beta)) - 1) * o.x;
        const Eigen::Vector3d step = solve.solve(score);
        beta += step;
        if (step.cwiseAbs().maxCoeff() < 1e-12) break;
    }
    const Eigen::Matrix3d cov = info.inverse();
    f.a = beta[0], f.b_log_delta = beta[1], f.c_slope = beta[2];
    f.se_b = std::sqrt(cov(1, 1)), f.se_c = std::sqrt(cov(2, 2));
    f.lr = std::max(0.0, 2 * (loglik(beta) - l0));
    f.p = boost::math::cdf(boost::math::complement(boost::math::chi_squared(2), f.lr));
    f.keep = f.p < 0.05;
    return f;
}

// ---- the model --------------------------------------------------------------------------------

double MetricNoise::sigma_for(double delta_m, double slope_deg) const {
    if (trend && trend->keep) return trend->sigma_at(delta_m, slope_deg);
    return pooled.sigma;
}

const MetricNoise* Model::find(const std::string& variant, const std::string& metric) const {
    for (const auto& m : metrics)
        if (m.variant == variant && m.metric == metric) return &m;
    return nullptr;
}

namespace {

std::string variant_of(const std::string& case_name) {
    return case_name.substr(case_name.rfind('-') + 1);
}

bool is_cases_csv(const std::string& path) { return fs::path(path).extension() == ".csv"; }

// The compared metric columns of a cases.csv: those after its run columns.
std::vector<std::string> metric_columns(const csv::Table& t) {
    const auto start = std::find(t.header.begin(), t.header.end(), "end_reason");
    if (start == t.header.end())
        throw UserError(t.source +
                        ": no end_reason column: not a cases table (bafflebench "
                        "reference writes one)");
    return {start + 1, t.header.end()};
}

// The metrics are the columns of the first cases.csv among the sources; sources that are all
// results folders (e.g. fast against paper) compare the metrics a reference's cases.csv would
// hold now.
std::vector<std::string> metrics_of(const std::vector<ReplicaSource>& sources) {
    for (const auto& s : sources)
        if (is_cases_csv(s.path)) return metric_columns(csv::read_file(s.path));
    std::vector<std::string> names;
    for (const metrics::Metric* m : metrics::compared(ref::reference_dir()))
        names.push_back(m->name);
    return names;
}

struct SourceValues {
    std::map<std::string, std::map<std::string, double>> by_case;  // case -> metric -> value
    std::set<std::string> revisions, profiles;
};

SourceValues read_source(const ReplicaSource& s, const std::vector<std::string>& cases,
                         const std::vector<std::string>& metrics) {
    SourceValues out;
    if (is_cases_csv(s.path)) {
        const csv::Table t = csv::read_file(s.path);
        for (size_t i = 0; i < t.size(); ++i) {
            const std::string name = t.field(i, "case");
            if (std::find(cases.begin(), cases.end(), name) == cases.end()) continue;
            if (t.has_column("state") && t.field(i, "state") != "current") continue;
            if (t.has_column("git_revision")) out.revisions.insert(t.field(i, "git_revision"));
            if (t.has_column("fidelity")) out.profiles.insert(t.field(i, "fidelity"));
            for (const auto& m : metrics)
                if (t.has_column(m)) {
                    const double v = t.number_or(i, m, kNaN);
                    if (std::isfinite(v)) out.by_case[name][m] = v;
                }
        }
        return out;
    }
    if (!fs::is_directory(s.path))
        throw UserError("replica source '" + s.path + "' is neither a cases.csv nor a folder");
    for (const auto& name : cases) {
        const CaseData c = read_case(s.path, name);
        if (!c.ok()) continue;
        if (auto it = c.root_strings.find("git_revision"); it != c.root_strings.end())
            out.revisions.insert(it->second);
        if (auto it = c.root_strings.find("fidelity"); it != c.root_strings.end())
            out.profiles.insert(it->second);
        for (const auto& m : metrics)
            if (const auto v = c.get(m)) out.by_case[name][m] = *v;
    }
    return out;
}

std::string join(const std::set<std::string>& s) {
    std::string o;
    for (const auto& x : s) o += (o.empty() ? "" : ", ") + x;
    return o;
}

json::Value pooled_json(const Pooled& p) {
    return json::Object{{"sigma", p.sigma},
                        {"ci_low", p.low},
                        {"ci_high", p.high},
                        {"dof", p.dof},
                        {"groups", p.groups}};
}

}  // namespace

Model build(const std::vector<ReplicaSource>& sources, const std::vector<std::string>& cases,
            const std::string& profile, const std::string& made_with) {
    Model m;
    m.profile = profile;
    m.made_with = made_with;
    const std::vector<std::string> metrics = metrics_of(sources);
    std::vector<SourceValues> vals;
    std::set<std::string> revisions;
    for (const auto& s : sources) {
        vals.push_back(read_source(s, cases, metrics));
        m.replicas.push_back(s.label.empty() ? s.path : s.label);
        for (const auto& p : vals.back().profiles)
            if (p != profile)
                throw UserError("replica source '" + s.path + "' holds runs at profile '" + p +
                                "', not '" + profile + "'");
        revisions.insert(vals.back().revisions.begin(), vals.back().revisions.end());
    }
    m.engine = join(revisions);
    for (const std::string variant : {"free", "baffle"})
        for (const auto& metric : metrics) {
            MetricNoise mn;
            mn.variant = variant, mn.metric = metric;
            for (const auto& name : cases) {
                if (variant_of(name) != variant) continue;
                Replicas g;
                g.case_name = name;
                const exp::Case& c = exp::find_case(name);
                g.log_delta = std::log(c.mean_diameter());
                g.slope_deg = c.slope_deg;
                for (const auto& v : vals) {
                    const auto ci = v.by_case.find(name);
                    if (ci == v.by_case.end()) continue;
                    if (const auto mi = ci->second.find(metric); mi != ci->second.end())
                        g.values.push_back(mi->second);
                }
                if (g.values.size() >= 2) mn.groups.push_back(g);
            }
            const auto p = pooled_sigma(mn.groups);
            if (!p) continue;
            mn.pooled = *p;
            mn.trend = fit_trend(mn.groups);
            m.metrics.push_back(mn);
        }
    return m;
}

namespace {
// The paired relative differences num / den - 1 of one metric of one variant over the cases
// both sources hold (a pair needs both values and a nonzero denominator).
MetricBias paired(const SourceValues& num, const SourceValues& den,
                  const std::vector<std::string>& cases, const std::string& variant,
                  const std::string& metric) {
    MetricBias mb;
    mb.variant = variant, mb.metric = metric;
    for (const auto& name : cases) {
        if (variant_of(name) != variant) continue;
        const auto ni = num.by_case.find(name), di = den.by_case.find(name);
        if (ni == num.by_case.end() || di == den.by_case.end()) continue;
        const auto nv = ni->second.find(metric), dv = di->second.find(metric);
        if (nv == ni->second.end() || dv == di->second.end() || dv->second == 0) continue;
        mb.cases.push_back(name);
        mb.differences.push_back(nv->second / dv->second - 1);
    }
    return mb;
}
}  // namespace

std::vector<MetricBias> paired_bias(const ReplicaSource& base, const ReplicaSource& against,
                                    const std::vector<std::string>& cases) {
    const std::vector<std::string> metrics = metrics_of({base, against});
    const SourceValues b = read_source(base, cases, metrics);
    const SourceValues a = read_source(against, cases, metrics);
    std::vector<MetricBias> out;
    for (const std::string variant : {"free", "baffle"})
        for (const auto& metric : metrics) {
            MetricBias mb = paired(b, a, cases, variant, metric);
            if (mb.differences.empty()) continue;
            mb.mean = t_interval(mb.differences);
            out.push_back(mb);
        }
    return out;
}

Equivalence equivalence(const ReplicaSource& ref, const ReplicaSource& now,
                        const std::vector<std::string>& cases, const Model& model) {
    const std::vector<std::string> metrics = metrics_of({ref, now});
    const SourceValues r = read_source(ref, cases, metrics);
    const SourceValues n = read_source(now, cases, metrics);
    Equivalence e;
    std::vector<MetricBias> diffs;
    for (const std::string variant : {"free", "baffle"})
        for (const auto& metric : metrics) {
            const MetricNoise* mn = model.find(variant, metric);
            const MetricBias mb = paired(n, r, cases, variant, metric);
            if (!mn) {
                e.unmodelled += static_cast<int>(mb.differences.size());
                continue;
            }
            for (size_t k = 0; k < mb.cases.size(); ++k) {
                const std::string& name = mb.cases[k];
                const double d = mb.differences[k];
                const exp::Case& c = exp::find_case(name);
                const double sigma = mn->sigma_for(c.mean_diameter(), c.slope_deg);
                const double z = sigma > 0 ? d / (std::sqrt(2.0) * sigma) : (d == 0 ? 0 : INFINITY);
                ++e.cells;
                if (std::fabs(z) <= 2) {
                    ++e.within;
                } else {
                    char b[160];
                    std::snprintf(b, sizeof b, "%s %s %+.1f %% (z %+.2f)", name.c_str(),
                                  metric.c_str(), 100 * d, z);
                    e.outside.push_back(b);
                }
            }
            if (mb.differences.size() >= 2) diffs.push_back(mb);
        }
    const double p = 0.9545;
    e.expected = e.cells * p;
    e.required = e.expected - 2 * std::sqrt(e.cells * p * (1 - p));
    e.metrics = static_cast<int>(diffs.size());
    e.level = e.metrics > 0 ? 1 - 0.05 / e.metrics : 0.95;
    for (auto& mb : diffs) {
        mb.mean = t_interval(mb.differences, e.level);
        if (mb.mean && (mb.mean->low > 0 || mb.mean->high < 0))
            e.shifted.push_back(mb.variant + " " + mb.metric);
        e.shifts.push_back(mb);
    }
    return e;
}

std::string render_equivalence_text(const Equivalence& e, const std::string& ref_label,
                                    const std::string& now_label) {
    char b[512];
    std::string t =
        "# Equivalence of " + now_label + " with " + ref_label + " (experiments/noise/README.md)\n";
    std::snprintf(b, sizeof b,
                  "cells: %d of %d within |z| <= 2 (z = d / (sqrt 2 sigma)); expected %.1f, "
                  "required >= %.1f; %d cell(s) of metrics without a noise model not judged\n",
                  e.within, e.cells, e.expected, e.required, e.unmodelled);
    t += b;
    std::snprintf(b, sizeof b,
                  "shift: %d metric(s) judged, intervals at the Bonferroni level %.4f; %zu "
                  "shifted\n",
                  e.metrics, e.level, e.shifted.size());
    t += b;
    t += std::string("verdict: ") + (e.pass() ? "equivalent" : "NOT equivalent") + "\n";
    if (!e.shifted.empty()) {
        t += "shifted as a whole:";
        for (const auto& s : e.shifted) t += " " + s + ";";
        t += "\n";
    }
    t += "\n## Per metric: mean of now / ref - 1 over the cases, with its interval\n";
    for (const auto& m : e.shifts) {
        if (!m.mean) continue;
        std::snprintf(b, sizeof b, "%-7s %-28s n %2zu mean %+7.2f %% [%+7.2f, %+7.2f]\n",
                      m.variant.c_str(), m.metric.c_str(), m.differences.size(), 100 * m.mean->mean,
                      100 * m.mean->low, 100 * m.mean->high);
        t += b;
    }
    t += "\n## Cells outside |z| <= 2\n";
    for (const auto& o : e.outside) t += "  " + o + "\n";
    return t;
}

json::Value bias_to_json(const std::vector<MetricBias>& bias, const std::string& base_label,
                         const std::string& against_label, const std::string& made_with) {
    json::Array a;
    for (const auto& b : bias) {
        json::Array cases, diffs;
        for (const auto& c : b.cases) cases.push_back(c);
        for (double d : b.differences) diffs.push_back(d);
        json::Object o{
            {"variant", b.variant}, {"metric", b.metric}, {"cases", cases}, {"differences", diffs}};
        if (b.mean) {
            o["mean"] = b.mean->mean;
            o["low"] = b.mean->low;
            o["high"] = b.mean->high;
            o["sd"] = b.mean->sd;
        }
        a.push_back(o);
    }
    return json::Object{
        {"_comment", "quick's bias against fast: " + base_label + " / " + against_label +
                         " - 1 per metric, paired by case and "
                         "seed, mean with its 95 % Student-t interval "
                         "(experiments/noise/README.md)"},
        {"base", base_label},
        {"against", against_label},
        {"made_with", made_with},
        {"metrics", a}};
}

std::vector<MetricBias> bias_from_json(const json::Value& v) {
    std::vector<MetricBias> out;
    for (const auto& m : v.at("metrics").array("metrics")) {
        MetricBias b;
        b.variant = m.at("variant").string("variant");
        b.metric = m.at("metric").string("metric");
        for (const auto& c : m.at("cases").array("cases")) b.cases.push_back(c.string("case"));
        for (const auto& d : m.at("differences").array("differences"))
            b.differences.push_back(d.number("difference"));
        if (m.has("mean")) {
            MeanInterval mi;
            mi.n = static_cast<int>(b.differences.size());
            mi.mean = m.at("mean").number("mean");
            mi.low = m.at("low").number("low");
            mi.high = m.at("high").number("high");
            mi.sd = m.get("sd", NAN);
            b.mean = mi;
        }
        out.push_back(std::move(b));
    }
    return out;
}

std::string default_bias_path() {
    return (fs::path(BB_SOURCE_DIR) / "experiments" / "noise" / "fidelity_bias.json").string();
}

std::string bias_cell(const ErrorStats& s, const std::vector<MetricBias>* bias, bool interval) {
    if (!bias) return "—";
    for (const auto& b : *bias) {
        if (b.metric != s.metric || b.variant != s.variant || !b.mean) continue;
        char t[96];
        if (!interval) {
            if (s.mean)
                std::snprintf(t, sizeof t, "%+.1f; %+.1f", 100 * b.mean->mean,
                              100 * ((1 + *s.mean) / (1 + b.mean->mean) - 1));
            else
                std::snprintf(t, sizeof t, "%+.1f; —", 100 * b.mean->mean);
            return t;
        }
        if (s.mean)
            std::snprintf(t, sizeof t, "%+.1f [%+.1f, %+.1f]; %+.1f", 100 * b.mean->mean,
                          100 * b.mean->low, 100 * b.mean->high,
                          100 * ((1 + *s.mean) / (1 + b.mean->mean) - 1));
        else
            std::snprintf(t, sizeof t, "%+.1f [%+.1f, %+.1f]; —", 100 * b.mean->mean,
                          100 * b.mean->low, 100 * b.mean->high);
        return t;
    }
    return "—";
}

std::string render_bias_text(const std::vector<MetricBias>& bias, const std::string& base_label,
                             const std::string& against_label) {
    std::string t = "# Fidelity bias: " + base_label + " / " + against_label +
                    " - 1, paired by case (same case, same packing seed)\n# mean with its 95 % "
                    "Student-t interval over the pairs\n";
    char line[256];
    std::snprintf(line, sizeof line, "%-7s %-26s %5s %9s %22s\n", "variant", "metric", "pairs",
                  "mean", "95% CI");
    t += line;
    for (const auto& b : bias) {
        char ci[64] = "-", mean[32] = "-";
        if (b.mean) {
            std::snprintf(mean, sizeof mean, "%+.2f%%", 100 * b.mean->mean);
            std::snprintf(ci, sizeof ci, "[%+.2f, %+.2f] %%", 100 * b.mean->low,
                          100 * b.mean->high);
        } else if (b.differences.size() == 1) {
            std::snprintf(mean, sizeof mean, "%+.2f%%", 100 * b.differences[0]);
        }
        std::snprintf(line, sizeof line, "%-7s %-26s %5zu %9s %22s\n", b.variant.c_str(),
                      b.metric.c_str(), b.differences.size(), mean, ci);
        t += line;
    }
    return t;
}

json::Value to_json(const Model& m) {
    json::Array metrics;
    for (const auto& mn : m.metrics) {
        json::Array groups;
        for (const auto& g : mn.groups) {
            json::Array v;
            for (double x : g.values) v.push_back(x);
            groups.push_back(json::Object{{"case", g.case_name},
                                          {"values", v},
                                          {"log_delta", g.log_delta},
                                          {"slope_deg", g.slope_deg}});
        }
        json::Object o{{"variant", mn.variant},
                       {"metric", mn.metric},
                       {"pooled", pooled_json(mn.pooled)},
                       {"groups", groups}};
        if (mn.trend) {
            const auto& t = *mn.trend;
            o["trend"] = json::Object{{"a", t.a},
                                      {"b_log_delta", t.b_log_delta},
                                      {"c_slope_per_deg", t.c_slope},
                                      {"se_b", t.se_b},
                                      {"se_c", t.se_c},
                                      {"mean_log_delta", t.mean_log_delta},
                                      {"mean_slope_deg", t.mean_slope},
                                      {"lr", t.lr},
                                      {"p", t.p},
                                      {"kept", t.keep},
                                      {"groups", t.groups}};
        }
        metrics.push_back(o);
    }
    json::Array reps;
    for (const auto& r : m.replicas) reps.push_back(r);
    return json::Object{
        {"_comment",
         "Relative scatter of one run, from packing-seed replicas of the stratified set "
         "(experiments/noise/README.md). sigma is the pooled relative standard deviation of one "
         "run with its 95 % chi-square interval; trend is the gamma GLM of the per-case "
         "variances on ln(delta) and slope, kept only when its likelihood-ratio p < 0.05. "
         "Regenerate with made_with; a test fails when the replicas it was made of have moved."},
        {"profile", m.profile},
        {"profile_parameters", m.profile_parameters},
        {"replicas", reps},
        {"engine", m.engine},
        {"made_with", m.made_with},
        {"metrics", metrics}};
}

std::string profile_parameters(const std::string& profile) {
    const json::Value all =
        json::parse_file((fs::path(exp::experiments_dir()) / "fidelity.json").string());
    if (!all.has(profile)) throw UserError("no profile '" + profile + "' in fidelity.json");
    json::Value p = all.at(profile);
    p.object_mut().erase("measured_error");
    return json::dump(p, -1);
}

Model from_json(const json::Value& v, const std::string& source_name) {
    Model m;
    m.profile = v.at("profile").string(source_name + ": profile");
    m.profile_parameters = v.get("profile_parameters", "");
    m.engine = v.get("engine", "");
    m.made_with = v.get("made_with", "");
    for (const auto& r : v.at("replicas").array(source_name + ": replicas"))
        m.replicas.push_back(r.string());
    for (const auto& o : v.at("metrics").array(source_name + ": metrics")) {
        MetricNoise mn;
        mn.variant = o.at("variant").string();
        mn.metric = o.at("metric").string();
        const auto& p = o.at("pooled");
        mn.pooled.sigma = p.at("sigma").number(source_name + ": pooled.sigma");
        mn.pooled.low = p.get("ci_low", kNaN), mn.pooled.high = p.get("ci_high", kNaN);
        mn.pooled.dof = int(p.get("dof", 0.0)), mn.pooled.groups = int(p.get("groups", 0.0));
        if (!(mn.pooled.sigma >= 0) || !std::isfinite(mn.pooled.sigma))
            throw UserError(source_name + ": " + mn.metric + " has no finite sigma");
        for (const auto& g : o.at("groups").array()) {
            Replicas r;
            r.case_name = g.at("case").string();
            for (const auto& x : g.at("values").array()) r.values.push_back(x.number());
            r.log_delta = g.get("log_delta", kNaN), r.slope_deg = g.get("slope_deg", kNaN);
            mn.groups.push_back(r);
        }
        if (o.has("trend")) {
            const auto& t = o.at("trend");
            TrendFit f;
            f.a = t.at("a").number(), f.b_log_delta = t.at("b_log_delta").number();
            f.c_slope = t.at("c_slope_per_deg").number();
            f.se_b = t.get("se_b", kNaN), f.se_c = t.get("se_c", kNaN);
            f.mean_log_delta = t.at("mean_log_delta").number();
            f.mean_slope = t.at("mean_slope_deg").number();
            f.lr = t.get("lr", kNaN), f.p = t.get("p", kNaN);
            f.keep = t.get_bool("kept", false), f.groups = int(t.get("groups", 0.0));
            mn.trend = f;
        }
        m.metrics.push_back(mn);
    }
    return m;
}

std::string default_path() {
    return (fs::path(exp::experiments_dir()) / "noise" / "noise_model.json").string();
}

std::optional<Model> load_default() {
    const std::string p = default_path();
    if (!fs::exists(p)) return std::nullopt;
    return from_json(json::parse_file(p), p);
}

std::string render_text(const Model& m) {
    std::string t;
    char line[512];
    t += "# Noise model: relative scatter of one run at the '" + m.profile + "' profile\n";
    if (!m.profile_parameters.empty()) t += "# profile parameters: " + m.profile_parameters + "\n";
    t += "# replicas: ";
    for (size_t i = 0; i < m.replicas.size(); ++i) t += (i ? "; " : "") + m.replicas[i];
    t += "\n# runs of: " + m.engine + "\n# made with: " + m.made_with + "\n#\n";
    t += "# sigma: pooled relative sd of one run, 95 % chi-square interval, over `groups` cases\n";
    t += "# (dof = sum of replicas - 1). trend: ln sigma_c^2 = a + b (ln delta - mean) + c (slope "
         "- mean),\n# gamma GLM; LR against the constant model, chi2(2); kept when p < 0.05.\n";
    t += "# sigma(7 mm, 25°) and sigma(16 mm, 45°): the trend at two corners of the envelope.\n#\n";
    std::snprintf(line, sizeof line, "%-7s %-26s %6s %4s %8s %19s %9s %9s %7s %6s %5s %8s %8s\n",
                  "variant", "metric", "groups", "dof", "sigma", "95% CI", "b", "c/deg", "LR", "p",
                  "kept", "s(7,25)", "s(16,45)");
    t += line;
    for (const auto& mn : m.metrics) {
        std::string b = "-", c = "-", lr = "-", p = "-", kept = "-", lo = "-", hi = "-";
        if (mn.trend) {
            const auto& f = *mn.trend;
            char buf[64];
            std::snprintf(buf, sizeof buf, "%+.2f", f.b_log_delta), b = buf;
            std::snprintf(buf, sizeof buf, "%+.3f", f.c_slope), c = buf;
            std::snprintf(buf, sizeof buf, "%.2f", f.lr), lr = buf;
            std::snprintf(buf, sizeof buf, "%.3f", f.p), p = buf;
            kept = f.keep ? "yes" : "no";
            std::snprintf(buf, sizeof buf, "%.2f%%", 100 * f.sigma_at(0.007, 25)), lo = buf;
            std::snprintf(buf, sizeof buf, "%.2f%%", 100 * f.sigma_at(0.016, 45)), hi = buf;
        }
        char ci[64];
        std::snprintf(ci, sizeof ci, "[%.2f, %.2f] %%", 100 * mn.pooled.low, 100 * mn.pooled.high);
        std::snprintf(line, sizeof line,
                      "%-7s %-26s %6d %4d %7.2f%% %19s %9s %9s %7s %6s %5s %8s %8s\n",
                      mn.variant.c_str(), mn.metric.c_str(), mn.pooled.groups, mn.pooled.dof,
                      100 * mn.pooled.sigma, ci, b.c_str(), c.c_str(), lr.c_str(), p.c_str(),
                      kept.c_str(), lo.c_str(), hi.c_str());
        t += line;
    }
    return t;
}

// ---- verdicts ---------------------------------------------------------------------------------

std::pair<std::string, std::string> row_metric(const Row& row) {
    return {variant_of(row.case_name), row.metric};
}

void judge_noise(std::vector<Row>& rows, const Model* model) {
    for (auto& r : rows) {
        if (r.group.rfind("Table ", 0) != 0) continue;
        if (r.status != status::kPass && r.status != status::kFail) continue;
        if (!r.ours || !r.published || *r.published == 0) continue;
        const auto [variant, metric] = row_metric(r);
        const MetricNoise* mn = model ? model->find(variant, metric) : nullptr;
        if (!mn) {
            r.noise_verdict = kNoModel;
            continue;
        }
        const exp::Case& c = exp::find_case(r.case_name);
        const double sigma = mn->sigma_for(c.mean_diameter(), c.slope_deg);
        const double pub = *r.published;
        const double round_rel = r.published_step && std::isfinite(*r.published_step)
                                     ? *r.published_step / std::sqrt(12.0) / std::fabs(pub)
                                     : 0.0;
        const double sd = std::sqrt(2 * sigma * sigma + round_rel * round_rel);
        const double d = (*r.ours - pub) / std::fabs(pub);
        r.sigma = sigma;
        r.sigma_d = sd;
        r.z = sd > 0 ? d / sd : (d == 0 ? 0.0 : std::copysign(INFINITY, d));
        r.noise_verdict = std::fabs(*r.z) <= 2 ? kConsistent : kDiffers;
    }
}

}  // namespace bb::report::noise

namespace bb::report::noise {

std::string quantity_verdict(const ErrorStats& s) {
    if (s.noise_judged == 0) return "not judged (no noise model)";
    if (!s.mean || !s.ci_low || !s.ci_high) return "not judged (fewer than two cells)";
    if (*s.ci_low > 0 || *s.ci_high < 0) return "differs";
    if (s.tolerance_rel && *s.ci_low >= -*s.tolerance_rel && *s.ci_high <= *s.tolerance_rel)
        return "reproduces";
    return "cannot decide";
}

std::vector<Row> rejudge_diff(const std::string& diff_json, const std::string& reference_dir,
                              const Model* model) {
    const json::Value d = json::parse_file(diff_json);
    std::map<std::string, double> ours;
    for (const auto& r : d.at("rows").array(diff_json + ": rows")) {
        if (!r.has("ours") || !r.at("ours").is_number()) continue;
        ours[r.at("key").string()] = r.at("ours").number();
    }
    const auto tolerances = read_csv_records((fs::path(reference_dir) / "tolerances.csv").string());
    std::vector<Row> rows = table_rows(reference_dir, {}, tolerances);
    for (auto& r : rows) {
        const auto it = ours.find(r.key);
        if (it == ours.end()) continue;
        r.ours = it->second;
        r.note.clear();
        judge(r, find_tolerance(tolerances, r.source, r.quantity.substr(0, r.quantity.find(' '))));
    }
    judge_noise(rows, model);
    return rows;
}

namespace {
std::string pct(std::optional<double> v, const char* f = "%+.1f") {
    return text::percent(v, f, "-");  // the verdict file's "-" for none
}
std::string ci_text(const ErrorStats& s) {
    if (!s.mean) return "-";
    return pct(s.mean) + " % [" + pct(s.ci_low) + ", " + pct(s.ci_high) + "]";
}
std::string words(const ErrorStats& s) {
    const std::string v = quantity_verdict(s);
    if (v == "differs") return "differs by " + pct(s.mean) + " %";
    if (v == "reproduces")
        return "reproduces (mean offset within ±" + pct(s.tolerance_rel, "%.1f") + " %)";
    if (v == "cannot decide")
        return "cannot decide (interval wider than ±" + pct(s.tolerance_rel, "%.1f") + " %)";
    return v;
}
}  // namespace

std::string verdict_table_text(const std::vector<ErrorStats>& stats) {
    std::string t;
    char line[400];
    std::snprintf(line, sizeof line, "%-8s %-16s %5s %12s %10s %26s %s\n", "table", "quantity",
                  "cells", "consistent", "sigma_d", "mean offset [95% CI]", "verdict (at quick)");
    t += line;
    for (const auto& s : stats) {
        const std::string cons =
            s.noise_judged ? std::to_string(s.consistent) + " of " + std::to_string(s.noise_judged)
                           : "-";
        std::snprintf(line, sizeof line, "%-8s %-16s %5d %12s %9s%% %26s %s\n", s.group.c_str(),
                      s.quantity.c_str(), s.compared, cons.c_str(),
                      pct(s.sigma_d_median, "%.1f").c_str(), ci_text(s).c_str(), words(s).c_str());
        t += line;
    }
    return t;
}

std::string verdict_table_markdown(const std::vector<ErrorStats>& stats,
                                   const std::vector<MetricBias>* bias) {
    std::string t =
        "| table | quantity | cells | consistent at 2σ | typical σ_d | mean offset [95 % CI] | "
        "quick's bias against fast | offset at fast | verdict (at our "
        "profile) |\n|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& s : stats) {
        const std::string cons =
            s.noise_judged ? std::to_string(s.consistent) + " of " + std::to_string(s.noise_judged)
                           : "—";
        t += "| " + s.group + " | " + s.quantity + " | " + std::to_string(s.compared) + " | " +
             cons + " | " + (s.sigma_d_median ? pct(s.sigma_d_median, "%.1f") + " %" : "—") +
             " | " + ci_text(s) + " | " +
             [&] {
                 std::string c = bias_cell(s, bias);
                 const auto semi = c.find("; ");
                 return semi == std::string::npos ? c + " | —"
                                                  : c.substr(0, semi) + " | " + c.substr(semi + 2);
             }() +
             " | " + words(s) + " |\n";
    }
    return t;
}

namespace {
// A table's quantity as the README names it.
std::string answer_label(const std::string& q) {
    static const std::map<std::string, std::string> names = {
        {"u_f_max", "u_f"},     {"h_f_max", "h_f"},           {"N_Fr", "N_Fr"},
        {"h_f_fro", "h_f,fro"}, {"N_Fr_prime", "N'_Fr"},      {"F_peak R1", "F R1"},
        {"F_peak R2", "F R2"},  {"h_r_peak R1", "run-up R1"}, {"h_r_peak R2", "run-up R2"}};
    const auto it = names.find(q);
    return it == names.end() ? q : it->second;
}

// The paper rung's offset of the calibration case for this table and quantity, or "—".
std::string paper_rung_cell(const ErrorStats& s, const json::Value& why) {
    if (!why.is_object() || !why.has("rows")) return "—";
    for (const auto& r : why.at("rows").array())
        if (r.get("metric", std::string()) == s.metric &&
            r.get("published_source", std::string()) == s.group && r.has("at_paper_fidelity") &&
            r.at("at_paper_fidelity").is_number())
            return pct(r.at("at_paper_fidelity").number()) + " %";
    return "—";
}
}  // namespace

std::string answer_markdown(const std::vector<ErrorStats>& stats, const json::Value& why,
                            const std::string& profile) {
    const std::string rung_case = why.is_object() ? why.get("case", std::string()) : "";
    struct Family {
        const char* title;
        bool (*in)(const ErrorStats&);
    };
    const Family families[] = {
        {"Free flow (Tables 3–5)",
         [](const ErrorStats& s) {
             return s.group == "Table 3" || s.group == "Table 4" || s.group == "Table 5";
         }},
        {"Row forces (Tables 6, 8)",
         [](const ErrorStats& s) { return s.quantity.rfind("F_peak", 0) == 0; }},
        {"Run-ups (Tables 7, 8)",
         [](const ErrorStats& s) { return s.quantity.rfind("h_r_peak", 0) == 0; }},
    };
    std::string t;
    for (const Family& f : families) {
        t += "**" + std::string(f.title) + "**\n\n| table | quantity | offset at " + profile +
             " [95 % CI] | cells consistent at 2σ | paper rung" +
             (rung_case.empty() ? std::string() : ", " + rung_case) +
             " | verdict |\n|---|---|---|---|---|---|\n";
        for (const ErrorStats& s : stats) {
            if (!f.in(s)) continue;
            const std::string cons = s.noise_judged ? std::to_string(s.consistent) + " of " +
                                                          std::to_string(s.noise_judged)
                                                    : "—";
            t += "| " + s.group + " | " + answer_label(s.quantity) + " | " + ci_text(s) + " | " +
                 cons + " | " + paper_rung_cell(s, why) + " | " + words(s) + " |\n";
        }
        t += "\n";
    }
    return t;
}

}  // namespace bb::report::noise
