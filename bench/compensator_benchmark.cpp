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

/// What every part of the benchmark shares: the default twin, its grid measured, the Method II
/// calibration, the Trial 1 circle and the postures the loop reaches along it.
struct Setup {
  vcan::TwinConfig cfg;
  RobotDescription robot;
  std::unique_ptr<vcan::DigitalTwin> twin;
  std::vector<io::Measurement> m;
  io::Calibration cal;
  CompensatorParams params;
  std::vector<Vector3d> circle;
  std::vector<JointVector> qs;
  int reps = 100000;
  int nj = 0;
};

Setup make_setup() {
  Setup s;
  // A Method II calibration of the default twin (prepared before anything is timed).
  s.cfg = vcan::load_twin_config(std::string(PA10_SOURCE_DIR) + "/twins/default.yaml");
  s.robot = io::load_robot_yaml(s.cfg.robot_path);
  s.nj = s.robot.joint_count();
  s.twin = std::make_unique<vcan::DigitalTwin>(s.robot, s.cfg);
  const auto T = calib::tracker_from_base(s.robot.nominal_parameters());
  s.m = vcan::measure_teaching_grid(*s.twin, 1);
  calib::CalibrateOptions o;
  o.method = "nn";
  s.cal = calib::calibrate(s.robot, s.m, o);
  s.params = io::make_compensator_params(s.cal);
  // The control loop's targets: the Trial 1 circle, 2 ms apart along a 10 s program
  // (5000 cycles), i.e. ~0.13 mm per cycle.
  s.circle = calib::transform(T, calib::circle_base(Vector3d(0.5, 0.1, 0.6), 0.1, 5000));
  return s;
}

volatile double g_sink = 0;

/// (a), (c), (d): the loop (MLP + IK) warm and cold, the network alone in float and double, FK.
struct NetworkRows {
  Row warm, cold, mlp, mlp_d, mlp_scalar, fk;
  double mlp_float_vs_double = 0;
};
NetworkRows network_rows(Setup& s) {
  NetworkRows n;
  CompensatorWorkspace w;
  JointVector q(s.nj);
  const auto& params = s.params;
  const auto& circle = s.circle;
  n.warm = measure(s.reps, [&](int i) {
    const auto st = correct(params, w, circle[i % circle.size()], q);
    g_sink = g_sink + q[0] + static_cast<double>(st);
    return static_cast<double>(w.last_iterations);
  });
  n.cold = measure(s.reps / 10, [&](int i) {
    w.reset();
    const auto st = correct(params, w, circle[(i * 37) % circle.size()], q);
    g_sink = g_sink + q[0] + static_cast<double>(st);
    return static_cast<double>(w.last_iterations);
  });
  n.mlp = measure(s.reps, [&](int i) {
    g_sink = g_sink + params.net_position.evaluate(circle[i % circle.size()])[0];
    return 0.0;
  });
  Mlp<3, double> mlp_double;
  {
    const auto& nw = *s.cal.network;
    mlp_double.set(nw.W1, nw.b1, nw.W2, nw.b2, nw.in_mean, nw.in_scale, nw.out_mean, nw.out_scale);
  }
  n.mlp_d = measure(s.reps, [&](int i) {
    g_sink = g_sink + mlp_double.evaluate(circle[i % circle.size()])[0];
    return 0.0;
  });
  n.mlp_scalar = measure(s.reps, [&](int i) {
    g_sink = g_sink + mlp_double.evaluate_scalar(circle[i % circle.size()])[0];
    return 0.0;
  });
  for (const auto& c : circle) {
    n.mlp_float_vs_double = std::max(n.mlp_float_vs_double, (params.net_position.evaluate(c) - mlp_double.evaluate_scalar(c)).cwiseAbs().maxCoeff());
  }
  s.qs.assign(circle.size(), JointVector::Zero(s.nj));
  {
    CompensatorWorkspace w2;
    for (std::size_t i = 0; i < circle.size(); ++i) correct(params, w2, circle[i], s.qs[i]);
  }
  n.fk = measure(s.reps, [&](int i) {
    g_sink = g_sink + params.model.position(s.qs[i % s.qs.size()])[0];
    return 0.0;
  });
  return n;
}

