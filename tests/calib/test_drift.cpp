// The campaign's drift, separated from the arm's own error (issue 22): the drift model, its file
// form, change points, and calibrations of twins whose tracker drifts in a known way.
#include <nlohmann/json.hpp>
#include "pa10/calib/drift.hpp"
#include "pa10/calib/pipeline.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/compensator/rotation.hpp"
#include "pa10/io/calibration_file.hpp"
#include "pa10/vcan/twin.hpp"
#include "test_util.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <functional>
#include <random>

using namespace pa10;

namespace {

/// A true drift of the tracker frame at campaign fraction u in [0, 1]: p_t = c + R(w(u)) (p - c) + d(u).
struct TrueDrift {
  Vector3d centre = Vector3d::Zero();
  std::function<Vector3d(double)> d = [](double) { return Vector3d::Zero(); };
  std::function<Vector3d(double)> w = [](double) { return Vector3d::Zero(); };
  Vector3d apply(const Vector3d& p, double u) const { return centre + rotation_exp(w(u)) * (p - centre) + d(u); }
};

struct Campaign {
  std::vector<io::Measurement> m;
  std::vector<Vector3d> p_true;  ///< the twin's true reflector positions (tracker frame, no drift)
};

/// `n` random postures of the PA10 twin measured in that order (pose_id 0..n-1), the tracker
/// drifting by `drift` over the campaign. The same seeds give the same postures and noise.
Campaign campaign(const vcan::DigitalTwin& twin, int n, unsigned seed, const TrueDrift& drift) {
  std::mt19937 rng(seed);
  std::mt19937_64 noise(seed + 11);
  Campaign c;
  for (int k = 0; k < n; ++k) {
    const JointVector q = test::random_joints(twin.nominal(), rng);
    const Vector3d p = twin.true_position(q);
    const Vector3d reading = twin.tracker_reading(p, noise) - p;  // the tracker's noise alone
    io::Measurement x{q, drift.apply(p, static_cast<double>(k) / (n - 1)) + reading, k + 2};
    x.pose_id = k;
    c.m.push_back(x);
    c.p_true.push_back(p);
  }
  return c;
}

/// RMS over the campaign of |estimated - true| drift displacement at the measured places, the
/// truth taken relative to the campaign's end (the calibration's reference time).
double drift_error_m(const io::Drift& est, const TrueDrift& truth, const Campaign& c) {
  const int n = static_cast<int>(c.m.size());
  double ss = 0;
  for (int k = 0; k < n; ++k) {
    const double u = static_cast<double>(k) / (n - 1);
    const Vector3d ref = truth.apply(c.p_true[k], 1.0), at = truth.apply(c.p_true[k], u);
    const Vector3d est_disp = est.apply(ref, c.m[k].pose_id) - ref;
    ss += (est_disp - (at - ref)).squaredNorm();
  }
  return std::sqrt(ss / n);
}

double drift_rms_m(const io::Drift& est, const Campaign& c) {
  double ss = 0;
  for (const auto& x : c.m) ss += (est.apply(x.p_tracker_m, x.pose_id) - x.p_tracker_m).squaredNorm();
  return std::sqrt(ss / static_cast<double>(c.m.size()));
}

}  // namespace

