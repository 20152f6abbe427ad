// The registry's machinery: lookup, the case and pair views, evaluation by the home rules, and
// the reductions the metric definitions (registry_defs.cpp) are written with.
#include "registry.hpp"

#include <algorithm>

#include "io/error.hpp"

namespace bb::metrics {

bool applies(Scope s, const exp::Case& c) {
    switch (s) {
        case Scope::all:
            return true;
        case Scope::baffle:
            return c.baffles();
        case Scope::bi:
            return c.baffles() && c.family == "bi";
        case Scope::ledger:
            return c.family == "mono";
    }
    return false;
}

const Metric* find(const std::string& name) {
    static const std::map<std::string, const Metric*> index = [] {
        std::map<std::string, const Metric*> m;
        for (const auto& x : all()) {
            if (!m.emplace(x.name, &x).second)
                throw std::logic_error("metric '" + x.name + "' registered twice");
            for (const auto& a : x.aliases)
                if (!m.emplace(a, &x).second)
                    throw std::logic_error("metric alias '" + a + "' registered twice");
        }
        return m;
    }();
    const auto it = index.find(name);
    return it == index.end() ? nullptr : it->second;
}

const Metric& get(const std::string& name) {
    if (const Metric* m = find(name)) return *m;
    throw UserError("unknown metric '" + name + "' (bafflebench metrics lists them)");
}

const Probe* find_probe(const std::string& name) {
    for (const auto& p : probes())
        if (p.name == name) return &p;
    return nullptr;
}

const std::vector<double>& CaseView::s(const std::string& name) const {
    static const std::vector<double> empty;
    const auto* v = series(name);
    return v ? *v : empty;
}

double PairView::b(const std::string& metric) const {
    return baffle() ? baffle()->metric(metric) : kNaN;
}
double PairView::f(const std::string& metric) const {
    return free() ? free()->metric(metric) : kNaN;
}

MemoryCase::MemoryCase(const exp::Case& c, const Series& series,
                       std::map<std::string, double> attrs, std::map<std::string, double> stored)
    : EvaluatingCase(std::move(stored)), c_(c), series_(series), attrs_(std::move(attrs)) {}

const std::vector<double>* MemoryCase::series(const std::string& name) const {
    const auto it = series_.find(name);
    return it == series_.end() ? nullptr : &it->second;
}

double MemoryCase::attr(const std::string& name) const {
    const auto it = attrs_.find(name);
    return it == attrs_.end() ? kNaN : it->second;
}

double EvaluatingCase::metric(const std::string& name) const {
    const Metric* m = find(name);
    if (!m || m->pair()) return kNaN;  // a case view answers case metrics only
    if (const auto v = stored(*m, stored_)) return *v;
    if (const auto it = cache_.find(m->name); it != cache_.end()) return it->second;
    if (!applies(m->scope, spec())) return kNaN;
    if (!reduces_series())
        for (const auto& r : m->reads)
            if (r.rfind("series:", 0) == 0) return cache_[m->name] = kNaN;
    if (std::count(busy_.begin(), busy_.end(), m->name))
        throw std::logic_error("metric '" + m->name + "' depends on itself");
    busy_.push_back(m->name);
    const double v = m->of_case(*this);
    busy_.pop_back();
    cache_[m->name] = v;
    return v;
}

std::optional<double> EvaluatingCase::stored_value(const Metric& m) const {
    return stored(m, stored_);
}

std::optional<double> stored(const Metric& m, const std::map<std::string, double>& values) {
    if (const auto it = values.find(m.name); it != values.end()) return it->second;
    for (const auto& a : m.aliases)
        if (const auto it = values.find(a); it != values.end()) return it->second;
    return std::nullopt;
}

std::map<std::string, double> summarise(const CaseView& view) {
    std::map<std::string, double> out;
    for (const auto& m : all())
        if (!m.pair() && applies(m.scope, view.spec())) out[m.name] = view.metric(m.name);
    return out;
}

namespace {
std::string stem_of(const std::string& name) {
    for (const std::string s : {"-baffle", "-free"})
        if (name.size() > s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0)
            return name.substr(0, name.size() - s.size());
    return name;
}

class LookupPair : public PairView {
  public:
    LookupPair(const CaseView* b, const CaseView* f) : b_(b), f_(f) {}
    const CaseView* baffle() const override { return b_; }
    const CaseView* free() const override { return f_; }

  private:
    const CaseView *b_, *f_;
};
}  // namespace

std::optional<double> value(const std::string& metric, const std::string& case_name,
                            const CaseLookup& lookup) {
    const Metric* m = find(metric);
    if (!m) return std::nullopt;
    const std::string stem = stem_of(case_name);
    double v = kNaN;
    if (m->pair()) {
        // A value stored under the pair metric's name in the named case is taken as it is.
        const CaseView* named = lookup(case_name == stem ? stem + "-baffle" : case_name);
        if (const auto kept = named ? named->stored_value(*m) : std::nullopt)
            v = *kept;
        else
            v = m->of_pair(LookupPair(lookup(stem + "-baffle"), lookup(stem + "-free")));
    } else {
        // A stem without variant names the baffle case first, then the free one.
        std::vector<std::string> homes = {m->home == Home::baffle ? stem + "-baffle"
                                          : m->home == Home::free ? stem + "-free"
                                                                  : case_name};
        if (m->home == Home::named && stem == case_name) homes = {stem + "-baffle", stem + "-free"};
        for (const auto& h : homes)
            if (const CaseView* c = lookup(h); c && !std::isfinite(v)) v = c->metric(m->name);
    }
    if (!std::isfinite(v)) return std::nullopt;
    return v;
}

// ---- reductions --------------------------------------------------------------------------------

long argmax(const std::vector<double>& v) {
    long k = -1;
    for (size_t i = 0; i < v.size(); ++i)
        if (std::isfinite(v[i]) && (k < 0 || v[i] > v[static_cast<size_t>(k)]))
            k = static_cast<long>(i);
    return k;
}

double at(const std::vector<double>& v, long k) {
    return k < 0 || static_cast<size_t>(k) >= v.size() ? kNaN : v[static_cast<size_t>(k)];
}

double max_finite(const std::vector<double>& v) { return at(v, argmax(v)); }

double last(const std::vector<double>& v) { return v.empty() ? kNaN : v.back(); }

double trapezoid(const std::vector<double>& t, const std::vector<double>& y) {
    if (t.size() != y.size() || t.size() < 2) return kNaN;
    double s = 0;
    for (size_t i = 1; i < t.size(); ++i)
        if (std::isfinite(y[i]) && std::isfinite(y[i - 1]))
            s += 0.5 * (y[i] + y[i - 1]) * (t[i] - t[i - 1]);
    return s;
}

long first_above(const std::vector<double>& v, double threshold) {
    for (size_t i = 0; i < v.size(); ++i)
        if (v[i] > threshold) return static_cast<long>(i);
    return -1;
}

}  // namespace bb::metrics
