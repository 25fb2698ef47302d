#include "dextwin/sim/topography/roughness.h"

#include "dextwin/sim/core/format.h"

#include "fft.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <charconv>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <string>

namespace dextwin::sim {
namespace {

constexpr std::size_t kMinSpectrumSamples = 8;
constexpr std::size_t kMaxSpectrumSamples = std::size_t{1} << 22;
constexpr int kMaxSamplingLengths = 1000;

// A value as given (shortest round-trip form), for naming the value at fault.

// Empty when v is finite and > 0; else the problem, prefixed by the field's name.
std::string positiveProblem(const char* field, double v) {
  if (!std::isfinite(v))
    return std::string(field) + ": " + formatNumber(v) + " is not a finite number";
  if (!(v > 0.0)) return std::string(field) + ": " + formatNumber(v) + " must be > 0";
  return {};
}

// The first non-finite value, or values.size().
std::size_t firstNonFinite(std::span<const double> values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) return i;
  }
  return values.size();
}

// The sampled ISO 16610-21 weighting function: w[k] for offsets k = 0..half (symmetric),
// normalised so that the full window -half..half sums to one; kw[k] = k w[k]; and prefix sums
// over the window of w, k w and k^2 w (index k + half + 1) for the regression at the ends.
struct GaussianKernel {
  std::size_t half = 0;
  std::vector<double> w, kw;
  std::vector<double> sum0, sum1, sum2;

  // Sums over offsets [lo, hi].
  double s0(std::ptrdiff_t lo, std::ptrdiff_t hi) const { return range(sum0, lo, hi); }
  double s1(std::ptrdiff_t lo, std::ptrdiff_t hi) const { return range(sum1, lo, hi); }
  double s2(std::ptrdiff_t lo, std::ptrdiff_t hi) const { return range(sum2, lo, hi); }

 private:
  double range(const std::vector<double>& s, std::ptrdiff_t lo, std::ptrdiff_t hi) const {
    const auto h = static_cast<std::ptrdiff_t>(half);
    return s[static_cast<std::size_t>(hi + h + 1)] - s[static_cast<std::size_t>(lo + h)];
  }
};

// The kernel for a cut-off; the window is at most max_half samples to each side (a profile of n
// samples never uses offsets beyond n - 1).
GaussianKernel gaussianKernel(double spacing_mm, double cutoff_mm, std::size_t max_half) {
  assert(spacing_mm > 0.0 && cutoff_mm > 0.0);
  const double alpha = std::sqrt(std::numbers::ln2 / std::numbers::pi);
  const double ratio = std::ceil(cutoff_mm / spacing_mm);
  GaussianKernel kern;
  kern.half = ratio < static_cast<double>(max_half) ? static_cast<std::size_t>(ratio) : max_half;
  kern.w.resize(kern.half + 1);
  kern.kw.resize(kern.half + 1);
  const double scale = spacing_mm / (alpha * cutoff_mm);  // one sample in units of alpha cutoff
  double total = 0.0;
  for (std::size_t k = 0; k <= kern.half; ++k) {
    const double u = static_cast<double>(k) * scale;
    kern.w[k] = std::exp(-std::numbers::pi * u * u);
    total += k == 0 ? kern.w[k] : 2.0 * kern.w[k];
  }
  for (std::size_t k = 0; k <= kern.half; ++k) {
    kern.w[k] /= total;
    kern.kw[k] = static_cast<double>(k) * kern.w[k];
  }
  const std::size_t taps = 2 * kern.half + 1;
  kern.sum0.assign(taps + 1, 0.0);
  kern.sum1.assign(taps + 1, 0.0);
  kern.sum2.assign(taps + 1, 0.0);
  for (std::size_t j = 0; j < taps; ++j) {
    const double k = static_cast<double>(j) - static_cast<double>(kern.half);
    const double wk = kern.w[j > kern.half ? j - kern.half : kern.half - j];
    kern.sum0[j + 1] = kern.sum0[j] + wk;
    kern.sum1[j + 1] = kern.sum1[j] + wk * k;
    kern.sum2[j + 1] = kern.sum2[j] + wk * k * k;
  }
  return kern;
}

