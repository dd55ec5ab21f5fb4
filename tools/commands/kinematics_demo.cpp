// pa10cal kinematics-demo: the nominal IK over the paper's point sets, with its timing.
#include "commands.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/ik.hpp"

#include <chrono>
#include <cstdio>
#include <memory>

namespace pa10::tools {

CLI::App* add_kinematics_demo(CLI::App& app, Action& run) {
  auto* demo = app.add_subcommand(
      "kinematics-demo", "Short FK/IK demo on the PA10-7C: IK over the paper's 100-point teaching grid and "
              "the two verification circles, FK round trip, timing.");
  auto robot = robot_option(*demo, "Robot description");
  demo->callback([robot, &run] {
    run = [robot] {
      const auto r = robot->load();
      const KinematicModel model = r.nominal_model();
      const JointLimits lim{r.lower_limits(), r.upper_limits()};
      const auto T = calib::tracker_from_base(model.parameters());
      std::printf("pa10cal demo: %s, nominal model, tracker frame = world (docs/frames.md)\n", r.name.c_str());
      struct Set {
        const char* name;
        std::vector<Vector3d> pts;
      };
      const Set sets[] = {{"teaching grid 5x5x4", calib::paper_grid_base()},
                          {"circle z=600 mm", calib::trial_circle_base(1)},
                          {"circle z=700 mm", calib::trial_circle_base(3)}};
      std::printf("%-22s %6s %10s %14s %10s %10s\n", "point set", "points", "converged", "max error mm", "mean iter", "mean us");
      int bad = 0;
      for (const auto& set : sets) {
        int ok = 0, iters = 0;
        double worst = 0, us = 0;
        for (const auto& pb : set.pts) {
          const Vector3d t = T * pb;
          const auto a = std::chrono::steady_clock::now();
          const IkResult s = solve_position_ik(model, lim, t, r.reference_posture_rad, r.reference_posture_rad);
          us += std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - a).count();
          ok += s.status == IkStatus::kConverged;
          iters += s.iterations;
          worst = std::max(worst, (model.position(s.q_rad) - t).norm());
        }
        const double n = static_cast<double>(set.pts.size());
        std::printf("%-22s %6zu %10d %14.3g %10.2f %10.2f\n", set.name, set.pts.size(), ok, worst * 1e3, iters / n, us / n);
        bad += static_cast<int>(set.pts.size()) - ok;
      }
      std::printf("%s\n", bad ? "demo: some targets did not converge" : "demo: all targets reached");
      return bad ? 1 : 0;
    };
  });
  return demo;
}

}  // namespace pa10::tools
