// The error budget's rule (experiments/budget/README.md) on hand-made summaries: an offset an
// alternative removes is explained, one it halves is partly explained, one no alternative moves
// is not, one inside the noise agrees; a single seed explains nothing; an effect the same in two
// cases is stable.
#include <gtest/gtest.h>

#include <cmath>

#include "budget.hpp"
#include "noise.hpp"
#include "reference_tables.hpp"

using namespace bb;
using namespace bb::report;

namespace {

constexpr double kUf = 3.78;   // Table 3, 10 mm at 35°: u_f,max (m/s)
constexpr double kHf = 0.050;  // h_f,max (m)

noise::Model model(double sigma_u, double sigma_h) {
    noise::Model m;
    m.profile = "quick";
    noise::MetricNoise u;
    u.variant = "free";
    u.metric = "u_f_max";
    u.pooled.sigma = sigma_u;
    noise::MetricNoise h = u;
    h.metric = "h_f_max";
    h.pooled.sigma = sigma_h;
    m.metrics = {u, h};
    return m;
}

// One seed of mono-d10-a35: the free run's u_f,max and h_f,max by default and under
// m1_side=downstream (the baffle run holds nothing the cells below read).
budget::Summaries seed(const std::string& stem, double u_def, double u_down, double h_def,
                       double h_down) {
    budget::Summaries s;
    s[stem + "-free"][""] = {{"u_f_max", u_def}, {"h_f_max", h_def}};
    s[stem + "-free"]["m1_side=downstream"] = {{"u_f_max", u_down}, {"h_f_max", h_down}};
    s[stem + "-baffle"][""] = {};
    return s;
}

const budget::Cell* cell(const budget::Budget& b, const std::string& stem, const std::string& src,
                         const std::string& q) {
    for (const auto& c : b.cells)
        if (c.stem == stem && c.source == src && c.quantity == q) return &c;
    return nullptr;
}

}  // namespace

TEST(Budget, ExplainedPartlyNotAndAgrees) {
    // u_f: +10 % and +11 % by default, about +0 % downstream: the paired effects -10 %, -10.5 %
    // have a t-interval (1 dof) of -10.25 ± 12.71 × 0.25 % that excludes 0, and leave +0.25 %,
    // inside s_o = sqrt(1 %²/2 + 1 %² + (0.01/√12/3.78)²) = 1.23 %: explained.
    // h_f: +40 % by default, +20 % downstream (σ 2 %): the effect -20 % leaves +20 %, z ≈ 8:
    // partly explained.
    const auto s1 = seed("mono-d10-a35", 1.10 * kUf, 1.00 * kUf, 1.40 * kHf, 1.20 * kHf);
    const auto s2 = seed("mono-d10-a35", 1.11 * kUf, 1.005 * kUf, 1.40 * kHf, 1.20 * kHf);
    const budget::Budget b = budget::judge({s1, s2}, {"seed1", "seed2"}, {"mono-d10-a35"},
                                           ref::reference_dir(), model(0.01, 0.02), {});
    const budget::Cell* u = cell(b, "mono-d10-a35", "Table 3", "u_f_max");
    ASSERT_NE(u, nullptr);
    EXPECT_NEAR(u->offset, 0.105, 1e-12);
    EXPECT_NEAR(u->s_offset, std::sqrt(0.5e-4 + 1e-4 + std::pow(0.01 / std::sqrt(12.0) / kUf, 2)),
                1e-12);
    EXPECT_EQ(u->verdict, budget::verdict::kExplained);
    EXPECT_EQ(u->by, "m1_side=downstream");
    const budget::Cell* h = cell(b, "mono-d10-a35", "Table 3", "h_f_max");
    ASSERT_NE(h, nullptr);
    EXPECT_EQ(h->verdict, budget::verdict::kPartly);
    ASSERT_TRUE(h->left);
    EXPECT_NEAR(*h->left, 0.20, 1e-9);

    // The same offsets with an alternative that moves them the wrong way: not explained; and
    // an offset inside the noise agrees whatever the alternatives do.
    const auto w1 = seed("mono-d10-a35", 1.10 * kUf, 1.20 * kUf, 1.01 * kHf, 1.30 * kHf);
    const auto w2 = seed("mono-d10-a35", 1.11 * kUf, 1.21 * kUf, 1.00 * kHf, 1.30 * kHf);
    const budget::Budget bw = budget::judge({w1, w2}, {"seed1", "seed2"}, {"mono-d10-a35"},
                                            ref::reference_dir(), model(0.01, 0.02), {});
    EXPECT_EQ(cell(bw, "mono-d10-a35", "Table 3", "u_f_max")->verdict, budget::verdict::kNot);
    EXPECT_EQ(cell(bw, "mono-d10-a35", "Table 3", "h_f_max")->verdict, budget::verdict::kAgrees);

    // One seed: the effect has no interval and explains nothing.
    const budget::Budget one = budget::judge({s1}, {"seed1"}, {"mono-d10-a35"},
                                             ref::reference_dir(), model(0.01, 0.02), {});
    EXPECT_EQ(cell(one, "mono-d10-a35", "Table 3", "u_f_max")->verdict, budget::verdict::kNot);
}

