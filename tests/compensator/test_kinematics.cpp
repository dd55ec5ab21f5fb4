#include "pa10/compensator/kinematics.hpp"
#include "test_util.hpp"

#include <catch2/catch.hpp>

#include <cstring>

using namespace pa10;

namespace {
double rel_err(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max(1.0, b.norm());
}

/// An independent FK: 4x4 transforms composed from the conventions' formulas
/// (parameters.hpp), the deflections written out (transmission sinusoids, compliance terms).
Vector3d reference_fk(const ChainStructure& s, const ParamVector& p, const JointVector& q) {
  using Eigen::AngleAxisd;
  using Eigen::Translation3d;
  const Vector3d X = Vector3d::UnitX(), Y = Vector3d::UnitY(), Z = Vector3d::UnitZ();
  JointVector qe = q;
  for (int j = 0; j < s.joints(); ++j) {
    if (s.gear(j) < 0) continue;
    for (int k = 0; k < s.joint(j).periods; ++k) {
      const double w = s.joint(j).period[static_cast<std::size_t>(k)];
      qe[j] += p[s.gear(j) + 2 * k] * std::sin(w * q[j]) + p[s.gear(j) + 2 * k + 1] * std::cos(w * q[j]);
    }
  }
  for (int t = 0; t < s.compliance_terms(); ++t) {
    double a = 0;
    for (int l = 0; l < s.joints(); ++l) {
      if (s.compliance_term(t).set & (1u << l)) a += s.joint(l).gravity_sign * q[l] + s.joint(l).gravity_offset_rad;
    }
    qe[s.compliance_term(t).joint] += p[s.compliance() + t] * std::sin(a);
  }
  Eigen::Isometry3d T = Translation3d(p[0], p[1], p[2]) * AngleAxisd(p[5], Z) * AngleAxisd(p[4], Y) * AngleAxisd(p[3], X);
  for (int j = 0; j < s.joints(); ++j) {
    const int k = s.joint_offset(j);
    const bool pr = s.joint(j).type == JointType::kPrismatic;
    const double th = p[k] + (pr ? 0.0 : qe[j]);
    // The wobble: Txyz(e) Rx Ry Rz before the motion, e_c = sum_k s sin(k qe) + c cos(k qe).
    double e[6] = {0, 0, 0, 0, 0, 0};
    for (int h = 1; h <= s.joint(j).wobble; ++h) {
      for (int c = 0; c < 6; ++c) {
        const int i = s.wobble(j) + 12 * (h - 1) + 2 * c;
        e[c] += p[i] * std::sin(h * qe[j]) + p[i + 1] * std::cos(h * qe[j]);
      }
    }
    const Eigen::Isometry3d W(Translation3d(e[0], e[1], e[2]) * AngleAxisd(e[3], X) * AngleAxisd(e[4], Y) * AngleAxisd(e[5], Z));
    switch (s.joint(j).convention) {
      case Convention::kStandardDh:
        T = T * W * AngleAxisd(th, Z) * Translation3d(0, 0, p[k + 1] + (pr ? qe[j] : 0.0)) * Translation3d(p[k + 2], 0, 0) *
            AngleAxisd(p[k + 3], X);
        break;
      case Convention::kHayati:
        T = T * W * AngleAxisd(th, Z) * Translation3d(0, 0, p[k + 1] + (pr ? qe[j] : 0.0)) * Translation3d(p[k + 2], 0, 0) *
            AngleAxisd(p[k + 3], X) * AngleAxisd(p[k + 4], Y);
        break;
      case Convention::kModifiedDh:
        T = T * AngleAxisd(p[k + 3], X) * Translation3d(p[k + 2], 0, 0) * W * AngleAxisd(th, Z) *
            Translation3d(0, 0, p[k + 1] + (pr ? qe[j] : 0.0));
        break;
      case Convention::kPlacement: {
        const Vector3d u = s.joint(j).axis;
        T = T * Translation3d(p[k], p[k + 1], p[k + 2]) * AngleAxisd(p[k + 5], Z) * AngleAxisd(p[k + 4], Y) * AngleAxisd(p[k + 3], X) * W;
        T = pr ? Eigen::Isometry3d(T * Translation3d(u * qe[j])) : Eigen::Isometry3d(T * AngleAxisd(qe[j], u));
        break;
      }
    }
  }
  return T * Vector3d(p.segment<3>(s.reflector()));
}

/// A chain of every convention and joint type (6 joints), for the tests below.
ChainStructure mixed_chain() {
  std::array<JointStructure, kMaxJoints> j{};
  j[0].convention = Convention::kModifiedDh;
  j[1].convention = Convention::kHayati;
  j[2].convention = Convention::kPlacement;
  j[2].axis = Vector3d(0.3, -0.5, 0.8).normalized();
  j[3].type = JointType::kPrismatic;
  j[4].convention = Convention::kPlacement;
  j[4].type = JointType::kPrismatic;
  j[4].axis = Vector3d(1, 1, 0).normalized();
  j[5].periods = 3;
  j[5].period = {1.0, 2.0, 50.0};
  j[1].gravity_offset_rad = 0.3;
  j[5].gravity_sign = -1.0;
  return ChainStructure(6, j, ChainStructure::compliance_terms({1, 5}));
}
}  // namespace

