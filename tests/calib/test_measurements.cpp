// Measurements as they come: the optional columns, several reflectors and a 6-DoF probe, the
// tracker's own uncertainty, gross errors, and the noise level from the data.
#include "pa10/calib/identification.hpp"
#include "pa10/calib/outliers.hpp"
#include "pa10/calib/pipeline.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/io/csv.hpp"
#include "pa10/io/robot_io.hpp"
#include "pa10/vcan/twin.hpp"
#include "test_util.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <unistd.h>
#include <cstdio>
#include <random>
#include <set>
#include <sstream>

using namespace pa10;

namespace {

RobotDescription shipped(const std::string& name) { return io::load_robot_yaml(test::source_path("robots/" + name + ".yaml")); }

/// A purely geometric twin (every parameter deviates, seeded; no non-geometric terms).
vcan::TwinConfig geometric_twin(unsigned seed) {
  vcan::TwinConfig c;
  c.seed = seed;
  c.dh_length_sigma_m = 1e-3;
  c.dh_angle_sigma_rad = 1e-3;
  c.reflector_sigma_m = 1e-3;
  c.gear_scale = 0;
  c.compliance_scale = 0;
  c.compliance_rad.clear();
  c.unmodelled_scale = 0;
  return c;
}

io::CsvTable table(const std::string& text) {
  std::istringstream in(text);
  return io::parse_csv(in, "m.csv");
}

std::string error_of(const std::string& text, const RobotDescription& r) {
  try {
    (void)io::measurements_from(table(text), r);
  } catch (const FileError& e) {
    return e.what();
  }
  return "";
}

double mean_error(const KinematicModel& model, const std::vector<io::Measurement>& m) { return calib::model_errors(model, m).mean; }

}  // namespace

