// Benchmark of FK, FK + joint Jacobian, parameter Jacobian and position IK (a program, not a
// test). Data are prepared before the timed region; every call is timed on its own with
// steady_clock; allocations are counted by the global hook across all timed calls.
#include "alloc_hook.hpp"
#include "pa10/io/robot_io.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/stats.hpp"
#include "pa10/compensator/ik.hpp"

#include <chrono>
#include <cstdio>
#include <random>

using namespace pa10;
using Clock = std::chrono::steady_clock;

namespace {
template <class F>
void run(const char* name, int reps, F&& f) {
  std::vector<double> t;
  t.reserve(reps);
  for (int i = 0; i < 1000; ++i) f(i);  // warm-up
  test::start_counting();
  for (int i = 0; i < reps; ++i) {
    const auto a = Clock::now();
    f(i);
    const auto b = Clock::now();
    t.push_back(std::chrono::duration<double, std::micro>(b - a).count());
  }
  const std::size_t allocs = test::stop_counting();
  const auto s = summarize(t);
  std::printf("%-34s %9.3f %9.3f %9.3f %12zu\n", name, s.median, s.p99, s.max, allocs);
}
}  // namespace

int main() {
  const auto r = io::load_robot_yaml(std::string(PA10_SOURCE_DIR) + "/robots/pa10-7c.yaml");
  const KinematicModel m = r.nominal_model();
  const JointLimits lim{r.lower_limits(), r.upper_limits()};
  std::mt19937 rng(1);
  std::vector<JointVector> qs(4096, JointVector::Zero(r.joint_count()));
  for (auto& q : qs) {
    for (int j = 0; j < r.joint_count(); ++j) {
      q[j] = std::uniform_real_distribution<double>(r.joints[j].lower_rad, r.joints[j].upper_rad)(rng);
    }
  }
  const auto T = calib::tracker_from_base(r.nominal_parameters());
  const auto circle = calib::transform(T, calib::trial_circle_base(1));
  const auto grid = calib::transform(T, calib::paper_grid_base());
  // Warm-start chain along the circle (the control-loop case), prepared answers for seeds.
  std::vector<JointVector> circle_q(circle.size());
  for (std::size_t i = 0; i < circle.size(); ++i) {
    circle_q[i] = solve_position_ik(m, lim, circle[i], r.reference_posture_rad, r.reference_posture_rad).q_rad;
  }
  volatile double sink = 0;
  Vector3d p;
  JointJacobian J;
  ParamJacobian JP;
  int iters_cold = 0, iters_warm = 0, n_cold = 0, n_warm = 0;
  std::printf("pa10cal kinematics benchmark (PA10-7C, microseconds per call)\n");
  std::printf("%-34s %9s %9s %9s %12s\n", "call", "median", "p99", "max", "allocations");
  run("fk position", 200000, [&](int i) { sink = sink + m.position(qs[i & 4095]).x(); });
  run("fk + 3x7 joint Jacobian", 200000, [&](int i) {
    m.position_and_jacobian(qs[i & 4095], p, J);
    sink = sink + J(0, 0);
  });
  run("fk + 3x68 parameter Jacobian", 200000, [&](int i) {
    m.parameter_jacobian(qs[i & 4095], p, JP);
    sink = sink + JP(0, 0);
  });
  run("ik cold (grid, reference seed)", 20000, [&](int i) {
    const auto res = solve_position_ik(m, lim, grid[i % grid.size()], r.reference_posture_rad, r.reference_posture_rad);
    iters_cold += res.iterations;
    ++n_cold;
    sink = sink + res.error_m;
  });
  run("ik warm (circle, previous point)", 20000, [&](int i) {
    const std::size_t k = i % circle.size();
    const auto res = solve_position_ik(m, lim, circle[k], circle_q[(k + circle.size() - 1) % circle.size()],
                                       r.reference_posture_rad);
    iters_warm += res.iterations;
    ++n_warm;
    sink = sink + res.error_m;
  });
  std::printf("ik mean iterations: cold %.2f, warm %.2f (tolerance 1e-10 m)\n",
              static_cast<double>(iters_cold) / n_cold, static_cast<double>(iters_warm) / n_warm);
  return 0;
}
