// Vibration inputs: synthetic modes (seeded, reproducible), displacement samples interpolated by
// cubic convolution, and acceleration integrated twice with its drift removed — against exact
// sinusoids and polynomials.
#include "dextwin/sim/topography/vibration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

namespace dextwin::sim {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Vibration, NoneIsZero) {
  const Vibration v;
  EXPECT_TRUE(v.empty());
  EXPECT_EQ(v.displacementUm(1.25), Vec3(0.0));
}

TEST(Vibration, ModesSumPerAxis) {
  auto v = Vibration::fromModes({{0, 91.93, 0.5, 0.0}, {0, 117.83, 0.5, 1.0}, {2, 10.0, 2.0, 0.0}});
  ASSERT_TRUE(v.ok());
  for (double t : {0.0, 0.001, 0.37, 12.5}) {
    const Vec3 d = v->displacementUm(t);
    EXPECT_NEAR(d.x, 0.5 * std::sin(2 * kPi * 91.93 * t) + 0.5 * std::sin(2 * kPi * 117.83 * t + 1),
                1e-12);
    EXPECT_EQ(d.y, 0.0);
    EXPECT_NEAR(d.z, 2.0 * std::sin(2 * kPi * 10.0 * t), 1e-12);
  }
}

TEST(Vibration, SyntheticModesAreReproducibleAndInRange) {
  SyntheticVibration p;
  p.seed = 42;
  p.modes = 5;
  p.axes = {0, 1};
  p.min_frequency_hz = 80;
  p.max_frequency_hz = 120;
  p.min_amplitude_um = 0.2;
  p.max_amplitude_um = 0.6;
  auto a = Vibration::synthetic(p), b = Vibration::synthetic(p);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->modes().size(), 10u);
  for (std::size_t i = 0; i < a->modes().size(); ++i) {
    const VibrationMode& m = a->modes()[i];
    EXPECT_EQ(m.frequency_hz, b->modes()[i].frequency_hz);  // bit for bit
    EXPECT_EQ(m.phase_rad, b->modes()[i].phase_rad);
    EXPECT_EQ(m.axis, i < 5 ? 0 : 1);
    EXPECT_GE(m.frequency_hz, 80);
    EXPECT_LE(m.frequency_hz, 120);
    EXPECT_GE(m.amplitude_um, 0.2);
    EXPECT_LE(m.amplitude_um, 0.6);
    EXPECT_GE(m.phase_rad, 0);
    EXPECT_LT(m.phase_rad, 2 * kPi);
  }
  p.seed = 43;
  auto c = Vibration::synthetic(p);
  EXPECT_NE(c->modes()[0].frequency_hz, a->modes()[0].frequency_hz);
}

TEST(Vibration, CubicInterpolationIsExactForQuadraticsAndCloseForSines) {
  // Samples of a quadratic are reproduced exactly between samples (away from the ends).
  std::vector<Vec3> q;
  for (int i = 0; i < 50; ++i) {
    const double t = i * 0.01;
    q.emplace_back(3 * t * t - t + 2, -t, 0.5);
  }
  auto vq = Vibration::fromDisplacement(q, 100.0, 0.0);
  ASSERT_TRUE(vq.ok());
  for (double t = 0.02; t < 0.46; t += 0.00137) {
    const Vec3 d = vq->displacementUm(t);
    EXPECT_NEAR(d.x, 3 * t * t - t + 2, 1e-12) << t;
    EXPECT_NEAR(d.y, -t, 1e-12);
    EXPECT_NEAR(d.z, 0.5, 1e-12);
  }
  // A 100 Hz sine of 1 µm sampled at 2 kHz (20 samples a period): within 0.2 % of the amplitude
  // (Catmull-Rom's error for 20 samples a period is about 0.15 %).
  std::vector<Vec3> s;
  for (int i = 0; i < 2000; ++i) s.emplace_back(std::sin(2 * kPi * 100.0 * i / 2000.0), 0, 0);
  auto vs = Vibration::fromDisplacement(s, 2000.0, 0.0);
  ASSERT_TRUE(vs.ok());
  double worst = 0;
  for (double t = 0.01; t < 0.99; t += 1.3e-5) {
    worst = std::max(worst, std::abs(vs->displacementUm(t).x - std::sin(2 * kPi * 100.0 * t)));
  }
  EXPECT_LT(worst, 2e-3);
  EXPECT_GT(worst, 1e-4);  // cubic, not band-limited: a real, measurable error
  // Outside the samples the ends are held.
  EXPECT_EQ(vs->displacementUm(-1.0), s.front());
  EXPECT_EQ(vs->displacementUm(5.0), s.back());
}

