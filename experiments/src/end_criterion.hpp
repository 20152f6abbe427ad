#pragma once
// The stated end criterion of a run (experiments/README.md, "The run"). A run may stop before
// its horizon only once every metric that does not depend on the end has been reached:
//  - free flows: after 0.5 s, E_k below 0.2 % of E_0 and below 1 % of its own peak (the flow
//    has left or stopped, so every maximum of M1 and of E_k has passed);
//  - baffle cases: after 0.5 s, no new maximum of the row forces (each the mean of its last
//    five comparison intervals, the band the 5-point smooth keeps) nor of the run-up at R1 and
//    R2 for 0.5 s, and the dissipated energy settled: E_d grew by less than 0.5 % of E_0 over
//    those 0.5 s (without a ledger: E_k below 1 % of its peak).
// What depends on the end (final energy fractions, impulses, and through the smoothing's end
// treatment the smoothed peaks, weakly) moves by at most what is left to happen.
#include <array>
#include <deque>
#include <optional>
#include <string>
#include <utility>

namespace bb::exp {

class EndCriterion {
  public:
    static constexpr double kEarliest = 0.5;     // s: no stop before
    static constexpr double kHold = 0.5;         // s: peaks passed / E_d settled over this long
    static constexpr double kEdSettled = 0.005;  // of E_0 over kHold
    static constexpr double kEkOfE0 = 0.002, kEkOfPeak = 0.01;

    struct Sample {
        double t = 0, ek = 0;
        double ed = 0;  // total dissipated energy (NaN without the ledger)
        // Baffle cases: R1 and R2 forces (recent interval means) and run-up heights.
        std::array<double, 4> watched{};
    };

    EndCriterion(bool baffles, bool ledger, double e0)
        : baffles_(baffles), ledger_(ledger), e0_(e0) {}
    // Feeds one sample (the first at t = 0); the reason to stop, or nothing.
    std::optional<std::string> observe(const Sample& s);
    // What it has seen, as bytes (a run's checkpoint, checkpoint.hpp); restore_state() of them
    // continues exactly where save_state() was (a bb::UserError if they are not such bytes).
    std::string save_state() const;
    void restore_state(const std::string& bytes);

  private:
    bool baffles_, ledger_;
    double e0_, ek_max_ = 0;
    std::array<double, 4> best_{}, best_t_{};
    bool seen_ = false;
    std::deque<std::pair<double, double>> ed_;  // (t, E_d) over the last kHold
};

}  // namespace bb::exp
