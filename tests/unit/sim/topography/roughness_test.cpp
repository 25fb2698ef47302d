// Roughness: profile parameters of a sine and of the ideal turning profile against closed forms
// and an independent integration, the Gaussian filter's transmission and end handling, the
// dominant frequency of a two-tone signal, areal parameters with and without periodic rows, and
// that every bad input is named with its value.
#include "dextwin/sim/topography/roughness.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

namespace dextwin::sim {
namespace {

constexpr double kPi = std::numbers::pi;

// Samples of a sine of amplitude a_mm and wavelength lambda_mm, every spacing_mm.
std::vector<double> sineProfile(std::size_t n, double spacing_mm, double a_mm, double lambda_mm,
                                double phase = 0.0) {
  std::vector<double> z(n);
  for (std::size_t i = 0; i < n; ++i) {
    z[i] = a_mm * std::sin(2.0 * kPi * static_cast<double>(i) * spacing_mm / lambda_mm + phase);
  }
  return z;
}

// The ideal turning profile: circular arcs of nose radius r_mm every feed_mm, sampled at
// per_feed samples per feed (so every cusp and every arc bottom is a sample).
std::vector<double> turningProfile(std::size_t n, double r_mm, double feed_mm, int per_feed) {
  const double dx = feed_mm / per_feed;
  std::vector<double> z(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double u =
        static_cast<double>(i % static_cast<std::size_t>(per_feed)) * dx - 0.5 * feed_mm;
    z[i] = r_mm - std::sqrt(r_mm * r_mm - u * u);
  }
  return z;
}

// The amplitude of the sinusoid of wavelength lambda_mm fitted by least squares to
// r[first, last) (samples every spacing_mm from index 0).
double fittedAmplitude(const std::vector<double>& r, std::size_t first, std::size_t last,
                       double spacing_mm, double lambda_mm) {
  double ss = 0, sc = 0, cc = 0, ys = 0, yc = 0;
  for (std::size_t i = first; i < last; ++i) {
    const double t = 2.0 * kPi * static_cast<double>(i) * spacing_mm / lambda_mm;
    const double s = std::sin(t), c = std::cos(t);
    ss += s * s;
    sc += s * c;
    cc += c * c;
    ys += r[i] * s;
    yc += r[i] * c;
  }
  const double det = ss * cc - sc * sc;
  const double a = (ys * cc - yc * sc) / det;
  const double b = (yc * ss - ys * sc) / det;
  return std::hypot(a, b);
}

// The fraction of a sine's amplitude left in the roughness profile (heights minus the Gaussian
// mean line), measured away from the ends of the profile.
double keptFraction(double lambda_mm, double cutoff_mm) {
  const double dx = cutoff_mm / 1000;  // 1000 samples per cut-off
  const std::size_t n = 12000;
  const std::vector<double> z = sineProfile(n, dx, 1.0, lambda_mm, 0.4);
  const std::vector<double> m = gaussianMeanLine(z, dx, cutoff_mm);
  std::vector<double> r(n);
  for (std::size_t i = 0; i < n; ++i) r[i] = z[i] - m[i];
  return fittedAmplitude(r, 1100, n - 1100, dx, lambda_mm);
}

void expectError(const std::string& message, const std::string& expected) {
  EXPECT_NE(message.find(expected), std::string::npos)
      << "message: " << message << "\nexpected to contain: " << expected;
}

TEST(ProfileRoughness, SineMatchesClosedForms) {
  // A = 2 um, wavelength 0.08 mm (lambda_c / 10: the mean line passes 2^-100 of it), 160 samples
  // a period; the 4 mm evaluation length holds 50 whole periods and samples every crest.
  const double a_mm = 0.002;
  const std::vector<double> z = sineProfile(9600, 0.0005, a_mm, 0.08);
  const Result<ProfileRoughness> r = profileRoughness(z, 0.0005);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const double a_um = a_mm * 1000;
  EXPECT_NEAR(r->Ra_um, 2 * a_um / kPi, 0.005 * 2 * a_um / kPi);
  EXPECT_NEAR(r->Rq_um, a_um / std::sqrt(2.0), 0.005 * a_um / std::sqrt(2.0));
  EXPECT_NEAR(r->Rt_um, 2 * a_um, 0.005 * 2 * a_um);
  EXPECT_NEAR(r->Rz_um, 2 * a_um, 0.005 * 2 * a_um);
  EXPECT_NEAR(r->Rp_um, a_um, 0.005 * a_um);
  EXPECT_NEAR(r->Rv_um, a_um, 0.005 * a_um);
  EXPECT_DOUBLE_EQ(r->Rz_um, r->Rp_um + r->Rv_um);
  EXPECT_EQ(r->sampling_lengths, 5);
  EXPECT_DOUBLE_EQ(r->cutoff_mm, 0.8);
  EXPECT_NEAR(r->evaluation_length_mm, 4.0, 1e-9);
}

TEST(ProfileRoughness, TurningProfileMatchesIntegration) {
  // Nose radius 0.8 mm, feed 0.14 mm, 200 samples a feed over 6 mm.
  const double r_mm = 0.8, f_mm = 0.14;
  const int per_feed = 200;
  const double dx = f_mm / per_feed;
  const std::vector<double> z = turningProfile(8572, r_mm, f_mm, per_feed);
  const Result<ProfileRoughness> p = profileRoughness(z, dx);
  ASSERT_TRUE(p.ok()) << p.error().message;

  // Rt: the cusp height r - sqrt(r^2 - f^2 / 4) = 3.068 um.
  const double rt_um = (r_mm - std::sqrt(r_mm * r_mm - f_mm * f_mm / 4)) * 1000;
  EXPECT_NEAR(rt_um, 3.068, 0.0005);
  EXPECT_NEAR(p->Rt_um, rt_um, 0.005 * rt_um);
  EXPECT_NEAR(p->Rz_um, rt_um, 0.005 * rt_um);  // every sampling length holds whole arcs

  // Ra by an independent midpoint integration of one period (200 000 points): the mean height,
  // then the mean of |height - mean|.
  const int k = 200000;
  std::vector<double> h(k);
  double mean = 0;
  for (int i = 0; i < k; ++i) {
    const double u = (i + 0.5) / k * f_mm - 0.5 * f_mm;
    h[static_cast<std::size_t>(i)] = r_mm - std::sqrt(r_mm * r_mm - u * u);
    mean += h[static_cast<std::size_t>(i)];
  }
  mean /= k;
  double ra_mm = 0, rq2 = 0;
  for (double v : h) {
    ra_mm += std::abs(v - mean);
    rq2 += (v - mean) * (v - mean);
  }
  const double ra_um = ra_mm / k * 1000;
  const double rq_um = std::sqrt(rq2 / k) * 1000;
  EXPECT_NEAR(ra_um, 0.787, 0.001);  // 0.78704 um; the textbook f^2 / (18 sqrt(3) r) = 0.786 um
  // 4 mm is 28.57 feeds: the part period at the ends moves Ra by up to 0.3 % with the phase.
  EXPECT_NEAR(p->Ra_um, ra_um, 0.005 * ra_um);
  EXPECT_NEAR(p->Rq_um, rq_um, 0.005 * rq_um);
}

TEST(GaussianFilter, TransmissionAtAndAroundTheCutoff) {
  const double cutoff_mm = 0.8;
  // At lambda_c the mean line takes half: 50 % +- 1 % stays (the sampled filter: 0.5 +- 1e-6).
  EXPECT_NEAR(keptFraction(cutoff_mm, cutoff_mm), 0.5, 0.01);
  EXPECT_NEAR(keptFraction(cutoff_mm, cutoff_mm), 0.5, 1e-6);
  // Long waves: 1 - 2^-(lambda_c / lambda)^2 stays. At 5 lambda_c that is 2.73 % (not under 2 %,
  // which takes lambda > 5.86 lambda_c); at 6 lambda_c 1.91 %.
  EXPECT_NEAR(keptFraction(5 * cutoff_mm, cutoff_mm), 1 - std::exp2(-1.0 / 25), 1e-4);
  EXPECT_LT(keptFraction(6 * cutoff_mm, cutoff_mm), 0.02);
  EXPECT_LT(keptFraction(10 * cutoff_mm, cutoff_mm), 0.0075);
  // Short waves pass: at lambda_c / 5 the mean line takes 2^-25.
  EXPECT_GT(keptFraction(cutoff_mm / 5, cutoff_mm), 0.99);
  EXPECT_NEAR(keptFraction(cutoff_mm / 5, cutoff_mm), 1.0, 1e-6);
}

TEST(GaussianFilter, HalfAmplitudeAtCutoffInProfileRq) {
  // The same through profileRoughness: 5 whole periods of lambda_c in the evaluation length.
  const double dx = 0.0008;
  const std::vector<double> z = sineProfile(8000, dx, 0.001, 0.8);
  const Result<ProfileRoughness> r = profileRoughness(z, dx);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_NEAR(r->Rq_um / (1.0 / std::sqrt(2.0)), 0.5, 0.01);
}

TEST(GaussianFilter, ConstantAndLinearTrendAreRemovedUpToTheEnds) {
  // The shortest profile that holds the evaluation length: 4.8 mm at 1 um.
  const double dx = 0.001;
  const std::size_t n = 4800;
  std::vector<double> z(n);
  for (std::size_t i = 0; i < n; ++i) z[i] = 0.25 + 0.003 * static_cast<double>(i) * dx;
  const std::vector<double> m = gaussianMeanLine(z, dx, 0.8);
  double worst_mm = 0;
  for (std::size_t i = 0; i < n; ++i) worst_mm = std::max(worst_mm, std::abs(z[i] - m[i]));
  EXPECT_LT(worst_mm, 1e-12);  // the regression keeps the line exact at the ends too

  const Result<ProfileRoughness> r = profileRoughness(z, dx);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_LT(r->Ra_um, 1e-6);  // 1e-9 mm
  EXPECT_LT(r->Rt_um, 1e-6);
  EXPECT_LT(r->Rz_um, 1e-6);

  std::vector<double> c(n, -0.125);
  const Result<ProfileRoughness> rc = profileRoughness(c, dx);
  ASSERT_TRUE(rc.ok()) << rc.error().message;
  EXPECT_LT(rc->Rq_um, 1e-6);
  EXPECT_LT(rc->Rt_um, 1e-6);
}

TEST(GaussianFilter, ShortAndTinyProfiles) {
  EXPECT_TRUE(gaussianMeanLine({}, 0.001, 0.8).empty());
  const std::vector<double> one = {0.5};
  EXPECT_EQ(gaussianMeanLine(one, 0.001, 0.8), one);
  // Shorter than the window: the regression line through all samples, a line kept exactly.
  const std::vector<double> line = {1.0, 1.5, 2.0, 2.5, 3.0};
  const std::vector<double> m = gaussianMeanLine(line, 0.001, 0.8);
  for (std::size_t i = 0; i < line.size(); ++i) EXPECT_NEAR(m[i], line[i], 1e-12);
}

TEST(ProfileRoughness, HundredThousandSamples) {
  // 70 mm of turning marks at 200 samples a feed (0.7 um); the Gaussian window is 2287 samples;
  // 80 sampling lengths (64 mm) evaluated.
  const double dx = 0.14 / 200;
  const std::vector<double> z = turningProfile(100000, 0.8, 0.14, 200);
  const Result<ProfileRoughness> p =
      profileRoughness(z, dx, {.cutoff_mm = 0.8, .sampling_lengths = 80});
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_NEAR(p->Rt_um, 3.068, 0.005 * 3.068);
  EXPECT_NEAR(p->Ra_um, 0.787, 0.005 * 0.787);
}

TEST(DominantFrequency, FindsTheStrongestToneInTheRange) {
  // 91.93 Hz, amplitude 3 um, and 117.83 Hz, amplitude 1.2 um, on an offset and a drift; 8 kHz
  // for 2 s (natural bins 0.5 Hz, padded to 131072 points: 0.061 Hz).
  const double rate_hz = 8000;
  const std::size_t n = 16000;
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / rate_hz;
    x[i] = 3.0 * std::sin(2 * kPi * 91.93 * t + 0.3) + 1.2 * std::sin(2 * kPi * 117.83 * t + 1.1) +
           40.0 + 5.0 * t;
  }
  const Result<SpectralPeak> p = dominantFrequency(x, rate_hz, 10, 1000);
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_NEAR(p->frequency, 91.93, 0.0005 * 91.93);
  EXPECT_NEAR(p->amplitude, 3.0, 0.02 * 3.0);

