// The force-convergence table (convergence.hpp): which rungs, the changes, the scatter, the rule.
#include "convergence.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "paper.hpp"
#include "report.hpp"

namespace bb::report {

const std::vector<double>& convergence_intervals_ms() {
    static const std::vector<double> v = {0.5, 1, 2, 5, 10};
    return v;
}

std::string force_peak_metric(const std::string& row, const std::string& kind, double interval_ms) {
    char b[64];
    std::snprintf(b, sizeof b, "F_%s_peak_%s_%gms", row.c_str(), kind.c_str(), interval_ms);
    return b;
}

namespace {

// The stiffnesses the rule compares (Pa): the paper's and a tenth of it.
constexpr double kHard = paper::kParticleYoung, kSoft = paper::kParticleYoung / 10;
// The cases the rule is measured on (experiments/CHOICES.md, force sampling).
constexpr const char* kRuleCases[] = {"mono-d10-a35-baffle", "mono-d7-a45-baffle"};

bool same_young(double a, double b) { return std::fabs(a - b) <= 1e-6 * std::fabs(b); }

std::string ms_text(double ms) {
    char b[32];
    std::snprintf(b, sizeof b, "%g ms", ms);
    return b;
}

std::string join(const std::vector<std::string>& v) {
    std::string o;
    for (const auto& x : v) o += (o.empty() ? "" : ", ") + x;
    return o;
}

const ConvergenceCase::Rung* rung_at(const ConvergenceCase& c, double young) {
    for (const auto& r : c.stiffness)
        if (same_young(r.young, young)) return &r;
    return nullptr;
}

// The rungs, the scatter of the realisation rungs and the 5 -> 50 GPa changes of one study.
ConvergenceCase study_case(const TradeStudy& s) {
    ConvergenceCase c;
    c.case_name = s.case_name, c.file = s.path, c.source = s.source;
    for (const auto& r : s.rungs) {
        if (r.ladder == "young" && r.done() && r.young_modulus) {
            c.stiffness.push_back({r.name, *r.young_modulus, r.values});
            // The paper profile's horizon is 6 s; a ladder that stops its rungs earlier says so.
            if (r.max_time && *r.max_time < 5) c.horizon = std::max(c.horizon, *r.max_time);
        }
        if (r.ladder != "realisation" || !r.done()) continue;
        c.seeds.push_back(r.name);
        for (const auto& [m, e] : r.effect_vs_base)
            c.scatter[m] = std::max(c.scatter.count(m) ? c.scatter[m] : 0.0, std::fabs(e));
    }
    std::stable_sort(c.stiffness.begin(), c.stiffness.end(),
                     [](const auto& a, const auto& b) { return a.young < b.young; });
    if (!c.seeds.empty()) c.scatter_from = "this case's realisation rungs (" + join(c.seeds) + ")";
    for (const auto& r : c.stiffness)
        for (const auto& [m, v] : r.values)
            c.has_peaks = c.has_peaks || (m.rfind("F_R", 0) == 0 && m.find("_peak_") != m.npos);
    const auto* hard = rung_at(c, kHard);
    const auto* soft = rung_at(c, kSoft);
    if (hard && soft)
        for (const auto& [m, h] : hard->values)
            if (auto it = soft->values.find(m); it != soft->values.end() && h != 0)
                c.change[m] = std::fabs(h - it->second) / std::fabs(h);
    return c;
}

// The rule at each interval, with the scatter of this case or, without realisation rungs, the
// largest of the other cases' (said in scatter_from).
void apply_rule(ConvergenceCase& c, const std::vector<ConvergenceCase>& all) {
    if (c.seeds.empty()) {
        std::vector<std::string> donors;
        for (const auto& o : all)
            if (&o != &c && !o.seeds.empty()) {
                donors.push_back(o.case_name);
                for (const auto& [m, v] : o.scatter)
                    c.scatter[m] = std::max(c.scatter.count(m) ? c.scatter[m] : 0.0, v);
            }
        if (!donors.empty())
            c.scatter_from =
                "the largest of " + join(donors) + "'s realisation rungs (this case has none)";
    }
    for (double ms : convergence_intervals_ms()) {
        const std::string m = force_peak_metric("R1", "mean", ms);
        auto ch = c.change.find(m);
        auto sc = c.scatter.find(m);
        if (ch == c.change.end()) {
            c.meets[ms] = std::nullopt;
            c.why_not_judged[ms] = !rung_at(c, kHard) || !rung_at(c, kSoft)
                                       ? "the 5 GPa or 50 GPa rung is not done"
                                       : "no " + m + " in the 5 and 50 GPa rungs";
        } else if (sc == c.scatter.end()) {
            c.meets[ms] = std::nullopt;
            c.why_not_judged[ms] = "no realisation scatter of " + m + " measured";
        } else {
            c.meets[ms] = ch->second <= kConvergenceChange && ch->second <= sc->second;
        }
        if (!c.pick_ms && c.meets[ms].value_or(false)) c.pick_ms = ms;
    }
    // Settled: met here and at every longer interval (all judged).
    for (auto it = c.meets.rbegin(); it != c.meets.rend() && it->second.value_or(false); ++it)
        c.settled_ms = it->first;
    bool judged = false;
    for (const auto& [ms, m] : c.meets) judged = judged || m.has_value();
    if (c.pick_ms) {
        c.pick_note = ms_text(*c.pick_ms) + ": the smallest interval meeting the rule here";
        // The rule compares two stiffnesses; a longer interval that fails it shows the peak has
        // not settled at the pick, the two agree by coincidence.
        std::vector<std::string> longer;
        for (const auto& [ms, m] : c.meets)
            if (ms > *c.pick_ms && m.has_value() && !*m) longer.push_back(ms_text(ms));
        if (!longer.empty())
            c.pick_note += " (not met at the longer " + join(longer) +
                           ": met by coincidence, not convergence)";
    } else if (!judged)
        c.pick_note = "not judged: " + c.why_not_judged.begin()->second;
    else
        c.pick_note = "no interval meets the rule here" +
                      std::string(c.why_not_judged.empty() ? "" : " (some intervals not judged)");
}

// A case the rule can judge: its 5 GPa and 50 GPa rungs are done. Another case of the table (a
// single stiffness, the base of a width or seed ladder) is shown but does not decide the pick.
bool has_ladder(const ConvergenceCase& c) { return rung_at(c, kHard) && rung_at(c, kSoft); }

// The reading that asks the bound at the pick and at every longer interval: the largest of the
// judged cases' settled intervals, when every one has one.
void add_settled_reading(Convergence& out) {
    std::vector<std::string> each;
    for (const auto& c : out.cases) {
        if (!has_ladder(c)) continue;
        if (!c.settled_ms) return;
        out.settled_ms = std::max(out.settled_ms.value_or(0.0), *c.settled_ms);
        each.push_back(c.case_name + " " + ms_text(*c.settled_ms));
    }
    if (out.settled_ms)
        out.pick_note +=
            ". Read as met at that interval and at every longer one "
            "(experiments/CHOICES.md): " +
            ms_text(*out.settled_ms) + " on every case (" + join(each) + ")";
}

}  // namespace

Convergence force_convergence(const TradeSet& set) {
    Convergence out;
    for (const auto& s : set.studies) {
        const auto spec = parse_case(s.case_name);
        if (!spec || spec->variant != "baffle") continue;
        ConvergenceCase c = study_case(s);
        if (!c.stiffness.empty()) out.cases.push_back(std::move(c));
    }
    for (auto& c : out.cases) apply_rule(c, out.cases);
    if (out.cases.empty()) {
        out.pick_note = "no trade study of a baffle case with done stiffness rungs";
        return out;
    }
    std::vector<std::string> names, unladdered;
    for (const auto& c : out.cases) (has_ladder(c) ? names : unladdered).push_back(c.case_name);
    for (double ms : convergence_intervals_ms()) {
        bool all = !names.empty();
        for (const auto& c : out.cases)
            if (has_ladder(c)) all = all && c.meets.at(ms).value_or(false);
        if (!all) continue;
        out.pick_ms = ms;
        out.pick_note = ms_text(ms) + ": the smallest interval meeting the rule on every case " +
                        "of the table with 5 and 50 GPa rungs (" + join(names) + ")";
        if (!unladdered.empty()) out.pick_note += "; without them, not judged: " + join(unladdered);
        // experiments/CHOICES.md names the cases the rule is measured on.
        std::vector<std::string> missing;
        for (const char* k : kRuleCases)
            if (std::none_of(out.cases.begin(), out.cases.end(),
                             [&](const ConvergenceCase& c) { return c.case_name == k; }))
                missing.push_back(k);
        if (!missing.empty())
            out.pick_note += "; the rule also needs " + join(missing) +
                             ", which has no stiffness rungs with interval peaks: not applied yet";
        for (const auto& c : out.cases)
            if (c.pick_note.find("coincidence") != std::string::npos)
                out.pick_note += "; " + c.case_name + ": " + c.pick_note;
        add_settled_reading(out);
        return out;
    }
    std::vector<std::string> undecided;
    for (const auto& c : out.cases)
        if (c.pick_note.rfind("not judged", 0) == 0) undecided.push_back(c.case_name);
    out.pick_note =
        undecided.size() == out.cases.size()
            ? "none: not judged on any case (" + join(undecided) + ", see each)"
            : "none: no interval meets the rule on every case" +
                  (undecided.empty() ? std::string() : " (not judged on " + join(undecided) + ")");
    return out;
}

json::Value convergence_json(const Convergence& c) {
    json::Array intervals;
    for (double ms : convergence_intervals_ms()) intervals.push_back(ms);
    json::Object cases;
    for (const auto& k : c.cases) {
        json::Array rungs, seeds;
        for (const auto& r : k.stiffness) {
            json::Object v;
            for (const auto& [m, x] : r.values) v[m] = x;
            rungs.push_back(
                json::Object{{"name", r.name}, {"young_modulus", r.young}, {"values", v}});
        }
        for (const auto& s : k.seeds) seeds.push_back(s);
        json::Object scatter, change, meets;
        for (const auto& [m, x] : k.scatter) scatter[m] = x;
        for (const auto& [m, x] : k.change) change[m] = x;
        for (const auto& [ms, x] : k.meets) {
            char b[16];
            std::snprintf(b, sizeof b, "%g", ms);
            meets[b] = x ? json::Value(*x) : json::Value(nullptr);
        }
        cases[k.case_name] = json::Object{
            {"file", k.file},
            {"source", k.source},
            {"rungs", rungs},
            {"realisation_rungs", seeds},
            {"scatter", scatter},
            {"scatter_from", k.scatter_from},
            {"change_5_to_50GPa", change},
            {"meets_rule", meets},
            {"pick_ms", k.pick_ms ? json::Value(*k.pick_ms) : json::Value(nullptr)},
            {"pick_note", k.pick_note},
            {"horizon_s", k.horizon > 0 ? json::Value(k.horizon) : json::Value(nullptr)}};
    }
    return json::Object{
        {"intervals_ms", intervals},
        {"metric_names", "F_<R1|R2>_peak_<mean|inst>_<interval>ms"},
        {"max_change", kConvergenceChange},
        {"pick_ms", c.pick_ms ? json::Value(*c.pick_ms) : json::Value(nullptr)},
        {"pick_note", c.pick_note},
        {"settled_pick_ms", c.settled_ms ? json::Value(*c.settled_ms) : json::Value(nullptr)},
        {"cases", cases}};
}

}  // namespace bb::report
