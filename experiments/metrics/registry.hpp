#pragma once
// The registry: one definition per probe (what a run samples, where, in which unit) and one per
// summary metric (how it is reduced from which series or metrics, its unit, what it feeds). The
// run, the fits and the report all ask it; no other code computes a metric. `bafflebench metrics`
// prints it, experiments/README.md documents it (the table there is generated from it).
//
// Two kinds of metric:
//  - case metrics are reductions of one case's series (peak, value at, impulse, ratio, ...). A
//    run computes every one that applies and stores it in its results file's /summary; a reader
//    takes the stored value, or computes it from the stored series when the file lacks it.
//  - pair metrics need a baffle case and its free twin (α_dyn, run-up ratios, Ψe, Ψm, energy
//    differences). They are computed when asked, from the two cases' metrics and series.
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "catalog.hpp"
#include "io/json.hpp"

namespace bb::metrics {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using Series = std::map<std::string, std::vector<double>>;

// Where a probe samples or which cases a metric applies to.
enum class Scope {
    all,     // every case
    baffle,  // baffle cases (row forces, run-up, slit fluxes)
    bi,      // bidisperse baffle cases (species split)
    ledger,  // cases that book the energy ledger (monodisperse: Figs. 2, 3)
};
bool applies(Scope s, const exp::Case& c);

// A sampled time series of a run (the /timeseries datasets of a results file).
struct Probe {
    std::string name;    // e.g. "m1/u_f"
    std::string unit;    // SI
    std::string window;  // where it samples
    std::string doc;     // what it is
    Scope scope = Scope::all;
};

// A table cell family a metric is compared with (reference_tables/ quantity names).
struct TableCell {
    std::string source;    // "Table 3"
    std::string quantity;  // "u_f_max", "F_peak"
    std::string row;       // "R1", "R2" or ""
};

class CaseView;
class PairView;

// Which case's file holds a metric when it is asked for by a case's name: the named case
// itself, or always the baffle (forces, run-up) or the free (Tables 3–5) variant of the stem.
enum class Home { named, baffle, free };

struct Metric {
    std::string name, unit, doc;
    std::string reduction;           // maximum, value at, impulse, ratio, first crossing, ...
    std::vector<std::string> reads;  // series ("series:m1/u_f") and metrics it is computed from
    Scope scope = Scope::all;
    Home home = Home::named;
    std::vector<TableCell> cells;      // the published table cells it is compared with
    std::vector<std::string> aliases;  // other names: claims.csv's, earlier results files'
    double (*of_case)(const CaseView&) = nullptr;  // case metric
    double (*of_pair)(const PairView&) = nullptr;  // pair metric
    bool pair() const { return of_pair != nullptr; }
};

const std::vector<Probe>& probes();
const std::vector<Metric>& all();
// By name or alias; nullptr if unknown.
const Metric* find(const std::string& name_or_alias);
// Throws bb::UserError naming the metric and what is known.
const Metric& get(const std::string& name_or_alias);
const Probe* find_probe(const std::string& name);

// ---- evaluation --------------------------------------------------------------------------------

// One case as a metric sees it: its catalog entry, series, run attributes and its other metrics.
class CaseView {
  public:
    virtual ~CaseView() = default;
    virtual const exp::Case& spec() const = 0;
    // A series of this case, or nullptr when the case does not have it.
    virtual const std::vector<double>* series(const std::string& name) const = 0;
    // A run attribute (E_0, sample_interval, ...), NaN when absent.
    virtual double attr(const std::string& name) const = 0;
    // Another case metric of this case (NaN when it cannot be computed).
    virtual double metric(const std::string& name) const = 0;
    // A value stored for `m` as it is (a hand-made file or case may store a pair metric too).
    virtual std::optional<double> stored_value(const Metric& m) const {
        (void)m;
        return std::nullopt;
    }
    // Helpers on series (an absent series reads as empty).
    const std::vector<double>& s(const std::string& name) const;
};

// A baffle case and its free twin; either may be absent (then its metrics read NaN).
class PairView {
  public:
    virtual ~PairView() = default;
    virtual const CaseView* baffle() const = 0;
    virtual const CaseView* free() const = 0;
    double b(const std::string& metric) const;  // NaN without the baffle case
    double f(const std::string& metric) const;  // NaN without the free case
};

// A CaseView that computes its metrics by the registry on first use and keeps them; `stored`
// values (a results file's /summary) are taken as they are.
class EvaluatingCase : public CaseView {
  public:
    double metric(const std::string& name) const final;
    std::optional<double> stored_value(const Metric& m) const final;

