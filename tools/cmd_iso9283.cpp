// pa10cal iso9283 plan / report: ISO 9283 pose accuracy and repeatability (docs/iso9283.md).
#include "commands.hpp"
#include "pa10/experiments/report.hpp"
#include "pa10/io/calibration_file.hpp"
#include "pa10/io/csv.hpp"
#include "pa10/calib/iso9283.hpp"
#include "pa10/io/robot_io.hpp"
#include "pa10/calib/identification.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/errors.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>

namespace pa10::tools {
using namespace experiments;
namespace iso = calib::iso9283;

namespace {
/// Where the robot stands in the tracker frame: a calibration's registered nominal model, or
/// the description's nominal one.
struct Registration {
  RobotDescription robot;
  ParamVector nominal;
  std::string source;
};
Registration registration(const RobotSource& robot, const std::optional<io::Calibration>& c) {
  if (c) return {c->robot, c->nominal_registered, "the registration of the calibration (its nominal_registered base pose)"};
  auto r = robot.load();
  const ParamVector p = r.nominal_parameters();
  return {std::move(r), p, "the nominal base pose of " + robot.path};
}

nlohmann::json to_json(const iso::Result& r) {
  nlohmann::json poses = nlohmann::json::array();
  const auto mm = [](const Vector3d& v) { return std::vector<double>{v.x() * 1e3, v.y() * 1e3, v.z() * 1e3}; };
  for (const auto& p : r.poses) {
    poses.push_back({{"pose", p.pose}, {"n", p.n}, {"commanded_base_mm", mm(p.commanded_base_m)}, {"barycentre_base_mm", mm(p.mean_base_m)},
                     {"ap_mm", p.ap_m * 1e3}, {"ap_xyz_mm", mm(p.ap_xyz_m)}, {"l_mean_mm", p.l_mean_m * 1e3}, {"s_l_mm", p.s_l_m * 1e3},
                     {"rp_mm", p.rp_m * 1e3}});
    if (p.orientation) {
      const auto mrad = [](const Vector3d& v) { return std::vector<double>{v.x() * 1e3, v.y() * 1e3, v.z() * 1e3}; };
      poses.back()["rp_abc_mrad"] = mrad(p.rp_abc_rad);
      poses.back()["s_abc_mrad"] = mrad(p.s_abc_rad);
      if (p.orientation_accuracy) poses.back()["ap_abc_mrad"] = mrad(p.ap_abc_rad);
    }
  }
  const auto& d = r.distance;
  return {{"cycles", r.cycles},
          {"poses", poses},
          {"distance", {{"from", d.from}, {"to", d.to}, {"n", d.n}, {"commanded_mm", d.commanded_m * 1e3}, {"mean_mm", d.mean_m * 1e3},
                        {"ad_mm", d.ad_m * 1e3}, {"s_d_mm", d.s_d_m * 1e3}, {"rd_mm", d.rd_m * 1e3}}}};
}
}  // namespace

void add_iso9283_commands(CLI::App& app, Action& run) {
  auto* iso9283 = app.add_subcommand("iso9283",
                                     "ISO 9283:1998 pose accuracy (AP) and repeatability (RP), distance accuracy (AD) and repeatability "
                                     "(RD), positions only: `plan` writes the five test poses and the cycles for `campaign --joints`, "
                                     "`report` evaluates the measured plan, before and after compensation (docs/iso9283.md).");
  iso9283->require_subcommand(1);

  struct PlanOpts {
    std::string robot = shipped_robot("pa10-7c"), calibration, out;
    bool compensate = false;
    std::vector<double> center_mm;  ///< empty: the arm's working box's cube (iso::cube_in)
    double side_mm = 0;
    int cycles = 30;
  };
  auto po = std::make_shared<PlanOpts>();
  auto* plan = iso9283->add_subcommand(
      "plan",
      "Write an ISO 9283 plan: the test poses P1-P5 on the diagonal plane C1-C2-C7-C8 of the test cube (P1 the centre, "
      "P2-P5 at 10 % of the diagonals from the corners), visited --cycles times in the order P1, P5, P4, P3, P2 (every "
      "pose approached from the same pose). The joints are the nominal IK (the uncompensated arm) or, with --compensate, "
      "the calibration's compensator commands for the same points. Measure it with `pa10cal campaign --joints PLAN --out M`.");
  auto plan_robot = robot_option(*plan, po->robot, "Robot description (ignored with --calibration: the calibration's robot)");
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

  struct ReportOpts {
    std::string robot = shipped_robot("pa10-7c"), calibration, plan, measurements, plan_c, measurements_c, json;
  };
  auto ro = std::make_shared<ReportOpts>();
  auto* rep = iso9283->add_subcommand(
      "report",
      "Evaluate a measured ISO 9283 plan: per pose AP_P with its x/y/z components (7.2.1) and RP_l = mean l + 3 S_l "
      "(7.2.2), and the distance accuracy AD_P and repeatability RD between P2 and P4 (7.4), in the base frame; with "
      "--compensated-plan/--compensated also the compensated run, side by side.");
  rep->add_option("--plan", ro->plan, "The plan the measurements were taken of (iso9283 plan --out)")->required()->check(CLI::ExistingFile);
  rep->add_option("--measurements", ro->measurements, "Its measurements (campaign --joints PLAN --out)")->required()->check(CLI::ExistingFile);
  auto* pc = rep->add_option("--compensated-plan", ro->plan_c, "The compensated plan (iso9283 plan --compensate)")->check(CLI::ExistingFile);
  auto* mc = rep->add_option("--compensated", ro->measurements_c, "Its measurements")->check(CLI::ExistingFile);
  pc->needs(mc);
  mc->needs(pc);
  rep->add_option("--calibration", ro->calibration, "The calibration given to plan (its registration maps tracker into base frame)")
      ->check(CLI::ExistingFile);
  auto rep_robot = robot_option(*rep, ro->robot, "Without --calibration: the robot description given to plan");
  rep->add_option("--json", ro->json, "Also write the results as JSON (for the report page)");
  rep->callback([ro, rep_robot, &run] {
    run = [ro, rep_robot] {
      std::optional<io::Calibration> c;
      if (!ro->calibration.empty()) c = io::load_calibration(ro->calibration);
      const auto reg = registration(*rep_robot, c);
      const Eigen::Isometry3d T = calib::tracker_from_base(reg.nominal);
      const auto evaluate = [&](const std::string& plan_path, const std::string& m_path) {
        const auto rows = iso::plan_from(io::read_csv(plan_path));
        int missing = 0, others = 0;
        // The commanded orientation of a 6-DoF probe: where the registered nominal model (what the
        // controller believes it commands) puts the calibration's probe at the planned joints.
        std::function<Matrix3d(const JointVector&)> commanded;
        if (c && c->tool.probe) {
          commanded = [model = KinematicModel(c->robot.structure(), c->nominal_registered), tool = c->tool](const JointVector& q) {
            return calib::predicted_orientation(model, tool, q);
          };
        }
        const auto visits = iso::measured_visits(rows, plan_path, io::read_csv(m_path), T, &missing, &others, commanded);
        if (others) {
          std::fprintf(stderr, "iso9283 report: %s: %d rows of further reflectors (smr > 0) skipped; the pose is the chain's reflector's\n",
                       m_path.c_str(), others);
        }
        if (missing) {
          std::fprintf(stderr, "iso9283 report: %s: %d of %zu planned visits are not measured; evaluated on the others\n", m_path.c_str(),
                       missing, rows.size());
        }
        return iso::evaluate(visits);
      };
      const auto a = evaluate(ro->plan, ro->measurements);
      std::optional<iso::Result> b;
      if (!ro->plan_c.empty()) {
        b = evaluate(ro->plan_c, ro->measurements_c);
        for (int k = 0; k < 5; ++k) {
          if ((a.poses[k].commanded_base_m - b->poses[k].commanded_base_m).norm() > 1e-9) {
            throw Error("iso9283 report: P" + std::to_string(k + 1) + " of " + ro->plan_c + " is not P" + std::to_string(k + 1) + " of " +
                        ro->plan + ": the two plans must share the cube");
          }
        }
      }
      std::printf("%s", format_iso9283(a, b ? &*b : nullptr, reg.source).c_str());
      if (!ro->json.empty()) {
        const bool rot = std::any_of(a.poses.begin(), a.poses.end(), [](const auto& p) { return p.orientation; });
        nlohmann::json j{{"standard", rot ? "ISO 9283:1998, positions and orientations" : "ISO 9283:1998, positions only"}, {"frame", "robot base, " + reg.source}, {"uncompensated", to_json(a)}};
        if (b) j["compensated"] = to_json(*b);
        std::ofstream f(ro->json);
        if (!f) throw Error("iso9283 report: cannot write " + ro->json);
        f << j.dump(2) << "\n";
      }
      return 0;
    };
  });
}

}  // namespace pa10::tools