TEST_CASE("parameter table: 68 named parameters in the documented order", "[params]") {
  const ChainStructure s = test::pa10_chain();
  const auto t = s.parameter_table();
  REQUIRE(t.size() == 68u);
  CHECK(t[0].name == "base_x");
  CHECK(t[5].name == "base_yaw");
  CHECK(t[static_cast<std::size_t>(s.joint_param(2, "d"))].name == "j3_d");
  CHECK(t[static_cast<std::size_t>(s.joint_param(6, "alpha"))].name == "j7_alpha");
  CHECK(t[static_cast<std::size_t>(s.reflector() + 2)].name == "reflector_z");
  CHECK(t[static_cast<std::size_t>(s.gear(0))].name == "j1_g1s");
  CHECK(t[67].name == "c3");
  CHECK(s.parameter_index("j4_a") == s.joint_param(3, "a"));
  CHECK(s.parameter_index("j4_a") == 6 + 4 * 3 + 2);
  CHECK(s.reflector() == 34);
  CHECK(s.gear(6) == 37 + 4 * 6);
  CHECK(s.compliance() == 65);
  CHECK(s.parameter_index("nope") == -1);
  CHECK(s.geometric_mask().count() == 37);
  CHECK(s.full_mask().count() == 68);
  int metres = 0;
  for (const auto& p : t) metres += p.unit == ParamUnit::kMetre;
  CHECK(metres == 3 + 14 + 3);
}

TEST_CASE("PA10 at zero stands upright", "[fk]") {
  const auto r = test::pa10_robot();
  ParamVector p = r.nominal_parameters();
  p.head<6>().setZero();  // base = tracker
  p.segment<3>(r.structure().reflector()).setZero();
  const KinematicModel m(r.structure(), p);
  const Vector3d tip = m.position(JointVector::Zero(7));
  CHECK(tip.x() == Approx(0.0).margin(1e-12));
  CHECK(tip.y() == Approx(0.0).margin(1e-12));
  CHECK(tip.z() == Approx(0.317 + 0.45 + 0.48 + 0.07));
}

