// pa10cal iso9283 plan: the five ISO 9283 test poses and their cycles, for `campaign --joints`.
#include "iso9283.hpp"
#include "pa10/calib/iso9283.hpp"
#include "pa10/calib/workspace.hpp"

#include <algorithm>
#include <cstdio>
#include <memory>

namespace pa10::tools {
namespace iso = calib::iso9283;

void add_iso9283_plan(CLI::App& iso9283, Action& run) {
  struct PlanOpts {
    std::string calibration, out;
    bool compensate = false;
    std::vector<double> center_mm;  ///< empty: the arm's working box's cube (iso::cube_in)
    double side_mm = 0;
    int cycles = 30;
  };
  auto po = std::make_shared<PlanOpts>();
  auto* plan = iso9283.add_subcommand(
      "plan",
      "Write an ISO 9283 plan: the test poses P1-P5 on the diagonal plane C1-C2-C7-C8 of the test cube (P1 the centre, "
      "P2-P5 at 10 % of the diagonals from the corners), visited --cycles times in the order P1, P5, P4, P3, P2 (every "
      "pose approached from the same pose). The joints are the nominal IK (the uncompensated arm) or, with --compensate, "
      "the calibration's compensator commands for the same points. Measure it with `pa10cal campaign --joints PLAN --out M`.");
  auto plan_robot = robot_option(*plan, "Robot description (ignored with --calibration: the calibration's robot)");
  plan->add_option("--calibration", po->calibration,
                   "Calibration JSON: its registered base pose places the cube in the tracker frame (give the same file to report)")
      ->check(CLI::ExistingFile);
  plan->add_flag("--compensate", po->compensate, "Joints corrected by the calibration's compensator (needs --calibration)");
  plan->add_option("--cube-center", po->center_mm,
                   "Centre of the test cube, base frame, mm (x,y,z); default: the centre of the arm's working box (the "
                   "description's `workspace`; the PA10-7C's: 500,100,600)")
      ->delimiter(',')
      ->expected(3);
  plan->add_option("--cube-side", po->side_mm,
                   "Edge length of the test cube, mm; default: 3/4 of the working box's smaller horizontal extent, at most its "
                   "height (the PA10-7C's: 300)")
      ->check(CLI::PositiveNumber);
  plan->add_option("--cycles", po->cycles, "Cycles (the standard: 30)")->check(CLI::Range(2, 100000))->capture_default_str();
  plan->add_option("--out", po->out, "Plan CSV, '-' = stdout")->required();
  plan->callback([po, plan_robot, &run] {
    run = [po, plan_robot] {
      if (po->compensate && po->calibration.empty()) throw Error("iso9283 plan: --compensate needs --calibration");
      std::optional<io::Calibration> c;
      if (!po->calibration.empty()) c = io::load_calibration(po->calibration);
      const auto reg = registration(*plan_robot, c);
      iso::PlanOptions s;
      s.robot = reg.robot;
      s.registration = reg.nominal;
      s.cube = iso::cube_in(calib::working_box(reg.robot));
      if (!po->center_mm.empty()) s.cube.center_base_m = Vector3d(po->center_mm[0], po->center_mm[1], po->center_mm[2]) * 1e-3;
      if (po->side_mm > 0) s.cube.side_m = po->side_mm * 1e-3;
      s.cycles = po->cycles;
      std::unique_ptr<CompensatorParams> cp;
      if (po->compensate) {
        cp = std::make_unique<CompensatorParams>(io::make_compensator_params(*c));
        s.compensator = cp.get();
      }
      const auto rows = iso::make_plan(s);
      char head[320];
      std::snprintf(head, sizeof head,
                    "ISO 9283 plan: cube centre (%.1f, %.1f, %.1f) mm, side %.1f mm (base frame), %d cycles of P1 P5 P4 P3 P2; "
                    "x_base_mm commanded in the base frame, x_mm the same registered in the tracker frame",
                    s.cube.center_base_m.x() * 1e3, s.cube.center_base_m.y() * 1e3, s.cube.center_base_m.z() * 1e3, s.cube.side_m * 1e3,
                    po->cycles);
      const std::string joints = po->compensate ? "joints: compensated by " + po->calibration + " (" + c->method + ")"
                                                : "joints: nominal IK (uncompensated)";
      iso::write_plan(po->out, rows, std::string(head) + "\n" + joints + "; registration: " + reg.source);
      if (po->out != "-") {
        std::printf("iso9283 plan: %zu visits (%d cycles x 5 poses), %s\n", rows.size(), po->cycles, joints.c_str());
        for (int k = 0; k < 5; ++k) {
          const auto& r = rows[static_cast<std::size_t>(std::find(iso::kCycleOrder.begin(), iso::kCycleOrder.end(), k + 1) - iso::kCycleOrder.begin())];
          std::printf("  P%d  (%8.1f, %8.1f, %8.1f) mm base frame\n", k + 1, r.commanded_base_m.x() * 1e3, r.commanded_base_m.y() * 1e3,
                      r.commanded_base_m.z() * 1e3);
        }
        std::printf("measure it with: pa10cal campaign --joints %s --out MEASUREMENTS.csv\n", po->out.c_str());
      }
      return 0;
    };
  });

}

}  // namespace pa10::tools
