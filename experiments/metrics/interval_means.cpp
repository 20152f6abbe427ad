#include "interval_means.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace bb::metrics {

IntervalMeans::IntervalMeans(double width, size_t channels)
    : w_(width), channels_(channels), impulse_(channels) {}

void IntervalMeans::add(double t0, double t1, const double* values) {
    const size_t k0 = static_cast<size_t>(std::floor(t0 / w_));
    const size_t k1 = static_cast<size_t>(std::floor(t1 / w_));
    for (auto& v : impulse_)
        if (v.size() <= k1) v.resize(k1 + 1, 0.0);
    for (size_t k = k0; k <= k1; ++k) {
        const double a = std::max(t0, static_cast<double>(k) * w_);
        const double b = std::min(t1, static_cast<double>(k + 1) * w_);
        if (b <= a) continue;
        for (size_t c = 0; c < channels_; ++c) impulse_[c][k] += values[c] * (b - a);
    }
}

void IntervalMeans::advance_to(double t1) {
    const size_t k1 = static_cast<size_t>(std::floor(t1 / w_));
    for (auto& v : impulse_)
        if (v.size() <= k1) v.resize(k1 + 1, 0.0);
}

void IntervalMeans::set_impulses(std::vector<std::vector<double>> impulse) {
    if (impulse.size() != channels_)
        throw std::invalid_argument("IntervalMeans: " + std::to_string(impulse.size()) +
                                    " channels, expected " + std::to_string(channels_));
    for (const auto& v : impulse)
        if (v.size() != impulse.front().size())
            throw std::invalid_argument("IntervalMeans: channels of different lengths");
    impulse_ = std::move(impulse);
}

size_t IntervalMeans::completed(double t) const {
    // A bin ends at (k + 1) w; allow for the rounding of t accumulated step by step.
    const double n = std::floor(t / w_ + 1e-9);
    return std::min(static_cast<size_t>(std::max(n, 0.0)),
                    impulse_.empty() ? size_t{0} : impulse_[0].size());
}

std::vector<double> IntervalMeans::means(size_t channel, double t) const {
    const size_t n = completed(t);
    std::vector<double> out(n);
    for (size_t k = 0; k < n; ++k) out[k] = impulse_[channel][k] / w_;
    return out;
}

std::vector<double> IntervalMeans::ends(double t) const {
    std::vector<double> out(completed(t));
    for (size_t k = 0; k < out.size(); ++k) out[k] = static_cast<double>(k + 1) * w_;
    return out;
}

double IntervalMeans::recent(size_t channel, double t, size_t n) const {
    const size_t done = completed(t);
    const size_t from = done > n ? done - n : 0;
    if (done == from) return 0;
    double s = 0;
    for (size_t k = from; k < done; ++k) s += impulse_[channel][k];
    return s / w_ / static_cast<double>(done - from);
}

std::vector<double> rebin(const std::vector<double>& v, size_t factor) {
    std::vector<double> out;
    if (factor == 0) return out;
    for (size_t i = 0; i + factor <= v.size(); i += factor) {
        double s = 0;
        for (size_t j = 0; j < factor; ++j) s += v[i + j];
        out.push_back(s / static_cast<double>(factor));
    }
    return out;
}

}  // namespace bb::metrics
