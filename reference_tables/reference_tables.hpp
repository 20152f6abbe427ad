#pragma once
// The published numbers of the paper, read from the CSV files in this folder.
// Every table file shares one long-format schema, one value per row:
//   source,family,diameter_mm,psd,slope_deg,row,quantity,value,unit,note
// source: "Table N" (where the number is printed); family: mono | bi | (empty for Table 1);
// diameter_mm / psd / slope_deg / row (R1, R2): the keys, empty where not applicable;
// quantity: a snake_case name (u_f_max, h_f_max, N_Fr, h_f_fro, N_Fr_prime, F_peak, h_r_peak, ...);
// unit: SI unit or "-"; note: the printed cell this row transcribes and any remark.
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace bb::ref {

struct Row {
    std::string source, family, psd, row, quantity, unit, note;
    double diameter_mm = std::numeric_limits<double>::quiet_NaN();
    double slope_deg = std::numeric_limits<double>::quiet_NaN();
    double value = std::numeric_limits<double>::quiet_NaN();
    // The unit of the value's last printed digit ("2.68" -> 0.01, "86" -> 1); NaN when the text
    // is in exponent form.
    double printed_step = std::numeric_limits<double>::quiet_NaN();
    std::string file;  // CSV path and line, for messages
    int line = 0;
};

// The files of Tables 1–8, in order.
const std::vector<std::string>& table_files();

// The reference_tables/ folder: `override` if non-empty, else $BAFFLEBENCH_REFERENCE_DIR, else
// the source tree's folder recorded at build time. Throws bb::UserError if it does not exist or
// does not pass check_folder: every command that reads the tables (fit, report, reference,
// metrics) refuses the same broken folder with the same message.
std::string reference_dir(const std::string& override_dir = "");

// The unit of the last printed digit of a number's text ("2.68" -> 0.01, "86" -> 1, "0.10" ->
// 0.01); NaN for exponent forms.
double printed_step(const std::string& text);

// The one check of a reference folder: each of Tables 1–8 is there and loads (load), and
// tolerances.csv, when there, loads (load_tolerances). Throws bb::UserError naming file and line.
void check_folder(const std::string& dir);

// Reads one table file (name relative to `dir`). Throws bb::UserError naming the file (and line)
// when it is missing, has no rows (a header only), has a malformed row, a key or a value that is
// not a finite number (nan, inf, 1e400), or two rows for the same cell (source, family, diameter,
// PSD, slope, row and quantity).
std::vector<Row> load(const std::string& file_name, const std::string& dir);
// All of Tables 1–8 concatenated.
std::vector<Row> load_all(const std::string& dir);

// One row of tolerances.csv (reference_tables/README.md): a relative and an absolute tolerance,
// either empty (NaN here).
struct ToleranceRow {
    std::string source, quantity, reason;
    double relative = std::numeric_limits<double>::quiet_NaN();
    double absolute = std::numeric_limits<double>::quiet_NaN();
    int line = 0;
};
// <dir>/tolerances.csv; throws bb::UserError naming file and line for a tolerance that is not a
// finite number >= 0 (−1, nan, 1e400).
std::vector<ToleranceRow> load_tolerances(const std::string& dir);

// Keys for a lookup; unset keys match rows where that key is empty.
struct Key {
    std::string quantity;
    std::string family;
    std::optional<double> diameter_mm;
    std::string psd;
    std::optional<double> slope_deg;
    std::string row;
};
// The one row matching `key`, or nullptr. Throws bb::UserError if several rows match.
const Row* find(const std::vector<Row>& rows, const Key& key);
// Like find, but throws bb::UserError if absent.
double value(const std::vector<Row>& rows, const Key& key);

}  // namespace bb::ref
