// Cubic convolution (Keys, a = -1/2: Catmull-Rom) of uniformly spaced samples at a fractional
// index: C1, exact for polynomials up to degree 2; the ends are extended by holding the end
// samples.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>

namespace dextwin::sim {

// samples must not be empty; x in samples' index units (0 is the first sample).
template <class T>
T cubicConvolution(std::span<const T> samples, double x) {
  const auto n = static_cast<std::ptrdiff_t>(samples.size());
  if (!(x > 0)) return samples.front();
  if (x >= static_cast<double>(n - 1)) return samples.back();
  const auto i = static_cast<std::ptrdiff_t>(std::floor(x));
  const double s = x - static_cast<double>(i);
  const auto at = [&](std::ptrdiff_t j) {
    return samples[static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(j, 0, n - 1))];
  };
  const double s2 = s * s, s3 = s2 * s;
  const double w0 = -0.5 * s3 + s2 - 0.5 * s;
  const double w1 = 1.5 * s3 - 2.5 * s2 + 1.0;
  const double w2 = -1.5 * s3 + 2.0 * s2 + 0.5 * s;
  const double w3 = 0.5 * s3 - 0.5 * s2;
  return w0 * at(i - 1) + w1 * at(i) + w2 * at(i + 1) + w3 * at(i + 2);
}

}  // namespace dextwin::sim
