#include "qef.h"

#include <cmath>

namespace dextwin::sim {

void Qef::add(const Vec3& point, const Vec3& normal) {
  ata_[0] += normal.x * normal.x;
  ata_[1] += normal.x * normal.y;
  ata_[2] += normal.x * normal.z;
  ata_[3] += normal.y * normal.y;
  ata_[4] += normal.y * normal.z;
  ata_[5] += normal.z * normal.z;
  atb_ += normal * glm::dot(normal, point);
  mass_sum_ += point;
  ++count_;
}

void symmetricEigen3(const Mat3& a_in, Vec3& values, Mat3& vectors) {
  // glm is column-major: m[col][row]. Work on a plain array a[row][col].
  double a[3][3];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) a[r][c] = a_in[c][r];
  }
  double v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int sweep = 0; sweep < 12; ++sweep) {
    const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    const double diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
    if (off <= 1e-30 * diag || off == 0.0) break;
    for (int p = 0; p < 2; ++p) {
      for (int q = p + 1; q < 3; ++q) {
        const double apq = a[p][q];
        if (apq == 0.0) continue;
        // The rotation that zeroes a[p][q] (Golub & Van Loan, symmetric Schur decomposition).
        const double tau = (a[q][q] - a[p][p]) / (2.0 * apq);
        const double t = (tau >= 0 ? 1.0 : -1.0) / (std::abs(tau) + std::sqrt(1.0 + tau * tau));
        const double c = 1.0 / std::sqrt(1.0 + t * t), s = t * c;
        for (int k = 0; k < 3; ++k) {  // a = J^T a J
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 3; ++k) {
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < 3; ++k) {
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
    }
  }
  for (int i = 0; i < 3; ++i) {
    values[i] = a[i][i];
    for (int r = 0; r < 3; ++r) vectors[i][r] = v[r][i];
  }
}

Vec3 Qef::solve(double relative_threshold, int* rank) const {
  const Vec3 m = massPoint();
  if (count_ == 0) {
    if (rank) *rank = 0;
    return m;
  }
  Mat3 ata;
  ata[0][0] = ata_[0];
  ata[1][0] = ata[0][1] = ata_[1];
  ata[2][0] = ata[0][2] = ata_[2];
  ata[1][1] = ata_[3];
  ata[2][1] = ata[1][2] = ata_[4];
  ata[2][2] = ata_[5];
  // Minimise about the mass point: x = m + pinv(A^T A) (A^T b - A^T A m).
  const Vec3 r = atb_ - ata * m;
  Vec3 w;
  Mat3 v;
  symmetricEigen3(ata, w, v);
  const double w_max = std::max({std::abs(w.x), std::abs(w.y), std::abs(w.z)});
  Vec3 x = m;
  int kept = 0;
  for (int i = 0; i < 3; ++i) {
    if (!(std::abs(w[i]) > relative_threshold * w_max) || w_max == 0.0) continue;
    x += v[i] * (glm::dot(v[i], r) / w[i]);
    ++kept;
  }
  if (rank) *rank = kept;
  return x;
}

}  // namespace dextwin::sim
