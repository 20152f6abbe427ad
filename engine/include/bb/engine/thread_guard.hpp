#pragma once
// How many threads a step uses (engine/README.md, "Threads and determinism"). Results do not
// depend on it, so the choice is free to follow the machine: where other work holds a core, a
// parallel region waits at its barrier for the thread the scheduler has parked, and two threads
// can run several times slower than one. The guard measures instead of guessing: every kPeriod
// steps it times kWindow steps on one thread and kWindow steps on all, and runs the rest of the
// period on the faster (steps with a neighbour build are not timed: their cost varies).
namespace bb::engine {

class ThreadGuard {
  public:
    static constexpr long long kPeriod = 2000, kWindow = 20;
    // Up to max_threads; on = false: always max_threads.
    void configure(int max_threads, bool on) {
        if (max_threads == max_ && on == on_) return;
        max_ = max_threads < 1 ? 1 : max_threads;
        on_ = on;
        best_ = max_;
        k_ = 0;
    }
    int threads() const {
        if (!on_ || max_ == 1) return max_;
        if (k_ < kWindow) return 1;
        if (k_ < 2 * kWindow) return max_;
        return best_;
    }
    // The time of the step just done (force and integration; `rebuilt`: it had a neighbour
    // build and is not timed).
    void step_done(double seconds, bool rebuilt) {
        if (!on_ || max_ == 1) return;
        if (!rebuilt && k_ < kWindow) {
            t1_ += seconds;
            ++n1_;
        } else if (!rebuilt && k_ < 2 * kWindow) {
            tn_ += seconds;
            ++nn_;
        }
        if (++k_ == 2 * kWindow) {
            if (n1_ > 0 && nn_ > 0) best_ = tn_ / nn_ < t1_ / n1_ ? max_ : 1;
            t1_ = tn_ = 0;
            n1_ = nn_ = 0;
        }
        if (k_ == kPeriod) k_ = 0;
    }
    int best() const { return best_; }

  private:
    int max_ = 1, best_ = 1;
    bool on_ = true;
    long long k_ = 0;
    double t1_ = 0, tn_ = 0;
    long long n1_ = 0, nn_ = 0;
};

}  // namespace bb::engine
