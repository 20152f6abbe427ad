// The run conditions of the first screen (conditions.hpp).
#include "conditions.hpp"

#include <cmath>
#include <cstdio>

#include "text.hpp"

namespace bb::report {

namespace {

std::string cases_word(size_t n) { return std::to_string(n) + (n == 1 ? " case" : " cases"); }

std::string names(const std::vector<std::string>& v, size_t at_most = 3) {
    std::string o;
    for (size_t i = 0; i < v.size() && i < at_most; ++i) o += (i ? ", " : "") + v[i];
    if (v.size() > at_most) o += ", …";
    return o;
}

std::string ms(double seconds) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g ms", seconds * 1e3);
    return b;
}

// A JSON value as a choice's text: strings bare, the rest compact JSON.
std::string value_text(const json::Value& v) {
    return v.is_string() ? v.string() : json::dump(v, -1);
}

// Nested objects become dotted keys: {"gate": {"mode": "instant"}} -> gate.mode = instant.
void flatten(const json::Value& v, const std::string& prefix,
             std::map<std::string, std::string>& out) {
    if (v.is_object() && !v.object().empty()) {
        for (const auto& [k, x] : v.object())
            if (k.empty() || k[0] != '_') flatten(x, prefix.empty() ? k : prefix + "." + k, out);
        return;
    }
    out[prefix] = value_text(v);
}

// The recorded choices of one case: parsed when `choices` is a JSON object, else nullopt.
std::optional<std::map<std::string, std::string>> parsed_choices(const std::string& text) {
    try {
        const json::Value v = json::parse(text, "choices");
        if (!v.is_object()) return std::nullopt;
        std::map<std::string, std::string> out;
        flatten(v, "", out);
        return out;
    } catch (const std::exception&) {
        return std::nullopt;
    }
}

std::string root_string(const CaseData& c, const char* k) {
    auto it = c.root_strings.find(k);
    return it == c.root_strings.end() ? "" : it->second;
}

void add_choices(const CaseData& c, Conditions& out, std::vector<std::string>& without) {
    const std::string text = root_string(c, "choices");
    if (text.empty()) {
        without.push_back(c.name);
        return;
    }
    if (auto parsed = parsed_choices(text)) {
        for (const auto& [k, v] : *parsed) out.choices[k].by_value[v].push_back(c.name);
    } else {
        out.choices_prose.by_value[text].push_back(c.name);
    }
}

}  // namespace

std::string Tally::text() const {
    std::string t;
    if (by_value.empty()) {
        t = "not recorded";
    } else if (by_value.size() == 1) {
        t = by_value.begin()->first + " (" + cases_word(by_value.begin()->second.size()) + ")";
    } else {
        t = "cases disagree: ";
        bool first = true;
        for (const auto& [v, cs] : by_value) {
            t += (first ? "" : "; ") + v + " (" + cases_word(cs.size()) + ": " + names(cs) + ")";
            first = false;
        }
    }
    if (!unrecorded.empty() && !by_value.empty())
        t += "; not recorded by " + cases_word(unrecorded.size()) + " (" + names(unrecorded) + ")";
    return t;
}

json::Value Tally::to_json() const {
    json::Object values;
    for (const auto& [v, cs] : by_value) {
        json::Array a;
        for (const auto& c : cs) a.push_back(c);
        values[v] = a;
    }
    json::Array un;
    for (const auto& c : unrecorded) un.push_back(c);
    return json::Object{{"values", values}, {"unrecorded", un}, {"agree", agree()}};
}

Conditions run_conditions(const std::map<std::string, CaseData>& cases, const TradeSet& trade) {
    Conditions out;
    std::vector<std::string> without_choices;
    for (const auto& [n, c] : cases) {
        if (!c.ok()) continue;
        ++out.finished;
        const std::string f = root_string(c, "fidelity");
        if (f.empty())
            out.fidelity.unrecorded.push_back(n);
        else
            out.fidelity.by_value[f].push_back(n);
        auto si = c.root_numbers.find("sample_interval");
        if (si == c.root_numbers.end() || !std::isfinite(si->second))
            out.sample_interval.unrecorded.push_back(n);
        else
            out.sample_interval.by_value[ms(si->second)].push_back(n);
        add_choices(c, out, without_choices);
    }
    for (auto& [k, t] : out.choices)
        for (const auto& [n, c] : cases)
            if (c.ok()) {
                bool has = false;
                for (const auto& [v, cs] : t.by_value)
                    for (const auto& x : cs) has = has || x == n;
                if (!has) t.unrecorded.push_back(n);
            }
    out.choices_prose.unrecorded = without_choices;
    for (const auto& [p, cs] : out.fidelity.by_value)
        out.measured += (out.measured.empty() ? "" : "; ") + p + ": " +
                        (p == "paper" ? std::string("Table 1 as printed, the reference physics")
                                      : profile_measurement(p, trade));
    return out;
}

std::vector<Conditions::Line> Conditions::lines() const {
    std::vector<Line> l;
    if (finished == 0) {
        l.push_back({"Fidelity", "no finished case", false});
        return l;
    }
    l.push_back({"Fidelity", fidelity.text() + (measured.empty() ? "" : " — " + measured),
                 !fidelity.agree()});
    // The Table 6/8 peaks read the interval means over the choice force_interval; the
    // instantaneous samples (raw plots) come every sampling interval.
    const auto fi = choices.find("force_interval");
    std::string force = sample_interval.by_value.empty()
                            ? "sampling interval not recorded"
                            : "instantaneous samples every " + sample_interval.text();
    bool force_split = !sample_interval.agree();
    if (fi != choices.end() && !fi->second.by_value.empty()) {
        std::string mean = fi->second.text();
        if (fi->second.agree() && fi->second.unrecorded.empty())
            if (const auto v = text::parse_num(fi->second.by_value.begin()->first)) mean = ms(*v);
        force =
            "peaks of the 5-point smoothed interval mean over " + mean + " (Tables 6, 8); " + force;
        force_split = force_split || !fi->second.agree();
    }
    l.push_back({"Force probe", force, force_split});
    if (choices.empty() && choices_prose.by_value.empty())
        l.push_back({"Choices", "not recorded by the results files", false});
    std::string agreed, split;
    for (const auto& [k, t] : choices) {
        if (t.agree() && t.unrecorded.empty())
            agreed += (agreed.empty() ? "" : " · ") + k + ": " + t.by_value.begin()->first;
        else
            split += (split.empty() ? "" : "; ") + k + ": " + t.text();
    }
    if (!agreed.empty()) l.push_back({"Choices", agreed + " (every case)", false});
    if (!split.empty()) l.push_back({"Choices that differ", split, true});
    if (!choices_prose.by_value.empty()) {
        size_t n = 0;
        for (const auto& [text, cs] : choices_prose.by_value) n += cs.size();
        l.push_back({"Choices as text",
                     cases_word(n) + (n == 1 ? " records its" : " record their") +
                         " choices as one text (older results format), shown under Summary" +
                         (choices_prose.agree() ? "" : "; the texts differ"),
                     !choices_prose.agree() || !choices.empty()});
    }
    return l;
}

json::Value conditions_json(const Conditions& c) {
    json::Object ch;
    for (const auto& [k, t] : c.choices) ch[k] = t.to_json();
    return json::Object{{"finished", c.finished},
                        {"fidelity", c.fidelity.to_json()},
                        {"fidelity_measured", c.measured},
                        {"sample_interval", c.sample_interval.to_json()},
                        {"choices", ch},
                        {"choices_prose", c.choices_prose.to_json()}};
}

}  // namespace bb::report
