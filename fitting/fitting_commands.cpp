// Subcommands of the fitting stage: `model` (evaluate the jet model once) and `fit` (refit its
// empirical coefficients).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include "cli/checks.hpp"
#include "fit_file.hpp"
#include "fits.hpp"
#include "io/error.hpp"
#include "io/json.hpp"
#include "jet_model.hpp"
#include "reference_tables.hpp"
#include "refit.hpp"
#include "results_fit.hpp"

namespace bb {

namespace {

struct ModelArgs {
    double diameter_mm = 0.0;
    double froude = 0.0;
    double slit_mm = 70.0;
    double opening_ratio = 0.7;
    double kappa_f = 1.0;
    double kappa_o = 2.5;
    double gamma_r = 0.0;
    std::string alpha0 = "eq21";
    bool json = false;
};

std::optional<double> parse_alpha0(const std::string& s) {
    if (s == "eq21") return std::nullopt;
    size_t used = 0;
    double v = 0.0;
    try {
        v = std::stod(s, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used == 0 || used != s.size() || !std::isfinite(v))
        throw UserError("--alpha0 must be a number or 'eq21' (got '" + s + "')");
    return v;
}

void run_model(const ModelArgs& a) {
    jet::Inputs in;
    in.diameter_mm = a.diameter_mm;
    in.froude = a.froude;
    if (!std::isfinite(a.diameter_mm) || a.diameter_mm <= 0.0)
        throw UserError("--diameter-mm must be > 0");
    if (!std::isfinite(a.froude) || a.froude <= 0.0) throw UserError("--froude must be > 0");
    if (!std::isfinite(a.slit_mm) || a.slit_mm <= 0.0) throw UserError("--slit-mm must be > 0");
    in.constants.slit_m = a.slit_mm * 1e-3;
    in.constants.opening_ratio = a.opening_ratio;
    in.constants.kappa_f = a.kappa_f;
    in.constants.kappa_o = a.kappa_o;
    in.constants.gamma_r = a.gamma_r;
    in.alpha0 = parse_alpha0(a.alpha0);
    const jet::Prediction p = jet::predict(in);
    if (a.json) {
        json::Object o;
        o["diameter_mm"] = a.diameter_mm;
        o["froude"] = a.froude;
        o["slit_mm"] = a.slit_mm;
        o["opening_ratio"] = a.opening_ratio;
        o["kappa_f"] = a.kappa_f;
        o["kappa_o"] = a.kappa_o;
        o["gamma_r"] = a.gamma_r;
        o["alpha0"] = p.alpha0;
        o["alpha0_source"] = p.alpha0_from_eq21 ? "eq21" : "given";
        o["sb_over_delta"] = p.sb_over_delta;
        o["psi_e"] = p.psi_e;
        o["psi_m"] = p.psi_m;
        o["psi_u"] = p.psi_u;
        o["runup_ratio"] = p.runup_ratio;
        o["alpha_dyn"] = p.alpha_dyn;
        std::cout << json::dump(o) << "\n";
        return;
    }
    std::printf("jet model, delta = %g mm, N_Fr = %g\n", a.diameter_mm, a.froude);
    std::printf(
        "  inputs: S_B = %g mm (S_B/delta = %.4g), B = %g, kappa_f = %g, kappa_o = %g, "
        "gamma_r = %g, alpha_0 = %.4f (%s)\n",
        a.slit_mm, p.sb_over_delta, a.opening_ratio, a.kappa_f, a.kappa_o, a.gamma_r, p.alpha0,
        p.alpha0_from_eq21 ? "Eq. 21" : "given");
    std::printf("  psi_e     = %.4f   (Eq. 19)\n", p.psi_e);
    std::printf("  psi_m     = %.4f   (Eq. 20)\n", p.psi_m);
    std::printf("  psi_u     = %.4f   (psi_e/psi_m)\n", p.psi_u);
    std::printf("  h_r/h_f   = %.4f   (Eq. 18)\n", p.runup_ratio);
    std::printf("  alpha_dyn = %.4f   (Eq. 9)\n", p.alpha_dyn);
}

struct FitArgs {
    std::string source = "published";
    std::string json_file;
    double phi_f = 0.5;
    std::string reference_dir;
    std::string results_dir = "results";
};

// `fit --json <a result>.h5` overwrote the result with JSON: a --json naming an HDF5 file (its
// signature) is refused.
void check_json_target(const std::string& path) {
    if (path.empty()) return;
    std::ifstream f(path, std::ios::binary);
    char sig[8] = {};
    if (f.read(sig, sizeof sig) && std::string(sig, 8) == std::string("\x89HDF\r\n\x1a\n", 8))
        throw UserError("--json " + path +
                        " is an HDF5 file (a results file?): give the fit's own file, e.g. "
                        "fit.json");
}

void run_fit(const FitArgs& a) {
    check_json_target(a.json_file);
    if (a.source == "results") {
        // Our DEM results: phi_f is measured per case, so --phi-f does not apply.
        fit::ResultsFitOptions opt;
        opt.results_dir = a.results_dir;
        const fit::ResultsFit r = fit::fit_results(fit::load_results(a.results_dir), opt);
        std::cout << fit::to_text(r);
        if (!a.json_file.empty()) {
            json::write_file(a.json_file, fit::to_json(r));
            std::cout << "\nwrote " << a.json_file << "\n";
        }
        return;
    }
    if (a.source != "published")
        throw UserError("--source must be 'published' or 'results' (got '" + a.source + "')");
    fit::RefitOptions opt;
    opt.source = a.source;
    opt.phi_f = a.phi_f;
    if (!std::isfinite(a.phi_f) || a.phi_f <= 0.0 || a.phi_f > 1.0)
        throw UserError("--phi-f must be in (0, 1]");
    const std::vector<fit::ImpactCase> cases =
        fit::published_cases(ref::reference_dir(a.reference_dir), a.phi_f);
    const fit::Refit r = fit::refit(cases, opt);
    std::cout << fit::to_text(r);
    if (!a.json_file.empty()) {
        std::vector<std::string> used;
        for (const auto& c : cases) used.push_back(c.label);
        json::write_file(a.json_file, fit::with_header(fit::to_json(r), "published", used));
        std::cout << "\nwrote " << a.json_file << "\n";
    }
}

}  // namespace

void register_fitting_commands(CLI::App& app) {
    auto margs = std::make_shared<ModelArgs>();
    CLI::App* m = app.add_subcommand(
        "model",
        "Evaluate the jet impact model once (Eqs. 9, 18-21 of the paper): prints psi_e (Eq. 19), "
        "psi_m (Eq. 20), psi_u = psi_e/psi_m, the run-up ratio h_r/h_f (Eq. 18) and the "
        "normalised force alpha_dyn (Eq. 9) for one particle diameter and Froude number.");
    m->add_option("--diameter-mm", margs->diameter_mm, "particle diameter delta [mm]")
        ->required()
        ->check(bb::cli::finite_number());
    m->add_option("--froude", margs->froude, "Froude number N_Fr of the incoming flow")
        ->required()
        ->check(bb::cli::finite_number());
    m->add_option("--slit-mm", margs->slit_mm, "slit width S_B [mm]")
        ->capture_default_str()
        ->check(bb::cli::finite_number());
    m->add_option("--opening-ratio", margs->opening_ratio, "opening ratio B = sum S_B / W_F")
        ->capture_default_str()
        ->check(bb::cli::finite_number());
    m->add_option("--kappa-f", margs->kappa_f, "longitudinal stress coefficient, incoming flow")
        ->capture_default_str()
        ->check(bb::cli::finite_number());
    m->add_option("--kappa-o", margs->kappa_o, "longitudinal stress coefficient, outflow")
        ->capture_default_str()
        ->check(bb::cli::finite_number());
    m->add_option("--gamma-r", margs->gamma_r, "run-up correction gamma_r in Eq. 9")
        ->capture_default_str()
        ->check(bb::cli::finite_number());
    m->add_option("--alpha0", margs->alpha0,
                  "alpha_0 in Eq. 9: a number, or 'eq21' (9.3 N_Fr^-1.9)")
        ->capture_default_str();
    m->add_flag("--json", margs->json, "print one JSON object instead of text");
    m->callback([margs] { run_model(*margs); });

    auto fargs = std::make_shared<FitArgs>();
    CLI::App* f = app.add_subcommand(
        "fit",
        "Refit the empirical coefficients of the jet model with Ceres: the psi_e line (Eq. 19) "
        "(published: so that Eq. 18 matches the R1 run-up; results: from the slit energy-flux "
        "ratios), psi_m (Eq. 20, results only) and alpha_0 = p N_Fr^q (Eq. 21) from the R1 peak "
        "forces; prints coefficients with standard errors beside the published ones and per-case "
        "residuals.");
    f->add_option("--source", fargs->source,
                  "where the cases come from: 'published' (Tables 3, 6, 7) or 'results' (our DEM "
                  "runs, results/*.h5)")
        ->check(CLI::IsMember({"published", "results"}))
        ->capture_default_str();
    f->add_option("--json", fargs->json_file, "also write the fit as JSON to this file");
    f->add_option("--phi-f", fargs->phi_f,
                  "free-flow volume fraction assumed for the published data (rho_f = phi_f "
                  "rho_s); --source results uses each free-flow twin's measured phi_f")
        ->capture_default_str();
    f->add_option("--results", fargs->results_dir,
                  "folder of results/<case>.h5 files for --source results")
        ->capture_default_str();
    f->add_option("--reference-dir", fargs->reference_dir,
                  "folder of the published-table CSVs (default: the source tree's "
                  "reference_tables/)");
    f->callback([fargs] { run_fit(*fargs); });
}

}  // namespace bb
