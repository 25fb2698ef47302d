// Qef: the quadric error function of dual contouring — the point that best fits a set of planes
// (crossing points with their normals) — solved with a truncated eigen-decomposition so that
// flat (rank 1) and edge (rank 2) cases stay on their planes instead of drifting.
#pragma once

#include "dextwin/sim/core/math.h"

namespace dextwin::sim {

class Qef {
 public:
  // Adds the plane through `point` with unit normal `normal`; coordinates should be small
  // (relative to the cell) for a well-conditioned solve.
  void add(const Vec3& point, const Vec3& normal);
  int count() const { return count_; }
  Vec3 massPoint() const { return count_ > 0 ? mass_sum_ / double(count_) : Vec3(0.0); }

  // The minimiser of sum (n_i . (x - p_i))^2 nearest the mass point: directions whose
  // eigenvalue is below relative_threshold times the largest are left at the mass point.
  // `rank` receives the number of directions kept (0 to 3).
  Vec3 solve(double relative_threshold, int* rank = nullptr) const;

 private:
  // Upper triangle of A^T A: xx, xy, xz, yy, yz, zz.
  double ata_[6] = {0, 0, 0, 0, 0, 0};
  Vec3 atb_{0.0};
  Vec3 mass_sum_{0.0};
  int count_ = 0;
};

// Eigen-decomposition of a symmetric 3x3 matrix by cyclic Jacobi rotations: a = V diag(w) V^T,
// with the columns of `vectors` the unit eigenvectors.
void symmetricEigen3(const Mat3& a, Vec3& values, Mat3& vectors);

}  // namespace dextwin::sim
