// pa10cal ik: the nominal model's position IK, targets -> joints with a status per target.
#include "commands.hpp"
#include "pa10/compensator/ik.hpp"

#include <cstdio>
#include <memory>

namespace pa10::tools {

CLI::App* add_ik(CLI::App& app, Action& run) {
  struct Opts {
    std::string targets, out = "-";
    Frame frame = Frame::kTracker;
  };
  auto o = std::make_shared<Opts>();
  auto* ik = app.add_subcommand(
      "ik", "Position IK of the nominal model: targets CSV (x_mm,y_mm,z_mm) -> joints CSV "
            "(q1_rad..qN_rad). Damped least squares from the reference posture (the description's, or "
            "--reference-posture) with a null-space pull toward it; adds a 'status' column (0 converged, 1 iteration limit, 2 unreachable, "
            "3 limit-bound) and 'error_mm'. Exits 1 if any target did not converge.");
  auto robot = robot_option(*ik, "Robot description");
  ik->add_option("--targets", o->targets, "Targets CSV (x_mm,y_mm,z_mm)")->required();
  add_frame_option(*ik, o->frame, "Frame of the targets");
  ik->add_option("--out", o->out, "Output joints CSV, '-' = stdout")->capture_default_str();
  ik->callback([o, robot, &run] {
    run = [o, robot] {
      const auto r = robot->load();
      const KinematicModel model = r.nominal_model();
      const auto targets = in_tracker_frame(r, io::positions_from(io::read_csv(o->targets)), o->frame);
      const JointVector ref = r.reference();  // the seed and the null-space pull (--reference-posture)
      const JointLimits lim{r.lower_limits(), r.upper_limits()};
      auto cols = io::joint_columns(r.joint_count());
      cols.push_back("status");
      cols.push_back("error_mm");
      io::CsvWriter w(o->out, cols);
      int failed = 0;
      for (const auto& t : targets) {
        const IkResult s = solve_position_ik(model, lim, t, ref, ref);
        std::vector<double> row(s.q_rad.data(), s.q_rad.data() + s.q_rad.size());
        row.push_back(static_cast<double>(s.status));
        row.push_back(s.error_m * 1e3);
        w.row(row);
        if (s.status != IkStatus::kConverged) ++failed;
      }
      if (failed) std::fprintf(stderr, "pa10cal ik: %d of %zu targets did not converge\n", failed, targets.size());
      return failed ? 1 : 0;
    };
  });
  return ik;
}

}  // namespace pa10::tools
