// `model` and `fit` options (issue 28, items 11 and 14). `model` options that are not numbers: an
// empty --kappa-f or --gamma-r was read as 0 and evaluated; every number option now refuses what is
// not a finite number.
#include <gtest/gtest.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>

#include "io/h5.hpp"

namespace bb {
void register_fitting_commands(CLI::App& app);
}

namespace {
std::string model_cli(const std::vector<std::string>& args) {
    CLI::App app;
    bb::register_fitting_commands(app);
    std::vector<std::string> argv(args.rbegin(), args.rend());  // CLI11 takes them reversed
    testing::internal::CaptureStdout();
    std::string err;
    try {
        app.parse(argv);
    } catch (const std::exception& e) {
        err = e.what();
    }
    testing::internal::GetCapturedStdout();
    return err;
}
}  // namespace

TEST(ModelCli, AnEmptyOrNonFiniteNumberIsRefused) {
    const std::vector<std::string> base = {"model", "--diameter-mm", "10", "--froude", "5"};
    EXPECT_EQ(model_cli(base), "");
    for (const char* opt : {"--kappa-f", "--gamma-r", "--kappa-o", "--slit-mm"})
        for (const char* bad : {"", "nan", "inf", "1e400", "x"}) {
            SCOPED_TRACE(std::string(opt) + " '" + bad + "'");
            auto args = base;
            args.insert(args.end(), {opt, bad});
            const std::string m = model_cli(args);
            EXPECT_NE(m.find("not a finite number"), std::string::npos) << "'" << m << "'";
        }
}

// Issue 28, item 14: `fit --json <a result>.h5` overwrote the result with JSON. A --json that
// names an HDF5 file is refused and the file kept.
TEST(ModelCli, FitJsonOverAResultsFileIsRefused) {
    const auto dir =
        std::filesystem::temp_directory_path() / ("bb_fit_json_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    const auto h5 = dir / "mono-d10-a35-free.h5";
    {
        bb::h5::File f = bb::h5::File::create(h5.string());
        f.attr("complete", 1LL);
    }
    const auto size = std::filesystem::file_size(h5);
    const std::string m = model_cli({"fit", "--source", "published", "--json", h5.string()});
    EXPECT_NE(m.find("is an HDF5 file"), std::string::npos) << "'" << m << "'";
    EXPECT_EQ(std::filesystem::file_size(h5), size);
    std::filesystem::remove_all(dir);
}
