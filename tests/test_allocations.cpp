// Proves that FK, Jacobians and IK never touch the heap: a counting global operator new/malloc
// hook and Eigen's own malloc check (EIGEN_RUNTIME_NO_MALLOC, NDEBUG off).
#include "alloc_hook.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/ik.hpp"
#include "test_util.hpp"

#include <catch2/catch.hpp>

#include <cstdlib>

using namespace pa10;

TEST_CASE("the hook counts allocations (it can fail)", "[alloc]") {
  if (!test::counting_supported()) {
    WARN("sanitizer build: the allocation hook is off, only Eigen's malloc check applies");
    return;
  }
  static void* volatile keep = nullptr;
  test::start_counting();
  void* a = ::operator new(64);
  keep = a;
  void* m = std::malloc(64);
  keep = m;
  const std::size_t n = test::stop_counting();
  std::free(m);
  ::operator delete(a);
  CHECK(n == 2);
  // Eigen's check is armed too: a dynamic allocation with it off must assert (not tested here
  // because it aborts); the counting hook is the test that can fail.
}

TEST_CASE("FK, Jacobians and IK allocate nothing", "[alloc]") {
  const auto r = test::pa10_robot();
  std::mt19937 rng(3);
  const KinematicModel m(r.structure(), test::perturbed(r.nominal_parameters(), rng, true));
  const JointLimits lim{r.lower_limits(), r.upper_limits()};
  const auto T = calib::tracker_from_base(r.nominal_parameters());
  std::vector<Vector3d> targets = calib::transform(T, calib::paper_grid_base());
  std::vector<JointVector> qs;
  for (int i = 0; i < 100; ++i) qs.push_back(test::random_joints(r, rng));
  Vector3d p;
  JointJacobian J;
  ParamJacobian JP;
  double sink = 0.0;
  Eigen::internal::set_is_malloc_allowed(false);
  test::start_counting();
  for (const auto& q : qs) {
    sink += m.position(q).sum();
    m.position_and_jacobian(q, p, J);
    m.parameter_jacobian(q, p, JP);
    sink += J.sum() + JP.sum();
  }
  Vector7d seed = r.reference_posture_rad;
  for (const auto& t : targets) {
    const IkResult res = solve_position_ik(m, lim, t, seed, r.reference_posture_rad);
    sink += res.error_m;
    seed = res.q_rad;
  }
  const std::size_t n = test::stop_counting();
  Eigen::internal::set_is_malloc_allowed(true);
  CHECK(n == 0);
  CHECK(std::isfinite(sink));
}

TEST_CASE("FK, Jacobians and IK with a joint wobble allocate nothing", "[alloc][wobble]") {
  auto r = test::pa10_robot();
  r.joints[0].wobble = 4;
  r.joints[1].wobble = 2;
  r.joints[3].wobble = 2;
  const ChainStructure cs = r.structure();
  std::mt19937 rng(4);
  std::normal_distribution<double> n01(0.0, 1.0);
  ParamVector pv = test::perturbed(r.nominal_parameters(), rng, true, cs);
  for (int i = cs.wobble(0); i < cs.size(); ++i) pv[i] = 1e-4 * n01(rng);
  const KinematicModel m(cs, pv);
  REQUIRE(m.has_nongeometric());
  const JointLimits lim{r.lower_limits(), r.upper_limits()};
  const auto T = calib::tracker_from_base(r.nominal_parameters());
  std::vector<Vector3d> targets = calib::transform(T, calib::paper_grid_base());
  std::vector<JointVector> qs;
  for (int i = 0; i < 100; ++i) qs.push_back(test::random_joints(r, rng));
  Vector3d p;
  JointJacobian J;
  ParamJacobian JP;
  double sink = 0.0;
  Eigen::internal::set_is_malloc_allowed(false);
  test::start_counting();
  for (const auto& q : qs) {
    sink += m.position(q).sum();
    m.position_and_jacobian(q, p, J);
    m.parameter_jacobian(q, p, JP);
    sink += J.sum() + JP.sum();
  }
  Vector7d seed = r.reference_posture_rad;
  int converged = 0;
  for (const auto& t : targets) {
    const IkResult res = solve_position_ik(m, lim, t, seed, r.reference_posture_rad);
    sink += res.error_m;
    converged += res.status == IkStatus::kConverged;
    seed = res.q_rad;
  }
  const std::size_t n = test::stop_counting();
  Eigen::internal::set_is_malloc_allowed(true);
  CHECK(n == 0);
  CHECK(converged == static_cast<int>(targets.size()));
  CHECK(std::isfinite(sink));
}
