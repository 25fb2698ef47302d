#include "dextwin/sim/core/format.h"

#include <algorithm>
#include <charconv>

namespace dextwin::sim {

std::string formatNumber(double value) {
  char buf[32];  // the longest shortest form of a double is 24 characters
  const auto r = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, r.ptr);
}

std::string formatNumber(float value) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, r.ptr);
}

std::string formatNumber(double value, int significant_digits) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::general,
                               std::clamp(significant_digits, 1, 17));
  return std::string(buf, r.ptr);
}

std::string formatVector(const Vec2& v) {
  return "(" + formatNumber(v.x) + ", " + formatNumber(v.y) + ")";
}

std::string formatVector(const Vec3& v) {
  return "(" + formatNumber(v.x) + ", " + formatNumber(v.y) + ", " + formatNumber(v.z) + ")";
}

}  // namespace dextwin::sim