TEST_CASE("measurement files: the optional columns are read, written back and refused by name and line", "[measurements]") {
  const RobotDescription r = test::pa10_robot();
  const std::string head = "q1_rad,q2_rad,q3_rad,q4_rad,q5_rad,q6_rad,q7_rad,x_mm,y_mm,z_mm";
  const auto m = io::measurements_from(
      table(head + ",smr,qw,qx,qy,qz,ux_mm,uy_mm,uz_mm,urot_mrad\n0,0.1,0,0.2,0,0.3,0,1000,2,3,2,0.7071068,0,0.7071068,0,0.01,0.02,0.03,0.2\n"),
      r);
  REQUIRE(m.size() == 1);
  CHECK(m[0].smr == 2);
  CHECK(m[0].has_orientation);
  CHECK(m[0].orientation.w() == Approx(std::sqrt(0.5)));
  CHECK(m[0].orientation.y() == Approx(std::sqrt(0.5)));
  CHECK(m[0].sigma_m.isApprox(Vector3d(1e-5, 2e-5, 3e-5)));
  CHECK(m[0].sigma_rot_rad == Approx(2e-4));
  // u_mm alone: spread evenly over the axes.
  const auto u = io::measurements_from(table(head + ",u_mm\n0,0,0,0,0,0,0,1,2,3,0.0173205\n"), r);
  CHECK(u[0].sigma_m.isApprox(Vector3d::Constant(1e-5), 1e-5));
  // Written back and read again: the same rows.
  const std::string path = "/tmp/pa10_measurements_roundtrip.csv";
  io::write_measurements(path, m, "round trip");
  const auto back = io::measurements_from(io::read_csv(path), r);
  REQUIRE(back.size() == 1);
  CHECK(back[0].smr == 2);
  CHECK(back[0].orientation.isApprox(m[0].orientation));
  CHECK(back[0].sigma_m.isApprox(m[0].sigma_m));
  CHECK(back[0].sigma_rot_rad == Approx(m[0].sigma_rot_rad));
  std::remove(path.c_str());
  // Malformed columns: named, with the line.
  const std::string row = "0,0,0,0,0,0,0,1,2,3";
  CHECK_THAT(error_of(head + ",u_mm\n" + row + ",-0.1\n", r), Catch::Contains("m.csv:2") && Catch::Contains("u_mm") && Catch::Contains("negative"));
  CHECK_THAT(error_of(head + ",qw,qx,qy,qz\n" + row + ",1,0.1,0,0\n", r), Catch::Contains("qw") && Catch::Contains("unit quaternion"));
  CHECK_THAT(error_of(head + ",qw,qx,qy\n" + row + ",1,0,0\n", r), Catch::Contains("qz") && Catch::Contains("come together"));
  CHECK_THAT(error_of(head + ",ux_mm,uy_mm\n" + row + ",1,1\n", r), Catch::Contains("uz_mm"));
  CHECK_THAT(error_of(head + ",smr\n" + row + ",1.5\n", r), Catch::Contains("smr") && Catch::Contains("integer"));
  CHECK_THAT(error_of(head + ",smr\n" + row + ",8\n", r), Catch::Contains("smr"));
  CHECK_THAT(error_of(head + ",urot_mrad\n" + row + ",0.1\n", r), Catch::Contains("urot_mrad") && Catch::Contains("without an orientation"));
  CHECK_THAT(error_of(head + ",u_mm\n" + row + ",abc\n", r), Catch::Contains("u_mm") && Catch::Contains("not a number"));
  // When it was measured: pose_id a non-negative integer, t_s any finite time; both written back.
  CHECK_THAT(error_of(head + ",pose_id\n" + row + ",1.5\n", r), Catch::Contains("m.csv:2") && Catch::Contains("pose_id"));
  CHECK_THAT(error_of(head + ",pose_id\n" + row + ",-1\n", r), Catch::Contains("pose_id"));
  CHECK_THAT(error_of(head + ",t_s\n" + row + ",nan\n", r), Catch::Contains("t_s"));
  const auto timed = io::measurements_from(table(head + ",pose_id,t_s\n" + row + ",7,12.5\n"), r);
  CHECK(timed[0].pose_id == 7);
  CHECK(timed[0].t_s == 12.5);
  const std::string tf = "/tmp/pa10_timed_" + std::to_string(::getpid()) + ".csv";
  io::write_measurements(tf, timed);
  const auto timed_back = io::measurements_from(io::read_csv(tf), r);
  CHECK(timed_back[0].pose_id == 7);
  CHECK(timed_back[0].t_s == 12.5);
  std::remove(tf.c_str());
  // The shared right-arm file's acquisition order.
  const auto right = io::measurements_from(io::read_csv(std::string(PA10_DATA_DIR) + "/motoman-right-leica/measurements-uncertainty.csv"), shipped("motoman-right"));
  CHECK(right.front().pose_id == 1);
  CHECK(std::all_of(right.begin(), right.end(), [](const io::Measurement& x) { return x.pose_id >= 1; }));
}

