// ISO 9283 characteristics (calib/iso9283): the test poses' geometry, AP/RP/AD/RD on visits
// whose answers are known in closed form, the plan's CSV round trip and its errors.
#include "pa10/calib/iso9283.hpp"
#include "pa10/io/robot_io.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/errors.hpp"

#include <catch2/catch.hpp>

#include <fstream>
#include <iomanip>
#include <sstream>

using namespace pa10;
namespace iso = pa10::calib::iso9283;

TEST_CASE("iso9283: P1 is the cube's centre, P2-P5 lie on the diagonal plane at 10 % of the diagonals from the corners") {
  const iso::Cube cube{Vector3d(0.5, 0.1, 0.6), 0.3};
  const auto p = iso::test_poses(cube);
  CHECK((p[0] - cube.center_base_m).norm() < 1e-15);
  const double h = 0.15, diag = std::sqrt(0.3 * 0.3 + 2 * 0.3 * 0.3);  // the plane's diagonal: edge a by a*sqrt(2)
  const Vector3d c1 = cube.center_base_m + Vector3d(-h, -h, -h), c2 = cube.center_base_m + Vector3d(h, -h, -h);
  const Vector3d c7 = cube.center_base_m + Vector3d(-h, h, h), c8 = cube.center_base_m + Vector3d(h, h, h);
  CHECK((p[1] - c1).norm() == Approx(0.1 * diag));
  CHECK((p[2] - c2).norm() == Approx(0.1 * diag));
  CHECK((p[3] - c8).norm() == Approx(0.1 * diag));
  CHECK((p[4] - c7).norm() == Approx(0.1 * diag));
  // All on the plane through C1, C2, C7 (normal (0, 1, -1)/sqrt 2).
  const Vector3d n = (c2 - c1).cross(c7 - c1).normalized();
  for (const auto& x : p) CHECK(std::abs(n.dot(x - c1)) < 1e-12);
  // P2-P4 and P3-P5 are diagonals through P1.
  CHECK(((p[1] + p[3]) / 2 - p[0]).norm() < 1e-12);
  CHECK(((p[2] + p[4]) / 2 - p[0]).norm() < 1e-12);
  CHECK((p[1] - p[3]).norm() == Approx(0.8 * diag));
}

TEST_CASE("iso9283: AP, RP, AD and RD equal their closed forms on constructed visits") {
  // Every pose: the attained positions alternate commanded + b +- d along x (n even), so the
  // barycentre is commanded + b, every l_j = d, S_l = 0 and RP = d.
  const iso::Cube cube{Vector3d(0.5, 0.1, 0.6), 0.3};
  const auto p = iso::test_poses(cube);
  const Vector3d b(1e-3, -2e-3, 0.5e-3);
  const double d = 4e-5;
  std::vector<iso::Visit> v;
  const int n = 30;
  for (int c = 1; c <= n; ++c) {
    for (int k : iso::kCycleOrder) {
      const double s = (c % 2) ? d : -d;
      v.push_back({c, k, p[k - 1], p[k - 1] + b + Vector3d(s, 0, 0)});
    }
  }
  const auto r = iso::evaluate(v);
  CHECK(r.cycles == n);
  for (const auto& pr : r.poses) {
    CHECK(pr.n == n);
    CHECK((pr.ap_xyz_m - b).norm() < 1e-15);
    CHECK(pr.ap_m == Approx(b.norm()));
    CHECK(pr.l_mean_m == Approx(d));
    CHECK(pr.s_l_m < 1e-15);
    CHECK(pr.rp_m == Approx(d));
  }
  // P2 and P4 move together (same +-d in a cycle): every attained distance is D_c, AD = RD = 0.
  CHECK(r.distance.n == n);
  CHECK(r.distance.commanded_m == Approx((p[1] - p[3]).norm()));
  CHECK(std::abs(r.distance.ad_m) < 1e-12);
  CHECK(r.distance.rd_m < 1e-12);
  // Unequal distances at P1 (d and 3d along z, alternating signs): compared with the formulas
  // of 7.2.1 / 7.2.2 evaluated here directly.
  for (auto& x : v) {
    if (x.pose == 1) x.attained_base_m = p[0] + b + Vector3d(0, 0, (x.cycle % 2 ? 1 : -1) * (x.cycle % 4 < 2 ? d : 3 * d));
  }
  const auto r2 = iso::evaluate(v);
  Vector3d bar = Vector3d::Zero();
  std::vector<Vector3d> a;
  for (const auto& x : v) {
    if (x.pose == 1) a.push_back(x.attained_base_m);
  }
  for (const auto& x : a) bar += x;
  bar /= static_cast<double>(a.size());
  double lm = 0, ss = 0;
  for (const auto& x : a) lm += (x - bar).norm();
  lm /= static_cast<double>(a.size());
  for (const auto& x : a) ss += ((x - bar).norm() - lm) * ((x - bar).norm() - lm);
  const double sl = std::sqrt(ss / static_cast<double>(a.size() - 1));
  CHECK(r2.poses[0].l_mean_m == Approx(lm));
  CHECK(r2.poses[0].rp_m == Approx(lm + 3 * sl));
  CHECK(r2.poses[0].ap_xyz_m.isApprox(bar - p[0]));
}

