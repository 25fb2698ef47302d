// Normal codec: round trips over a dense Fibonacci sphere and the awkward directions (axes,
// octant diagonals, tiny and negative-zero components), against the stated worst-case angular
// error; degenerate input encodes as +z.
#include "dextwin/sim/kernel/normal_codec.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

namespace dextwin::sim {
namespace {

// The analytic worst case of a 16-bit octahedral code, near a face centre of the octahedron:
// half a step (1/32767 / 2) in both coordinates, magnified 3 sqrt(2) by the projection, 6.48e-5
// rad.
constexpr double kMaxAngleRad = 0.5 / 32767.0 * 3.0 * std::numbers::sqrt2 * 1.001;

// Angle between two unit vectors, accurate for small angles.
double angleBetween(const Vec3& a, const Vec3& b) {
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

std::vector<Vec3> fibonacciSphere(int n) {
  std::vector<Vec3> pts;
  pts.reserve(static_cast<std::size_t>(n));
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden * i;
    pts.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
  }
  return pts;
}

std::vector<Vec3> awkwardDirections() {
  std::vector<Vec3> v;
  for (int k = 0; k < 3; ++k) {
    v.push_back(axisVector(k));
    v.push_back(-axisVector(k));
  }
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      for (double sz : {-1.0, 1.0}) v.push_back(glm::normalize(Vec3(sx, sy, sz)));
    }
  }
  const double tiny = 1e-12, denorm = std::numeric_limits<double>::denorm_min();
  for (double t : {tiny, -tiny, denorm, -denorm, 1e-300, -1e-300}) {
    v.emplace_back(1.0, t, 0.0);
    v.emplace_back(t, 1.0, -t);
    v.emplace_back(t, t, -1.0);
    v.emplace_back(-t, t, 1.0);
    v.push_back(glm::normalize(Vec3(1.0, 1.0, t)));  // on the fold between hemispheres
    v.push_back(glm::normalize(Vec3(-1.0, 1.0, -t)));
  }
  // Negative zeros in every position and both hemispheres.
  v.emplace_back(-0.0, -0.0, 1.0);
  v.emplace_back(-0.0, -0.0, -1.0);
  v.emplace_back(-0.0, 1.0, -0.0);
  v.emplace_back(1.0, -0.0, -0.0);
  v.emplace_back(-1.0, 0.0, -0.0);
  v.emplace_back(0.0, -1.0, -0.0);
  // Near the centre of an octahedron face, half a quantisation step off in both coordinates:
  // where a 16-bit octahedral code errs most, (1/32767 / 2) * 3 sqrt(2) ~ 6.5e-5 rad unless the
  // encoder picks the best neighbouring code.
  v.emplace_back(0.5773062161549033, 0.5773062161549033, 0.57743836517659308);
  v.back() = glm::normalize(v.back());
  // The equator and the edges of the folded octahedron.
  for (int i = 0; i < 64; ++i) {
    const double a = 2.0 * std::numbers::pi * i / 64.0;
    v.emplace_back(std::cos(a), std::sin(a), 0.0);
    v.push_back(glm::normalize(Vec3(std::cos(a), 0.0, std::sin(a))));
    v.push_back(glm::normalize(Vec3(0.0, std::cos(a), std::sin(a))));
  }
  return v;
}

TEST(NormalCodec, RoundTripErrorOverTheSphere) {
  std::vector<Vec3> dirs = fibonacciSphere(20000);
  const std::vector<Vec3> awkward = awkwardDirections();
  dirs.insert(dirs.end(), awkward.begin(), awkward.end());
  double max_angle = 0, max_len_err = 0;
  Vec3 worst(0.0);
  int over = 0;
  for (const Vec3& n : dirs) {
    ASSERT_NEAR(glm::length(n), 1.0, 1e-15);
    const Vec3 d = decodeNormal(encodeNormal(n));
    ASSERT_TRUE(isFinite(d)) << n.x << " " << n.y << " " << n.z;
    max_len_err = std::max(max_len_err, std::abs(glm::length(d) - 1.0));
    const double angle = angleBetween(n, d);
    over += angle >= kMaxAngleRad;
    if (angle > max_angle) {
      max_angle = angle;
      worst = n;
    }
  }
  EXPECT_LT(max_len_err, 1e-14);
  EXPECT_LT(max_angle, kMaxAngleRad)
      << over << " of " << dirs.size() << " directions over the bound; worst ("
      << testing::PrintToString(worst.x) << ", " << testing::PrintToString(worst.y) << ", "
      << testing::PrintToString(worst.z) << ")";
  // A 16-bit snorm lattice cannot be exact everywhere: the measure must see a real error.
  EXPECT_GT(max_angle, 1e-6);
  RecordProperty("max_angle_rad", std::to_string(max_angle));
}

