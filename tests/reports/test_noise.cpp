// The noise model's statistics against hand computations, and the noise verdict on fixtures of
// known truth: a perfect reproduction plus the noise the rule assumes, and the same with one
// quantity biased (reference_tables/README.md, "The second verdict").
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <set>

#include "catalog.hpp"
#include "fidelity.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/json.hpp"
#include "noise.hpp"
#include "reference.hpp"
#include "reference_tables.hpp"
#include "report.hpp"
#include "run.hpp"
#include "summary_stats.hpp"
#include "tradeoff.hpp"

namespace {

namespace fs = std::filesystem;
namespace nz = bb::report::noise;
using bb::report::Row;

nz::Replicas group(std::vector<double> v, double delta_m = 0.01, double slope = 35) {
    nz::Replicas r;
    r.case_name = "mono-d10-a35-free";
    r.values = std::move(v);
    r.log_delta = std::log(delta_m);
    r.slope_deg = slope;
    return r;
}

TEST(NoiseStats, StudentTIntervalOfFourValues) {
    // mean 2.5, s = √(5/3) = 1.2909944, t(0.975, 3) = 3.1824463: half-width t s / 2 = 2.0542603.
    const auto m = nz::t_interval({1, 2, 3, 4});
    ASSERT_TRUE(m);
    EXPECT_EQ(m->n, 4);
    EXPECT_NEAR(m->mean, 2.5, 1e-12);
    EXPECT_NEAR(m->sd, 1.2909944487, 1e-9);
    EXPECT_NEAR(m->low, 2.5 - 2.0542603, 1e-6);
    EXPECT_NEAR(m->high, 2.5 + 2.0542603, 1e-6);
    EXPECT_FALSE(nz::t_interval({1.0}));
}

TEST(NoiseStats, RelativeVarianceOfOneCase) {
    // {9, 10, 11}: Σ(x − x̄)² = 2 over (n − 1) x̄² = 200: 0.01, a relative σ of 10 %.
    EXPECT_NEAR(*group({9, 10, 11}).rel_variance(), 0.01, 1e-15);
    EXPECT_FALSE(group({5}).rel_variance());
    EXPECT_FALSE(group({-1, 1}).rel_variance());  // zero mean: no relative scatter
}

TEST(NoiseStats, PooledSigmaWeightsByDegreesOfFreedomAndHasItsChiSquareInterval) {
    // {9,10,11}: s² 0.01, ν 2; {18,20,22,20}: Σ 8 / (3 · 400) = 1/150, ν 3.
    // Pooled: (2 · 0.01 + 3/150) / 5 = 0.008, σ = 0.0894427. χ²(0.975, 5) = 12.832502,
    // χ²(0.025, 5) = 0.8312116: σ √(5/12.8325) = 0.0558308, σ √(5/0.83121) = 0.2193685.
    const auto p = nz::pooled_sigma({group({9, 10, 11}), group({18, 20, 22, 20})});
    ASSERT_TRUE(p);
    EXPECT_EQ(p->dof, 5);
    EXPECT_EQ(p->groups, 2);
    EXPECT_NEAR(p->sigma, std::sqrt(0.008), 1e-12);
    EXPECT_NEAR(p->low, 0.0558308, 2e-7);
    EXPECT_NEAR(p->high, 0.2193685, 2e-7);
}

// Per-case variances exactly on a trend in ln δ and slope: the MLE is the trend itself.
TEST(NoiseStats, TrendFitRecoversAnExactTrendAndRejectsTheConstantModel) {
    std::vector<nz::Replicas> g;
    // Strong enough that twelve cases of two degrees of freedom each reject the constant model.
    const double a = std::log(0.01), b = -4, c = 0.12;
    const double deltas[] = {0.007, 0.008, 0.010, 0.0125, 0.014, 0.016};
    const double slopes[] = {25, 30, 35, 40, 45};
    // Mean ln δ and mean slope over the design below (equal weights): subtract them ourselves.
    std::vector<std::pair<double, double>> cells;
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 5; ++j)
            if ((j - i + 10) % 5 == 0 || (j - i + 10) % 5 == 2)
                cells.push_back({deltas[i], slopes[j]});
    double ml = 0, ms = 0;
    for (auto [d, s] : cells) ml += std::log(d), ms += s;
    ml /= double(cells.size()), ms /= double(cells.size());
    for (auto [d, s] : cells) {
        const double var = std::exp(a + b * (std::log(d) - ml) + c * (s - ms));
        // Three replicas with s² = var exactly: x̄ ± √(3 var / 2)·x̄... use {1−h, 1, 1+h}:
        // s² = 2h² / 2 = h².
        const double h = std::sqrt(var);
        g.push_back(group({1 - h, 1, 1 + h}, d, s));
    }
    const auto f = nz::fit_trend(g);
    ASSERT_TRUE(f);
    EXPECT_EQ(f->groups, 12);
    EXPECT_NEAR(f->mean_log_delta, ml, 1e-12);
    EXPECT_NEAR(f->mean_slope, ms, 1e-12);
    EXPECT_NEAR(f->a, a, 1e-9);
    EXPECT_NEAR(f->b_log_delta, b, 1e-9);
    EXPECT_NEAR(f->c_slope, c, 1e-9);
    // ℓ = Σ k (−ln μ − y/μ), k = 1: at the exact fit y = μ; the constant model μ0 = mean y.
    double l1 = 0, l0 = 0, mu0 = 0;
    for (const auto& r : g) mu0 += *r.rel_variance();
    mu0 /= double(g.size());
    for (const auto& r : g) {
        const double y = *r.rel_variance();
        l1 += -std::log(y) - 1;
        l0 += -std::log(mu0) - y / mu0;
    }
    EXPECT_NEAR(f->lr, 2 * (l1 - l0), 1e-8);
    EXPECT_TRUE(f->keep);
    EXPECT_NEAR(f->sigma_at(0.007, 25),
                std::sqrt(std::exp(a + b * (std::log(0.007) - ml) + c * (25 - ms))), 1e-12);
}