  protected:
    explicit EvaluatingCase(std::map<std::string, double> stored) : stored_(std::move(stored)) {}
    // false: a metric that reduces series is taken as stored or not at all (a results file: the
    // run stored every one); metrics of other metrics are still computed.
    virtual bool reduces_series() const { return true; }

  private:
    std::map<std::string, double> stored_;
    mutable std::map<std::string, double> cache_;
    mutable std::vector<std::string> busy_;  // cycle guard
};

// Series in memory (a run, a test).
class MemoryCase : public EvaluatingCase {
  public:
    MemoryCase(const exp::Case& c, const Series& series, std::map<std::string, double> attrs,
               std::map<std::string, double> stored = {});
    const exp::Case& spec() const override { return c_; }
    const std::vector<double>* series(const std::string& name) const override;
    double attr(const std::string& name) const override;

  private:
    const exp::Case& c_;
    const Series& series_;
    std::map<std::string, double> attrs_;
};

// A metric's value among stored values (a /summary), under its name or one of its aliases.
std::optional<double> stored(const Metric& m, const std::map<std::string, double>& values);

// Every case metric of the registry that applies to the case, computed from `view`.
std::map<std::string, double> summarise(const CaseView& view);

// Series the registry derives from the probes and a results file stores beside them (the
// smoothed row forces), computed from the raw series of `c`.
Series derived_series(const exp::Case& c, const Series& raw);

// Looks up a case's view by name (nullptr when that case has no usable result).
using CaseLookup = std::function<const CaseView*(const std::string& case_name)>;

// A metric of a case, by the registry's rules: a case metric from its home variant's view, a
// pair metric from the stem's baffle case and free twin. nullopt when unknown or not finite.
std::optional<double> value(const std::string& metric, const std::string& case_name,
                            const CaseLookup& lookup);

// ---- documentation -----------------------------------------------------------------------------

// The claims.csv ids and table cells a metric feeds, read from the reference folder.
std::vector<std::string> feeds(const Metric& m, const std::string& reference_dir);
// The case metrics a table cell or a claim reads (not the pair metrics), in registry order: the
// metric columns of a reference's cases.csv.
std::vector<const Metric*> compared(const std::string& reference_dir);
// `bafflebench metrics [--json]`.
json::Value registry_json(const std::string& reference_dir);
std::string registry_text(const std::string& reference_dir);
// The Markdown tables of probes and metrics that experiments/README.md carries between its
// "registry:begin" and "registry:end" markers (a test checks it is current).
std::string registry_markdown(const std::string& reference_dir);

// ---- reductions (used by the metrics above; tested on synthetic series) -----------------------

// Index of the largest finite value, -1 if none.
long argmax(const std::vector<double>& v);
double at(const std::vector<double>& v, long k);  // NaN for k < 0 or out of range
double max_finite(const std::vector<double>& v);
double last(const std::vector<double>& v);
// ∫ y dt by the trapezoidal rule over consecutive finite pairs.
double trapezoid(const std::vector<double>& t, const std::vector<double>& y);
// First index where v > threshold, -1 if none.
long first_above(const std::vector<double>& v, double threshold);

}  // namespace bb::metrics
