#pragma once
// "Ψ by normalisation": the slit ratios Ψe and Ψm of Eqs. 19 and 20 per particle size, as the
// registry defines them for the fit (psi_e, psi_m: the slit flux over rho_f u_f^n h_f of the free
// flow's maxima) and over the free twin's flux through the same slab in the same window
// (psi_e_plane, psi_m_plane), beside the published lines. The paper does not say how it
// normalised; this section shows how much that choice moves the coefficients the fit compares.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "io/json.hpp"
#include "report.hpp"

namespace bb::report {

struct PsiSizeRow {
    std::string size;  // "d7", ..., "d16" (monodisperse)
    double sb_over_delta = 0;
    int cases = 0;  // slopes with a value of psi_e
    // Means over the slopes of the size (absent without any value).
    std::optional<double> psi_e, psi_e_plane, psi_m, psi_m_plane, froude;
    double eq19 = 0;             // a + b S_B/δ with the published coefficients
    std::optional<double> eq20;  // (c + d N̄_Fr)[1 + k (S_B/δ − x0)] at the mean N_Fr
};

std::vector<PsiSizeRow> psi_by_size(const std::map<std::string, CaseData>& cases);
// One sentence: the ratio of the plane normalisation to the fit's, and of either to the
// published lines, over the sizes with values; empty without any.
std::string psi_summary(const std::vector<PsiSizeRow>& rows);
std::string psi_markdown(const std::vector<PsiSizeRow>& rows);
std::string psi_html(const std::vector<PsiSizeRow>& rows);
json::Value psi_json(const std::vector<PsiSizeRow>& rows);

}  // namespace bb::report
