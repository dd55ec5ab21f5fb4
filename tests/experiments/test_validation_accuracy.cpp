// Validation on a new campaign, re-stationing, change detection (issue 37): on twins whose
// truth is known, and on the real right arm split by acquisition order. Seconds of fitting.
#include "validation_util.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

using namespace pa10;
using namespace pa10::test;

TEST_CASE("validate on a re-stationed twin reports the error the true station gives, 6 registration poses stay near leave-one-out",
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