TEST(NoiseStats, EqualVariancesKeepThePooledModel) {
    std::vector<nz::Replicas> g;
    for (double d : {0.007, 0.008, 0.010, 0.0125, 0.014, 0.016})
        for (double s : {25.0, 45.0}) g.push_back(group({0.9, 1.0, 1.1}, d, s));
    const auto f = nz::fit_trend(g);
    ASSERT_TRUE(f);
    EXPECT_NEAR(f->b_log_delta, 0, 1e-9);
    EXPECT_NEAR(f->c_slope, 0, 1e-9);
    EXPECT_NEAR(f->lr, 0, 1e-9);
    EXPECT_NEAR(f->p, 1, 1e-9);
    EXPECT_FALSE(f->keep);
    // With too few cases for three coefficients, no fit at all.
    g.resize(4);
    EXPECT_FALSE(nz::fit_trend(g));
}

// ---- the verdict ----------------------------------------------------------------------------

nz::Model flat_model(double sigma_free, double sigma_baffle) {
    nz::Model m;
    m.profile = "quick";
    for (const char* v : {"free", "baffle"})
        for (const char* k : {"u_f_max", "h_f_max", "N_Fr", "h_f_fro", "N_Fr_prime", "F_R1_peak",
                              "F_R2_peak", "runup_R1_max", "runup_R2_max"}) {
            nz::MetricNoise mn;
            mn.variant = v, mn.metric = k;
            mn.pooled.sigma = std::string(v) == "free" ? sigma_free : sigma_baffle;
            m.metrics.push_back(mn);
        }
    return m;
}

TEST(NoiseVerdict, ZIsTheRelativeDifferenceOverRootTwoSigmaWithTheRounding) {
    Row r;
    r.group = "Table 3", r.case_name = "mono-d10-a35-free", r.metric = "u_f_max";
    r.status = bb::report::status::kFail;
    r.published = 1.0, r.published_step = 0.01;
    // σ_d = √(2 · 0.05² + (0.01/√12)²) = 0.0707696; 10 % over it: z = 1.41303 (consistent),
    // 15 %: 2.11954 (differs).
    const nz::Model m = flat_model(0.05, 0.05);
    for (auto [ours, z, verdict] :
         {std::tuple{1.10, 1.41303, nz::kConsistent}, std::tuple{0.85, -2.11954, nz::kDiffers}}) {
        std::vector<Row> rows{r};
        rows[0].ours = ours;
        nz::judge_noise(rows, &m);
        ASSERT_TRUE(rows[0].z);
        EXPECT_NEAR(*rows[0].sigma, 0.05, 1e-15);
        EXPECT_NEAR(*rows[0].sigma_d, 0.0707696, 1e-6);
        EXPECT_NEAR(*rows[0].z, z, 1e-4);
        EXPECT_EQ(rows[0].noise_verdict, verdict);
    }
    // A metric the model lacks, and no model: never counted either way.
    std::vector<Row> rows{r};
    rows[0].ours = 1.0, rows[0].metric = "E_k_max_frac";
    nz::judge_noise(rows, &m);
    EXPECT_EQ(rows[0].noise_verdict, nz::kNoModel);
    EXPECT_FALSE(rows[0].z);
}