TEST(Vibration, AccelerationIsIntegratedWithoutDrift) {
  // a(t) = -A w^2 sin(w t + phi) plus a sensor bias that drifts linearly, over 20.37 periods (not
  // a whole number: removing means after integrating would leave a parabola of several µm, an
  // unweighted line fit 5 % of A at the ends): the displacement A sin(w t + phi) comes back
  // within 1 % of A everywhere, 0.2 % away from the ends.
  const double f = 91.93, w = 2 * kPi * f, amplitude_um = 0.5, rate = 20000.0;
  const int n = static_cast<int>(std::round(rate * 20.37 / f));
  std::vector<Vec3> acc;
  for (int i = 0; i < n; ++i) {
    const double t = i / rate;
    const double bias = 0.3 + 0.05 * t;
    acc.emplace_back(-amplitude_um * 1e-6 * w * w * std::sin(w * t + 0.7) + bias, bias, 0.0);
  }
  auto v = Vibration::fromAcceleration(acc, rate, 0.0);
  ASSERT_TRUE(v.ok()) << v.error().message;
  double worst = 0, worst_inside = 0, worst_y = 0;
  for (int i = 0; i < n; ++i) {
    const double t = i / rate;
    const Vec3 d = v->displacementUm(t);
    const double e = std::abs(d.x - amplitude_um * std::sin(w * t + 0.7));
    worst = std::max(worst, e);
    if (i > n / 10 && i < n - n / 10) worst_inside = std::max(worst_inside, e);
    worst_y = std::max(worst_y, std::abs(d.y));
  }
  std::printf("integrated: worst %.3g um, inside %.3g um, bias-only axis %.3g um\n", worst,
              worst_inside, worst_y);
  EXPECT_LT(worst, 0.01 * amplitude_um);
  EXPECT_LT(worst_inside, 0.002 * amplitude_um);
  EXPECT_LT(worst_y, 1e-6);  // a bias and its drift are not vibration
}

TEST(Vibration, BadInputNamesTheField) {
  auto a = Vibration::fromModes({{3, 10, 1, 0}});
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.error().message.find("modes[0].axis: 3"), std::string::npos) << a.error().message;
  auto b = Vibration::fromModes({{0, -5, 1, 0}});
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find("modes[0].frequency_hz: -5"), std::string::npos);
  auto c = Vibration::fromDisplacement({Vec3(0.0), Vec3(0.0)}, 0.0);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("sample_rate_hz: 0"), std::string::npos);
  auto d = Vibration::fromDisplacement({Vec3(0.0), Vec3(std::nan(""), 0, 0)}, 100.0);
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message.find("samples_um[1]"), std::string::npos) << d.error().message;
  auto e = Vibration::fromDisplacement({Vec3(0.0)}, 100.0);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message.find("samples_um: 1 samples"), std::string::npos);
  auto g = Vibration::fromAcceleration({Vec3(0.0), Vec3(0.0), Vec3(0.0)}, 100.0, 0.0);
  ASSERT_FALSE(g.ok());
  EXPECT_NE(g.error().message.find("samples_m_s2: 3 samples"), std::string::npos)
      << g.error().message;
  SyntheticVibration p;
  p.min_frequency_hz = 200;
  p.max_frequency_hz = 100;
  auto f = Vibration::synthetic(p);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.error().message.find("max_frequency_hz: 100"), std::string::npos);
}

}  // namespace
}  // namespace dextwin::sim
