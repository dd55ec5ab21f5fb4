#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/ik.hpp"
#include "test_util.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <cstring>
#include <random>

using namespace pa10;

namespace {
using Setup = test::NominalPa10;

void check_converges(const Setup& s, const std::vector<Vector3d>& base_pts, const char* what) {
  double worst = 0.0;
  int max_it = 0;
  for (const auto& pb : base_pts) {
    const Vector3d t = s.T * pb;
    const IkResult res = solve_position_ik(s.m, s.lim, t, s.r.reference_posture_rad, s.r.reference_posture_rad);
    INFO(what << " target (base, mm) " << (pb * 1e3).transpose() << " status " << to_string(res.status));
    REQUIRE(res.status == IkStatus::kConverged);
    const double e = (s.m.position(res.q_rad) - t).norm();
    worst = std::max(worst, e);
    max_it = std::max(max_it, res.iterations);
    CHECK((res.q_rad.array() >= s.lim.lower_rad.array()).all());
    CHECK((res.q_rad.array() <= s.lim.upper_rad.array()).all());
  }
  INFO(what << ": worst error " << worst * 1e3 << " mm, max iterations " << max_it);
  CHECK(worst < 1e-9);  // 1e-6 mm
}
}  // namespace

TEST_CASE("IK converges on every point of the paper's teaching grid", "[ik]") {
  Setup s;
  check_converges(s, calib::paper_grid_base(), "grid");
}

TEST_CASE("IK converges on the verification circles", "[ik]") {
  Setup s;
  check_converges(s, calib::trial_circle_base(1), "circle z=600");
  check_converges(s, calib::trial_circle_base(3), "circle z=700");
}

TEST_CASE("IK is a smooth, deterministic function of the target", "[ik]") {
  Setup s;
  const auto circle = calib::trial_circle_base(1);
  JointVector prev = JointVector::Zero(s.m.joints());
  for (std::size_t i = 0; i < circle.size(); ++i) {
    const Vector3d t = s.T * circle[i];
    const auto a = solve_position_ik(s.m, s.lim, t, s.r.reference_posture_rad, s.r.reference_posture_rad);
    // Warm start from another posture of the same family gives the same answer.
    const JointVector other = s.r.reference_posture_rad + JointVector::Constant(s.m.joints(), 0.05);
    const auto b = solve_position_ik(s.m, s.lim, t, other, s.r.reference_posture_rad);
    REQUIRE(a.status == IkStatus::kConverged);
    REQUIRE(b.status == IkStatus::kConverged);
    CHECK((a.q_rad - b.q_rad).norm() < 1e-6);
    // Neighbouring targets 6.3 mm apart: neighbouring postures.
    if (i > 0) CHECK((a.q_rad - prev).norm() < 0.05);
    prev = a.q_rad;
  }
}

TEST_CASE("IK reports unreachable and invalid targets instead of garbage", "[ik]") {
  Setup s;
  const JointVector ref = s.r.reference_posture_rad;
  SECTION("far outside the reach") {
    const auto r = solve_position_ik(s.m, s.lim, s.T * Vector3d(3.0, 0, 0.5), ref, ref);
    CHECK(r.status == IkStatus::kUnreachable);
    CHECK(r.q_rad.allFinite());
  }
  SECTION("just outside the reach (stretched arm)") {
    const auto r = solve_position_ik(s.m, s.lim, s.T * Vector3d(1.15, 0, 0.317), ref, ref);
    CHECK(r.status != IkStatus::kConverged);
    CHECK(r.q_rad.allFinite());
    CHECK((r.q_rad.array() >= s.lim.lower_rad.array()).all());
    CHECK((r.q_rad.array() <= s.lim.upper_rad.array()).all());
  }
  SECTION("inside the base (needs joints beyond their limits)") {
    const auto r = solve_position_ik(s.m, s.lim, s.T * Vector3d(0.0, 0.0, -0.6), ref, ref);
    CHECK(r.status != IkStatus::kConverged);
    CHECK(r.q_rad.allFinite());
  }
  SECTION("non-finite input") {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    CHECK(solve_position_ik(s.m, s.lim, Vector3d(nan, 0, 0), ref, ref).status == IkStatus::kInvalidInput);
    JointVector bad = ref;
    bad[3] = std::numeric_limits<double>::infinity();
    CHECK(solve_position_ik(s.m, s.lim, s.T * Vector3d(0.5, 0, 0.6), bad, ref).status == IkStatus::kInvalidInput);
    JointLimits rev = s.lim;
    std::swap(rev.lower_rad[2], rev.upper_rad[2]);
    CHECK(solve_position_ik(s.m, rev, s.T * Vector3d(0.5, 0, 0.6), ref, ref).status == IkStatus::kInvalidInput);
  }
}