/// (b) KDL LMA on the same calibrated chain, position-only weights, same tolerance (1e-9 m).
struct KdlRows {
  Row warm, cold;
  int failures = 0;
};
KdlRows kdl_rows(const Setup& s) {
  KdlRows k;
  const auto& params = s.params;
  const auto& circle = s.circle;
  const KDL::Chain chain = kdl_chain(params.model);
  Eigen::Matrix<double, 6, 1> L;
  L << 1, 1, 1, 0, 0, 0;
  // Same tolerance as the compensator IK (params.settings.ik.tolerance_m).
  KDL::ChainIkSolverPos_LMA lma(chain, L, params.settings.ik.tolerance_m, 500, 1e-15);
  KDL::JntArray seed(s.nj), out(s.nj);
  auto frame = [&](const Vector3d& p) { return KDL::Frame(KDL::Vector(p.x(), p.y(), p.z())); };
  // Warm: seeded with the calibrated-model solution of the previous cycle (the compensator's
  // warm start is the calibrated IK solution too; KDL gets no network, so it does less work).
  std::vector<KDL::JntArray> prev_cal(circle.size(), KDL::JntArray(s.nj));
  {
    CompensatorParams nonet = params;
    nonet.input = NetworkInput::kNone;
    CompensatorWorkspace w3;
    JointVector qq(s.nj);
    for (std::size_t i = 0; i < circle.size(); ++i) {
      correct(nonet, w3, circle[(i + circle.size() - 1) % circle.size()], qq);
      for (int j = 0; j < s.nj; ++j) prev_cal[i](j) = qq[j];
    }
  }
  k.warm = measure(s.reps / 5, [&](int i) {
    const std::size_t c = i % circle.size();
    const int rc = lma.CartToJnt(prev_cal[c], frame(circle[c]), out);
    k.failures += rc < 0;
    g_sink = g_sink + out(0);
    return static_cast<double>(lma.lastNrOfIter);
  });
  for (int j = 0; j < s.nj; ++j) seed(j) = params.reference[j];
  k.cold = measure(s.reps / 20, [&](int i) {
    const int rc = lma.CartToJnt(seed, frame(circle[(i * 37) % circle.size()]), out);
    k.failures += rc < 0;
    g_sink = g_sink + out(0);
    return static_cast<double>(lma.lastNrOfIter);
  });
  return k;
}

/// The loop (warm) with the calibration `pr` along the circle.
Row loop_row(const Setup& s, const CompensatorParams& pr) {
  CompensatorWorkspace wr;
  JointVector qr(s.nj);
  return measure(s.reps, [&](int i) {
    const auto st = correct(pr, wr, s.circle[i % s.circle.size()], qr);
    g_sink = g_sink + qr[0] + static_cast<double>(st);
    return static_cast<double>(wr.last_iterations);
  });
}

/// The float kernel against a double evaluation of the same mean, over the circle's postures.
double residual_float_vs_double(const Setup& s, const io::ResidualModel& rm, const CompensatorParams& p) {
  double worst = 0;
  const KinematicModel& km = p.model;
  const Eigen::Index n = rm.support_q.rows(), d = rm.inverse_length.size();
  Eigen::MatrixXd Zs(n, d);
  Eigen::VectorXd f(d);
  for (Eigen::Index i = 0; i < n; ++i) {
    const JointVector qi = rm.support_q.row(i).transpose();
    rm.inputs.features(qi, km.position(qi), f);
    Zs.row(i) = f.cwiseProduct(rm.inverse_length).transpose();
  }
  for (const auto& qq : s.qs) {
    rm.inputs.features(qq, km.position(qq), f);
    const Eigen::RowVectorXd z = f.cwiseProduct(rm.inverse_length).transpose();
    const Eigen::VectorXd k = (-0.5 * (Zs.rowwise() - z).rowwise().squaredNorm().array()).exp().matrix();
    const Vector3d exact = rm.alpha.transpose() * k;
    worst = std::max(worst, (exact - p.residual.evaluate(qq, km.position(qq))).norm());
  }
  return worst;
}