  const Result<SpectralPeak> q = dominantFrequency(x, rate_hz, 100, 200);
  ASSERT_TRUE(q.ok()) << q.error().message;
  EXPECT_NEAR(q->frequency, 117.83, 0.0005 * 117.83);
  EXPECT_NEAR(q->amplitude, 1.2, 0.02 * 1.2);
}

TEST(DominantFrequency, SpatialChatterMarks) {
  // A profile's waviness: 0.5 um at wavelength 0.37 mm, sampled at 1 um over 20 mm, next to
  // 1.5 um feed marks at 0.14 mm kept out of the range.
  const double dx = 0.001;
  std::vector<double> z = sineProfile(20000, dx, 0.0005, 0.37);
  const std::vector<double> feed = sineProfile(20000, dx, 0.0015, 0.14, 0.7);
  for (std::size_t i = 0; i < z.size(); ++i) z[i] += feed[i];
  const Result<SpectralPeak> p = dominantFrequency(z, 1 / dx, 0.5, 5.0);  // per mm
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_NEAR(1 / p->frequency, 0.37, 0.0005 * 0.37);
  EXPECT_NEAR(p->amplitude, 0.0005, 0.02 * 0.0005);
}

TEST(ArealRoughness, SineAcrossTheRowsMatchesClosedForms) {
  // z = A sin(2 pi x / lambda), A = 2 um, lambda = 0.1 mm, x along a row: 3000 columns at 1 um
  // (the 0.4 mm borders leave 22 whole periods).
  const double a_mm = 0.002;
  const int cols = 3000;
  const std::vector<double> row = sineProfile(cols, 0.001, a_mm, 0.1);
  const auto field = [&](int rows) {
    std::vector<double> z;
    for (int r = 0; r < rows; ++r) z.insert(z.end(), row.begin(), row.end());
    return z;
  };
  const double a_um = a_mm * 1000;
  // 40 rows 0.01 mm apart (0.4 mm, under two cut-offs: the mean across the rows) and 200 rows
  // (2 mm: Gaussian across the rows too, 40-row borders).
  for (int rows : {40, 200}) {
    const std::vector<double> z = field(rows);
    const Result<ArealRoughness> s = arealRoughness(z, rows, cols, 0.01, 0.001, false, 0.8);
    ASSERT_TRUE(s.ok()) << s.error().message;
    EXPECT_NEAR(s->Sa_um, 2 * a_um / kPi, 0.01 * 2 * a_um / kPi) << rows;
    EXPECT_NEAR(s->Sq_um, a_um / std::sqrt(2.0), 0.01 * a_um / std::sqrt(2.0)) << rows;
    EXPECT_NEAR(s->Sz_um, 2 * a_um, 0.01 * 2 * a_um) << rows;
    EXPECT_DOUBLE_EQ(s->Sz_um, s->Sp_um + s->Sv_um);
    EXPECT_EQ(s->evaluated_cols, 2200);
    EXPECT_EQ(s->evaluated_rows, rows == 40 ? 40 : 120);
  }
}

TEST(ArealRoughness, PeriodicRowsWrap) {
  // An unwrapped cylinder: 360 rows 0.01 mm apart round a 3.6 mm circumference, 1200 columns at
  // 2 um. The field: one wave round the circumference (4.5 lambda_c, amplitude 10 um) plus feed
  // marks along x plus a 3-lobe term that mixes both.
  const int rows = 360, cols = 1200;
  const auto height = [](int r, int c) {
    const double theta = 2 * kPi * r / 360.0;
    const double x = c * 0.002;
    return 0.01 * std::cos(theta) + 0.001 * std::sin(2 * kPi * x / 0.14) +
           0.0005 * std::sin(3 * theta + 2 * kPi * x / 0.3);
  };
  const auto field = [&](int start_row) {
    std::vector<double> z;
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) z.push_back(height((r + start_row) % rows, c));
    }
    return z;
  };
  const Result<ArealRoughness> a = arealRoughness(field(0), rows, cols, 0.01, 0.002, true, 0.8);
  const Result<ArealRoughness> b = arealRoughness(field(97), rows, cols, 0.01, 0.002, true, 0.8);
  ASSERT_TRUE(a.ok()) << a.error().message;
  ASSERT_TRUE(b.ok()) << b.error().message;
  EXPECT_EQ(a->evaluated_rows, rows);  // no border round the circumference
  EXPECT_NEAR(a->Sa_um, b->Sa_um, 1e-12 * a->Sa_um);
  EXPECT_NEAR(a->Sq_um, b->Sq_um, 1e-12 * a->Sq_um);
  EXPECT_NEAR(a->Sz_um, b->Sz_um, 1e-12 * a->Sz_um);

  // The circumferential wave alone: the circular filter leaves 1 - 2^-(lambda_c / C)^2 of it
  // (3.36 %) on every row, as a closed circle must; a filter with ends would not.
  std::vector<double> wave;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) wave.push_back(0.01 * std::cos(2 * kPi * r / rows));
  }
  const Result<ArealRoughness> w = arealRoughness(wave, rows, cols, 0.01, 0.002, true, 0.8);
  ASSERT_TRUE(w.ok()) << w.error().message;
  const double kept = 1 - std::exp2(-(0.8 / 3.6) * (0.8 / 3.6));
  EXPECT_NEAR(w->Sq_um, kept * 10 / std::sqrt(2.0), 0.01 * kept * 10 / std::sqrt(2.0));
}

