// `model` options that are not numbers (issue 28, item 11): an empty --kappa-f or --gamma-r was
// read as 0 and evaluated; every number option now refuses what is not a finite number.
#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <string>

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
