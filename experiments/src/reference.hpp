#pragma once
// reports/reference/: the committed report of a full study, "what you should get". It holds the
// report's Markdown and diff.json, the fit, one CSV of every case's summary metrics with its
// revision, fidelity, wall time and particle-steps, and stamp.json: what the reference depends on.
// A reference is stale when any of that changed since it was made (a probe, a metric definition,
// the profile, a choice's default, a published table, a tolerance or a claim); a test then fails
// until it is regenerated (`make reference`).
#include <map>
#include <string>
#include <vector>

#include "fidelity.hpp"
#include "io/json.hpp"

namespace bb::exp {

// What a reference made now at `fidelity` would depend on: fidelity, probes_key (the parameter
// key every case's result carries, without the case name), definitions (hash of the registry),
// tables (hash of reference_tables/*.csv), scene (hash of scene_parameters: what builds the
// flume scene), profile (hash of the profile as results record it) and engine_physics (the
// engine's kPhysicsVersion).
// `text` (a report, its diff.json or fit) with no machine's path: the source tree's own paths
// relative to it, an absolute results folder (a study kept outside the checkout) as DIR_results.
// What ship_reference writes.
std::string portable_text(std::string text, const std::string& results_dir);

// The profile as a result records it (its to_json without measured_error, which is
// documentation): the reference's stamp hashes it, the noise model stores it.
std::string profile_text(const Fidelity& f);

json::Value reference_dependencies(const std::string& fidelity, const std::string& reference_dir);
// The same for a profile as given (a test changes one of its fields).
json::Value reference_dependencies(const Fidelity& f, const std::string& reference_dir);

// The ways the reference in `dir` is stale against the code and tables of now, one line each
// (empty: current). A missing or unreadable stamp.json is one such line.
std::vector<std::string> reference_staleness(const std::string& dir,
                                             const std::string& reference_dir);

// A reference whose rerun is planned but not made yet: `pending.json` in its folder names, per
// dependency that is allowed to be stale (any key of reference_dependencies but fidelity), why it
// changed.
// Empty when the folder has no pending.json; a pending.json that is not such an object, or
// names another dependency, is a bb::UserError.
std::map<std::string, std::string> reference_pending(const std::string& dir);

// The staleness lines of `dir` that its pending.json does not declare, and one line per
// declaration whose dependency is no longer stale (the rerun happened: delete pending.json).
// Empty: the reference is current, or stale only in the ways its pending rerun declares.
std::vector<std::string> undeclared_staleness(const std::string& dir,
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

// How another run of the study compares with a committed reference (`reference --compare`): for
// every case current in both and every compared metric, the same number (as cases.csv prints it,
// 6 significant digits), within the realisation band, outside it, or not judged (no band for the
// metric, or a published zero). The band of a metric is twice the root mean square of the
// relative seed-to-seed differences (`effect_vs_base`) of the done realisation rungs of the
// committed trade study: about a 95 % interval of the difference two realisations of a case make,
// measured on the trade study's cases only (other cases may scatter more; few rungs make it rough).
struct CompareRequest {
    std::string results_dir = "results";
    std::string reference_out = "reports/reference";
    int seed = 0;              // the results' packing seed; 0: the profile's own
    std::string tradeoff_dir;  // committed trade files; empty: experiments/tradeoff
};

struct MetricBand {
    double band = 0;                 // 2 x RMS of the relative differences
    std::vector<std::string> rungs;  // "<case> <rung>" the differences came from
};

// Per case variant ("baffle", "free": a free run's M1 depth is another quantity than the pile-up
// a baffle run measures there) and metric, from the done realisation rungs of every trade file in
// `tradeoff_dir`.
using Bands = std::map<std::string, std::map<std::string, MetricBand>>;
Bands realisation_bands(const std::string& tradeoff_dir);

struct Comparison {
    int cases = 0;          // current in both
    int cases_missing = 0;  // current in the reference, not in the results
    // Of those, the results files there that were refused: "<path>: <state>: <why>" each.
    std::vector<std::string> set_aside;
    int same = 0, within = 0, outside = 0, not_judged = 0;
    std::string text;  // the printed report: summary, per-case lines, the metrics outside
    // The same, machine-readable: {results, reference, fidelity, seed, counts: {cases,
    // cases_missing, same, within, outside, not_judged}, metrics: [{case, metric, reference,
    // ours, difference, band, verdict}]} (verdict: same | within | outside | not judged).
    json::Value json;
};

Comparison compare_with_reference(const CompareRequest& r);

}  // namespace bb::exp
