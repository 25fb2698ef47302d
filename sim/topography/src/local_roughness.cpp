#include "dextwin/sim/topography/local_roughness.h"

#include "dextwin/sim/core/format.h"
#include "dextwin/sim/topography/roughness.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace dextwin::sim {
Result<std::vector<double>> localRa(std::span<const double> heights_um, double u0_mm,
                                    double spacing_mm, double cutoff_mm,
                                    std::span<const double> at_mm) {
  if (!(std::isfinite(spacing_mm) && spacing_mm > 0.0))
    return Error{"spacing_mm: " + formatNumber(spacing_mm) + " must be finite and > 0"};
  if (!(std::isfinite(cutoff_mm) && cutoff_mm > 0.0))
    return Error{"cutoff_mm: " + formatNumber(cutoff_mm) + " must be finite and > 0"};
  if (!(cutoff_mm / spacing_mm >= kMinSamplesPerCutoff)) {
    return Error{"cutoff_mm: " + formatNumber(cutoff_mm) + " spans " +
                 formatNumber(cutoff_mm / spacing_mm) + " samples at spacing_mm " +
                 formatNumber(spacing_mm) + "; the Gaussian filter needs at " + "least " +
                 formatNumber(kMinSamplesPerCutoff)};
  }
  const std::size_t n = heights_um.size();
  if (n < 2) return Error{"heights_um: " + std::to_string(n) + " samples; at least 2 are needed"};
  if (!std::isfinite(u0_mm))
    return Error{"u0_mm: " + formatNumber(u0_mm) + " is not a finite number"};
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(heights_um[i]))
      return Error{"heights_um[" + std::to_string(i) + "]: " + formatNumber(heights_um[i]) +
                   " is not a finite number"};
  for (std::size_t i = 0; i < at_mm.size(); ++i)
    if (!std::isfinite(at_mm[i]))
      return Error{"at_mm[" + std::to_string(i) + "]: " + formatNumber(at_mm[i]) +
                   " is not a finite number"};

  // The mean line is linear in the heights, so um in gives um out.
  const std::vector<double> mean_line = gaussianMeanLine(heights_um, spacing_mm, cutoff_mm);
  std::vector<double> abs_r(n);
  for (std::size_t i = 0; i < n; ++i) abs_r[i] = std::abs(heights_um[i] - mean_line[i]);

  // Weights exp(-x^2 / (2 sigma^2)), sigma a quarter cut-off, to 3 sigma either side.
  const double sigma = 0.25 * cutoff_mm / spacing_mm;  // in samples
  const auto reach = static_cast<std::ptrdiff_t>(std::ceil(3.0 * sigma));
  std::vector<double> weight(static_cast<std::size_t>(reach) + 1);
  for (std::ptrdiff_t k = 0; k <= reach; ++k)
    weight[static_cast<std::size_t>(k)] =
        std::exp(-0.5 * static_cast<double>(k * k) / (sigma * sigma));
  const auto last = static_cast<std::ptrdiff_t>(n) - 1;
  std::vector<double> out;
  out.reserve(at_mm.size());
  for (double u : at_mm) {
    const auto centre = std::clamp<std::ptrdiff_t>(
        static_cast<std::ptrdiff_t>(std::lround((u - u0_mm) / spacing_mm)), 0, last);
    const std::ptrdiff_t lo = std::max<std::ptrdiff_t>(centre - reach, 0);
    const std::ptrdiff_t hi = std::min<std::ptrdiff_t>(centre + reach, last);
    double sum = 0.0, total = 0.0;
    for (std::ptrdiff_t i = lo; i <= hi; ++i) {
      const double w = weight[static_cast<std::size_t>(std::abs(i - centre))];
      sum += w * abs_r[static_cast<std::size_t>(i)];
      total += w;
    }
    out.push_back(sum / total);
  }
  return out;
}

}  // namespace dextwin::sim