TEST(RoughnessErrors, ProfileNamesFieldAndValue) {
  const std::vector<double> z(6000, 0.0);
  expectError(profileRoughness(z, -1).error().message, "spacing_mm: -1 must be > 0");
  expectError(profileRoughness(z, std::numeric_limits<double>::quiet_NaN()).error().message,
              "spacing_mm: nan is not a finite number");
  expectError(profileRoughness(z, 0.001, {.cutoff_mm = 0}).error().message,
              "settings.cutoff_mm: 0 must be > 0");
  expectError(profileRoughness(z, 0.001, {.cutoff_mm = 0.8, .sampling_lengths = 0}).error().message,
              "settings.sampling_lengths: 0 must be in [1, 1000]");
  expectError(profileRoughness(z, 0.001, {.cutoff_mm = 0.003}).error().message,
              "settings.cutoff_mm: 0.003 spans 3 samples at spacing_mm 0.001");
  const std::vector<double> short_z(900, 0.0);
  expectError(profileRoughness(short_z, 0.001).error().message,
              "heights_mm: 900 samples cover 0.9 mm; the evaluation length needs 4.8 mm (5 x 0.8 "
              "mm cut-off plus one cut-off of run-out)");
  std::vector<double> bad = z;
  bad[17] = std::numeric_limits<double>::infinity();
  expectError(profileRoughness(bad, 0.001).error().message, "heights_mm[17]: inf is not a finite");
}

