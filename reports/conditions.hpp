#pragma once
// The run conditions a reader needs beside the numbers, one line each: the fidelity profile of
// the finished cases with its error as the trade study measured it, the sampling interval of
// the force probe, and the choices the paper leaves open as the results files record them
// (root attribute `choices`). Where the cases disagree, the line says so and lists who holds what.
#include <map>
#include <string>
#include <vector>

#include "io/json.hpp"
#include "report.hpp"
#include "tradeoff.hpp"

namespace bb::report {

// One recorded setting across the finished cases: each value with the cases holding it.
struct Tally {
    std::map<std::string, std::vector<std::string>> by_value;
    std::vector<std::string> unrecorded;  // finished cases that do not record it
    bool agree() const { return by_value.size() <= 1; }
    // "quick (4 cases)"; "cases disagree: quick (3 cases), fast (1 case: mono-d7-a25-free)";
    // "not recorded" when no case records it. Cases that do not record it are named.
    std::string text() const;
    json::Value to_json() const;
};

struct Conditions {
    int finished = 0;
    Tally fidelity, sample_interval;       // sample_interval as text in ms ("1 ms")
    std::map<std::string, Tally> choices;  // by choice (nested JSON keys joined with '.')
    Tally choices_prose;   // results that record their choices as one text (results format 1)
    std::string measured;  // the trade study's measurement of each fidelity present
    // The first screen's lines, each {label, text, disagree}.
    struct Line {
        std::string label, text;
        bool disagree = false;
    };
    std::vector<Line> lines() const;
};

Conditions run_conditions(const std::map<std::string, CaseData>& cases, const TradeSet& trade);

// diff.json's `conditions`: {finished, fidelity, fidelity_measured, sample_interval, choices:
// {<choice>: tally}, choices_prose}, each tally {values: {<value>: [cases]}, unrecorded, agree}.
json::Value conditions_json(const Conditions& c);

}  // namespace bb::report