// One block of kBlock outputs from b0 of the folded convolution below. The outputs accumulate in
// a local array (so no store can alias the input) over four offsets a pass; the loops have fixed
// trip counts, which is what lets the compiler vectorise them at -O2. Each output sees the same
// operations in the same order whichever block computes it.
template <bool kOdd, std::size_t kBlock>
void foldedBlock(const double* z, const double* v, std::size_t half, std::size_t b0, double* out) {
  const auto pair = [](double above, double below) {
    if constexpr (kOdd) {
      return above - below;
    } else {
      return above + below;
    }
  };
  double acc[kBlock];
  for (std::size_t i = 0; i < kBlock; ++i) acc[i] = v[0] * z[b0 + i];
  std::size_t k = 1;
  for (; k + 3 <= half; k += 4) {
    const double v1 = v[k], v2 = v[k + 1], v3 = v[k + 2], v4 = v[k + 3];
    const double* below = z + (b0 - k - 3);  // below[i + 3 - m] = z[b0 + i - k - m]
    const double* above = z + (b0 + k);      // above[i + m] = z[b0 + i + k + m]
    for (std::size_t i = 0; i < kBlock; ++i) {
      acc[i] += (v1 * pair(above[i], below[i + 3]) + v2 * pair(above[i + 1], below[i + 2])) +
                (v3 * pair(above[i + 2], below[i + 1]) + v4 * pair(above[i + 3], below[i]));
    }
  }
  for (; k <= half; ++k) {
    const double vk = v[k];
    const double* below = z + (b0 - k);
    const double* above = z + (b0 + k);
    for (std::size_t i = 0; i < kBlock; ++i) acc[i] += vk * pair(above[i], below[i]);
  }
  std::copy_n(acc, kBlock, out + b0);
}

// Blocks of kBlock outputs from begin up to last, the final one ending at last (overlapping the
// one before it); nothing when fewer than kBlock outputs are left. begin ends at last or stays.
template <bool kOdd, std::size_t kBlock>
void foldedBlocks(const double* z, const double* v, std::size_t half, std::size_t& begin,
                  std::size_t last, double* out) {
  if (last - begin < kBlock) return;
  for (; begin + kBlock <= last; begin += kBlock) foldedBlock<kOdd, kBlock>(z, v, half, begin, out);
  if (begin < last) {
    foldedBlock<kOdd, kBlock>(z, v, half, last - kBlock, out);
    begin = last;
  }
}

// out[i] = v[0] z[i] + sum_{k=1..half} v[k] (z[i + k] + z[i - k]) (kOdd: v[k] (z[i + k] -
// z[i - k])) for i in [first, last), each window inside z: blocks of 1024, 128 or 16 outputs,
// then single outputs.
template <bool kOdd>
void foldedConvolution(std::span<const double> z, std::span<const double> v, std::size_t first,
                       std::size_t last, std::span<double> out) {
  const std::size_t half = v.size() - 1;
  assert(first >= half && last + half <= z.size() && out.size() >= last);
  const double* zp = z.data();
  const double* vp = v.data();
  double* op = out.data();
  std::size_t begin = first;
  foldedBlocks<kOdd, 1024>(zp, vp, half, begin, last, op);
  foldedBlocks<kOdd, 128>(zp, vp, half, begin, last, op);
  foldedBlocks<kOdd, 16>(zp, vp, half, begin, last, op);
  for (std::size_t i = begin; i < last; ++i) {
    double acc = vp[0] * zp[i];
    for (std::size_t k = 1; k <= half; ++k) {
      acc += vp[k] * (kOdd ? zp[i + k] - zp[i - k] : zp[i + k] + zp[i - k]);
    }
    op[i] = acc;
  }
}

// Scratch buffers of the filters, reused across the rows of a field.
struct FilterScratch {
  std::vector<double> padded, t0, t1;
};

