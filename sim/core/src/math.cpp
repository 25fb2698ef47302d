#include "dextwin/sim/core/math.h"

namespace dextwin::sim {

Mat3 rotationFromZ(const Vec3& axis) {
  const Vec3 z(0, 0, 1);
  const Vec3 a = glm::normalize(axis);
  const double c = glm::dot(z, a);
  if (c > 1.0 - 1e-15) return Mat3(1.0);
  if (c < -1.0 + 1e-15) return Mat3(Vec3(1, 0, 0), Vec3(0, -1, 0), Vec3(0, 0, -1));  // turn about x
  // Rodrigues: R = I + [k]x + [k]x^2 / (1 + c), with k = z x a.
  const Vec3 k = glm::cross(z, a);
  const Mat3 kx(Vec3(0, k.z, -k.y), Vec3(-k.z, 0, k.x), Vec3(k.y, -k.x, 0));  // column-major
  return Mat3(1.0) + kx + (kx * kx) * (1.0 / (1.0 + c));
}

}  // namespace dextwin::sim