TEST(NoiseVerdict, PrintedStepIsTheUnitOfTheLastDigit) {
    EXPECT_DOUBLE_EQ(bb::ref::printed_step("2.68"), 0.01);
    EXPECT_DOUBLE_EQ(bb::ref::printed_step(" 0.10 "), 0.01);
    EXPECT_DOUBLE_EQ(bb::ref::printed_step("86"), 1.0);
    EXPECT_DOUBLE_EQ(bb::ref::printed_step("0.024"), 0.001);
    EXPECT_TRUE(std::isnan(bb::ref::printed_step("1e-6")));
}

// Every published cell of Tables 3–8, with "ours" = published · (1 + σ_d ε) for the σ_d the
// rule assumes: the fixture of a perfect reproduction that scatters as the rule says.
std::vector<Row> fixture_rows(const nz::Model& m, unsigned seed, bool centre,
                              const std::string& biased_group = "",
                              const std::string& biased_quantity = "", double bias = 0) {
    const std::string ref_dir = bb::ref::reference_dir();
    const auto tol = bb::report::read_csv_records((fs::path(ref_dir) / "tolerances.csv").string());
    std::vector<Row> rows = bb::report::table_rows(ref_dir, {}, tol);
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> eps(0, 1);
    std::map<std::string, std::vector<size_t>> by_quantity;
    std::vector<double> d(rows.size());
    for (size_t i = 0; i < rows.size(); ++i) {
        const Row& r = rows[i];
        const std::string variant = r.case_name.substr(r.case_name.rfind('-') + 1);
        const double s = m.find(variant, r.metric)->pooled.sigma;
        const double u = r.published_step ? *r.published_step / std::sqrt(12.0) / *r.published : 0;
        d[i] = std::sqrt(2 * s * s + u * u) * eps(rng);
        by_quantity[r.group + "|" + r.quantity].push_back(i);
    }
    if (centre)
        for (const auto& [q, idx] : by_quantity) {
            double mean = 0;
            for (size_t i : idx) mean += d[i];
            mean /= double(idx.size());
            for (size_t i : idx) d[i] -= mean;
        }
    for (size_t i = 0; i < rows.size(); ++i) {
        Row& r = rows[i];
        const bool biased = r.group == biased_group && r.quantity == biased_quantity;
        r.ours = *r.published * (1 + d[i] + (biased ? bias : 0));
        r.note.clear();
        bb::report::judge(r, bb::report::find_tolerance(
                                 tol, r.source, r.quantity.substr(0, r.quantity.find(' '))));
    }
    nz::judge_noise(rows, &m);
    return rows;
}

TEST(NoiseVerdict, PerfectReproductionWithTheAssumedNoiseIsConsistentAtTheNormalRate) {
    const nz::Model m = flat_model(0.02, 0.10);
    const auto rows = fixture_rows(m, 20261222, false);
    int judged = 0, consistent = 0;
    for (const auto& r : rows) {
        judged += r.noise_verdict == nz::kConsistent || r.noise_verdict == nz::kDiffers;
        consistent += r.noise_verdict == nz::kConsistent;
    }
    ASSERT_GT(judged, 400);  // every cell of Tables 3–8 (408) is judged
    // P(|N(0,1)| ≤ 2) = 0.9545; binomial sd √(p(1−p)/n) ≈ 0.0103 at n = 408: within 4 sd.
    const double share = double(consistent) / judged, p = 0.9545;
    EXPECT_NEAR(share, p, 4 * std::sqrt(p * (1 - p) / judged)) << consistent << " of " << judged;
}

