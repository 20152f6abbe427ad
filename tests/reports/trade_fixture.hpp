#pragma once
// Trade-study files built rung by rung for the convergence and "why we differ" tests: each rung
// a name, ladder, base, stiffness, its values and its effect against its base.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "fixture.hpp"
#include "io/json.hpp"
#include "report.hpp"

namespace bbtest {

struct TradeRungSpec {
    std::string name, ladder, base;
    double young = 5e7;
    double periods = 1;
    std::map<std::string, double> values;
    std::map<std::string, double> effect;  // effect_vs_base
    std::string status = "done";
    std::string label;
    double max_time = 0;  // > 0: written as the rung's horizon setting
    TradeRungSpec(std::string n, std::string l, std::string b, double e, double p,
                  std::map<std::string, double> v, std::map<std::string, double> eff,
                  std::string st = "done", std::string lab = "")
        : name(std::move(n)),
          ladder(std::move(l)),
          base(std::move(b)),
          young(e),
          periods(p),
          values(std::move(v)),
          effect(std::move(eff)),
          status(std::move(st)),
          label(std::move(lab)) {}
};

inline bb::json::Value trade_file(const std::string& case_name,
                                  const std::vector<TradeRungSpec>& rungs) {
    std::map<std::string, bool> metrics;
    bb::json::Array rs;
    for (const auto& r : rungs) {
        bb::json::Object v, e;
        for (const auto& [m, x] : r.values) v[m] = x, metrics[m] = true;
        for (const auto& [m, x] : r.effect) e[m] = x, metrics[m] = true;
        bb::json::Object rung{
            {"name", r.name},
            {"ladder", r.ladder},
            {"label", r.label.empty() ? r.name : r.label},
            {"base", r.base.empty() ? bb::json::Value(nullptr) : bb::json::Value(r.base)},
            {"status", r.status},
            {"young_modulus", r.young},
            {"periods", r.periods},
            {"values", v},
            {"effect_vs_base", e},
            {"error_vs_reference", bb::json::Object{}}};
        if (r.max_time > 0) rung["max_time"] = r.max_time;
        rs.push_back(rung);
    }
    bb::json::Array ms;
    for (const auto& [m, x] : metrics) ms.push_back(m);
    return bb::json::Object{{"case", case_name}, {"reference", "E50GPa"},  {"reference_note", ""},
                            {"metrics", ms},     {"headline_metrics", ms}, {"rungs", rs}};
}

inline void write_trade_file(const fs::path& results, const std::string& case_name,
                             const std::vector<TradeRungSpec>& rungs) {
    const fs::path file = results / "tradeoff" / case_name / "tradeoff.json";
    fs::create_directories(file.parent_path());
    bb::json::write_file(file.string(), trade_file(case_name, rungs));
}

// The report on <root>/results against `ref`, written to <root>/out; the committed trade copies
// are read from <root>/<committed> (a folder that does not exist: none).
inline bb::report::Outcome run_report(const fs::path& root, const fs::path& ref, bool plots,
                                      const std::string& committed = "no-committed") {
    bb::report::Options o;
    o.results_dir = (root / "results").string();
    o.out_dir = (root / "out").string();
    o.reference_dir = ref.string();
    o.plots = plots;
    o.committed_tradeoff_dir = (root / committed).string();
    return bb::report::run(o);
}

}  // namespace bbtest
