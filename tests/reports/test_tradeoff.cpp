// The trade study in the report: the table's numbers, the Pareto front, where the files come
// from, diff.json's `tradeoff` entry and the fidelity-profile line of the header.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "fixture.hpp"
#include "io/json.hpp"
#include "report.hpp"
#include "tradeoff.hpp"

namespace {

using bbtest::fs::path;

const std::string kCase = "mono-d10-a35-baffle";

std::string slurp(const path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// The first <tr> after `after` whose first cell is `rung`, or "" when absent.
std::string table_row(const std::string& html, const std::string& rung,
                      const std::string& after = "Speed against accuracy") {
    const size_t from = html.find(after);
    if (from == std::string::npos) return "";
    const std::string section = html.substr(from);
    for (size_t pos = section.find("<tr"); pos != std::string::npos;
         pos = section.find("<tr", pos + 3)) {
        const size_t end = section.find("</tr>", pos);
        const std::string row = section.substr(pos, end - pos);
        const size_t td = row.find("<td");
        if (td == std::string::npos) continue;
        const size_t open = row.find('>', td) + 1;
        const std::string first = row.substr(open, row.find_first_of("<", open) - open);
        if (first == rung || first == rung + " ") return row;
    }
    return "";
}

// The text of each <td> of a row, tags inside removed.
std::vector<std::string> cells(const std::string& row) {
    std::vector<std::string> out;
    for (size_t pos = row.find("<td"); pos != std::string::npos; pos = row.find("<td", pos + 3)) {
        const size_t open = row.find('>', pos) + 1;
        const size_t close = row.find("</td>", open);
        std::string text, inner = row.substr(open, close - open);
        bool tag = false;
        for (char c : inner) {
            if (c == '<') tag = true;
            if (!tag) text += c;
            if (c == '>') tag = false;
        }
        out.push_back(text);
    }
    return out;
}

struct TradeReport {
    path root, res, committed, out;
    bb::report::Outcome outcome;
    std::string html, md;
    bb::json::Value diff;
    TradeReport(const std::string& name, bool with_trade, bool plots = false) {
        root = bbtest::fresh_dir(name);
        const path ref = bbtest::make_reference(root);
        res = root / "results";
        committed = root / "committed";  // empty: the tests do not see the source tree's copies
        out = root / "out";
        bbtest::make_results(res);
        bbtest::fs::create_directories(committed);
        if (with_trade) bbtest::write_tradeoff(res / "tradeoff" / kCase / "tradeoff.json", kCase);
        bb::report::Options o;
        o.results_dir = res.string();
        o.out_dir = out.string();
        o.reference_dir = ref.string();
        o.committed_tradeoff_dir = committed.string();
        // Nor the source tree's noise model: the errors read as measured (the noise-aware line
        // is NoiseTrade's, test_noise.cpp).
        o.noise_file = "none";
        o.plots = plots;
        outcome = bb::report::run(o);
        html = slurp(outcome.index_html);
        md = slurp(outcome.report_md);
        diff = bb::json::parse_file(outcome.diff_json);
    }
    std::string summary() const {
        std::string all;
        for (const auto& l : outcome.summary_lines) all += l + "\n";
        return all;
    }
};

TEST(ReportTradeoff, TableShowsSettingsCostAndSignedErrors) {
    TradeReport r("trade_table", true);
    ASSERT_NE(r.html.find("<h2 id=\"speed-against-accuracy\">Speed against accuracy</h2>"),
              std::string::npos);
    EXPECT_NE(r.html.find("Reference: E50GPa</strong> — paper physics at 1 baffle period"),
              std::string::npos);
    EXPECT_NE(r.html.find("File: <code>" + (r.res / "tradeoff" / kCase / "tradeoff.json").string() +
                          "</code> (this run's results)"),
              std::string::npos);

    // E5GPa: errors 0.052, -0.031, 0.012, 0.004, -0.0035, 0.008 of the fixture; wall time 300 s
    // against the reference's 1000 s; 300 s x 6e7 particle-steps/s.
    const auto e5 = cells(table_row(r.html, "E5GPa"));
    const std::vector<std::string> want = {
        "E5GPa",  "done",    "young",   "E5GPa (young)", "5 GPa",  "0.166",
        "1",      "300 s",   "1.8e+10", "3.3×",          "+5.2 %", "-3.1 %",
        "+1.2 %", "+0.40 %", "-0.35 %", "+0.80 %",       "5.2 %",  "✓"};
    EXPECT_EQ(e5, want);
    // The worst headline metric is bold.
    EXPECT_NE(table_row(r.html, "E5GPa").find("<td class=\"worst\">+5.2 %</td>"),
              std::string::npos);

    // skin0.3: not on the front; its worst metric is N_Fr (-7 %).
    const auto skin = cells(table_row(r.html, "skin0.3"));
    ASSERT_EQ(skin.size(), want.size());
    EXPECT_EQ(skin[10], "+2.0 %");
    EXPECT_EQ(skin[15], "-7.0 %");
    EXPECT_EQ(skin[16], "7.0 %");
    EXPECT_EQ(skin[17], "");

    // The profile rung is marked; the rung that was not run is grey with its settings kept.
    const std::string quick = table_row(r.html, "quick");
    EXPECT_NE(quick.find("class=\"profile\""), std::string::npos) << quick;
    EXPECT_NE(quick.find("badge\">profile"), std::string::npos);
    EXPECT_EQ(cells(quick)[9], "5.3×");
    EXPECT_EQ(cells(quick)[10], "+24.0 %");
    const std::string dt = table_row(r.html, "dt0.5");
    EXPECT_NE(dt.find("class=\"notrun\""), std::string::npos) << dt;
    const auto dtc = cells(dt);
    EXPECT_EQ(dtc[1], "not run");
    EXPECT_EQ(dtc[5], "0.083");
    EXPECT_EQ(dtc[7], "—");
    EXPECT_EQ(dtc[10], "—");
    // The reference row: its own errors are 0, and the reference values stand above the rows.
    EXPECT_NE(table_row(r.html, "E50GPa").find("reference"), std::string::npos);
    EXPECT_EQ(cells(table_row(r.html, "E50GPa"))[16], "0 %");
    // Nothing is its worst metric (the writer names the first metric at a max error of 0).
    EXPECT_EQ(table_row(r.html, "E50GPa").find("worst"), std::string::npos);
    EXPECT_NE(r.html.find("reference value (E50GPa)</td><td>250</td><td>90</td>"),
              std::string::npos);

    // Energy and Psi metrics in the second table: E5GPa psi_e -0.15, E_k_max_frac +0.021.
    ASSERT_NE(r.html.find("Energy and Ψ metrics"), std::string::npos);
    const auto e5b = cells(table_row(r.html, "E5GPa", "Energy and Ψ metrics"));
    const std::vector<std::string> want_b = {"E5GPa", "done", "+2.1 %",  "0 %",
                                             "0 %",   "0 %",  "-15.0 %", "0 %"};
    EXPECT_EQ(e5b, want_b);

    EXPECT_NE(r.html.find("Pareto front (cheapest first): quick → E5GPa → E50GPa."),
              std::string::npos);
    // No plots requested: the section says why there is no figure.
    EXPECT_NE(r.html.find("Pareto plot omitted — plots not requested"), std::string::npos);

    // Markdown: the same section.
    EXPECT_NE(r.md.find("## Speed against accuracy"), std::string::npos);
    EXPECT_NE(r.md.find("| E5GPa | done | young | E5GPa (young) | 5 GPa | 0.166 | 1 | 300 s | "
                        "1.8e+10 | 3.3× | +5.2 % | -3.1 % |"),
              std::string::npos)
        << r.md;
    EXPECT_NE(r.md.find("| **quick** (profile) |"), std::string::npos);
    EXPECT_NE(r.md.find("| dt0.5 | *not run* |"), std::string::npos);
}

// A failed rung's error message (one line of ~150 characters from the run) would widen the table
// past the window: the cell holds "failed [1]" and the message is listed under the table.
TEST(ReportTradeoff, AFailedRungsMessageIsANoteUnderTheTable) {
    TradeReport r("trade_failed", false);
    const path file = r.res / "tradeoff" / kCase / "tradeoff.json";
    bbtest::write_tradeoff(file, kCase);
    bb::json::Value v = bb::json::parse_file(file.string());
    const std::string message =
        "failed: mono-d10-a35-baffle: energy grew by 0.1 |E_0| (limit 0.05) at t = 0.412 s: the "
        "time step is too long for the contact stiffness (dt/T_R 0.5); rerun with a shorter dt";
    auto& rungs = std::get<bb::json::Array>(v["rungs"].v);
    for (auto& rung : rungs)
        if (rung.at("name").string() == "dt0.5") rung["status"] = message;
    bb::json::write_file(file.string(), v);
    bb::report::Options o;
    o.results_dir = r.res.string();
    o.out_dir = (r.root / "out2").string();
    o.reference_dir = (r.root / "ref").string();
    o.committed_tradeoff_dir = r.committed.string();
    o.plots = false;
    const auto out = bb::report::run(o);
    const std::string html = slurp(out.index_html), md = slurp(out.report_md);
    EXPECT_EQ(cells(table_row(html, "dt0.5"))[1], "failed [1]");
    EXPECT_EQ(cells(table_row(html, "dt0.5", "Energy and Ψ metrics"))[1], "failed [1]");
    EXPECT_NE(html.find("<ol class=\"small notes\"><li><b>dt0.5</b>: " +
                        bb::report::html_escape(message) + "</li></ol>"),
              std::string::npos);
    // The message is written once, under the first table, not in a cell.
    EXPECT_EQ(html.find(message.substr(8, 60)), html.rfind(message.substr(8, 60)));
    EXPECT_NE(md.find("| dt0.5 | *failed [1]* |"), std::string::npos);
    EXPECT_NE(md.find("[1] dt0.5: " + bb::report::md_escape(message)), std::string::npos);
    // Short statuses stay in the cell.
    EXPECT_EQ(cells(table_row(html, "E5GPa"))[1], "done");
}

TEST(ReportTradeoff, DiffJsonHasTheTradeoffEntry) {
    TradeReport r("trade_json", true);
    const auto& t = r.diff.at("tradeoff");
    EXPECT_EQ(t.at("source").string(), "results");
    const auto& c = t.at("cases").at(kCase);
    EXPECT_EQ(c.at("reference").string(), "E50GPa");
    ASSERT_EQ(c.at("rungs").array().size(), 5u);
    std::map<std::string, const bb::json::Value*> by;
    for (const auto& x : c.at("rungs").array()) by[x.at("name").string()] = &x;
    const auto& e5 = *by.at("E5GPa");
    EXPECT_EQ(e5.at("ladder").string(), "young");
    EXPECT_DOUBLE_EQ(e5.at("settings").at("young_modulus").number(), 5e9);
    EXPECT_DOUBLE_EQ(e5.at("settings").at("skin_diameters").number(), 0.1);
    EXPECT_DOUBLE_EQ(e5.at("wall_time").number(), bbtest::kTradeWallE5);
    EXPECT_DOUBLE_EQ(e5.at("particle_steps").number(), bbtest::kTradeWallE5 * 6e7);
    // (The JSON writer keeps ten significant digits.)
    EXPECT_NEAR(e5.at("speedup").number(), bbtest::kTradeWallRef / bbtest::kTradeWallE5, 1e-8);
    EXPECT_DOUBLE_EQ(e5.at("max_abs_error").number(), 0.052);
    EXPECT_DOUBLE_EQ(e5.at("error_vs_reference").at("F_R1_peak").number(), 0.052);
    EXPECT_DOUBLE_EQ(e5.at("error_vs_reference").at("psi_e").number(), -0.15);
    const auto& dt = *by.at("dt0.5");
    EXPECT_EQ(dt.at("status").string(), "not run");
    EXPECT_TRUE(dt.at("wall_time").is_null());
    EXPECT_TRUE(dt.at("max_abs_error").is_null());
    EXPECT_DOUBLE_EQ(dt.at("settings").at("dt_over_rayleigh").number(), 0.083);
    EXPECT_TRUE(dt.at("error_vs_reference").object().empty());
    std::vector<std::string> front;
    for (const auto& n : c.at("pareto_front").array()) front.push_back(n.string());
    EXPECT_EQ(front, (std::vector<std::string>{"quick", "E5GPa", "E50GPa"}));
}

TEST(ReportTradeoff, HeaderLineGivesTheProfilesMeasuredError) {
    TradeReport r("trade_header", true);
    // The fixture's results were made by `quick`; its rung: 24 % on F_R1_peak, 1000 s / 190 s.
    const std::string line =
        "Fidelity profile(s): quick — quick: max headline error 24.0 % (F_R1_peak), 5.3× "
        "faster than the reference, measured on mono-d10-a35-baffle";
    EXPECT_NE(r.summary().find(line + "\n"), std::string::npos) << r.summary();
    EXPECT_NE(r.html.find("<li>" + line + "</li>"), std::string::npos);
    EXPECT_NE(r.md.find("- " + line + "\n"), std::string::npos);
}

TEST(ReportTradeoff, ProfileMeasurementWhenNotRunOrSlower) {
    auto dir = bbtest::fresh_dir("trade_profile");
    bbtest::write_tradeoff(dir / "t.json", kCase);
    bb::report::TradeSet set;
    set.studies.push_back(bb::report::read_tradeoff((dir / "t.json").string(), "results"));
    auto& rungs = set.studies[0].rungs;
    auto quick =
        std::find_if(rungs.begin(), rungs.end(), [](auto& r) { return r.name == "quick"; });
    ASSERT_NE(quick, rungs.end());
    quick->speedup = 0.5;
    EXPECT_EQ(bb::report::profile_measurement("quick", set),
              "max headline error 24.0 % (F_R1_peak), 2.0× slower than the reference, measured "
              "on mono-d10-a35-baffle");
    // Only a rung of the profile ladder measures a profile: skin0.3 is no profile.
    EXPECT_EQ(bb::report::profile_measurement("skin0.3", set), "not yet measured");
    quick->status = "not run";
    EXPECT_EQ(bb::report::profile_measurement("quick", set),
              "not yet measured (its trade-study rung: not run on mono-d10-a35-baffle)");
    EXPECT_EQ(bb::report::profile_measurement("fast", set), "not yet measured");
}

TEST(ReportTradeoff, WithoutATradeFileTheSectionSaysHowToMakeOne) {
    TradeReport r("trade_none", false);
    EXPECT_NE(r.summary().find("Fidelity profile(s): quick — quick: not yet measured\n"),
              std::string::npos)
        << r.summary();
    const std::string sec = r.html.substr(r.html.find("Speed against accuracy"));
    EXPECT_NE(sec.find("No trade-study file found."), std::string::npos);
    EXPECT_NE(sec.find("<code>bafflebench tradeoff</code>"), std::string::npos);
    EXPECT_EQ(sec.find("<h3 id=\"tradeoff-"), std::string::npos);
    EXPECT_NE(r.md.find("Make one with `bafflebench tradeoff`"), std::string::npos);
    EXPECT_EQ(r.diff.at("tradeoff").at("source").string(), "none");
    EXPECT_TRUE(r.diff.at("tradeoff").at("cases").object().empty());
}

TEST(ReportTradeoff, ParetoFrontOfTheFixture) {
    auto dir = bbtest::fresh_dir("trade_front");
    bbtest::write_tradeoff(dir / "t.json", kCase);
    const auto s = bb::report::read_tradeoff((dir / "t.json").string(), "results");
    EXPECT_EQ(bb::report::pareto_front(s), (std::vector<std::string>{"quick", "E5GPa", "E50GPa"}));
}

TEST(ReportTradeoff, ParetoFrontRules) {
    bb::report::TradeStudy s;
    s.reference = "R";
    s.headline_metrics = {"F_R1_peak", "N_Fr"};
    auto add = [&](const std::string& n, const std::string& ladder, const std::string& status,
                   std::optional<double> wall, std::optional<double> err) {
        bb::report::TradeRung r;
        r.name = n;
        r.ladder = ladder;
        r.status = status;
        r.wall_time = wall;
        r.max_abs_error = err;
        s.rungs.push_back(r);
        return &s.rungs.back();
    };
    add("R", "reference", "done", 100.0, std::nullopt);  // no error given: 0 against itself
    add("A", "young", "done", 50.0, 0.1);
    add("B", "dt", "done", 50.0, 0.1);    // ties with A: neither beats the other
    add("C", "skin", "done", 60.0, 0.2);  // A is cheaper and more accurate
    // Another seed: not a setting. Its scatter is its difference from its base (same settings),
    // over the headline metrics: 0.02, not its error against the reference (0.4) nor psi_e's.
    add("D", "realisation", "done", 40.0, 0.4)->effect_vs_base = {
        {"F_R1_peak", -0.02}, {"N_Fr", 0.015}, {"psi_e", 0.5}};
    add("E", "width", "failed", 10.0, 0.0);        // failed: not on the front whatever it says
    add("G", "young", "done", 5.0, std::nullopt);  // no error at all: cannot be placed
    // No max_abs_error in the file: the max of the headline errors (N_Fr -0.3), not of psi_e.
    add("F", "young", "done", 20.0, std::nullopt)->error_vs_reference = {
        {"F_R1_peak", 0.05}, {"N_Fr", -0.3}, {"psi_e", 0.9}};
    EXPECT_EQ(bb::report::pareto_front(s), (std::vector<std::string>{"F", "A", "B", "R"}));
    ASSERT_TRUE(s.max_error(s.rungs.back()).has_value());
    EXPECT_DOUBLE_EQ(*s.max_error(s.rungs.back()), 0.3);
    EXPECT_EQ(s.max_error_metric(s.rungs.back()), "N_Fr");
    ASSERT_TRUE(bb::report::realisation_scatter(s).has_value());
    EXPECT_DOUBLE_EQ(*bb::report::realisation_scatter(s), 0.02);
}

TEST(ReportTradeoff, SameWorkWallSpreadComparesOnlyRungsThatDidTheSameWork) {
    bb::report::TradeStudy s;
    auto add = [&](const std::string& n, double steps, double skin, double wall) {
        bb::report::TradeRung r;
        r.name = n;
        r.ladder = "young";
        r.status = "done";
        r.particle_steps = steps;
        r.skin_diameters = skin;
        r.wall_time = wall;
        s.rungs.push_back(r);
        return &s.rungs.back();
    };
    EXPECT_FALSE(bb::report::same_work_wall_spread(s).has_value());
    add("slow", 4.81e8, 0.1, 387);
    add("other-work", 4.80e8, 0.1, 10);  // another packing: other work
    add("other-skin", 4.81e8, 0.4, 5);   // the same steps, but another neighbour cost
    add("packing", 4.81e8, 0.1, 1)->wall_includes_packing = true;  // its wall is not the run's
    add("failed", 4.81e8, 0.1, 2)->status = "failed";
    EXPECT_FALSE(bb::report::same_work_wall_spread(s).has_value());
    add("mid", 4.81e8, 0.1, 100);
    add("fast", 4.81e8, 0.1, 57);
    const auto w = bb::report::same_work_wall_spread(s);
    ASSERT_TRUE(w.has_value());
    EXPECT_EQ(w->slow, "slow");
    EXPECT_EQ(w->fast, "fast");
    EXPECT_DOUBLE_EQ(w->ratio, 387.0 / 57.0);
}

TEST(ReportTradeoff, PercentAndTimesFormats) {
    using bb::report::percent;
    EXPECT_EQ(percent(0.052), "+5.2 %");
    EXPECT_EQ(percent(-0.031), "-3.1 %");
    EXPECT_EQ(percent(0.24, false), "24.0 %");
    EXPECT_EQ(percent(-0.0035), "-0.35 %");
    EXPECT_EQ(percent(-0.0035, false), "0.35 %");
    EXPECT_EQ(percent(1.5), "+150 %");
    EXPECT_EQ(percent(0.0), "0 %");
    EXPECT_EQ(percent(std::nullopt), "—");
    EXPECT_EQ(bb::report::times(1000.0 / 190.0), "5.3×");
    EXPECT_EQ(bb::report::times(12.4), "12×");
    EXPECT_EQ(bb::report::times(0.5), "0.50×");
}

TEST(ReportTradeoff, ResultsCopyFirstThenTheCommittedOnes) {
    auto root = bbtest::fresh_dir("trade_sources");
    const path res = root / "results", committed = root / "committed";
    bbtest::write_tradeoff(res / "tradeoff" / kCase / "tradeoff.json", kCase, "E50GPa",
                           "from the results");
    bbtest::write_tradeoff(committed / (kCase + ".json"), kCase, "E50GPa", "committed mono");
    bbtest::write_tradeoff(committed / "bi-psd3-a35-baffle.json", "bi-psd3-a35-baffle", "E50GPa",
                           "committed bi");
    // A broken results copy of a third case falls back to its committed copy.
    bbtest::fs::create_directories(res / "tradeoff" / "mono-d7-a35-baffle");
    bbtest::write_text(res / "tradeoff" / "mono-d7-a35-baffle" / "tradeoff.json", "{\"case\":");
    bbtest::write_tradeoff(committed / "mono-d7-a35-baffle.json", "mono-d7-a35-baffle", "E50GPa",
                           "committed d7");
    // The ladder definitions beside the committed copies, and logs beside the case folders, are
    // no trade files.
    bbtest::write_text(committed / "ladders.json", "{\"rungs\": []}");
    bbtest::fs::create_directories(res / "tradeoff" / "logs");
    bbtest::write_text(res / "tradeoff" / "logs" / "E50GPa.log", "preparing\n");

    const auto set = bb::report::find_tradeoffs(res.string(), committed.string());
    ASSERT_EQ(set.studies.size(), 3u);
    std::map<std::string, const bb::report::TradeStudy*> by;
    for (const auto& s : set.studies) by[s.case_name] = &s;
    EXPECT_EQ(by.at(kCase)->source, "results");
    EXPECT_EQ(by.at(kCase)->reference_note, "from the results");
    EXPECT_EQ(by.at("bi-psd3-a35-baffle")->source, "committed");
    EXPECT_EQ(by.at("mono-d7-a35-baffle")->source, "committed");
    EXPECT_EQ(by.at("mono-d7-a35-baffle")->reference_note, "committed d7");
    ASSERT_EQ(set.problems.size(), 1u);
    EXPECT_NE(set.problems[0].find("mono-d7-a35-baffle/tradeoff.json"), std::string::npos);
    EXPECT_EQ(set.from_results(), 1);
    EXPECT_EQ(set.from_committed(), 2);
    EXPECT_NE(set.source_text().find("for 2 case(s) the results lack"), std::string::npos);

    // No results copies at all: the committed ones, and the section says so.
    const auto only = bb::report::find_tradeoffs((root / "elsewhere").string(), committed.string());
    ASSERT_EQ(only.studies.size(), 3u);
    EXPECT_EQ(only.from_results(), 0);
    EXPECT_EQ(only.source_text().rfind("Source: the committed copies (" + committed.string(), 0),
              0u)
        << only.source_text();
    EXPECT_TRUE(only.problems.empty());
}

TEST(ReportTradeoff, CommittedCopiesLiveInTheSourceTree) {
    EXPECT_EQ(path(bb::report::default_committed_tradeoff_dir()),
              path(BB_SOURCE_DIR) / "experiments" / "tradeoff");
    // The report reads them when no --committed-tradeoff is given (Options left empty).
    bb::report::Options o;
    EXPECT_TRUE(o.committed_tradeoff_dir.empty());
}

TEST(ReportTradeoff, PlotDataCarriesTheFrontForPlotsPy) {
    // python is made unavailable: plot_data.json is still written, the section says why there
    // is no figure.
    auto root = bbtest::fresh_dir("trade_plotdata");
    const path ref = bbtest::make_reference(root);
    bbtest::make_results(root / "results");
    bbtest::write_tradeoff(root / "results" / "tradeoff" / kCase / "tradeoff.json", kCase);
    bbtest::fs::create_directories(root / "committed");
    bb::report::Options o;
    o.results_dir = (root / "results").string();
    o.out_dir = (root / "out").string();
    o.reference_dir = ref.string();
    o.committed_tradeoff_dir = (root / "committed").string();
    o.python = "/nonexistent/python3";
    const auto out = bb::report::run(o);
    const auto pd = bb::json::parse_file((root / "out" / "plots" / "plot_data.json").string());
    ASSERT_EQ(pd.at("tradeoff").array().size(), 1u);
    const auto& t = pd.at("tradeoff").array()[0];
    EXPECT_EQ(t.at("case").string(), kCase);
    std::vector<std::string> front;
    for (const auto& n : t.at("front").array()) front.push_back(n.string());
    EXPECT_EQ(front, (std::vector<std::string>{"quick", "E5GPa", "E50GPa"}));
    std::map<std::string, const bb::json::Value*> by;
    for (const auto& x : t.at("rungs").array()) by[x.at("name").string()] = &x;
    EXPECT_EQ(by.size(), 4u);  // dt0.5 was not run: no point
    EXPECT_FALSE(by.at("skin0.3")->at("on_front").boolean());
    EXPECT_TRUE(by.at("quick")->at("on_front").boolean());
    EXPECT_TRUE(by.at("quick")->at("profile").boolean());
    EXPECT_TRUE(by.at("E50GPa")->at("reference").boolean());
    EXPECT_NEAR(by.at("E5GPa")->at("max_error_pct").number(), 5.2, 1e-12);
    EXPECT_DOUBLE_EQ(by.at("quick")->at("wall_time").number(), bbtest::kTradeWallQuick);
    const std::string html = slurp(out.index_html);
    EXPECT_NE(html.find("Pareto plot omitted — plots unavailable"), std::string::npos);
}

}  // namespace
