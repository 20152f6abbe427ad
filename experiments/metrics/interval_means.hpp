#pragma once
// Interval means of piecewise-constant signals: each step adds its value held over the step's
// time span (t0, t1], and a bin [k w, (k + 1) w) gets the part of that impulse that falls inside
// it (a step across a bin edge is split in proportion). A completed bin's mean is its impulse
// over w: a constant signal reads as that constant, a train of impulses as their total over w,
// and the means of a coarse width that is a whole number of fine widths are the averages of the
// fine bins they cover (rebin()). The row-force probe uses it at the fine base interval (0.1 ms)
// and at the comparison interval (choices.hpp, force_interval).
#include <cstddef>
#include <vector>

namespace bb::metrics {

class IntervalMeans {
  public:
    IntervalMeans(double width, size_t channels);
    double width() const { return w_; }
    // values[k] of channel k held over (t0, t1], t0 < t1.
    void add(double t0, double t1, const double* values);
    // Every channel zero up to t1: the state add() of zeros from 0 to t1 leaves, bit for bit.
    void advance_to(double t1);
    // The completed bins (those ending at or before t): means per channel, and bin end times.
    std::vector<double> means(size_t channel, double t) const;
    std::vector<double> ends(double t) const;
    // The mean of the last `n` completed bins of a channel (fewer at the start; 0 before any).
    double recent(size_t channel, double t, size_t n) const;
    // The accumulated impulse per channel and bin, for a run's checkpoint; set_impulses() of
    // them continues exactly where they were taken (std::invalid_argument if the channel count
    // or the bin counts differ).
    const std::vector<std::vector<double>>& impulses() const { return impulse_; }
    void set_impulses(std::vector<std::vector<double>> impulse);

  private:
    size_t completed(double t) const;
    double w_;
    size_t channels_;
    std::vector<std::vector<double>> impulse_;  // per channel, per bin
};

// Averages of consecutive groups of `factor` samples (a partial last group is dropped).
std::vector<double> rebin(const std::vector<double>& v, size_t factor);

}  // namespace bb::metrics
