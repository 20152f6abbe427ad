// experiments/README.md carries the registry's probe and metric tables between its markers: they
// must be what `bafflebench metrics --markdown` prints now (a changed definition, unit or feed
// must show in the README too). README.md's answer tables and experiments/README.md's notes of the
// committed reference quote its figures (reports/reference/diff.json): they must be what that
// diff.json says, rounded as printed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "io/json.hpp"
#include "reference_tables.hpp"
#include "registry.hpp"

namespace {

std::string slurp(const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// Every run of spaces and line breaks as one space: the README is wrapped at 100 columns.
std::string one_line(const std::string& text) {
    std::string out;
    for (char c : text) {
        const bool space = c == ' ' || c == '\n';
        if (space && !out.empty() && out.back() == ' ') continue;
        out += space ? ' ' : c;
    }
    return out;
}

// A fraction as the README prints a percentage: one decimal, signed (a minus sign as U+2212,
// as the README writes it) or as a magnitude.
std::string pct(double x, bool sign) {
    char b[32];
    std::snprintf(b, sizeof b, sign ? "%+.1f" : "%.1f", 100 * (sign ? x : std::fabs(x)));
    const std::string s = b;
    return s[0] == '-' ? "−" + s.substr(1) : s;
}

}  // namespace

TEST(Readme, RegistryTablesAreCurrent) {
    const std::string path = std::string(BB_SOURCE_DIR) + "/experiments/README.md";
    std::ifstream in(path);
    ASSERT_TRUE(in) << path;
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    const std::string begin = "<!-- registry:begin -->\n", end = "<!-- registry:end -->";
    const auto a = text.find(begin), b = text.find(end);
    ASSERT_NE(a, std::string::npos) << "no registry:begin marker in " << path;
    ASSERT_NE(b, std::string::npos) << "no registry:end marker in " << path;
    const std::string have = text.substr(a + begin.size(), b - a - begin.size());
    const std::string want = bb::metrics::registry_markdown(bb::ref::reference_dir());
    // The first line that differs, not the whole tables.
    std::istringstream h(have), w(want);
    std::string lh, lw;
    int line = 0;
    while (std::getline(w, lw)) {
        ++line;
        if (!std::getline(h, lh) || lh != lw) break;
        lw.clear();
    }
    EXPECT_TRUE(have == want) << "experiments/README.md's registry tables are stale (table line "
                              << line << ": want\n"
                              << lw << "\nhave\n"
                              << lh
                              << "): replace the lines between its markers by `bafflebench "
                                 "metrics --markdown`";
}

// experiments/README.md's notes of the committed reference quote its figures: the rows that
// pass, and the medians of Tables 3-8 (diff.json summary_stats, the report's first table). Each
// sentence is built here from diff.json, the direction word ("high", "low") from the median's sign,
// and must be in the README as written: a figure that moved, or a sign read the wrong way round,
// fails.
TEST(Readme, ReferenceFiguresAreTheCommittedDiffJson) {
    const std::string src = BB_SOURCE_DIR;
    const std::string readme = one_line(slurp(src + "/experiments/README.md"));
    ASSERT_FALSE(readme.empty());
    const bb::json::Value diff = bb::json::parse_file(src + "/reports/reference/diff.json");
    std::map<std::pair<std::string, std::string>, double> median;
    for (const auto& s : diff.at("summary_stats").array())
        if (s.at("median").is_number())
            median[{s.at("group").string(), s.at("quantity").string()}] = s.at("median").number();
    auto m = [&](const std::string& group, const std::string& quantity) {
        const auto it = median.find({group, quantity});
        EXPECT_NE(it, median.end()) << group << " " << quantity << ": no median in diff.json";
        return it == median.end() ? NAN : it->second;
    };
    auto direction = [](double x) { return x > 0 ? "high" : "low"; };
    std::vector<std::string> want;

    const auto& overall = diff.at("summary").at("overall");
    want.push_back(std::to_string(static_cast<int>(overall.at("pass").number())) + " of " +
                   std::to_string(static_cast<int>(overall.at("total").number())) + " rows pass");
    want.push_back("Table 3 (median " + pct(m("Table 3", "u_f_max"), true) + " % and " +
                   pct(m("Table 3", "N_Fr"), true) + " %)");
    const double hfro = m("Table 4", "h_f_fro");
    want.push_back("(Table 4, h_f,fro) is " + std::string(direction(hfro)) + " by " +
                   pct(hfro, false) + " % in the median");
    // The row forces and run-ups: every median of Tables 6-8, one direction, their range, and
    // which quantity is nearest and which farthest ("Table 8's R1 run-up").
    std::vector<std::pair<std::pair<std::string, std::string>, double>> rows;
    for (const auto& [key, v] : median)
        if (key.first == "Table 6" || key.first == "Table 7" || key.first == "Table 8")
            rows.emplace_back(key, v);
    ASSERT_EQ(rows.size(), 2u + 2u + 3u);  // F R1, R2; h_r R1, R2; F R1, R2, h_r R1
    const auto [lo, hi] = std::minmax_element(
        rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
    ASSERT_TRUE(lo->second > 0 || hi->second < 0)
        << "Tables 6-8 medians of both signs: one direction word in the README cannot say them";
    const auto& near = lo->second > 0 ? *lo : *hi;
    const auto& far = lo->second > 0 ? *hi : *lo;
    auto said = [](const std::pair<std::string, std::string>& key) {  // "F_peak R2"
        const std::string& q = key.second;
        const std::string row = q.substr(q.find(' ') + 1);
        return key.first + "'s " + row + (q.rfind("F_peak", 0) == 0 ? " force" : " run-up");
    };
    want.push_back("(Tables 6–8) are " + std::string(direction(near.second)) + " by " +
                   pct(near.second, false) + "–" + pct(far.second, false) + " % in the median (" +
                   said(near.first) + " the least, " + said(far.first) + " the most)");

    for (const std::string& w : want)
        EXPECT_NE(readme.find(w), std::string::npos)
            << "experiments/README.md does not say \"" << w
            << "\", which reports/reference/diff.json does";
}

// experiments/README.md's paragraph on the width: Table 6's R1 offset per particle size, the median
// over the five slopes of diff.json's rows (the same cells as width-check.txt's "err W1" medians),
// at one decimal like the summary above: the 7-10 mm range, then 12.5, 14 and 16 mm.
TEST(Readme, Table6R1OffsetsBySizeAreTheCommittedDiffJson) {
    const std::string src = BB_SOURCE_DIR;
    const std::string readme = one_line(slurp(src + "/experiments/README.md"));
    const bb::json::Value diff = bb::json::parse_file(src + "/reports/reference/diff.json");
    std::map<double, std::vector<double>> by_size;  // diameter (mm) -> relative differences
    const std::string tail = " R1 F_peak";
    for (const auto& r : diff.at("rows").array()) {
        const std::string& key = r.at("key").string();
        if (r.at("group").string() != "Table 6" || key.rfind("mono-d", 0) != 0 ||
            key.size() < tail.size() || key.compare(key.size() - tail.size(), tail.size(), tail))
            continue;
        if (r.at("difference").is_number())
            by_size[std::stod(key.substr(6))].push_back(r.at("difference").number());
    }
    auto median = [&](double d) -> double {
        std::vector<double> v = by_size[d];
        EXPECT_EQ(v.size(), 5u) << d << " mm: one cell per slope";
        if (v.empty()) return NAN;
        std::sort(v.begin(), v.end());
        const size_t n = v.size();
        return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
    };
    const double fine[3] = {median(7), median(8), median(10)};
    const auto [lo, hi] = std::minmax_element(fine, fine + 3);
    const std::string want = "median over slopes: " + pct(*lo, true) + " to " + pct(*hi, true) +
                             " % for 7–10 mm, " + pct(median(12.5), true) + ", " +
                             pct(median(14), true) + " and " + pct(median(16), true) +
                             " % for 12.5, 14 and 16 mm";
    EXPECT_NE(readme.find(want), std::string::npos)
        << "experiments/README.md does not say \"" << want
        << "\", which reports/reference/diff.json does";
}