// The first-order Gaussian regression for outputs [first, last) of z: the value at i of the
// least-squares line through the samples of i's window that exist, with the window's weights.
// The weighted sums of z and k z come from folded convolutions of a copy of z padded with zeros
// (a missing sample weighs nothing); the sums of the weights themselves from the prefix sums.
void regressionInto(std::span<const double> z, const GaussianKernel& kern, std::size_t first,
                    std::size_t last, FilterScratch& scratch, std::span<double> out) {
  const std::size_t n = z.size();
  const std::size_t half = kern.half;
  const std::size_t count = last - first;
  // padded[j] = z[first - half + j] where that exists, else 0.
  scratch.padded.assign(count + 2 * half, 0.0);
  const std::size_t copy_begin = first > half ? first - half : 0;
  const std::size_t copy_end = std::min(n, last + half);
  std::copy(z.begin() + static_cast<std::ptrdiff_t>(copy_begin),
            z.begin() + static_cast<std::ptrdiff_t>(copy_end),
            scratch.padded.begin() + static_cast<std::ptrdiff_t>(copy_begin + half - first));
  scratch.t0.resize(scratch.padded.size());
  scratch.t1.resize(scratch.padded.size());
  foldedConvolution<false>(scratch.padded, kern.w, half, half + count, scratch.t0);
  foldedConvolution<true>(scratch.padded, kern.kw, half, half + count, scratch.t1);
  for (std::size_t i = first; i < last; ++i) {
    const auto lo = -static_cast<std::ptrdiff_t>(std::min(half, i));
    const auto hi = static_cast<std::ptrdiff_t>(std::min(half, n - 1 - i));
    const double t0 = scratch.t0[i - first + half], t1 = scratch.t1[i - first + half];
    const double s0 = kern.s0(lo, hi), s1 = kern.s1(lo, hi), s2 = kern.s2(lo, hi);
    const double det = s0 * s2 - s1 * s1;
    // A single sample has no slope to fit.
    out[i] = det > 1e-12 * s0 * s2 ? (s2 * t0 - s1 * t1) / det : t0 / s0;
  }
}

// The mean line of z into out (same size): the convolution where the whole window lies in z, the
// regression where it is cut short.
void meanLineInto(std::span<const double> z, const GaussianKernel& kern, FilterScratch& scratch,
                  std::span<double> out) {
  const std::size_t n = z.size();
  if (n == 0) return;
  const std::size_t half = kern.half;
  if (n > 2 * half) {
    foldedConvolution<false>(z, kern.w, half, n - half, out);
    regressionInto(z, kern, 0, half, scratch, out);
    regressionInto(z, kern, n - half, n, scratch, out);
  } else {
    regressionInto(z, kern, 0, n, scratch, out);
  }
}

// The circular convolution of a periodic z (z[n] = z[0]) into out, through a copy of z extended
// by half a window at each end.
void periodicMeanLineInto(std::span<const double> z, const GaussianKernel& kern,
                          FilterScratch& scratch, std::span<double> out) {
  const std::size_t n = z.size();
  const std::size_t half = kern.half;
  scratch.padded.resize(n + 2 * half);
  scratch.t0.resize(n + 2 * half);
  const std::size_t shift = n - half % n;  // padded[j] = z[(j - half) mod n]
  for (std::size_t j = 0; j < scratch.padded.size(); ++j) scratch.padded[j] = z[(j + shift) % n];
  foldedConvolution<false>(scratch.padded, kern.w, half, half + n, scratch.t0);
  std::copy_n(scratch.t0.begin() + static_cast<std::ptrdiff_t>(half), n, out.begin());
}

// Accumulates the statistics of residuals (mm).
struct Moments {
  double abs_sum = 0.0, square_sum = 0.0;
  double max = -std::numeric_limits<double>::infinity();
  double min = std::numeric_limits<double>::infinity();
  std::size_t count = 0;

  void add(double r) {
    abs_sum += std::abs(r);
    square_sum += r * r;
    max = std::max(max, r);
    min = std::min(min, r);
    ++count;
  }
};

constexpr double kUmPerMm = 1000.0;

}  // namespace

std::vector<double> gaussianMeanLine(std::span<const double> heights_mm, double spacing_mm,
                                     double cutoff_mm) {
  assert(std::isfinite(spacing_mm) && spacing_mm > 0.0);
  assert(std::isfinite(cutoff_mm) && cutoff_mm > 0.0);
  std::vector<double> out(heights_mm.size());
  if (heights_mm.empty()) return out;
  const GaussianKernel kern = gaussianKernel(spacing_mm, cutoff_mm, heights_mm.size() - 1);
  FilterScratch scratch;
  meanLineInto(heights_mm, kern, scratch, out);
  return out;
}

