#include "pa10/compensator/kinematics.hpp"
#include "test_util.hpp"

#include <catch2/catch.hpp>

using namespace pa10;

namespace {
double rel_err(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max(1.0, b.norm());
}
}  // namespace

TEST_CASE("parameter table: 68 named parameters in the documented order", "[params]") {
  const auto& t = parameter_table();
  CHECK(t[0].name == "base_x");
  CHECK(t[5].name == "base_yaw");
  CHECK(t[param::dh(2, param::kD)].name == "j3_d");
  CHECK(t[param::dh(6, param::kAlpha)].name == "j7_alpha");
  CHECK(t[param::kReflector + 2].name == "reflector_z");
  CHECK(t[param::gear(0, param::kG1s)].name == "j1_g1s");
  CHECK(t[67].name == "c3");
  CHECK(parameter_index("j4_a") == param::dh(3, param::kA));
  CHECK(parameter_index("nope") == -1);
  CHECK(geometric_mask().count() == 37);
  CHECK(method1_mask().count() == 68);
  int metres = 0;
  for (const auto& p : t) metres += p.unit == ParamUnit::kMetre;
  CHECK(metres == 3 + 14 + 3);
}

TEST_CASE("PA10 at zero stands upright", "[fk]") {
  const auto r = test::pa10_robot();
  ParamVector p = r.nominal_parameters();
  p.head<6>().setZero();  // base = tracker
  p.segment<3>(param::kReflector).setZero();
  const KinematicModel m(p);
  const Vector3d tip = m.position(Vector7d::Zero());
  CHECK(tip.x() == Approx(0.0).margin(1e-12));
  CHECK(tip.y() == Approx(0.0).margin(1e-12));
  CHECK(tip.z() == Approx(0.317 + 0.45 + 0.48 + 0.07));
}

TEST_CASE("templated FK, fast FK and the Jacobian pass agree", "[fk]") {
  std::mt19937 rng(1);
  for (const auto& r : {test::pa10_robot(), test::motoman_robot()}) {
    const ParamVector p = test::perturbed(r.nominal_parameters(), rng, true);
    const KinematicModel m(p);
    for (int k = 0; k < 200; ++k) {
      const Vector7d q = test::random_joints(r, rng);
      const Vector3d a = reflector_in_tracker<double, double>(q, p);
      Vector3d b, c;
      Jacobian3x7 J;
      ParamJacobian JP;
      m.position_and_jacobian(q, b, J);
      m.parameter_jacobian(q, c, JP);
      CHECK((a - m.position(q)).norm() < 1e-13);
      CHECK((a - b).norm() < 1e-13);
      CHECK((a - c).norm() < 1e-13);
    }
  }
}

TEST_CASE("analytic joint and parameter Jacobians match central differences", "[jacobian]") {
  std::mt19937 rng(42);
  const double h = 1e-6;
  for (const auto& r : {test::pa10_robot(), test::motoman_robot()}) {
    for (int trial = 0; trial < 50; ++trial) {
      const ParamVector p = test::perturbed(r.nominal_parameters(), rng, trial % 2 == 1);
      const KinematicModel m(p);
      const Vector7d q = test::random_joints(r, rng);
      Vector3d x;
      Jacobian3x7 J;
      ParamJacobian JP;
      m.position_and_jacobian(q, x, J);
      m.parameter_jacobian(q, x, JP);
      Jacobian3x7 Jn;
      for (int j = 0; j < kNumJoints; ++j) {
        Vector7d qp = q, qm = q;
        qp[j] += h;
        qm[j] -= h;
        Jn.col(j) = (m.position(qp) - m.position(qm)) / (2 * h);
      }
      ParamJacobian JPn;
      for (int i = 0; i < kNumParams; ++i) {
        ParamVector pp = p, pm = p;
        pp[i] += h;
        pm[i] -= h;
        JPn.col(i) = (KinematicModel(pp).position(q) - KinematicModel(pm).position(q)) / (2 * h);
      }
      INFO(r.name << " trial " << trial);
      CHECK(rel_err(J, Jn) < 1e-6);
      CHECK(rel_err(JP, JPn) < 1e-6);
      for (int i = 0; i < kNumParams; ++i) {
        INFO("parameter " << parameter_table()[i].name);
        CHECK((JP.col(i) - JPn.col(i)).norm() < 1e-6 * std::max(1.0, JPn.col(i).norm()));
      }
    }
  }
}