TEST_CASE("three reflectors or a 6-DoF probe against one reflector, the same poses: no worse, the tool's orientation identified",
          "[measurements][calib]") {
  // A UR5e twin with a positioning campaign: the wrist turns little (+-0.3 rad), as with a
  // position-only plan. Truth: nests 1 and 2 about 60 mm from the chain's reflector, a probe
  // frame turned on the flange. Tracker: 15 um + 6 um/m per axis and 0.17 mrad (a T-Mac).
  const RobotDescription robot = shipped("ur5e");
  const vcan::DigitalTwin twin(robot, geometric_twin(3));
  const KinematicModel& truth = twin.true_model();
  calib::Tool tool;
  tool.smr = {1, 2};
  const Vector3d own = truth.parameters().segment<3>(truth.structure().reflector());
  tool.offset_m = {own + Vector3d(0.06, 0.0, 0.01), own + Vector3d(-0.02, 0.055, -0.01)};
  tool.offset_std_m = {Vector3d::Zero(), Vector3d::Zero()};
  tool.probe = true;
  tool.R_flange_probe = Eigen::AngleAxisd(0.3, Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  std::mt19937 rng(5);
  std::mt19937_64 noise(6);
  std::normal_distribution<double> g;
  const JointVector lo = robot.lower_limits(), hi = robot.upper_limits();
  std::vector<io::Measurement> one, three, probe;
  constexpr int kPoses = 40;
  for (int k = 0; k < kPoses; ++k) {
    JointVector q(6);
    for (int j = 0; j < 6; ++j) {
      q[j] = j < 3 ? std::uniform_real_distribution<double>(std::max(lo[j], -2.5), std::min(hi[j], 2.5))(rng)
                   : std::uniform_real_distribution<double>(-0.3, 0.3)(rng);
    }
    for (int s = 0; s < 3; ++s) {
      const Vector3d p = calib::predicted_position(truth, tool, s, q);
      const double sd = 15e-6 + 6e-6 * p.norm();
      io::Measurement x;
      x.q_rad = q;
      x.p_tracker_m = p + sd * Vector3d(g(noise), g(noise), g(noise));
      x.line = 2 + 3 * k + s;
      x.smr = s;
      x.sigma_m.setConstant(sd);
      three.push_back(x);
      if (s == 0) {
        one.push_back(x);
        const Vector3d w = 1.7e-4 * Vector3d(g(noise), g(noise), g(noise));
        x.has_orientation = true;
        x.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() *
                                           calib::predicted_orientation(truth, tool, q));
        x.sigma_rot_rad = 1.7e-4;
        probe.push_back(x);
      }
    }
  }
  calib::CalibrateOptions co;
  co.method = "geometric";
  const auto c1 = calib::calibrate(robot, one, co), c3 = calib::calibrate(robot, three, co), cp = calib::calibrate(robot, probe, co);
  // Verification: the chain's reflector at 300 postures over the whole workspace.
  std::vector<io::Measurement> test;
  std::mt19937 vr(99);
  for (int k = 0; k < 300; ++k) {
    const JointVector q = test::random_joints(robot, vr);
    test.push_back({q, truth.position(q), k});
  }
  const double e1 = mean_error(c1.model(), test), e3 = mean_error(c3.model(), test), ep = mean_error(cp.model(), test);
  auto names = [](const io::FitSummary& f) {
    std::string s;
    for (const auto& n : f.unidentifiable) s += " " + n;
    return s;
  };
  std::printf("UR5e twin, %d poses, wrist +-0.3 rad; verification mean error: one reflector %.4f mm, three %.4f mm, 6-DoF probe %.4f mm\n",
              kPoses, e1 * 1e3, e3 * 1e3, ep * 1e3);
  std::printf("  unidentifiable: one reflector:%s\n  three reflectors:%s\n  6-DoF probe:%s\n", names(*c1.fit.geometric).c_str(),
              names(*c3.fit.geometric).c_str(), names(*cp.fit.geometric).c_str());
  CHECK(e3 <= 1.05 * e1);
  CHECK(ep <= 1.05 * e1);
  CHECK(c3.fit.geometric->unidentifiable.size() <= c1.fit.geometric->unidentifiable.size());
  CHECK(cp.fit.geometric->unidentifiable.size() <= c1.fit.geometric->unidentifiable.size());
  // The further nests, relative to the chain's reflector (the flange frame's own placement is a
  // gauge: what the campaign cannot see of the last link's parameters moves every nest alike).
  REQUIRE(c3.tool.smr == std::vector<int>{1, 2});
  const Vector3d own_fit = c3.parameters.segment<3>(robot.structure().reflector());
  for (int k = 0; k < 2; ++k) {
    const Vector3d fit = c3.tool.offset_m[static_cast<std::size_t>(k)] - own_fit, want = tool.offset_m[static_cast<std::size_t>(k)] - own;
    INFO("nest " << k + 1 << " relative to the reflector: " << fit.transpose() << " vs " << want.transpose());
    CHECK((fit - want).norm() < 0.15e-3);
    CHECK(c3.tool.offset_std_m[static_cast<std::size_t>(k)].maxCoeff() < 1e-4);
  }
  // The probe's orientation on the flange: before (the chordal mean under the registered nominal
  // model) and after calibration.
  REQUIRE(cp.tool.probe);
  const calib::Tool start = calib::tool_for(KinematicModel(robot.structure(), cp.nominal_registered), probe);
  const double before = Eigen::AngleAxisd(start.R_flange_probe.transpose() * tool.R_flange_probe).angle();
  const double after = Eigen::AngleAxisd(cp.tool.R_flange_probe.transpose() * tool.R_flange_probe).angle();
  // The orientation error of the probe over the verification postures, nominal vs calibrated.
  double rot_before = 0, rot_after = 0;
  for (const auto& x : test) {
    const Matrix3d Rt = calib::predicted_orientation(truth, tool, x.q_rad);
    rot_before += Eigen::AngleAxisd(calib::predicted_orientation(KinematicModel(robot.structure(), cp.nominal_registered), start, x.q_rad).transpose() * Rt).angle();
    rot_after += Eigen::AngleAxisd(calib::predicted_orientation(cp.model(), cp.tool, x.q_rad).transpose() * Rt).angle();
  }
  rot_before /= static_cast<double>(test.size());
  rot_after /= static_cast<double>(test.size());
  std::printf("  probe on the flange: %.3f mrad off before, %.4f mrad after (1 sigma %.4f %.4f %.4f mrad); tool orientation over the "
              "verification postures: %.3f mrad before, %.4f mrad after\n",
              before * 1e3, after * 1e3, cp.tool.probe_std_rad[0] * 1e3, cp.tool.probe_std_rad[1] * 1e3, cp.tool.probe_std_rad[2] * 1e3,
              rot_before * 1e3, rot_after * 1e3);
  CHECK(after < before);
  CHECK(rot_after < rot_before / 5);
  CHECK(cp.fit.geometric->noise_mrad > 0);
}