/// (e), (f) The residual model (issue 12): a residual calibration of the same twin on the 100 grid
/// poses, and one at the compile-time maximum of support poses (kResidualMaxSupport: the grid
/// measured repeatedly with other noise seeds and small posture offsets), each in the loop.
struct ResidualRows {
  Row warm, warm_max, eval, eval_max;
  int support = 0, support_max = 0;
  double float_vs_double = 0;
};
ResidualRows residual_rows(const Setup& s) {
  ResidualRows r;
  calib::CalibrateOptions ro;
  ro.method = "residual";
  const auto rcal = calib::calibrate(s.robot, s.m, ro);
  const auto rparams = std::make_unique<CompensatorParams>(io::make_compensator_params(rcal));
  std::vector<io::Measurement> many;
  {
    std::mt19937_64 rng(5);
    std::normal_distribution<double> n(0.0, 0.05);
    for (int k = 0; static_cast<int>(many.size()) < kResidualMaxSupport; ++k) {
      for (const auto& x : s.m) {
        if (static_cast<int>(many.size()) == kResidualMaxSupport) break;
        JointVector q = x.q_rad;
        if (k > 0) {
          for (int j = 0; j < s.nj; ++j) q[j] += n(rng);
        }
        many.push_back({q, s.twin->measure(q, rng), 0});
      }
    }
  }
  const auto rcal_max = calib::calibrate(s.robot, many, ro);
  const auto rparams_max = std::make_unique<CompensatorParams>(io::make_compensator_params(rcal_max));
  r.warm = loop_row(s, *rparams);
  r.warm_max = loop_row(s, *rparams_max);
  auto eval_row = [&](const CompensatorParams& pr) {
    return measure(s.reps, [&](int i) {
      const JointVector& qq = s.qs[i % s.qs.size()];
      g_sink = g_sink + pr.residual.evaluate(qq, pr.model.position(qq))[0];
      return 0.0;
    });
  };
  r.float_vs_double = residual_float_vs_double(s, *rcal_max.residual, *rparams_max);
  r.eval = eval_row(*rparams);
  r.eval_max = eval_row(*rparams_max);
  r.support = rparams->residual.support();
  r.support_max = rparams_max->residual.support();
  return r;
}

/// (h) Wobble + residual (issue 22): the same twin with joint 1's axis wobbling (order 2), the
/// grid postures measured on it, calibrated by Method I with wobble orders 1:4, 2:2, 4:2 (8
/// harmonics, 96 wobble parameters) and the residual model of what it leaves, in the loop.
struct WobbleRows {
  Row warm, fk;
  int support = 0;
};
WobbleRows wobble_rows(const Setup& s) {
  vcan::TwinConfig wcfg = s.cfg;
  wcfg.wobble.push_back({0, 2, 0.1e-3, 0.2e-3});
  const vcan::DigitalTwin wtwin(s.robot, wcfg);
  std::vector<io::Measurement> wm;
  {
    std::mt19937_64 rng(9);
    for (const auto& x : s.m) wm.push_back({x.q_rad, wtwin.measure(x.q_rad, rng), 0});
  }
  calib::CalibrateOptions wo;
  wo.method = "method1_residual";
  wo.wobble = "1:4,2:2,4:2";
  const auto wcal = calib::calibrate(s.robot, wm, wo);
  const auto wparams = std::make_unique<CompensatorParams>(io::make_compensator_params(wcal));
  WobbleRows w;
  w.warm = loop_row(s, *wparams);
  w.fk = measure(s.reps, [&](int i) {
    g_sink = g_sink + wparams->model.position(s.qs[i % s.qs.size()])[0];
    return 0.0;
  });
  w.support = wparams->residual.support();
  return w;
}

/// (g) Any arm: the same loop for a 6-axis (UR5e) and the 7-axis PA10, side by side. Each arm's
/// twin (default deviations) measured at 200 postures around its reference posture, a residual
/// calibration, and a 10 s circle (r = 0.1 m) around the reference posture's tip.
struct ArmRow {
  std::string name;
  int joints = 0;
  Row geometric, method1, residual;
};
ArmRow arm_rows(const std::string& file, int reps) {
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
      g_sink = g_sink + aq[0];
      return static_cast<double>(aw.last_iterations);
    });
    if (refused) std::fprintf(stderr, "%s %s: %d of %d cycles refused\n", ar.name.c_str(), method, refused, reps);
    const std::string mn = method;
    (mn == "geometric" ? row.geometric : mn == "method1" ? row.method1 : row.residual) = r;
  }
  return row;
}

struct Results {
  NetworkRows net;
  KdlRows kdl;
  ResidualRows res;
  WobbleRows wob;
  ArmRow six, seven;
};

void print_json(const Results& x) {
  const NetworkRows& n = x.net;
  const KdlRows& k = x.kdl;
  const ResidualRows& r = x.res;
  const ArmRow &six = x.six, &seven = x.seven;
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
      n.warm.t.median, n.warm.t.p99, n.warm.t.max, n.warm.allocs_per_call, n.warm.iterations, n.cold.t.median, k.warm.t.median,
      k.warm.t.p99, k.warm.allocs_per_call, k.cold.t.median, k.warm.t.median / n.warm.t.median, n.mlp.t.median, n.mlp_d.t.median,
      n.mlp_scalar.t.median, n.fk.t.median, r.support, r.warm.t.median, r.warm.t.p99, r.warm.t.max, r.warm.allocs_per_call,
      r.support_max, r.warm_max.t.median, r.warm_max.t.p99, r.eval.t.median, r.eval_max.t.median, r.float_vs_double,
      six.geometric.t.median, six.geometric.t.p99, six.residual.t.median, six.residual.t.p99, six.method1.t.median, six.method1.t.p99,
      std::max({six.geometric.allocs_per_call, six.method1.allocs_per_call, six.residual.allocs_per_call}), seven.geometric.t.median,
      seven.geometric.t.p99, seven.residual.t.median, seven.residual.t.p99,
      std::max(seven.geometric.allocs_per_call, seven.residual.allocs_per_call), x.wob.warm.t.median, x.wob.warm.t.p99,
      x.wob.warm.t.max, x.wob.warm.allocs_per_call, x.wob.fk.t.median);
}

