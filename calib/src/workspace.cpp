#include "pa10/calib/workspace.hpp"

#include <cmath>
#include <numbers>

namespace pa10::calib {

std::vector<Vector3d> paper_grid_base() {
  std::vector<Vector3d> g;
  for (int iz = 0; iz < 4; ++iz) {
    for (int iy = 0; iy < 5; ++iy) {
      for (int ix = 0; ix < 5; ++ix) {
        g.emplace_back(0.3 + 0.1 * ix, -0.1 + 0.1 * iy, 0.45 + 0.1 * iz);
      }
    }
  }
  return g;
}

std::vector<Vector3d> circle_base(const Vector3d& c, double r, int n) {
  std::vector<Vector3d> out;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * std::numbers::pi * i / n;
    out.emplace_back(c.x() + r * std::cos(a), c.y() + r * std::sin(a), c.z());
  }
  return out;
}

std::vector<Vector3d> trial_circle_base(int trial) {
  const double z = trial == 3 ? 0.7 : 0.6;
  return circle_base(Vector3d(0.5, 0.1, z), 0.1, 100);
}

Eigen::Isometry3d tracker_from_base(const ParamVector& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rpy_to_matrix<double>(p[3], p[4], p[5]);  // the base pose: parameters 0..5 of every chain
  T.translation() = Vector3d(p[0], p[1], p[2]);
  return T;
}

std::vector<Vector3d> transform(const Eigen::Isometry3d& T, const std::vector<Vector3d>& pts) {
  std::vector<Vector3d> out;
  out.reserve(pts.size());
  for (const auto& p : pts) out.push_back(T * p);
  return out;
}

}  // namespace pa10::calib