TEST(NoiseVerdict, AQuantityBiasedBy15PercentDiffersAndNoOtherDoes) {
    const nz::Model m = flat_model(0.02, 0.10);
    // Noise centred per quantity: every unbiased mean is exactly zero. Table 6 R1 has 30 cells
    // of σ_d ≈ √2 · 10 %: the interval's half-width t(0.975, 29) · 0.14 / √30 ≈ 5 % < 15 %.
    const auto rows = fixture_rows(m, 7, true, "Table 6", "F_peak R1", 0.15);
    const auto stats = bb::report::summary_stats(rows);
    int found = 0;
    for (const auto& s : stats) {
        const std::string v = nz::quantity_verdict(s);
        if (s.group == "Table 6" && s.quantity == "F_peak R1") {
            ++found;
            EXPECT_EQ(v, "differs");
            EXPECT_NEAR(*s.mean, 0.15, 1e-12);
            EXPECT_GT(*s.ci_low, 0.08);
        } else {
            EXPECT_NE(v, "differs") << s.group << " " << s.quantity;
            EXPECT_NEAR(*s.mean, 0, 1e-12) << s.group << " " << s.quantity;
        }
    }
    EXPECT_EQ(found, 1);
    EXPECT_GE(stats.size(), 12u);
}

TEST(NoiseVerdict, QuantityWordsFollowTheIntervalAndTheResolution) {
    bb::report::ErrorStats s;
    s.noise_judged = 10, s.tolerance_rel = 0.06;
    s.mean = 0.01, s.ci_low = -0.02, s.ci_high = 0.04;
    EXPECT_EQ(nz::quantity_verdict(s), "reproduces");
    s.ci_high = 0.07;
    EXPECT_EQ(nz::quantity_verdict(s), "cannot decide");
    s.ci_low = 0.001;
    EXPECT_EQ(nz::quantity_verdict(s), "differs");
    s.noise_judged = 0;
    EXPECT_EQ(nz::quantity_verdict(s), "not judged (no noise model)");
}

// Re-judging the committed diff.json with the tolerances gives back its own statuses: the path
// that reads the committed reference against a later noise model changes nothing else.
TEST(NoiseVerdict, RejudgedCommittedDiffKeepsItsToleranceVerdicts) {
    const fs::path diff = fs::path(BB_SOURCE_DIR) / "reports" / "reference" / "diff.json";
    const nz::Model m = flat_model(0.02, 0.10);
    const auto rows = nz::rejudge_diff(diff.string(), bb::ref::reference_dir(), &m);
    std::map<std::string, std::string> committed;
    const bb::json::Value d = bb::json::parse_file(diff.string());
    for (const auto& r : d.at("rows").array())
        if (r.at("group").string().rfind("Table ", 0) == 0)
            committed[r.at("key").string()] = r.at("status").string();
    int same = 0;
    for (const auto& r : rows) {
        const auto it = committed.find(r.key);
        ASSERT_NE(it, committed.end()) << r.key;
        if (it->second == "pass" || it->second == "fail") {
            EXPECT_EQ(r.status, it->second) << r.key;
            ++same;
        }
    }
    EXPECT_GT(same, 400);
}

// ---- the committed noise model -----------------------------------------------------------------

// The committed model is a function of its replicas: its seed-1 values are the committed
// reference's cases.csv, its cases are the catalog's `noise` set, and its σ follow from the
// values it stores. Regenerate with its `made_with` when this fails.
TEST(NoiseModelFile, CommittedModelIsCurrent) {
    const std::string path = nz::default_path();
    ASSERT_TRUE(fs::exists(path)) << "no " << path << " (bafflebench noise --out writes it)";
    const nz::Model m = nz::from_json(bb::json::parse_file(path), path);
    ASSERT_FALSE(m.metrics.empty());
    std::set<std::string> set;
    for (const auto& c : bb::exp::case_set({"noise"})) set.insert(c.name);
    const auto ref =
        bb::csv::read_file((fs::path(BB_SOURCE_DIR) / "reports/reference/cases.csv").string());
    std::map<std::string, size_t> ref_row;
    for (size_t i = 0; i < ref.size(); ++i) ref_row[ref.field(i, "case")] = i;
    int checked = 0;
    for (const auto& mn : m.metrics) {
        for (const auto& g : mn.groups) {
            EXPECT_TRUE(set.count(g.case_name)) << g.case_name << " is not in the noise set";
            const double seed1 = ref.number(ref_row.at(g.case_name), mn.metric);
            EXPECT_EQ(g.values.front(), seed1) << mn.metric << " " << g.case_name;
            ++checked;
        }
        const auto p = nz::pooled_sigma(mn.groups);
        ASSERT_TRUE(p);
        EXPECT_NEAR(p->sigma, mn.pooled.sigma, 1e-12 * mn.pooled.sigma) << mn.metric;
        EXPECT_EQ(p->dof, mn.pooled.dof) << mn.metric;
    }
    EXPECT_GT(checked, 100);
}