Result<ProfileRoughness> profileRoughness(std::span<const double> heights_mm, double spacing_mm,
                                          const RoughnessSettings& settings) {
  if (auto p = positiveProblem("spacing_mm", spacing_mm); !p.empty()) return Error{p};
  if (auto p = positiveProblem("settings.cutoff_mm", settings.cutoff_mm); !p.empty()) {
    return Error{p};
  }
  const int sl = settings.sampling_lengths;
  if (sl < 1 || sl > kMaxSamplingLengths) {
    return Error{"settings.sampling_lengths: " + std::to_string(sl) + " must be in [1, " +
                 std::to_string(kMaxSamplingLengths) + "]"};
  }
  const double ratio = settings.cutoff_mm / spacing_mm;
  if (!(ratio >= kMinSamplesPerCutoff)) {
    return Error{"settings.cutoff_mm: " + formatNumber(settings.cutoff_mm) + " spans " +
                 formatNumber(ratio, 6) + " samples at spacing_mm " + formatNumber(spacing_mm) +
                 "; the Gaussian filter needs at " + "least " +
                 formatNumber(kMinSamplesPerCutoff, 6) + " samples per cut-off"};
  }
  const std::size_t n = heights_mm.size();
  const double per_length = std::round(ratio);  // samples per sampling length
  const double needed = (sl + 1) * per_length;
  if (!(static_cast<double>(n) >= needed)) {
    return Error{
        "heights_mm: " + std::to_string(n) + " samples cover " +
        formatNumber(static_cast<double>(n) * spacing_mm, 6) + " mm; the evaluation length " +
        "needs " + formatNumber((sl + 1) * settings.cutoff_mm, 6) + " mm (" + std::to_string(sl) +
        " x " + formatNumber(settings.cutoff_mm) + " mm cut-off plus one cut-off of run-out), " +
        formatNumber(needed, 6) + " samples at spacing_mm " + formatNumber(spacing_mm)};
  }
  if (const std::size_t bad = firstNonFinite(heights_mm); bad < n) {
    return Error{"heights_mm[" + std::to_string(bad) + "]: " + formatNumber(heights_mm[bad]) +
                 " is not a finite number"};
  }

  const std::vector<double> mean_line =
      gaussianMeanLine(heights_mm, spacing_mm, settings.cutoff_mm);
  const auto length = static_cast<std::size_t>(per_length);
  const std::size_t evaluated = static_cast<std::size_t>(sl) * length;
  const std::size_t start = (n - evaluated) / 2;
  Moments all;
  double peak_sum = 0.0, valley_sum = 0.0;
  for (int s = 0; s < sl; ++s) {
    Moments part;
    const std::size_t begin = start + static_cast<std::size_t>(s) * length;
    for (std::size_t i = begin; i < begin + length; ++i) {
      const double r = heights_mm[i] - mean_line[i];
      part.add(r);
      all.add(r);
    }
    peak_sum += part.max;
    valley_sum += -part.min;
  }
  ProfileRoughness out;
  const auto count = static_cast<double>(all.count);
  out.Ra_um = all.abs_sum / count * kUmPerMm;
  out.Rq_um = std::sqrt(all.square_sum / count) * kUmPerMm;
  out.Rp_um = peak_sum / sl * kUmPerMm;
  out.Rv_um = valley_sum / sl * kUmPerMm;
  out.Rz_um = out.Rp_um + out.Rv_um;
  out.Rt_um = (all.max - all.min) * kUmPerMm;
  out.cutoff_mm = settings.cutoff_mm;
  out.evaluation_length_mm = count * spacing_mm;
  out.sampling_lengths = sl;
  return out;
}

