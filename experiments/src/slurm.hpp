#pragma once
// Scale-out on a Slurm cluster: one job-array task per case, then a finishing job (fit + report)
// that waits for the whole array. With the shared approach (approach.hpp) the baffle cases whose
// free twin is submitted too run in a second array, task i after task i of the first. The
// scripts are generated at run time with absolute paths.
#include <string>
#include <vector>

namespace bb::exp {

struct SlurmPlan {
    std::string dir;                 // <out_dir>/slurm: cases.txt (branches.txt), the scripts, logs
    std::vector<std::string> cases;  // in array-index order (task i runs cases[i])
    // With the shared approach: baffle cases whose free twin is cases[i] run as task i of a
    // second array that depends on the first task by task (aftercorr).
    std::vector<std::string> branches;
    std::string array_script, finish_script, branch_script;  // branch_script: "" without branches
};

// Writes <out_dir>/slurm/cases.txt (one case a line), the sbatch job-array script (task i reads
// line i+1 and runs `bafflebench run` on it with OMP_NUM_THREADS = threads_per_task) and the
// finish script (fit + report into <out_dir>/fit.json and <out_dir>/report). The caller passes
// only the cases that still need to run. Throws bb::UserError on an empty list, a bad argument,
// or a path Slurm's #SBATCH lines cannot carry (white space or '%' in out_dir).
SlurmPlan write_slurm_scripts(const std::vector<std::string>& case_names,
                              const std::string& bafflebench_exe, const std::string& fidelity,
                              const std::string& out_dir, const std::string& cache_dir,
                              int threads_per_task, const std::string& partition,
                              const std::string& time_limit, bool share_approach = false);

// Submits the array script with `sbatch --parsable`, then the finish script with
// `--dependency=afterany:<array id>`. Returns "<array id> <finish id>". With branches, the
// branch array goes between them (`--dependency=aftercorr:<array id>`), the finish waits for
// both, and it returns "<array id> <branch id> <finish id>". Throws bb::UserError if
// sbatch is not on PATH (naming the scripts to submit by hand) or if a submission fails.
std::string submit_slurm(const SlurmPlan& plan);

// Single-quotes a word for bash (exposed for tests).
std::string shell_quote(const std::string& s);

}  // namespace bb::exp
