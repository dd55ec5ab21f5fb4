// Re-stationing and blocked folds (issue 37): the moved calibration is exact, sets that cannot
// pin a station are refused, the folds follow the acquisition order.
#include "validation_util.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

using namespace pa10;
using namespace pa10::test;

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

TEST_CASE("blocked folds: contiguous runs of the acquisition order, auto ships by them where there is time, the random table beside",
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

TEST_CASE("restation rigid+tool recovers a reflector put back 1 mm off, and the moved file predicts with it", "[validation]") {
  const RobotDescription robot = ur5e();
  const vcan::DigitalTwin twin(robot, twin_config(robot, 3));
  const io::Calibration cal = calibrated(robot, twin, "geometric", 1);
  const Vector3d shift(1.0e-3, -0.5e-3, 0.8e-3);  // flange frame
  std::mt19937_64 noise(8);
  std::vector<io::Measurement> m;
  for (const auto& q : poses(robot, 30, 4)) {
    const Matrix3d R = calib::predicted_orientation(twin.true_model(), io::Tool{}, q);
    m.push_back({q, moved_tracker() * (twin.measure(q, noise) + R * shift), static_cast<int>(m.size()) + 2});
  }
  const calib::Restation r = calib::restation(cal, m, calib::Registration::kRigidTool);
  REQUIRE(r.station.covariance.rows() == 9);
  const Vector3d sigma = r.station.covariance.bottomRightCorner<3, 3>().diagonal().cwiseSqrt();
  std::printf("rigid+tool: shift found %.4f %.4f %.4f mm (true 1, -0.5, 0.8), 1 sigma %.4f %.4f %.4f mm\n", r.station.reflector_shift_m[0] * 1e3,
              r.station.reflector_shift_m[1] * 1e3, r.station.reflector_shift_m[2] * 1e3, sigma[0] * 1e3, sigma[1] * 1e3, sigma[2] * 1e3);
  for (int a = 0; a < 3; ++a) CHECK(std::abs(r.station.reflector_shift_m[a] - shift[a]) < 3 * sigma[a]);
  CHECK((r.station.reflector_shift_m - shift).norm() < 0.25e-3);
  // Without the tool the shift is left in the residuals.
  const calib::Restation rigid = calib::restation(cal, m, calib::Registration::kRigid);
  CHECK(rigid.station.rms_m > 2 * r.station.rms_m);
  const int refl = cal.robot.structure().reflector();
  CHECK((r.calibration.parameters.segment<3>(refl) - cal.parameters.segment<3>(refl) - r.station.reflector_shift_m).norm() < 1e-12);
}

TEST_CASE("auto: where a blocked run cannot place its own tracker frame, the random folds decide and say so", "[validation][cv]") {
  const RobotDescription robot = ur5e();
  const vcan::DigitalTwin twin(robot, twin_config(robot, 3));
  // 5 postures, each measured 6 times in a row: every contiguous run is one or two points.
  const auto q5 = poses(robot, 5, 2);
  std::vector<JointVector> q;
  for (const auto& x : q5) q.insert(q.end(), 6, x);
  auto m = campaign(twin, q, 31, Eigen::Isometry3d::Identity()).m;
  for (std::size_t i = 0; i < m.size(); ++i) m[i].pose_id = static_cast<int>(i) + 1;
  calib::CalibrateOptions o;
  o.method = "auto";
  o.cv_methods = {"geometric", "method1"};
  const io::Calibration c = calib::calibrate(robot, m, o);
  REQUIRE(c.fit.cross_validation);
  CHECK(c.fit.cross_validation->fold_kind == "random");
  CHECK(!c.fit.cross_validation_random);
  o.cv_fold_kind = calib::CvFolds::kBlocked;
  CHECK_THROWS_WITH(calib::calibrate(robot, m, o), Catch::Contains("do not pin the station"));
}
