// The real-time compensator: allocation-free over 1e5 cycles, randomized robustness over 1e6
// inputs, guards, and equality with `pa10cal correct` and with the compiled-in weights.
#include <nlohmann/json.hpp>
#include "alloc_hook.hpp"
#include "pa10/io/calibration_file.hpp"
#include "pa10/io/csv.hpp"
#include "pa10/calib/pipeline.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/compensator.hpp"
#include "pa10/compensator/errors.hpp"
#include "test_util.hpp"

#include PA10_COMPILED_HEADER
#include "pa10/compensator/compiled.hpp"

#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>

using namespace pa10;

namespace {
const io::Calibration& calibration() {
  static const io::Calibration c = io::load_calibration(PA10_GENERATED_CALIBRATION);
  return c;
}
/// Allocations (operator new and Eigen's malloc check) over `cycles` warm cycles along targets;
/// `ok` gets the number of accepted commands.
std::size_t allocations_over(const CompensatorParams& p, const std::vector<Vector3d>& targets, int cycles, int& ok) {
  CompensatorWorkspace w;
  JointVector q(p.model.joints());
  ok = 0;
  Eigen::internal::set_is_malloc_allowed(false);
  test::start_counting();
  for (int i = 0; i < cycles; ++i) ok += correct(p, w, targets[i % targets.size()], q) == CorrectionStatus::kOk;
  const std::size_t n = test::stop_counting();
  Eigen::internal::set_is_malloc_allowed(true);
  return n;
}
std::vector<Vector3d> circle_targets(int n) {
  const auto T = calib::tracker_from_base(calibration().robot.nominal_parameters());
  return calib::transform(T, calib::circle_base(Vector3d(0.5, 0.1, 0.6), 0.1, n));
}
}  // namespace

TEST_CASE("the generated calibration is a Method II network", "[compensator]") {
  REQUIRE(calibration().method == "nn");
  const auto p = io::make_compensator_params(calibration());
  CHECK(p.input == NetworkInput::kPosition);
}

TEST_CASE("zero allocations across 1e5 cycles over the verification circle", "[compensator][alloc]") {
  for (const char* input : {"position", "joints"}) {
    CompensatorParams p = io::make_compensator_params(calibration());
    if (std::string(input) == "joints") {
      // The joint-space variant with weights of the same size (seeded random, small outputs).
      std::srand(3);
      p.input = NetworkInput::kJoints;
      const int nj = calibration().robot.joint_count();  // (a network has the arm's size: no default)
      p.net_joints.W1.setRandom(kHidden, nj);
      p.net_joints.b1.setRandom();
      p.net_joints.W2.setRandom(nj, kHidden);
      p.net_joints.b2.setZero(nj);
      p.net_joints.in_scale.setOnes(nj);
      p.net_joints.out_mean.setZero(nj);
      p.net_joints.out_scale.setConstant(nj, 1e-5);
      p.net_joints.in_mean = calibration().robot.reference_posture_rad;
      REQUIRE(p.finalize());
    }
    int ok = 0;
    const std::size_t n = allocations_over(p, circle_targets(5000), 100000, ok);
    INFO(input);
    if (!test::counting_supported()) WARN("sanitizer build: only Eigen's malloc check applies, operator new is not counted");
    CHECK(n == 0);
    CHECK(ok == 100000);
  }
}

TEST_CASE("corrected commands put the calibrated model + network on the target", "[compensator]") {
  const auto p = io::make_compensator_params(calibration());
  CompensatorWorkspace w;
  for (const auto& t : circle_targets(200)) {
    JointVector q(p.model.joints());
    REQUIRE(correct(p, w, t, q) == CorrectionStatus::kOk);
    // The real arm at q reaches model(q + dq(t)) by the network's definition.
    CHECK((p.model.position(q + p.net_position.evaluate(t)) - t).norm() < 1e-6);
  }
}

