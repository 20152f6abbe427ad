// Slurm job-array scripts for the sweep, and their submission through sbatch.
#include "slurm.hpp"

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "io/atomic_write.hpp"
#include "io/error.hpp"
#include "process.hpp"

namespace bb::exp {

namespace fs = std::filesystem;

std::string shell_quote(const std::string& s) {
    std::string q = "'";
    for (char ch : s) {
        if (ch == '\'')
            q += "'\\''";
        else
            q += ch;
    }
    return q + "'";
}

namespace {

bool has_space(const std::string& s) {
    for (unsigned char ch : s)
        if (std::isspace(ch) || std::iscntrl(ch)) return true;
    return false;
}

std::string absolute_path(const std::string& p) {
    return fs::absolute(fs::path(p)).lexically_normal().string();
}

void write_file(const fs::path& path, const std::string& text, bool executable) {
    io::write_file_atomically(path.string(), text, "", executable ? 0777 : 0666);
}

// The #SBATCH lines both scripts share after their own ones.
std::string common_directives(const std::string& slurm_dir, const std::string& partition,
                              const std::string& time_limit) {
    std::string s = "#SBATCH --chdir=" + slurm_dir + "\n";
    if (!partition.empty()) s += "#SBATCH --partition=" + partition + "\n";
    if (!time_limit.empty()) s += "#SBATCH --time=" + time_limit + "\n";
    return s;
}

struct Child {
    int status = 0;
    std::string output;  // stdout and stderr together
};

Child run_program(const std::vector<std::string>& args) {
    // Built before fork: the child may only make async-signal-safe calls until exec.
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    int fds[2];
    if (pipe(fds) != 0) throw UserError(std::string("pipe: ") + std::strerror(errno));
    const pid_t pid = fork_child();  // sbatch gets the default handling of SIGINT and SIGTERM
    if (pid < 0) {
        close(fds[0]);
        close(fds[1]);
        throw UserError(std::string("fork: ") + std::strerror(errno));
    }
    if (pid == 0) {
        dup2(fds[1], 1);
        dup2(fds[1], 2);
        close(fds[0]);
        close(fds[1]);
        execv(argv[0], argv.data());
        _exit(127);
    }
    close(fds[1]);
    Child c;
    char buf[4096];
    for (;;) {
        const ssize_t n = read(fds[0], buf, sizeof buf);
        if (n > 0)
            c.output.append(buf, static_cast<size_t>(n));
        else if (n == 0 || errno != EINTR)
            break;
    }
    close(fds[0]);
    while (waitpid(pid, &c.status, 0) < 0 && errno == EINTR) {
    }
    return c;
}

std::string find_on_path(const std::string& prog) {
    const char* path = std::getenv("PATH");
    std::stringstream ss(path ? path : "");
    std::string dir;
    while (std::getline(ss, dir, ':')) {
        const fs::path p = (dir.empty() ? fs::path(".") : fs::path(dir)) / prog;
        struct stat st {};
        if (stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && access(p.c_str(), X_OK) == 0)
            return p.string();
    }
    return "";
}

// `sbatch --parsable` prints "<id>" or "<id>;<cluster>"; warnings may precede it (stderr is
// merged into the output), so the id is the last line that starts with digits.
std::string parse_job_id(const std::string& output) {
    std::stringstream ss(output);
    std::string line, id;
    while (std::getline(ss, line)) {
        size_t n = 0;
        while (n < line.size() && std::isdigit(static_cast<unsigned char>(line[n]))) ++n;
        if (n > 0 && (n == line.size() || line[n] == ';' || line[n] == '\r'))
            id = line.substr(0, n);
    }
    return id;
}

std::string sbatch(const std::string& exe, const std::vector<std::string>& extra,
                   const std::string& script) {
    std::vector<std::string> args = {exe, "--parsable"};
    args.insert(args.end(), extra.begin(), extra.end());
    args.push_back(script);
    const Child c = run_program(args);
    const bool ok = WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0;
    const std::string id = ok ? parse_job_id(c.output) : "";
    if (id.empty()) {
        std::string out = c.output;
        while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
        for (char& ch : out)
            if (ch == '\n') ch = ' ';
        throw UserError("sbatch " + script + " failed" +
                        (ok ? std::string(" (no job id in its output)") : std::string()) +
                        (out.empty() ? std::string() : ": " + out));
    }
    return id;
}

// The #SBATCH lines of a one-task job (`extra`: more directives), then strict bash. Directives
// must come before the first command: sbatch stops reading them there.
std::string sbatch_header(const std::string& job_name, const std::string& extra,
                          const std::string& cpus, const std::string& output,
                          const std::string& common) {
    return "#SBATCH --job-name=" + job_name + "\n" + extra + "#SBATCH --ntasks=1\n" +
           "#SBATCH --cpus-per-task=" + cpus + "\n" + "#SBATCH --output=" + output + "\n" + common +
           "set -euo pipefail\n";
}

// One job-array script: task i runs line i+1 of `list_file`.
std::string array_script_text(const SlurmPlan& plan, const std::string& list_file, size_t n_cases,
                              const std::string& job_name, const std::string& note,
                              const std::string& fidelity, const std::string& exe,
                              const std::string& out, const std::string& cache, int threads,
                              const std::string& common) {
    const std::string n = std::to_string(n_cases);
    const std::string t = std::to_string(threads);
    std::string a;
    a += "#!/bin/bash\n";
    a += "# bafflebench: one Slurm array task per case (" + n + " cases, fidelity " + fidelity +
         "). Generated; task i runs line i+1 of " + fs::path(list_file).filename().string() + ".\n";
    a += note;
    a += sbatch_header(job_name, "#SBATCH --array=0-" + std::to_string(n_cases - 1) + "\n", t,
                       plan.dir + "/%A_%a.log", common);
    a += "cases_file=" + shell_quote(list_file) + "\n";
    a += ": \"${SLURM_ARRAY_TASK_ID:?not running as a Slurm array task}\"\n";
    a += "line=$((SLURM_ARRAY_TASK_ID + 1))\n";
    a += "case_name=$(sed -n \"${line}p\" \"$cases_file\")\n";
    a += "if [ -z \"$case_name\" ]; then\n";
    a += "  echo \"bafflebench: no case on line $line of $cases_file\" >&2\n";
    a += "  exit 1\n";
    a += "fi\n";
    a += "export OMP_NUM_THREADS=" + t + "\n";
    a += "echo \"bafflebench: task $SLURM_ARRAY_TASK_ID runs $case_name on $(hostname) with "
         "$OMP_NUM_THREADS threads\"\n";
    a += "exec " + shell_quote(exe) + " run \"$case_name\" --fidelity " + shell_quote(fidelity) +
         " --threads " + t + " --out " + shell_quote(out) + " --cache " + shell_quote(cache) + "\n";
    return a;
}

// With the shared approach: the baffle cases whose free twin is also listed go to the second
// array, the first lists those twins first, in the same order, then everything else.
void split_branches(const std::vector<std::string>& names, SlurmPlan& plan) {
    std::set<std::string> listed(names.begin(), names.end());
    std::vector<std::string> twins, rest;
    for (const auto& c : names) {
        const auto dash = c.rfind('-');
        if (dash == std::string::npos || c.substr(dash) != "-baffle") continue;
        const std::string twin = c.substr(0, dash) + "-free";
        if (!listed.count(twin)) continue;
        plan.branches.push_back(c);
        twins.push_back(twin);
    }
    std::set<std::string> moved(twins.begin(), twins.end());
    moved.insert(plan.branches.begin(), plan.branches.end());
    plan.cases = twins;
    for (const auto& c : names)
        if (!moved.count(c)) plan.cases.push_back(c);
}

}  // namespace

SlurmPlan write_slurm_scripts(const std::vector<std::string>& case_names,
                              const std::string& bafflebench_exe, const std::string& fidelity,
                              const std::string& out_dir, const std::string& cache_dir,
                              int threads_per_task, const std::string& partition,
                              const std::string& time_limit, bool share_approach) {
    if (case_names.empty()) throw UserError("slurm: no cases to submit (all results are current)");
    for (const auto& c : case_names)
        if (c.empty() || has_space(c)) throw UserError("slurm: bad case name '" + c + "'");
    if (threads_per_task < 1) throw UserError("slurm: threads per task must be at least 1");
    if (has_space(partition)) throw UserError("slurm: bad partition '" + partition + "'");
    if (has_space(time_limit)) throw UserError("slurm: bad time limit '" + time_limit + "'");
    if (bafflebench_exe.empty() || fidelity.empty() || out_dir.empty() || cache_dir.empty())
        throw UserError("slurm: the program, fidelity, results and cache folders must be given");

    const std::string out = absolute_path(out_dir);
    const std::string cache = absolute_path(cache_dir);
    // Slurm reads #SBATCH lines word by word and expands '%' in --output: keep both out.
    if (has_space(out) || out.find('%') != std::string::npos)
        throw UserError("slurm: the results folder '" + out +
                        "' must not contain white space or '%' (it goes on #SBATCH lines)");
    // A bare name is looked up on PATH at run time; a path is made absolute.
    const std::string exe = bafflebench_exe.find('/') == std::string::npos
                                ? bafflebench_exe
                                : absolute_path(bafflebench_exe);

    SlurmPlan plan;
    plan.dir = (fs::path(out) / "slurm").string();
    if (share_approach)
        split_branches(case_names, plan);
    else
        plan.cases = case_names;
    plan.array_script = (fs::path(plan.dir) / "bafflebench_array.sbatch").string();
    if (!plan.branches.empty())
        plan.branch_script = (fs::path(plan.dir) / "bafflebench_branch.sbatch").string();
    plan.finish_script = (fs::path(plan.dir) / "bafflebench_finish.sbatch").string();
    const std::string cases_txt = (fs::path(plan.dir) / "cases.txt").string();
    const std::string branches_txt = (fs::path(plan.dir) / "branches.txt").string();
    fs::create_directories(plan.dir);

    std::string list;
    for (const auto& c : plan.cases) list += c + "\n";
    write_file(cases_txt, list, false);
    std::error_code ec;
    if (plan.branches.empty()) fs::remove(branches_txt, ec);  // an earlier plan's

    const std::string common = common_directives(plan.dir, partition, time_limit);

    write_file(plan.array_script,
               array_script_text(plan, cases_txt, plan.cases.size(), "bafflebench", "", fidelity,
                                 exe, out, cache, threads_per_task, common),
               true);
    if (!plan.branches.empty()) {
        std::string blist;
        for (const auto& c : plan.branches) blist += c + "\n";
        write_file(branches_txt, blist, false);
        write_file(plan.branch_script,
                   array_script_text(plan, branches_txt, plan.branches.size(), "bafflebench-branch",
                                     "# Task i starts from the shared approach that task i of the "
                                     "first array (its free twin) saves: submitted with "
                                     "--dependency=aftercorr.\n",
                                     fidelity, exe, out, cache, threads_per_task, common),
                   true);
    }

    std::string f;
    f += "#!/bin/bash\n";
    f += "# bafflebench: fit and report once every array task has ended (submitted with "
         "--dependency=afterany). Generated.\n";
    f += sbatch_header("bafflebench-finish", "", "1", plan.dir + "/finish_%j.log", common);
    f += "out=" + shell_quote(out) + "\n";
    f += "missing=0\n";
    f += "while IFS= read -r c; do\n";
    f += "  if [ ! -f \"$out/$c.h5\" ]; then\n";
    f += "    echo \"bafflebench: no result for $c (see $out/slurm/*_*.log)\" >&2\n";
    f += "    missing=$((missing + 1))\n";
    f += "  fi\n";
    std::string lists = shell_quote(cases_txt);
    if (!plan.branches.empty()) {
        lists += ' ';
        lists += shell_quote(branches_txt);
    }
    f += "done < <(cat " + lists + ")\n";
    f += "if [ \"$missing\" -gt 0 ]; then\n";
    f += "  echo \"bafflebench: $missing case(s) missing; fitting the results that arrived\" >&2\n";
    f += "fi\n";
    f += shell_quote(exe) + " fit --source results --results \"$out\" --json \"$out/fit.json\"\n";
    f += shell_quote(exe) + " report --results \"$out\" --out \"$out/report\"\n";
    write_file(plan.finish_script, f, true);
    return plan;
}

std::string submit_slurm(const SlurmPlan& plan) {
    const std::string exe = find_on_path("sbatch");
    if (exe.empty()) {
        if (plan.branch_script.empty())
            throw UserError("sbatch not found: the scripts are in " + plan.dir +
                            "; submit them on a Slurm cluster with: jid=$(sbatch --parsable " +
                            plan.array_script + ") && sbatch --dependency=afterany:$jid " +
                            plan.finish_script);
        throw UserError("sbatch not found: the scripts are in " + plan.dir +
                        "; submit them on a Slurm cluster with: jid=$(sbatch --parsable " +
                        plan.array_script +
                        ") && bid=$(sbatch --parsable --dependency=aftercorr:$jid "
                        "--kill-on-invalid-dep=yes " +
                        plan.branch_script + ") && sbatch --dependency=afterany:$jid:$bid " +
                        plan.finish_script);
    }
    const std::string array_id = sbatch(exe, {}, plan.array_script);
    try {
        std::string after = array_id, ids = array_id;
        if (!plan.branch_script.empty()) {
            // Task i of the branch array starts once task i of the first (its free twin, which
            // saves the shared approach) has succeeded; if that fails, so does the branch task.
            const std::string branch_id =
                sbatch(exe, {"--dependency=aftercorr:" + array_id, "--kill-on-invalid-dep=yes"},
                       plan.branch_script);
            after += ":" + branch_id;
            ids += " " + branch_id;
        }
        const std::string finish_id =
            sbatch(exe, {"--dependency=afterany:" + after}, plan.finish_script);
        return ids + " " + finish_id;
    } catch (const UserError& e) {
        throw UserError(
            std::string(e.what()) + " (the array job " + array_id +
            " is queued; submit the finish script with --dependency=afterany:" + array_id + ")");
    }
}

}  // namespace bb::exp
