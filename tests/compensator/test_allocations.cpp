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

namespace {
struct AllocRun {
  std::size_t allocations = 0;
  int targets = 0, converged = 0;
  double sink = 0.0;
};

/// FK, both Jacobians at 100 random postures (from rng) and the IK of the paper's grid, with the
/// heap watched (the counting hook and Eigen's malloc check).
AllocRun fk_jacobians_ik(const RobotDescription& r, const KinematicModel& m, std::mt19937& rng) {
  const JointLimits lim{r.lower_limits(), r.upper_limits()};
  const auto T = calib::tracker_from_base(r.nominal_parameters());
  std::vector<Vector3d> targets = calib::transform(T, calib::paper_grid_base());
  std::vector<JointVector> qs;
  for (int i = 0; i < 100; ++i) qs.push_back(test::random_joints(r, rng));
  Vector3d p;
  JointJacobian J;
  ParamJacobian JP;
  AllocRun run;
  run.targets = static_cast<int>(targets.size());
  Eigen::internal::set_is_malloc_allowed(false);
  test::start_counting();
  for (const auto& q : qs) {
    run.sink += m.position(q).sum();
    m.position_and_jacobian(q, p, J);
    m.parameter_jacobian(q, p, JP);
    run.sink += J.sum() + JP.sum();
  }
  Vector7d seed = r.reference_posture_rad;
  for (const auto& t : targets) {
    const IkResult res = solve_position_ik(m, lim, t, seed, r.reference_posture_rad);
    run.sink += res.error_m;
    run.converged += res.status == IkStatus::kConverged;
    seed = res.q_rad;
  }
  run.allocations = test::stop_counting();
  Eigen::internal::set_is_malloc_allowed(true);
  return run;
}
}  // namespace

TEST_CASE("FK, Jacobians and IK allocate nothing", "[alloc]") {
  const auto r = test::pa10_robot();
  std::mt19937 rng(3);
  const KinematicModel m(r.structure(), test::perturbed(r.nominal_parameters(), rng, true));
  const AllocRun run = fk_jacobians_ik(r, m, rng);
  CHECK(run.allocations == 0);
  CHECK(std::isfinite(run.sink));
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
  const AllocRun run = fk_jacobians_ik(r, m, rng);
  CHECK(run.allocations == 0);
  CHECK(run.converged == run.targets);
  CHECK(std::isfinite(run.sink));
}