Result<ArealRoughness> arealRoughness(std::span<const double> heights_mm, int rows, int cols,
                                      double row_spacing_mm, double col_spacing_mm,
                                      bool rows_periodic, double cutoff_mm) {
  if (rows < 1) return Error{"rows: " + std::to_string(rows) + " must be >= 1"};
  if (cols < 1) return Error{"cols: " + std::to_string(cols) + " must be >= 1"};
  const auto nr = static_cast<std::size_t>(rows);
  const auto nc = static_cast<std::size_t>(cols);
  if (nr * nc != heights_mm.size()) {
    return Error{"heights_mm: " + std::to_string(heights_mm.size()) + " values; rows x cols is " +
                 std::to_string(rows) + " x " + std::to_string(cols) + " = " +
                 std::to_string(nr * nc)};
  }
  if (auto p = positiveProblem("row_spacing_mm", row_spacing_mm); !p.empty()) return Error{p};
  if (auto p = positiveProblem("col_spacing_mm", col_spacing_mm); !p.empty()) return Error{p};
  if (auto p = positiveProblem("cutoff_mm", cutoff_mm); !p.empty()) return Error{p};
  if (const std::size_t bad = firstNonFinite(heights_mm); bad < heights_mm.size()) {
    return Error{"heights_mm[" + std::to_string(bad) + "] (row " + std::to_string(bad / nc) +
                 ", column " + std::to_string(bad % nc) + "): " + formatNumber(heights_mm[bad]) +
                 " is not a finite number"};
  }

  // How each direction is filtered, and the border it leaves out of the evaluation.
  struct Direction {
    bool gaussian = false;
    std::size_t border = 0;
  };
  constexpr double kSlack = 1.0 - 1e-9;  // count * spacing == 2 cutoff up to rounding counts
  const auto plan = [&](const char* field, std::size_t count, double spacing, bool periodic,
                        Direction& d) -> std::string {
    const double extent = static_cast<double>(count) * spacing;
    d.gaussian = periodic ? extent >= cutoff_mm * kSlack : extent >= 2.0 * cutoff_mm * kSlack;
    if (!d.gaussian) return {};
    const double ratio = cutoff_mm / spacing;
    if (!(ratio >= kMinSamplesPerCutoff)) {
      return std::string(field) + ": " + formatNumber(spacing) + " gives " +
             formatNumber(ratio, 6) + " samples per cut-off (cutoff_mm " + formatNumber(cutoff_mm) +
             "); the Gaussian filter " + "needs at least " + formatNumber(kMinSamplesPerCutoff, 6);
    }
    if (!periodic) d.border = static_cast<std::size_t>(std::round(0.5 * ratio));
    return {};
  };
  Direction along_x, along_y;
  if (auto p = plan("col_spacing_mm", nc, col_spacing_mm, false, along_x); !p.empty()) {
    return Error{p};
  }
  if (auto p = plan("row_spacing_mm", nr, row_spacing_mm, rows_periodic, along_y); !p.empty()) {
    return Error{p};
  }

  // The mean surface: along each row, then across the rows.
  std::vector<double> mean(heights_mm.size());
  FilterScratch scratch;
  if (along_x.gaussian) {
    const GaussianKernel kern = gaussianKernel(col_spacing_mm, cutoff_mm, nc - 1);
    for (std::size_t r = 0; r < nr; ++r) {
      meanLineInto(heights_mm.subspan(r * nc, nc), kern, scratch,
                   std::span(mean).subspan(r * nc, nc));
    }
  } else {
    for (std::size_t r = 0; r < nr; ++r) {
      double sum = 0.0;
      for (std::size_t c = 0; c < nc; ++c) sum += heights_mm[r * nc + c];
      std::fill_n(mean.begin() + static_cast<std::ptrdiff_t>(r * nc), nc,
                  sum / static_cast<double>(nc));
    }
  }
  {
    std::vector<double> column(nr), filtered(nr);
    const GaussianKernel kern = along_y.gaussian ? gaussianKernel(row_spacing_mm, cutoff_mm,
                                                                  rows_periodic ? 2 * nr : nr - 1)
                                                 : GaussianKernel{};
    for (std::size_t c = 0; c < nc; ++c) {
      for (std::size_t r = 0; r < nr; ++r) column[r] = mean[r * nc + c];
      if (!along_y.gaussian) {
        double sum = 0.0;
        for (double v : column) sum += v;
        std::fill(filtered.begin(), filtered.end(), sum / static_cast<double>(nr));
      } else if (rows_periodic) {
        periodicMeanLineInto(column, kern, scratch, filtered);
      } else {
        meanLineInto(column, kern, scratch, filtered);
      }
      for (std::size_t r = 0; r < nr; ++r) mean[r * nc + c] = filtered[r];
    }
  }

  Moments all;
  for (std::size_t r = along_y.border; r < nr - along_y.border; ++r) {
    for (std::size_t c = along_x.border; c < nc - along_x.border; ++c) {
      all.add(heights_mm[r * nc + c] - mean[r * nc + c]);
    }
  }
  ArealRoughness out;
  const auto count = static_cast<double>(all.count);
  out.Sa_um = all.abs_sum / count * kUmPerMm;
  out.Sq_um = std::sqrt(all.square_sum / count) * kUmPerMm;
  out.Sp_um = all.max * kUmPerMm;
  out.Sv_um = -all.min * kUmPerMm;
  out.Sz_um = out.Sp_um + out.Sv_um;
  out.evaluated_rows = static_cast<int>(nr - 2 * along_y.border);
  out.evaluated_cols = static_cast<int>(nc - 2 * along_x.border);
  return out;
}

