#pragma once
// results/<case>.h5, the hand-over from a run to the fits and the report: its one writer and its
// one reader (layout: experiments/RESULTS_FORMAT.md). The file records the case it holds and a
// checksum of its data; the reader refuses a file whose case is not the one asked for (a baffle
// result renamed to its free twin's file name is not a free flow), whose checksum does not match
// its data, or whose format version is not this program's.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "catalog.hpp"
#include "registry.hpp"

namespace bb::results {

// Version 2: typed reader and writer, case name and checksum checked on read.
inline constexpr long long kFormatVersion = 2;

// Everything a run writes.
struct Result {
    std::string case_name;
    std::string fidelity;                   // profile name
    std::string fidelity_json;              // the profile with every override, as JSON
    std::string parameter_key;              // everything the result depends on (stale detection)
    std::string choices_json;               // the scene's recorded choices, a JSON object
    std::map<std::string, double> numbers;  // run attributes: dt, E_0, wall_time, ...
    std::map<std::string, std::string> strings;  // end_reason, git_revision, machine, ...
    metrics::Series series;                      // probe name -> samples ("m1/u_f")
    std::map<std::string, double> summary;       // case metric name -> value
    // Optional particle snapshots: time, and per particle x, y, z, vx, vy, vz, radius.
    std::vector<double> snapshot_t;
    std::vector<std::vector<double>> snapshots;
};

// Writes `path` atomically (<path>.part, renamed when complete). Throws bb::UserError when the
// case is not in the catalog or a series name is not a registry probe.
void write(const std::string& path, const Result& r);

enum class State {
    ok,
    missing,     // no file
    partial,     // only <case>.h5.part: the run did not finish
    incomplete,  // root attribute complete != 1
    unreadable,  // not HDF5, or a part is missing
    old_format,  // another format_version: re-run the case
    wrong_case,  // the file holds another case than its name says
    corrupt,     // its data do not match its checksum
};
const char* state_name(State s);  // "ok", "missing", ...

// A results file that passed every check. Its summary and attributes are read at open; a series
// is read from the file when first asked for (pair metrics may read one). As a registry
// CaseView it answers a case metric with its stored value; one that reduces series and is not
// stored reads NaN (the run stores every one), one of other metrics is computed from theirs.
class File : public metrics::EvaluatingCase {
  public:
    File(std::string path, const exp::Case& c, Result header, std::vector<std::string> names);
    const std::string& path() const { return path_; }
    // Everything but the series (Result::series is empty here).
    const Result& header() const { return header_; }
    const std::vector<std::string>& series_names() const { return names_; }
    bool has_series(const std::string& name) const;

    const exp::Case& spec() const override { return case_; }
    const std::vector<double>* series(const std::string& name) const override;
    double attr(const std::string& name) const override;

  protected:
    bool reduces_series() const override { return false; }

  private:
    std::string path_;
    const exp::Case& case_;
    Result header_;
    std::vector<std::string> names_;
    mutable metrics::Series loaded_;
};

struct Opened {
    State state = State::missing;
    std::string detail;  // one line: what is wrong and what to do
    std::shared_ptr<const File> file;
    bool ok() const { return state == State::ok; }
};

// Opens and checks a results file. `expected_case` is the case the caller looks for; empty
// takes it from the file name (<case>.h5). Never throws for a bad file: the state says why.
Opened open(const std::string& path, const std::string& expected_case = "");
// results/<case>.h5 in `dir`.
std::string path_for(const std::string& dir, const std::string& case_name);

// Whether a file in `state` is one a reader sets aside: there under its final name, and refused
// (incomplete, unreadable, old format, wrong case, corrupt). A missing file or an unfinished run
// (only its .part) never was a result.
bool set_aside(State state);
// The results files of the catalog's cases in `dir` that a reader sets aside, one line each:
// "<path>: <state>: <what is wrong and what to do>". `report`, `reference --compare` and `sweep`
// print them, so that a corrupt, renamed or foreign file never just reads "not run".
std::vector<std::string> set_aside_files(const std::string& dir);

}  // namespace bb::results
