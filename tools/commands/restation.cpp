// pa10cal restation: an existing calibration moved to a new tracker station (docs/validation.md).
#include "commands.hpp"
#include "pa10/calib/station.hpp"

#include <cstdio>
#include <memory>

namespace pa10::tools {

CLI::App* add_restation(CLI::App& app, Action& run) {
  struct Opts {
    std::string calibration, measurements, out;
    calib::Registration registration = calib::Registration::kRigid;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = app.add_subcommand(
      "restation",
      "Move a calibration to a new tracker station from a few poses measured there (6 well spread over the working "
      "box are plenty; `validate --register-on 6` picks them from a campaign): fits only the tracker's pose (and, "
      "with rigid+tool, the reflector's shift on the flange), keeps the arm's model, prints how well the poses pin it, "
      "and writes a calibration that correct, predict and the real-time loop use at the new station. A set that "
      "does not pin it (fewer than 3 poses, poses on one line, one flange orientation for rigid+tool) is refused "
      "with what to add.");
  cmd->add_option("--calibration", o->calibration, "Calibration JSON (its tracker station)")->required();
  cmd->add_option("--measurements", o->measurements, "Measurements CSV taken at the new station")->required();
  cmd->add_option("--out", o->out, "The calibration at the new station (JSON)")->required();
  add_enum_option(*cmd, "--register", o->registration, calib::registration_names(),
                  "rigid (the tracker's pose) or rigid+tool (and the reflector's shift on the flange)");
  cmd->callback([o, &run] {
    run = [o] {
      if (o->registration == calib::Registration::kNone) throw Error("restation --register: rigid or rigid+tool (none moves nothing)");
      const auto c = io::load_calibration(o->calibration);
      const auto m = io::measurements_from(io::read_csv(o->measurements), c.robot);
      calib::Restation r = calib::restation(c, m, o->registration);
      const calib::Station& s = r.station;
      io::StationSummary sum;
      sum.registration = calib::registration_names().name(o->registration);
      sum.measurements = o->measurements;
      sum.poses = s.poses;
      sum.rms_mm = s.rms_m * 1e3;
      sum.chi2_dof = s.chi2_dof;
      sum.sigma_mean_mm = r.sigma_mean_m * 1e3;
      sum.sigma_max_mm = r.sigma_max_m * 1e3;
      sum.rotation_sigma_mrad = s.rotation_sigma_rad() * 1e3;
      if (o->registration == calib::Registration::kRigidTool) {
        sum.reflector_shift_mm = {s.reflector_shift_m[0] * 1e3, s.reflector_shift_m[1] * 1e3, s.reflector_shift_m[2] * 1e3};
      }
      r.calibration.fit.station = sum;
      io::save_calibration(o->out, r.calibration);
      std::printf("restation: %d poses of %s, %s: the tracker moved %.3f mm; residual %.4f mm rms per axis (chi2/dof %.2f)\n", s.poses,
                  o->measurements.c_str(), sum.registration.c_str(), s.T_new_cal.translation().norm() * 1e3, sum.rms_mm, s.chi2_dof);
      std::printf("  the station's 1 sigma over the calibration's poses: %.4f mm mean, %.4f mm largest; rotation %.4f mrad\n",
                  sum.sigma_mean_mm, sum.sigma_max_mm, sum.rotation_sigma_mrad);
      if (!sum.reflector_shift_mm.empty()) {
        std::printf("  reflector shift on the flange: %.4f %.4f %.4f mm\n", sum.reflector_shift_mm[0], sum.reflector_shift_mm[1],
                    sum.reflector_shift_mm[2]);
      }
      if (c.drift.active() || c.temporal_residual) std::printf("  the old campaign's drift and model over time are left out (they describe that campaign)\n");
      std::printf("wrote %s\n", o->out.c_str());
      return 0;
    };
  });
  return cmd;
}

}  // namespace pa10::tools
