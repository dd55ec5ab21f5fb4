// Validation on a new campaign, re-stationing, change detection (issue 37): on twins whose
// truth is known, and on the real right arm split by acquisition order.
#include "test_util.hpp"

#include "pa10/calib/identification.hpp"
#include "pa10/calib/pipeline.hpp"
#include "pa10/calib/station.hpp"
#include "pa10/calib/validation.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/rotation.hpp"
#include "pa10/vcan/twin.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>

using namespace pa10;

namespace {

RobotDescription ur5e() { return io::load_robot_yaml(test::source_path("robots/ur5e.yaml")); }

vcan::TwinConfig twin_config(const RobotDescription& r, unsigned seed) {
  vcan::TwinConfig c = vcan::for_robot(vcan::load_twin_config(test::source_path("twins/default.yaml")), r);
  c.seed = seed;
  return c;
}

/// The tracker moved 2 m and turned 30 degrees (about a tilted axis): T_new_old.
Eigen::Isometry3d moved_tracker() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(30.0 * M_PI / 180.0, Eigen::Vector3d(0.2, -0.3, 1.0).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(1.2, -1.4, 0.6).normalized() * 2.0;
  return T;
}

/// A campaign of n poses of the working box measured on the twin, read in a tracker at T
/// (tracker_new <- twin's tracker frame); joint 2's zero moved by dq2 after the calibration.
struct Campaign {
  std::vector<io::Measurement> m;
  std::vector<Vector3d> truth;  ///< true positions, tracker_new
};
Campaign campaign(const vcan::DigitalTwin& twin, const std::vector<JointVector>& q, unsigned seed, const Eigen::Isometry3d& T,
                  double dq2 = 0) {
  std::mt19937_64 noise(seed);
  Campaign c;
  for (std::size_t i = 0; i < q.size(); ++i) {
    JointVector actual = q[i];
    actual[1] += dq2;
    c.m.push_back({q[i], T * twin.measure(actual, noise), static_cast<int>(i) + 2});
    c.truth.push_back(T * twin.true_position(actual));
  }
  return c;
}

/// n poses drawn uniformly in the arm's working box (base frame), joints by the nominal IK from
/// the reference posture: a campaign's poses where the arm works.
std::vector<JointVector> poses(const RobotDescription& r, int n, unsigned seed) {
  const auto box = calib::working_box(r);
  const KinematicModel nominal = r.nominal_model();
  const JointLimits lim{r.lower_limits(), r.upper_limits()};
  const Eigen::Isometry3d T = calib::tracker_from_base(r.nominal_parameters());
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<JointVector> q;
  while (static_cast<int>(q.size()) < n) {
    const Vector3d b = box.lo_m + (box.hi_m - box.lo_m).cwiseProduct(Vector3d(u(rng), u(rng), u(rng)));
    const auto ik = solve_position_ik(nominal, lim, T * b, r.reference_posture_rad, r.reference_posture_rad);
    if (ik.status == IkStatus::kConverged) q.push_back(ik.q_rad);
  }
  return q;
}

}  // namespace

TEST_CASE("experiment", "[validation][.]") {
  const RobotDescription robot = ur5e();
  const vcan::DigitalTwin twin(robot, twin_config(robot, 3));
  const auto train = campaign(twin, poses(robot, 150, 1), 11, Eigen::Isometry3d::Identity());
  for (std::string method : {"geometric", "residual"}) {
    calib::CalibrateOptions co;
    co.method = method;
    const io::Calibration cal = calib::calibrate(robot, train.m, co);
    const auto next = campaign(twin, poses(robot, 100, 2), 12, moved_tracker());
    const calib::Validation v = calib::validate(cal, next.m);
    // Truth: the prediction moved by the true station against the true position.
    const auto p = std::make_unique<CompensatorParams>(io::make_compensator_params(cal));
    double truth = 0;
    for (std::size_t i = 0; i < next.m.size(); ++i) truth += (moved_tracker() * calib::predict(*p, next.m[i].q_rad) - next.truth[i]).norm();
    truth /= static_cast<double>(next.m.size());
    double truth_readings = 0;
    for (std::size_t i = 0; i < next.m.size(); ++i) truth_readings += (moved_tracker() * calib::predict(*p, next.m[i].q_rad) - next.m[i].p_tracker_m).norm();
    std::printf("true station vs readings %.4f mm\n", truth_readings / next.m.size() * 1e3);
    calib::ValidationOptions six;
    six.register_on = calib::spread_rows(next.m, 6);
    const calib::Validation v6 = calib::validate(cal, next.m, six);
    std::printf("%s: LOO mean %.4f mm, truth %.4f mm, on 6 %.4f mm, within 1/2 sigma %.3f %.3f, changes %zu\n", method.c_str(),
                v.errors.mean * 1e3, truth * 1e3, v6.errors.mean * 1e3, v.within_1sigma, v.within_2sigma, v.changes.size());
    for (const auto& t : v.tests) std::printf("   %s rank %d stat %.2f p %.2g\n", t.label.c_str(), t.rank, t.statistic, t.p_value);
    const auto moved = campaign(twin, poses(robot, 100, 2), 12, moved_tracker(), 0.5e-3);
    const calib::Validation vm = calib::validate(cal, moved.m);
    for (const auto& t : vm.changes) std::printf("   CHANGED %s %.4f mrad +- %.4f p %.2g\n", t.label.c_str(), t.estimate[0] * 1e3, t.std[0] * 1e3, t.p_value);
    for (const auto& t : vm.tests) std::printf("   moved: %s rank %d stat %.2f p %.2g est %.4f\n", t.label.c_str(), t.rank, t.statistic, t.p_value, t.estimate[0]*1e3);
    const auto same = campaign(twin, poses(robot, 100, 2), 12, Eigen::Isometry3d::Identity(), 0.5e-3);
    calib::ValidationOptions none;
    none.registration = calib::Registration::kNone;
    const calib::Validation vn = calib::validate(cal, same.m, none);
    for (const auto& t : vn.changes) std::printf("   SAME STATION CHANGED %s %.4f mrad +- %.4f p %.2g\n", t.label.c_str(), t.estimate[0] * 1e3, t.std[0] * 1e3, t.p_value);
    // The best station on the truth itself.
    calib::Expected ex = calib::expected_at(cal, next.m);
    ex.measured_m = next.truth;
    const auto st = calib::fit_station(ex, calib::Registration::kRigid);
    double reg_truth = 0;
    for (std::size_t i = 0; i < ex.size(); ++i) reg_truth += (st.apply(ex.position_cal_m[i], ex.R_cal_flange[i]) - next.truth[i]).norm();
    std::printf("   truth registered: %.4f mm\n", reg_truth / ex.size() * 1e3);
  }
}
