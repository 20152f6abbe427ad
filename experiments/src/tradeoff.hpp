#pragma once
// The speed-against-accuracy study (issue 7): ladders of fidelity knobs as data
// (experiments/tradeoff/ladders.json), each rung a run of the case compared with the reference.
// Output format: experiments/RESULTS_FORMAT.md, "Trade study".
#include <map>
#include <string>
#include <vector>

#include "catalog.hpp"
#include "io/json.hpp"
#include "run.hpp"

namespace bb::exp {

struct Rung {
    std::string name, ladder, label, base;  // base: "" for none
    std::string profile = "paper";
    json::Value overrides;  // periods, young, young_floor, dt_over_rayleigh, skin, ...
};

struct Ladders {
    std::vector<std::string> cases;
    std::map<std::string, std::vector<std::string>> case_rungs;  // a case's subset (absent: all)
    // A case's horizon for every one of its rungs (s; absent: the profile's), e.g. to measure
    // the force peaks of an expensive case without its drainage.
    std::map<std::string, double> case_max_time;
    double max_time_for(const std::string& case_name) const {
        const auto it = case_max_time.find(case_name);
        return it == case_max_time.end() ? 0.0 : it->second;
    }
    std::vector<std::string> reference;  // rung names, the first one done is the reference
    std::vector<std::string> metrics;
    // Headline metrics by variant ("baffle", "free"; "" for every case): a baffle run's M1 depth
    // is the pile-up in front of R1, so Table 3's u_f, h_f, N_Fr are headline on the free twin.
    std::map<std::string, std::vector<std::string>> headline;
    std::vector<Rung> rungs;
    const Rung& rung(const std::string& name) const;  // throws UserError listing the names
    std::vector<const Rung*> rungs_for(const std::string& case_name) const;
    const std::vector<std::string>& headline_for(const Case& c) const;
};

// Parses and checks a ladder file (unknown override keys, bases and references are errors).
Ladders parse_ladders(const json::Value& doc, const std::string& source);
Ladders load_ladders();  // experiments/tradeoff/ladders.json

// The run options of a rung on a case. dt_over_rayleigh becomes an explicit dt from the Rayleigh
// time of the smallest particle at the rung's stiffness; max_time > 0 is the case's horizon
// (Ladders::max_time_for).
RunOptions rung_options(const Rung& r, const Case& c, const std::string& out_root,
                        const std::string& cache_dir, int threads, double max_time = 0);

// Reads every rung's result and compares it with the reference and its base (the JSON of
// RESULTS_FORMAT.md). Rungs without a current result are listed as "not run".
json::Value collect_tradeoff(const Ladders& L, const Case& c, const std::string& out_root,
                             const std::string& cache_dir);

// The committed trade study, experiments/tradeoff/<case>.json (ladders.json excluded), in file-name
// order; files that do not parse are left out.
std::vector<json::Value> committed_trade_studies();

// What the committed trade study (experiments/tradeoff/<case>.json) measured for a profile: its
// largest headline error against the reference and its speed-up, per case; the profile's
// measured_error text of fidelity.json when no trade file has that profile's rung.
std::string profile_measurement(const Fidelity& f);

// The table `bafflebench tradeoff` prints.
std::string tradeoff_table(const json::Value& t);

// `bafflebench tradeoff`: which cases, rungs and ladders, and how to run them.
struct TradeRequest {
    std::vector<std::string> cases, rungs, ladders;
    int jobs = 0, threads = 1;
    std::string out = "results/tradeoff", cache = "cache";
    bool list = false, collect_only = false;
};
// Lists, runs (the rungs without a current result, costliest first, a packing built once) and
// collects the trade study into <out>/<case>/tradeoff.json (tradeoff_run.cpp).
void run_tradeoff(const TradeRequest& request);

}  // namespace bb::exp