Result<SpectralPeak> dominantFrequency(std::span<const double> samples, double sample_rate,
                                       double min_frequency, double max_frequency) {
  const std::size_t n = samples.size();
  if (n < kMinSpectrumSamples || n > kMaxSpectrumSamples) {
    return Error{"samples: " + std::to_string(n) + " values; from " +
                 std::to_string(kMinSpectrumSamples) + " to " +
                 std::to_string(kMaxSpectrumSamples) + " are taken"};
  }
  if (auto p = positiveProblem("sample_rate", sample_rate); !p.empty()) return Error{p};
  if (!std::isfinite(min_frequency) || min_frequency < 0.0) {
    return Error{"min_frequency: " + formatNumber(min_frequency) + " must be finite and >= 0"};
  }
  const double nyquist = 0.5 * sample_rate;
  if (!std::isfinite(max_frequency) || !(max_frequency > min_frequency)) {
    return Error{"max_frequency: " + formatNumber(max_frequency) +
                 " must be finite and > min_frequency (" + formatNumber(min_frequency) + ")"};
  }
  if (max_frequency > nyquist) {
    return Error{"max_frequency: " + formatNumber(max_frequency) +
                 " is above the Nyquist frequency " + formatNumber(nyquist, 6) + " (sample_rate " +
                 formatNumber(sample_rate) + " / 2)"};
  }
  if (const std::size_t bad = firstNonFinite(samples); bad < n) {
    return Error{"samples[" + std::to_string(bad) + "]: " + formatNumber(samples[bad]) +
                 " is not a finite number"};
  }
  const std::size_t size = std::bit_ceil(8 * n);
  const double bin = sample_rate / static_cast<double>(size);
  const auto first_bin = static_cast<std::size_t>(std::ceil(min_frequency / bin));
  const auto last_bin =
      std::min(static_cast<std::size_t>(std::floor(max_frequency / bin)), size / 2);
  if (first_bin > last_bin) {
    return Error{"min_frequency, max_frequency: [" + formatNumber(min_frequency) + ", " +
                 formatNumber(max_frequency) + "] holds no frequency bin (bins every " +
                 formatNumber(bin, 6) + ")"};
  }

  // Remove the least-squares line, window, pad, transform.
  const double tm = 0.5 * static_cast<double>(n - 1);
  double mean = 0.0, stt = 0.0, sty = 0.0;
  for (double v : samples) mean += v;
  mean /= static_cast<double>(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) - tm;
    stt += t * t;
    sty += t * (samples[i] - mean);
  }
  const double slope = sty / stt;
  std::vector<std::complex<double>> spectrum(size);
  double window_sum = 0.0;
  const double step = 2.0 * std::numbers::pi / static_cast<double>(n - 1);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i);
    const double w = 0.5 - 0.5 * std::cos(step * t);
    window_sum += w;
    spectrum[i] = w * (samples[i] - mean - slope * (t - tm));
  }
  fft(spectrum);

  std::size_t best = first_bin;
  double best_magnitude = -1.0;
  for (std::size_t k = first_bin; k <= last_bin; ++k) {
    const double m = std::abs(spectrum[k]);
    if (m > best_magnitude) {
      best_magnitude = m;
      best = k;
    }
  }
  double offset = 0.0;
  double magnitude = best_magnitude;
  if (best > 0 && best < size / 2) {
    const double below = std::abs(spectrum[best - 1]);
    const double above = std::abs(spectrum[best + 1]);
    if (below > 0.0 && above > 0.0 && best_magnitude >= below && best_magnitude >= above) {
      const double a = std::log(below), b = std::log(best_magnitude), c = std::log(above);
      const double curvature = a - 2.0 * b + c;
      if (curvature < 0.0) {
        offset = std::clamp(0.5 * (a - c) / curvature, -0.5, 0.5);
        magnitude = std::exp(b - 0.25 * (a - c) * offset);
      }
    }
  }
  return SpectralPeak{(static_cast<double>(best) + offset) * bin, 2.0 * magnitude / window_sum};
}

ProfileRoughness meanOverProfiles(std::span<const ProfileRoughness> profiles) {
  ProfileRoughness m;
  if (profiles.empty()) return m;
  const auto n = static_cast<double>(profiles.size());
  for (const ProfileRoughness& r : profiles) {
    m.Ra_um += r.Ra_um / n;
    m.Rq_um += r.Rq_um / n;
    m.Rz_um += r.Rz_um / n;
    m.Rp_um += r.Rp_um / n;
    m.Rv_um += r.Rv_um / n;
    m.Rt_um = std::max(m.Rt_um, r.Rt_um);
  }
  m.cutoff_mm = profiles.back().cutoff_mm;
  m.evaluation_length_mm = profiles.back().evaluation_length_mm;
  m.sampling_lengths = profiles.back().sampling_lengths;
  return m;
}

}  // namespace dextwin::sim