// The noise model is a property of the profile (wider cases scatter less): the committed one
// names the profile's parameters, width rule included, and they are the profile's now. A model
// made before it stored them is accepted only while the reference's rerun that regenerates it is
// declared pending (reports/reference/pending.json).
TEST(NoiseModelFile, CommittedModelIsOfTheProfileOfNow) {
    const std::string path = nz::default_path();
    const nz::Model m = nz::from_json(bb::json::parse_file(path), path);
    if (m.profile_parameters.empty()) {
        EXPECT_TRUE(fs::exists(fs::path(BB_SOURCE_DIR) / "reports/reference/pending.json"))
            << path << " names no profile parameters and no rerun is pending: regenerate it";
        return;
    }
    EXPECT_EQ(m.profile_parameters, nz::profile_parameters(m.profile))
        << path << " was made at another '" << m.profile << "' profile: regenerate it";
}

// What a model stores of its profile: fidelity.json's entry, the width rule included, and it
// survives the file.
TEST(NoiseModelFile, AModelKeepsItsProfilesParameters) {
    const std::string q = nz::profile_parameters("quick");
    EXPECT_NE(q.find("\"min_width_diameters\":10"), std::string::npos) << q;
    EXPECT_EQ(q.find("measured_error"), std::string::npos) << q;
    EXPECT_NE(q, nz::profile_parameters("fast"));
    nz::Model m = flat_model(0.02, 0.05);
    m.profile_parameters = q;
    EXPECT_EQ(nz::from_json(nz::to_json(m), "m").profile_parameters, q);
    EXPECT_NE(nz::render_text(m).find("# profile parameters: " + q), std::string::npos);
    EXPECT_THROW(nz::profile_parameters("nonesuch"), bb::UserError);
}

}  // namespace

namespace {

// The trade study's profile line reads the worst headline error against 2σ_d = 2√2 σ of one run
// (the rung and the reference are one run each): +11.8 % against σ = 10 % is within the noise
// (2σ_d = 28.3 %), against σ = 3 % beyond it (8.5 %).
TEST(NoiseTrade, ProfileLineCarriesTwoSigmaAndSaysWhetherTheErrorIsBeyondIt) {
    bb::report::TradeStudy s;
    s.case_name = "mono-d10-a35-baffle";
    s.reference = "paper";
    s.headline_metrics = {"F_R1_peak", "F_R2_peak"};
    bb::report::TradeRung ref, quick;
    ref.name = "paper", ref.status = "done", ref.ladder = "profile", ref.wall_time = 100;
    quick.name = "quick", quick.status = "done", quick.ladder = "profile", quick.wall_time = 10;
    quick.error_vs_reference = {{"F_R1_peak", 0.048}, {"F_R2_peak", 0.118}};
    s.rungs = {ref, quick};
    bb::report::TradeSet set;
    set.studies = {s};
    EXPECT_EQ(bb::report::profile_measurement("quick", set).find("±"), std::string::npos);
    set.noise = std::make_shared<const nz::Model>(flat_model(0.02, 0.10));
    const std::string wide = bb::report::profile_measurement("quick", set);
    EXPECT_NE(wide.find("F_R2_peak +11.8 % ± 28.3 %"), std::string::npos) << wide;
    EXPECT_NE(wide.find("within the noise"), std::string::npos) << wide;
    set.noise = std::make_shared<const nz::Model>(flat_model(0.02, 0.03));
    const std::string tight = bb::report::profile_measurement("quick", set);
    EXPECT_NE(tight.find("± 8.5 %"), std::string::npos) << tight;
    EXPECT_NE(tight.find("beyond the noise"), std::string::npos) << tight;
}

}  // namespace

