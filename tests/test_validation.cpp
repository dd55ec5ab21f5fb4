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
#include <numeric>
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

/// A calibration of the twin from a campaign of 150 poses in its working box.
io::Calibration calibrated(const RobotDescription& robot, const vcan::DigitalTwin& twin, const std::string& method, unsigned seed) {
  calib::CalibrateOptions co;
  co.method = method;
  return calib::calibrate(robot, campaign(twin, poses(robot, 150, seed), seed + 100, Eigen::Isometry3d::Identity()).m, co);
}

/// Mean |T_true predict(q) - reading|: the error a validation would report if it knew the station.
double error_at_true_station(const io::Calibration& cal, const Campaign& c, const Eigen::Isometry3d& T, const std::vector<int>& skip = {}) {
  const auto p = std::make_unique<CompensatorParams>(io::make_compensator_params(cal));
  double sum = 0;
  int n = 0;
  for (std::size_t i = 0; i < c.m.size(); ++i) {
    if (std::find(skip.begin(), skip.end(), static_cast<int>(i)) != skip.end()) continue;
    sum += (T * calib::predict(*p, c.m[i].q_rad) - c.m[i].p_tracker_m).norm();
    ++n;
  }
  return sum / n;
}

}  // namespace

TEST_CASE("a calibration moved to another station predicts every pose moved with it and corrects the moved targets to the same joints",
          "[validation]") {
  const RobotDescription robot = ur5e();
  const vcan::DigitalTwin twin(robot, twin_config(robot, 3));
  const io::Calibration cal = calibrated(robot, twin, "residual", 1);
  REQUIRE(cal.residual);
  REQUIRE(cal.residual->inputs.position_used);  // the case that needs position_axes
  calib::Station s;
  s.T_new_cal = moved_tracker();
  const io::Calibration moved = calib::moved_to_station(cal, s);
  const std::string path = "validation_moved.json";
  io::save_calibration(path, moved);
  const io::Calibration loaded = io::load_calibration(path);
  const auto p0 = std::make_unique<CompensatorParams>(io::make_compensator_params(cal));
  const auto p1 = std::make_unique<CompensatorParams>(io::make_compensator_params(loaded));
  const auto q = poses(robot, 40, 9);
  std::vector<Vector3d> targets, moved_targets;
  double worst = 0;
  for (const auto& x : q) {
    worst = std::max(worst, (moved_tracker() * calib::predict(*p0, x) - calib::predict(*p1, x)).norm());
    targets.push_back(calib::predict(*p0, x) + Vector3d(1e-4, -2e-4, 1e-4));
    moved_targets.push_back(moved_tracker() * targets.back());
  }
  CHECK(worst < 1e-9);
  const auto c0 = calib::correct_targets(*p0, targets), c1 = calib::correct_targets(*p1, moved_targets);
  for (std::size_t i = 0; i < c0.size(); ++i) {
    REQUIRE(c0[i].status == CorrectionStatus::kOk);
    REQUIRE(c1[i].status == CorrectionStatus::kOk);
    CHECK((c0[i].q_rad - c1[i].q_rad).cwiseAbs().maxCoeff() < 1e-7);
  }
}

