#pragma once
// `bafflebench fit --source results`: the empirical coefficients of Eqs. 19-21 refitted from our
// own DEM results (results/<case>.h5, read through the typed reader of results_file.hpp), through
// the same fit_psi_e / fit_psi_m / fit_alpha0 as the published fit. Every measured quantity is a
// metric of the registry (bafflebench metrics), the same one the report shows:
//  - psi_e (Eq. 19) and psi_m (Eq. 20): the pair metrics psi_e, psi_m of each baffle case with a
//    free twin (slit fluxes over the twin's incoming fluxes, rho_f = phi_f_max rho_s), against
//    S_B/delta (delta: the catalog's mass-weighted mean diameter, Table 2 for mixtures) and the
//    twin's N_Fr.
//  - alpha_0 (Eq. 21, Fig. 14): every mono baffle case with a free twin: alpha0_error =
//    alpha_dyn_R1 (the registry's measured alpha_dyn) - Eq. 9 with alpha_0 = 0 (psi_m from Eq. 20
//    as published with the twin's N_Fr); fitted as p N_Fr^q.
// A baffle case without its free twin gives no point (each quantity is relative to the free
// flow). A file counts only under its own case's name (a renamed or copied file is skipped, so
// no case counts twice), and an edited file is skipped; each skip says why. A fit with too few
// points is not an error: it is reported as "insufficient data" with its points, and the other fits
// still run.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fits.hpp"
#include "io/json.hpp"
#include "jet_model.hpp"
#include "results_file.hpp"

namespace bb::fit {

// The registry metrics of one usable results file that the fits print (NaN where absent or not
// applicable); `file` answers any other metric.
struct ResultCase {
    std::string file;     // path as read
    std::string name;     // the case
    std::string family;   // mono | bi
    std::string psd;      // PSD1..PSD6 for bi
    std::string variant;  // baffle | free
    double diameter_mm = 0, slope_deg = 0;
    double u_f_max = 0, h_f_max = 0, phi_f_max = 0, phi_f_at_max = 0, froude = 0;
    double force_r1 = 0, force_r2 = 0, runup_r1 = 0;
    double psi_e = 0, psi_m = 0;  // the paper's Psi_e, Psi_m (pair metrics; NaN without a twin)
    std::shared_ptr<const results::File> data;
};

struct ResultsScan {
    std::vector<ResultCase> cases;     // complete files, sorted by file name
    std::vector<std::string> skipped;  // "file: reason" for every *.h5 / *.h5.part not used
};

// Reads every <dir>/*.h5 through the typed reader; partial, incomplete, old-format, edited files
// and files under another name than their case's (renamed or copied) are listed in `skipped`.
// Throws bb::UserError if dir is missing or holds no usable file.
ResultsScan load_results(const std::string& dir);

// One of the three fits: fitted, or not (too few points, or degenerate data), with its points.
struct FitOutcome {
    std::optional<FitResult> result;
    std::string status;  // "fitted", "insufficient data", "degenerate data"
    std::string reason;  // e.g. "not enough points (n = 1; needs >= 3)", or the fit's message
    int needed = 0;      // minimum number of points
};

struct ResultsCaseDerived {
    int baffle = -1;  // index into ResultsScan::cases
    int twin = -1;    // the free-flow twin, or -1
    double delta_mm = 0, sb_over_delta = 0;
    double froude = 0;        // the twin's N_Fr (NaN without a twin)
    std::string froude_from;  // "free twin" or "" (no twin)
    double u_f = 0, h_f = 0, phi_f = 0;
    std::string phi_f_from;  // "phi_f_max" (the registry's one choice) or ""
    // h_r/h_f: measured (runup_ratio_R1: runup_R1_max over the twin's h_f_max), and Eq. 18 with
    // published Eqs. 19/20, with our fitted ones where fitted, and with the measured psi.
    double runup_meas = 0, runup_eq18_published = 0, runup_eq18_refit = 0, runup_eq18_measured = 0;
    std::string h_f_from;
    // alpha_dyn (NaN unless a mono case with a twin)
    double psi_m_eq20 = 0, alpha_meas = 0, alpha_no_alpha0 = 0, alpha0_err = 0;
    double alpha_model_published = 0, alpha_model_refit = 0;
    bool psi_e_point = false, psi_m_point = false, alpha0_point = false;
};

struct ResultsFitOptions {
    std::string results_dir = "results";
    jet::Constants constants{};
    jet::Coefficients published{};
};

struct ResultsFit {
    ResultsFitOptions options;
    ResultsScan scan;
    std::vector<ResultsCaseDerived> derived;  // one per baffle case
    std::vector<PsiEPoint> psi_e_points;
    std::vector<PsiMPoint> psi_m_points;
    std::vector<Alpha0Point> alpha0_points;
    std::vector<std::string> psi_e_labels, psi_m_labels, alpha0_labels;
    FitOutcome psi_e, psi_m, alpha0;
    std::vector<std::string> notes;  // per-case remarks (missing twin, NaN summary values, ...)
};

ResultsFit fit_results(ResultsScan scan, const ResultsFitOptions& opt);

// The cases that gave a point, with their free twins.
std::vector<std::string> cases_used(const ResultsFit& r);
// The typed fit.json (fit_file.hpp): same shape as to_json(const Refit&) plus "cases"; a fit
// without enough points is {"status": "insufficient data", "reason", "points": [...]}.
json::Value to_json(const ResultsFit& r);
std::string to_text(const ResultsFit& r);

}  // namespace bb::fit