TEST_CASE("iso9283: evaluate refuses too few visits, a pose visited twice in a cycle, a commanded position that moves") {
  const auto p = iso::test_poses({Vector3d(0.5, 0.1, 0.6), 0.3});
  std::vector<iso::Visit> v;
  for (int k = 1; k <= 5; ++k) v.push_back({1, k, p[k - 1], p[k - 1]});
  CHECK_THROWS_WITH(iso::evaluate(v), Catch::Contains("P1 has 1 visit(s)"));
  for (int k = 1; k <= 5; ++k) v.push_back({2, k, p[k - 1], p[k - 1]});
  CHECK_NOTHROW(iso::evaluate(v));
  auto twice = v;
  twice.push_back({2, 3, p[2], p[2]});
  CHECK_THROWS_WITH(iso::evaluate(twice), Catch::Contains("cycle 2 visits P3 twice"));
  auto moved = v;
  moved.back().commanded_base_m.x() += 1e-3;
  CHECK_THROWS_WITH(iso::evaluate(moved), Catch::Contains("P5 has different commanded positions"));
}

TEST_CASE("iso9283: the plan visits P1 P5 P4 P3 P2 every cycle, survives its CSV, and measured_visits names bad input") {
  const auto robot = io::load_robot_yaml(std::string(PA10_SOURCE_DIR) + "/robots/pa10-7c.yaml");
  iso::PlanOptions s;
  s.robot = robot;
  s.registration = robot.nominal_parameters();
  s.cube = {Vector3d(0.5, 0.1, 0.6), 0.3};
  s.cycles = 3;
  const auto plan = iso::make_plan(s);
  REQUIRE(plan.size() == 15);
  for (std::size_t i = 0; i < plan.size(); ++i) {
    CHECK(plan[i].visit == static_cast<int>(i));
    CHECK(plan[i].cycle == static_cast<int>(i / 5) + 1);
    CHECK(plan[i].pose == iso::kCycleOrder[i % 5]);
  }
  // The joints reach the commanded point on the registration's model.
  const KinematicModel nominal(s.robot.structure(), s.registration);
  for (const auto& r : plan) CHECK((nominal.position(r.q_rad) - r.commanded_tracker_m).norm() < 1e-6);
  const std::string path = "/tmp/pa10_iso_plan_test.csv";
  iso::write_plan(path, plan, "a test plan\nsecond line");
  const auto back = iso::plan_from(io::read_csv(path));
  REQUIRE(back.size() == plan.size());
  for (std::size_t i = 0; i < plan.size(); ++i) {
    CHECK((back[i].commanded_base_m - plan[i].commanded_base_m).norm() < 1e-15);
    CHECK((back[i].q_rad - plan[i].q_rad).norm() == 0.0);
  }
  // Measurements: point_id, joints, the attained position (here: exactly the target).
  const auto T = calib::tracker_from_base(s.registration);
  const auto table = [&](const std::string& text) {
    std::istringstream in(text);
    return io::parse_csv(in, "m.csv");
  };
  std::ostringstream ok;
  ok.precision(17);
  ok << "point_id,q1_rad,q2_rad,q3_rad,q4_rad,q5_rad,q6_rad,q7_rad,x_mm,y_mm,z_mm\n";
  for (const auto& r : plan) {
    if (r.visit == 7) continue;  // one visit not measured
    ok << r.visit;
    for (int j = 0; j < 7; ++j) ok << ',' << r.q_rad[j];
    for (int i = 0; i < 3; ++i) ok << ',' << r.commanded_tracker_m[i] * 1e3;
    ok << '\n';
  }
  int missing = -1;
  const auto v = iso::measured_visits(plan, path, table(ok.str()), T, &missing);
  CHECK(missing == 1);
  CHECK(v.size() == 14);
  const auto r = iso::evaluate(v);
  for (const auto& pr : r.poses) CHECK(pr.ap_m < 1e-9);
  // Another registration: the plan's two columns disagree.
  ParamVector other = s.registration;
  other[0] += 1e-3;
  CHECK_THROWS_WITH(iso::measured_visits(plan, path, table(ok.str()), calib::tracker_from_base(other)),
                    Catch::Contains("pa10_iso_plan_test.csv") && Catch::Contains("another one"));
  // A point_id outside the plan, joints of another plan: errors name the file and line.
  CHECK_THROWS_WITH(iso::measured_visits(plan, path, table("point_id,q1_rad,q2_rad,q3_rad,q4_rad,q5_rad,q6_rad,q7_rad,x_mm,y_mm,z_mm\n"
                                                                 "99,0,0,0,0,0,0,0,1,2,3\n"), T),
                    Catch::Contains("m.csv:2: point_id"));
  CHECK_THROWS_WITH(iso::measured_visits(plan, path, table("point_id,q1_rad,q2_rad,q3_rad,q4_rad,q5_rad,q6_rad,q7_rad,x_mm,y_mm,z_mm\n"
                                                                 "0,0,0,0,0,0,0,0,1,2,3\n"), T),
                    Catch::Contains("m.csv:2: q1_rad..q7_rad") && Catch::Contains("not measurements of this plan"));
  // A plan whose pose changes between visits.
  {
    std::ofstream f("/tmp/pa10_iso_bad_plan.csv");
    f << "visit,cycle,pose,x_base_mm,y_base_mm,z_base_mm,x_mm,y_mm,z_mm,q1_rad,q2_rad,q3_rad,q4_rad,q5_rad,q6_rad,q7_rad\n"
         "0,1,1,1,2,3,1,2,3,0,0,0,0,0,0,0\n1,2,1,1,2,4,1,2,3,0,0,0,0,0,0,0\n";
  }
  CHECK_THROWS_WITH(iso::plan_from(io::read_csv("/tmp/pa10_iso_bad_plan.csv")),
                    Catch::Contains("pa10_iso_bad_plan.csv:3: pose") && Catch::Contains("differs from its first visit"));
  {
    std::ofstream f("/tmp/pa10_iso_bad_plan.csv");
    f << "visit,cycle,pose,x_base_mm,y_base_mm,z_base_mm,x_mm,y_mm,z_mm,q1_rad,q2_rad,q3_rad,q4_rad,q5_rad,q6_rad,q7_rad\n"
         "0,1,6,1,2,3,1,2,3,0,0,0,0,0,0,0\n";
  }
  CHECK_THROWS_WITH(iso::plan_from(io::read_csv("/tmp/pa10_iso_bad_plan.csv")),
                    Catch::Contains("pa10_iso_bad_plan.csv:2: pose") && Catch::Contains("1..5"));
  // An unreachable cube names the pose.
  s.cube.side_m = 3.0;
  CHECK_THROWS_WITH(iso::make_plan(s), Catch::Contains("unreachable") && Catch::Contains("--cube-side"));
}