TEST_CASE("the noise from the data: a description whose unmodelled is 30x the real residual does not hold the fit back",
          "[measurements][calib]") {
  // A PA10 twin (its usual errors), 216 poses (a 6 x 6 x 6 campaign's count), held-out 300.
  RobotDescription robot = test::pa10_robot();
  const vcan::DigitalTwin twin(robot, vcan::TwinConfig{});
  auto draw = [&](int n, unsigned seed) {
    std::mt19937 rng(seed);
    std::mt19937_64 noise(seed + 7);
    std::vector<io::Measurement> m;
    for (int k = 0; k < n; ++k) {
      const JointVector q = test::random_joints(robot, rng);
      m.push_back({q, twin.measure(q, noise), k + 2});
    }
    return m;
  };
  const auto train = draw(216, 1), test = draw(300, 2);
  calib::CalibrateOptions co;
  co.method = "geometric";
  co.prior = calib::NoisePrior::kOff;
  const auto plain = calib::calibrate(robot, train, co);
  const double residual = plain.fit.geometric->rms_after_mm * 1e-3 / std::sqrt(3.0);
  // The description's tolerances (typical of this class), `unmodelled` 30x what is left.
  robot.tolerances.dh_length_m = 5e-4;
  robot.tolerances.dh_angle_rad = 5e-4;
  robot.tolerances.base_length_m = 2e-3;
  robot.tolerances.base_angle_rad = 5e-3;
  robot.tolerances.reflector_m = 1e-3;
  robot.tolerances.unmodelled_m = 30 * residual;
  REQUIRE(robot.tolerances.present());
  co.prior = calib::NoisePrior::kDescription;
  const auto fixed = calib::calibrate(robot, train, co);
  co.prior = calib::NoisePrior::kAuto;
  const auto automatic = calib::calibrate(robot, train, co);
  const double e_plain = mean_error(plain.model(), test), e_fixed = mean_error(fixed.model(), test),
               e_auto = mean_error(automatic.model(), test);
  std::printf("PA10 twin, 216 poses, unmodelled declared %.3f mm (30x %.4f): held-out mean error plain %.4f mm, the description's noise "
              "%.4f mm, the noise from the data %.4f mm (%.4f mm per coordinate, %s)\n",
              robot.tolerances.unmodelled_m * 1e3, residual * 1e3, e_plain * 1e3, e_fixed * 1e3, e_auto * 1e3,
              automatic.fit.geometric->noise_mm, automatic.fit.geometric->noise_source.c_str());
  CHECK(e_auto <= 1.05 * e_plain);
  CHECK(automatic.fit.geometric->noise_mm < 3 * residual * 1e3);
  CHECK_THAT(automatic.fit.geometric->noise_source, Catch::Contains("data"));
  // Too few poses to tell: the description's value stays, said so.
  const auto few = calib::calibrate(robot, draw(12, 3), co);
  CHECK_THAT(few.fit.geometric->noise_source, Catch::Contains("description"));
  CHECK(few.fit.geometric->noise_mm == Approx(robot.tolerances.unmodelled_m * 1e3));
}