TEST_CASE("randomized: 1e6 inputs, no NaN leaves, never outside limits, statuses right", "[compensator][random]") {
  const auto p = io::make_compensator_params(calibration());
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> kind(0, 9);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const auto circle = circle_targets(1000);
  CompensatorWorkspace w;
  int counts[6] = {0, 0, 0, 0, 0, 0};
  for (int i = 0; i < 1000000; ++i) {
    Vector3d t = circle[i % circle.size()];
    const int k = kind(rng);
    bool invalid = false, far = false;
    switch (k) {
      case 0: t[i % 3] = nan; invalid = true; break;
      case 1: t[i % 3] = (i & 1) ? inf : -inf; invalid = true; break;
      case 2: t[i % 3] = u(rng) * 1e300; far = true; break;               // huge
      case 3: t = p.reach.shoulder_m + Vector3d(u(rng), u(rng), u(rng)).normalized() * (p.reach.bound_m * (1.01 + std::abs(u(rng)))); far = true; break;
      case 4: t += Vector3d(u(rng), u(rng), u(rng)) * 0.3; break;          // anywhere nearby, maybe reachable
      case 5: t += Vector3d(u(rng), u(rng), u(rng)) * 1e-3; break;         // jitter
      default: break;                                                       // on the program
    }
    if (k == 2 && !std::isfinite(t[i % 3])) invalid = true;
    JointVector q(p.model.joints());
    const CorrectionStatus s = correct(p, w, t, q);
    ++counts[static_cast<int>(s)];
    REQUIRE(q.allFinite());
    REQUIRE((q.array() >= p.limits.lower_rad.array()).all());
    REQUIRE((q.array() <= p.limits.upper_rad.array()).all());
    if (invalid) REQUIRE(s == CorrectionStatus::kInputInvalid);
    if (far) REQUIRE(s == CorrectionStatus::kUnreachable);
    if (s == CorrectionStatus::kOk) {
      REQUIRE((p.model.position(q + p.net_position.evaluate(t)) - t).norm() < 1e-6);
    } else {
      REQUIRE(q == (w.have_sent ? w.q_sent : p.reference));  // held, nothing new
    }
  }
  for (int s = 0; s < 6; ++s) INFO(to_string(static_cast<CorrectionStatus>(s)) << ": " << counts[s]);
  CHECK(counts[static_cast<int>(CorrectionStatus::kOk)] > 300000);
  CHECK(counts[static_cast<int>(CorrectionStatus::kInputInvalid)] > 100000);
  CHECK(counts[static_cast<int>(CorrectionStatus::kUnreachable)] > 100000);
  CHECK(counts[static_cast<int>(CorrectionStatus::kOutputClamped)] > 0);  // step limit on jumps
}

TEST_CASE("guards: bad parameters are rejected once, at set-up", "[compensator]") {
  auto p = io::make_compensator_params(calibration());
  std::string why;
  auto bad = p;
  std::swap(bad.limits.lower_rad[1], bad.limits.upper_rad[1]);  // wrong-sign limits
  CHECK_FALSE(bad.finalize(&why));
  CHECK(why.find("limits") != std::string::npos);
  bad = p;
  bad.net_position.W2(2, 5) = std::numeric_limits<float>::quiet_NaN();
  CHECK_FALSE(bad.finalize(&why));
  bad = p;
  bad.reference[3] = 10.0;
  CHECK_FALSE(bad.finalize(&why));
  bad = p;
  bad.settings.ik.max_iterations = 0;
  CHECK_FALSE(bad.finalize(&why));
}

TEST_CASE("guards: large corrections and large steps are refused and the arm holds", "[compensator]") {
  auto p = io::make_compensator_params(calibration());
  const auto circle = circle_targets(5000);
  SECTION("correction above the bound") {
    p.settings.max_correction_rad = 1e-9;
    CompensatorWorkspace w;
    JointVector q(p.model.joints());
    CHECK(correct(p, w, circle[0], q) == CorrectionStatus::kCorrectionTooLarge);
    CHECK(q == p.reference);
  }
  SECTION("a jump of the target beyond the per-cycle step") {
    CompensatorWorkspace w;
    JointVector q0(p.model.joints()), q1(p.model.joints());
    REQUIRE(correct(p, w, circle[0], q0) == CorrectionStatus::kOk);
    CHECK(correct(p, w, circle[2500], q1) == CorrectionStatus::kOutputClamped);  // opposite side
    CHECK(q1 == q0);
    // Coming back along the program works again.
    CHECK(correct(p, w, circle[1], q1) == CorrectionStatus::kOk);
  }
}

