// pa10cal select-points: measuring points that maximise the observability (or the predicted
// accuracy), in a box or among candidate postures.
#include "selection.hpp"
#include "pa10/calib/workspace.hpp"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <sstream>

namespace pa10::tools {
namespace {

/// --box "xmin,xmax,ymin,ymax,zmin,zmax" (mm); empty: the arm's working box (the description's
/// `workspace`, else its reach), given in the base frame, as the box around it in `frame`.
calib::Box parse_box(const std::string& s, const RobotDescription& robot, Frame frame) {
  if (s.empty()) {
    const RobotDescription::Box w = calib::working_box(robot);
    if (frame == Frame::kBase) return {w.lo_m, w.hi_m};
    calib::Box b{Vector3d::Constant(1e300), Vector3d::Constant(-1e300)};
    for (int c = 0; c < 8; ++c) {
      const Vector3d corner((c & 1) ? w.hi_m.x() : w.lo_m.x(), (c & 2) ? w.hi_m.y() : w.lo_m.y(), (c & 4) ? w.hi_m.z() : w.lo_m.z());
      const Vector3d t = in_tracker_frame(robot, {corner}, Frame::kBase).front();
      b.lo_m = b.lo_m.cwiseMin(t);
      b.hi_m = b.hi_m.cwiseMax(t);
    }
    return b;
  }
  std::stringstream ss(s);
  std::string item;
  std::vector<double> v;
  while (std::getline(ss, item, ',')) {
    try {
      v.push_back(std::stod(item) * 1e-3);
    } catch (const std::exception&) {
      throw Error("--box: not a number: '" + item + "'");
    }
  }
  if (v.size() != 6) throw Error("--box: expected xmin,xmax,ymin,ymax,zmin,zmax in mm");
  calib::Box b{Vector3d(v[0], v[2], v[4]), Vector3d(v[1], v[3], v[5])};
  if ((b.lo_m.array() >= b.hi_m.array()).any()) throw Error("--box: each min must be < its max");
  return b;
}

void add_options(CLI::App& sp, SelectOptions& o) {
  sp.add_option("--count", o.count, "Number of points k")->check(CLI::Range(1, 1000))->capture_default_str();
  sp.add_option("--box", o.box, "xmin,xmax,ymin,ymax,zmin,zmax [mm] in --frame (default: the arm's working box)");
  add_frame_option(sp, o.frame, "Frame of the box and the output");
  sp.add_option("--generations", o.generations, "GA generations")->check(CLI::Range(0, 10000000))->capture_default_str();
  sp.add_option("--population", o.population, "GA population")->check(CLI::Range(2, 100000))->capture_default_str();
  sp.add_option("--seed", o.seed, "Seed")->capture_default_str();
  sp.add_option("--history", o.history, "OI history CSV (generation,evaluations,best_oi,mean_oi)");
  sp.add_option("--out", o.out, "Targets CSV, '-' = stdout (with --candidates: the chosen rows)")->capture_default_str();
  sp.add_option("--candidates", o.candidates,
                "Choose among these postures instead of a box: a joints CSV (q1_rad..qN_rad, e.g. poses planned "
                "collision-free, or a campaign already measured); --out gets the chosen rows verbatim");
  sp.add_option("--criterion", o.criterion,
                "With --candidates: o1 (the paper's observability index), accuracy (the predicted position variance of the "
                "regularised calibration at the work poses; needs the description's tolerances), auto (accuracy when the "
                "description has tolerances, else o1)")
      ->check(CLI::IsMember({"auto", "o1", "accuracy"}))
      ->capture_default_str();
  sp.add_option("--tool", o.tool,
                "With --candidates: every reading the tool gives per posture counts (its reflectors, its 6-DoF probe's "
                "orientation), and its parameters are estimated (O1 only)")
      ->check(CLI::ExistingFile);
  sp.add_option("--sigma-pos-mm", o.sigma_pos_mm, "--tool: position noise per coordinate")->capture_default_str();
  sp.add_option("--sigma-rot-mrad", o.sigma_rot_mrad, "--tool: orientation noise per axis")->capture_default_str();
  sp.add_option("--work", o.work, "accuracy: the poses where the robot will work (joints CSV; default: the candidates)");
  sp.add_option("--target-accuracy-mm", o.target_accuracy_mm,
                "accuracy: plan the count: print the predicted mean verification error against k and choose the smallest k "
                "that reaches this (exit 1 with the reason when none does)")
      ->check(CLI::PositiveNumber);
  sp.add_option("--max-count", o.max_count, "--target-accuracy-mm: the largest k considered")->check(CLI::Range(1, 100000))->capture_default_str();
  sp.add_option("--curve", o.curve, "--target-accuracy-mm: also write the curve (k, predicted_mean_mm, model_rms_mm)");
  sp.add_option("--plot", o.plot, "--target-accuracy-mm: also plot the curve, target, floor and chosen k (PNG, gnuplot)");
  sp.add_option("--floor-from", o.floor_from,
                "accuracy: the unmodelled error from this calibration file's cross-validation (the geometric CV mean), "
                "instead of the description's tolerances.unmodelled")
      ->check(CLI::ExistingFile);
  sp.add_option("--optimiser", o.optimiser,
                "ga (the paper's), exchange (DETMAX-style), ga-exchange (the GA, then the exchange from its best set), "
                "auto (ga in a box, ga-exchange with --candidates)")
      ->check(CLI::IsMember({"auto", "ga", "exchange", "ga-exchange"}))
      ->capture_default_str();
}
}  // namespace

CLI::App* add_select_points(CLI::App& app, Action& run) {
  auto o = std::make_shared<SelectOptions>();
  auto* sp = app.add_subcommand(
      "select-points",
      "Choose measuring points that maximise O1 with the paper's genetic algorithm (k points x 3 coordinates x 8 "
      "bits in a box, population 6, tournament selection, single-point crossover, bit-flip mutation, elitism). "
      "Points the nominal IK cannot reach within the joint limits contribute nothing and the fitness is multiplied "
      "by (reachable/k)^2. Writes the targets CSV (x_mm,y_mm,z_mm in --frame) and optionally the OI history.");
  auto robot = robot_option(*sp, "Robot description");
  add_options(*sp, *o);
  sp->callback([o, robot, &run] {
    run = [o, robot] {
      const auto r = robot->load();
      if (!o->candidates.empty()) return select_from_candidates(*o, r, robot->path);
      if (!o->tool.empty()) {
        throw Error("select-points: --tool chooses among --candidates (postures planned or measured); the box search is for one reflector");
      }
      const KinematicModel model = r.nominal_model();
      const JointLimits lim{r.lower_limits(), r.upper_limits()};
      const Eigen::Isometry3d T = o->frame == Frame::kBase ? calib::tracker_from_base(model.parameters()) : Eigen::Isometry3d::Identity();
      calib::PointSelectionProblem prob(model, lim, r.reference_posture_rad, T, parse_box(o->box, r, o->frame), {});
      const calib::SelectionResult res = run_optimiser(prob, *o, 9, 0);
      std::vector<Vector3d> pts;
      for (auto c : res.codes) pts.push_back(prob.decode(c));
      io::write_positions(o->out, pts, "select-points: k=" + std::to_string(o->count) + " O1=" + std::to_string(res.oi) +
                                           " seed=" + std::to_string(o->seed) + ", " + (o->frame == Frame::kBase ? "base" : "tracker") + " frame");
      write_history(o->history, res);
      std::fprintf(stderr, "select-points: O1 %.4f (%s, %zu evaluations, %.3f s)\n", res.oi, optimiser_name(*o).c_str(), prob.evaluations(),
                   res.seconds);
      return 0;
    };
  });
  return sp;
}

}  // namespace pa10::tools
