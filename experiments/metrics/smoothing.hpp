#pragma once
// The paper's "5 pts FFT smooth" (Shen et al. 2018; OriginLab's FFT Filter smoothing as its
// documentation describes it): subtract the straight line through the means of the first and last
// 1 % of the samples (each placed at the centre of its group), Fourier-transform the whole record,
// multiply by the parabolic low-pass window w(f) = 1 − (f/f_c)² for f < f_c and 0 above, with f_c =
// 1/(n Δt) for an n-point window, transform back and add the line again. A peak of the result
// depends on the sampling interval Δt: record it.
#include <vector>

namespace bb::exp {

std::vector<double> fft_smooth(const std::vector<double>& y, int points);

}  // namespace bb::exp
