#include "reference_tables.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "io/csv.hpp"
#include "io/error.hpp"

namespace bb::ref {

const std::vector<std::string>& table_files() {
    static const std::vector<std::string> files = {
        "table1_dem_parameters.csv", "table2_psd.csv",           "table3_free_flow_mono.csv",
        "table4_frontal_mono.csv",   "table5_free_flow_bi.csv",  "table6_peak_force_mono.csv",
        "table7_runup_mono.csv",     "table8_bi_force_runup.csv"};
    return files;
}

std::string reference_dir(const std::string& override_dir) {
    std::string dir = override_dir;
    if (dir.empty()) {
        if (const char* env = std::getenv("BAFFLEBENCH_REFERENCE_DIR")) dir = env;
    }
    if (dir.empty()) dir = BB_REFERENCE_DIR;
    if (!std::filesystem::is_directory(dir))
        throw UserError("reference tables folder '" + dir + "' does not exist");
    check_folder(dir);
    return dir;
}

double printed_step(const std::string& raw) {
    const auto b = raw.find_first_not_of(" \t"), e = raw.find_last_not_of(" \t");
    const std::string text = b == std::string::npos ? std::string() : raw.substr(b, e - b + 1);
    if (text.empty() || text.find_first_of("eE") != std::string::npos)
        return std::numeric_limits<double>::quiet_NaN();
    const auto dot = text.find('.');
    if (dot == std::string::npos) return 1.0;
    const size_t decimals = text.size() - dot - 1;
    return std::pow(10.0, -static_cast<double>(decimals));
}

void check_folder(const std::string& dir) {
    load_all(dir);
    if (std::filesystem::exists(std::filesystem::path(dir) / "tolerances.csv"))
        load_tolerances(dir);
}

namespace {

std::string at_line(const std::string& path, int line) {
    return path + ":" + std::to_string(line) + ": ";
}

// A number field that must be finite when given (strtod reads nan, inf and 1e400 as numbers).
double finite(const csv::Table& t, size_t i, const std::string& column, bool required) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double v = required ? t.number(i, column) : t.number_or(i, column, nan);
    if ((required || !t.field(i, column).empty()) && !std::isfinite(v))
        throw UserError(at_line(t.source, t.line_of_row[i]) + "column '" + column + "': '" +
                        t.field(i, column) + "' is not a finite number");
    return v;
}

// The file at `path`, refused when missing or without rows.
csv::Table read_table(const std::string& path, const std::string& what) {
    if (!std::filesystem::is_regular_file(path))
        throw UserError(what + " '" + path + "' is missing (restore it from the repository)");
    csv::Table t = csv::read_file(path);
    if (t.size() == 0) throw UserError(what + " '" + path + "' has no rows (a header only)");
    return t;
}

}  // namespace

std::vector<Row> load(const std::string& file_name, const std::string& dir) {
    const std::string path = (std::filesystem::path(dir) / file_name).string();
    const csv::Table t = read_table(path, "reference table");
    std::vector<Row> out;
    out.reserve(t.size());
    for (size_t i = 0; i < t.size(); ++i) {
        Row r;
        r.source = t.field(i, "source");
        r.family = t.field(i, "family");
        r.psd = t.field(i, "psd");
        r.row = t.field(i, "row");
        r.quantity = t.field(i, "quantity");
        r.unit = t.field(i, "unit");
        r.note = t.field(i, "note");
        r.diameter_mm = finite(t, i, "diameter_mm", false);
        r.slope_deg = finite(t, i, "slope_deg", false);
        r.value = finite(t, i, "value", true);
        r.printed_step = printed_step(t.field(i, "value"));
        r.file = path;
        r.line = t.line_of_row[i];
        if (r.quantity.empty()) throw UserError(at_line(path, r.line) + "empty quantity");
        for (const Row& o : out)
            if (o.source == r.source && o.family == r.family && o.psd == r.psd && o.row == r.row &&
                o.quantity == r.quantity &&
                (o.diameter_mm == r.diameter_mm ||
                 (std::isnan(o.diameter_mm) && std::isnan(r.diameter_mm))) &&
                (o.slope_deg == r.slope_deg ||
                 (std::isnan(o.slope_deg) && std::isnan(r.slope_deg))))
                throw UserError(at_line(path, r.line) + "the same cell (" + r.source + " " +
                                r.quantity + ") as line " + std::to_string(o.line) +
                                ": one row per published cell");
        out.push_back(std::move(r));
    }
    return out;
}

std::vector<ToleranceRow> load_tolerances(const std::string& dir) {
    const std::string path = (std::filesystem::path(dir) / "tolerances.csv").string();
    const csv::Table t = read_table(path, "tolerances file");
    std::vector<ToleranceRow> out;
    for (size_t i = 0; i < t.size(); ++i) {
        ToleranceRow r;
        r.source = t.field(i, "source");
        r.quantity = t.field(i, "quantity");
        r.reason = t.field(i, "reason");
        r.line = t.line_of_row[i];
        r.relative = finite(t, i, "relative", false);
        r.absolute = finite(t, i, "absolute", false);
        for (const auto& [column, v] :
             {std::pair{"relative", r.relative}, {"absolute", r.absolute}})
            if (v < 0)
                throw UserError(at_line(path, r.line) + "column '" + column +
                                "': " + t.field(i, column) + " is negative (a tolerance is >= 0)");
        out.push_back(std::move(r));
    }
    return out;
}

std::vector<Row> load_all(const std::string& dir) {
    std::vector<Row> all;
    for (const auto& f : table_files()) {
        auto rows = load(f, dir);
        all.insert(all.end(), rows.begin(), rows.end());
    }
    return all;
}

namespace {
bool num_match(double v, const std::optional<double>& k) {
    if (!k) return std::isnan(v);
    return !std::isnan(v) && std::fabs(v - *k) < 1e-9;
}
}  // namespace

const Row* find(const std::vector<Row>& rows, const Key& key) {
    const Row* hit = nullptr;
    for (const auto& r : rows) {
        if (r.quantity != key.quantity || r.family != key.family || r.psd != key.psd ||
            r.row != key.row || !num_match(r.diameter_mm, key.diameter_mm) ||
            !num_match(r.slope_deg, key.slope_deg))
            continue;
        if (hit)
            throw UserError("reference tables: two rows match " + key.quantity + " (" + hit->file +
                            ":" + std::to_string(hit->line) + " and " + r.file + ":" +
                            std::to_string(r.line) + ")");
        hit = &r;
    }
    return hit;
}

double value(const std::vector<Row>& rows, const Key& key) {
    const Row* r = find(rows, key);
    if (!r) {
        std::string k = key.quantity + " family=" + key.family;
        if (key.diameter_mm) k += " d=" + std::to_string(*key.diameter_mm) + "mm";
        if (!key.psd.empty()) k += " " + key.psd;
        if (key.slope_deg) k += " slope=" + std::to_string(*key.slope_deg);
        if (!key.row.empty()) k += " " + key.row;
        throw UserError("reference tables: no row for " + k);
    }
    return r->value;
}

}  // namespace bb::ref
