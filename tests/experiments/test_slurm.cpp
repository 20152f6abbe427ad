// Slurm scale-out: the generated job-array and finish scripts, and their submission through a
// fake sbatch placed first on PATH.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "io/error.hpp"
#include "slurm.hpp"

using namespace bb;
using namespace bb::exp;
namespace fs = std::filesystem;

namespace {

fs::path fresh(const std::string& name) {
    const fs::path p = fs::path(BB_BINARY_DIR) / "test_tmp" / "slurm" / name;
    fs::remove_all(p);
    fs::create_directories(p);
    return fs::absolute(p);
}

std::string slurp(const fs::path& p) {
    std::ifstream f(p);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

std::vector<std::string> lines(const fs::path& p) {
    std::vector<std::string> v;
    std::ifstream f(p);
    for (std::string l; std::getline(f, l);) v.push_back(l);
    return v;
}

void write_exe(const fs::path& p, const std::string& text) {
    std::ofstream(p) << text;
    fs::permissions(p, fs::perms::owner_all, fs::perm_options::add);
}

int sh(const std::string& cmd) {
    const int st = std::system(cmd.c_str());
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

// Puts a directory first on PATH (or replaces PATH) for the scope.
struct PathGuard {
    std::string saved;
    bool had;
    PathGuard(const fs::path& dir, bool replace) {
        const char* p = std::getenv("PATH");
        had = p != nullptr;
        saved = p ? p : "";
        const std::string v = replace ? dir.string() : dir.string() + ":" + saved;
        setenv("PATH", v.c_str(), 1);
    }
    ~PathGuard() {
        if (had)
            setenv("PATH", saved.c_str(), 1);
        else
            unsetenv("PATH");
    }
};

// A fake bafflebench that records its thread count and arguments, one call a line.
fs::path fake_bafflebench(const fs::path& dir) {
    const fs::path exe = dir / "fake_bafflebench";
    write_exe(exe,
              "#!/bin/bash\n"
              "rec=\"$(dirname \"$0\")/calls.txt\"\n"
              "line=\"OMP=${OMP_NUM_THREADS:-unset}\"\n"
              "for a in \"$@\"; do line=\"$line [$a]\"; done\n"
              "echo \"$line\" >> \"$rec\"\n");
    return exe;
}

// submit_slurm with the fake sbatch of `bin` first on PATH.
std::string submit_on_path(const fs::path& bin, const SlurmPlan& p) {
    PathGuard g(bin, false);
    return submit_slurm(p);
}

const std::vector<std::string> kCases = {"mono-d10-a35-free", "mono-d10-a35-baffle",
                                         "bi-psd2-a25-free"};

}  // namespace

TEST(Slurm, ScriptsPassBashSyntaxCheckAndCarryTheArrayRange) {
    const fs::path d = fresh("syntax");
    const SlurmPlan p =
        write_slurm_scripts(kCases, "/opt/bb/bafflebench", "quick", (d / "results").string(),
                            (d / "cache").string(), 4, "short", "02:00:00");
    EXPECT_EQ(p.dir, (d / "results" / "slurm").string());
    EXPECT_EQ(p.cases, kCases);
    EXPECT_EQ(lines(fs::path(p.dir) / "cases.txt"), kCases);
    EXPECT_EQ(sh("bash -n '" + p.array_script + "'"), 0);
    EXPECT_EQ(sh("bash -n '" + p.finish_script + "'"), 0);

    const std::string a = slurp(p.array_script);
    EXPECT_NE(a.find("\n#SBATCH --array=0-2\n"), std::string::npos) << a;
    EXPECT_NE(a.find("\n#SBATCH --cpus-per-task=4\n"), std::string::npos);
    EXPECT_NE(a.find("\n#SBATCH --output=" + p.dir + "/%A_%a.log\n"), std::string::npos);
    EXPECT_NE(a.find("\n#SBATCH --partition=short\n"), std::string::npos);
    EXPECT_NE(a.find("\n#SBATCH --time=02:00:00\n"), std::string::npos);
    EXPECT_NE(a.find("$((SLURM_ARRAY_TASK_ID + 1))"), std::string::npos);
    EXPECT_NE(a.find("export OMP_NUM_THREADS=4\n"), std::string::npos);
    // The #SBATCH block must come before the first command, or sbatch ignores the rest.
    EXPECT_LT(a.rfind("#SBATCH"), a.find("set -euo"));

    const std::string f = slurp(p.finish_script);
    EXPECT_NE(f.find(" fit --source results "), std::string::npos) << f;
    EXPECT_NE(f.find(" report --results "), std::string::npos);
    EXPECT_EQ(f.find("--array"), std::string::npos);

    // No partition: no --partition line (the cluster's default applies).
    const SlurmPlan q = write_slurm_scripts({"mono-d10-a35-free"}, "bafflebench", "paper",
                                            (d / "r2").string(), (d / "c2").string(), 1, "", "");
    const std::string a2 = slurp(q.array_script);
    EXPECT_NE(a2.find("\n#SBATCH --array=0-0\n"), std::string::npos);
    EXPECT_EQ(a2.find("--partition"), std::string::npos);
    EXPECT_EQ(a2.find("--time"), std::string::npos);
    EXPECT_EQ(sh("bash -n '" + q.array_script + "'"), 0);
}

TEST(Slurm, EachArrayTaskRunsItsOwnLineWithItsThreads) {
    const fs::path d = fresh("task");
    const fs::path exe = fake_bafflebench(d);
    // A cache folder with a space and a quote: the scripts must pass it as one word.
    const fs::path cache = d / "my cache's";
    const SlurmPlan p = write_slurm_scripts(kCases, exe.string(), "fast", (d / "results").string(),
                                            cache.string(), 3, "", "00:10:00");
    for (int id : {2, 0, 1})
        ASSERT_EQ(sh("SLURM_ARRAY_TASK_ID=" + std::to_string(id) + " bash '" + p.array_script +
                     "' >/dev/null"),
                  0);
    const std::string out = (d / "results").string();
    const auto calls = lines(d / "calls.txt");
    ASSERT_EQ(calls.size(), 3u);
    auto expect = [&](const std::string& c) {
        return "OMP=3 [run] [" + c + "] [--fidelity] [fast] [--threads] [3] [--out] [" + out +
               "] [--cache] [" + cache.string() + "]";
    };
    EXPECT_EQ(calls[0], expect(kCases[2]));
    EXPECT_EQ(calls[1], expect(kCases[0]));
    EXPECT_EQ(calls[2], expect(kCases[1]));

    // Past the end of the list, or outside Slurm: the task fails instead of running nothing.
    EXPECT_NE(sh("SLURM_ARRAY_TASK_ID=3 bash '" + p.array_script + "' 2>/dev/null"), 0);
    EXPECT_NE(sh("env -u SLURM_ARRAY_TASK_ID bash '" + p.array_script + "' 2>/dev/null"), 0);
    EXPECT_EQ(lines(d / "calls.txt").size(), 3u);

    // The finish script fits then reports from the results folder, naming missing cases.
    fs::remove(d / "calls.txt");
    std::ofstream(fs::path(out) / (kCases[0] + ".h5")) << "x";
    ASSERT_EQ(sh("bash '" + p.finish_script + "' 2>'" + (d / "finish.err").string() + "'"), 0);
    const auto fin = lines(d / "calls.txt");
    ASSERT_EQ(fin.size(), 2u);
    EXPECT_EQ(fin[0], "OMP=unset [fit] [--source] [results] [--results] [" + out + "] [--json] [" +
                          out + "/fit.json]");
    EXPECT_EQ(fin[1], "OMP=unset [report] [--results] [" + out + "] [--out] [" + out + "/report]");
    const std::string err = slurp(d / "finish.err");
    EXPECT_EQ(err.find("no result for " + kCases[0]), std::string::npos) << err;
    EXPECT_NE(err.find("no result for " + kCases[1]), std::string::npos) << err;
    EXPECT_NE(err.find("2 case(s) missing"), std::string::npos) << err;
}

TEST(Slurm, SubmitSendsTheArrayThenTheFinishScriptAfterAnyOfTheArray) {
    const fs::path d = fresh("submit");
    const fs::path bin = d / "bin";
    fs::create_directories(bin);
    const fs::path rec = d / "sbatch_calls.txt";
    // Fake sbatch: records its arguments; the first job is 4241, the next 4242. A warning on
    // stderr and a cluster suffix, as a real federated sbatch may print, must not confuse it.
    write_exe(bin / "sbatch",
              "#!/bin/bash\n"
              "echo \"$*\" >> '" +
                  rec.string() +
                  "'\n"
                  "echo 'sbatch: warning: fake sbatch' >&2\n"
                  "echo \"$((4240 + $(wc -l < '" +
                  rec.string() + "')));cl1\"\n");
    const SlurmPlan p = write_slurm_scripts(kCases, "bafflebench", "quick", (d / "res").string(),
                                            (d / "cache").string(), 2, "", "01:00:00");
    EXPECT_EQ(submit_on_path(bin, p), "4241 4242");
    const auto calls = lines(rec);
    ASSERT_EQ(calls.size(), 2u);
    EXPECT_EQ(calls[0], "--parsable " + p.array_script);
    EXPECT_EQ(calls[1], "--parsable --dependency=afterany:4241 " + p.finish_script);
}

// With the shared approach, a baffle case whose free twin is listed runs in a second array, task
// i after task i of the first (its twin, which saves the approach): aftercorr, and the finish
// job waits for both arrays. The tasks run the right cases and the finish names a missing one.
TEST(Slurm, SharedApproachBaffleTasksRunAfterTheirTwinsTaskByTask) {
    const fs::path d = fresh("branches");
    const fs::path bin = d / "bin";
    fs::create_directories(bin);
    const fs::path rec = d / "sbatch_calls.txt";
    write_exe(bin / "sbatch", "#!/bin/bash\necho \"$*\" >> '" + rec.string() +
                                  "'\necho \"$((4240 + $(wc -l < '" + rec.string() + "')))\"\n");
    const std::vector<std::string> cases = {"bi-psd2-a25-free", "mono-d10-a35-baffle",
                                            "mono-d8-a30-baffle", "mono-d10-a35-free"};
    const fs::path exe = fake_bafflebench(d);
    const SlurmPlan p = write_slurm_scripts(cases, exe.string(), "quick", (d / "res").string(),
                                            (d / "cache").string(), 1, "", "", true);
    EXPECT_EQ(p.branches, std::vector<std::string>{"mono-d10-a35-baffle"});
    // The twin first, then the rest in the given order; a baffle without its twin stays here.
    EXPECT_EQ(p.cases, (std::vector<std::string>{"mono-d10-a35-free", "bi-psd2-a25-free",
                                                 "mono-d8-a30-baffle"}));
    ASSERT_FALSE(p.branch_script.empty());
    EXPECT_EQ(sh("bash -n '" + p.branch_script + "'"), 0);
    EXPECT_NE(slurp(p.branch_script).find("#SBATCH --array=0-0"), std::string::npos);
    ASSERT_EQ(sh("SLURM_ARRAY_TASK_ID=0 bash '" + p.branch_script + "' >/dev/null"), 0);
    ASSERT_EQ(sh("SLURM_ARRAY_TASK_ID=0 bash '" + p.array_script + "' >/dev/null"), 0);
    const auto runs = lines(d / "calls.txt");
    ASSERT_EQ(runs.size(), 2u);
    EXPECT_NE(runs[0].find("[mono-d10-a35-baffle]"), std::string::npos) << runs[0];
    EXPECT_NE(runs[1].find("[mono-d10-a35-free]"), std::string::npos) << runs[1];
    // The finish script counts the branch array's cases too.
    fs::remove(d / "calls.txt");
    ASSERT_EQ(sh("bash '" + p.finish_script + "' 2>'" + (d / "finish.err").string() + "'"), 0);
    EXPECT_NE(slurp(d / "finish.err").find("4 case(s) missing"), std::string::npos);

    EXPECT_EQ(submit_on_path(bin, p), "4241 4242 4243");
    const auto calls = lines(rec);
    ASSERT_EQ(calls.size(), 3u);
    EXPECT_EQ(calls[0], "--parsable " + p.array_script);
    EXPECT_EQ(calls[1], "--parsable --dependency=aftercorr:4241 --kill-on-invalid-dep=yes " +
                            p.branch_script);
    EXPECT_EQ(calls[2], "--parsable --dependency=afterany:4241:4242 " + p.finish_script);
}

TEST(Slurm, FailedSubmissionIsAUserErrorWithSbatchsMessage) {
    const fs::path d = fresh("fail");
    const fs::path bin = d / "bin";
    fs::create_directories(bin);
    write_exe(bin / "sbatch",
              "#!/bin/bash\n"
              "echo 'sbatch: error: invalid partition specified: nope' >&2\n"
              "exit 1\n");
    const SlurmPlan p = write_slurm_scripts(kCases, "bafflebench", "quick", (d / "res").string(),
                                            (d / "cache").string(), 2, "nope", "01:00:00");
    PathGuard g(bin, false);
    try {
        submit_slurm(p);
        FAIL() << "expected UserError";
    } catch (const UserError& e) {
        EXPECT_NE(std::string(e.what()).find("invalid partition specified: nope"),
                  std::string::npos)
            << e.what();
    }
}

TEST(Slurm, WithoutSbatchTheErrorSaysWhereTheScriptsAre) {
    const fs::path d = fresh("nosbatch");
    const fs::path empty = d / "empty_bin";
    fs::create_directories(empty);
    const SlurmPlan p = write_slurm_scripts(kCases, "bafflebench", "quick", (d / "res").string(),
                                            (d / "cache").string(), 2, "", "01:00:00");
    PathGuard g(empty, true);
    try {
        submit_slurm(p);
        FAIL() << "expected UserError";
    } catch (const UserError& e) {
        const std::string m = e.what();
        EXPECT_EQ(m.rfind("sbatch not found: the scripts are in " + p.dir, 0), 0u) << m;
        EXPECT_NE(m.find(p.array_script), std::string::npos) << m;
        EXPECT_NE(m.find("--dependency=afterany:"), std::string::npos) << m;
    }
}

TEST(Slurm, RejectsWhatTheScriptsCannotCarry) {
    const fs::path d = fresh("reject");
    const std::string c = (d / "cache").string();
    EXPECT_THROW(write_slurm_scripts({}, "bb", "quick", (d / "r").string(), c, 1, "", ""),
                 UserError);
    EXPECT_THROW(write_slurm_scripts(kCases, "bb", "quick", (d / "r s").string(), c, 1, "", ""),
                 UserError);
    EXPECT_THROW(write_slurm_scripts(kCases, "bb", "quick", (d / "r%j").string(), c, 1, "", ""),
                 UserError);
    EXPECT_THROW(write_slurm_scripts({"a b"}, "bb", "quick", (d / "r").string(), c, 1, "", ""),
                 UserError);
    EXPECT_THROW(write_slurm_scripts(kCases, "bb", "quick", (d / "r").string(), c, 0, "", ""),
                 UserError);
    EXPECT_EQ(shell_quote("it's"), "'it'\\''s'");
}

// Driven by scripts/slurm_integration_test.sh against a real single-node Slurm (disabled
// otherwise): writes the scripts for BB_SLURM_IT_CASES (comma-separated) with BB_SLURM_IT_EXE
// into BB_SLURM_IT_OUT, submits them with the real sbatch, and writes the job ids to
// <out>/slurm/jobids.txt.
TEST(SlurmIntegration, DISABLED_WriteAndSubmit) {
    const char* out = std::getenv("BB_SLURM_IT_OUT");
    const char* exe = std::getenv("BB_SLURM_IT_EXE");
    const char* cases = std::getenv("BB_SLURM_IT_CASES");
    if (!out || !exe || !cases) GTEST_SKIP() << "BB_SLURM_IT_OUT/EXE/CASES not set";
    const char* fid = std::getenv("BB_SLURM_IT_FIDELITY");
    const char* thr = std::getenv("BB_SLURM_IT_THREADS");
    std::vector<std::string> names;
    std::stringstream ss(cases);
    for (std::string n; std::getline(ss, n, ',');)
        if (!n.empty()) names.push_back(n);
    const std::string o = out;
    const SlurmPlan p = write_slurm_scripts(names, exe, fid ? fid : "smoke", o + "/results",
                                            o + "/cache", thr ? std::atoi(thr) : 1, "", "00:10:00");
    const std::string ids = submit_slurm(p);
    std::ofstream(fs::path(p.dir) / "jobids.txt") << ids << "\n";
    std::printf("submitted %s\n", ids.c_str());
}