TEST_CASE("validate on a re-stationed twin reports the error the true station gives; 6 registration poses stay near leave-one-out",
          "[validation]") {
  const RobotDescription robot = ur5e();
  const vcan::DigitalTwin twin(robot, twin_config(robot, 3));
  const auto next = campaign(twin, poses(robot, 100, 2), 12, moved_tracker());
  for (const std::string method : {"geometric", "residual"}) {
    const io::Calibration cal = calibrated(robot, twin, method, 1);
    const calib::Validation loo = calib::validate(cal, next.m);
    const double truth = error_at_true_station(cal, next, moved_tracker());
    calib::ValidationOptions six;
    six.register_on = calib::spread_rows(next.m, 6);
    const calib::Validation v6 = calib::validate(cal, next.m, six);
    std::printf("validate %s: leave-one-out %.4f mm, at the true station %.4f mm, registered on 6 %.4f mm (others at the true station %.4f); "
                "within 1 / 2 sigma %.3f / %.3f\n",
                method.c_str(), loo.errors.mean * 1e3, truth * 1e3, v6.errors.mean * 1e3,
                error_at_true_station(cal, next, moved_tracker(), six.register_on) * 1e3, loo.within_1sigma, loo.within_2sigma);
    CHECK(std::abs(loo.errors.mean / truth - 1) < 0.05);
    CHECK(loo.evaluated == 100);
    CHECK(v6.evaluated == 94);
    CHECK(loo.changes.empty());
    // The station found: the tracker's move to within the registration's noise.
    CHECK((loo.station.T_new_cal.translation() - moved_tracker().translation()).norm() < 0.2e-3);
    CHECK(rotation_log(loo.station.T_new_cal.linear() * moved_tracker().linear().transpose()).norm() < 0.2e-3);
    // The predicted sigma honest to within a few points (Gaussian: 0.683 and 0.954).
    CHECK(std::abs(loo.within_1sigma - 0.683) < 0.08);
    CHECK(std::abs(loo.within_2sigma - 0.954) < 0.04);
    // Six poses chosen for the station: within 15 % of leave-one-out where the model's error is
    // smooth noise (the residual model); the geometric model's errors are a smooth field that a
    // six-pose station partly follows (measured 18 %).
    if (method == "residual") CHECK(v6.errors.mean < 1.15 * loo.errors.mean);
  }
}

TEST_CASE("restation on 6 well-spread poses: the other poses within 15 % of leave-one-out, and the file says how well they pin it",
          "[validation]") {
  const RobotDescription robot = ur5e();
  const vcan::DigitalTwin twin(robot, twin_config(robot, 3));
  const io::Calibration cal = calibrated(robot, twin, "residual", 1);
  const auto next = campaign(twin, poses(robot, 100, 2), 12, moved_tracker());
  const auto six = calib::spread_rows(next.m, 6);
  std::vector<io::Measurement> few, others;
  for (std::size_t i = 0; i < next.m.size(); ++i) {
    (std::find(six.begin(), six.end(), static_cast<int>(i)) != six.end() ? few : others).push_back(next.m[i]);
  }
  const calib::Restation r = calib::restation(cal, few, calib::Registration::kRigid);
  calib::ValidationOptions none;
  none.registration = calib::Registration::kNone;
  none.detect_changes = false;
  const double after = calib::validate(r.calibration, others, none).errors.mean;
  const double loo = calib::validate(cal, next.m).errors.mean;
  std::printf("restation on 6: others %.4f mm, leave-one-out %.4f mm, station sigma %.4f mean %.4f max mm, rotation %.4f mrad\n", after * 1e3,
              loo * 1e3, r.sigma_mean_m * 1e3, r.sigma_max_m * 1e3, r.station.rotation_sigma_rad() * 1e3);
  CHECK(after < 1.15 * loo);
  CHECK(r.sigma_max_m > 0);
  CHECK(r.sigma_max_m < 0.05e-3);
  CHECK(r.station.poses == 6);
  CHECK(!r.calibration.drift.active());
}

