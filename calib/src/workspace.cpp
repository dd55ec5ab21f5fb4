#include "pa10/calib/workspace.hpp"

#include "pa10/calib/iso9283.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/compensator/ik.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

namespace pa10::calib {

std::vector<Vector3d> teaching_grid_base(const RobotDescription::Box& box) {
  const Vector3d step = (box.hi_m - box.lo_m).cwiseQuotient(Vector3d(4, 4, 3));
  std::vector<Vector3d> g;
  for (int iz = 0; iz < 4; ++iz) {
    for (int iy = 0; iy < 5; ++iy) {
      for (int ix = 0; ix < 5; ++ix) {
        g.emplace_back(box.lo_m.x() + step.x() * ix, box.lo_m.y() + step.y() * iy, box.lo_m.z() + step.z() * iz);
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

std::vector<Vector3d> trial_circle_base(const RobotDescription::Box& box, int trial) {
  const Vector3d size = box.hi_m - box.lo_m;
  Vector3d c = 0.5 * (box.lo_m + box.hi_m);
  if (trial == 3) c.z() += size.z() / 3;
  return circle_base(c, 0.25 * std::min(size.x(), size.y()), 100);
}

std::vector<Vector3d> paper_grid_base() { return teaching_grid_base(kPaperWorkspace); }
std::vector<Vector3d> trial_circle_base(int trial) { return trial_circle_base(kPaperWorkspace, trial); }

namespace {
/// The points a working box must reach: the teaching grid, trials 1 and 3, the ISO 9283 cube.
std::vector<Vector3d> box_points(const RobotDescription::Box& b) {
  std::vector<Vector3d> pts = teaching_grid_base(b);
  for (int trial : {1, 3}) {
    const auto c = trial_circle_base(b, trial);
    pts.insert(pts.end(), c.begin(), c.end());
  }
  const auto cube = iso9283::test_poses(iso9283::cube_in(b));
  pts.insert(pts.end(), cube.begin(), cube.end());
  return pts;
}
}  // namespace

bool reachable(const RobotDescription& robot, const std::vector<Vector3d>& points_base) {
  const KinematicModel nominal = robot.nominal_model();
  const JointLimits lim{robot.lower_limits(), robot.upper_limits()};
  const Eigen::Isometry3d T = tracker_from_base(robot.nominal_parameters());
  for (const auto& p : points_base) {
    const auto ik = solve_position_ik(nominal, lim, T * p, robot.reference_posture_rad, robot.reference_posture_rad);
    if (ik.status != IkStatus::kConverged) return false;
  }
  return true;
}

RobotDescription::Box working_box(const RobotDescription& robot) {
  if (robot.workspace) return *robot.workspace;
  const KinematicModel nominal = robot.nominal_model();
  const Eigen::Isometry3d T = tracker_from_base(robot.nominal_parameters());
  const Vector3d tip = T.inverse() * nominal.position(robot.reference_posture_rad);  // base frame
  // The reach: from the first joint's axis (its origin in the base frame) to the reflector.
  std::array<Vector3d, kMaxJoints> origin, axis;
  nominal.joint_axes(robot.reference_posture_rad, origin, axis);
  const Vector3d first = T.inverse() * origin[0];
  const double reach = (tip - first).norm();
  if (!(reach > 1e-3)) throw Error(robot.name + ": no working box: the reflector sits on the first axis at the reference posture (give `workspace`)");
  for (double s = 1.0; s >= 0.05; s *= 0.8) {
    const Vector3d half = 0.5 * s * reach * Vector3d(0.4, 0.4, 0.3);
    const RobotDescription::Box b{tip - half, tip + half};
    if (reachable(robot, box_points(b))) return b;
  }
  throw Error(robot.name + ": no working box around the reference posture is reachable by the nominal IK (give `workspace` in the description)");
}


PostureChoice choose_working_posture(const RobotDescription& robot, std::uint64_t seed, int samples, int candidates) {
  const int n = robot.joint_count();
  const KinematicModel nominal = robot.nominal_model();
  const int driven = nominal.structure().driven_joints();
  if (driven < 3) {
    // Its reflector moves on a curve or a surface: no cube of targets is reachable, whatever the
    // posture, so searching would only end in the message below with a way out that cannot work.
    throw Error(robot.name + ": no working box: " + std::to_string(driven) + " driven joint" + (driven == 1 ? "" : "s") +
                " move the reflector on a " + (driven == 1 ? "circle or a line" : "surface") +
                ", not through a volume; the demo's trials and the planned grids are cubes of targets (3 driven joints or more). "
                "Calibrate such an arm from postures you choose (measurements of them, `pa10cal calibrate`)");
  }
  const Eigen::Isometry3d T = tracker_from_base(robot.nominal_parameters());
  const Eigen::Isometry3d Tinv = T.inverse();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  struct Sample {
    JointVector q;
    Vector3d tip;  // base frame
    double first_dist = 0, score = 0, conditioning = 0;
  };
  std::vector<Sample> all;
  double reach = 0;
  for (int i = 0; i < samples; ++i) {
    Sample s;
    s.q = JointVector::Zero(n);
    double margin = 1.0;
    for (int j = 0; j < n; ++j) {
      const auto& d = robot.joints[static_cast<std::size_t>(j)];
      if (d.locked) {
        s.q[j] = d.locked_value;
        continue;
      }
      const bool rev = d.type == JointType::kRevolute;
      const double lo = rev ? std::max(d.lower_rad, -std::numbers::pi) : d.lower_rad;
      const double hi = rev ? std::min(d.upper_rad, std::numbers::pi) : d.upper_rad;
      s.q[j] = lo + (hi - lo) * u(rng);
      const double range = d.upper_rad - d.lower_rad;
      margin = std::min(margin, std::min(s.q[j] - d.lower_rad, d.upper_rad - s.q[j]) / range);
    }
    s.tip = Tinv * nominal.position(s.q);
    std::array<Vector3d, kMaxJoints> origin, axis;
    nominal.joint_axes(s.q, origin, axis);
    const Vector3d o = Tinv * origin[0], a = Tinv.linear() * axis[0];
    const Vector3d r = s.tip - o;
    s.first_dist = (r - r.dot(a) * a).norm();  // from the first axis
    reach = std::max(reach, (s.tip - o).norm());
    s.conditioning = position_conditioning(nominal, s.q);
    // Conditioning first; a joint within 10 % of its range from a limit costs in proportion.
    s.score = s.conditioning * std::min(1.0, margin / 0.1);
    all.push_back(s);
  }
  if (!(reach > 1e-3)) throw Error(robot.name + ": no working posture: the reflector never leaves the first axis");
  std::vector<Sample> ok;
  for (const auto& s : all) {
    if (s.tip.z() > 0 && s.first_dist > 0.35 * reach && s.first_dist < 0.8 * reach && s.score > 0) ok.push_back(s);
  }
  if (ok.empty()) ok = all;  // an arm hung from a ceiling or that never rises above its base: rank all
  std::sort(ok.begin(), ok.end(), [](const Sample& a, const Sample& b) { return a.score > b.score; });
  PostureChoice best;
  double best_side = 0;
  RobotDescription trial = robot;
  trial.workspace.reset();
  for (int k = 0; k < std::min<int>(candidates, static_cast<int>(ok.size())); ++k) {
    const Sample& s = ok[static_cast<std::size_t>(k)];
    trial.reference_posture_rad = s.q;
    ++best.candidates;
    const auto fits = [&](double side, RobotDescription::Box& b) {
      const Vector3d half = Vector3d::Constant(0.5 * side);
      b = RobotDescription::Box{s.tip - half, s.tip + half};
      if (b.lo_m.z() < 0.05 * reach && s.tip.z() > 0) return false;  // the floor of the box on or below the base plane
      return reachable(trial, box_points(b));
    };
    RobotDescription::Box b;
    for (double side = 0.6 * reach; side > best_side && side >= 0.02 * reach; side *= 0.85) {
      if (!fits(side, b)) continue;
      // Between this side and the one 15 % larger that failed: four halvings.
      double lo = side, hi = side / 0.85;
      RobotDescription::Box found = b;
      for (int it = 0; it < 4 && side < 0.6 * reach; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (fits(mid, b)) {
          lo = mid;
          found = b;
        } else {
          hi = mid;
        }
      }
      if (lo > best_side) {
        best_side = lo;
        best.posture_rad = s.q;
        best.box = found;
        best.conditioning = s.conditioning;
      }
      break;
    }
  }
  if (best_side <= 0) {
    throw Error(robot.name + ": no working posture found: no box around any of " + std::to_string(best.candidates) +
                " well-conditioned postures is reachable by the nominal IK (give --reference-posture and --workspace)");
  }
  return best;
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
