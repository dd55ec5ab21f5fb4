// Joint wobble (issue 22, item 4): a twin whose joint's axis placement wobbles with its angle,
// recovered by Method I; the --wobble option's forms.
#include "pa10/calib/pipeline.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/vcan/twin.hpp"
#include "test_util.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

using namespace pa10;

namespace {
/// Joint j's wobble at angle a from parameter vector p of structure s: x y z [m], rx ry [rad]
/// and the rotation about the axis with the joint's transmission sinusoids added (the two are the
/// same columns of the fit at integer periods: only their sum is identifiable).
Eigen::Matrix<double, 6, 1> wobble_at(const ChainStructure& s, const ParamVector& p, int j, double a) {
  Eigen::Matrix<double, 6, 1> e = Eigen::Matrix<double, 6, 1>::Zero();
  for (int k = 1; k <= s.joint(j).wobble; ++k) {
    for (int c = 0; c < 6; ++c) {
      const int i = s.wobble(j) + 12 * (k - 1) + 2 * c;
      e[c] += p[i] * std::sin(k * a) + p[i + 1] * std::cos(k * a);
    }
  }
  for (int k = 0; k < s.joint(j).periods; ++k) {
    const double w = s.joint(j).period[static_cast<std::size_t>(k)];
    e[5] += p[s.gear(j) + 2 * k] * std::sin(w * a) + p[s.gear(j) + 2 * k + 1] * std::cos(w * a);
  }
  return e;
}

/// n random postures of the twin's robot measured by the twin (postures and noise from the seeds).
std::vector<io::Measurement> random_campaign(const vcan::DigitalTwin& twin, int n, unsigned posture_seed, unsigned noise_seed) {
  std::mt19937 rng(posture_seed);
  std::mt19937_64 noise(noise_seed);
  std::vector<io::Measurement> m;
  for (int k = 0; k < n; ++k) {
    const JointVector q = test::random_joints(twin.nominal(), rng);
    m.push_back(io::Measurement{q, twin.measure(q, noise), k + 2});
  }
  return m;
}
}  // namespace

TEST_CASE("a twin with a wobbling joint: Method I recovers the 6-DoF wobble within 10 % of its amplitude", "[wobble][calib]") {
  const RobotDescription robot = test::pa10_robot();
  vcan::TwinConfig cfg;
  const int joint = 0;
  cfg.wobble.push_back({joint, 2, 0.1e-3, 0.2e-3});  // 0.1 mm, 0.2 mrad per coefficient (first harmonic)
  const vcan::DigitalTwin twin(robot, cfg);
  REQUIRE(twin.true_model().structure().joint(joint).wobble == 2);
  const std::vector<io::Measurement> m = random_campaign(twin, 300, 7, 8);
  calib::CalibrateOptions co;
  co.method = "method1";
  co.wobble = "1:2";
  const io::Calibration c = calib::calibrate(robot, m, co);
  const ChainStructure s = c.robot.structure();
  REQUIRE(s == twin.true_model().structure());
  // The identifiable part of a wobble: seen from the joint's turning frame (Rz(q)^T e(q)), a
  // constant is a fixed placement after the joint, which the geometric parameters carry (the
  // first harmonics of x, y, rx, ry in the joint's frame are partly that); so compared with that
  // constant (the turn's mean) removed, over the joint's range.
  auto turning = [&](const ParamVector& p, double a) {
    const Eigen::Matrix<double, 6, 1> e = wobble_at(s, p, joint, a);
    const Eigen::Matrix3d Rt = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix().transpose();
    Eigen::Matrix<double, 6, 1> r;
    r << Rt * e.head<3>(), Rt * e.tail<3>();
    return r;
  };
  auto turn_mean = [&](const ParamVector& p) {
    Eigen::Matrix<double, 6, 1> mean = Eigen::Matrix<double, 6, 1>::Zero();
    for (int i = 0; i < 360; ++i) mean += turning(p, 2 * M_PI * i / 360) / 360.0;
    return mean;
  };
  const ParamVector& pt = twin.true_parameters();
  const Eigen::Matrix<double, 6, 1> mt = turn_mean(pt), mf = turn_mean(c.parameters);
  const double lo = robot.joints[joint].lower_rad, hi = robot.joints[joint].upper_rad;
  double tt = 0, tr = 0, et = 0, er = 0;
  const int steps = 200;
  for (int i = 0; i <= steps; ++i) {
    const double a = lo + (hi - lo) * i / steps;
    const Eigen::Matrix<double, 6, 1> t = turning(pt, a) - mt, f = turning(c.parameters, a) - mf;  // (not auto: an Eigen expression of temporaries)
    tt += t.head<3>().squaredNorm();
    tr += t.tail<3>().squaredNorm();
    et += (f - t).head<3>().squaredNorm();
    er += (f - t).tail<3>().squaredNorm();
  }
  const double amp_t = std::sqrt(tt / (steps + 1)), amp_r = std::sqrt(tr / (steps + 1));
  const double err_t = std::sqrt(et / (steps + 1)), err_r = std::sqrt(er / (steps + 1));
  std::printf("PA10 twin, joint 1 wobbling (order 2): translation %.1f um RMS, recovered within %.1f um (%.1f %%); rotation %.1f urad RMS, "
              "within %.1f urad (%.1f %%); Method I mean error %.1f um on the measurements\n",
              amp_t * 1e6, err_t * 1e6, 100 * err_t / amp_t, amp_r * 1e6, err_r * 1e6, 100 * err_r / amp_r, c.fit.method1->mean_after_mm * 1e3);
  CHECK(err_t < 0.10 * amp_t);
  CHECK(err_r < 0.10 * amp_r);
  // Without the wobble in the model, the same campaign's fit is far worse: the test can fail.
  co.wobble = "off";
  const io::Calibration plain = calib::calibrate(robot, m, co);
  std::printf("the same campaign, Method I without the wobble: mean error %.1f um\n", plain.fit.method1->mean_after_mm * 1e3);
  CHECK(plain.fit.method1->mean_after_mm > 2 * c.fit.method1->mean_after_mm);
}