TEST_CASE("the compensator equals `pa10cal correct --posture-from reference` (same code path, the loop's cold start)", "[compensator][cli]") {
  const std::string dir = "/tmp/pa10_correct_" + std::to_string(::getpid());
  std::system(("mkdir -p " + dir).c_str());
  const auto targets = circle_targets(100);
  io::write_positions(dir + "/t.csv", targets);
  const std::string cmd = std::string(PA10CAL_EXE) + " correct --calibration " + PA10_GENERATED_CALIBRATION +
                          " --targets " + dir + "/t.csv --posture-from reference --out " + dir + "/q.csv";
  REQUIRE(std::system(cmd.c_str()) == 0);
  const auto q_cli = io::joints_from(io::read_csv(dir + "/q.csv"), calibration().robot.joint_count());
  const auto targets_read = io::positions_from(io::read_csv(dir + "/t.csv"));  // what the CLI saw
  const auto p = io::make_compensator_params(calibration());
  REQUIRE(q_cli.size() == targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i) {
    CompensatorWorkspace w;  // `correct` treats each target on its own (cold)
    CompensatorParams offline = p;
    offline.settings.max_step_rad = std::numeric_limits<double>::infinity();
    JointVector q(offline.model.joints());
    REQUIRE(correct(offline, w, targets_read[i], q) == CorrectionStatus::kOk);
    CHECK(q == q_cli[i]);  // CSV numbers are written with 17 significant digits: lossless
  }
  std::system(("rm -rf " + dir).c_str());
}

TEST_CASE("compiled-in weights give the same commands as the calibration file", "[compensator][compiled]") {
  CompensatorParams compiled;
  std::string why;
  REQUIRE(make_compiled_params(compiled, {}, &why));
  const auto loaded = io::make_compensator_params(calibration());
  CompensatorWorkspace w1, w2;
  for (const auto& t : circle_targets(500)) {
    JointVector a(compiled.model.joints()), b(loaded.model.joints());
    REQUIRE(correct(compiled, w1, t, a) == CorrectionStatus::kOk);
    REQUIRE(correct(loaded, w2, t, b) == CorrectionStatus::kOk);
    CHECK(a == b);
  }
}

// ---- The residual model in the loop (issue 12) ----
namespace {
const io::Calibration& residual_calibration() {
  static const io::Calibration c = io::load_calibration(PA10_GENERATED_RESIDUAL);
  return c;
}
}  // namespace

TEST_CASE("residual model: 1e5 cycles allocate nothing, and every command puts model + residual on the target",
          "[compensator][alloc][residual]") {
  REQUIRE(residual_calibration().method == "residual");
  const auto pp = std::make_unique<CompensatorParams>(io::make_compensator_params(residual_calibration()));
  const CompensatorParams& p = *pp;
  REQUIRE(p.residual.has_mean);
  REQUIRE(p.residual.support() == 100);
  const auto targets = circle_targets(5000);
  int ok = 0;
  CHECK(allocations_over(p, targets, 100000, ok) == 0);
  CHECK(ok == 100000);
  JointVector q(p.model.joints());
  // Warm, the residual is evaluated once per cycle at the previous posture: the loop's fixed point
  // error stays far below the IK tolerance's scale of interest (1 um).
  CompensatorWorkspace w2;
  double worst = 0;
  for (const auto& t : targets) {
    REQUIRE(correct(p, w2, t, q) == CorrectionStatus::kOk);
    const Vector3d x = p.model.position(q);
    worst = std::max(worst, (x + p.residual.evaluate(q, x) - t).norm());
  }
  INFO("worst |model + residual - target| in the loop: " << worst * 1e9 << " nm");
  CHECK(worst < 1e-6);
}

