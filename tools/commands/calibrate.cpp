// pa10cal calibrate: identify the model from measurements and write the calibration file.
#include "commands.hpp"
#include "pa10/io/tool_io.hpp"
#include "pa10/calib/input_checks.hpp"
#include "pa10/calib/outliers.hpp"
#include "pa10/calib/pipeline.hpp"
#include "pa10/calib/summary_text.hpp"
#include "pa10/compensator/log.hpp"

#include <cstdio>
#include <memory>

namespace pa10::tools {

CLI::App* add_calibrate(CLI::App& app, Action& run) {
  struct Opts {
    std::string measurements, out, outliers, tool;
    bool force = false;
    calib::CalibrateOptions co;
    bool no_drift_scale = false;
  };
  auto o = std::make_shared<Opts>();
  o->co.method = "auto";  // the program cross-validates and ships the best; the library fits what it is asked
  o->co.verbose = true;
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
  auto robot = robot_option(*cal, "Robot description");
  cal->add_option("--measurements", o->measurements, "Measurements CSV")->required();
  cal->add_option("--tool", o->tool,
                  "The campaign's tool file (several reflectors or a 6-DoF probe): the nests' first guess, kept in the calibration "
                  "for filter (docs/program-filter.md)");
  cal->add_flag("--force", o->force,
                "Calibrate even where the inputs look wrong (positions not in mm, joints outside the limits, the reflector on the "
                "last joint's axis): each is then a warning instead of an error");
  const auto& methods = calib::calibration_methods();
  std::vector<std::string> with_auto{"auto"};
  with_auto.insert(with_auto.end(), methods.begin(), methods.end());
  std::string names = "auto";
  for (const auto& m : methods) names += " | " + m;
  cal->add_option("--method", o->co.method, names)->check(CLI::IsMember(with_auto))->capture_default_str();
  cal->add_option("--cv-folds", o->co.cv_folds, "auto: folds of the cross-validation")->check(CLI::Range(2, 100))->capture_default_str();
  cal->add_option("--cv-seed", o->co.cv_seed, "auto: seed of the fold assignment")->capture_default_str();
  cal->add_option("--cv-threads", o->co.threads, "auto: folds cross-validated at once (0: one per core; the outcome is the same)")
      ->check(CLI::Range(0, 256))
      ->capture_default_str();
  add_enum_option(*cal, "--cv-fold-kind", o->co.cv_fold_kind, calib::cv_fold_names(),
                  "auto: the folds. blocked: contiguous runs of the acquisition order, each predicted at no time in a tracker frame "
                  "of its own (the next campaign); random: a seeded shuffle; auto: both where the measurements carry time (pose_id "
                  "or t_s), the model shipped by the blocked folds, else random");
  cal->add_option("--cv-methods", o->co.cv_methods, "auto: the candidates (default: all; geometric must be among them)")
      ->delimiter(',')
      ->check(CLI::IsMember(methods));
  add_enum_option(*cal, "--network-teacher", o->co.network_teacher, calib::network_teacher_names(),
                  "nn: none (trained on the measurements, the paper's) | residual (the residual model's GP teaches: the measured "
                  "poses and " + std::to_string(o->co.network_teacher_samples) + " near each, their joints spread by " +
                      CLI::detail::to_string(o->co.network_teacher_sigma_rad) + " rad, labelled by its posterior mean)");
  add_enum_option(*cal, "--network-loss", o->co.network_loss, calib::network_loss_names(),
                  "nn: tip (position-space loss through the model's Jacobian) | joint (standardised joint corrections, the original formulation)");
  cal->add_option("--residual-support", o->co.residual.max_support,
                  "residual: support poses the loop evaluates (more fitted poses: inducing poses); at most this "
                  "build's PA10_RESIDUAL_MAX_SUPPORT")
      ->check(CLI::Range(1, kResidualMaxSupport))
      ->capture_default_str();
  add_enum_option(*cal, "--network-input", o->co.network_input, network_input_names(),
                  "nn: position (the paper's; postures must be a function of the position) | joints");
  cal->add_option("--seed", o->co.seed, "Seed of the network's split and initialisation")->capture_default_str();
  add_enum_option(*cal, "--loss", o->co.loss, calib::loss_names(),
                  "The loss of every fit, per measurement, its scale from the data (MAD): squared (plain least squares) | huber | "
                  "cauchy (docs/calibration.md, \"Weights and robust loss\")");
  add_enum_option(*cal, "--prior", o->co.prior, calib::noise_prior_names(),
                  "The noise level against the description's tolerances: description (its `unmodelled`, fixed) | auto (from the "
                  "data: the unregularised fit's residual, then the evidence maximum over the noise and the tolerances' scale; the "
                  "description's value the first guess) | off (no prior)");
  add_parsed_option(*cal, "--drift", o->co.drift, calib::parse_drift_choice,
                  "The campaign's drift (the registration over time, docs/calibration.md \"Drift\"): none (a rigid registration; the "
                  "file's pose_id or t_s still an input of residual_time) | off (no time used: the model for new poses) | sessions (the "
                  "file's session column, else change points) | spline | spline:K (K intervals) | auto (none, sessions or a spline, "
                  "whichever the geometric model's cross-validation prefers)");
  cal->add_flag("--no-drift-scale", o->no_drift_scale, "The drift without the tracker's scale (rigid only)");
  cal->add_option("--wobble", o->co.wobble,
                  "The joints' axis wobble, a Fourier series of each joint's angle fitted by method1 and method1_residual "
                  "(docs/calibration.md \"Joint wobble\"): description (the robot's `wobble:` orders) | off | a list JOINT:ORDER "
                  "such as S:4,L:2 (a joint's name or number, orders 0-4) | auto (chosen by Method I's cross-validation)")
      ->capture_default_str();
  cal->add_option("--outliers", o->outliers,
                  "Write every measurement the loss down-weighted as CSV (line, residual, weight, likely cause); '-' = stdout");
  cal->add_option("--out", o->out, "Calibration JSON")->required();
  cal->callback([o, robot, &run] {
    run = [o, robot] {
      const auto r = robot->load();
      const auto m = io::measurements_from(io::read_csv(o->measurements), r);
      // Unit mistakes and an unidentifiable last joint, before any work.
      const auto problems = calib::check_inputs(r, m);
      std::string why;
      for (const auto& p : problems) {
        const bool in_description = p.column == "reflector_in_flange";
        const std::string where = in_description ? "--robot " + robot->path + ", " + p.column : o->measurements + ", column " + p.column;
        if (o->force) {
          log::warn("calibrate", where + ": " + p.message + " (--force: calibrating anyway)");
        } else {
          why += (why.empty() ? "" : "\n") + where + ": " + p.message;
        }
      }
      if (!why.empty()) throw Error(why + "\n(--force calibrates anyway)");
      calib::CalibrateOptions co = o->co;
      if (co.wobble != "auto") (void)calib::with_wobble(r, co.wobble);  // a bad value named before any work
      co.drift_scale = !o->no_drift_scale;
      if (!o->tool.empty()) co.nominal_tool = io::load_tool_yaml(o->tool);
      std::vector<calib::RowFit> rows;
      std::string rows_model;
      const auto c = calib::calibrate(r, m, co, &rows, &rows_model);
      std::fputs(calib::format_selection_tables(c).c_str(), stdout);
      std::fputs(calib::format_drift(c.drift, m).c_str(), stdout);
      std::fputs(calib::format_fit(c).c_str(), stdout);
      const calib::OutlierReport rep = calib::outlier_report(rows, m, rows_model);
      std::fputs(calib::format_outliers(rep, co.loss).c_str(), stdout);
      if (!o->outliers.empty()) {
        calib::write_outliers(o->outliers, rep);
        if (o->outliers != "-") std::printf("wrote %s (%zu rows)\n", o->outliers.c_str(), rep.rows.size());
      }
      io::save_calibration(o->out, c);
      std::printf("wrote %s\n", o->out.c_str());
      return 0;
    };
  });
  return cal;
}

}  // namespace pa10::tools
