// pa10cal campaign / demo.
#include "pa10/runtime/campaign.hpp"
#include "commands.hpp"
#include "pa10/experiments/embedded.hpp"
#include "pa10/experiments/experiment.hpp"
#include "pa10/experiments/report.hpp"
#include "pa10/runtime/rt_loop.hpp"
#include "pa10/experiments/soak.hpp"
#include "pa10/calib/iso9283.hpp"
#include "pa10/calib/pipeline.hpp"
#include "pa10/io/robot_io.hpp"
#include "pa10/io/tool_io.hpp"
#include "pa10/calib/identification.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/errors.hpp"

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>

namespace pa10::tools {
using namespace experiments;
using namespace runtime;


namespace {
std::atomic<bool> g_stop{false};
void on_sigint(int) { g_stop = true; }

std::vector<CampaignPoint> points_from_targets(const RobotDescription& robot, const std::vector<Vector3d>& targets) {
  const KinematicModel nominal = robot.nominal_model();
  const JointLimits lim{robot.lower_limits(), robot.upper_limits()};
  std::vector<CampaignPoint> pts;
  int id = 0;
  for (const auto& t : targets) {
    const auto ik = solve_position_ik(nominal, lim, t, robot.reference_posture_rad, robot.reference_posture_rad);
    if (ik.status != IkStatus::kConverged) throw Error("campaign: target " + std::to_string(id) + " unreachable by the nominal IK");
    pts.push_back({id++, ik.q_rad});
  }
  return pts;
}

/// Postures straight from a joints CSV (e.g. `select-points --candidates` output); each must lie
/// within the joint limits. Ids are the row numbers, so --resume works on the same file.
std::vector<CampaignPoint> points_from_joints(const RobotDescription& robot, const io::CsvTable& t) {
  const auto q = io::joints_from(t, robot);
  const JointVector lo = robot.lower_limits(), hi = robot.upper_limits();
  std::vector<CampaignPoint> pts;
  for (std::size_t i = 0; i < q.size(); ++i) {
    for (int j = 0; j < robot.joint_count(); ++j) {
      if (q[i][j] < lo[j] || q[i][j] > hi[j]) {
        throw FileError(t.origin, t.lines[i], "q" + std::to_string(j + 1) + "_rad",
                        "outside the joint limits [" + std::to_string(lo[j]) + ", " + std::to_string(hi[j]) + "] of " + robot.name);
      }
    }
    pts.push_back({static_cast<int>(i), q[i]});
  }
  return pts;
}
}  // namespace

void add_campaign_commands(CLI::App& app, Action& run) {
  struct Opts {
    RobotSource robot, demo_robot;
    std::string targets, joints, out, frame = "tracker", report = "report", tool;
    double max_drift_mm = 0;
    bool resume = false;
    int iso_cycles = 10;
    CampaignOptions c;
    EmbeddedOptions e;
  };
  auto o = std::make_shared<Opts>();
  o->robot.path = shipped_robot("pa10-7c");
  o->e.twin_path = shipped_twin();
  auto* cp = app.add_subcommand(
      "campaign",
      "Measure a point set: for each target, nominal IK, a smooth joint trajectory (velocity/acceleration limits) streamed "
      "at 2 ms over CAN, settle detection, a stationary tracker measurement (averaged, bounded spread, retried), then the "
      "row appended and fsync'ed. Ctrl-C holds the arm and brings it to servo-off; --resume continues without measuring "
      "a point twice. --can loopback runs the controller and tracker emulators inside the process.");
  add_robot_options(*cp, o->robot, "Robot description; on --can loopback the twin's errors are applied to it");
  auto* tg = cp->add_option("--targets", o->targets, "Targets CSV (x_mm,y_mm,z_mm), solved by the nominal IK");
  cp->add_option("--joints", o->joints,
                 "Postures CSV (q1_rad..qN_rad), driven as they are (e.g. `select-points --candidates` output)")
      ->excludes(tg);
  cp->add_option("--frame", o->frame, "Frame of the targets: tracker or base")->check(CLI::IsMember({"tracker", "base"}))->capture_default_str();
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
  cp->callback([o, cp, &run] {
    // An explicit --robot is the arm; the twin (--can loopback) carries its errors on that arm.
    o->e.twin_of_robot = cp->count("--robot") > 0;
    run = [o] {
      std::signal(SIGINT, on_sigint);
      std::signal(SIGTERM, on_sigint);
      const auto robot = o->robot.load();
      std::vector<CampaignPoint> points;
      if (!o->joints.empty()) {
        points = points_from_joints(robot, io::read_csv(o->joints));
      } else if (!o->targets.empty()) {
        auto t = io::positions_from(io::read_csv(o->targets));
        if (o->frame == "base") t = calib::transform(calib::tracker_from_base(robot.nominal_parameters()), t);
        points = points_from_targets(robot, t);
      } else {
        throw Error("campaign: give --targets or --joints");
      }
      CampaignOptions c = o->c;
      c.drift_reference = robot.reference_posture_rad;
      if (o->max_drift_mm > 0) c.max_drift_m = o->max_drift_mm * 1e-3;
      if (!o->tool.empty()) {
        const io::Tool tool = io::load_tool_yaml(o->tool);
        c.targets = campaign_targets(tool);
        // The beam goes where the nominal model puts each reflector (the tracker's capture radius
        // covers the nominal model's error).
        c.aim = [nominal = robot.nominal_model(), tool](int smr, const JointVector& q) {
          return calib::predicted_position(nominal, tool, smr, q);
        };
        o->e.tool = tool;
      }
      const auto conn = connect(robot, c.run, o->e, true);
      const auto r = run_campaign(points, o->out, o->resume, conn.link, c, g_stop);
      std::printf("campaign: %d measured, %d already in the file, %d failed, %.1f s%s\n", r.measured, r.skipped, r.failed, r.seconds,
                  r.interrupted ? " (interrupted: resume with --resume)" : "");
      if (c.drift_check_every > 0) {
        std::printf("campaign: %d drift checks, the largest %.4f mm from the campaign's first%s\n", r.drift_checks, r.max_drift_m * 1e3,
                    r.drift_exceeded ? " (above --max-drift-mm: the campaign stopped)" : "");
      }
      if (r.drift_exceeded) return 3;
      return r.interrupted ? 130 : (r.failed ? 1 : 0);
    };
  });

  struct SoakOpts {
    std::string robot = shipped_robot("pa10-7c"), targets, out;
    SoakOptions s;
    int min_points = 0;
    double max_spontaneous = 1.0;
  };
  auto sko = std::make_shared<SoakOpts>();
  sko->s.campaign.run.can = "vcan0";
  sko->s.campaign.run.max_velocity_rad_s = 0.5;
  sko->s.embedded.twin_path = shipped_twin();
  auto* sk = app.add_subcommand(
      "soak",
      "Fault soak: campaign passes over --targets while a seeded injector sends --faults faults (CAN drops, corruption, "
      "bus-off, late/out-of-range/out-of-sequence feedback; tracker beam breaks, no reflector, disconnects) through the "
      "emulators' test hook. Over SocketCAN against the emulator processes (real time), or --can loopback on the embedded "
      "arm in simulated time (deterministic for a seed). Every fault that stops the arm ends the run (held, servo off) and "
      "the soak resumes it. Prints the faults, the runs and their causes (attributed to an injected fault or spontaneous), "
      "and the points lost or measured twice (exit 1 unless both are 0 and the --min-points / --max-spontaneous bounds hold).");
  auto sk_robot = robot_option(*sk, sko->robot, "Robot description");
  sk->add_option("--targets", sko->targets, "Targets CSV (x_mm,y_mm,z_mm, tracker frame)")->required();
  sk->add_option("--out", sko->out, "Measurements CSV (replaced)")->required();
  add_run_options(*sk, sko->s.campaign.run, "SocketCAN interface with the emulator processes on it, or loopback (simulated time)");
  sk->add_option("--twin", sko->s.embedded.twin_path, "Digital twin of the embedded arm (--can loopback)")->capture_default_str();
  sk->add_option("--faults", sko->s.faults, "Faults to inject")->check(CLI::Range(1, 1000000))->capture_default_str();
  sk->add_option("--seed", sko->s.seed, "Injector seed")->capture_default_str();
  sk->add_option("--gap-min", sko->s.min_gap_cycles, "Fewest streamed cycles between two faults")->check(CLI::Range(1, 100000))->capture_default_str();
  sk->add_option("--gap-max", sko->s.max_gap_cycles, "Most streamed cycles between two faults")->check(CLI::Range(1, 100000))->capture_default_str();
  sk->add_option("--capture", sko->s.capture_path, "--can loopback: write every frame of the bus here (candump -L format)");
  sk->add_option("--min-points", sko->min_points, "Fail unless at least this many points were measured")->capture_default_str();
  sk->add_option("--max-spontaneous", sko->max_spontaneous, "Fail if more than this share of the runs stopped without an injected fault")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  sk->add_option("--max-seconds", sko->s.max_seconds, "Give up after this long")->capture_default_str();
  sk->callback([sko, sk_robot, &run] {
    run = [sko, sk_robot] {
      std::signal(SIGINT, on_sigint);
      std::signal(SIGTERM, on_sigint);
      if (sko->s.min_gap_cycles > sko->s.max_gap_cycles) throw Error("soak: --gap-min is larger than --gap-max");
      const auto robot = sk_robot->load();
      const auto t = io::positions_from(io::read_csv(sko->targets));
      const auto r = run_soak(robot, points_from_targets(robot, t), sko->out, sko->s, g_stop);
      std::printf("%s", format_soak(r).c_str());
      const double spont = r.runs ? static_cast<double>(r.spontaneous) / r.runs : 0.0;
      bool ok = r.lost == 0 && r.duplicated == 0 && r.injected >= sko->s.faults;
      if (r.points_in_file < sko->min_points) {
        std::printf("soak: FAIL: %d points measured, fewer than --min-points %d\n", r.points_in_file, sko->min_points);
        ok = false;
      }
      if (spont > sko->max_spontaneous) {
        std::printf("soak: FAIL: %.1f %% of the runs stopped spontaneously, more than --max-spontaneous %.1f %%\n", 100 * spont,
                    100 * sko->max_spontaneous);
        ok = false;
      }
      return ok ? 0 : 1;
    };
  });

  auto* demo = app.add_subcommand(
      "demo",
      "The one-command demo on the embedded default: campaign on the 100 grid points (controller and tracker emulators "
      "in-process, CAN loopback, tracker on 127.0.0.1 TCP) -> calibration with every method -> Trials 1-3 executed on the "
      "emulated arm with each method's compensation and measured by the emulated tracker -> the Table II equivalent and a "
      "report folder (index.html with plots).");
  demo->add_option("--report", o->report, "Report folder")->capture_default_str();
  add_robot_options(*demo, o->demo_robot,
                    "The demo's arm, any serial arm (default: the twin's robot, the PA10-7C); the twin's errors are applied to it");
  demo->add_option("--iso-cycles", o->iso_cycles,
                   "ISO 9283 cycles measured before and after the shipped compensation (0: skip; the standard asks for 30, "
                   "`pa10cal iso9283` runs those)")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  add_run_options(*demo, o->c.run,
                  "loopback (the embedded emulators), or a SocketCAN interface with pa10-controller-emulator and "
                  "pa10-tracker-emulator running as processes on it (give --tracker then)");
  add_embedded_options(*demo, o->e);
  demo->callback([o, &run] {
    run = [o] {
      std::signal(SIGINT, on_sigint);
      std::signal(SIGTERM, on_sigint);
      const auto t0 = std::chrono::steady_clock::now();
      // The demo's arm: --robot with the twin's errors on it, else the twin's own robot.
      o->e.twin_of_robot = !o->demo_robot.path.empty();
      const auto robot = o->e.twin_of_robot ? o->demo_robot.load() : io::load_robot_yaml(vcan::load_twin_config(o->e.twin_path).robot_path);
      const std::string arm_label = robot.name + " (" + std::to_string(robot.joint_count()) + " joints)";
      // Every set of the demo lies in the arm's working box (the PA10's: the paper's volume).
      const RobotDescription::Box box = calib::working_box(robot);
      std::filesystem::create_directories(o->report);
      CampaignOptions c = o->c;
      c.run.readings = 3;
      c.run.quiet = false;
      c.run.max_velocity_rad_s = 2.0;  // the demo moves briskly; the emulated joints allow twice this
      c.run.max_acceleration_rad_s2 = 10.0;
      const auto T = calib::tracker_from_base(robot.nominal_parameters());
      const std::string grid_csv = o->report + "/grid_measurements.csv";
      std::filesystem::remove(grid_csv);
      if (c.run.can != "loopback" && c.run.tracker.empty()) throw Error("demo: with --can " + c.run.can + " give --tracker tcp://HOST:PORT");
      std::printf("demo: %s, working box [%.0f %.0f %.0f] .. [%.0f %.0f %.0f] mm (base frame)\n", arm_label.c_str(), box.lo_m.x() * 1e3,
                  box.lo_m.y() * 1e3, box.lo_m.z() * 1e3, box.hi_m.x() * 1e3, box.hi_m.y() * 1e3, box.hi_m.z() * 1e3);
      std::printf("demo: 1/3 campaign on the 100-point teaching grid (CAN %s%s, tracker %s)\n", c.run.can.c_str(),
                  c.run.can == "loopback" ? (o->e.wall_clock ? ", wall clock" : ", simulated time") : "",
                  c.run.tracker.empty() ? "tcp://127.0.0.1 (embedded)" : c.run.tracker.c_str());
      std::fflush(stdout);
      const auto grid = [&] {
        const auto conn = connect(robot, c.run, o->e, true);
        return run_campaign(points_from_targets(robot, calib::transform(T, calib::teaching_grid_base(box))), grid_csv, false, conn.link, c, g_stop);
      }();
      if (grid.interrupted) return 130;
      std::printf("demo: %d points measured in %.1f s -> %s\n", grid.measured, grid.seconds, grid_csv.c_str());
      std::printf("demo: 2/3 calibration: geometric, Method I, Method II network, residual model; 5-fold cross-validation\n");
      std::vector<io::Calibration> cals{calib::nominal_calibration(robot, grid.rows)};
      for (const std::string& m : calib::calibration_methods()) {
        calib::CalibrateOptions co;
        co.method = m;
        cals.push_back(calib::calibrate(robot, grid.rows, co));
      }
      // What --method auto would ship: the cross-validation of every method on the grid.
      io::CrossValidation cv = calib::cross_validate(robot, grid.rows, calib::CalibrateOptions{}, calib::calibration_methods());
      calib::decide_shipped(cv);
      std::printf("demo: cross-validation ships %s (%s)\n", cv.shipped.c_str(), cv.reason.c_str());
      for (auto& cal : cals) {
        if (cal.method == cv.shipped) cal.fit.cross_validation = cv;
        if (cal.method != "nominal") io::save_calibration(o->report + "/calibration_" + cal.method + ".json", cal);
      }
      std::printf("demo: 3/3 trials on the emulated arm, commands from each method's compensator\n");
      ExperimentResult er;
      er.calibrations = cals;
      std::vector<ReportRtRun> rt_stats;
      const io::FitSummary& g = *io::find_method(cals, "geometric").fit.geometric;
      er.effective_rank_geometric = g.effective_rank;
      er.geometric_candidates = g.candidates;
      er.unidentifiable_geometric = g.unidentifiable;
      er.geometric_seconds = g.seconds;
      for (const auto& cal : cals) {
        if (cal.fit.network) er.network_seconds = cal.fit.network->seconds;
      }
      for (int trial = 1; trial <= 3; ++trial) {
        const auto targets = calib::transform(T, calib::trial_circle_base(box, trial));
        for (const auto& cal : cals) {
          // The trial is a Cartesian program through the circle, executed by the real-time loop
          // with this method's compensator correcting every 2 ms cycle; it stops to measure at
          // every 4th of the 100 circle points (25 per trial and method: the demo stays under 2
          // minutes; `pa10cal experiment` evaluates all 100 directly on the twin).
          const auto params = io::make_compensator_params(cal);
          const auto program = program_through(targets, 0.4, 4);
          RtOptions ro;
          ro.run = c.run;
          ro.run.quiet = true;
          ro.policy = RtPolicy::kIgnore;
          EmbeddedOptions eo = o->e;
          eo.seed = o->e.seed * 100u + static_cast<unsigned>(trial);
          eo.sim_pace = 0;  // nobody watches a trial, only its numbers: simulated time as fast as it computes
          const std::string stem = o->report + "/trial" + std::to_string(trial) + "_" + cal.method;
          ro.measurements_csv = stem + ".csv";
          ro.log_csv = stem + "_cycles.csv";
          std::filesystem::remove(ro.measurements_csv);
          const auto conn = connect(robot, ro.run, eo, true);
          const auto r = run_program(params, program, conn.link, ro, g_stop);
          if (g_stop) return 130;
          if (!r.completed) std::printf("demo: trial %d, %s: %s\n", trial, cal.method.c_str(), r.abort_reason.c_str());
          TrialErrors te;
          te.method = cal.method;
          te.trial = trial;
          for (const auto& st : r.stops) {
            if (st.ok) {
              te.errors_m.push_back((st.measured_m - targets[static_cast<std::size_t>(st.point_id)]).norm());
            } else {
              ++te.refused;
            }
          }
          te.refused += static_cast<int>(r.refused);
          const auto st = calib::error_stats(te.errors_m);
          te.mean_m = st.mean;
          te.max_m = st.max;
          rt_stats.push_back({trial, cal.method, r});
          er.trials.push_back(te);
        }
        std::printf("demo: trial %d done\n", trial);
        std::fflush(stdout);
      }
      std::printf("%s", format_table(er).c_str());
      // The real-time loop's own numbers for every trial run.
      const bool simulated = c.run.can == "loopback" && !o->e.wall_clock;
      std::string rt_table = "Real-time loop (" + std::to_string(c.run.can == "loopback" ? fw::kCycleUs : c.run.cycle_us) + " us cycle, CAN " +
                             c.run.can +
                             (simulated ? "; simulated time: periods exact by construction, compensator times measured):\n"
                                        : "; this machine is not a real-time one):\n") +
                             "trial method      cycles  period p99/max [us]  overruns  missed fb  compensator median/p99/max [us]\n";
      for (const auto& x : rt_stats) {
        char b[256];
        std::snprintf(b, sizeof b, "%5d %-10s %7ld  %8.0f /%8.0f  %8ld  %9ld  %6.2f /%6.2f /%7.2f%s\n", x.trial, x.method.c_str(), x.r.cycles,
                      x.r.period_us.p99, x.r.period_us.max, x.r.overruns, x.r.missed_feedback, x.r.compensator_us.median,
                      x.r.compensator_us.p99, x.r.compensator_us.max, x.r.completed ? "" : "  ABORTED");
        rt_table += b;
      }
      std::printf("%s", rt_table.c_str());
      // ISO 9283 with the shipped calibration: the uncompensated and the compensated plan.
      std::optional<calib::iso9283::Result> iso_before, iso_after;
      if (o->iso_cycles >= 2) {
        namespace iso = calib::iso9283;
        const auto& shipped = io::find_method(cals, cv.shipped);
        std::printf("demo: ISO 9283, %d cycles of P1-P5 before and after the %s compensation\n", o->iso_cycles, cv.shipped.c_str());
        std::fflush(stdout);
        iso::PlanOptions s;
        s.robot = robot;
        s.registration = shipped.nominal_registered;
        s.cube = iso::cube_in(box);
        s.cycles = o->iso_cycles;
        const auto shipped_params = std::make_unique<CompensatorParams>(io::make_compensator_params(shipped));
        for (int k = 0; k < 2; ++k) {
          s.compensator = k ? shipped_params.get() : nullptr;
          const auto plan = iso::make_plan(s);
          const std::string stem = o->report + (k ? "/iso9283_compensated" : "/iso9283_uncompensated");
          iso::write_plan(stem + "_plan.csv", plan, k ? "joints: compensated (" + cv.shipped + ")" : "joints: nominal IK");
          std::vector<CampaignPoint> pts;
          for (const auto& r : plan) pts.push_back({r.visit, r.q_rad});
          std::filesystem::remove(stem + ".csv");
          EmbeddedOptions ie = o->e;
          ie.sim_pace = 0;  // (as the trials: the same simulated run, not held back to the wall clock)
          const auto conn = connect(robot, c.run, ie, true);
          const auto cr = run_campaign(pts, stem + ".csv", false, conn.link, c, g_stop);
          if (cr.interrupted) return 130;
          auto res = iso::evaluate(iso::measured_visits(plan, stem + "_plan.csv", io::read_csv(stem + ".csv"),
                                                        calib::tracker_from_base(s.registration)));
          (k ? iso_after : iso_before) = res;
        }
        std::printf("%s", format_iso9283(*iso_before, &*iso_after, "the calibration's registration").c_str());
      }
      const std::string png = write_fig10(er, o->report);
      // OI vs error (paper Fig. 12/13) for k = 8: random sets, GA stages, the grid.
      std::printf("demo: OI vs verification error for 8-point sets (GA, 1000 generations)\n");
      std::fflush(stdout);
      SelectionExperimentOptions so;
      so.twin_path = o->e.twin_path;
      if (o->e.twin_of_robot) so.robot = robot;
      so.seed = o->e.seed;
      so.ks = {8};
      so.quiet = true;
      const auto sel = run_selection_experiment(so);
      const auto figs = write_fig12_13(sel, o->report);
      const std::string sel_table = format_selection_table(sel);
      std::printf("%s", sel_table.c_str());
      // Error histograms (Trial 1).
      {
        std::ofstream h(o->report + "/hist.gp");
        h << "set terminal pngcairo size 800,450 noenhanced\nset output '" << o->report << "/histogram_trial1.png'\n"
          << "set datafile separator ','\nset title 'Trial 1 error histogram (emulated arm)'\nset xlabel 'error [mm]'\n"
          << "set ylabel 'points'\nset style fill transparent solid 0.4\nbinwidth=0.02\nbin(x)=binwidth*floor(x/binwidth)\n"
          << "set xrange [0:0.8]\nplot ";
        bool first = true;
        for (const std::string& m : calib::calibration_methods()) {
          h << (first ? "'" + o->report + "/fig10_trial1.csv'" : std::string(", ''")) << " every ::1 using (bin(column('" << m
            << "_mm'))):(1.0) smooth freq with boxes title '" << calib::method_label(m) << "'";
          first = false;
        }
        h << "\n";
      }
      if (std::system(("gnuplot '" + o->report + "/hist.gp' 2>/dev/null").c_str()) != 0) std::fprintf(stderr, "demo: gnuplot failed\n");
      {
        ReportInput ri;
        ri.title = "pa10cal demo: " + arm_label + ", digital twin";
        const bool pa10_can = c.run.can != "loopback" || o->e.arm == "pa10-can" || (o->e.arm == "auto" && robot.pa10_can());
        ri.setup = "The arm: " + arm_label + ", its digital twin (" + display_path(o->e.twin_path) + "). A measurement campaign on 100 teaching "
                   "points (a 5 x 5 x 4 grid over the working box) through " +
                   (pa10_can ? "the PA10 driver (controller emulator on CAN " + c.run.can + ")"
                             : std::string("the embedded simulated arm (no bus; simulated time)")) +
                   " and the emulated SMART310 laser tracker; every method calibrated on them; Trials 1-3 (circles in the "
                   "working box) executed by the real-time loop with each method's compensation, measured by the tracker at every "
                   "4th of the 100 circle points (25 poses per trial and method).";
        ri.experiment = &er;
        ri.shipped_label = cv.shipped;
        ri.rt = rt_stats;
        ri.rt_note = simulated ? "Simulated time: the 2 ms periods are exact by construction; the compensator times are "
                                 "measured on the real clock."
                               : "This machine is not a real-time one: periods are what it delivered.";
        ri.selection = &sel;
        ri.figures = {{"fig10_trial1.png", "Fig. 10: position error along the Trial 1 circle for each method (log scale)."},
                      {"histogram_trial1.png", "Trial 1 error histograms of every method."},
                      {"fig12.png", "Fig. 12: observability O1 of 8-point sets against the Trial 1 error of a geometric "
                                    "calibration from them (random sets, the GA's stages, the grid)."},
                      {"fig13.png", "Fig. 13: the GA's 8 measuring points in the workspace."}};
        if (iso_before && iso_after) {
          ri.iso_before = &*iso_before;
          ri.iso_after = &*iso_after;
          const auto cube = calib::iso9283::cube_in(box);
          char where[160];
          std::snprintf(where, sizeof where, "a %.0f mm cube centred at (%.0f, %.0f, %.0f) mm", cube.side_m * 1e3, cube.center_base_m.x() * 1e3,
                        cube.center_base_m.y() * 1e3, cube.center_base_m.z() * 1e3);
          ri.iso_note = "The five ISO 9283 test poses on the diagonal plane of " + std::string(where) +
                        " (base frame), " + std::to_string(o->iso_cycles) + " cycles each measured by the campaign with the "
                        "nominal IK's joints (uncompensated) and with the joints compensated by the shipped calibration (" + cv.shipped +
                        "); the standard asks for 30 cycles (`pa10cal iso9283`).";
        }
        ri.data_files = {"grid_measurements.csv"};
        for (const std::string& m : calib::calibration_methods()) ri.data_files.push_back("calibration_" + m + ".json");
        ri.data_files.push_back("fig10_trial1.csv");
        if (iso_before) {
          for (const char* f : {"iso9283_uncompensated_plan.csv", "iso9283_uncompensated.csv", "iso9283_compensated_plan.csv",
                                "iso9283_compensated.csv"}) {
            ri.data_files.push_back(f);
          }
        }
        write_report(ri, o->report);
      }
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf("demo: report in %s/index.html (%.0f s)%s\n", o->report.c_str(), secs, png.empty() ? " (gnuplot missing: no plots)" : "");
      return 0;
    };
  });
}

}  // namespace pa10::tools
