#include "smoothing.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <unsupported/Eigen/FFT>

#include "io/error.hpp"

namespace bb::exp {

std::vector<double> fft_smooth(const std::vector<double>& y, int points) {
    if (points < 2) throw UserError("FFT smoothing needs a window of at least 2 points");
    const size_t n = y.size();
    if (n < 4) return y;
    const size_t m = std::max<size_t>(1, n / 100);
    double a = 0, b = 0;
    for (size_t i = 0; i < m; ++i) {
        a += y[i];
        b += y[n - 1 - i];
    }
    a /= static_cast<double>(m);
    b /= static_cast<double>(m);
    std::vector<double> d(n);
    // The line passes through each end mean at the centre of its group of samples, so a linear
    // signal is removed exactly and the detrended record is free of a wrap-around jump.
    const double i0 = 0.5 * static_cast<double>(m - 1);
    const double i1 = static_cast<double>(n - 1) - i0;
    auto line = [&](size_t i) { return a + (b - a) * (static_cast<double>(i) - i0) / (i1 - i0); };
    for (size_t i = 0; i < n; ++i) d[i] = y[i] - line(i);
    Eigen::FFT<double> fft;
    std::vector<std::complex<double>> f;
    fft.fwd(f, d);
    // Bin k is frequency k/(n Δt); f/f_c = k·points/n.
    for (size_t k = 0; k < f.size(); ++k) {
        const size_t kk = std::min(k, n - k);
        const double r = static_cast<double>(kk) * points / static_cast<double>(n);
        f[k] *= r < 1 ? 1 - r * r : 0.0;
    }
    std::vector<double> out;
    fft.inv(out, f);
    out.resize(n);
    for (size_t i = 0; i < n; ++i) out[i] += line(i);
    return out;
}

}  // namespace bb::exp