TEST_CASE("reference FK (4x4 transforms), fast FK and the Jacobian pass agree", "[fk]") {
  std::mt19937 rng(1);
  for (const auto& r : {test::pa10_robot(), test::motoman_robot()}) {
    const ParamVector p = test::perturbed(r.nominal_parameters(), rng, true, r.structure());
    const KinematicModel m(r.structure(), p);
    for (int k = 0; k < 200; ++k) {
      const JointVector q = test::random_joints(r, rng);
      const Vector3d a = reference_fk(r.structure(), p, q);
      Vector3d b, c;
      JointJacobian J;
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
    const ChainStructure s = r.structure();
    for (int trial = 0; trial < 50; ++trial) {
      const ParamVector p = test::perturbed(r.nominal_parameters(), rng, trial % 2 == 1, s);
      const KinematicModel m(s, p);
      const JointVector q = test::random_joints(r, rng);
      Vector3d x;
      JointJacobian J;
      ParamJacobian JP;
      m.position_and_jacobian(q, x, J);
      m.parameter_jacobian(q, x, JP);
      JointJacobian Jn(3, s.joints());
      for (int j = 0; j < s.joints(); ++j) {
        JointVector qp = q, qm = q;
        qp[j] += h;
        qm[j] -= h;
        Jn.col(j) = (m.position(qp) - m.position(qm)) / (2 * h);
      }
      ParamJacobian JPn(3, s.size());
      for (int i = 0; i < s.size(); ++i) {
        ParamVector pp = p, pm = p;
        pp[i] += h;
        pm[i] -= h;
        JPn.col(i) = (KinematicModel(s, pp).position(q) - KinematicModel(s, pm).position(q)) / (2 * h);
      }
      INFO(r.name << " trial " << trial);
      CHECK(rel_err(J, Jn) < 1e-6);
      CHECK(rel_err(JP, JPn) < 1e-6);
      const auto table = s.parameter_table();
      for (int i = 0; i < s.size(); ++i) {
        INFO("parameter " << table[static_cast<std::size_t>(i)].name);
        CHECK((JP.col(i) - JPn.col(i)).norm() < 1e-6 * std::max(1.0, JPn.col(i).norm()));
      }
    }
  }
}

TEST_CASE("every convention and joint type: fast FK equals the reference FK, Jacobians equal central differences", "[fk][jacobian]") {
  const ChainStructure s = mixed_chain();
  REQUIRE(s.joints() == 6);
  // 6 base + 4 (MDH) + 5 (Hayati) + 6 (placement) + 4 (DH) + 6 (placement) + 4 (DH) + 3 reflector.
  REQUIRE(s.geometric_size() == 6 + 4 + 5 + 6 + 4 + 6 + 4 + 3);
  REQUIRE(s.compliance_terms() == 3);
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  const double h = 1e-6;
  for (int trial = 0; trial < 30; ++trial) {
    ParamVector p(s.size());
    for (int i = 0; i < s.size(); ++i) p[i] = (i < s.geometric_size() ? 0.3 : 2e-3) * n(rng);
    const KinematicModel m(s, p);
    JointVector q(6);
    for (int j = 0; j < 6; ++j) q[j] = 1.5 * n(rng);
    INFO("trial " << trial);
    CHECK((m.position(q) - reference_fk(s, p, q)).norm() < 1e-13);
    Vector3d x;
    JointJacobian J;
    ParamJacobian JP;
    m.position_and_jacobian(q, x, J);
    m.parameter_jacobian(q, x, JP);
    CHECK((x - reference_fk(s, p, q)).norm() < 1e-13);
    for (int j = 0; j < 6; ++j) {
      JointVector qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      CHECK((J.col(j) - (m.position(qp) - m.position(qm)) / (2 * h)).norm() < 1e-6);
    }
    for (int i = 0; i < s.size(); ++i) {
      ParamVector pp = p, pm = p;
      pp[i] += h;
      pm[i] -= h;
      INFO("parameter " << s.parameter_table()[static_cast<std::size_t>(i)].name);
      CHECK((JP.col(i) - (KinematicModel(s, pp).position(q) - KinematicModel(s, pm).position(q)) / (2 * h)).norm() < 1e-6);
    }
  }
}

TEST_CASE("a chain's structure is checked: joint count, axis, compliance on a locked joint", "[params]") {
  std::array<JointStructure, kMaxJoints> j{};
  CHECK_THROWS_WITH(ChainStructure(0, j, {}), Catch::Contains("1 to 8 joints"));
  CHECK_THROWS_WITH(ChainStructure(9, j, {}), Catch::Contains("1 to 8 joints"));
  j[1].axis = Vector3d(0, 0, 2);
  CHECK_THROWS_WITH(ChainStructure(3, j, {}), Catch::Contains("joint 2: axis must be a unit vector"));
  j[1].axis = Vector3d::UnitZ();
  j[0].locked = true;
  CHECK_THROWS_WITH(ChainStructure(3, j, ChainStructure::compliance_terms({0})), Catch::Contains("joint 1, which is locked"));
  const ChainStructure s(3, j, {});
  CHECK(s.gear(0) == -1);  // a locked joint has no transmission terms
  CHECK(s.driven_joints() == 2);
  CHECK(s.size() == 6 + 12 + 3 + 2 * 4);
}

TEST_CASE("the standard-DH kernel equals the general walk bit for bit", "[fk][jacobian]") {
  // A revolute standard-DH chain without wobble takes the kernel (walk_dh); the same chain with a
  // wobble whose coefficients are all zero takes the general walk over the same ops (a wobble op
  // with zero coefficients is skipped). Both must give the same doubles, not just close ones:
  // the kernel is a faster path, never a different model.
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  for (const auto& r : {test::pa10_robot(), io::load_robot_yaml(test::source_path("robots/ur5e.yaml"))}) {
    const ChainStructure s = r.structure();
    std::array<JointStructure, kMaxJoints> j{};
    for (int i = 0; i < s.joints(); ++i) j[static_cast<std::size_t>(i)] = s.joint(i);
    j[1].wobble = 1;
    const ChainStructure sw(s.joints(), j, {});
    REQUIRE(sw.size() > s.size());
    REQUIRE(sw.wobble(1) >= s.geometric_size());
    for (int trial = 0; trial < 20; ++trial) {
      ParamVector p = r.nominal_parameters();
      for (int i = 0; i < s.geometric_size(); ++i) p[i] += 1e-3 * n(rng);
      ParamVector pw = ParamVector::Zero(sw.size());
      pw.head(s.geometric_size()) = p.head(s.geometric_size());
      const KinematicModel fast(s, p), general(sw, pw);
      REQUIRE(!general.has_nongeometric());
      const JointVector q = test::random_joints(r, rng);
      INFO(r.name << " trial " << trial);
      Matrix3d Ra, Rb;
      Vector3d ta, tb, xa, xb;
      fast.flange_pose(q, Ra, ta);
      general.flange_pose(q, Rb, tb);
      CHECK(std::memcmp(Ra.data(), Rb.data(), sizeof(double) * 9) == 0);
      CHECK(std::memcmp(ta.data(), tb.data(), sizeof(double) * 3) == 0);
      JointJacobian Ja, Jb;
      fast.position_and_jacobian(q, xa, Ja);
      general.position_and_jacobian(q, xb, Jb);
      CHECK(std::memcmp(xa.data(), xb.data(), sizeof(double) * 3) == 0);
      REQUIRE(Ja.cols() == Jb.cols());
      CHECK(std::memcmp(Ja.data(), Jb.data(), sizeof(double) * static_cast<std::size_t>(Ja.size())) == 0);
      // And both agree with the reference FK.
      CHECK((fast.position(q) - reference_fk(s, p, q)).norm() < 1e-13);
    }
  }
}

TEST_CASE("joint wobble: the layout, its names, and FK and Jacobians against the reference in every convention", "[fk][jacobian][wobble]") {
  // The mixed chain with a wobble on its revolute joints: MDH order 2, Hayati 1, placement (a
  // general axis) 3, standard DH 2.
  std::array<JointStructure, kMaxJoints> j{};
  const ChainStructure base = mixed_chain();
  for (int i = 0; i < 6; ++i) j[static_cast<std::size_t>(i)] = base.joint(i);
  j[0].wobble = 2;
  j[1].wobble = 1;
  j[2].wobble = 3;
  j[5].wobble = 2;
  const ChainStructure s(6, j, ChainStructure::compliance_terms({1, 5}));
  REQUIRE(s.size() == base.size() + 12 * 8);
  REQUIRE(s.wobble_harmonics() == 8);
  CHECK(s.wobble(0) == base.size());  // after the compliance terms: every earlier index unchanged
  CHECK(s.wobble(3) == -1);
  const auto t = s.parameter_table();
  CHECK(t[static_cast<std::size_t>(s.wobble(0))].name == "j1_w1s_x");
  CHECK(t[static_cast<std::size_t>(s.wobble(0) + 1)].name == "j1_w1c_x");
  CHECK(t[static_cast<std::size_t>(s.wobble(0) + 12 + 11)].name == "j1_w2c_rz");
  CHECK(t[static_cast<std::size_t>(s.wobble(2) + 24 + 6)].name == "j3_w3s_rx");
  CHECK(t[static_cast<std::size_t>(s.wobble(2) + 24 + 6)].unit == ParamUnit::kRadian);
  CHECK(t[static_cast<std::size_t>(s.wobble(5) + 4)].unit == ParamUnit::kMetre);
  CHECK(!t[static_cast<std::size_t>(s.wobble(5))].geometric);
  CHECK(s.parameter_index("j6_w2s_ry") == s.wobble(5) + 12 + 8);
  CHECK(s != base);
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  const double h = 1e-6;
  for (int trial = 0; trial < 30; ++trial) {
    ParamVector p(s.size());
    for (int i = 0; i < s.size(); ++i) p[i] = (i < s.geometric_size() ? 0.3 : i < s.wobble(0) ? 2e-3 : 0.02) * n(rng);
    const KinematicModel m(s, p);
    REQUIRE(m.has_nongeometric());
    JointVector q(6);
    for (int k = 0; k < 6; ++k) q[k] = 1.5 * n(rng);
    INFO("trial " << trial);
    CHECK((m.position(q) - reference_fk(s, p, q)).norm() < 1e-13);
    Vector3d x, y;
    JointJacobian J;
    ParamJacobian JP;
    m.position_and_jacobian(q, x, J);
    m.parameter_jacobian(q, y, JP);
    CHECK((x - reference_fk(s, p, q)).norm() < 1e-13);
    CHECK((y - x).norm() < 1e-13);
    for (int k = 0; k < 6; ++k) {
      JointVector qp = q, qm = q;
      qp[k] += h;
      qm[k] -= h;
      INFO("joint " << k + 1);
      CHECK((J.col(k) - (m.position(qp) - m.position(qm)) / (2 * h)).norm() < 1e-6);
    }
    for (int i = 0; i < s.size(); ++i) {
      ParamVector pp = p, pm = p;
      pp[i] += h;
      pm[i] -= h;
      INFO("parameter " << t[static_cast<std::size_t>(i)].name);
      CHECK((JP.col(i) - (KinematicModel(s, pp).position(q) - KinematicModel(s, pm).position(q)) / (2 * h)).norm() < 1e-6);
    }
    // chain_only keeps the wobble and drops the deflections: the chain at the effective angles.
    const JointVector qe = q + m.joint_deflection(q);
    CHECK((m.chain_only().position(qe) - m.position(q)).norm() < 1e-13);
  }
}

TEST_CASE("joint wobble: orders are checked (revolute, driven, 0..4, at most 12 harmonics in a chain)", "[params][wobble]") {
  std::array<JointStructure, kMaxJoints> j{};
  j[0].wobble = 5;
  CHECK_THROWS_WITH(ChainStructure(3, j, {}), Catch::Contains("joint 1: wobble order 0 to 4"));
  j[0].wobble = 2;
  j[1].type = JointType::kPrismatic;
  j[1].wobble = 1;
  CHECK_THROWS_WITH(ChainStructure(3, j, {}), Catch::Contains("joint 2: a wobble is a Fourier series") && Catch::Contains("prismatic"));
  j[1].type = JointType::kRevolute;
  j[1].locked = true;
  CHECK_THROWS_WITH(ChainStructure(3, j, {}), Catch::Contains("locked"));
  j[1].locked = false;
  for (int i = 0; i < 4; ++i) j[static_cast<std::size_t>(i)].wobble = 4;
  CHECK_THROWS_WITH(ChainStructure(4, j, {}), Catch::Contains("sum to 16, at most 12"));
  j[3].wobble = 0;
  CHECK(ChainStructure(4, j, {}).size() == 6 + 16 + 3 + 4 * 4 + 12 * 12);
}