void row(const char* n, const Row& r) {
  std::printf("%-44s %8.3f %8.3f %8.2f %8.2f %10.3f\n", n, r.t.median, r.t.p99, r.t.max, r.iterations, r.allocs_per_call);
}

void print_table(const Results& x, std::size_t circle_points) {
  const NetworkRows& n = x.net;
  std::printf("pa10cal compensator benchmark: Method II calibration of the default twin, Trial 1 circle\n");
  std::printf("(%d-point program at 2 ms; microseconds per call)\n", static_cast<int>(circle_points));
  std::printf("%-44s %8s %8s %8s %8s %10s\n", "call", "median", "p99", "max", "iter", "alloc/call");
  row("(a) compensator: MLP + IK, warm (loop)", n.warm);
  row("(a) compensator: MLP + IK, cold (reference)", n.cold);
  row("(b) KDL ChainIkSolverPos_LMA, warm", x.kdl.warm);
  row("(b) KDL ChainIkSolverPos_LMA, cold", x.kdl.cold);
  row("(c) MLP 3-100-7 alone (float, vectorised tanh)", n.mlp);
  row("(c) MLP 3-100-7 alone (double, exp-form tanh)", n.mlp_d);
  row("(c) MLP 3-100-7 alone (double, std::tanh)", n.mlp_scalar);
  std::printf("float vs double network output: max difference %.2e rad over the circle\n", n.mlp_float_vs_double);
  row("(d) FK alone", n.fk);
  std::printf("speed-up vs KDL LMA (warm medians): %.1fx; KDL failures: %d\n", x.kdl.warm.t.median / n.warm.t.median, x.kdl.failures);
  char label[96];
  const ResidualRows& r = x.res;
  std::snprintf(label, sizeof label, "(e) compensator: residual (%d poses) + IK, warm", r.support);
  row(label, r.warm);
  std::snprintf(label, sizeof label, "(e) compensator: residual (%d poses) + IK, warm", r.support_max);
  row(label, r.warm_max);
  std::snprintf(label, sizeof label, "(f) residual model alone (%d poses)", r.support);
  row(label, r.eval);
  std::snprintf(label, sizeof label, "(f) residual model alone (%d poses)", r.support_max);
  row(label, r.eval_max);
  std::printf("float vs double residual model: max difference %.2e m over the circle (%d poses)\n", r.float_vs_double, r.support_max);
  std::snprintf(label, sizeof label, "(h) compensator: Method I + wobble (8 harmonics) + residual (%d poses) + IK, warm", x.wob.support);
  row(label, x.wob.warm);
  row("(h) FK alone, with the wobble", x.wob.fk);
  std::printf("(g) any arm, side by side: the loop (warm) on each arm's twin, a circle around its reference posture\n");
  for (const ArmRow* a : {&x.six, &x.seven}) {
    std::snprintf(label, sizeof label, "(g) N = %d (%s): geometric + IK", a->joints, a->name.c_str());
    row(label, a->geometric);
    std::snprintf(label, sizeof label, "(g) N = %d (%s): Method I (%s compliance) + IK", a->joints, a->name.c_str(),
                  a->name == "UR5e" ? "torque-form" : "segment-form");
    row(label, a->method1);
    std::snprintf(label, sizeof label, "(g) N = %d (%s): residual (200 poses) + IK", a->joints, a->name.c_str());
    row(label, a->residual);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const bool json = argc > 1 && std::strcmp(argv[1], "--json") == 0;
  Setup s = make_setup();
  Results x;
  x.net = network_rows(s);
  x.kdl = kdl_rows(s);
  x.res = residual_rows(s);
  x.wob = wobble_rows(s);
  x.six = arm_rows("ur5e.yaml", s.reps);
  x.seven = arm_rows("pa10-7c.yaml", s.reps);
  if (json) {
    print_json(x);
  } else {
    print_table(x, s.circle.size());
  }
  return 0;
}
