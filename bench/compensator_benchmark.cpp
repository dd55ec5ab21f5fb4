// Benchmark of the real-time compensator against KDL's ChainIkSolverPos_LMA (a program, not a
// test). Same binary, same calibrated chain, same targets: the Trial 1 circle, warm-started from
// the previous point (the control-loop case) and cold from the reference posture.
// Usage: pa10_bench_compensator [--json]
#include "alloc_hook.hpp"
#include "pa10/calib/pipeline.hpp"
#include "pa10/io/robot_io.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/stats.hpp"
#include "pa10/compensator/compensator.hpp"
#include "pa10/compensator/ik.hpp"
#include "pa10/vcan/twin.hpp"

#include <kdl/chain.hpp>
#include <kdl/chainiksolverpos_lma.hpp>

#include <algorithm>
#include <chrono>
#include <memory>
#include <random>
#include <cstdio>
#include <cstring>

using namespace pa10;
using Clock = std::chrono::steady_clock;

namespace {

struct Row {
  Summary t;
  double allocs_per_call = 0;
  double iterations = 0;
};

template <class F>
Row measure(int reps, F&& f) {
  std::vector<double> t;
  t.reserve(reps);
  for (int i = 0; i < std::min(reps, 2000); ++i) f(i);  // warm-up
  double iters = 0;
  test::start_counting();
  for (int i = 0; i < reps; ++i) {
    const auto a = Clock::now();
    iters += f(i);
    const auto b = Clock::now();
    t.push_back(std::chrono::duration<double, std::micro>(b - a).count());
  }
  Row r;
  r.allocs_per_call = static_cast<double>(test::stop_counting()) / reps;
  r.t = summarize(t);
  r.iterations = iters / reps;
  return r;
}

/// The calibrated chain in KDL (standard-DH joints only: the PA10's chain).
KDL::Chain kdl_chain(const KinematicModel& model) {
  const ParamVector& p = model.parameters();
  const ChainStructure& s = model.structure();
  KDL::Chain c;
  c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None),
                            KDL::Frame(KDL::Rotation::RPY(p[3], p[4], p[5]), KDL::Vector(p[0], p[1], p[2]))));
  for (int j = 0; j < s.joints(); ++j) {
    c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ),
                              KDL::Frame::DH(p[s.joint_param(j, "a")], p[s.joint_param(j, "alpha")], p[s.joint_param(j, "d")],
                                             p[s.joint_param(j, "theta")])));
  }
  const int r = s.reflector();
  c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), KDL::Frame(KDL::Vector(p[r], p[r + 1], p[r + 2]))));
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  const bool json = argc > 1 && std::strcmp(argv[1], "--json") == 0;
  // A Method II calibration of the default twin (prepared before anything is timed).
  const auto cfg = vcan::load_twin_config(std::string(PA10_SOURCE_DIR) + "/twins/default.yaml");
  const auto robot = io::load_robot_yaml(cfg.robot_path);
  const vcan::DigitalTwin twin(robot, cfg);
  const auto T = calib::tracker_from_base(robot.nominal_parameters());
  const auto m = vcan::measure_teaching_grid(twin, 1);
  calib::CalibrateOptions o;
  o.method = "nn";
  const auto cal = calib::calibrate(robot, m, o);
  const CompensatorParams params = io::make_compensator_params(cal);
  // The control loop's targets: the Trial 1 circle, 2 ms apart along a 10 s program
  // (5000 cycles), i.e. ~0.13 mm per cycle.
  const auto circle = calib::transform(T, calib::circle_base(Vector3d(0.5, 0.1, 0.6), 0.1, 5000));
  CompensatorWorkspace w;
  JointVector q(kNumJoints);
  const int reps = 100000;
  volatile double sink = 0;
  const Row warm = measure(reps, [&](int i) {
    const auto s = correct(params, w, circle[i % circle.size()], q);
    sink = sink + q[0] + static_cast<double>(s);
    return static_cast<double>(w.last_iterations);
  });
  const Row cold = measure(reps / 10, [&](int i) {
    w.reset();
    const auto s = correct(params, w, circle[(i * 37) % circle.size()], q);
    sink = sink + q[0] + static_cast<double>(s);
    return static_cast<double>(w.last_iterations);
  });
  const Row mlp = measure(reps, [&](int i) {
    sink = sink + params.net_position.evaluate(circle[i % circle.size()])[0];
    return 0.0;
  });
  Mlp<3, double> mlp_double;
  {
    const auto& n = *cal.network;
    mlp_double.set(n.W1, n.b1, n.W2, n.b2, n.in_mean, n.in_scale, n.out_mean, n.out_scale);
  }
  const Row mlp_d = measure(reps, [&](int i) {
    sink = sink + mlp_double.evaluate(circle[i % circle.size()])[0];
    return 0.0;
  });
  const Row mlp_scalar = measure(reps, [&](int i) {
    sink = sink + mlp_double.evaluate_scalar(circle[i % circle.size()])[0];
    return 0.0;
  });
  double mlp_float_vs_double = 0;
  for (const auto& c : circle) {
    mlp_float_vs_double = std::max(mlp_float_vs_double,
                                   (params.net_position.evaluate(c) - mlp_double.evaluate_scalar(c)).cwiseAbs().maxCoeff());
  }
  std::vector<JointVector> qs(circle.size(), JointVector::Zero(kNumJoints));
  {
    CompensatorWorkspace w2;
    for (std::size_t i = 0; i < circle.size(); ++i) correct(params, w2, circle[i], qs[i]);
  }
  const Row fk = measure(reps, [&](int i) {
    sink = sink + params.model.position(qs[i % qs.size()])[0];
    return 0.0;
  });
  // KDL LMA on the same calibrated chain, position-only weights, same tolerance (1e-9 m).
  const KDL::Chain chain = kdl_chain(params.model);
  Eigen::Matrix<double, 6, 1> L;
  L << 1, 1, 1, 0, 0, 0;
  // Same tolerance as the compensator IK (params.settings.ik.tolerance_m).
  KDL::ChainIkSolverPos_LMA lma(chain, L, params.settings.ik.tolerance_m, 500, 1e-15);
  KDL::JntArray seed(kNumJoints), out(kNumJoints);
  auto frame = [&](const Vector3d& p) { return KDL::Frame(KDL::Vector(p.x(), p.y(), p.z())); };
  // Warm: seeded with the calibrated-model solution of the previous cycle (the compensator's
  // warm start is the calibrated IK solution too; KDL gets no network, so it does less work).
  std::vector<KDL::JntArray> prev_cal(circle.size(), KDL::JntArray(kNumJoints));
  {
    CompensatorParams nonet = params;
    nonet.input = NetworkInput::kNone;
    CompensatorWorkspace w3;
    JointVector qq(kNumJoints);
    for (std::size_t i = 0; i < circle.size(); ++i) {
      correct(nonet, w3, circle[(i + circle.size() - 1) % circle.size()], qq);
      for (int j = 0; j < kNumJoints; ++j) prev_cal[i](j) = qq[j];
    }
  }
  int kdl_fail = 0;
  const Row kdl_warm = measure(reps / 5, [&](int i) {
    const std::size_t k = i % circle.size();
    const int rc = lma.CartToJnt(prev_cal[k], frame(circle[k]), out);
    kdl_fail += rc < 0;
    sink = sink + out(0);
    return static_cast<double>(lma.lastNrOfIter);
  });
  for (int j = 0; j < kNumJoints; ++j) seed(j) = params.reference[j];
  const Row kdl_cold = measure(reps / 20, [&](int i) {
    const int rc = lma.CartToJnt(seed, frame(circle[(i * 37) % circle.size()]), out);
    kdl_fail += rc < 0;
    sink = sink + out(0);
    return static_cast<double>(lma.lastNrOfIter);
  });
  // (e) The residual model (issue 12): a residual calibration of the same twin on the 100 grid
  // poses, and one at the compile-time maximum of support poses (kResidualMaxSupport: the grid
  // measured repeatedly with other noise seeds and small posture offsets), each in the loop.
  calib::CalibrateOptions ro;
  ro.method = "residual";
  const auto rcal = calib::calibrate(robot, m, ro);
  const auto rparams = std::make_unique<CompensatorParams>(io::make_compensator_params(rcal));
  std::vector<io::Measurement> many;
  {
    std::mt19937_64 rng(5);
    std::normal_distribution<double> n(0.0, 0.05);
    for (int k = 0; static_cast<int>(many.size()) < kResidualMaxSupport; ++k) {
      for (const auto& x : m) {
        if (static_cast<int>(many.size()) == kResidualMaxSupport) break;
        JointVector q = x.q_rad;
        if (k > 0) {
          for (int j = 0; j < kNumJoints; ++j) q[j] += n(rng);
        }
        many.push_back({q, twin.measure(q, rng), 0});
      }
    }
  }
  const auto rcal_max = calib::calibrate(robot, many, ro);
  const auto rparams_max = std::make_unique<CompensatorParams>(io::make_compensator_params(rcal_max));
  auto loop_row = [&](const CompensatorParams& pr) {
    CompensatorWorkspace wr;
    JointVector qr(kNumJoints);
    return measure(reps, [&](int i) {
      const auto s = correct(pr, wr, circle[i % circle.size()], qr);
      sink = sink + qr[0] + static_cast<double>(s);
      return static_cast<double>(wr.last_iterations);
    });
  };
  const Row res_warm = loop_row(*rparams);
  const Row res_warm_max = loop_row(*rparams_max);
  auto eval_row = [&](const CompensatorParams& pr) {
    return measure(reps, [&](int i) {
      const JointVector& qq = qs[i % qs.size()];
      sink = sink + pr.residual.evaluate(qq, pr.model.position(qq))[0];
      return 0.0;
    });
  };
  // The float kernel against a double evaluation of the same mean, over the circle's postures.
  double res_float_vs_double = 0;
  {
    const io::ResidualModel& rm = *rcal_max.residual;
    const KinematicModel& km = rparams_max->model;
    const Eigen::Index n = rm.support_q.rows(), d = rm.inverse_length.size();
    Eigen::MatrixXd Zs(n, d);
    Eigen::VectorXd f(d);
    for (Eigen::Index i = 0; i < n; ++i) {
      const JointVector qi = rm.support_q.row(i).transpose();
      rm.inputs.features(qi, km.position(qi), f);
      Zs.row(i) = f.cwiseProduct(rm.inverse_length).transpose();
    }
    for (const auto& qq : qs) {
      rm.inputs.features(qq, km.position(qq), f);
      const Eigen::RowVectorXd z = f.cwiseProduct(rm.inverse_length).transpose();
      const Eigen::VectorXd k = (-0.5 * (Zs.rowwise() - z).rowwise().squaredNorm().array()).exp().matrix();
      const Vector3d exact = rm.alpha.transpose() * k;
      res_float_vs_double =
          std::max(res_float_vs_double, (exact - rparams_max->residual.evaluate(qq, km.position(qq))).norm());
    }
  }
  const Row res_eval = eval_row(*rparams);
  const Row res_eval_max = eval_row(*rparams_max);
  // (h) Wobble + residual (issue 22): the same twin with joint 1's axis wobbling (order 2), the
  // grid postures measured on it, calibrated by Method I with wobble orders 1:4, 2:2, 4:2 (8
  // harmonics, 96 wobble parameters) and the residual model of what it leaves, in the loop.
  vcan::TwinConfig wcfg = cfg;
  wcfg.wobble.push_back({0, 2, 0.1e-3, 0.2e-3});
  const vcan::DigitalTwin wtwin(robot, wcfg);
  std::vector<io::Measurement> wm;
  {
    std::mt19937_64 rng(9);
    for (const auto& x : m) wm.push_back({x.q_rad, wtwin.measure(x.q_rad, rng), 0});
  }
  calib::CalibrateOptions wo;
  wo.method = "method1_residual";
  wo.wobble = "1:4,2:2,4:2";
  const auto wcal = calib::calibrate(robot, wm, wo);
  const auto wparams = std::make_unique<CompensatorParams>(io::make_compensator_params(wcal));
  const Row wob_warm = loop_row(*wparams);
  const Row wob_fk = measure(reps, [&](int i) {
    sink = sink + wparams->model.position(qs[i % qs.size()])[0];
    return 0.0;
  });
  // (g) Any arm: the same loop for a 6-axis (UR5e) and the 7-axis PA10, side by side. Each arm's
  // twin (default deviations) measured at 200 postures around its reference posture, a residual
  // calibration, and a 10 s circle (r = 0.1 m) around the reference posture's tip.
  struct ArmRow {
    std::string name;
    int joints = 0;
    Row geometric, method1, residual;
  };
  auto arm_rows = [&](const std::string& file) {
    vcan::TwinConfig tc;
    tc.robot_path = std::string(PA10_SOURCE_DIR) + "/robots/" + file;
    const auto ar = io::load_robot_yaml(tc.robot_path);
    const vcan::DigitalTwin at(ar, vcan::for_robot(tc, ar));
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-0.4, 0.4);
    std::vector<io::Measurement> am;
    const JointVector ref = ar.reference();
    while (am.size() < 200) {
      JointVector q = ref;
      for (int j = 0; j < q.size(); ++j) q[j] += u(rng);
      if (!JointLimits{ar.lower_limits(), ar.upper_limits()}.contains(q)) continue;
      am.push_back({q, at.measure(q, rng), 0});
    }
    ArmRow row;
    row.name = ar.name;
    row.joints = ar.joint_count();
    const Vector3d c0 = ar.nominal_model().position(ref);
    std::vector<Vector3d> loop;
    for (int k = 0; k < 5000; ++k) {
      const double t = 2 * 3.141592653589793 * k / 5000;
      loop.push_back(c0 + 0.1 * Vector3d(std::cos(t), std::sin(t), 0));
    }
    for (const char* method : {"geometric", "method1", "residual"}) {
      calib::CalibrateOptions co;
      co.method = method;
      const auto acal = calib::calibrate(ar, am, co);
      const auto ap = std::make_unique<CompensatorParams>(io::make_compensator_params(acal));
      CompensatorWorkspace aw;
      JointVector aq(ar.joint_count());
      int refused = 0;
      const Row r = measure(reps, [&](int i) {
        const auto st = correct(*ap, aw, loop[i % loop.size()], aq);
        refused += st != CorrectionStatus::kOk;
        sink = sink + aq[0];
        return static_cast<double>(aw.last_iterations);
      });
      if (refused) std::fprintf(stderr, "%s %s: %d of %d cycles refused\n", ar.name.c_str(), method, refused, reps);
      const std::string mn = method;
      (mn == "geometric" ? row.geometric : mn == "method1" ? row.method1 : row.residual) = r;
    }
    return row;
  };
  const ArmRow six = arm_rows("ur5e.yaml"), seven = arm_rows("pa10-7c.yaml");
  const double speedup = kdl_warm.t.median / warm.t.median;
  if (json) {
    std::printf(
        "{\"compensator_median_us\":%.4f,\"compensator_p99_us\":%.4f,\"compensator_max_us\":%.4f,"
        "\"compensator_allocations_per_cycle\":%.4f,\"compensator_iterations\":%.3f,"
        "\"compensator_cold_median_us\":%.4f,\"kdl_lma_median_us\":%.4f,\"kdl_lma_p99_us\":%.4f,"
        "\"kdl_lma_allocations_per_solve\":%.4f,\"kdl_lma_cold_median_us\":%.4f,\"speedup_vs_kdl\":%.3f,"
        "\"mlp_median_us\":%.4f,\"mlp_double_median_us\":%.4f,\"mlp_scalar_tanh_median_us\":%.4f,\"fk_median_us\":%.4f,"
        "\"residual_support\":%d,\"residual_median_us\":%.4f,\"residual_p99_us\":%.4f,\"residual_max_us\":%.4f,"
        "\"residual_allocations_per_cycle\":%.4f,\"residual_max_support\":%d,\"residual_max_support_median_us\":%.4f,"
        "\"residual_max_support_p99_us\":%.4f,\"residual_eval_median_us\":%.4f,\"residual_eval_max_support_median_us\":%.4f,"
        "\"residual_float_vs_double_m\":%.3e,\"n6_geometric_median_us\":%.4f,\"n6_geometric_p99_us\":%.4f,"
        "\"n6_residual_median_us\":%.4f,\"n6_residual_p99_us\":%.4f,\"n6_method1_median_us\":%.4f,\"n6_method1_p99_us\":%.4f,"
        "\"n6_allocations_per_cycle\":%.4f,"
        "\"n7_geometric_median_us\":%.4f,\"n7_geometric_p99_us\":%.4f,\"n7_residual_median_us\":%.4f,"
        "\"n7_residual_p99_us\":%.4f,\"n7_allocations_per_cycle\":%.4f,\"wobble_residual_median_us\":%.4f,"
        "\"wobble_residual_p99_us\":%.4f,\"wobble_residual_max_us\":%.4f,\"wobble_residual_allocations_per_cycle\":%.4f,"
        "\"wobble_fk_median_us\":%.4f}\n",
        warm.t.median, warm.t.p99, warm.t.max, warm.allocs_per_call, warm.iterations, cold.t.median,
        kdl_warm.t.median, kdl_warm.t.p99, kdl_warm.allocs_per_call, kdl_cold.t.median, speedup, mlp.t.median,
        mlp_d.t.median, mlp_scalar.t.median, fk.t.median, rparams->residual.support(), res_warm.t.median,
        res_warm.t.p99, res_warm.t.max, res_warm.allocs_per_call, rparams_max->residual.support(),
        res_warm_max.t.median, res_warm_max.t.p99, res_eval.t.median, res_eval_max.t.median, res_float_vs_double,
        six.geometric.t.median, six.geometric.t.p99, six.residual.t.median, six.residual.t.p99,
        six.method1.t.median, six.method1.t.p99,
        std::max({six.geometric.allocs_per_call, six.method1.allocs_per_call, six.residual.allocs_per_call}), seven.geometric.t.median, seven.geometric.t.p99,
        seven.residual.t.median, seven.residual.t.p99, std::max(seven.geometric.allocs_per_call, seven.residual.allocs_per_call),
        wob_warm.t.median, wob_warm.t.p99, wob_warm.t.max, wob_warm.allocs_per_call, wob_fk.t.median);
    return 0;
  }
  std::printf("pa10cal compensator benchmark: Method II calibration of the default twin, Trial 1 circle\n");
  std::printf("(%d-point program at 2 ms; microseconds per call)\n", static_cast<int>(circle.size()));
  std::printf("%-44s %8s %8s %8s %8s %10s\n", "call", "median", "p99", "max", "iter", "alloc/call");
  auto row = [](const char* n, const Row& r) {
    std::printf("%-44s %8.3f %8.3f %8.2f %8.2f %10.3f\n", n, r.t.median, r.t.p99, r.t.max, r.iterations,
                r.allocs_per_call);
  };
  row("(a) compensator: MLP + IK, warm (loop)", warm);
  row("(a) compensator: MLP + IK, cold (reference)", cold);
  row("(b) KDL ChainIkSolverPos_LMA, warm", kdl_warm);
  row("(b) KDL ChainIkSolverPos_LMA, cold", kdl_cold);
  row("(c) MLP 3-100-7 alone (float, vectorised tanh)", mlp);
  row("(c) MLP 3-100-7 alone (double, exp-form tanh)", mlp_d);
  row("(c) MLP 3-100-7 alone (double, std::tanh)", mlp_scalar);
  std::printf("float vs double network output: max difference %.2e rad over the circle\n", mlp_float_vs_double);
  row("(d) FK alone", fk);
  std::printf("speed-up vs KDL LMA (warm medians): %.1fx; KDL failures: %d\n", speedup, kdl_fail);
  char label[96];
  std::snprintf(label, sizeof label, "(e) compensator: residual (%d poses) + IK, warm", rparams->residual.support());
  row(label, res_warm);
  std::snprintf(label, sizeof label, "(e) compensator: residual (%d poses) + IK, warm", rparams_max->residual.support());
  row(label, res_warm_max);
  std::snprintf(label, sizeof label, "(f) residual model alone (%d poses)", rparams->residual.support());
  row(label, res_eval);
  std::snprintf(label, sizeof label, "(f) residual model alone (%d poses)", rparams_max->residual.support());
  row(label, res_eval_max);
  std::printf("float vs double residual model: max difference %.2e m over the circle (%d poses)\n", res_float_vs_double,
              rparams_max->residual.support());
  std::snprintf(label, sizeof label, "(h) compensator: Method I + wobble (8 harmonics) + residual (%d poses) + IK, warm",
                wparams->residual.support());
  row(label, wob_warm);
  row("(h) FK alone, with the wobble", wob_fk);
  std::printf("(g) any arm, side by side: the loop (warm) on each arm's twin, a circle around its reference posture\n");
  for (const ArmRow* a : {&six, &seven}) {
    std::snprintf(label, sizeof label, "(g) N = %d (%s): geometric + IK", a->joints, a->name.c_str());
    row(label, a->geometric);
    std::snprintf(label, sizeof label, "(g) N = %d (%s): Method I (%s compliance) + IK", a->joints, a->name.c_str(),
                  a->name == "UR5e" ? "torque-form" : "segment-form");
    row(label, a->method1);
    std::snprintf(label, sizeof label, "(g) N = %d (%s): residual (200 poses) + IK", a->joints, a->name.c_str());
    row(label, a->residual);
  }
  return 0;
}
