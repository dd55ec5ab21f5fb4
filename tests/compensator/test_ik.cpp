#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/ik.hpp"
#include "test_util.hpp"

#include <catch2/catch.hpp>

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