namespace {

// reports/reference/noise-verdicts.txt is the committed diff.json judged by the committed noise
// model: it fails when either has moved past it (regenerate with its `made with` line).
TEST(NoiseModelFile, CommittedNoiseVerdictsAreCurrent) {
    const fs::path file = fs::path(BB_SOURCE_DIR) / "reports/reference/noise-verdicts.txt";
    const fs::path diff = fs::path(BB_SOURCE_DIR) / "reports/reference/diff.json";
    ASSERT_TRUE(fs::exists(file));
    const nz::Model m = *nz::load_default();
    const auto stats =
        bb::report::summary_stats(nz::rejudge_diff(diff.string(), bb::ref::reference_dir(), &m));
    const std::string now = nz::verdict_table_text(stats);
    std::ifstream in(file);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find(now), std::string::npos) << "noise-verdicts.txt is stale; now:\n" << now;
    // The notes of the committed reference (experiments/README.md) quote its count of consistent
    // cells.
    int consistent = 0, judged = 0;
    for (const auto& s : stats) consistent += s.consistent, judged += s.noise_judged;
    std::ifstream rd(fs::path(BB_SOURCE_DIR) / "experiments" / "README.md");
    std::string readme((std::istreambuf_iterator<char>(rd)), std::istreambuf_iterator<char>());
    std::replace(readme.begin(), readme.end(), '\n', ' ');  // a figure may wrap across lines
    const std::string quoted = std::to_string(consistent) + " of " + std::to_string(judged) +
                               " table cells are consistent";
    EXPECT_NE(readme.find(quoted), std::string::npos)
        << "experiments/README.md should say: " << quoted;
}

// README.md answers first: its answer tables, between their markers near the top, are what
// `bafflebench noise --answer reports/reference/diff.json` prints now from the committed diff.json
// and noise model, so a figure that moved with a regenerated reference, or was typed by hand,
// fails here.
TEST(NoiseModelFile, ReadmeAnswerTablesAreTheCommittedDiffJson) {
    const fs::path diff = fs::path(BB_SOURCE_DIR) / "reports/reference/diff.json";
    const nz::Model m = *nz::load_default();
    const auto stats =
        bb::report::summary_stats(nz::rejudge_diff(diff.string(), bb::ref::reference_dir(), &m));
    const bb::json::Value d = bb::json::parse_file(diff.string());
    const std::string want = nz::answer_markdown(
        stats, d.has("why_we_differ") ? d.at("why_we_differ") : bb::json::Value(), m.profile);
    std::ifstream rd(fs::path(BB_SOURCE_DIR) / "README.md");
    const std::string readme((std::istreambuf_iterator<char>(rd)),
                             std::istreambuf_iterator<char>());
    const std::string begin = "<!-- answer:begin", end = "<!-- answer:end -->";
    const size_t a = readme.find(begin), b = readme.find(end);
    ASSERT_NE(a, std::string::npos) << "README.md has no answer:begin marker";
    ASSERT_NE(b, std::string::npos) << "README.md has no answer:end marker";
    const size_t body = readme.find('\n', a) + 1;
    EXPECT_EQ(readme.substr(body, b - body), want)
        << "README.md's answer tables are stale: put `bafflebench noise --answer "
           "reports/reference/diff.json` between its markers";
    // On the first screen: the tables start within the first 20 lines.
    EXPECT_LT(std::count(readme.begin(), readme.begin() + static_cast<long>(a), '\n'), 20);
    // Every quantity family is there, with its rows.
    for (const char* family : {"Free flow", "Row forces", "Run-ups"})
        EXPECT_NE(want.find(family), std::string::npos) << family;
    // 3 families of 5 lines each (title, blank, header, rule, trailing blank) and 16 rows.
    EXPECT_EQ(std::count(want.begin(), want.end(), '\n'), 31) << want;
}

}  // namespace

