// Surface roughness of profiles and height fields: the ISO 16610-21 Gaussian mean line, profile
// parameters Ra, Rq, Rz, Rt, Rp, Rv (ISO 4287 / ISO 21920-2 style), areal parameters Sa, Sq, Sz,
// Sp, Sv (ISO 25178-2 style), and the dominant periodic component of a signal (chatter marks).
//
// Heights are offsets from the nominal surface in mm (positive out of the material); the
// parameters are reported in um.
#pragma once

#include "dextwin/sim/core/error.h"

#include <span>
#include <vector>

namespace dextwin::sim {

// A cut-off needs at least this many samples for the Gaussian filter to mean anything (the
// discrete weighting function then matches the continuous transmission to better than 1e-7).
inline constexpr double kMinSamplesPerCutoff = 5.0;

// The filter and the evaluation length of a profile measurement.
struct RoughnessSettings {
  double cutoff_mm = 0.8;    // lambda_c of the ISO 16610-21 Gaussian profile filter
  int sampling_lengths = 5;  // evaluation length = sampling_lengths * cutoff (ISO 4287/4288)
};

// Parameters of the roughness profile (the heights minus their Gaussian mean line), um. Peaks
// and valleys are measured from the mean line; Rp, Rv and Rz are means over the sampling lengths
// (so Rz = Rp + Rv), Rt is taken over the whole evaluation length (Rt >= Rz).
struct ProfileRoughness {
  double Ra_um = 0;  // arithmetic mean of |r(x)| over the evaluation length
  double Rq_um = 0;  // root mean square of r(x) over the evaluation length
  double Rz_um = 0;  // mean over the sampling lengths of (highest peak + deepest valley) in each
  double Rt_um = 0;  // highest peak + deepest valley over the evaluation length
  double Rp_um = 0;  // mean over the sampling lengths of the highest peak in each
  double Rv_um = 0;  // mean over the sampling lengths of the deepest valley in each (>= 0)
  double cutoff_mm = 0;
  double evaluation_length_mm = 0;  // sampling_lengths * (samples per sampling length) * spacing
  int sampling_lengths = 0;
};

// A surface's figures from several of its profiles (same cut-off and length): Ra, Rq, Rz, Rp
// and Rv averaged, Rt the largest (ISO 4287's Rt is the extreme over what was measured).
ProfileRoughness meanOverProfiles(std::span<const ProfileRoughness> profiles);

// The Gaussian mean line of a profile sampled every spacing_mm (ISO 16610-21): the convolution
// with the weighting function s(x) = exp(-pi (x / (alpha cutoff))^2) / (alpha cutoff),
// alpha = sqrt(ln 2 / pi), whose transmission of a sine of wavelength lambda is
// exp(-pi (alpha cutoff / lambda)^2): 50 % at the cut-off. The weights are sampled at the
// sample positions, truncated at +-ceil(cutoff / spacing) samples (where s has fallen to 7e-7 of
// its peak; at most n - 1) and normalised to sum to one.
//
// End effects: where the truncated window runs past an end of the profile, the mean line at that
// point is the first-order Gaussian regression instead (ISO 16610-31 style): the value at the
// point of the straight line fitted by least squares with the same weights over the samples
// that exist. In the interior that is exactly the convolution (the weights are symmetric); near
// the ends it keeps a constant and a linear trend exact, where renormalising the weights alone
// would bend the mean line towards the end. Cost O(n * cutoff / spacing).
//
// Preconditions: spacing_mm and cutoff_mm finite and > 0 (asserted); a non-finite height spreads
// over its window (profileRoughness rejects it).
std::vector<double> gaussianMeanLine(std::span<const double> heights_mm, double spacing_mm,
                                     double cutoff_mm);

// Roughness parameters of a profile of heights (mm) sampled every spacing_mm. The roughness
// profile is the heights minus their Gaussian mean line (gaussianMeanLine). Each sampling length
// is L = round(cutoff / spacing) samples; the evaluation length is the central
// sampling_lengths * L samples, and the samples outside it (at least half a cut-off at each
// end, the run-in and run-out) are filtered but not evaluated. So the profile must hold at least
// (sampling_lengths + 1) * L samples. Means are means of the samples (rectangle rule).
//
// Errors: spacing_mm or settings.cutoff_mm not finite and > 0, settings.sampling_lengths < 1 or
// above 1000, a cut-off of fewer than kMinSamplesPerCutoff samples, a profile too short for the
// evaluation length plus run-out, a non-finite height (its index named).
Result<ProfileRoughness> profileRoughness(std::span<const double> heights_mm, double spacing_mm,
                                          const RoughnessSettings& settings = {});

// Areal parameters of the roughness surface (the heights minus their mean surface), um.
struct ArealRoughness {
  double Sa_um = 0;        // arithmetic mean of |s(x, y)| over the evaluation area
  double Sq_um = 0;        // root mean square of s(x, y) over the evaluation area
  double Sz_um = 0;        // Sp + Sv
  double Sp_um = 0;        // maximum peak height
  double Sv_um = 0;        // maximum pit depth (>= 0)
  int evaluated_rows = 0;  // the evaluation area, in samples (see arealRoughness)
  int evaluated_cols = 0;
};

// Areal roughness of a height field of rows x cols samples, row-major (heights_mm[r * cols + c]
// at x = c * col_spacing_mm along a row, y = r * row_spacing_mm across the rows). With
// rows_periodic, row rows - 1 neighbours row 0 (the angular direction of an unwrapped cylinder:
// rows * row_spacing_mm is the circumference).
//
// The mean surface is a separable Gaussian filter with the profile filter's weighting function
// and cut-off (cutoff_mm), direction by direction:
// - along a row (x) and, without rows_periodic, across the rows (y): where the field spans at
//   least two cut-offs (count * spacing >= 2 cutoff_mm), the Gaussian mean line of
//   gaussianMeanLine, and half a cut-off (round(cutoff / (2 spacing)) samples) at each end is left
//   out of the evaluation area, as for a profile; where it spans less, the mean along that
//   direction, and every sample is evaluated;
// - across the rows with rows_periodic: where the circumference is at least one cut-off, the
//   circular Gaussian convolution (no ends, every row evaluated); else the mean along it.
//
// Errors: rows or cols < 1, rows * cols != heights_mm.size(), a spacing or cutoff_mm not finite
// and > 0, a cut-off of fewer than kMinSamplesPerCutoff samples along a filtered direction, a
// non-finite height (its index, row and column named).
Result<ArealRoughness> arealRoughness(std::span<const double> heights_mm, int rows, int cols,
                                      double row_spacing_mm, double col_spacing_mm,
                                      bool rows_periodic, double cutoff_mm);

// The strongest periodic component of a signal.
struct SpectralPeak {
  double frequency = 0;  // cycles per unit of the sampling variable (Hz for time, 1/mm for x)
  double amplitude = 0;  // of the sinusoid, in the signal's unit
};

// The strongest periodic component of samples taken uniformly at sample_rate (samples per unit:
// per second, per mm) with frequency in [min_frequency, max_frequency] (same unit: Hz, 1/mm).
// The least-squares straight line is removed, a Hann window applied, the signal zero-padded to a
// power of two at least 8 times its length and transformed (radix-2 FFT); the largest magnitude
// among the bins in the range is refined by a parabola through the log-magnitudes of it and its
// neighbours (when it is a local maximum), which places the frequency to a small fraction of a
// bin and corrects the amplitude for the window's coherent gain and the scalloping.
//
// Errors: fewer than 8 or more than 2^22 samples, a non-finite sample (its index named),
// sample_rate not finite and > 0, min_frequency < 0, max_frequency <= min_frequency or above the
// Nyquist frequency sample_rate / 2, or a range so narrow that it holds no bin.
Result<SpectralPeak> dominantFrequency(std::span<const double> samples, double sample_rate,
                                       double min_frequency, double max_frequency);

}  // namespace dextwin::sim
