// pa10cal simulate / calibrate / predict / correct / export-header / experiment.
#include "commands.hpp"
#include "pa10/calib/outliers.hpp"
#include "pa10/experiments/experiment.hpp"
#include "pa10/experiments/report.hpp"
#include "pa10/experiments/robustness.hpp"
#include "pa10/io/csv.hpp"
#include "pa10/calib/pipeline.hpp"
#include "pa10/io/robot_io.hpp"
#include "pa10/calib/urdf.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/vcan/twin.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>

namespace pa10::tools {
using namespace experiments;
namespace {
/// `text` to `path` ('-': stdout); a failed write names the file.
void write_text(const std::string& path, const std::string& text) {
  if (path == "-") {
    std::fputs(text.c_str(), stdout);
    return;
  }
  std::ofstream f(path);
  f << text;
  if (!f) throw FileError(path, 0, "", "cannot write");
}
/// The calibration's time column ("" if it models no time) and, where table `t` has it, each
/// row's time (NaN: at the reference time). A value that is not a number is an error naming it.
std::vector<double> row_times(const io::Calibration& c, const io::CsvTable& t) {
  std::string col = c.drift.active() ? c.drift.time_column : "";
  if (col.empty() && c.temporal_residual) col = c.temporal_residual->time_column;
  std::vector<double> out(t.size(), std::nan(""));
  if (col.empty() || !t.has_column(col)) return out;
  const int k = t.column(col);
  for (std::size_t r = 0; r < t.size(); ++r) out[r] = t.number(r, k);
  return out;
}

/// The drift the calibration found, against time: one line per session or knot (mm, mrad, ppm).
void print_drift(const io::Drift& d, const std::vector<io::Measurement>& m) {
  if (!d.active()) {
    std::printf("drift: none (one rigid registration)\n");
    return;
  }
  const calib::DriftExtent e = calib::drift_extent(d, m);
  std::printf("drift: %s, %s; against the reference time (%s %.6g): up to %.3f mm (RMS %.3f mm) at the centre, %.3f mrad, %.1f ppm\n",
              io::to_string(d.kind).c_str(), d.source.c_str(), d.time_column.c_str(), d.reference_time, e.max_translation_m * 1e3,
              e.rms_translation_m * 1e3, e.max_rotation_rad * 1e3, e.max_scale * 1e6);
  std::printf("  %-22s %9s %9s %9s %9s %9s %9s %9s %9s\n", d.kind == io::Drift::Kind::kSessions ? "session from" : "knot at", "dx_mm", "dy_mm", "dz_mm", "+-mm",
              "w_mrad", "+-mrad", "s_ppm", "+-ppm");
  for (std::size_t k = 0; k < d.values.size(); ++k) {
    const io::DriftVector& v = d.values[k];
    const io::DriftVector sd = k < d.stds.size() ? d.stds[k] : io::DriftVector::Zero();
    char when[40];
    if (d.kind == io::Drift::Kind::kSessions) {
      if (k == 0) std::snprintf(when, sizeof when, "start");
      else std::snprintf(when, sizeof when, "%s %.6g", d.time_column.c_str(), d.times[k - 1]);
    } else {
      std::snprintf(when, sizeof when, "%s %.6g", d.time_column.c_str(), d.times[k]);
    }
    std::printf("  %-22s %9.4f %9.4f %9.4f %9.4f %9.4f %9.4f %9.2f %9.2f%s\n", when, v[0] * 1e3, v[1] * 1e3, v[2] * 1e3, sd.head<3>().norm() * 1e3,
                v.segment<3>(3).norm() * 1e3, sd.segment<3>(3).norm() * 1e3, v[6] * 1e6, sd[6] * 1e6, k + 1 == d.values.size() ? "  (reference)" : "");
  }
}

}  // namespace

void add_calib_commands(CLI::App& app, Action& run) {
  struct Opts {
    std::string twin = shipped_twin(), robot = shipped_robot("pa10-7c"), joints, measurements, out = "-",
                method = "auto", input = "position", calibration, targets, out_dir = "experiment";
    unsigned seed = 1, cv_seed = 1, twin_seed = 0;
    int cv_folds = 5;
    std::string loss = "tip";
    std::string fit_loss = "huber", prior = "auto", outliers, drift = "none", wobble = "description";
    int residual_support = kResidualMaxSupport;
    bool no_drift_scale = false;
    std::vector<std::string> cv_methods;
  };
  auto o = std::make_shared<Opts>();

  auto* sim = app.add_subcommand("simulate",
                                 "Measure joint configurations on the digital twin: joints CSV -> measurements CSV "
                                 "(q1_rad..qN_rad,x_mm,y_mm,z_mm; reflector in the tracker frame, with tracker noise).");
  sim->add_option("--twin", o->twin, "Twin file (YAML, docs/digital-twin.md)")->capture_default_str();
  sim->add_option("--joints", o->joints, "Joints CSV")->required();
  sim->add_option("--out", o->out, "Measurements CSV, '-' = stdout")->capture_default_str();
  sim->add_option("--seed", o->seed, "Seed of the tracker noise")->capture_default_str();
  sim->callback([o, &run] {
    run = [o] {
      const auto cfg = vcan::load_twin_config(o->twin);
      const auto robot = io::load_robot_yaml(cfg.robot_path);
      const vcan::DigitalTwin twin(robot, cfg);
      std::mt19937_64 rng(o->seed);
      std::vector<io::Measurement> m;
      for (const auto& q : io::joints_from(io::read_csv(o->joints), robot)) m.push_back({q, twin.measure(q, rng), 0});
      io::write_measurements(o->out, m, "simulated on twin " + o->twin + ", noise seed " + std::to_string(o->seed));
      return 0;
    };
  });

  auto* cal = app.add_subcommand(
      "calibrate",
      "Identify the model from measurements: registration (Umeyama), then Levenberg-Marquardt on the "
      "geometric parameters of the robot's chain (geometric; the PA10: 37), plus its non-geometric ones (method1: transmission "
      "sinusoids and compliance; the PA10: 31 more), plus the Method II "
      "network (nn), or plus a residual model (Gaussian process in joint space, residual). The default, auto, "
      "cross-validates every method inside the measurements, prints the table and ships the best only where it "
      "beats geometric by more than the paired standard error (docs/calibration.md). Unidentifiable parameters "
      "are found by SVD/QR, fixed at nominal and reported. Writes the calibration JSON (docs/calibration-file.md); "
      "writes nothing if the fit fails.");
  auto robot_src = std::make_shared<RobotSource>();
  robot_src->path = o->robot;
  add_robot_options(*cal, *robot_src, "Robot description");
  cal->add_option("--measurements", o->measurements, "Measurements CSV")->required();
  const auto& methods = calib::calibration_methods();
  std::vector<std::string> with_auto{"auto"};
  with_auto.insert(with_auto.end(), methods.begin(), methods.end());
  std::string names = "auto";
  for (const auto& m : methods) names += " | " + m;
  cal->add_option("--method", o->method, names)->check(CLI::IsMember(with_auto))->capture_default_str();
  cal->add_option("--cv-folds", o->cv_folds, "auto: folds of the cross-validation")
      ->check(CLI::Range(2, 100))
      ->capture_default_str();
  cal->add_option("--cv-seed", o->cv_seed, "auto: seed of the fold assignment")->capture_default_str();
  cal->add_option("--cv-methods", o->cv_methods, "auto: the candidates (default: all; geometric must be among them)")
      ->delimiter(',')
      ->check(CLI::IsMember(methods));
  cal->add_option("--network-loss", o->loss,
                  "nn: tip (position-space loss through the model's Jacobian) | joint (standardised joint corrections, "
                  "the original formulation)")
      ->check(CLI::IsMember({"tip", "joint"}))
      ->capture_default_str();
  cal->add_option("--residual-support", o->residual_support,
                  "residual: support poses the loop evaluates (more fitted poses: inducing poses); at most this "
                  "build's PA10_RESIDUAL_MAX_SUPPORT")
      ->check(CLI::Range(1, kResidualMaxSupport))
      ->capture_default_str();
  cal->add_option("--network-input", o->input,
                  "nn: position (the paper's; postures must be a function of the position) | joints")
      ->check(CLI::IsMember({"position", "joints"}))
      ->capture_default_str();
  cal->add_option("--seed", o->seed, "Seed of the network's split and initialisation")->capture_default_str();
  cal->add_option("--loss", o->fit_loss,
                  "The loss of every fit, per measurement, its scale from the data (MAD): squared (plain least squares) | huber | "
                  "cauchy (docs/calibration.md, \"Weights and robust loss\")")
      ->check(CLI::IsMember({"squared", "huber", "cauchy"}))
      ->capture_default_str();
  cal->add_option("--prior", o->prior,
                  "The noise level against the description's tolerances: description (its `unmodelled`, fixed) | auto (from the "
                  "data: the unregularised fit's residual, then the evidence maximum over the noise and the tolerances' scale; the "
                  "description's value the first guess) | off (no prior)")
      ->check(CLI::IsMember({"auto", "description", "off"}))
      ->capture_default_str();
  cal->add_option("--drift", o->drift,
                  "The campaign's drift (the registration over time, docs/calibration.md \"Drift\"): none (a rigid registration; the "
                  "file's pose_id or t_s still an input of residual_time) | off (no time used: the model for new poses) | sessions (the "
                  "file's session column, else change points) | spline | spline:K (K intervals) | auto (none, sessions or a spline, "
                  "whichever the geometric model's cross-validation prefers)")
      ->capture_default_str();
  cal->add_flag("--no-drift-scale", o->no_drift_scale, "The drift without the tracker's scale (rigid only)");
  cal->add_option("--wobble", o->wobble,
                  "The joints' axis wobble, a Fourier series of each joint's angle fitted by method1 and method1_residual "
                  "(docs/calibration.md \"Joint wobble\"): description (the robot's `wobble:` orders) | off | a list JOINT:ORDER "
                  "such as S:4,L:2 (a joint's name or number, orders 0-4) | auto (chosen by Method I's cross-validation)")
      ->capture_default_str();
  cal->add_option("--outliers", o->outliers,
                  "Write every measurement the loss down-weighted as CSV (line, residual, weight, likely cause); '-' = stdout");
  cal->add_option("--out", o->out, "Calibration JSON")->required();
  cal->callback([o, robot_src, &run] {
    run = [o, robot_src] {
      const auto robot = robot_src->load();
      const auto m = io::measurements_from(io::read_csv(o->measurements), robot);
      calib::CalibrateOptions co;
      co.method = o->method;
      co.network_input = o->input;
      co.seed = o->seed;
      co.cv_folds = o->cv_folds;
      co.cv_methods = o->cv_methods;
      co.network_loss = o->loss;
      co.loss = o->fit_loss;
      co.prior = o->prior;
      co.drift = o->drift;
      co.wobble = o->wobble;
      if (co.wobble != "auto") (void)calib::with_wobble(robot, co.wobble);  // a bad value named before any work
      co.drift_scale = !o->no_drift_scale;
      calib::parse_drift_choice(co.drift);  // a bad value named before any work
      co.residual.max_support = o->residual_support;
      co.cv_seed = o->cv_seed;
      co.verbose = true;
      std::vector<calib::RowFit> rows;
      std::string rows_model;
      const auto c = calib::calibrate(robot, m, co, &rows, &rows_model);
      if (c.fit.cross_validation) {
        const auto& cv = *c.fit.cross_validation;
        std::printf("%d-fold cross-validation over %d poses (seed %u), errors of the left-out poses in mm:\n", cv.folds,
                    cv.poses, cv.seed);
        std::printf("%-16s %8s %8s %8s %8s %8s %18s\n", "method", "mean", "+-se", "median", "p95", "max", "vs geometric");
        for (const auto& r : cv.rows) {
          if (!r.error.empty()) {
            std::printf("%-16s left out (%s)\n", r.method.c_str(), r.error.c_str());
            continue;
          }
          std::printf("%-16s %8.3f %8.3f %8.3f %8.3f %8.3f %9.3f +- %5.3f\n", r.method.c_str(), r.mean_mm, r.se_mm, r.median_mm,
                      r.p95_mm, r.max_mm, r.paired_diff_mm, r.paired_se_mm);
        }
        std::printf("shipped: %s (%s)\n", cv.shipped.c_str(), cv.reason.c_str());
      }
      if (c.fit.drift_selection) {
        const auto& dv = *c.fit.drift_selection;
        std::printf("drift: the geometric model's %d-fold cross-validation with each drift model, mm:\n", dv.folds);
        std::printf("%-10s %8s %8s %8s %18s\n", "drift", "mean", "+-se", "median", "vs none");
        for (const auto& r : dv.rows) {
          std::printf("%-10s %8.3f %8.3f %8.3f %9.3f +- %5.3f\n", r.method.c_str(), r.mean_mm, r.se_mm, r.median_mm, r.paired_diff_mm, r.paired_se_mm);
        }
        std::printf("drift: %s (%s)\n", dv.shipped.c_str(), dv.reason.c_str());
      }
      if (c.fit.wobble_selection) {
        const auto& wv = *c.fit.wobble_selection;
        std::printf("wobble: Method I's %d-fold cross-validation with each joint's orders, mm:\n", wv.folds);
        std::printf("%-14s %8s %8s %8s %26s\n", "orders", "mean", "+-se", "median", "vs the orders before");
        for (const auto& r : wv.rows) {
          if (!r.error.empty()) {
            std::printf("%-14s left out (%s)\n", r.method.c_str(), r.error.c_str());
            continue;
          }
          std::printf("%-14s %8.3f %8.3f %8.3f %17.3f +- %5.3f\n", r.method.c_str(), r.mean_mm, r.se_mm, r.median_mm, r.paired_diff_mm, r.paired_se_mm);
        }
        std::printf("wobble: %s (%s)\n", wv.shipped.c_str(), wv.reason.c_str());
      }
      print_drift(c.drift, m);
      // Report: identifiability and singular values.
      const io::FitSummary& g = *c.fit.geometric;
      std::printf("identifiability (geometric, scaled Jacobian, threshold %.0e x sigma_max): rank %d of %d\n", g.relative_threshold,
                  g.effective_rank, g.candidates);
      std::printf("fixed at nominal (unidentifiable):");
      for (const auto& n : g.unidentifiable) std::printf(" %s", n.c_str());
      std::printf("\nsingular values:");
      for (double s : g.singular_values_scaled) std::printf(" %.3g", s);
      std::printf("\n");
      if (c.fit.method1) {
        std::printf("method1: rank %d of %d; fixed:", c.fit.method1->effective_rank, c.fit.method1->candidates);
        for (const auto& n : c.fit.method1->unidentifiable) std::printf(" %s", n.c_str());
        std::printf("\n");
      }
      const io::FitSummary& last = *c.fit.last();
      std::printf("mean error on the measurements: %.4f mm before, %.4f mm after (%s)\n", last.mean_before_mm, last.mean_after_mm,
                  c.method.c_str());
      if (c.fit.residual) {
        std::printf("with the residual model: %.4f mm on the measurements (optimistic: see the cross-validation)\n",
                    c.fit.residual->train_mean_mm);
      }
      // What the shipped model's loss did: nothing is dropped silently.
      const calib::OutlierReport rep = calib::outlier_report(rows, m, rows_model);
      std::printf("robust loss (%s, on the %s residuals): %d of %d measurements down-weighted, %d flagged as gross errors\n",
                  co.loss.c_str(), rep.model.c_str(), rep.downweighted, rep.measurements, rep.gross);
      for (std::size_t k = 0; k < std::min<std::size_t>(5, rep.rows.size()); ++k) {
        const auto& r = rep.rows[k];
        std::printf("  line %d: %.3f mm, weight %.3f, %s%s\n", r.line, r.residual_m.norm() * 1e3, r.weight, calib::to_string(r.cause).c_str(),
                    r.cause == calib::OutlierCause::kRunOffset ? (" of " + std::to_string(r.run_length) + " poses").c_str() : "");
      }
      if (!o->outliers.empty()) {
        calib::write_outliers(o->outliers, rep);
        if (o->outliers != "-") std::printf("wrote %s (%zu rows)\n", o->outliers.c_str(), rep.rows.size());
      }
      io::save_calibration(o->out, c);
      std::printf("wrote %s\n", o->out.c_str());
      return 0;
    };
  });

  auto* pred = app.add_subcommand("predict",
                                  "Positions the calibrated model (with its compensation) expects for joint commands: "
                                  "joints CSV -> positions CSV (tracker frame) with the predicted 1-sigma uncertainty per "
                                  "axis (sigma_mm: the residual model's posterior, or the parameter covariance "
                                  "propagated) and whether the pose lies inside the calibration data (covered, 1/0). A calibration "
                                  "with a drift or a model over time predicts each row at its own time where the joints file has "
                                  "the calibration's time column (pose_id or t_s), else at the reference time (the campaign's end).");
  pred->add_option("--calibration", o->calibration, "Calibration JSON")->required();
  pred->add_option("--joints", o->joints, "Joints CSV")->required();
  pred->add_option("--out", o->out, "Positions CSV, '-' = stdout")->capture_default_str();
  pred->callback([o, &run] {
    run = [o] {
      const auto c = io::load_calibration(o->calibration);
      const auto p = std::make_unique<CompensatorParams>(io::make_compensator_params(c));
      const auto table = io::read_csv(o->joints);
      const auto qs = io::joints_from(table, c.robot);
      const auto times = row_times(c, table);
      const auto sigma = calib::predicted_sigma_m(c, qs);
      io::CsvWriter w(o->out, {"x_mm", "y_mm", "z_mm", "sigma_mm", "covered"});
      w.comment("predicted by a '" + c.method + "' calibration; sigma_mm: 1-sigma per axis; covered: inside the data");
      int outside = 0;
      for (std::size_t i = 0; i < qs.size(); ++i) {
        double d = 0;
        Vector3d x = calib::predict(*p, qs[i], &d);
        if (std::isfinite(times[i])) {
          io::Measurement row{qs[i], Vector3d::Zero(), 0};
          row.pose_id = static_cast<int>(times[i]);
          row.t_s = times[i];
          x = calib::predict_at(c, *p, row);
        }
        const bool covered = p->residual.covers(d);
        outside += !covered;
        w.row({x[0] * 1e3, x[1] * 1e3, x[2] * 1e3, sigma[i] * 1e3, covered ? 1.0 : 0.0});
      }
      if (outside) std::fprintf(stderr, "pa10cal predict: %d poses outside the calibration data (covered = 0)\n", outside);
      return 0;
    };
  });

  auto* cor = app.add_subcommand(
      "correct",
      "Joint commands that put the real tip on each target (tracker frame), computed by the compensator "
      "code the control loop runs (posture-keeping: the smallest step from the nominal-IK posture): targets CSV "
      "-> joints CSV with a 'status' column (0 ok, 1 iteration limit, 2 unreachable, 3 input invalid, 4 output "
      "clamped, 5 correction too large) and a 'coverage' column (1 inside the calibration data, 2 outside: an "
      "extrapolation, 0 unknown). Targets with the calibration's time column (pose_id or t_s) are read in the tracker "
      "frame of that time: the drift to it is taken out first. Exits 1 if any target was refused.");
  cor->add_option("--calibration", o->calibration, "Calibration JSON")->required();
  cor->add_option("--targets", o->targets, "Targets CSV (x_mm,y_mm,z_mm, tracker frame)")->required();
  cor->add_option("--out", o->out, "Joints CSV, '-' = stdout")->capture_default_str();
  cor->callback([o, &run] {
    run = [o] {
      const auto c = io::load_calibration(o->calibration);
      const auto p = std::make_unique<CompensatorParams>(io::make_compensator_params(c));
      const auto table = io::read_csv(o->targets);
      auto targets = io::positions_from(table);
      const auto times = row_times(c, table);
      for (std::size_t i = 0; i < targets.size(); ++i) {
        if (std::isfinite(times[i])) targets[i] = c.drift.remove(targets[i], times[i]);
      }
      const auto res = calib::correct_targets(*p, targets);
      auto cols = io::joint_columns(c.robot.joint_count());
      cols.push_back("status");
      cols.push_back("coverage");
      io::CsvWriter w(o->out, cols);
      int refused = 0, outside = 0;
      for (const auto& r : res) {
        std::vector<double> row(r.q_rad.data(), r.q_rad.data() + r.q_rad.size());
        row.push_back(static_cast<double>(r.status));
        row.push_back(static_cast<double>(r.coverage));
        w.row(row);
        refused += r.status != CorrectionStatus::kOk;
        outside += r.status == CorrectionStatus::kOk && r.coverage == Coverage::kOutside;
      }
      if (outside) std::fprintf(stderr, "pa10cal correct: %d targets outside the calibration data (coverage 2)\n", outside);
      if (refused) std::fprintf(stderr, "pa10cal correct: %d targets refused (see the status column)\n", refused);
      return refused ? 1 : 0;
    };
  });

  auto* exp = app.add_subcommand("export-header",
                                 "Write the calibration's parameters and network as a C++ header of constexpr arrays "
                                 "(for builds that compile the weights in).");
  exp->add_option("--calibration", o->calibration, "Calibration JSON")->required();
  exp->add_option("--out", o->out, "Header file, '-' = stdout")->capture_default_str();
  exp->callback([o, &run] {
    run = [o] {
      write_text(o->out, io::export_header(io::load_calibration(o->calibration)));
      return 0;
    };
  });

  struct UrdfOpts {
    std::string calibration, out, name;
    double velocity = 1.0, effort = 0.0;
  };
  auto uo = std::make_shared<UrdfOpts>();
  auto* ur = app.add_subcommand("export-urdf",
                                "Write the calibrated geometric chain as a URDF for ROS / MoveIt / KDL: the tracker frame as the "
                                "root, the calibrated tracker->base pose, one revolute joint per calibrated DH row (position "
                                "limits from the robot description), the reflector as a fixed link. Method I terms and the "
                                "network cannot be expressed in a URDF and are left out (said in the file and on stderr).");
  ur->add_option("--calibration", uo->calibration, "Calibration JSON")->required()->check(CLI::ExistingFile);
  ur->add_option("--out", uo->out, "URDF file, '-' = stdout")->required();
  ur->add_option("--name", uo->name, "Robot name in the URDF (default: the calibration's robot)");
  ur->add_option("--velocity", uo->velocity, "Joint velocity limit written for every joint, rad/s (the description has none)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  ur->add_option("--effort", uo->effort, "Joint effort limit written for every joint, N m (0: not given)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  ur->callback([uo, &run] {
    run = [uo] {
      const auto c = io::load_calibration(uo->calibration);
      calib::UrdfOptions opt;
      opt.robot_name = uo->name;
      opt.velocity_rad_s = uo->velocity;
      opt.effort_nm = uo->effort;
      const std::string x = calib::export_urdf(c, opt);
      if (c.model().has_nongeometric() || c.network) {
        std::fprintf(stderr, "export-urdf: %s: the URDF holds the geometric chain only; this calibration's %s not in it "
                     "(the compensator applies them: pa10cal correct, pa10rt)\n",
                     uo->calibration.c_str(), c.network ? "network is" : "Method I terms are");
      }
      write_text(uo->out, x);
      return 0;
    };
  });

  auto* ex = app.add_subcommand(
      "experiment",
      "The paper's experiment on the digital twin: teaching grid (5x5x4) measured, all methods calibrated, "
      "Trials 1-3 (circles) executed with each method's compensation and measured; prints the Table II "
      "equivalent and writes Fig. 10 (gnuplot) and the report page (index.html) into --out-dir.");
  ex->add_option("--twin", o->twin, "Twin file")->capture_default_str();
  ex->add_option("--seed", o->seed, "Seed of noise and network")->capture_default_str();
  ex->add_option("--network-input", o->input, "position | joints")
      ->check(CLI::IsMember({"position", "joints"}))
      ->capture_default_str();
  ex->add_option("--out-dir", o->out_dir, "Folder for the report, the plot and its data")->capture_default_str();
  ex->add_option("--twin-seed", o->twin_seed, "Replace the twin file's seed (other error draws, same magnitudes); 0: keep")
      ->capture_default_str();
  ex->callback([o, &run] {
    run = [o] {
      ExperimentOptions eo;
      eo.twin_path = o->twin;
      eo.seed = o->seed;
      eo.network_input = o->input;
      eo.twin_seed = o->twin_seed;
      const auto r = run_experiment(eo);
      std::printf("%s", format_table(r).c_str());
      const std::string png = write_fig10(r, o->out_dir);
      std::printf("Fig. 10: %s\n", png.empty() ? (o->out_dir + "/fig10_trial1.csv (gnuplot missing)").c_str() : png.c_str());
      ReportInput ri;
      ri.title = "pa10cal experiment: the paper's Table II on the digital twin";
      ri.setup = "The teaching grid (5 x 5 x 4, 100 poses) measured on the twin (" + display_path(o->twin) +
                 (o->twin_seed ? ", seed " + std::to_string(o->twin_seed) : std::string()) +
                 "); every method calibrated on it; each method's compensation executed on the twin along the full Trial "
                 "circles (100 points each) and measured.";
      ri.experiment = &r;
      ri.shipped_label = "auto";
      if (!png.empty()) ri.figures = {{"fig10_trial1.png", "Fig. 10: position error along the Trial 1 circle (log scale)."}};
      ri.data_files = {"fig10_trial1.csv"};
      std::printf("report: %s\n", write_report(ri, o->out_dir).c_str());
      return 0;
    };
  });

  auto* rob = app.add_subcommand(
      "robustness",
      "The gross-error study: move a seeded fraction of the measurements by a few millimetres in random directions, then "
      "cross-validate every method with the robust loss and with plain least squares, on the clean and on the corrupted "
      "data, each left-out pose compared with its clean reading; and check the corrupted calibration's outlier report "
      "against the poses that were moved (docs/calibration.md, \"Weights and robust loss\").");
  struct RobOpts {
    std::string measurements, loss = "huber", prior = "auto";
    double fraction = 0.05, min_mm = 2, max_mm = 20;
    unsigned seed = 1;
    int cv_folds = 5;
    std::vector<std::string> cv_methods;
  };
  auto ro = std::make_shared<RobOpts>();
  auto rob_robot = std::make_shared<RobotSource>();
  rob_robot->path = o->robot;
  add_robot_options(*rob, *rob_robot, "Robot description");
  rob->add_option("--measurements", ro->measurements, "Measurements CSV (the clean readings)")->required();
  rob->add_option("--fraction", ro->fraction, "Share of the measurements moved")->check(CLI::Range(0.001, 0.49))->capture_default_str();
  rob->add_option("--min-mm", ro->min_mm, "Smallest displacement [mm]")->check(CLI::PositiveNumber)->capture_default_str();
  rob->add_option("--max-mm", ro->max_mm, "Largest displacement [mm]")->check(CLI::PositiveNumber)->capture_default_str();
  rob->add_option("--seed", ro->seed, "Seed of which poses move, how far and where")->capture_default_str();
  rob->add_option("--loss", ro->loss, "The robust loss compared with squared")->check(CLI::IsMember({"huber", "cauchy"}))->capture_default_str();
  rob->add_option("--prior", ro->prior, "As calibrate --prior")->check(CLI::IsMember({"auto", "description", "off"}))->capture_default_str();
  rob->add_option("--cv-folds", ro->cv_folds, "Folds of the cross-validation")->check(CLI::Range(2, 100))->capture_default_str();
  rob->add_option("--cv-methods", ro->cv_methods, "The candidates (default: all; geometric must be among them)")
      ->delimiter(',')
      ->check(CLI::IsMember(methods));
  rob->callback([ro, rob_robot, &run] {
    run = [ro, rob_robot] {
      const auto robot = rob_robot->load();
      const auto m = io::measurements_from(io::read_csv(ro->measurements), robot);
      experiments::RobustnessOptions eo;
      eo.fraction = ro->fraction;
      eo.min_mm = ro->min_mm;
      eo.max_mm = ro->max_mm;
      eo.seed = ro->seed;
      eo.methods = ro->cv_methods;
      eo.calibrate.loss = ro->loss;
      eo.calibrate.prior = ro->prior;
      eo.calibrate.cv_folds = ro->cv_folds;
      const auto r = experiments::run_robustness(robot, m, eo, [](const std::string& s) { std::fprintf(stderr, "robustness: %s\n", s.c_str()); });
      std::fputs(experiments::format_robustness(r, eo).c_str(), stdout);
      return 0;
    };
  });
}

}  // namespace pa10::tools
