// "Why we differ" for the calibration case (why_differ.hpp): offsets, effects, verdicts.
#include "why_differ.hpp"

#include <algorithm>
#include <cmath>

#include "text.hpp"

namespace bb::report {

namespace {

using Records = std::vector<std::map<std::string, std::string>>;

// The headline metrics: label, variant, results / trade key, where the paper prints it (a table
// row's group and key after the stem, or a claims.csv id).
struct Headline {
    const char *label, *variant, *metric, *group, *key;
};
const std::vector<Headline>& headlines() {
    static const std::vector<Headline> h = {
        {"u_f,max", "free", "u_f_max", "Table 3", "u_f_max"},
        {"h_f,max", "free", "h_f_max", "Table 3", "h_f_max"},
        {"N_Fr", "free", "N_Fr", "Table 3", "N_Fr"},
        {"N'_Fr", "free", "N_Fr_prime", "Table 4", "N_Fr_prime"},
        {"F_R1 peak", "baffle", "F_R1_peak", "Table 6", "R1 F_peak"},
        {"F_R2 peak", "baffle", "F_R2_peak", "Table 6", "R2 F_peak"},
        {"run-up R1", "baffle", "runup_R1_max", "Table 7", "R1 h_r_peak"},
        {"run-up R2", "baffle", "runup_R2_max", "Table 7", "R2 h_r_peak"},
        {"run-up start time", "baffle", "t_runup_start", "Claims", "fig9_runup_start_time"},
        {"run-up peak time", "baffle", "t_runup_peak", "Claims", "fig9_runup_peak_time"}};
    return h;
}

bool near(double a, double b) { return std::fabs(a - b) <= 1e-6 * std::fabs(b); }

const Row* row_of(const std::vector<Row>& rows, const std::string& stem, const Headline& h) {
    for (const auto& r : rows) {
        if (r.group != h.group) continue;
        if (r.group == "Claims" ? r.key.rfind(std::string(h.key) + " ", 0) == 0
                                : r.key == stem + " " + h.key)
            return &r;
    }
    return nullptr;
}

// The cell's band as a fraction of the published value: tolerances.csv max(relative,
// absolute / |published|) for a table cell, the claim's half-width / |published| for a claim.
std::optional<double> band_of(const Row& r, const Records& tolerances) {
    if (!r.published || *r.published == 0) return std::nullopt;
    const double pub = std::fabs(*r.published);
    if (r.group == "Claims")
        return r.tolerance_value ? std::optional(*r.tolerance_value / pub) : std::nullopt;
    const Tolerance t =
        find_tolerance(tolerances, r.group, r.quantity.substr(0, r.quantity.find(' ')));
    if (!t.found) return std::nullopt;
    return std::max(t.relative >= 0 ? t.relative : 0.0, t.absolute >= 0 ? t.absolute / pub : 0.0);
}

const TradeStudy* study_of(const TradeSet& set, const std::string& name) {
    for (const auto& s : set.studies)
        if (s.case_name == name) return &s;
    return nullptr;
}

// Which result is "ours" for a variant, and at which stiffness and width it ran.
struct Profile {
    std::string name, source;
    std::optional<double> young;
    std::optional<bool> paper_width;
};

Profile profile_of(const std::map<std::string, CaseData>& cases, const std::string& name,
                   const TradeStudy* s, const std::string& hint) {
    Profile p;
    auto it = cases.find(name);
    if (it != cases.end() && it->second.ok()) {
        const CaseData& c = it->second;
        p.source = "results file";
        if (auto f = c.root_strings.find("fidelity"); f != c.root_strings.end()) p.name = f->second;
        if (auto e = c.root_numbers.find("young_modulus"); e != c.root_numbers.end())
            p.young = e->second;
        if (auto w = c.root_numbers.find("width_scale"); w != c.root_numbers.end())
            p.paper_width = near(w->second, 1.0);
        return p;
    }
    const TradeRung* r = s ? s->rung(hint) : nullptr;
    if (!r || !r->is_profile() || !r->done()) return p;
    p.name = hint, p.source = "trade-study rung " + hint, p.young = r->young_modulus;
    const TradeRung* paper = s->rung("paper");
    if (paper && paper->periods && r->periods) p.paper_width = near(*r->periods, *paper->periods);
    return p;
}

}  // namespace

std::string effect_verdict(double o, double e, double s, double b) {
    if (std::fabs(e) <= s) return verdict::kWithinScatter;
    if (o == 0 || (e > 0) == (o > 0)) return verdict::kNo;
    const double left = (1 + o) * (1 + e) - 1;
    if (std::fabs(left) <= b) return verdict::kExplains;
    if (std::fabs(left) < std::fabs(o)) return verdict::kPartly;
    return verdict::kNo;
}

namespace {

// The paper's stiffness: the trade file's `paper` rung, else its stiffest `young` rung.
std::optional<double> paper_young(const TradeStudy& s) {
    if (const TradeRung* p = s.rung("paper"); p && p->young_modulus) return p->young_modulus;
    std::optional<double> e;
    for (const auto& r : s.rungs)
        if (r.ladder == "young" && r.young_modulus) e = std::max(e.value_or(0.0), *r.young_modulus);
    return e;
}

const TradeRung* young_rung(const TradeStudy& s, double e) {
    for (const auto& r : s.rungs)
        if (r.ladder == "young" && r.done() && r.young_modulus && near(*r.young_modulus, e))
            return &r;
    return nullptr;
}

std::optional<double> value_of(const TradeRung* r, const std::string& m) {
    if (!r) return std::nullopt;
    auto it = r->values.find(m);
    if (it == r->values.end()) return std::nullopt;
    return it->second;
}

DifferEffect stiffness_effect(const TradeStudy* s, const Profile& p, const std::string& m) {
    DifferEffect d;
    const auto paper = s ? paper_young(*s) : std::nullopt;
    if (!s || !p.young || !paper) {
        d.verdict = verdict::kNotMeasured;
        d.note = !s ? "no trade study" : "the profile's stiffness is not known";
        return d;
    }
    if (near(*p.young, *paper)) {
        d.verdict = verdict::kNotApplicable;
        d.note = "the profile runs the paper's stiffness";
        return d;
    }
    const TradeRung *from = young_rung(*s, *p.young), *to = young_rung(*s, *paper);
    const auto a = value_of(from, m), b = value_of(to, m);
    if (!a || !b || *a == 0) {
        d.verdict = verdict::kNotMeasured;
        d.note = !from ? "no done young rung at the profile's stiffness"
                 : !to ? "no done young rung at the paper's stiffness"
                       : "the young rungs do not give " + m;
        return d;
    }
    d.value = *b / *a - 1;
    d.note = to->name + " over " + from->name;
    return d;
}

// A rung's effect against its base (width and choices rungs), or why there is none.
DifferEffect rung_effect(const TradeRung* r, const std::string& m) {
    DifferEffect d;
    if (!r || !r->done()) {
        d.verdict = verdict::kNotMeasured;
        d.note = !r ? "no such rung" : r->status;
        return d;
    }
    auto it = r->effect_vs_base.find(m);
    if (it == r->effect_vs_base.end()) {
        d.verdict = verdict::kNotMeasured;
        d.note = "the rung has no " + m;
        return d;
    }
    d.value = it->second;
    d.note = r->name + " against " + r->base;
    return d;
}

std::optional<double> scatter_of(const TradeStudy* s, const std::string& m,
                                 std::vector<std::string>& seeds) {
    std::optional<double> out;
    if (!s) return out;
    for (const auto& r : s->rungs)
        if (r.ladder == "realisation" && r.done())
            if (auto it = r.effect_vs_base.find(m); it != r.effect_vs_base.end()) {
                out = std::max(out.value_or(0.0), std::fabs(it->second));
                seeds.push_back(r.name);
            }
    return out;
}

std::string join(const std::vector<std::string>& v) {
    std::string o;
    for (const auto& x : v) o += (o.empty() ? "" : ", ") + x;
    return o;
}

const TradeRung* first_of_ladder(const TradeStudy* s, const std::string& ladder) {
    if (!s) return nullptr;
    for (const auto& r : s->rungs)
        if (r.ladder == ladder) return &r;
    return nullptr;
}

std::vector<DifferColumn> columns_of(const std::vector<const TradeStudy*>& studies) {
    std::vector<DifferColumn> cols;
    // With a done paper rung, the paper's whole set-up is measured at once (its stiffness, time
    // step and width against the profile's result).
    if (std::any_of(studies.begin(), studies.end(), [](const TradeStudy* s) {
            const TradeRung* p = s ? s->rung("paper") : nullptr;
            return p && p->done();
        }))
        cols.push_back({"paper", "paper",
                        "the paper rung (the paper's stiffness, time step and width) over ours"});
    cols.push_back(
        {"stiffness", "stiffness", "the paper's stiffness against the profile's (young rungs)"});
    cols.push_back({"width", "width", "the paper's width against one period (width rung)"});
    for (const TradeStudy* s : studies) {
        if (!s) continue;
        for (const auto& r : s->rungs)
            if (r.ladder == "choices" && std::none_of(cols.begin(), cols.end(), [&](const auto& c) {
                    return c.name == r.name;
                }))
                cols.push_back({r.name, "choice", r.label});
    }
    return cols;
}

// Everything the trade study says about one metric's offset.
void add_effects(DifferRow& row, const TradeStudy* study, const Profile& p,
                 const std::vector<DifferColumn>& cols) {
    std::vector<std::string> seeds;
    row.scatter = scatter_of(study, row.metric, seeds);
    row.scatter_from = row.scatter ? "realisation rungs " + join(seeds)
                                   : "not measured (no realisation rung with " + row.metric + ")";
    for (const auto& c : cols) {
        DifferEffect e;
        if (c.kind == "paper") {
            const TradeRung* pr = study ? study->rung("paper") : nullptr;
            const auto v = value_of(pr && pr->done() ? pr : nullptr, row.metric);
            if (v && row.ours && *row.ours != 0) {
                e.value = *v / *row.ours - 1;
                e.note = "paper rung over ours (" + row.ours_source + ")";
            } else {
                e.verdict = verdict::kNotMeasured;
                e.note = !pr || !pr->done() ? "the paper rung of this case is not done"
                                            : "no " + row.metric + " in the paper rung";
            }
        } else if (c.kind == "stiffness") {
            e = stiffness_effect(study, p, row.metric);
        } else if (c.kind == "width" && p.paper_width.value_or(false)) {
            e.verdict = verdict::kNotApplicable;
            e.note = "the profile runs the paper's width";
        } else {
            e = rung_effect(c.kind == "width" ? first_of_ladder(study, "width")
                                              : (study ? study->rung(c.name) : nullptr),
                            row.metric);
        }
        row.effects[c.name] = e;
    }
}

// The verdicts: each effect against the offset, and the row's.
void judge_row(DifferRow& row) {
    if (!row.published) {
        row.verdict = "no published value";
        return;
    }
    if (!row.offset) {
        row.verdict = "not run";
        return;
    }
    const double o = *row.offset, s = row.scatter.value_or(0.0);
    const double b = std::max(s, row.band.value_or(0.0));
    // At paper fidelity: the paper rung's value when it ran, else the stiffness and width
    // effects applied to ours.
    double fid = 1 + o;
    const auto paper = row.effects.find("paper");
    const bool measured = paper != row.effects.end() && paper->second.value;
    if (measured) fid *= 1 + *paper->second.value;
    for (auto& [name, e] : row.effects) {
        if (!e.value) continue;
        if (!measured && (name == "stiffness" || name == "width")) fid *= 1 + *e.value;
        e.verdict = effect_verdict(o, *e.value, s, b);
        if (e.verdict == verdict::kExplains) row.explained_by.push_back(name);
        if (e.verdict == verdict::kPartly) row.partly_explained_by.push_back(name);
    }
    row.at_paper_fidelity = fid - 1;
    if (std::fabs(o) <= b)
        row.verdict = "agrees (within ±" + percent(b, false) + ")";
    else if (!row.explained_by.empty())
        row.verdict = "explained by " + join(row.explained_by);
    else if (!row.partly_explained_by.empty())
        row.verdict = "partly explained by " + join(row.partly_explained_by);
    else
        row.verdict = "not explained";
}

}  // namespace

WhyDiffer why_we_differ(const std::map<std::string, CaseData>& cases, const std::vector<Row>& rows,
                        const Records& tolerances, const TradeSet& trade,
                        const std::string& fidelity_hint) {
    WhyDiffer w;
    const TradeStudy* free = study_of(trade, w.stem + "-free");
    const TradeStudy* baffle = study_of(trade, w.stem + "-baffle");
    w.columns = columns_of({baffle, free});
    std::vector<std::string> profiles;
    for (const auto& h : headlines()) {
        DifferRow row;
        row.label = h.label, row.variant = h.variant, row.metric = h.metric;
        const std::string name = w.stem + "-" + h.variant;
        const TradeStudy* study = h.variant == std::string("free") ? free : baffle;
        const Profile p = profile_of(cases, name, study, fidelity_hint);
        if (const Row* r = row_of(rows, w.stem, h)) {
            row.published = r->published;
            row.published_source =
                r->group + (r->group == "Claims" ? " " + std::string(h.key) : "");
            row.band = band_of(*r, tolerances);
            row.ours = r->ours;
        }
        if (row.ours)
            row.ours_source = "results file" + (p.name.empty() ? "" : " (" + p.name + ")");
        if (!row.ours && p.source.rfind("trade", 0) == 0) {
            row.ours = value_of(study->rung(p.name), h.metric);
            if (row.ours) row.ours_source = p.source;
        }
        if (row.ours && row.published && *row.published != 0)
            row.offset = (*row.ours - *row.published) / std::fabs(*row.published);
        add_effects(row, study, p, w.columns);
        judge_row(row);
        const std::string pt = name + ": " + (p.source.empty() ? "no result" : p.source) +
                               (p.name.empty() ? "" : " (" + p.name + ")");
        if (std::find(profiles.begin(), profiles.end(), pt) == profiles.end())
            profiles.push_back(pt);
        w.rows.push_back(std::move(row));
    }
    w.profile = join(profiles);
    if (!free) w.notes.push_back("no trade study of " + w.stem + "-free: no effects on Table 3/4");
    if (!baffle) w.notes.push_back("no trade study of " + w.stem + "-baffle: no effects on forces");
    return w;
}

}  // namespace bb::report
