// `bafflebench report`: the comparison report a referee opens (reads files only).
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli/checks.hpp"
#include "io/error.hpp"
#include "report.hpp"
#include "results_file.hpp"

namespace bb {
namespace {
// After the report is written: results files under their final names that could not be used
// (unreadable, complete != 1, another format version, another case's file, a failed checksum)
// are printed one line each and make the command fail, so that a script never takes a report
// built around broken files for a good one. The report itself lists them too.
void fail_on_unusable_results(const std::string& results_dir, const report::Outcome& out) {
    std::string bad;
    int n = 0;
    for (const auto& spec : report::catalog()) {
        const report::CaseData c = report::read_case(results_dir, spec.name());
        if (c.state == "ok" || c.state == "missing" || c.state == "partial") continue;
        std::cout << "set aside " << results::path_for(results_dir, c.name) << ": " << c.state
                  << ": " << c.detail << "\n";
        ++n;
        if (n <= 3)
            bad += (bad.empty() ? "" : "; ") + c.name + " (" + c.state + ": " + c.detail + ")";
    }
    std::cout.flush();
    if (n)
        throw UserError("wrote " + out.index_html + ", but " + std::to_string(n) +
                        " results file(s) could not be used: " + bad + (n > 3 ? "; ..." : "") +
                        ": rerun those cases (bafflebench sweep) or remove the files");
}
// The output folder's lock, held while a report is written into it: two reports into one --out
// mixed one study's text with the other's figures. A second report is refused at once.
class OutLock {
  public:
    explicit OutLock(const std::string& out_dir) {
        std::filesystem::create_directories(out_dir);
        const std::string path = (std::filesystem::path(out_dir) / ".report.lock").string();
        fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
        if (fd_ < 0)
            throw UserError("cannot create the lock file " + path + ": " + std::strerror(errno));
        if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
            ::close(fd_);
            throw UserError("another report is being written into " + out_dir + " (lock " + path +
                            " is held): wait for it, or give this one another --out");
        }
    }
    ~OutLock() { ::close(fd_); }
    OutLock(const OutLock&) = delete;
    OutLock& operator=(const OutLock&) = delete;

  private:
    int fd_ = -1;
};
}  // namespace

void register_report_commands(CLI::App& app) {
    auto opt = std::make_shared<report::Options>();
    auto* cmd = app.add_subcommand(
        "report",
        "Compare results/*.h5 and the fit with the published tables and claims; writes "
        "index.html, report.md and diff.json, with the speed-against-accuracy trade study "
        "(never runs a simulation)");
    cmd->add_option("--results", opt->results_dir, "folder of <case>.h5 results")
        ->capture_default_str()
        ->check(bb::cli::folder(true));
    cmd->add_option("--out", opt->out_dir, "output folder")
        ->capture_default_str()
        ->check(bb::cli::folder(false));
    cmd->add_option("--reference-dir", opt->reference_dir,
                    "reference_tables/ folder (default: $BAFFLEBENCH_REFERENCE_DIR or the "
                    "source tree's)");
    cmd->add_option("--fit", opt->fit_file, "fit output (default <results>/fit.json)");
    cmd->add_option("--committed-tradeoff", opt->committed_tradeoff_dir,
                    "folder of committed trade-study copies <case>.json, read for the cases "
                    "<results>/tradeoff/<case>/tradeoff.json lacks (default: the source tree's "
                    "experiments/tradeoff)");
    cmd->add_flag("!--no-plots", opt->plots, "skip the matplotlib plots");
    cmd->callback([opt] {
        const OutLock lock(opt->out_dir);
        const report::Outcome out = report::run(*opt);
        for (const auto& l : out.summary_lines) std::cout << l << "\n";
        std::cout << "wrote " << out.index_html << ", " << out.report_md << ", " << out.diff_json
                  << "\n";
        std::cout.flush();
        fail_on_unusable_results(opt->results_dir, out);
    });
}
}  // namespace bb