TEST_CASE("gross errors on a twin: 5 % of the poses moved 2-20 mm, the robust fit stays, the report names them", "[measurements][calib]") {
  const RobotDescription robot = test::pa10_robot();
  const vcan::DigitalTwin twin(robot, vcan::TwinConfig{});
  std::mt19937 rng(21);
  std::mt19937_64 noise(22);
  std::vector<io::Measurement> clean, test;
  for (int k = 0; k < 200; ++k) {
    const JointVector q = test::random_joints(robot, rng);
    clean.push_back({q, twin.measure(q, noise), k + 2});
  }
  for (int k = 0; k < 300; ++k) {
    const JointVector q = test::random_joints(robot, rng);
    test.push_back({q, twin.true_position(q), k});
  }
  std::vector<io::Measurement> bad = clean;
  std::mt19937_64 gr(23);
  std::normal_distribution<double> g;
  std::set<int> moved;
  while (moved.size() < 10) moved.insert(std::uniform_int_distribution<int>(0, 199)(gr));
  for (int i : moved) {
    const Vector3d dir = Vector3d(g(gr), g(gr), g(gr)).normalized();
    bad[static_cast<std::size_t>(i)].p_tracker_m += dir * std::uniform_real_distribution<double>(2e-3, 20e-3)(gr);
  }
  calib::CalibrateOptions co;
  co.method = "method1";
  std::vector<calib::RowFit> rows;
  std::string model;
  const double e_clean = mean_error(calib::calibrate(robot, clean, co).model(), test);
  const double e_robust = mean_error(calib::calibrate(robot, bad, co, &rows, &model).model(), test);
  co.loss = calib::Loss::kSquared;
  const double e_squared = mean_error(calib::calibrate(robot, bad, co).model(), test);
  const calib::OutlierReport rep = calib::outlier_report(rows, bad, model);
  int named = 0, false_flags = 0;
  for (const auto& r : rep.rows) {
    if (!r.gross) continue;
    (moved.count(r.index) ? named : false_flags) += 1;
    CHECK(r.line == bad[static_cast<std::size_t>(r.index)].line);
  }

  std::printf("PA10 twin, Method I, 200 poses, 10 moved 2-20 mm: held-out mean error clean %.4f mm, huber %.4f mm, squared %.4f mm; "
              "report (%s): %d of 10 named, %d of 190 others flagged, %d down-weighted\n",
              e_clean * 1e3, e_robust * 1e3, e_squared * 1e3, model.c_str(), named, false_flags, rep.downweighted);
  CHECK(e_robust <= 1.05 * e_clean);
  CHECK(e_squared > 2 * e_robust);  // least squares is pulled: the loss earns its place
  CHECK(named >= 9);
  CHECK(false_flags <= 3);  // <= 2 % of 190 (3.8)
  // An isolated gross error is said to be one; a reseated reflector (a run sharing an offset) too.
  for (const auto& r : rep.rows) {
    if (r.gross && moved.count(r.index)) CHECK(r.cause != calib::OutlierCause::kTail);
  }
  std::vector<io::Measurement> run = clean;
  for (int i = 100; i < 108; ++i) run[static_cast<std::size_t>(i)].p_tracker_m += Vector3d(3e-3, -2e-3, 1e-3);
  std::vector<calib::RowFit> rrows;
  std::string rmodel;
  co.loss = calib::Loss::kHuber;
  (void)calib::calibrate(robot, run, co, &rrows, &rmodel);
  const calib::OutlierReport rr = calib::outlier_report(rrows, run, rmodel);
  int in_run = 0;
  for (const auto& r : rr.rows) {
    if (r.gross && r.index >= 100 && r.index < 108 && r.cause == calib::OutlierCause::kRunOffset) ++in_run;
  }
  std::printf("  a reseated reflector (8 consecutive poses offset by 3.7 mm): %d of 8 reported as a run offset\n", in_run);
  CHECK(in_run >= 6);
}