TEST(RoughnessErrors, ArealNamesFieldAndValue) {
  const std::vector<double> z(200, 0.0);
  expectError(arealRoughness(z, 0, 200, 0.01, 0.01, false, 0.8).error().message,
              "rows: 0 must be >= 1");
  expectError(arealRoughness(z, 10, -2, 0.01, 0.01, false, 0.8).error().message,
              "cols: -2 must be >= 1");
  expectError(arealRoughness(z, 10, 15, 0.01, 0.01, false, 0.8).error().message,
              "heights_mm: 200 values; rows x cols is 10 x 15 = 150");
  expectError(arealRoughness(z, 10, 20, 0, 0.01, false, 0.8).error().message,
              "row_spacing_mm: 0 must be > 0");
  expectError(arealRoughness(z, 10, 20, 0.01, std::numeric_limits<double>::infinity(), false, 0.8)
                  .error()
                  .message,
              "col_spacing_mm: inf is not a finite number");
  expectError(arealRoughness(z, 10, 20, 0.01, 0.01, false, -0.8).error().message,
              "cutoff_mm: -0.8 must be > 0");
  std::vector<double> bad = z;
  bad[2 * 20 + 3] = std::numeric_limits<double>::quiet_NaN();
  expectError(arealRoughness(bad, 10, 20, 0.01, 0.01, false, 0.8).error().message,
              "heights_mm[43] (row 2, column 3): nan is not a finite number");
  // 0.5 mm columns over 100 mm: filtered along x, but 1.6 samples a cut-off.
  expectError(arealRoughness(z, 1, 200, 0.01, 0.5, false, 0.8).error().message,
              "col_spacing_mm: 0.5 gives 1.6 samples per cut-off (cutoff_mm 0.8)");
  // The same rows round a periodic circumference of 2 mm at 0.2 mm.
  expectError(arealRoughness(z, 10, 20, 0.2, 0.001, true, 0.8).error().message,
              "row_spacing_mm: 0.2 gives 4 samples per cut-off");
}