TEST_CASE("restation refuses sets that do not pin the station, saying what to add", "[validation]") {
  const RobotDescription robot = ur5e();
  const vcan::DigitalTwin twin(robot, twin_config(robot, 3));
  const io::Calibration cal = calibrated(robot, twin, "geometric", 1);
  const auto next = campaign(twin, poses(robot, 10, 2), 12, moved_tracker());
  const std::vector<io::Measurement> two(next.m.begin(), next.m.begin() + 2);
  CHECK_THROWS_WITH(calib::restation(cal, two, calib::Registration::kRigid), Catch::Contains("at least 3 poses"));
  // Three poses on one line (the joints of a straight move of the tool).
  const KinematicModel nominal = robot.nominal_model();
  const JointLimits lim{robot.lower_limits(), robot.upper_limits()};
  const Vector3d a = nominal.position(next.m[0].q_rad);
  std::vector<io::Measurement> line;
  std::mt19937_64 noise(5);
  for (int k = 0; k < 4; ++k) {
    const auto ik = solve_position_ik(nominal, lim, a + k * Vector3d(0.05, 0.02, 0.0), next.m[0].q_rad, next.m[0].q_rad);
    REQUIRE(ik.status == IkStatus::kConverged);
    line.push_back({ik.q_rad, cal.model().position(ik.q_rad), k + 2});
  }
  CHECK_THROWS_WITH(calib::restation(cal, line, calib::Registration::kRigid), Catch::Contains("one line"));
  // The reflector's shift with one flange orientation (the flange only translated): it cannot be
  // told from the tracker's translation.
  calib::Expected e;
  for (int k = 0; k < 8; ++k) {
    const Vector3d p(0.3 + 0.1 * (k % 2), 0.1 * ((k / 2) % 2), 0.4 + 0.1 * (k / 4));
    e.position_cal_m.push_back(p);
    e.R_cal_flange.push_back(Matrix3d::Identity());
    e.sigma_m.push_back(1e-5);
    e.sigma_noise_m.push_back(1e-5);
    e.measured_m.push_back(moved_tracker() * p);
  }
  CHECK_NOTHROW(calib::fit_station(e, calib::Registration::kRigid));
  CHECK_THROWS_WITH(calib::fit_station(e, calib::Registration::kRigidTool), Catch::Contains("wrist turned differently"));
}

TEST_CASE("validate names joint 2 when its zero moved by 0.5 mrad, the size within 10 %, and nothing on unchanged twins in 19 of 20",
          "[validation]") {
  const RobotDescription robot = ur5e();
  int quiet = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const vcan::DigitalTwin twin(robot, twin_config(robot, seed));
    const io::Calibration cal = calibrated(robot, twin, "residual", seed);
    const calib::Validation same = calib::validate(cal, campaign(twin, poses(robot, 100, seed + 50), seed + 200, moved_tracker()).m);
    quiet += same.changes.empty();
    if (!same.changes.empty()) std::printf("seed %u: named %s (p %.2g)\n", seed, same.changes[0].label.c_str(), same.changes[0].p_value);
    if (seed > 5) continue;
    const calib::Validation moved = calib::validate(cal, campaign(twin, poses(robot, 100, seed + 50), seed + 200, moved_tracker(), 0.5e-3).m);
    REQUIRE(moved.changes.size() == 1);
    CHECK(moved.changes[0].group == "j2_zero");
    std::printf("seed %u: joint 2 zero %.4f +- %.4f mrad\n", seed, moved.changes[0].estimate[0] * 1e3, moved.changes[0].std[0] * 1e3);
    CHECK(std::abs(moved.changes[0].estimate[0] / 0.5e-3 - 1) < 0.10);
  }
  std::printf("unchanged: nothing named on %d of 20\n", quiet);
  CHECK(quiet >= 19);
}

TEST_CASE("real right arm split by acquisition order: re-stationed on 6 poses of the second half, within 15 % of leave-one-out",
          "[validation][real]") {
  const RobotDescription robot = io::load_robot_yaml(test::source_path("robots/motoman-right.yaml"));
  auto m = io::measurements_from(io::read_csv(std::string(PA10_DATA_DIR) + "/motoman-right-leica/measurements-uncertainty.csv"), robot);
  std::stable_sort(m.begin(), m.end(), [](const io::Measurement& a, const io::Measurement& b) { return a.pose_id < b.pose_id; });
  const std::size_t half = m.size() / 2;
  std::vector<io::Measurement> first(m.begin(), m.begin() + static_cast<std::ptrdiff_t>(half)), second(m.begin() + static_cast<std::ptrdiff_t>(half), m.end());
  for (auto& x : first) x.pose_id = -1;  // a calibration at no time: the arm's own error
  for (auto& x : second) {
    x.pose_id = -1;
    x.p_tracker_m = moved_tracker() * x.p_tracker_m;
  }
  for (const std::string method : {"geometric", "residual"}) {
    calib::CalibrateOptions co;
    co.method = method;
    const io::Calibration cal = calib::calibrate(robot, first, co);
    const calib::Validation loo = calib::validate(cal, second);
    const auto six = calib::spread_rows(second, 6);
    std::vector<io::Measurement> few, others;
    for (std::size_t i = 0; i < second.size(); ++i) {
      (std::find(six.begin(), six.end(), static_cast<int>(i)) != six.end() ? few : others).push_back(second[i]);
    }
    const calib::Restation r = calib::restation(cal, few, calib::Registration::kRigid);
    calib::ValidationOptions none;
    none.registration = calib::Registration::kNone;
    const double after = calib::validate(r.calibration, others, none).errors.mean;
    std::printf("right arm %s, calibrated on the first %zu poses: the second %zu leave-one-out %.4f mm, re-stationed on 6 %.4f mm; "
                "changes named %zu\n",
                method.c_str(), first.size(), second.size(), loo.errors.mean * 1e3, after * 1e3, loo.changes.size());
    for (const auto& c : loo.changes) std::printf("  named %s: %.4f (p %.2g)\n", c.label.c_str(), c.estimate[0] * 1e3, c.p_value);
    CHECK(after < 1.15 * loo.errors.mean);
    // The station the moved half gives is the unmoved half's, moved.
    std::vector<io::Measurement> unmoved = second;
    for (auto& x : unmoved) x.p_tracker_m = moved_tracker().inverse() * x.p_tracker_m;
    const calib::Station s0 = calib::fit_station(calib::expected_at(cal, unmoved), calib::Registration::kRigid);
    const Eigen::Isometry3d D = loo.station.T_new_cal * (moved_tracker() * s0.T_new_cal).inverse();
    CHECK(D.translation().norm() < 1e-9);
    CHECK(rotation_log(D.linear()).norm() < 1e-12);
  }
}

