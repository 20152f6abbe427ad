// Ψe and Ψm per size under the two normalisations (psi_normalisation.hpp).
#include "psi_normalisation.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "paper.hpp"
#include "summary_stats.hpp"

namespace bb::report {

namespace {

const std::vector<std::pair<std::string, double>>& sizes() {
    static const std::vector<std::pair<std::string, double>> s = {
        {"d7", 7e-3},       {"d8", 8e-3},   {"d10", 10e-3},
        {"d12.5", 12.5e-3}, {"d14", 14e-3}, {"d16", 16e-3}};
    return s;
}

std::optional<double> mean(const std::vector<double>& v) {
    if (v.empty()) return std::nullopt;
    double s = 0;
    for (double x : v) s += x;
    return s / static_cast<double>(v.size());
}

std::string g3(std::optional<double> v) {
    if (!v || !std::isfinite(*v)) return "—";
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", *v);
    return b;
}

// Median over the sizes of a(row) / b(row) (both present, b > 0).
template <class A, class B>
std::optional<double> median_ratio(const std::vector<PsiSizeRow>& rows, A a, B b) {
    std::vector<double> r;
    for (const auto& x : rows) {
        const std::optional<double> num = a(x), den = b(x);
        if (num && den && *den > 0) r.push_back(*num / *den);
    }
    return quantile(std::move(r), 0.5);
}

}  // namespace

std::vector<PsiSizeRow> psi_by_size(const std::map<std::string, CaseData>& cases) {
    std::vector<PsiSizeRow> out;
    for (const auto& [size, d] : sizes()) {
        PsiSizeRow row;
        row.size = size;
        row.sb_over_delta = paper::kSlit / d;
        std::vector<double> e, ep, m, mp, fr;
        for (const char* slope : {"25", "30", "35", "40", "45"}) {
            const std::string name = "mono-" + size + "-a" + slope + "-baffle";
            auto take = [&](const char* metric, std::vector<double>& to) {
                const auto v = case_metric(metric, name, cases);
                if (v && std::isfinite(*v)) to.push_back(*v);
            };
            take("psi_e", e);
            take("psi_e_plane", ep);
            take("psi_m", m);
            take("psi_m_plane", mp);
            take("N_Fr", fr);
        }
        row.cases = static_cast<int>(e.size());
        row.psi_e = mean(e);
        row.psi_e_plane = mean(ep);
        row.psi_m = mean(m);
        row.psi_m_plane = mean(mp);
        row.froude = mean(fr);
        row.eq19 = paper::kPsiEA + paper::kPsiEB * row.sb_over_delta;
        if (row.froude)
            row.eq20 = (paper::kPsiMC + paper::kPsiMD * *row.froude) *
                       (1 + paper::kPsiMK * (row.sb_over_delta - paper::kPsiMX0));
        out.push_back(row);
    }
    return out;
}

std::string psi_summary(const std::vector<PsiSizeRow>& rows) {
    bool any = false;
    for (const auto& r : rows) any = any || r.psi_e.has_value();
    if (!any) return "";
    auto e = [](const PsiSizeRow& r) { return r.psi_e; };
    auto ep = [](const PsiSizeRow& r) { return r.psi_e_plane; };
    auto m = [](const PsiSizeRow& r) { return r.psi_m; };
    auto mp = [](const PsiSizeRow& r) { return r.psi_m_plane; };
    auto e19 = [](const PsiSizeRow& r) { return std::optional<double>(r.eq19); };
    auto e20 = [](const PsiSizeRow& r) { return r.eq20; };
    const auto pe = median_ratio(rows, ep, e), pm = median_ratio(rows, mp, m);
    const auto f19 = median_ratio(rows, e, e19), p19 = median_ratio(rows, ep, e19);
    const auto f20 = median_ratio(rows, m, e20), p20 = median_ratio(rows, mp, e20);
    return "Median over the sizes: the same-slab normalisation gives " + g3(pe) +
           "× the fit's Ψe and " + g3(pm) + "× its Ψm; against the published lines Ψe is " +
           g3(f19) + " (fit's) or " + g3(p19) + " (same slab) of Eq. 19 and Ψm " + g3(f20) +
           " or " + g3(p20) +
           " of Eq. 20. The normalisation, which the paper does not state, moves the ratios by "
           "that factor; the rest of the gap is not explained by it.";
}

std::string psi_markdown(const std::vector<PsiSizeRow>& rows) {
    std::ostringstream md;
    md << "Slope means per size of the baffle cases' slit ratios: `psi_e`, `psi_m` (what the fit "
          "uses: the time-mean slit flux over ρ_f u_f^n h_f of the free flow's maxima) and "
          "`psi_e_plane`, `psi_m_plane` (over the free twin's flux through the same slab in the "
          "same window), beside Eq. 19 and Eq. 20 at the mean N_Fr.\n\n"
       << "| size | S_B/δ | cases | Ψe (fit) | Ψe (same slab) | Eq. 19 | Ψm (fit) | Ψm (same slab) "
          "| Eq. 20 | mean N_Fr |\n|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& r : rows)
        md << "| " << r.size << " | " << g3(r.sb_over_delta) << " | " << r.cases << " | "
           << g3(r.psi_e) << " | " << g3(r.psi_e_plane) << " | " << g3(r.eq19) << " | "
           << g3(r.psi_m) << " | " << g3(r.psi_m_plane) << " | " << g3(r.eq20) << " | "
           << g3(r.froude) << " |\n";
    const std::string s = psi_summary(rows);
    if (!s.empty()) md << "\n" << s << "\n";
    return md.str();
}

std::string psi_html(const std::vector<PsiSizeRow>& rows) {
    std::ostringstream h;
    h << "<p>Slope means per size of the baffle cases' slit ratios: <code>psi_e</code>, "
         "<code>psi_m</code> (what the fit uses: the time-mean slit flux over ρ<sub>f</sub> "
         "u<sub>f</sub><sup>n</sup> h<sub>f</sub> of the free flow's maxima) and "
         "<code>psi_e_plane</code>, <code>psi_m_plane</code> (over the free twin's flux through "
         "the same slab in the same window), beside Eq. 19 and Eq. 20 at the mean N<sub>Fr</sub>."
         "</p>\n<table><tr><th>size</th><th>S<sub>B</sub>/δ</th><th>cases</th><th>Ψe (fit)</th>"
         "<th>Ψe (same slab)</th><th>Eq. 19</th><th>Ψm (fit)</th><th>Ψm (same slab)</th>"
         "<th>Eq. 20</th><th>mean N<sub>Fr</sub></th></tr>\n";
    for (const auto& r : rows)
        h << "<tr><td>" << r.size << "</td><td>" << g3(r.sb_over_delta) << "</td><td>" << r.cases
          << "</td><td>" << g3(r.psi_e) << "</td><td>" << g3(r.psi_e_plane) << "</td><td>"
          << g3(r.eq19) << "</td><td>" << g3(r.psi_m) << "</td><td>" << g3(r.psi_m_plane)
          << "</td><td>" << g3(r.eq20) << "</td><td>" << g3(r.froude) << "</td></tr>\n";
    h << "</table>\n";
    const std::string s = psi_summary(rows);
    if (!s.empty()) h << "<p>" << html_escape(s) << "</p>\n";
    return h.str();
}

json::Value psi_json(const std::vector<PsiSizeRow>& rows) {
    auto o = [](std::optional<double> v) -> json::Value {
        return v && std::isfinite(*v) ? json::Value(*v) : json::Value(nullptr);
    };
    json::Array a;
    for (const auto& r : rows)
        a.push_back(json::Object{{"size", r.size},
                                 {"sb_over_delta", r.sb_over_delta},
                                 {"cases", r.cases},
                                 {"psi_e", o(r.psi_e)},
                                 {"psi_e_plane", o(r.psi_e_plane)},
                                 {"eq19", r.eq19},
                                 {"psi_m", o(r.psi_m)},
                                 {"psi_m_plane", o(r.psi_m_plane)},
                                 {"eq20", o(r.eq20)},
                                 {"mean_N_Fr", o(r.froude)}});
    return json::Object{{"by_size", a}, {"summary", psi_summary(rows)}};
}

}  // namespace bb::report