TEST_CASE("the wobble option: description, off, a list by name or number, refused with the entry named", "[wobble]") {
  RobotDescription r = test::motoman_robot();
  r.joints[1].wobble = 3;
  CHECK(calib::with_wobble(r, "description").joints[1].wobble == 3);
  CHECK(calib::wobble_spec(calib::with_wobble(r, "off")) == "off");
  const std::string first = r.joints[1].name.empty() ? "2" : r.joints[1].name;
  const RobotDescription w = calib::with_wobble(r, "2:4,3:1");
  CHECK(w.joints[1].wobble == 4);
  CHECK(w.joints[2].wobble == 1);
  CHECK(w.joints[3].wobble == 0);
  CHECK(calib::wobble_spec(w) == first + ":4," + (r.joints[2].name.empty() ? "3" : r.joints[2].name) + ":1");
  CHECK_THROWS_WITH(calib::with_wobble(r, "2:5"), Catch::Contains("'2:5'") && Catch::Contains("0 to 4"));
  CHECK_THROWS_WITH(calib::with_wobble(r, "9:1"), Catch::Contains("'9' is not a joint"));
  CHECK_THROWS_WITH(calib::with_wobble(r, "2"), Catch::Contains("JOINT:ORDER"));
  CHECK_THROWS_WITH(calib::with_wobble(r, "2:4,3:4,4:4,5:1"), Catch::Contains("at most 12"));
}

TEST_CASE("wobble auto: Method I's cross-validation finds the wobbling joint and its order", "[wobble][calib]") {
  const RobotDescription robot = test::pa10_robot();
  vcan::TwinConfig cfg;
  cfg.wobble.push_back({0, 2, 0.1e-3, 0.2e-3});
  const vcan::DigitalTwin twin(robot, cfg);
  const std::vector<io::Measurement> m = random_campaign(twin, 120, 11, 12);
  calib::CalibrateOptions co;
  co.wobble = "auto";
  co.cv_folds = 3;  // (22 cross-validations of Method I: kept short)
  io::CrossValidation sel;
  const RobotDescription chosen = calib::resolve_wobble(robot, m, co, &sel);
  std::printf("wobble auto on the PA10 twin (joint 1 wobbling, order 2): %s; Method I CV %.1f um without, ", sel.shipped.c_str(),
              sel.rows.front().mean_mm * 1e3);
  // The row of the joint-1 order chosen, and the table: none, then three orders per driven joint.
  REQUIRE(sel.rows.size() == 1 + 3 * 7);
  CHECK(sel.rows.front().method == "none");
  CHECK(chosen.joints[0].wobble >= 2);
  const std::string j1 = (robot.joints[0].name.empty() ? "1" : robot.joints[0].name) + ":" + std::to_string(chosen.joints[0].wobble);
  const auto it = std::find_if(sel.rows.begin(), sel.rows.end(), [&](const io::CvRow& r) { return r.method == j1; });
  REQUIRE(it != sel.rows.end());
  std::printf("%.1f um with %s\n", it->mean_mm * 1e3, j1.c_str());
  CHECK(it->mean_mm < 0.5 * sel.rows.front().mean_mm);
  CHECK(-it->paired_diff_mm > 3 * it->paired_se_mm);
  CHECK(calib::wobble_spec(chosen) == sel.shipped);
  // Too few poses for a 5-fold CV: no wobble, said so.
  const std::vector<io::Measurement> few(m.begin(), m.begin() + 11);
  CHECK(calib::wobble_spec(calib::resolve_wobble(robot, few, co)) == "off");
}
