#include "budget.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "catalog.hpp"
#include "choices.hpp"
#include "io/error.hpp"
#include "registry.hpp"
#include "results_file.hpp"
#include "text.hpp"

namespace bb::report::budget {
namespace fs = std::filesystem;

const std::vector<Alternative>& alternatives() {
    static const std::vector<Alternative> a = {
        {"m1_side", "downstream"}, {"velocity", "speed"},  {"delta", "number"},
        {"delta", "coarse"},       {"hfro", "window_max"}, {"runup_layer", "flowing"},
    };
    return a;
}

namespace {

struct Loaded {
    const exp::Case* c = nullptr;
    metrics::Series series;
    std::map<std::string, double> attrs;
};

Loaded load(const std::string& dir, const std::string& name) {
    const std::string path = results::path_for(dir, name);
    const results::Opened o = results::open(path, name);
    if (!o.ok())
        throw UserError("budget: " + path + ": " + results::state_name(o.state) +
                        (o.detail.empty() ? "" : " (" + o.detail + ")") +
                        ": run the case first (bafflebench sweep --set budget)");
    Loaded l;
    l.c = &exp::find_case(name);
    for (const auto& s : o.file->series_names())
        if (const auto* v = o.file->series(s)) l.series[s] = *v;
    l.attrs = o.file->header().numbers;
    if (!l.series.count("alt/velocity=speed/m1/u_f"))
        throw UserError("budget: " + path +
                        " records no alternative series (a run of an older engine): rerun it");
    return l;
}

// Whether the case records the alternative (delta only for mixtures).
bool records(const exp::Case& c, const Alternative& a) {
    return a.choice != "delta" || c.family == "bi";
}

}  // namespace

Summaries read_replica(const std::string& results_dir, const std::vector<std::string>& stems) {
    Summaries out;
    for (const auto& stem : stems) {
        const std::string bn = stem + "-baffle", fn = stem + "-free";
        const Loaded b = load(results_dir, bn), f = load(results_dir, fn);
        std::vector<std::pair<std::string, exp::Choices>> labels = {{"", exp::Choices{}}};
        for (const auto& a : alternatives()) {
            exp::Choices ch;
            ch.set(a.choice, a.value);
            labels.emplace_back(a.label(), ch);
        }
        for (const auto& [label, ch] : labels) {
            const Alternative* alt = nullptr;
            for (const auto& a : alternatives())
                if (a.label() == label) alt = &a;
            if (alt && !records(*b.c, *alt)) continue;
            const exp::ChosenView vb = exp::chosen_view(ch, *b.c, b.series, b.attrs);
            const exp::ChosenView vf = exp::chosen_view(ch, *f.c, f.series, f.attrs);
            const metrics::MemoryCase mb(vb.c, vb.series, vb.attrs), mf(vf.c, vf.series, vf.attrs);
            auto& sb = out[bn][label];
            auto& sf = out[fn][label];
            sb = metrics::summarise(mb);
            sf = metrics::summarise(mf);
            const metrics::CaseLookup look = [&](const std::string& n) -> const metrics::CaseView* {
                return n == bn ? &mb : n == fn ? &mf : nullptr;
            };
            for (const auto& m : metrics::all()) {
                if (!m.pair()) continue;
                if (const auto v = metrics::value(m.name, bn, look)) sb[m.name] = *v;
                if (const auto v = metrics::value(m.name, fn, look)) sf[m.name] = *v;
            }
        }
    }
    return out;
}

namespace {

// A registry metric of one case under one alternative (its name or an alias), if finite.
std::optional<double> find_value(const Summaries& s, const std::string& case_name,
                                 const std::string& label, const std::string& metric) {
    const auto c = s.find(case_name);
    if (c == s.end()) return std::nullopt;
    const auto l = c->second.find(label);
    const metrics::Metric* m = metrics::find(metric);
    if (l == c->second.end() || !m) return std::nullopt;
    const auto v = metrics::stored(*m, l->second);
    if (!v || !std::isfinite(*v)) return std::nullopt;
    return v;
}

// Whether an effect's interval excludes 0.
void resolve(Effect& e) { e.resolved = e.mean && (e.mean->low > 0 || e.mean->high < 0); }

// The offset's verdict under one shift ē (the rule of experiments/budget/README.md).
void judge_effect(Effect& e, const Cell& cell) {
    if (!e.resolved || cell.s_offset <= 0) return;
    const double o = cell.offset, m = e.mean->mean;
    if (m * o >= 0) return;
    const double left = o + m;
    if (std::fabs(left) / cell.s_offset <= 2)
        e.verdict = verdict::kExplained;
    else if (std::fabs(left) < std::fabs(o))
        e.verdict = verdict::kPartly;
}

}  // namespace

Budget judge(const std::vector<Summaries>& replicas, const std::vector<std::string>& labels,
             const std::vector<std::string>& stems, const std::string& reference_dir,
             const noise::Model& model, const Bias& bias) {
    if (replicas.empty()) throw UserError("budget: no replica");
    Budget out;
    out.stems = stems;
    out.replicas = labels;
    out.noise_profile = model.profile;
    // The table cells the stems feed, as the report makes them (from replica 1's defaults).
    std::map<std::string, CaseData> cases;
    for (const auto& [name, by_label] : replicas.front()) {
        CaseData d;
        d.name = name;
        d.state = "ok";
        d.summary = by_label.at("");
        cases[name] = d;
    }
    const auto tolerances = read_csv_records((fs::path(reference_dir) / "tolerances.csv").string());
    const std::vector<Row> rows = table_rows(reference_dir, cases, tolerances);
    const size_t n = replicas.size();
    for (const Row& r : rows) {
        if (!r.published || *r.published == 0 || r.metric.empty()) continue;
        if (r.status != status::kPass && r.status != status::kFail) continue;
        Cell c;
        c.case_name = r.case_name;
        c.stem = r.case_name.substr(0, r.case_name.rfind('-'));
        c.source = r.source;
        c.quantity = r.quantity;
        c.metric = r.metric;
        c.published = *r.published;
        c.published_step = r.published_step.value_or(0);
        for (const auto& rep : replicas)
            if (const auto v = find_value(rep, r.case_name, "", r.metric)) c.ours.push_back(*v);
        if (c.ours.size() != n) continue;  // a seed without the value: not budgeted
        const auto [variant, metric] = noise::row_metric(r);
        const noise::MetricNoise* mn = model.find(variant, metric);
        const exp::Case& ec = exp::find_case(r.case_name);
        c.sigma = mn ? mn->sigma_for(ec.mean_diameter(), ec.slope_deg) : 0;
        const double pub = std::fabs(c.published);
        double mean = 0;
        for (double x : c.ours) mean += (x - c.published) / pub;
        c.offset = mean / static_cast<double>(n);
        const double round = c.published_step / std::sqrt(12.0) / pub;
        c.s_offset = std::sqrt(c.sigma * c.sigma / static_cast<double>(n) + c.sigma * c.sigma +
                               round * round);
        c.z = mn && c.s_offset > 0 ? c.offset / c.s_offset : NAN;
        if (!mn) {
            c.verdict = "no noise model";
        } else if (std::fabs(c.z) <= 2) {
            c.verdict = verdict::kAgrees;
        }
        for (const auto& a : alternatives()) {
            Effect e;
            e.label = a.label();
            bool all = true;
            for (size_t k = 0; k < n; ++k) {
                const auto y = find_value(replicas[k], r.case_name, a.label(), r.metric);
                if (!y) {
                    all = false;
                    break;
                }
                e.paired.push_back((*y - c.ours[k]) / pub);
            }
            if (!all) continue;
            e.mean = noise::t_interval(e.paired);
            resolve(e);
            if (c.verdict.empty()) judge_effect(e, c);
            c.effects.push_back(std::move(e));
        }
        // The fidelity: quick = fast (1 + b); moving to fast changes our value by -b / (1 + b).
        if (const auto it = bias.find({variant, metric}); it != bias.end() && it->second.mean) {
            const auto& bm = *it->second.mean;
            Effect e;
            e.label = "fidelity (fast)";
            const double ours_rel = std::fabs(c.offset + c.published / pub);  // x̄ / |p|
            auto shift = [&](double b) { return -b / (1 + b) * ours_rel; };
            noise::MeanInterval mi;
            mi.n = bm.n;
            mi.mean = shift(bm.mean);
            mi.low = std::min(shift(bm.low), shift(bm.high));
            mi.high = std::max(shift(bm.low), shift(bm.high));
            mi.sd = NAN;
            e.mean = mi;
            resolve(e);
            if (c.verdict.empty()) judge_effect(e, c);
            c.effects.push_back(std::move(e));
        }
        if (c.verdict.empty()) {
            // The best full explanation, else the partial one that leaves the least.
            std::vector<std::string> full, part;
            double best_left = INFINITY;
            for (const auto& e : c.effects) {
                if (e.verdict == verdict::kExplained) full.push_back(e.label);
                if (e.verdict == verdict::kPartly) {
                    part.push_back(e.label);
                    const double left = c.offset + e.mean->mean;
                    if (std::fabs(left) < std::fabs(best_left)) best_left = left;
                }
            }
            auto join = [](const std::vector<std::string>& v) {
                std::string s;
                for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
                return s;
            };
            if (!full.empty()) {
                c.verdict = verdict::kExplained;
                c.by = join(full);
            } else if (!part.empty()) {
                c.verdict = verdict::kPartly;
                c.by = join(part);
                c.left = best_left;
            } else {
                c.verdict = verdict::kNot;
            }
        }
        out.cells.push_back(std::move(c));
    }
    // By case in the order of `stems`, then table.
    auto rank = [&](const std::string& stem) {
        return std::find(stems.begin(), stems.end(), stem) - stems.begin();
    };
    std::stable_sort(out.cells.begin(), out.cells.end(),
                     [&](const Cell& a, const Cell& b) { return rank(a.stem) < rank(b.stem); });
    // Stability of each alternative's effect per quantity across the budget cases.
    std::map<std::pair<std::string, std::string>, std::map<std::string, std::vector<double>>> by;
    for (const auto& c : out.cells)
        for (const auto& e : c.effects)
            if (e.resolved && e.label.rfind("fidelity", 0) != 0)
                by[{c.source, c.quantity}][e.label].push_back(e.mean->mean);
    for (const auto& [q, per] : by)
        for (const auto& [label, v] : per) {
            Stability s;
            s.source = q.first;
            s.quantity = q.second;
            s.label = label;
            s.effects = v;
            double m = 0;
            for (double x : v) m += x;
            m /= static_cast<double>(v.size());
            double ss = 0;
            for (double x : v) ss += (x - m) * (x - m);
            s.mean = m;
            s.spread = v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : NAN;
            const bool one_sign =
                std::all_of(v.begin(), v.end(), [&](double x) { return x * m > 0; });
            s.stable = v.size() > 1 && one_sign && s.spread <= 0.5 * std::fabs(m);
            out.stability.push_back(s);
        }
    return out;
}

namespace {
using text::percent;
}  // namespace

std::string render_text(const Budget& b) {
    std::string t;
    char l[512];
    t += "# Error budget (experiments/budget/README.md for the rule)\n\n";
    t += "cases:";
    for (const auto& s : b.stems) t += " " + s;
    t += "\nreplicas:";
    for (const auto& s : b.replicas) t += " " + s;
    t += "\nnoise model: profile " + b.noise_profile + "\n";
    if (!b.made_with.empty()) t += "made with: " + b.made_with + "\n";
    t +=
        "offset o = mean (ours - paper) / |paper| +- s_o; effects e in units of |paper| with their "
        "95 % t-interval; * = interval excludes 0\n\n";
    std::map<std::string, int> counts;
    std::string stem;
    for (const auto& c : b.cells) {
        ++counts[c.verdict];
        if (c.stem != stem) {
            stem = c.stem;
            t += "## " + stem + "\n";
        }
        std::snprintf(l, sizeof l, "%-8s %-16s o %8s s_o %6s z %+6.2f  %-17s", c.source.c_str(),
                      c.quantity.c_str(), percent(c.offset).c_str(),
                      percent(c.s_offset, "%.1f %%").c_str(), c.z, c.verdict.c_str());
        t += l;
        if (!c.by.empty()) t += " by " + c.by;
        if (c.left) t += "; left " + percent(*c.left) + " +- " + percent(2 * c.s_offset, "%.1f %%");
        t += "\n         ";
        for (const auto& e : c.effects) {
            // An alternative that does not touch the cell's metric (every paired effect 0).
            if (!e.paired.empty() &&
                std::all_of(e.paired.begin(), e.paired.end(), [](double x) { return x == 0; }))
                continue;
            std::string v = e.mean ? percent(e.mean->mean)
                                   : (e.paired.empty() ? "—" : percent(e.paired[0]) + "?");
            if (e.mean && std::isfinite(e.mean->low))
                v += " [" + percent(e.mean->low, "%+.1f") + ", " + percent(e.mean->high, "%+.1f") +
                     "]";
            t += " " + e.label + " " + v + (e.resolved ? "*" : "") + ";";
        }
        t += "\n";
    }
    t += "\n## Counts\n";
    for (const auto& [v, n] : counts) t += "  " + v + ": " + std::to_string(n) + "\n";
    t += "\n## Stability across the budget cases (effects whose interval excludes 0)\n";
    for (const auto& s : b.stability) {
        std::snprintf(l, sizeof l, "%-8s %-16s %-26s n %zu mean %8s spread %8s  %s\n",
                      s.source.c_str(), s.quantity.c_str(), s.label.c_str(), s.effects.size(),
                      percent(s.mean).c_str(), percent(s.spread, "%.1f %%").c_str(),
                      s.stable ? "stable" : "not stable");
        t += l;
    }
    return t;
}

json::Value to_json(const Budget& b) {
    json::Array cells;
    for (const auto& c : b.cells) {
        json::Array eff;
        for (const auto& e : c.effects) {
            json::Array paired;
            for (double x : e.paired) paired.push_back(x);
            eff.push_back(json::Object{{"alternative", e.label},
                                       {"paired", paired},
                                       {"mean", e.mean ? json::Value(e.mean->mean) : json::Value()},
                                       {"low", e.mean ? json::Value(e.mean->low) : json::Value()},
                                       {"high", e.mean ? json::Value(e.mean->high) : json::Value()},
                                       {"resolved", e.resolved},
                                       {"verdict", e.verdict}});
        }
        json::Array ours;
        for (double x : c.ours) ours.push_back(x);
        cells.push_back(json::Object{{"case", c.case_name},
                                     {"source", c.source},
                                     {"quantity", c.quantity},
                                     {"metric", c.metric},
                                     {"published", c.published},
                                     {"ours", ours},
                                     {"sigma", c.sigma},
                                     {"offset", c.offset},
                                     {"s_offset", c.s_offset},
                                     {"z", c.z},
                                     {"verdict", c.verdict},
                                     {"by", c.by},
                                     {"left", c.left ? json::Value(*c.left) : json::Value()},
                                     {"effects", eff}});
    }
    json::Array stab;
    for (const auto& s : b.stability) {
        json::Array v;
        for (double x : s.effects) v.push_back(x);
        stab.push_back(json::Object{
            {"source", s.source},
            {"quantity", s.quantity},
            {"alternative", s.label},
            {"effects", v},
            {"mean", s.mean},
            {"spread", std::isfinite(s.spread) ? json::Value(s.spread) : json::Value()},
            {"stable", s.stable}});
    }
    json::Array stems, reps;
    for (const auto& s : b.stems) stems.push_back(s);
    for (const auto& s : b.replicas) reps.push_back(s);
    return json::Object{
        {"cases", stems},           {"replicas", reps}, {"noise_profile", b.noise_profile},
        {"made_with", b.made_with}, {"cells", cells},   {"stability", stab}};
}

namespace {

struct SectionRow {
    std::string stem, cell, offset, verdict, detail;
};

std::vector<SectionRow> section_rows(const json::Value& b, std::map<std::string, int>& counts) {
    std::vector<SectionRow> out;
    for (const auto& c : b.at("cells").array()) {
        const std::string v = c.at("verdict").string();
        ++counts[v];
        if (v == verdict::kAgrees) continue;
        SectionRow r;
        const std::string name = c.at("case").string();
        r.stem = name;
        r.cell = c.at("source").string() + " " + c.at("quantity").string();
        r.offset = percent(c.at("offset").number()) + " ± " +
                   percent(2 * c.at("s_offset").number(), "%.1f %%");
        r.verdict = v;
        if (!c.at("by").string().empty()) r.detail = "by " + c.at("by").string();
        if (c.has("left") && c.at("left").is_number())
            r.detail += "; left " + percent(c.at("left").number());
        // The largest resolved effect, whatever its sign: what moves this cell most.
        double best = 0;
        std::string best_label;
        for (const auto& e : c.at("effects").array())
            if (e.at("resolved").boolean() && std::fabs(e.at("mean").number()) > std::fabs(best)) {
                best = e.at("mean").number();
                best_label = e.at("alternative").string();
            }
        if (!best_label.empty())
            r.detail += (r.detail.empty() ? "" : "; ") + std::string("largest effect ") +
                        best_label + " " + percent(best);
        out.push_back(r);
    }
    return out;
}

std::string intro(const json::Value& b, const std::string& source) {
    std::string cases;
    for (const auto& c : b.at("cases").array()) cases += (cases.empty() ? "" : ", ") + c.string();
    std::string reps;
    for (const auto& r : b.at("replicas").array()) reps += (reps.empty() ? "" : ", ") + r.string();
    return "The error budget (" + source +
           "; rule: experiments/budget/README.md) reads every table cell of " + cases +
           " by default and under each recorded metric alternative, on the same runs (" + reps +
           "). An offset (± 2 s_o, our noise and the paper's) that is within the noise agrees; "
           "the others are explained, partly explained or not explained by an alternative or "
           "the fidelity. Cells that agree are counted, not listed.";
}

}  // namespace

std::string markdown_of(const json::Value& b, const std::string& source) {
    std::map<std::string, int> counts;
    const auto rows = section_rows(b, counts);
    std::string md = intro(b, source) + "\n\n";
    for (const auto& [v, n] : counts) md += "- " + v + ": " + std::to_string(n) + "\n";
    md += "\n| case | cell | offset | verdict | what moves it |\n|---|---|---|---|---|\n";
    for (const auto& r : rows)
        md += "| " + md_escape(r.stem) + " | " + md_escape(r.cell) + " | " + r.offset + " | " +
              r.verdict + " | " + md_escape(r.detail) + " |\n";
    return md;
}

std::string html_of(const json::Value& b, const std::string& source) {
    std::map<std::string, int> counts;
    const auto rows = section_rows(b, counts);
    std::string h = "<p>" + html_escape(intro(b, source)) + "</p>\n<ul>";
    for (const auto& [v, n] : counts)
        h += "<li>" + html_escape(v) + ": " + std::to_string(n) + "</li>";
    h += "</ul>\n<table><tr><th>case</th><th>cell</th><th>offset</th><th>verdict</th><th>what "
         "moves it</th></tr>\n";
    for (const auto& r : rows)
        h += "<tr><td>" + html_escape(r.stem) + "</td><td>" + html_escape(r.cell) + "</td><td>" +
             html_escape(r.offset) + "</td><td>" + html_escape(r.verdict) + "</td><td>" +
             html_escape(r.detail) + "</td></tr>\n";
    return h + "</table>\n";
}

std::string default_path() {
    return (fs::path(BB_SOURCE_DIR) / "experiments" / "budget" / "budget.json").string();
}

}  // namespace bb::report::budget
