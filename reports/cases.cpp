// The case catalog as the report sees it, and reading one results file: both are the
// experiments' metrics layer (catalog.hpp, results_file.hpp, registry.hpp) seen through the
// report's facade (CaseSpec, CaseData).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "catalog.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "registry.hpp"
#include "report.hpp"
#include "results_file.hpp"

namespace bb::report {

namespace fs = std::filesystem;

namespace {
std::string fmt_g(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

CaseSpec spec_of(const exp::Case& c) {
    return {c.family, c.family == "mono" ? c.diameter_mm : 0.0, c.psd, c.slope_deg, c.variant};
}

}  // namespace

// Results files of one folder, opened (and checked) once each; a pair metric asks for the twin.
class Folder {
  public:
    explicit Folder(std::string dir) : dir_(std::move(dir)) {}
    const metrics::CaseView* view(const std::string& name) {
        auto it = open_.find(name);
        if (it == open_.end()) {
            const results::Opened r = results::open(results::path_for(dir_, name), name);
            it = open_.emplace(name, r.ok() ? r.file : nullptr).first;
        }
        return it->second.get();
    }

  private:
    std::string dir_;
    std::map<std::string, std::shared_ptr<const results::File>> open_;
};

std::string CaseSpec::stem() const {
    if (family == "mono") return "mono-d" + fmt_g(diameter_mm) + "-a" + fmt_g(slope_deg);
    std::string p = psd;
    for (auto& c : p) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return "bi-" + p + "-a" + fmt_g(slope_deg);
}

const std::vector<CaseSpec>& catalog() {
    static const std::vector<CaseSpec> all = [] {
        std::vector<CaseSpec> v;
        for (const auto& c : exp::all_cases()) v.push_back(spec_of(c));
        return v;
    }();
    return all;
}

std::optional<CaseSpec> parse_case(const std::string& name) {
    for (const auto& c : catalog())
        if (c.name() == name) return c;
    return std::nullopt;
}

const metrics::CaseView* CaseData::view(const std::string& as) const {
    if (!ok()) return nullptr;
    const std::string& who = name.empty() ? as : name;
    if (file) return file.get();
    // Built from `summary` and rebuilt when the summary was changed since (tests edit it).
    if (!memory || memory_of != summary) {
        static const metrics::Series none;
        memory_of = summary;
        const exp::Case* c = nullptr;
        for (const auto& x : exp::all_cases())
            if (x.name == who) c = &x;
        if (!c) return nullptr;
        memory = std::make_shared<metrics::MemoryCase>(*c, none, root_numbers, summary);
    }
    return memory.get();
}

std::optional<double> CaseData::get(const std::string& key) const {
    const metrics::CaseView* self = view();
    if (!self) return std::nullopt;
    const metrics::Metric* m = metrics::find(key);
    double v = metrics::kNaN;
    if (!m) {
        // Not a registry metric: a value a hand-made file stored under another name.
        const auto it = summary.find(key);
        v = it == summary.end() ? metrics::kNaN : it->second;
    } else if (!m->pair()) {
        v = self->metric(m->name);
    } else if (const auto kept = metrics::stored(*m, summary)) {
        v = *kept;  // a hand-made file or case may store a pair value itself
    } else {
        if (!siblings) siblings = std::make_shared<Folder>(fs::path(path).parent_path().string());
        const auto x = metrics::value(m->name, name, [&](const std::string& n) {
            return n == name ? self : path.empty() ? nullptr : siblings->view(n);
        });
        v = x.value_or(metrics::kNaN);
    }
    if (!std::isfinite(v)) return std::nullopt;
    return v;
}

CaseData read_case(const std::string& results_dir, const std::string& name) {
    CaseData c;
    c.name = name;
    c.path = results::path_for(results_dir, name);
    const results::Opened r = results::open(c.path, name);
    c.state = r.ok() ? "ok" : results::state_name(r.state);
    c.detail = r.detail;
    if (!r.ok()) return c;
    c.file = r.file;
    const results::Result& h = r.file->header();
    c.summary = h.summary;
    c.root_numbers = h.numbers;
    c.root_strings = h.strings;
    c.root_strings["case"] = h.case_name;
    c.root_strings["fidelity"] = h.fidelity;
    c.root_strings["parameter_key"] = h.parameter_key;
    c.root_strings["choices"] = h.choices_json;
    return c;
}

std::vector<std::map<std::string, std::string>> read_csv_records(const std::string& path) {
    std::vector<std::map<std::string, std::string>> out;
    if (!fs::exists(path)) return out;
    csv::Table t = csv::read_file(path);
    for (size_t i = 0; i < t.size(); ++i) {
        std::map<std::string, std::string> r;
        for (size_t j = 0; j < t.header.size(); ++j)
            r[t.header[j]] = j < t.rows[i].size() ? t.rows[i][j] : "";
        r["_line"] = std::to_string(t.line_of_row[i]);
        out.push_back(std::move(r));
    }
    return out;
}

}  // namespace bb::report
