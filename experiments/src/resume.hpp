#pragma once
// Resuming a killed run (experiments/README.md, "Resuming a killed run").
//
// A long run (a paper-stiffness case takes hours) writes its whole state every few minutes of
// wall clock into <results>/<case>.resume: the engine's state, every probe series and
// accumulator, what the end criterion has seen, the gate, the shared approach's bookkeeping and
// the wall clock spent so far. Run again with the same parameters by the same program, the case
// continues from there, and its result is bitwise the one of an uninterrupted run (test
// RunResume.AResumedRunIsBitwiseTheUninterruptedOne); only the wall-clock attributes and
// `resumes` tell them apart. A checkpoint of other parameters, of another program revision, one
// that is not whole or one whose checksum fails (bytes.hpp) is not used (the run starts from the
// release and says why). The file is written atomically and removed once the results file is
// written.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "approach.hpp"
#include "catalog.hpp"
#include "fidelity.hpp"

namespace bb::exp {

struct RunCheckpoint {
    std::string key;       // parameter_key() of the run
    std::string revision;  // git revision of the program that saved it
    double t = 0;          // simulated time of the save (s)
    double wall = 0;       // the run's wall clock up to the save, every earlier part included (s)
    double packing_time = 0;  // of which spent preparing or loading packings (s)
    int resumes = 0;          // how often the run had been resumed before this save
    bool gate_released = false;
    std::string engine_state, probes_state, end_state;
    // Shared approach (approach.hpp). A free run that has not saved its approach yet: the samples
    // it keeps for it. A baffle run branched from one: that approach's record (no engine state).
    bool approach_pending = false;
    std::vector<std::array<double, 3>> approach_samples;
    std::optional<Approach> branched_from;
};

// <results>/<case>.resume
std::string resume_path(const std::string& out_dir, const Case& c);
// Atomic (temporary file, then rename): a run killed while saving keeps its previous checkpoint.
void write_checkpoint(const std::string& path, const RunCheckpoint& k);
// The checkpoint at `path` if it is there, whole, of this parameter key and of this program
// revision; otherwise nothing, with the reason in `why` ("" when there is no file).
std::optional<RunCheckpoint> read_checkpoint(const std::string& path, const std::string& key,
                                             const std::string& revision, std::string& why);

// "resumes at t = 2.41 s" when <out_dir> holds a checkpoint this program would continue the case
// from (same parameters, same revision); "" otherwise. For plans and lists.
std::string resume_note(const std::string& out_dir, const Case& c, const Fidelity& f);

}  // namespace bb::exp