TEST(RoughnessErrors, SpectrumNamesFieldAndValue) {
  const std::vector<double> x(1000, 1.0);
  const std::vector<double> few(3, 1.0);
  expectError(dominantFrequency(few, 8000, 10, 100).error().message,
              "samples: 3 values; from 8 to 4194304 are taken");
  expectError(dominantFrequency(x, 0, 10, 100).error().message, "sample_rate: 0 must be > 0");
  expectError(dominantFrequency(x, 8000, -1, 100).error().message,
              "min_frequency: -1 must be finite and >= 0");
  expectError(dominantFrequency(x, 8000, 200, 100).error().message,
              "max_frequency: 100 must be finite and > min_frequency (200)");
  expectError(dominantFrequency(x, 8000, 10, 5000).error().message,
              "max_frequency: 5000 is above the Nyquist frequency 4000 (sample_rate 8000 / 2)");
  expectError(dominantFrequency(x, 8000, 100.01, 100.2).error().message,
              "min_frequency, max_frequency: [100.01, 100.2] holds no frequency bin");
  std::vector<double> bad = x;
  bad[5] = -std::numeric_limits<double>::infinity();
  expectError(dominantFrequency(bad, 8000, 10, 100).error().message,
              "samples[5]: -inf is not a finite number");
}

}  // namespace
}  // namespace dextwin::sim
