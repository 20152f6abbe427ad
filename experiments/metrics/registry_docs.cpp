// The registry as a reader sees it: `bafflebench metrics [--json]` and the generated tables of
// experiments/README.md. What a metric feeds is read from reference_tables/ (Tables 3–8 and
// claims.csv), not typed here.
#include <filesystem>
#include <set>
#include <sstream>

#include "io/csv.hpp"
#include "reference_tables.hpp"
#include "registry.hpp"

namespace bb::metrics {

namespace {

const char* scope_name(Scope s) {
    switch (s) {
        case Scope::all:
            return "every case";
        case Scope::baffle:
            return "baffle cases";
        case Scope::bi:
            return "bidisperse baffle cases";
        case Scope::ledger:
            return "monodisperse cases (energy ledger)";
    }
    return "";
}

const char* home_name(const Metric& m) {
    if (m.pair()) return "baffle case + free twin";
    switch (m.home) {
        case Home::baffle:
            return "the baffle case";
        case Home::free:
            return "the free case";
        case Home::named:
            return "the named case";
    }
    return "";
}

std::string trim(const std::string& s) {
    const auto a = s.find_first_not_of(" \t\r\n"), b = s.find_last_not_of(" \t\r\n");
    return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

// The metric names a claims.csv `metric` cell uses: "ratio:m" -> m, "y vs x" -> y and x.
std::vector<std::string> claim_metric_names(const std::string& cell) {
    std::string m = trim(cell);
    if (const auto p = m.find(':'); p != std::string::npos) m = trim(m.substr(p + 1));
    if (const auto p = m.find(" vs "); p != std::string::npos)
        return {trim(m.substr(0, p)), trim(m.substr(p + 4))};
    return {m};
}

std::string join(const std::vector<std::string>& v, const std::string& sep) {
    std::string out;
    for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
    return out;
}

// Markdown table cells: pipes escaped.
std::string md(std::string s) {
    for (size_t p = 0; (p = s.find('|', p)) != std::string::npos; p += 2) s.replace(p, 1, "\\|");
    return s;
}

}  // namespace

std::vector<std::string> feeds(const Metric& m, const std::string& reference_dir) {
    std::vector<std::string> out;
    const auto& files = ref::table_files();
    for (const auto& cell : m.cells) {
        size_t n = 0;
        for (const auto& f : files) {
            if (!std::filesystem::exists(std::filesystem::path(reference_dir) / f)) continue;
            for (const auto& r : ref::load(f, reference_dir))
                n += r.source == cell.source && r.quantity == cell.quantity && r.row == cell.row;
        }
        out.push_back(cell.source + " " + cell.quantity + (cell.row.empty() ? "" : " " + cell.row) +
                      " (" + std::to_string(n) + " cells)");
    }
    const auto claims = std::filesystem::path(reference_dir) / "claims.csv";
    if (!std::filesystem::exists(claims)) return out;
    const csv::Table t = csv::read_file(claims.string());
    size_t id = 0, metric = 0;
    for (size_t j = 0; j < t.header.size(); ++j) {
        if (t.header[j] == "id") id = j;
        if (t.header[j] == "metric") metric = j;
    }
    std::set<std::string> names(m.aliases.begin(), m.aliases.end());
    names.insert(m.name);
    for (const auto& row : t.rows) {
        if (metric >= row.size()) continue;
        for (const auto& n : claim_metric_names(row[metric]))
            if (names.count(n)) {
                out.push_back("claim " + row[id]);
                break;
            }
    }
    return out;
}

std::vector<const Metric*> compared(const std::string& reference_dir) {
    std::vector<const Metric*> out;
    for (const auto& m : all())
        if (!m.pair() && !feeds(m, reference_dir).empty()) out.push_back(&m);
    return out;
}

json::Value registry_json(const std::string& reference_dir) {
    json::Array ps, ms;
    for (const auto& p : probes())
        ps.push_back(json::Object{{"name", p.name},
                                  {"unit", p.unit},
                                  {"window", p.window},
                                  {"definition", p.doc},
                                  {"cases", scope_name(p.scope)}});
    for (const auto& m : all()) {
        json::Array reads, aliases, fed;
        for (const auto& r : m.reads) reads.push_back(r);
        for (const auto& a : m.aliases) aliases.push_back(a);
        for (const auto& f : feeds(m, reference_dir)) fed.push_back(f);
        ms.push_back(json::Object{{"name", m.name},
                                  {"unit", m.unit},
                                  {"kind", m.pair() ? "pair" : "case"},
                                  {"reduction", m.reduction},
                                  {"definition", m.doc},
                                  {"reads", reads},
                                  {"cases", scope_name(m.scope)},
                                  {"from", home_name(m)},
                                  {"aliases", aliases},
                                  {"feeds", fed}});
    }
    return json::Object{{"probes", ps}, {"metrics", ms}};
}

std::string registry_text(const std::string& reference_dir) {
    std::ostringstream o;
    o << "Probes (the /timeseries of a results file)\n";
    for (const auto& p : probes())
        o << "  " << p.name << " [" << p.unit << "]  " << p.doc << "\n      where: " << p.window
          << "; " << scope_name(p.scope) << "\n";
    o << "\nMetrics (case metrics are in /summary; pair metrics are computed from a baffle case "
         "and its free twin)\n";
    for (const auto& m : all()) {
        o << "  " << m.name << " [" << m.unit << "]  " << m.reduction << ": " << m.doc << "\n";
        o << "      reads " << join(m.reads, ", ") << "; from " << home_name(m) << "; "
          << scope_name(m.scope) << "\n";
        const auto f = feeds(m, reference_dir);
        if (!f.empty()) o << "      feeds " << join(f, ", ") << "\n";
        if (!m.aliases.empty()) o << "      also named " << join(m.aliases, ", ") << "\n";
    }
    return o.str();
}

std::string registry_markdown(const std::string& reference_dir) {
    std::ostringstream o;
    o << "| probe | unit | where | definition |\n|---|---|---|---|\n";
    for (const auto& p : probes())
        o << "| `" << p.name << "` | " << p.unit << " | " << md(p.window) << " ("
          << scope_name(p.scope) << ") | " << md(p.doc) << " |\n";
    o << "\n| metric | unit | kind | definition | reads | feeds |\n|---|---|---|---|---|---|\n";
    for (const auto& m : all())
        o << "| `" << m.name << "` | " << m.unit << " | " << (m.pair() ? "pair" : "case") << ", "
          << m.reduction << " | " << md(m.doc) << " | " << md(join(m.reads, ", ")) << " | "
          << md(join(feeds(m, reference_dir), ", ")) << " |\n";
    return o.str();
}

}  // namespace bb::metrics