namespace {

// The fidelity's bias: base/against − 1 paired by case. Three pairs of 110, 105, 120 against
// 100: +10, +5, +20 %, mean +11.667 %, s = 7.6376 %, t(0.975, 2) = 4.302653: half-width 18.973 %.
TEST(NoiseBias, PairedRelativeDifferenceWithItsInterval) {
    const fs::path dir =
        fs::temp_directory_path() / ("bb_noise_bias_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    auto write = [&](const std::string& name, const std::vector<double>& v) {
        std::ofstream f(dir / name);
        f << "case,state,fidelity,end_reason,F_R1_peak\n"
          << "mono-d10-a35-baffle,current,quick,x," << v[0] << "\n"
          << "mono-d16-a25-baffle,current,quick,x," << v[1] << "\n"
          << "mono-d7-a25-baffle,current,quick,x," << v[2] << "\n"
          << "mono-d8-a30-baffle,current,quick,x,\n";  // no value: no pair
    };
    write("base.csv", {110, 105, 120});
    write("against.csv", {100, 100, 100});
    const std::vector<std::string> cases = {"mono-d10-a35-baffle", "mono-d16-a25-baffle",
                                            "mono-d7-a25-baffle", "mono-d8-a30-baffle"};
    const auto bias = nz::paired_bias({(dir / "base.csv").string(), "quick"},
                                      {(dir / "against.csv").string(), "fast"}, cases);
    ASSERT_EQ(bias.size(), 1u);
    EXPECT_EQ(bias[0].variant, "baffle");
    EXPECT_EQ(bias[0].differences.size(), 3u);
    ASSERT_TRUE(bias[0].mean);
    EXPECT_NEAR(bias[0].mean->mean, 0.1166667, 1e-7);
    EXPECT_NEAR(bias[0].mean->high - bias[0].mean->mean, 0.189729, 2e-6);
    fs::remove_all(dir);
}

}  // namespace

// The first screen's bias cell: quick / fast − 1 with its interval, and the offset expected at
// fast, (1 + o) / (1 + b) − 1; the committed file's form round-trips.
TEST(NoiseBias, TheFirstScreensCellAndTheFileRoundTrip) {
    bb::report::noise::MetricBias b;
    b.variant = "free";
    b.metric = "u_f_max";
    b.cases = {"mono-d10-a35-free", "mono-d16-a25-free"};
    b.differences = {0.01, 0.03};
    bb::report::noise::MeanInterval mi;
    mi.n = 2, mi.mean = 0.02, mi.low = 0.0, mi.high = 0.04, mi.sd = 0.0141;
    b.mean = mi;
    const std::vector<bb::report::noise::MetricBias> bias = {b};
    bb::report::ErrorStats s;
    s.metric = "u_f_max";
    s.variant = "free";
    s.mean = 0.05;
    // 1.05 / 1.02 − 1 = 2.94 %.
    EXPECT_EQ(bb::report::noise::bias_cell(s, &bias), "+2.0 [+0.0, +4.0]; +2.9");
    EXPECT_EQ(bb::report::noise::bias_cell(s, &bias, false), "+2.0; +2.9");
    s.variant = "baffle";  // the baffle run's u_f has no bias here
    EXPECT_EQ(bb::report::noise::bias_cell(s, &bias), "—");
    EXPECT_EQ(bb::report::noise::bias_cell(s, nullptr), "—");
    const auto back = bb::report::noise::bias_from_json(bb::json::parse(
        bb::json::dump(bb::report::noise::bias_to_json(bias, "quick", "fast", "cmd"), -1)));
    ASSERT_EQ(back.size(), 1u);
    EXPECT_EQ(back[0].cases, b.cases);
    EXPECT_EQ(back[0].differences, b.differences);
    ASSERT_TRUE(back[0].mean);
    EXPECT_EQ(back[0].mean->high, 0.04);
}

