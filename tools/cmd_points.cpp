// pa10cal oi / select-points / select-experiment.
#include "commands.hpp"
#include "pa10/experiments/experiment.hpp"
#include "pa10/io/calibration_file.hpp"
#include "pa10/io/csv.hpp"
#include "pa10/calib/identification.hpp"
#include "pa10/calib/point_selection.hpp"
#include "pa10/io/robot_io.hpp"
#include "pa10/io/tool_io.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/errors.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <sstream>

namespace pa10::tools {
using namespace experiments;
namespace {

calib::Box parse_box(const std::string& s) {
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



struct Opts {
  std::string robot = shipped_robot("pa10-7c"), joints, targets, frame = "base", candidates, measurements,
              box = "300,700,-100,300,450,750", out = "-", history, twin = shipped_twin(), out_dir = "selection",
              method = "auto", criterion = "auto", work, curve, plot, floor_from, tool;
  double sigma_pos_mm = 0.025, sigma_rot_mrad = 0.17;  ///< --tool: the rows' noise (a T-Mac class tracker)
  int count = 8, generations = 1000, population = 6, max_count = 60, splits = 1;
  double target_accuracy_mm = 0;
  unsigned seed = 1;
};


void write_history(const std::string& path, const calib::SelectionResult& res) {
  if (path.empty()) return;
  io::CsvWriter h(path, {"generation", "evaluations", "best_oi", "mean_oi"});
  for (const auto& x : res.history) h.row({double(x.generation), double(x.evaluations), x.best, x.mean});
}

/// The optimiser --method names; auto: the paper's GA in a box, the GA polished by the exchange
/// among candidates (never worse on the criterion than the GA alone).
std::string optimiser_of(const Opts& o) {
  if (o.method != "auto") return o.method;
  return o.candidates.empty() ? "ga" : "ga-exchange";
}

/// The optimiser --method names, on either problem (`per_axis`: the exchange's grid in a box).
calib::SelectionResult run_optimiser(calib::SelectionProblem& prob, const Opts& o, int per_axis, std::size_t candidates,
                                     const std::string& what = "O1") {
  calib::GaOptions gs;
  gs.points = o.count;
  gs.generations = o.generations;
  gs.population = o.population;
  gs.seed = o.seed;
  gs.progress_label = what;
  const std::string m = optimiser_of(o);
  if (m == "exchange") return calib::select_points_exchange(prob, o.count, per_axis, gs.evaluations(), o.seed);
  if (m == "ga-exchange") {
    return calib::select_points_ga_exchange(prob, gs, calib::polish_budget(o.count, candidates));
  }
  return calib::select_points_ga(prob, gs, {});
}

/// How the tolerances model the unmodelled error: "correlation length L mm, nugget N", or
/// "independent per pose".
std::string field_text(const GeometricTolerances& t) {
  if (!(t.unmodelled_length_m > 0)) return "independent per pose";
  return "correlation length " + std::to_string(std::lround(t.unmodelled_length_m * 1e3)) + " mm, nugget " +
         std::to_string(t.unmodelled_nugget).substr(0, 4);
}

std::string optimiser_name(const Opts& o) {
  const std::string m = optimiser_of(o);
  if (m == "exchange") return "exchange";
  return std::to_string(o.generations) + " GA generations" + (m == "ga-exchange" ? " and the exchange" : "");
}

/// The unmodelled error per coordinate from a calibration file's cross-validation: the geometric
/// row's CV mean error is the mean of an isotropic error of u per coordinate (predicted_mean_error_m
/// with a perfect model, proportional to u).
double unmodelled_from_calibration(const io::Calibration& c, const std::string& path) {
  if (!c.fit.cross_validation) {
    throw Error("select-points: --floor-from " + path + ": the file has no cross-validation table (fit.cross_validation); "
                "write it with calibrate --method auto");
  }
  for (const auto& r : c.fit.cross_validation->rows) {
    if (r.method == "geometric" && r.error.empty() && r.mean_mm > 0) return r.mean_mm * 1e-3 / calib::predicted_mean_error_m(0.0, 1.0);
  }
  throw Error("select-points: --floor-from " + path + ": its cross-validation table has no geometric row");
}

/// The design of a tool at postures q: its stacked whitened Jacobian (every reflector, the probe's
/// orientation), which of the chain's geometric parameters and the tool's it identifies, and
/// every column's name.
struct ToolDesign {
  Eigen::MatrixXd B;
  calib::Identifiability id;
  std::vector<std::string> names;
};
ToolDesign tool_design(const KinematicModel& model, const io::Tool& tool, const std::vector<JointVector>& q, const Opts& o) {
  if (!(o.sigma_pos_mm > 0) || !(o.sigma_rot_mrad > 0)) throw Error("--sigma-pos-mm and --sigma-rot-mrad must be > 0");
  ToolDesign d;
  d.B = calib::design_jacobian(model, tool, calib::design_measurements(model, tool, q), o.sigma_pos_mm * 1e-3, o.sigma_rot_mrad * 1e-3);
  const ChainStructure& cs = model.structure();
  std::vector<int> candidates;
  const ParamMask geo = cs.geometric_mask();
  for (int i = 0; i < cs.size(); ++i) {
    if (geo.test(static_cast<std::size_t>(i))) candidates.push_back(i);
  }
  for (int i = cs.size(); i < cs.size() + tool.size(); ++i) candidates.push_back(i);
  d.id = calib::identifiability_of_columns(d.B, candidates, 1e-3);
  for (const auto& e : cs.parameter_table()) d.names.push_back(e.name);
  for (const auto& n : tool.parameter_names()) d.names.push_back(n);
  return d;
}

int select_from_candidates(const Opts& o_in, const RobotDescription& robot_in) {
  Opts o = o_in;
  RobotDescription robot = robot_in;
  if (!o.floor_from.empty()) {
    if (!robot.tolerances.present()) {
      throw Error("select-points: --floor-from needs the tolerances of the robot description " + o.robot + " (the prior)");
    }
    const io::Calibration c = io::load_calibration(o.floor_from);
    const double u = unmodelled_from_calibration(c, o.floor_from);
    std::fprintf(stderr,
                 "select-points: unmodelled error %.3f mm per coordinate from the geometric cross-validation of %s "
                 "(the description says %.3f mm)\n",
                 u * 1e3, o.floor_from.c_str(), robot.tolerances.unmodelled_m * 1e3);
    robot.tolerances.unmodelled_m = u;
    if (c.fit.unmodelled_field) {
      // Its spatial correlation from the same file (the geometric fit's residual correlogram).
      robot.tolerances.unmodelled_length_m = c.fit.unmodelled_field->length_mm * 1e-3;
      robot.tolerances.unmodelled_nugget = c.fit.unmodelled_field->nugget;
      std::fprintf(stderr, "select-points: the unmodelled error as a smooth field from %s: %s\n", o.floor_from.c_str(),
                   field_text(robot.tolerances).c_str());
    }
  }
  const auto table = io::read_csv(o.candidates);
  const auto q = io::joints_from(table, robot);
  const KinematicModel model = robot.nominal_model();
  const std::string criterion =
      o.criterion == "auto" ? (robot.tolerances.present() && o.tool.empty() ? "accuracy" : "o1") : o.criterion;
  if (criterion == "accuracy" && !robot.tolerances.present()) {
    throw Error("select-points: --criterion accuracy needs the tolerances of the robot description " + o.robot +
                " (docs/robot-description.md)");
  }
  if (o.target_accuracy_mm > 0 && criterion != "accuracy") throw Error("select-points: --target-accuracy-mm needs --criterion accuracy");
  std::unique_ptr<calib::CandidateSetProblem> prob;
  calib::AccuracySelectionProblem* acc = nullptr;
  std::string what;
  if (!o.tool.empty()) {
    // Every reading the tool gives at a posture counts (its reflectors, the probe's orientation).
    if (criterion != "o1") throw Error("select-points: --tool chooses by O1 (--criterion o1); the accuracy criterion is position-only");
    const io::Tool tool = io::load_tool_yaml(o.tool);
    const ToolDesign d = tool_design(model, tool, q, o);
    auto c = std::make_unique<calib::CandidateSelectionProblem>(d.B, q.size(), d.id.identifiable);
    what = "O1 over " + std::to_string(d.id.identifiable.size()) + " parameters, every reading of the tool " + o.tool;
    prob = std::move(c);
  } else if (criterion == "accuracy") {
    const auto work = o.work.empty() ? std::vector<JointVector>{} : io::joints_from(io::read_csv(o.work), robot);
    auto a = std::make_unique<calib::AccuracySelectionProblem>(calib::accuracy_problem(robot, model, q, work));
    acc = a.get();
    prob = std::move(a);
    what = "accuracy criterion (predicted position variance at the " + (o.work.empty() ? std::string("candidate") : o.work) + " poses)";
  } else {
    auto c = std::make_unique<calib::CandidateSelectionProblem>(model, q, std::vector<int>{});
    what = "O1 over " + std::to_string(c->scaling().params.size()) + " parameters";
    prob = std::move(c);
  }
  if (o.target_accuracy_mm > 0) {
    // The plan: predicted mean verification error against k, the smallest k that reaches the target.
    const double u = robot.tolerances.unmodelled_m;
    const auto plan = calib::plan_selection(*acc, u, o.max_count, o.target_accuracy_mm * 1e-3);
    const std::string field = acc->correlated() ? "a smooth field, " + field_text(robot.tolerances) : field_text(robot.tolerances);
    std::fprintf(stderr, "select-points: predicted mean verification error of a geometric calibration from k of %zu candidates\n"
                         "(prior: the tolerances of %s; unmodelled %.3f mm per coordinate, %s; floor %.3f mm)\n   k  predicted mean [mm]\n",
                 q.size(), o.robot.c_str(), u * 1e3, field.c_str(), plan.floor_mean_m * 1e3);
    for (const auto& c : plan.curve) {
      if (c.k <= 20 || c.k % 5 == 0 || c.k == plan.chosen_k) {
        std::fprintf(stderr, "%4d  %.3f%s\n", c.k, c.predicted_mean_m * 1e3, c.k == plan.chosen_k ? "  <- the smallest k that reaches the target" : "");
      }
    }
    if (!o.curve.empty()) write_plan_curve(o.curve, plan.curve, plan.floor_mean_m);
    if (!o.plot.empty()) {
      PlanPlot pp;
      pp.title = "Plan: predicted mean verification error against k (" + std::to_string(q.size()) + " candidates, " +
                 std::filesystem::path(o.candidates).filename().string() + ")";
      pp.curve = plan.curve;
      pp.floor_m = plan.floor_mean_m;
      pp.target_m = o.target_accuracy_mm * 1e-3;
      pp.chosen_k = plan.chosen_k;
      const std::string png = write_plan_plot(pp, o.plot + ".csv", o.plot);
      std::fprintf(stderr, "select-points: plan plot %s\n", png.empty() ? (o.plot + ".csv (gnuplot missing: no PNG)").c_str() : png.c_str());
    }
    if (plan.chosen_k == 0) {
      const double best = plan.curve.empty() ? 0.0 : plan.curve.back().predicted_mean_m;
      std::fprintf(stderr,
                   "select-points: no k up to %d reaches %.3f mm (best %.3f mm at k = %zu); the floor of a geometric calibration "
                   "on this arm is %.3f mm, the error the geometric model cannot explain: %s\n",
                   o.max_count, o.target_accuracy_mm, best * 1e3, plan.curve.size(), plan.floor_mean_m * 1e3,
                   o.target_accuracy_mm * 1e-3 <= plan.floor_mean_m ? "no number of poses removes it (a richer model: calibrate --method auto)"
                                                                  : "allow more poses (--max-count)");
      return 1;
    }
    o.count = plan.chosen_k;
  }
  if (static_cast<std::size_t>(o.count) > q.size()) {
    throw Error("select-points: " + o.candidates + " has " + std::to_string(q.size()) + " postures, fewer than --count " +
                std::to_string(o.count));
  }
  const calib::SelectionResult res = run_optimiser(*prob, o, 0, q.size(), acc ? "1/predicted RMS error [1/m]" : "O1");
  std::vector<std::size_t> rows = prob->distinct(res.codes);
  std::sort(rows.begin(), rows.end());
  char score[160];
  if (acc) {
    std::snprintf(score, sizeof score, "predicted mean verification error %.3f mm", acc->predicted_mean_m(res.codes) * 1e3);
  } else {
    std::snprintf(score, sizeof score, "O1 %.4f", res.oi);
  }
  io::write_rows(o.out, table, rows,
                    "select-points: " + std::to_string(rows.size()) + " of " + std::to_string(q.size()) + " postures of " +
                        o.candidates + ", " + what + ", " + score + ", " + optimiser_of(o) + " seed=" + std::to_string(o.seed));
  write_history(o.history, res);
  std::fprintf(stderr, "select-points: %zu of %zu postures (lines", rows.size(), q.size());
  for (auto r : rows) std::fprintf(stderr, " %d", table.lines[r]);
  std::fprintf(stderr, "), %s (%s, %zu evaluations, %.3f s)\n", score, optimiser_name(o).c_str(), prob->evaluations(), res.seconds);
  if (rows.size() < static_cast<std::size_t>(o.count)) {
    std::fprintf(stderr, "select-points: warning: only %zu distinct postures could be chosen\n", rows.size());
  }
  return 0;
}

}  // namespace

void add_points_commands(CLI::App& app, Action& run) {
  auto o = std::make_shared<Opts>();

  auto* oi = app.add_subcommand(
      "oi", "Observability of a point set: O1 (the paper's OI, Borm & Menq), O2 (inverse condition number), O3 "
            "(minimum singular value), O4 (noise amplification), the singular values of the column-scaled "
            "parameter Jacobian and its effective rank (docs/observability.md).");
  auto oi_robot = robot_option(*oi, o->robot, "Robot description");
  auto* jo = oi->add_option("--joints", o->joints, "Joints CSV (q1_rad..qN_rad)");
  oi->add_option("--targets", o->targets, "Targets CSV (x_mm,y_mm,z_mm), solved by nominal IK")->excludes(jo);
  oi->add_option("--frame", o->frame, "Frame of --targets: base or tracker")
      ->check(CLI::IsMember({"tracker", "base"}))
      ->capture_default_str();
  oi->add_option("--tool", o->tool,
                 "Tool file: count every reading it gives per point (its reflectors, its 6-DoF probe's orientation) and its parameters")
      ->check(CLI::ExistingFile);
  oi->add_option("--sigma-pos-mm", o->sigma_pos_mm, "--tool: position noise per coordinate")->capture_default_str();
  oi->add_option("--sigma-rot-mrad", o->sigma_rot_mrad, "--tool: orientation noise per axis (the rows' weight sigma_pos / sigma_rot)")
      ->capture_default_str();
  oi->callback([o, oi_robot, &run] {
    run = [o, oi_robot] {
      const auto robot = oi_robot->load();
      const KinematicModel model = robot.nominal_model();
      std::vector<JointVector> q;
      if (!o->joints.empty()) {
        q = io::joints_from(io::read_csv(o->joints), robot);
      } else if (!o->targets.empty()) {
        auto t = io::positions_from(io::read_csv(o->targets));
        if (o->frame == "base") t = calib::transform(calib::tracker_from_base(model.parameters()), t);
        const JointLimits lim{robot.lower_limits(), robot.upper_limits()};
        for (const auto& x : t) {
          const auto ik = solve_position_ik(model, lim, x, robot.reference_posture_rad, robot.reference_posture_rad);
          if (ik.status != IkStatus::kConverged) throw Error("oi: a target is unreachable by IK: " + std::string(to_string(ik.status)));
          q.push_back(ik.q_rad);
        }
      } else {
        throw Error("oi: give --joints or --targets");
      }
      if (!o->tool.empty()) {
        // Every reading of the tool: its reflectors' rows and the probe's orientation rows.
        const io::Tool tool = io::load_tool_yaml(o->tool);
        const ToolDesign d = tool_design(model, tool, q, *o);
        const auto sc = calib::column_scaling(d.B, q.size(), d.id.identifiable);
        const auto ind = calib::observability(calib::scaled_columns(d.B, sc), q.size(), 1e-3);
        const std::size_t ncand = d.id.identifiable.size() + d.id.unidentifiable.size();
        std::printf("points %zu, %lld equations (tool %s: %zu reflector(s)%s, position noise %.3f mm, orientation %.3f mrad)\n", q.size(),
                    static_cast<long long>(d.B.rows()), o->tool.c_str(), tool.smr.size() + 1, tool.probe ? " and a 6-DoF probe" : "",
                    o->sigma_pos_mm, o->sigma_rot_mrad);
        std::printf("identifiable parameters %zu of %zu (geometric and the tool's; threshold 1e-3)\n", d.id.identifiable.size(), ncand);
        std::printf("O1 (OI) %.6g\nO2 %.6g\nO3 %.6g\nO4 %.6g\neffective rank %d of %zu\n", ind.O1, ind.O2, ind.O3, ind.O4,
                    ind.effective_rank, d.id.identifiable.size());
        std::printf("not identifiable:");
        for (int i : d.id.unidentifiable) std::printf(" %s", d.names[static_cast<std::size_t>(i)].c_str());
        std::printf("\n");
        return 0;
      }
      const auto id = calib::analyse_identifiability(model, q, model.structure().geometric_mask(), 1e-3);
      const int ngeo = model.structure().geometric_size();
      const auto sc = calib::column_scaling(model, q, id.identifiable);
      const auto ind = calib::observability(model, q, sc, 1e-3);
      std::printf("points %zu, identifiable geometric parameters %zu of %d (threshold 1e-3)\n", q.size(), id.identifiable.size(), ngeo);
      std::printf("O1 (OI) %.6g\nO2 %.6g\nO3 %.6g\nO4 %.6g\neffective rank %d of %zu\n", ind.O1, ind.O2, ind.O3, ind.O4,
                  ind.effective_rank, id.identifiable.size());
      std::printf("singular values (scaled, over the identifiable parameters):");
      for (Eigen::Index i = 0; i < ind.singular_values.size(); ++i) std::printf(" %.4g", ind.singular_values[i]);
      std::printf("\nfull-set singular values (all %d, scaled by column norms):", ngeo);
      for (Eigen::Index i = 0; i < id.singular_values.size(); ++i) std::printf(" %.3g", id.singular_values[i]);
      std::printf("\nnot identifiable:");
      const auto names = model.structure().parameter_table();
      for (int i : id.unidentifiable) std::printf(" %s", names[static_cast<std::size_t>(i)].name.c_str());
      std::printf("\n");
      return 0;
    };
  });

  auto* sp = app.add_subcommand(
      "select-points",
      "Choose measuring points that maximise O1 with the paper's genetic algorithm (k points x 3 coordinates x 8 "
      "bits in a box, population 6, tournament selection, single-point crossover, bit-flip mutation, elitism). "
      "Points the nominal IK cannot reach within the joint limits contribute nothing and the fitness is multiplied "
      "by (reachable/k)^2. Writes the targets CSV (x_mm,y_mm,z_mm in --frame) and optionally the OI history.");
  auto sp_robot = robot_option(*sp, o->robot, "Robot description");
  sp->add_option("--count", o->count, "Number of points k")->check(CLI::Range(1, 1000))->capture_default_str();
  sp->add_option("--box", o->box, "xmin,xmax,ymin,ymax,zmin,zmax [mm] in --frame")->capture_default_str();
  sp->add_option("--frame", o->frame, "Frame of the box and the output: base or tracker")
      ->check(CLI::IsMember({"tracker", "base"}))
      ->capture_default_str();
  sp->add_option("--generations", o->generations, "GA generations")->check(CLI::Range(0, 10000000))->capture_default_str();
  sp->add_option("--population", o->population, "GA population")->check(CLI::Range(2, 100000))->capture_default_str();
  sp->add_option("--seed", o->seed, "Seed")->capture_default_str();
  sp->add_option("--history", o->history, "OI history CSV (generation,evaluations,best_oi,mean_oi)");
  sp->add_option("--out", o->out, "Targets CSV, '-' = stdout (with --candidates: the chosen rows)")->capture_default_str();
  sp->add_option("--candidates", o->candidates,
                 "Choose among these postures instead of a box: a joints CSV (q1_rad..qN_rad, e.g. poses planned "
                 "collision-free, or a campaign already measured); --out gets the chosen rows verbatim");
  sp->add_option("--criterion", o->criterion,
                 "With --candidates: o1 (the paper's observability index), accuracy (the predicted position variance of the "
                 "regularised calibration at the work poses; needs the description's tolerances), auto (accuracy when the "
                 "description has tolerances, else o1)")
      ->check(CLI::IsMember({"auto", "o1", "accuracy"}))
      ->capture_default_str();
  sp->add_option("--tool", o->tool,
                 "With --candidates: every reading the tool gives per posture counts (its reflectors, its 6-DoF probe's "
                 "orientation), and its parameters are estimated (O1 only)")
      ->check(CLI::ExistingFile);
  sp->add_option("--sigma-pos-mm", o->sigma_pos_mm, "--tool: position noise per coordinate")->capture_default_str();
  sp->add_option("--sigma-rot-mrad", o->sigma_rot_mrad, "--tool: orientation noise per axis")->capture_default_str();
  sp->add_option("--work", o->work, "accuracy: the poses where the robot will work (joints CSV; default: the candidates)");
  sp->add_option("--target-accuracy-mm", o->target_accuracy_mm,
                 "accuracy: plan the count: print the predicted mean verification error against k and choose the smallest k "
                 "that reaches this (exit 1 with the reason when none does)")
      ->check(CLI::PositiveNumber);
  sp->add_option("--max-count", o->max_count, "--target-accuracy-mm: the largest k considered")->check(CLI::Range(1, 100000))->capture_default_str();
  sp->add_option("--curve", o->curve, "--target-accuracy-mm: also write the curve (k, predicted_mean_mm, model_rms_mm)");
  sp->add_option("--plot", o->plot, "--target-accuracy-mm: also plot the curve, target, floor and chosen k (PNG, gnuplot)");
  sp->add_option("--floor-from", o->floor_from,
                 "accuracy: the unmodelled error from this calibration file's cross-validation (the geometric CV mean), "
                 "instead of the description's tolerances.unmodelled")
      ->check(CLI::ExistingFile);
  sp->add_option("--method", o->method,
                 "Optimiser: ga (the paper's), exchange (DETMAX-style), ga-exchange (the GA, then the exchange from its best set), "
                 "auto (ga in a box, ga-exchange with --candidates)")
      ->check(CLI::IsMember({"auto", "ga", "exchange", "ga-exchange"}))
      ->capture_default_str();
  sp->callback([o, sp_robot, &run] {
    run = [o, sp_robot] {
      const auto robot = sp_robot->load();
      if (!o->candidates.empty()) return select_from_candidates(*o, robot);
      if (!o->tool.empty()) {
        throw Error("select-points: --tool chooses among --candidates (postures planned or measured); the box search is for one reflector");
      }
      const KinematicModel model = robot.nominal_model();
      const JointLimits lim{robot.lower_limits(), robot.upper_limits()};
      const Eigen::Isometry3d T = o->frame == "base" ? calib::tracker_from_base(model.parameters()) : Eigen::Isometry3d::Identity();
      calib::PointSelectionProblem prob(model, lim, robot.reference_posture_rad, T, parse_box(o->box), {});
      const calib::SelectionResult res = run_optimiser(prob, *o, 9, 0);
      std::vector<Vector3d> pts;
      for (auto c : res.codes) pts.push_back(prob.decode(c));
      io::write_positions(o->out, pts, "select-points: k=" + std::to_string(o->count) + " O1=" + std::to_string(res.oi) +
                                              " seed=" + std::to_string(o->seed) + ", " + o->frame + " frame");
      write_history(o->history, res);
      std::fprintf(stderr, "select-points: O1 %.4f (%s, %zu evaluations, %.3f s)\n", res.oi, optimiser_name(*o).c_str(),
                   prob.evaluations(), res.seconds);
      return 0;
    };
  });

  auto* se = app.add_subcommand(
      "select-experiment",
      "The paper's Fig. 12/13 on the digital twin: for k = 8, 12, 15, O1 and the Trial 1 verification error of "
      "random sets, of the GA at several generations and of the exchange optimiser, with the 100-point grid for "
      "reference; prints the table and the OI-vs-evaluations comparison, writes fig12.png and fig13.png. "
      "With --measurements, the same question on real measurements instead: a seeded third of the poses is held "
      "out, sets are chosen among the others and verified on the held-out poses (docs/observability.md).");
  se->add_option("--twin", o->twin, "Twin file")->capture_default_str();
  auto* mo = se->add_option("--measurements", o->measurements,
                            "Real measurements CSV (q1_rad..qN_rad, x_mm,y_mm,z_mm): choose among them instead of the twin");
  se->add_option("--robot", o->robot, "Robot description (with --measurements)")->needs(mo)->capture_default_str();
  se->add_option("--seed", o->seed, "Seed")->capture_default_str();
  se->add_option("--splits", o->splits,
                 "With --measurements: repeat over this many splits (seeds --seed, --seed + 1, ...; default seed 2022) and "
                 "print the summary over them after each split's table")
      ->needs(mo)
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  se->add_option("--generations", o->generations, "GA generations")->capture_default_str();
  se->add_option("--out-dir", o->out_dir, "Folder for the plots")->capture_default_str();
  se->callback([o, &run] {
    run = [o] {
      if (!o->measurements.empty()) {
        CandidateExperimentOptions co;
        co.robot_path = o->robot;
        co.measurements_path = o->measurements;
        if (o->seed != 1) co.seed = o->seed;
        co.generations = o->generations;
        std::vector<CandidateExperimentResult> splits;
        std::vector<unsigned> seeds;
        for (int s = 0; s < o->splits; ++s) {
          CandidateExperimentOptions cs = co;
          cs.seed = co.seed + static_cast<unsigned>(s);
          if (o->splits > 1) std::fprintf(stderr, "select-experiment: split %d of %d (seed %u)\n", s + 1, o->splits, cs.seed);
          splits.push_back(run_candidate_experiment(cs));
          seeds.push_back(cs.seed);
          if (o->splits > 1) std::printf("Split seed %u\n", cs.seed);
          std::printf("%s", format_candidate_table(splits.back()).c_str());
          std::fflush(stdout);
        }
        if (o->splits > 1) std::printf("\n%s", format_split_summary(splits, seeds).c_str());
        const auto& cr = splits.front();
        const std::string png = write_candidate_fig12(cr, o->out_dir);
        std::printf("plot: %s\n", png.empty() ? (o->out_dir + "/fig12_real.csv (gnuplot missing)").c_str() : png.c_str());
        const std::string plan_png = write_candidate_plan(cr, o->out_dir);
        if (!cr.plan_curve.empty()) {
          std::printf("plot: %s\n", plan_png.empty() ? (o->out_dir + "/plan_real.csv (gnuplot missing)").c_str() : plan_png.c_str());
        }
        return 0;
      }
      SelectionExperimentOptions so;
      so.twin_path = o->twin;
      so.seed = o->seed;
      so.generations = o->generations;
      const auto r = run_selection_experiment(so);
      std::printf("%s", format_selection_table(r).c_str());
      for (int k : so.ks) {
        std::printf("k = %2d: GA O1 %.4f = %.1fx the mean of random sets (%.4f)\n", k,
                    r.find(k, "ga gen " + std::to_string(so.generations)).oi,
                    r.find(k, "ga gen " + std::to_string(so.generations)).oi / r.mean_random_oi(k), r.mean_random_oi(k));
      }
      for (const auto& p : write_fig12_13(r, o->out_dir)) std::printf("plot: %s\n", p.c_str());
      return 0;
    };
  });
}

}  // namespace pa10::tools