TEST_CASE("posture-keeping: a taught joint target is corrected by the smallest step from the taught joints",
          "[compensator][residual]") {
  const auto pp = std::make_unique<CompensatorParams>(io::make_compensator_params(residual_calibration()));
  const CompensatorParams& p = *pp;
  // Taught postures: the calibration's own measurement postures (the region the model covers).
  const auto& support = residual_calibration().residual->support_q;
  int checked = 0;
  double worst_step = 0, worst_fresh = 0;
  for (Eigen::Index i = 0; i < support.rows(); i += 3) {
    const JointVector qt = support.row(i).transpose();
    CompensatorWorkspace w;  // cold: every target on its own
    JointVector q(p.model.joints());
    REQUIRE(correct_joint_target(p, w, qt, q) == CorrectionStatus::kOk);
    const Vector3d target = p.nominal.position(qt);
    const Vector3d x = p.model.position(q);
    CHECK((x + p.residual.evaluate(q, x) - target).norm() < 1e-6);
    // The smallest step: a combination of the rows of J (no null-space motion).
    Vector3d pos;
    JointJacobian J;
    p.model.position_and_jacobian(q, pos, J);
    const JointVector dq = q - qt;
    const JointVector in_row_space = J.transpose() * (J * J.transpose()).ldlt().solve(J * dq);
    CHECK((dq - in_row_space).norm() <= 1e-3 * dq.norm() + 1e-9);
    // Not a new posture: an IK of the same tip position pulled toward the reference posture (what
    // the compensator did before) lands farther from the taught joints.
    const IkResult fresh = solve_position_ik(p.model, p.limits, target - p.residual.evaluate(q, x), p.reference,
                                             p.reference, p.settings.ik);
    REQUIRE(fresh.status == IkStatus::kConverged);
    CHECK(dq.norm() <= (fresh.q_rad - qt).norm() + 1e-9);
    worst_step = std::max(worst_step, dq.cwiseAbs().maxCoeff());
    worst_fresh = std::max(worst_fresh, (fresh.q_rad - qt).cwiseAbs().maxCoeff());
    CHECK(w.coverage == Coverage::kInside);
    ++checked;
  }
  CHECK(checked >= 30);
  INFO("largest joint step from the taught joints " << worst_step << " rad; a fresh IK posture differs by up to "
                                                     << worst_fresh << " rad");
  CHECK(worst_step < 0.1);
}

namespace {
/// How far q is from the nominal IK's posture family (the postures the IK toward `reference`
/// takes, where the campaign measured): the part of the pull toward the reference that the
/// nominal position Jacobian at q does not see, which the IK's fixed point makes zero [rad].
double off_family(const CompensatorParams& p, const JointVector& q) {
  Vector3d pos;
  JointJacobian J;
  p.nominal.position_and_jacobian(q, pos, J);
  const JointVector v = p.reference - q;
  return (v - J.transpose() * (J * J.transpose()).ldlt().solve(J * v)).norm();
}
}  // namespace

