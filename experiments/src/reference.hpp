#pragma once
// reports/reference/: the committed report of a full study, "what you should get". It holds the
// report's Markdown and diff.json, the fit, one CSV of every case's summary metrics with its
// revision, fidelity, wall time and particle-steps, and stamp.json: what the reference depends on.
// A reference is stale when any of that changed since it was made (a probe, a metric definition,
// the profile, a choice's default, a published table, a tolerance or a claim); a test then fails
// until it is regenerated (`make reference`).
#include <string>
#include <vector>

#include "io/json.hpp"

namespace bb::exp {

// What a reference made now at `fidelity` would depend on: fidelity, probes_key (the parameter
// key every case's result carries, without the case name), definitions (hash of the registry),
// tables (hash of reference_tables/*.csv).
json::Value reference_dependencies(const std::string& fidelity, const std::string& reference_dir);

// The ways the reference in `dir` is stale against the code and tables of now, one line each
// (empty: current). A missing or unreadable stamp.json is one such line.
std::vector<std::string> reference_staleness(const std::string& dir,
                                             const std::string& reference_dir);

struct ShipRequest {
    std::string results_dir = "results";
    std::string report_dir = "reports/out";  // report.md and diff.json of `bafflebench report`
    std::string fit_file;                    // empty: <results>/fit.json
    std::string out_dir = "reports/reference";
    std::string fidelity = "quick";
};

// Writes the reference folder (text only) from a finished report of the results; the cases of
// the catalog without a current result at the fidelity are listed as such in cases.csv and
// counted in stamp.json. Returns a one-line summary.
std::string ship_reference(const ShipRequest& r);

}  // namespace bb::exp
