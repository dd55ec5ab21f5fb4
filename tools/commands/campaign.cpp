// pa10cal campaign: measure a point set (targets or postures), resumable.
#include "commands.hpp"
#include "pa10/calib/identification.hpp"
#include "pa10/experiments/embedded.hpp"
#include "pa10/io/tool_io.hpp"
#include "pa10/runtime/campaign.hpp"

#include <cstdio>
#include <memory>

namespace pa10::tools {
namespace {
struct Opts {
  std::string targets, joints, out, tool;
  Frame frame = Frame::kTracker;
  double max_drift_mm = 0;
  bool resume = false;
  runtime::CampaignOptions c;
  experiments::EmbeddedOptions e;
};

int campaign(Opts& o, const RobotDescription& robot) {
  const auto& stop = stop_on_signals();
  std::vector<runtime::CampaignPoint> points;
  if (!o.joints.empty()) {
    points = runtime::points_from_joints(robot, io::read_csv(o.joints));
  } else if (!o.targets.empty()) {
    points = runtime::points_from_targets(robot, in_tracker_frame(robot, io::positions_from(io::read_csv(o.targets)), o.frame));
  } else {
    throw Error("campaign: give --targets or --joints");
  }
  runtime::CampaignOptions c = o.c;
  c.drift_reference = robot.reference_posture_rad;
  if (o.max_drift_mm > 0) c.max_drift_m = o.max_drift_mm * 1e-3;
  if (!o.tool.empty()) {
    const io::Tool tool = io::load_tool_yaml(o.tool);
    c.targets = runtime::campaign_targets(tool);
    // The beam goes where the nominal model puts each reflector (the tracker's capture radius
    // covers the nominal model's error).
    c.aim = [nominal = robot.nominal_model(), tool](int smr, const JointVector& q) { return calib::predicted_position(nominal, tool, smr, q); };
    o.e.tool = tool;
  }
  const auto conn = experiments::connect(robot, c.run, o.e, true);
  const auto r = runtime::run_campaign(points, o.out, o.resume, conn.link, c, stop);
  std::printf("campaign: %d measured, %d already in the file, %d failed, %.1f s%s\n", r.measured, r.skipped, r.failed, r.seconds,
              r.interrupted ? " (interrupted: resume with --resume)" : "");
  if (c.drift_check_every > 0) {
    std::printf("campaign: %d drift checks, the largest %.4f mm from the campaign's first%s\n", r.drift_checks, r.max_drift_m * 1e3,
                r.drift_exceeded ? " (above --max-drift-mm: the campaign stopped)" : "");
  }
  if (r.drift_exceeded) return 3;
  return r.interrupted ? 130 : (r.failed ? 1 : 0);
}
}  // namespace

CLI::App* add_campaign(CLI::App& app, Action& run) {
  auto o = std::make_shared<Opts>();
  o->e.twin_path = shipped_twin();
  auto* cp = app.add_subcommand(
      "campaign",
      "Measure a point set: for each target, nominal IK, a smooth joint trajectory (velocity/acceleration limits) streamed "
      "at 2 ms over CAN, settle detection, a stationary tracker measurement (averaged, bounded spread, retried), then the "
      "row appended and fsync'ed. Ctrl-C holds the arm and brings it to servo-off; --resume continues without measuring "
      "a point twice. --can loopback runs the controller and tracker emulators inside the process.");
  auto robot = robot_option(*cp, "Robot description; on --can loopback the twin's errors are applied to it");
  auto* tg = cp->add_option("--targets", o->targets, "Targets CSV (x_mm,y_mm,z_mm), solved by the nominal IK");
  cp->add_option("--joints", o->joints, "Postures CSV (q1_rad..qN_rad), driven as they are (e.g. `select-points --candidates` output)")
      ->excludes(tg);
  add_frame_option(*cp, o->frame, "Frame of the targets");
  add_run_options(*cp, o->c.run, "loopback (the embedded emulators), vcan0, can0, …");
  add_embedded_options(*cp, o->e);
  cp->add_option("--out", o->out, "Measurements CSV (point_id, q1_rad..qN_rad, x_mm..z_mm)")->required();
  cp->add_flag("--resume", o->resume, "Continue an interrupted campaign in --out");
  cp->add_option("--tool", o->tool,
                 "Tool file (docs/file-formats.md): measure each of its reflectors at every point (the beam pointed at the "
                 "nominal prediction), or its 6-DoF probe; one row per reading. On --can loopback the twin carries it")
      ->check(CLI::ExistingFile);
  cp->add_option("--drift-check-every", o->c.drift_check_every,
                 "Every N points (and at the start and the end) return to the robot's reference posture and measure it; rows "
                 "marked drift_check, point ids -1, -2, ... (0: none)")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  cp->add_option("--max-drift-mm", o->max_drift_mm,
                 "With --drift-check-every: end the campaign (arm held and switched off, exit 3) when a check is farther than this "
                 "from the first (0: no bound)")
      ->check(CLI::NonNegativeNumber);
  cp->callback([o, cp, robot, &run] {
    // An explicit --robot is the arm; the twin (--can loopback) carries its errors on that arm.
    o->e.twin_of_robot = cp->count("--robot") > 0;
    run = [o, robot] { return campaign(*o, robot->load()); };
  });
  return cp;
}

}  // namespace pa10::tools
