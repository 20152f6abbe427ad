#pragma once
// Per table and quantity of Tables 3-8: how many cells are within their tolerance, and the median
// and interquartile range of the signed relative error (ours − published) / |published| over the
// compared cells — so that "forces are 20 % high across the board" reads as one line.
#include <optional>
#include <string>
#include <vector>

#include "io/json.hpp"
#include "report.hpp"

namespace bb::report {

// ErrorStats (report.hpp): one table and quantity.

// The p-quantile (0 <= p <= 1) of `values` by linear interpolation between order statistics:
// h = (n − 1) p, x[floor h] + (h − floor h)(x[floor h + 1] − x[floor h]) on the sorted values
// (Hyndman and Fan's type 7, the default of R and NumPy). nullopt for no values.
std::optional<double> quantile(std::vector<double> values, double p);

// One entry per (group, quantity) of the table rows (group "Table 3".."Table 8"), in the order
// the rows come; claims are not table cells and are left out.
std::vector<ErrorStats> summary_stats(const std::vector<Row>& rows);

// diff.json's `summary_stats`: [{group, quantity, unit, band, cells, compared, within,
// median, q1, q3, iqr, min, max}] (errors as fractions; null when nothing was compared).
json::Value summary_stats_json(const std::vector<ErrorStats>& stats);

// "12 of 30 within ±6 % rel" and "median +20.1 %, IQR +15.2 … +24.3 %" as shown in the report.
std::string within_text(const ErrorStats& s);
std::string spread_text(const ErrorStats& s);

}  // namespace bb::report