TEST_CASE("the twin's per-reading uncertainty: honest, and its weights pay where the noise differs between stops",
          "[measurements][twin]") {
  // A geometric UR5e twin whose tracker noise changes per stop by a log-normal factor (spread 1:
  // a factor of ~7 between the 5th and 95th percentiles), the campaign's rows carrying what the
  // tracker reports.
  const RobotDescription robot = shipped("ur5e");
  vcan::TwinConfig cfg = geometric_twin(4);
  cfg.repeatability_ppm = 40;
  cfg.accuracy_ppm = 0;
  cfg.uncertainty_spread = 1.0;
  const vcan::DigitalTwin twin(robot, cfg);
  // Honest: the readings' spread at one place and factor is the reported sigma.
  {
    std::mt19937_64 rng(3);
    const Vector3d p(0.9, 0.3, 0.4);
    const double f = 2.5;
    Vector3d sq = Vector3d::Zero();
    const int n = 20000;
    for (int i = 0; i < n; ++i) sq += (twin.tracker_reading(p, rng, f) - p).cwiseAbs2();
    const Vector3d sd = (sq / n).cwiseSqrt(), rep = twin.tracker_sigma(p, f);
    INFO("spread " << sd.transpose() * 1e6 << " um, reported " << rep.transpose() * 1e6 << " um");
    CHECK((sd - rep).cwiseAbs().maxCoeff() < 0.03 * rep.maxCoeff());
  }
  std::mt19937 prng(8);
  std::mt19937_64 noise(9);
  const JointVector lo = robot.lower_limits(), hi = robot.upper_limits();
  auto pose = [&] {
    JointVector q(6);
    for (int j = 0; j < 6; ++j) q[j] = std::uniform_real_distribution<double>(std::max(lo[j], -2.5), std::min(hi[j], 2.5))(prng);
    return q;
  };
  std::vector<io::Measurement> weighted, plain;
  std::vector<double> factors;
  for (int k = 0; k < 60; ++k) {
    const JointVector q = pose();
    const double f = twin.noise_factor(noise);
    factors.push_back(f);
    const Vector3d truth = twin.true_position(q);
    io::Measurement x;
    x.q_rad = q;
    x.p_tracker_m = twin.tracker_reading(truth, noise, f);
    x.line = k + 2;
    plain.push_back(x);
    x.sigma_m = twin.tracker_sigma(truth, f);
    weighted.push_back(x);
  }
  std::sort(factors.begin(), factors.end());
  CHECK(factors.back() / factors.front() > 10);  // the stops differ
  std::vector<JointVector> verify;
  for (int k = 0; k < 300; ++k) verify.push_back(pose());
  auto held_out = [&](const io::Calibration& c) {
    double e = 0;
    for (const auto& q : verify) e += (c.model().position(q) - twin.true_position(q)).norm();
    return e / static_cast<double>(verify.size());
  };
  calib::CalibrateOptions co;
  co.loss = calib::Loss::kSquared;  // the weights alone
  const auto cw = calib::calibrate(robot, weighted, co), cp = calib::calibrate(robot, plain, co);
  const double ew = held_out(cw), ep = held_out(cp);
  std::printf("twin with per-stop tracker noise (spread 1, 60 poses): held-out mean error %.4f mm unweighted, %.4f mm weighted by the "
              "reported sigma (tracker share %.2f)\n",
              ep * 1e3, ew * 1e3, cw.fit.geometric ? cw.fit.geometric->tracker_share : -1.0);
  CHECK(ew < 0.8 * ep);
}