// The equivalence check (experiments/noise/README.md) on hand tables: ten free flows, σ of u_f
// 1 %. Differences of ±1 % (z = ±0.71) and one of +5 % (z = 3.54): 9 of 10 within, against the
// required 10·0.9545 − 2 √(10·0.9545·0.0455) = 8.23, mean shift +0.6 % with an interval holding
// 0: equivalent. The same ten all +1 %: every cell within, but the mean shift's
// interval excludes 0: not equivalent.
TEST(NoiseEquivalence, CountsCellsAgainstTheBinomialAndCatchesAShift) {
    const fs::path d = fs::temp_directory_path() / ("bb_noise_equiv_" + std::to_string(::getpid()));
    fs::create_directories(d);
    std::vector<std::string> names;
    for (const auto& c : bb::exp::all_cases())
        if (c.variant == "free" && c.family == "mono" && names.size() < 10) names.push_back(c.name);
    auto table = [&](const std::string& file, const std::vector<double>& u) {
        std::ofstream out(d / file);
        out << "case,state,end_reason,u_f_max\n";
        for (size_t k = 0; k < names.size(); ++k)
            out << names[k] << ",current,test," << u[k] << "\n";
        return (d / file).string();
    };
    const std::string ref = table("ref.csv", std::vector<double>(10, 3.0));
    std::vector<double> mixed;
    for (int k = 0; k < 9; ++k) mixed.push_back(k % 2 ? 3.0 * 0.99 : 3.0 * 1.01);
    mixed.push_back(3.0 * 1.05);
    bb::report::noise::Model m;
    bb::report::noise::MetricNoise u;
    u.variant = "free";
    u.metric = "u_f_max";
    u.pooled.sigma = 0.01;
    m.metrics = {u};
    const auto e =
        bb::report::noise::equivalence({ref, "ref"}, {table("mixed.csv", mixed), "new"}, names, m);
    EXPECT_EQ(e.cells, 10);
    EXPECT_EQ(e.within, 9);
    EXPECT_NEAR(e.required, 9.545 - 2 * std::sqrt(10 * 0.9545 * 0.0455), 1e-9);
    EXPECT_TRUE(e.shifted.empty());
    EXPECT_TRUE(e.pass());
    ASSERT_EQ(e.outside.size(), 1u);
    EXPECT_NE(e.outside[0].find("+5.0 % (z +3.54)"), std::string::npos) << e.outside[0];
    const auto s = bb::report::noise::equivalence(
        {ref, "ref"}, {table("shifted.csv", std::vector<double>(10, 3.03)), "new"}, names, m);
    EXPECT_EQ(s.within, 10);
    ASSERT_EQ(s.shifted.size(), 1u);
    EXPECT_EQ(s.shifted[0], "free u_f_max");
    EXPECT_FALSE(s.pass());
    fs::remove_all(d);
}

// `noise --bias fast=DIR paper=DIR`: two results folders and no cases.csv to name the metrics.
// The bias is then over the metrics a reference's cases.csv holds (metrics::compared): here
// F_R1_peak of two baffle cases, 200 against 100 N and 110 against 100 N, mean +55 %.
TEST(NoiseBias, TwoResultsFoldersArePairedOnTheReferencesMetrics) {
    const fs::path dir = fs::temp_directory_path() / "bb_test_noise_two_folders";
    fs::remove_all(dir);
    const bb::exp::Fidelity f = bb::exp::load_fidelity("quick");
    auto write = [&](const std::string& folder, const std::string& name, double force) {
        bb::exp::RunRecord rec;
        rec.series["t"] = {0, 1e-3};
        rec.summary["F_R1_peak"] = force;
        rec.attrs_num["wall_time"] = 1;
        rec.attrs_num["particle_steps"] = 1;
        rec.attrs_str["end_reason"] = "test";
        fs::create_directories(dir / folder);
        bb::exp::write_results((dir / folder / (name + ".h5")).string(), bb::exp::find_case(name),
                               f, rec);
    };
    write("fast", "mono-d16-a25-baffle", 200);
    write("fast", "mono-d10-a35-baffle", 110);
    write("paper", "mono-d16-a25-baffle", 100);
    write("paper", "mono-d10-a35-baffle", 100);
    const auto bias =
        nz::paired_bias({(dir / "fast").string(), "fast"}, {(dir / "paper").string(), "paper"},
                        {"mono-d16-a25-baffle", "mono-d10-a35-baffle"});
    const nz::MetricBias* force = nullptr;
    for (const auto& b : bias)
        if (b.variant == "baffle" && b.metric == "F_R1_peak") force = &b;
    ASSERT_NE(force, nullptr) << "F_R1_peak not compared";
    ASSERT_TRUE(force->mean);
    EXPECT_EQ(force->mean->n, 2);
    EXPECT_NEAR(force->mean->mean, 0.55, 1e-12);
    fs::remove_all(dir);
}
