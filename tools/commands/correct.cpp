// pa10cal correct: the joint commands that put the real tip on each target.
#include "commands.hpp"
#include "pa10/calib/pipeline.hpp"
#include "pa10/calib/workspace.hpp"

#include <cmath>
#include <cstdio>
#include <memory>

namespace pa10::tools {

CLI::App* add_correct(CLI::App& app, Action& run) {
  struct Opts {
    std::string calibration, targets, out = "-";
    Frame frame = Frame::kTracker;
    bool from_data = true;
  };
  auto o = std::make_shared<Opts>();
  auto* cor = app.add_subcommand(
      "correct",
      "Joint commands that put the real tip on each target (tracker frame), computed by the compensator "
      "code the control loop runs (in the nominal IK's posture family: the posture the nominal IK pulled toward the "
      "calibration's data pose nearest to the target takes for some target, so that the arm keeps the configuration it was "
      "measured in): targets CSV "
      "-> joints CSV with a 'status' column (0 ok, 1 iteration limit, 2 unreachable, 3 input invalid, 4 output "
      "clamped, 5 correction too large) and a 'coverage' column (1 inside the calibration data, 2 outside: an "
      "extrapolation, 0 unknown). Targets with the calibration's time column (pose_id or t_s) are read in the tracker "
      "frame of that time: the drift to it is taken out first. Exits 1 if any target was refused.");
  cor->add_option("--calibration", o->calibration, "Calibration JSON")->required();
  cor->add_option("--targets", o->targets, "Targets CSV (x_mm,y_mm,z_mm, in --frame)")->required();
  add_frame_option(*cor, o->frame,
                   "Frame of the targets: tracker (the calibration's station), or base (the arm's base frame as its "
                   "controller knows it: where the nominal model, registered on the calibration's data, puts its base; "
                   "a robot program's frame, as in `filter`)");
  add_enum_option(*cor, "--posture-from", o->from_data, {{"data", true}, {"reference", false}},
                  "Where each target's IK starts and which posture it keeps: data (the calibration's pose nearest to the "
                  "target: the family its data were taken in there), or reference (the reference posture: the real-time "
                  "loop's cold start)");
  cor->add_option("--out", o->out, "Joints CSV, '-' = stdout")->capture_default_str();
  cor->callback([o, &run] {
    run = [o] {
      const auto c = io::load_calibration(o->calibration);
      const auto p = std::make_unique<CompensatorParams>(io::make_compensator_params(c));
      const auto table = io::read_csv(o->targets);
      auto targets = io::positions_from(table);
      if (o->frame == Frame::kBase) {
        const ParamVector& base = c.nominal_registered.size() == c.parameters.size() ? c.nominal_registered : c.parameters;
        targets = calib::transform(calib::tracker_from_base(base), targets);
      }
      const auto times = row_times(c, table);
      for (std::size_t i = 0; i < targets.size(); ++i) {
        if (std::isfinite(times[i])) targets[i] = c.drift.remove(targets[i], times[i]);
      }
      const auto res = calib::correct_targets(*p, targets, o->from_data ? calib::data_postures(c) : Eigen::MatrixXd());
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
  return cor;
}

}  // namespace pa10::tools
