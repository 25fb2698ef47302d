#include "dextwin/sim/kernel/normal_codec.h"

#include <cmath>

namespace dextwin::sim {
namespace {

double signNotZero(double v) {
  return v < 0.0 ? -1.0 : 1.0;
}

std::uint32_t toSnorm16(double v) {
  const double c = std::clamp(v, -1.0, 1.0) * 32767.0;
  const auto q = static_cast<std::int32_t>(c + (c >= 0.0 ? 0.5 : -0.5));  // round half away
  return static_cast<std::uint32_t>(static_cast<std::uint16_t>(static_cast<std::int16_t>(q)));
}

double fromSnorm16(std::uint32_t bits) {
  const auto s = static_cast<std::int16_t>(static_cast<std::uint16_t>(bits & 0xFFFFu));
  return std::max(-1.0, static_cast<double>(s) / 32767.0);
}

}  // namespace

std::uint32_t encodeNormal(const Vec3& n) {
  const double l1 = std::abs(n.x) + std::abs(n.y) + std::abs(n.z);
  if (!(l1 > 0.0) || !std::isfinite(l1)) return encodeNormal(Vec3(0, 0, 1));
  double x = n.x / l1;
  double y = n.y / l1;
  if (n.z < 0.0) {
    const double fx = (1.0 - std::abs(y)) * signNotZero(x);
    const double fy = (1.0 - std::abs(x)) * signNotZero(y);
    x = fx;
    y = fy;
  }
  return toSnorm16(x) | (toSnorm16(y) << 16);
}

Vec3 decodeNormal(std::uint32_t code) {
  const double x = fromSnorm16(code);
  const double y = fromSnorm16(code >> 16);
  Vec3 v(x, y, 1.0 - std::abs(x) - std::abs(y));
  if (v.z < 0.0) {
    const double fx = (1.0 - std::abs(y)) * signNotZero(x);
    const double fy = (1.0 - std::abs(x)) * signNotZero(y);
    v.x = fx;
    v.y = fy;
  }
  return glm::normalize(v);
}

}  // namespace dextwin::sim