TEST_CASE("ik_step's written-out products equal Eigen's dynamic-size products bit for bit", "[ik]") {
  // ik_step forms J J^T, J^T y and J v over the joints by hand (compensator/src/ik.cpp) for
  // speed; the reference here is the same step in Eigen's own products. Both must give the same
  // doubles, on 6 and 7 joints, with a locked joint, and near a singularity (the damped path).
  auto reference_step = [](const KinematicModel& model, const Vector3d& target, const JointVector& q, const JointVector& qref,
                           const IkOptions& s) {
    Vector3d p;
    JointJacobian J;
    model.position_and_jacobian(q, p, J);
    model.zero_locked(J);
    const Vector3d e = target - p;
    const Matrix3d JJt = J * J.transpose();
    double lambda2 = 0.0;
    const double thr2 = s.singular_threshold * s.singular_threshold;
    const double tr = JJt.trace();
    if (4.0 * JJt.determinant() < thr2 * tr * tr) {
      Eigen::SelfAdjointEigenSolver<Matrix3d> eig;
      eig.computeDirect(JJt, Eigen::EigenvaluesOnly);
      const double smin2 = std::max(eig.eigenvalues()[0], 0.0);
      if (smin2 < thr2) lambda2 = s.damping * s.damping * (1.0 - smin2 / thr2);
    }
    const Eigen::LDLT<Matrix3d> ldlt(JJt + lambda2 * Matrix3d::Identity());
    const JointVector dq_task = J.transpose() * ldlt.solve(e);
    JointVector v = s.nullspace_gain * (qref - q);
    for (int j = 0; j < model.joints(); ++j) {
      if (model.structure().joint(j).locked) v[j] = 0.0;
    }
    const JointVector dq_null = v - J.transpose() * ldlt.solve(J * v);
    return JointVector(dq_task + dq_null);
  };
  std::mt19937 rng(21);
  std::normal_distribution<double> n(0.0, 1.0);
  RobotDescription locked = test::pa10_robot();
  locked.joints[2].locked = true;
  int damped = 0;
  for (const auto& r : {test::pa10_robot(), io::load_robot_yaml(test::source_path("robots/ur5e.yaml")), locked}) {
    ParamVector p = r.nominal_parameters();
    for (int i = 0; i < r.structure().geometric_size(); ++i) p[i] += 1e-3 * n(rng);
    const KinematicModel m(r.structure(), p);
    for (int trial = 0; trial < 60; ++trial) {
      IkOptions o;
      if (trial % 3 == 0) o.singular_threshold = 0.5;  // every posture "near a singularity": the damped step
      const JointVector q = test::random_joints(r, rng);
      const Vector3d target = m.position(test::random_joints(r, rng));
      const JointVector a = ik_step(m, target, q, r.reference_posture_rad, o);
      const JointVector b = reference_step(m, target, q, r.reference_posture_rad, o);
      INFO(r.name << " trial " << trial);
      REQUIRE(a.size() == b.size());
      CHECK(std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0);
      Vector3d pp;
      JointJacobian J;
      m.position_and_jacobian(q, pp, J);
      const Eigen::JacobiSVD<JointJacobian> svd(J);
      damped += svd.singularValues()[2] < o.singular_threshold;
    }
  }
  CHECK(damped >= 10);  // the damped path was taken
}

TEST_CASE("IK in a posture family: on a perturbed model, the posture the nominal IK takes for some target", "[ik]") {
  Setup s;
  // The arm as calibrated: every parameter off by up to a few mm or mrad (seeded).
  ParamVector pc = s.m.parameters();
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (Eigen::Index i = 0; i < s.m.structure().reflector(); ++i) pc[i] += 3e-3 * n01(rng);
  const KinematicModel cal(s.m.structure(), pc);
  const ReachBound reach = reach_bound(cal, s.lim);
  const JointVector& ref = s.r.reference_posture_rad;
  const IkOptions tight{};
  double worst_back = 0, worst_plain = 0;
  for (const auto& pb : calib::trial_circle_base(1)) {
    const Vector3d t = s.T * pb;
    const IkResult a = solve_position_ik(cal, s.lim, t, ref, ref, tight, reach, &s.m);
    REQUIRE(a.status == IkStatus::kConverged);
    CHECK((cal.position(a.q_rad) - t).norm() < 1e-9);
    // The nominal IK (cold, from the reference) of the posture's own nominal position returns it.
    const IkResult back = solve_position_ik(s.m, s.lim, s.m.position(a.q_rad), ref, ref, tight);
    REQUIRE(back.status == IkStatus::kConverged);
    worst_back = std::max(worst_back, (back.q_rad - a.q_rad).cwiseAbs().maxCoeff());
    // The model's own closest posture to the reference is not (what the family changes).
    const IkResult plain = solve_position_ik(cal, s.lim, t, ref, ref, tight, reach);
    REQUIRE(plain.status == IkStatus::kConverged);
    const IkResult plain_back = solve_position_ik(s.m, s.lim, s.m.position(plain.q_rad), ref, ref, tight);
    worst_plain = std::max(worst_plain, (plain_back.q_rad - plain.q_rad).cwiseAbs().maxCoeff());
    // A family that is the model itself is no family: the same posture (another step formula).
    const IkResult self = solve_position_ik(cal, s.lim, t, ref, ref, tight, reach, &cal);
    REQUIRE(self.status == IkStatus::kConverged);
    CHECK((self.q_rad - plain.q_rad).cwiseAbs().maxCoeff() < 1e-9);
  }
  INFO("back from the nominal IK: in the family " << worst_back << " rad, the model's own posture " << worst_plain << " rad");
  CHECK(worst_back < 1e-8);
  CHECK(worst_plain > 1e3 * worst_back);
  // A family of another joint count is refused.
  const RobotDescription six = io::load_robot_yaml(test::source_path("robots/ur5e.yaml"));
  const KinematicModel other = six.nominal_model();
  CHECK(solve_position_ik(cal, s.lim, s.T * calib::trial_circle_base(1)[0], ref, ref, tight, reach, &other).status ==
        IkStatus::kInvalidInput);
}