TEST_CASE("measurement codec: every optional column written, the file cut mid-row, continued, every value read back unchanged",
          "[measurements]") {
  // Rows with every column the writer knows, values that need all 17 digits.
  const int nj = 7;
  io::MeasurementColumns all;
  all.point_id = all.smr = all.orientation = all.uncertainty = all.rot_uncertainty = true;
  all.pose_id = all.t_s = all.drift_check = all.session = true;
  std::vector<io::Measurement> rows;
  for (int i = 0; i < 6; ++i) {
    io::Measurement m;
    m.q_rad = JointVector::Zero(nj);
    for (int j = 0; j < nj; ++j) m.q_rad[j] = 0.1 * (j + 1) + 1e-13 * i + 1.0 / 3.0;
    m.p_tracker_m = Vector3d(0.5 + i / 7.0, -0.25 + i / 11.0, 1.0 / (i + 3));
    m.point_id = i % 2 ? -(i + 1) : i;
    m.smr = i % 3;
    m.has_orientation = true;
    m.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * i + 0.1, Vector3d(1, 2, 3).normalized()));
    m.sigma_m = Vector3d(1e-6 * (i + 1) / 3.0, 2e-6, 3e-6 / 7.0);
    m.sigma_rot_rad = 1e-4 / (i + 1);
    m.pose_id = 10 + i;
    m.t_s = 1700000000.0 + i / 3.0;
    m.drift_check = i % 2 == 1;
    m.session = i / 3;
    rows.push_back(m);
  }
  const std::string path = "/tmp/pa10_codec_" + std::to_string(::getpid()) + ".csv";
  {
    io::MeasurementWriter w(path, nj, all);
    for (int i = 0; i < 4; ++i) w.write(rows[static_cast<std::size_t>(i)]);
    w.sync();
  }
  // Cut in the middle of row 4 (the 4th data row): a crash while writing it.
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  const std::size_t row4 = text.rfind('\n', text.size() - 2) + 1;
  std::filesystem::resize_file(path, row4 + 25);
  const std::string torn = io::drop_torn_last_row(path);
  CHECK(torn == text.substr(row4, 25));
  CHECK(io::drop_torn_last_row(path).empty());  // a whole file is left as it is
  {
    io::MeasurementWriter w(path, nj, io::measurement_columns_of(io::read_csv(path)), true);
    for (std::size_t i = 3; i < rows.size(); ++i) w.write(rows[i]);
  }
  const auto t = io::read_csv(path);
  const auto cols = io::measurement_columns_of(t);
  CHECK(io::measurement_header(nj, cols) == t.columns);
  CHECK(t.columns == io::measurement_header(nj, all));
  const auto back = io::measurements_from(t, nj);
  REQUIRE(back.size() == rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    INFO("row " << i);
    const auto &a = rows[i], &b = back[i];
    CHECK(b.q_rad == a.q_rad);
    // mm in the file: the value survives to the last bit of the mm figure.
    for (int k = 0; k < 3; ++k) CHECK(b.p_tracker_m[k] == (a.p_tracker_m[k] * 1e3) * 1e-3);
    CHECK(b.point_id == a.point_id);
    CHECK(b.smr == a.smr);
    CHECK(b.has_orientation);
    CHECK(b.orientation.coeffs() == a.orientation.normalized().coeffs());
    for (int k = 0; k < 3; ++k) CHECK(b.sigma_m[k] == (a.sigma_m[k] * 1e3) * 1e-3);
    CHECK(b.sigma_rot_rad == (a.sigma_rot_rad * 1e3) * 1e-3);
    CHECK(b.pose_id == a.pose_id);
    CHECK(b.t_s == a.t_s);
    CHECK(b.drift_check == a.drift_check);
    CHECK(b.session == a.session);
  }
  // write_measurements is the same writer: the same file from the same rows.
  const std::string again = path + ".again";
  io::write_measurements(again, rows);
  std::ifstream a1(path), a2(again);
  CHECK(std::string((std::istreambuf_iterator<char>(a1)), {}) == std::string((std::istreambuf_iterator<char>(a2)), {}));
  // A row that lacks a column the file has, or has one it has not, is refused naming the file.
  io::MeasurementColumns plain;
  io::MeasurementWriter w(again, nj, plain);
  CHECK_THROWS_WITH(w.write(rows[1]), Catch::Contains(again) && Catch::Contains("reflector"));
  io::Measurement no_time = rows[0];
  no_time.t_s = std::numeric_limits<double>::quiet_NaN();
  io::MeasurementWriter wt(again, nj, all);
  CHECK_THROWS_WITH(wt.write(no_time), Catch::Contains("acquisition times"));
  std::remove(path.c_str());
  std::remove(again.c_str());
}