TEST(Budget, AnEffectTheSameInTwoCasesIsStable) {
    // 10 mm 35° and 16 mm 35° (Table 3: 3.78 and 3.70 m/s): m1_side=downstream takes about 10 %
    // off u_f in both, resolved in both: stable; h_f moves +20 % in one and -20 % in the other.
    auto both = [](double k) {
        auto s = seed("mono-d10-a35", 1.10 * kUf, 1.00 * kUf, 1.0 * kHf, 1.2 * kHf);
        const auto t =
            seed("mono-d16-a35", (1.10 + k) * 3.70, (1.00 + k) * 3.70, 0.057, 0.8 * 0.057);
        s.insert(t.begin(), t.end());
        return s;
    };
    const auto s1 = both(0.0), s2 = both(0.005);
    const budget::Budget b =
        budget::judge({s1, s2}, {"seed1", "seed2"}, {"mono-d10-a35", "mono-d16-a35"},
                      ref::reference_dir(), model(0.01, 0.02), {});
    bool saw_u = false, saw_h = false;
    for (const auto& st : b.stability) {
        if (st.label != "m1_side=downstream" || st.source != "Table 3") continue;
        if (st.quantity == "u_f_max") {
            saw_u = true;
            EXPECT_EQ(st.effects.size(), 2u);
            EXPECT_TRUE(st.stable);
        }
        if (st.quantity == "h_f_max") {
            saw_h = true;
            EXPECT_FALSE(st.stable);
        }
    }
    EXPECT_TRUE(saw_u);
    EXPECT_TRUE(saw_h);
}

// The report's section lists the cells that do not agree, with what explains them, and counts
// the others.
TEST(Budget, TheReportSectionListsWhatDoesNotAgree) {
    const auto s1 = seed("mono-d10-a35", 1.10 * kUf, 1.00 * kUf, 1.01 * kHf, 1.01 * kHf);
    const auto s2 = seed("mono-d10-a35", 1.11 * kUf, 1.005 * kUf, 1.00 * kHf, 1.00 * kHf);
    const budget::Budget b = budget::judge({s1, s2}, {"seed1", "seed2"}, {"mono-d10-a35"},
                                           ref::reference_dir(), model(0.01, 0.02), {});
    const std::string md = budget::markdown_of(budget::to_json(b), "budget.json");
    EXPECT_NE(md.find("| mono-d10-a35-free | Table 3 u_f_max | +10.5 % ± 2.5 % | explained | by "
                      "m1_side=downstream"),
              std::string::npos)
        << md;
    EXPECT_EQ(md.find("Table 3 h_f_max"), std::string::npos) << md;  // it agrees
    EXPECT_NE(md.find("- agrees: "), std::string::npos) << md;
    const std::string html = budget::html_of(budget::to_json(b), "budget.json");
    EXPECT_NE(html.find("<td>explained</td>"), std::string::npos) << html;
}

// The fidelity effect of a cell reads the bias of its own variant: Table 3's u_f is a free-flow
// cell, so the free runs' bias (+10 %: moving to fast changes ours by -0.10/1.10 of it), not the
// baffle runs' bias of the same metric name (-50 %).
TEST(Budget, AFreeFlowCellReadsTheFreeRunsBias) {
    const auto s1 = seed("mono-d10-a35", 1.10 * kUf, 1.00 * kUf, 1.0 * kHf, 1.0 * kHf);
    const auto s2 = seed("mono-d10-a35", 1.11 * kUf, 1.005 * kUf, 1.0 * kHf, 1.0 * kHf);
    auto bias_of = [](const std::string& variant, double b) {
        noise::MetricBias m;
        m.variant = variant;
        m.metric = "u_f_max";
        noise::MeanInterval mi;
        mi.n = 8;
        mi.mean = b;
        mi.low = b - 0.01;
        mi.high = b + 0.01;
        m.mean = mi;
        return m;
    };
    budget::Bias bias;
    bias[{"free", "u_f_max"}] = bias_of("free", 0.10);
    bias[{"baffle", "u_f_max"}] = bias_of("baffle", -0.50);
    const budget::Budget b = budget::judge({s1, s2}, {"seed1", "seed2"}, {"mono-d10-a35"},
                                           ref::reference_dir(), model(0.01, 0.02), bias);
    const budget::Cell* u = cell(b, "mono-d10-a35", "Table 3", "u_f_max");
    ASSERT_NE(u, nullptr);
    const budget::Effect* fid = nullptr;
    for (const auto& e : u->effects)
        if (e.label == "fidelity (fast)") fid = &e;
    ASSERT_NE(fid, nullptr);
    ASSERT_TRUE(fid->mean);
    EXPECT_NEAR(fid->mean->mean, -0.10 / 1.10 * 1.105, 1e-9);
}