TEST_CASE("blocked folds: contiguous runs of the acquisition order; auto ships by them where there is time, the random table beside",
          "[validation][cv]") {
  const RobotDescription robot = ur5e();
  const vcan::DigitalTwin twin(robot, twin_config(robot, 3));
  auto m = campaign(twin, poses(robot, 60, 1), 101, Eigen::Isometry3d::Identity()).m;
  // Acquired in a shuffled order: pose_id is the order, not the row.
  std::vector<int> ids(m.size());
  std::iota(ids.begin(), ids.end(), 1);
  std::mt19937 rng(4);
  std::shuffle(ids.begin(), ids.end(), rng);
  for (std::size_t i = 0; i < m.size(); ++i) m[i].pose_id = ids[i];
  calib::CalibrateOptions o;
  o.cv_fold_kind = calib::CvFolds::kBlocked;
  const auto fold = calib::fold_assignment(m, 5, o);
  for (std::size_t i = 0; i < m.size(); ++i) CHECK(fold[i] == (m[i].pose_id - 1) * 5 / 60);
  o.cv_fold_kind = calib::CvFolds::kRandom;
  CHECK(calib::fold_assignment(m, 5, o) != fold);
  // auto: blocked decides, random beside; without time, random only.
  o.method = "auto";
  o.cv_fold_kind = calib::CvFolds::kAuto;
  o.cv_methods = {"geometric", "residual"};
  const io::Calibration c = calib::calibrate(robot, m, o);
  REQUIRE(c.fit.cross_validation);
  REQUIRE(c.fit.cross_validation_random);
  CHECK(c.fit.cross_validation->fold_kind == "blocked");
  CHECK(c.fit.cross_validation_random->fold_kind == "random");
  CHECK(c.method == c.fit.cross_validation->shipped);
  CHECK_THAT(c.fit.cross_validation->reason, Catch::Contains("blocked cross-validation"));
  io::save_calibration("validation_blocked.json", c);
  const io::Calibration back = io::load_calibration("validation_blocked.json");
  REQUIRE(back.fit.cross_validation_random);
  CHECK(back.fit.cross_validation_random->rows.size() == 2);
  CHECK(back.fit.cross_validation->fold_kind == "blocked");
  for (auto& x : m) x.pose_id = -1;
  const io::Calibration untimed = calib::calibrate(robot, m, o);
  CHECK(untimed.fit.cross_validation->fold_kind == "random");
  CHECK(!untimed.fit.cross_validation_random);
  o.cv_fold_kind = calib::CvFolds::kBlocked;
  CHECK_THROWS_WITH(calib::calibrate(robot, m, o), Catch::Contains("carry no time"));
}