TEST_CASE("the drift model: sessions and spline evaluated, removed exactly, written and read back, refused by path", "[drift]") {
  io::Drift d;
  d.kind = io::Drift::Kind::kSpline;
  d.time_column = "pose_id";
  d.times = {0, 10, 20};
  d.centre_m = Vector3d(1, 0, 0.5);
  io::DriftVector a, b;
  a << 1e-3, -2e-3, 0.5e-3, 1e-4, -2e-4, 3e-4, 2e-5;
  b << -0.5e-3, 0, 1e-3, 0, 1e-4, 0, 0;
  d.values = {a, b, io::DriftVector::Zero()};
  d.stds = {io::DriftVector::Constant(1e-5), io::DriftVector::Constant(1e-5), io::DriftVector::Zero()};
  CHECK(d.at(-5).isApprox(a));
  CHECK(d.at(5).isApprox(0.5 * (a + b)));
  CHECK(d.at(25).isZero());
  CHECK(d.at(std::nan("")).isZero());  // no time: the reference
  const Vector3d p(1.3, -0.2, 0.9);
  for (double t : {0.0, 3.0, 14.0, 20.0}) CHECK((d.remove(d.apply(p, t), t) - p).norm() < 1e-12);
  const Vector3d r = p - d.centre_m;
  CHECK((d.apply(p, 0) - (p + a.head<3>() + a.segment<3>(3).cross(r) + a[6] * r)).norm() < 1e-15);

  io::Drift s = d;
  s.kind = io::Drift::Kind::kSessions;
  s.times = {10, 20};
  CHECK(s.at(9.9).isApprox(a));
  CHECK(s.at(10).isApprox(b));
  CHECK(s.at(30).isZero());

  // The calibration file keeps it.
  io::Calibration c;
  c.robot = test::pa10_robot();
  c.method = "geometric";
  c.parameters = c.robot.nominal_parameters();
  c.nominal_registered = c.parameters;
  c.parameter_std = ParamVector::Zero(c.parameters.size());
  c.drift = d;
  c.drift.reference_time = 20;
  const io::Calibration back = io::from_json(io::to_json(c), "c.json");
  REQUIRE(back.drift.active());
  CHECK(back.drift.kind == io::Drift::Kind::kSpline);
  CHECK(back.drift.times == d.times);
  CHECK(back.drift.reference_time == 20);
  for (double t : {0.0, 7.0, 19.0}) CHECK((back.drift.apply(p, t) - d.apply(p, t)).norm() < 1e-15);
  auto refused = [&](const std::function<void(nlohmann::json&)>& f) {
    nlohmann::json j = io::to_json(c);
    f(j);
    try {
      (void)io::from_json(j, "c.json");
    } catch (const FileError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK_THAT(refused([](auto& j) { j["drift"]["kind"] = "wobbly"; }), Catch::Contains("drift.kind"));
  CHECK_THAT(refused([](auto& j) { j["drift"]["times"][1] = 0; }), Catch::Contains("drift.times[1]"));
  CHECK_THAT(refused([](auto& j) { j["drift"]["values"].erase(0); }), Catch::Contains("drift.values"));
  CHECK_THAT(refused([](auto& j) { j["drift"]["values"][0]["rotation_rad"][0] = 0.2; }), Catch::Contains("drift.values[0]"));
  CHECK_THAT(refused([](auto& j) { j["drift"]["time_column"] = "hour"; }), Catch::Contains("drift.time_column"));
}

TEST_CASE("change points: three steps in a noisy series found where they are, noise alone has none", "[drift]") {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Vector3d> x;
  const std::vector<std::size_t> truth{30, 55, 90};
  for (std::size_t i = 0; i < 200; ++i) {
    Vector3d v(g(rng), g(rng), g(rng));
    v *= 0.05;
    if (i >= 30) v += Vector3d(0.6, 0, 0);
    if (i >= 55) v += Vector3d(0, -0.8, 0.3);
    if (i >= 90) v += Vector3d(-0.5, 0, 0.5);
    x.push_back(v);
  }
  const std::vector<double> w(x.size(), 1.0);
  const auto found = calib::detect_change_points(x, w);
  REQUIRE(found.size() == truth.size());
  for (std::size_t k = 0; k < truth.size(); ++k) CHECK(std::abs(static_cast<int>(found[k]) - static_cast<int>(truth[k])) <= 1);
  // Noise alone has no break (the penalty's false alarms), in 20 series of 200.
  int false_breaks = 0;
  for (int k = 0; k < 20; ++k) {
    std::vector<Vector3d> noise;
    for (std::size_t i = 0; i < 200; ++i) noise.push_back(0.05 * Vector3d(g(rng), g(rng), g(rng)));
    false_breaks += static_cast<int>(calib::detect_change_points(noise, w).size());
  }
  CHECK(false_breaks == 0);
  // A series too short for two sessions of min_segment has none.
  CHECK(calib::detect_change_points(std::vector<Vector3d>(x.begin(), x.begin() + 9), std::vector<double>(9, 1.0)).empty());
}

TEST_CASE("a twin whose tracker drifts 0.3 mm / 0.2 mrad over the campaign: the drift recovered, the robot as without it", "[drift][calib]") {
  const RobotDescription robot = test::pa10_robot();
  const vcan::DigitalTwin twin(robot, vcan::TwinConfig{});
  TrueDrift truth;
  truth.centre = Vector3d(0.9, 0.1, 0.6);
  const Vector3d dir = Vector3d(1, -2, 0.5).normalized(), axis = Vector3d(0.3, 0.4, 1).normalized();
  truth.d = [dir](double u) { return Vector3d(0.3e-3 * 0.5 * (1 - std::cos(M_PI * u)) * dir); };
  truth.w = [axis](double u) { return Vector3d(0.2e-3 * std::sin(0.5 * M_PI * u) * axis); };
  const int n = 300;
  const Campaign drifting = campaign(twin, n, 3, truth), still = campaign(twin, n, 3, TrueDrift{});
  calib::CalibrateOptions co;
  co.method = "method1";
  co.drift = calib::parse_drift_choice("spline:4");
  const io::Calibration with = calib::calibrate(robot, drifting.m, co);
  co.drift = calib::parse_drift_choice("off");
  const io::Calibration rigid_on_still = calib::calibrate(robot, still.m, co);
  REQUIRE(with.drift.active());
  const double err = drift_error_m(with.drift, truth, drifting);
  // The robot against the same campaign without the drift: their parameters may take different
  // gauges (which of two near-equal columns is fixed), so compared as what they predict, on 100
  // postures in the still tracker's frame (the drifting one at the campaign's start, where the
  // tracker had not moved yet), against the prediction's own 1 sigma from the covariance.
  std::mt19937 rng(17);
  std::vector<JointVector> qs;
  for (int k = 0; k < 100; ++k) qs.push_back(test::random_joints(robot, rng));
  const std::vector<double> sig = calib::predicted_sigma_m(rigid_on_still, qs);
  double ss = 0, ssig = 0;
  for (std::size_t k = 0; k < qs.size(); ++k) {
    const Vector3d a = with.drift.apply(with.model().position(qs[k]), 0.0), b = rigid_on_still.model().position(qs[k]);
    ss += (a - b).squaredNorm();
    ssig += 3 * sig[k] * sig[k];
  }
  const double diff = std::sqrt(ss / qs.size()), sigma = std::sqrt(ssig / qs.size());
  std::printf("PA10 twin, %d poses, drift 0.3 mm / 0.2 mrad: recovered within %.1f um RMS; the robot against the campaign without drift: "
              "%.1f um RMS apart, the prediction's sigma %.1f um\n", n, err * 1e6, diff * 1e6, sigma * 1e6);
  CHECK(err < 20e-6);
  CHECK(diff < sigma);
  // Without a drift, the same spline stays rigid.
  co.drift = calib::parse_drift_choice("spline:4");
  const io::Calibration spline_on_still = calib::calibrate(robot, still.m, co);
  const double rest = drift_rms_m(spline_on_still.drift, still);
  std::printf("the same campaign without drift, spline:4: %.2f um of drift recovered (RMS)\n", rest * 1e6);
  CHECK(rest < 5e-6);
}

TEST_CASE("a twin that warms up: three steps of 0.5-1 mm in the first quarter are found as sessions, each within 3 poses", "[drift][calib]") {
  const RobotDescription robot = test::pa10_robot();
  const vcan::DigitalTwin twin(robot, vcan::TwinConfig{});
  const int n = 200;
  const std::vector<int> at{14, 27, 41};  // the first pose after each step
  const std::vector<Vector3d> step{Vector3d(0.5e-3, 0.3e-3, 0), Vector3d(-0.3e-3, 0, 0.8e-3), Vector3d(0, -0.6e-3, -0.2e-3)};
  TrueDrift truth;
  truth.d = [&](double u) {
    Vector3d v = Vector3d::Zero();
    const double k = u * (n - 1);
    for (std::size_t s = 0; s < at.size(); ++s) {
      if (k >= at[s] - 1e-9) v += step[s];
    }
    return v;
  };
  for (const auto& s : step) REQUIRE((s.norm() >= 0.5e-3 && s.norm() <= 1e-3));
  const Campaign c = campaign(twin, n, 4, truth);
  calib::CalibrateOptions co;
  co.method = "geometric";
  co.drift = calib::parse_drift_choice("sessions");
  const io::Calibration cal = calib::calibrate(robot, c.m, co);
  REQUIRE(cal.drift.kind == io::Drift::Kind::kSessions);
  std::string found;
  for (double t : cal.drift.times) found += " " + std::to_string(t);
  std::printf("PA10 twin warming up, steps before poses 14, 27, 41: sessions from pose%s; recovered within %.1f um RMS\n", found.c_str(),
              drift_error_m(cal.drift, truth, c) * 1e6);
  REQUIRE(cal.drift.times.size() == at.size());
  for (std::size_t s = 0; s < at.size(); ++s) CHECK(std::abs(cal.drift.times[s] - (at[s] - 0.5)) <= 3);
  CHECK(drift_error_m(cal.drift, truth, c) < 30e-6);
}

TEST_CASE("sessions from the file's session column: each starts midway, interleaved sessions refused by line, no time refused", "[drift]") {
  std::vector<io::Measurement> m;
  for (int k = 0; k < 12; ++k) {
    io::Measurement x{JointVector::Zero(7), Vector3d::Zero(), k + 2};
    x.pose_id = 2 * k;
    x.session = k < 4 ? 0 : k < 9 ? 1 : 2;
    m.push_back(x);
  }
  const io::Drift d = calib::sessions_from_column(m, "pose_id");
  REQUIRE(d.kind == io::Drift::Kind::kSessions);
  CHECK(d.times == std::vector<double>{7, 17});  // between poses 6 | 8 and 16 | 18
  CHECK_THAT(d.source, Catch::Contains("3 sessions"));
  m[5].session = 2;  // session 2 now begins (pose 10) before session 1 has ended (pose 16)
  CHECK_THROWS_WITH(calib::sessions_from_column(m, "pose_id"), Catch::Contains("line 7") && Catch::Contains("session 2"));
  m[5].session = 1;
  m[3].pose_id = -1;
  CHECK_THROWS_WITH(calib::sessions_from_column(m, "pose_id"), Catch::Contains("line 5") && Catch::Contains("no pose_id"));
  for (auto& x : m) x.session = 0;
  m[3].pose_id = 6;
  CHECK(calib::sessions_from_column(m, "pose_id").kind == io::Drift::Kind::kNone);  // one session: rigid
}