TEST_CASE("iso9283: a 6-DoF probe's orientation: AP_a..c and RP_a..c equal their closed forms, further reflectors' rows skipped") {
  // Every pose: the attained orientation alternates exp(+-e x) exp(w) R_c about the base x axis,
  // so the mean is exp(w) R_c (to second order in e), the deviations +-e about x: S_a = e sqrt(n / (n - 1)).
  const iso::Cube cube{Vector3d(0.5, 0.1, 0.6), 0.3};
  const auto p = iso::test_poses(cube);
  const Matrix3d Rc = Eigen::AngleAxisd(0.7, Vector3d(0, 1, 1).normalized()).toRotationMatrix();
  const Vector3d w(1e-3, -0.5e-3, 2e-3);
  const double e = 2e-4;
  const int n = 20;
  std::vector<iso::Visit> v;
  for (int c = 1; c <= n; ++c) {
    for (int k : iso::kCycleOrder) {
      iso::Visit x{c, k, p[k - 1], p[k - 1]};
      x.has_orientation = x.has_commanded_orientation = true;
      x.commanded_R_base = Rc;
      x.attained_R_base = Eigen::AngleAxisd((c % 2) ? e : -e, Vector3d::UnitX()).toRotationMatrix() *
                          Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() * Rc;
      v.push_back(x);
    }
  }
  const auto r = iso::evaluate(v);
  for (const auto& pr : r.poses) {
    REQUIRE(pr.orientation);
    REQUIRE(pr.orientation_accuracy);
    CHECK((pr.ap_abc_rad - w).norm() < 1e-8);
    CHECK(pr.s_abc_rad.x() == Approx(e * std::sqrt(double(n) / (n - 1))).epsilon(1e-3));
    CHECK(pr.s_abc_rad.tail<2>().norm() < 1e-8);
    CHECK(pr.rp_abc_rad.x() == Approx(3 * pr.s_abc_rad.x()));
  }
  // Without the commanded orientation: repeatability only.
  for (auto& x : v) x.has_commanded_orientation = false;
  const auto r2 = iso::evaluate(v);
  CHECK(r2.poses[0].orientation);
  CHECK_FALSE(r2.poses[0].orientation_accuracy);
  CHECK(r2.poses[0].rp_abc_rad.x() == Approx(r.poses[0].rp_abc_rad.x()));

  // From a campaign's file: smr 1 rows skipped and counted, qw..qz read into the base frame.
  const auto robot = io::load_robot_yaml(std::string(PA10_SOURCE_DIR) + "/robots/pa10-7c.yaml");
  iso::PlanOptions po;
  po.robot = robot;
  po.registration = robot.nominal_parameters();
  po.cube = iso::kPaperCube;
  po.cycles = 2;
  const auto plan = iso::make_plan(po);
  const Eigen::Isometry3d T = calib::tracker_from_base(po.registration);
  std::ostringstream csv;
  csv << std::setprecision(17) << "point_id";
  for (int j = 1; j <= 7; ++j) csv << ",q" << j << "_rad";
  csv << ",x_mm,y_mm,z_mm,smr,qw,qx,qy,qz\n";
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.3, Vector3d::UnitZ()));
  for (const auto& row : plan) {
    for (int smr : {0, 1}) {
      csv << row.visit;
      for (int j = 0; j < 7; ++j) csv << "," << row.q_rad[j];
      const Vector3d x = row.commanded_tracker_m * 1e3 + Vector3d(smr * 80.0, 0, 0);
      csv << "," << x.x() << "," << x.y() << "," << x.z() << "," << smr << "," << q.w() << "," << q.x() << "," << q.y() << "," << q.z() << "\n";
    }
  }
  std::istringstream in(csv.str());
  const auto t = io::parse_csv(in, "m.csv");
  int missing = -1, others = -1;
  const auto visits = iso::measured_visits(plan, "plan.csv", t, T, &missing, &others,
                                           [&](const JointVector&) { return Matrix3d(q.toRotationMatrix()); });
  CHECK(missing == 0);
  CHECK(others == static_cast<int>(plan.size()));
  REQUIRE(visits.size() == plan.size());
  CHECK((visits[3].attained_base_m - plan[3].commanded_base_m).norm() < 1e-9);
  CHECK(visits[3].has_orientation);
  CHECK((visits[3].attained_R_base - T.linear().transpose() * q.toRotationMatrix()).norm() < 1e-9);
  const auto res = iso::evaluate(visits);
  CHECK(res.poses[2].ap_abc_rad.norm() < 1e-9);
  CHECK(res.poses[2].ap_m < 1e-9);
}
