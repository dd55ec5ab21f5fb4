// select-points --candidates: the choice among the postures of a joints file (the floor from a
// calibration's cross-validation, the accuracy criterion, the tool's design).
#include "selection.hpp"
#include "pa10/experiments/experiment.hpp"
#include "pa10/compensator/errors.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

namespace pa10::tools {
using namespace experiments;

/// How the tolerances model the unmodelled error: "correlation length L mm, nugget N", or
/// "independent per pose".
static std::string field_text(const GeometricTolerances& t) {
  if (!(t.unmodelled_length_m > 0)) return "independent per pose";
  return "correlation length " + std::to_string(std::lround(t.unmodelled_length_m * 1e3)) + " mm, nugget " +
         std::to_string(t.unmodelled_nugget).substr(0, 4);
}

/// The unmodelled error per coordinate from a calibration file's cross-validation: the geometric
/// row's CV mean error is the mean of an isotropic error of u per coordinate (predicted_mean_error_m
/// with a perfect model, proportional to u).
static double unmodelled_from_calibration(const io::Calibration& c, const std::string& path) {
  if (!c.fit.cross_validation) {
    throw Error("select-points: --floor-from " + path + ": the file has no cross-validation table (fit.cross_validation); "
                "write it with calibrate --method auto");
  }
  for (const auto& r : c.fit.cross_validation->rows) {
    if (r.method == "geometric" && r.error.empty() && r.mean_mm > 0) return r.mean_mm * 1e-3 / calib::predicted_mean_error_m(0.0, 1.0);
  }
  throw Error("select-points: --floor-from " + path + ": its cross-validation table has no geometric row");
}

int select_from_candidates(const SelectOptions& o_in, const RobotDescription& robot_in, const std::string& robot_path) {
  SelectOptions o = o_in;
  RobotDescription robot = robot_in;
  if (!o.floor_from.empty()) {
    if (!robot.tolerances.present()) {
      throw Error("select-points: --floor-from needs the tolerances of the robot description " + robot_path + " (the prior)");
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
    throw Error("select-points: --criterion accuracy needs the tolerances of the robot description " + robot_path +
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
    const ToolDesign d = tool_design(model, tool, q, o.sigma_pos_mm, o.sigma_rot_mrad);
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
                 q.size(), robot_path.c_str(), u * 1e3, field.c_str(), plan.floor_mean_m * 1e3);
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

}  // namespace pa10::tools