TEST_CASE("posture family: a Cartesian target is commanded in the posture the nominal IK would take for some target",
          "[compensator][residual]") {
  // The campaign measured the arm at the nominal IK's postures of its targets; a learned model
  // is only known there. The command for a Cartesian target therefore stays in that family (the
  // posture the nominal controller would take for a shifted target), instead of the smallest
  // joint step from the nominal posture, which leaves it by about the step times the distance
  // to the reference posture (on a twin with ten times a real arm's errors, 0.016 rad away the
  // UR3e's learned models erred by 0.13 mm instead of 0.011: the demo's Trial 1 0.078 mm).
  const auto pp = std::make_unique<CompensatorParams>(io::make_compensator_params(residual_calibration()));
  const CompensatorParams& p = *pp;
  double worst = 0, smallest_step_off = 0;
  int n = 0;
  for (const auto& t : circle_targets(60)) {
    CompensatorWorkspace w;  // cold: the residual's fixed point solved to its end
    JointVector q(p.model.joints());
    REQUIRE(correct(p, w, t, q) == CorrectionStatus::kOk);
    const Vector3d x = p.model.position(q);
    const Vector3d r = p.residual.evaluate(q, x);
    CHECK((x + r - t).norm() < 1e-6);
    worst = std::max(worst, off_family(p, q));
    // The nominal IK of the command's own nominal position, solved tight, gives the command back
    // (to the loop's null-space tolerance).
    const IkResult back = solve_position_ik(p.nominal, p.limits, p.nominal.position(q), q, p.reference, IkOptions{});
    REQUIRE(back.status == IkStatus::kConverged);
    CHECK((back.q_rad - q).cwiseAbs().maxCoeff() < 1e-5);
    // What the smallest step from the nominal posture gives instead (the compensator before).
    const IkResult nom = solve_position_ik(p.nominal, p.limits, t, p.reference, p.reference, p.settings.ik);
    REQUIRE(nom.status == IkStatus::kConverged);
    const IkResult step = solve_position_ik(p.model, p.limits, t - r, nom.q_rad, nom.q_rad, p.settings.ik);
    REQUIRE(step.status == IkStatus::kConverged);
    smallest_step_off = std::max(smallest_step_off, off_family(p, step.q_rad));
    ++n;
  }
  INFO("off the family: the command " << worst << " rad, the smallest step " << smallest_step_off << " rad");
  CHECK(n == 60);
  CHECK(worst < 2 * p.settings.ik.step_tolerance_rad);  // the loop's IK settles its null space to that
  CHECK(smallest_step_off > 100 * worst);
}

TEST_CASE("coverage: the calibration poses are inside, a posture far from them is flagged outside",
          "[compensator][residual]") {
  const auto pp = std::make_unique<CompensatorParams>(io::make_compensator_params(residual_calibration()));
  const CompensatorParams& p = *pp;
  const auto& support = residual_calibration().residual->support_q;
  CompensatorWorkspace w;
  JointVector q(p.model.joints());
  REQUIRE(correct_joint_target(p, w, support.row(0).transpose(), q) == CorrectionStatus::kOk);
  CHECK(w.coverage == Coverage::kInside);
  // The wrist turned far from every teaching posture: the same tip region, other joints.
  JointVector far = support.row(0).transpose();
  const Eigen::Index n = far.size();  // the PA10: joints 5 and 7
  far[n - 3] += 1.2;
  far[n - 1] -= 1.5;
  far = far.cwiseMax(p.limits.lower_rad).cwiseMin(p.limits.upper_rad);
  CompensatorWorkspace w2;
  const CorrectionStatus s = correct_joint_target(p, w2, far, q);
  INFO("status " << to_string(s) << ", distance " << w2.last_distance << " vs radius " << p.residual.coverage_radius);
  REQUIRE(s == CorrectionStatus::kOk);
  CHECK(w2.coverage == Coverage::kOutside);
}

TEST_CASE("residual calibration: the file round-trips and predicts the same", "[compensator][residual]") {
  const auto& c = residual_calibration();
  const auto back = io::from_json(io::to_json(c), "round-trip");
  REQUIRE(back.residual);
  const auto a = std::make_unique<CompensatorParams>(io::make_compensator_params(c));
  const auto b = std::make_unique<CompensatorParams>(io::make_compensator_params(back));
  for (Eigen::Index i = 0; i < c.residual->support_q.rows(); ++i) {
    const JointVector q = c.residual->support_q.row(i).transpose();
    CHECK(calib::predict(*a, q) == calib::predict(*b, q));
  }
  // A broken weight matrix is named by its JSON path.
  auto j = io::to_json(c);
  j["residual_model"]["alpha_m"][3] = {1.0, 2.0};
  try {
    io::from_json(j, "broken.json");
    FAIL("accepted a 2-column weight row");
  } catch (const Error& e) {
    CHECK(std::string(e.what()).find("residual_model.alpha_m[3]") != std::string::npos);
  }
}
