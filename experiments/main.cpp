// bafflebench: one program, one subcommand per stage of the data path
// (experiments -> engine -> results/*.h5 -> fitting -> reports).
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "io/error.hpp"
#include "process.hpp"

namespace bb {
void register_engine_commands(CLI::App& app);      // engine/cli: scene, bench
void register_experiment_commands(CLI::App& app);  // experiments: list, run, sweep, tradeoff
void register_fitting_commands(CLI::App& app);     // fitting: model, fit
void register_report_commands(CLI::App& app);      // reports: report
}  // namespace bb

int main(int argc, char** argv) {
    // First, before any thread exists: SIGINT/SIGTERM stop children, delete partial files, flush
    // output and exit with 128 + the signal.
    bb::exp::install_signal_handling();
    CLI::App app{
        "bafflebench: re-runs the DEM study of dry granular flows hitting baffle arrays "
        "(Zhang & Huang), re-fits its jet impact model and reports where the reproduction agrees "
        "with the paper."};
    app.require_subcommand(1);
    app.fallthrough(false);
    bb::register_engine_commands(app);
    bb::register_experiment_commands(app);
    bb::register_fitting_commands(app);
    bb::register_report_commands(app);
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return app.exit(e);
        std::cerr << "bafflebench: " << e.what() << " (try --help)\n";
        return 2;
    } catch (const bb::UserError& e) {
        std::cerr << "bafflebench: error: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "bafflebench: internal error: " << e.what() << "\n";
        return 3;
    }
    return 0;
}