TEST(NormalCodec, AxesAndDiagonalsKeepTheirSigns) {
  for (const Vec3& n : awkwardDirections()) {
    const Vec3 d = decodeNormal(encodeNormal(n));
    for (int k = 0; k < 3; ++k) {
      // A component clearly away from zero keeps its sign.
      if (std::abs(n[k]) > 1e-3) {
        EXPECT_EQ(std::signbit(d[k]), std::signbit(n[k])) << k;
      }
    }
  }
  // The axes come back exactly: they are corners of the octahedron, on the lattice.
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(decodeNormal(encodeNormal(axisVector(k))), axisVector(k));
    EXPECT_EQ(decodeNormal(encodeNormal(-axisVector(k))), -axisVector(k));
  }
}

TEST(NormalCodec, CodesAreStableUnderReEncoding) {
  // Any 32-bit code decodes to a unit vector, and decoding, encoding and decoding again lands
  // within the codec's error of the first decode (the quantisation does not drift).
  std::mt19937 rng(99);
  for (int i = 0; i < 20000; ++i) {
    const auto code = static_cast<std::uint32_t>(rng());
    const Vec3 d = decodeNormal(code);
    ASSERT_TRUE(isFinite(d)) << code;
    EXPECT_NEAR(glm::length(d), 1.0, 1e-14) << code;
    const Vec3 again = decodeNormal(encodeNormal(d));
    EXPECT_LT(angleBetween(d, again), kMaxAngleRad) << code;
  }
  for (std::uint32_t code : {0u, 0xFFFFFFFFu, 0x80008000u, 0x7FFF7FFFu, 0x80000000u, 0x00008000u}) {
    const Vec3 d = decodeNormal(code);
    EXPECT_TRUE(isFinite(d)) << code;
    EXPECT_NEAR(glm::length(d), 1.0, 1e-14) << code;
  }
}

TEST(NormalCodec, DistinctDirectionsGetDistinctCodes) {
  // Two directions further apart than twice the error cannot share a code.
  const std::uint32_t a = encodeNormal(Vec3(0, 0, 1));
  const std::uint32_t b = encodeNormal(glm::normalize(Vec3(1e-3, 0, 1)));
  const std::uint32_t c = encodeNormal(Vec3(0, 0, -1));
  EXPECT_NE(a, b);
  EXPECT_NE(a, c);
  EXPECT_NE(encodeNormal(Vec3(1, 0, 0)), encodeNormal(Vec3(-1, 0, 0)));
  EXPECT_NE(encodeNormal(Vec3(0, 1, 0)), encodeNormal(Vec3(0, -1, 0)));
}

TEST(NormalCodec, DegenerateInputEncodesAsPlusZ) {
  const std::uint32_t plus_z = encodeNormal(Vec3(0, 0, 1));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const Vec3& bad : {Vec3(0.0), Vec3(-0.0, 0.0, -0.0), Vec3(nan, 0, 0), Vec3(0, nan, 1),
                          Vec3(nan), Vec3(inf, 0, 0), Vec3(0, -inf, 0), Vec3(inf, -inf, nan)}) {
    EXPECT_EQ(encodeNormal(bad), plus_z) << bad.x << " " << bad.y << " " << bad.z;
  }
  EXPECT_EQ(decodeNormal(plus_z), Vec3(0, 0, 1));
}

}  // namespace
}  // namespace dextwin::sim
