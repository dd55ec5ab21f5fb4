#include "pa10/experiments/demo.hpp"

#include "pa10/calib/identification.hpp"
#include "pa10/calib/iso9283.hpp"
#include "pa10/calib/pipeline.hpp"
#include "pa10/calib/program_filter.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/compensator/ik.hpp"
#include "pa10/compensator/log.hpp"
#include "pa10/compensator/rotation.hpp"
#include "pa10/compensator/text.hpp"
#include "pa10/experiments/experiment.hpp"
#include "pa10/experiments/plot.hpp"
#include "pa10/experiments/report.hpp"
#include "pa10/io/robot_io.hpp"
#include "pa10/io/robot_program.hpp"
#include "pa10/io/text_file.hpp"
#include "pa10/runtime/rt_loop.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

namespace pa10::experiments {
namespace {
using runtime::CampaignOptions;
using runtime::CampaignResult;
namespace iso = calib::iso9283;

/// What every step of the demo shares: the arm, its working box, the campaign's settings.
struct Demo {
  const DemoOptions& o;
  const TextSink& out;
  const std::atomic<bool>& stop;
  EmbeddedOptions e;
  RobotDescription robot;
  std::string arm_label;
  RobotDescription::Box box;  ///< every set of the demo lies in it (the PA10's: the paper's volume)
  CampaignOptions c;
  Eigen::Isometry3d T;        ///< tracker <- base, nominal
};

/// Step 1: the campaign on the teaching grid.
CampaignResult grid_campaign(Demo& d) {
  const std::string grid_csv = d.o.report_dir + "/grid_measurements.csv";
  std::filesystem::remove(grid_csv);
  const auto& run = d.c.run;
  d.out(format_text("demo: 1/3 campaign on the 100-point teaching grid (CAN %s%s, tracker %s)\n", run.can.c_str(),
                      run.can == "loopback" ? (d.e.wall_clock ? ", wall clock" : ", simulated time") : "",
                      run.tracker.empty() ? "tcp://127.0.0.1 (embedded)" : run.tracker.c_str()));
  const auto conn = connect(d.robot, run, d.e, true);
  const auto points = runtime::points_from_targets(d.robot, calib::transform(d.T, calib::teaching_grid_base(d.box)));
  return runtime::run_campaign(points, grid_csv, false, conn.link, d.c, d.stop);
}

/// Step 2: every method on the grid, and what --method auto would ship (its cross-validation
/// kept with the shipped method's calibration); the calibrations written to the report folder.
std::vector<io::Calibration> calibrate_all(const Demo& d, const std::vector<io::Measurement>& rows, io::CrossValidation& cv) {
  d.out("demo: 2/3 calibration: geometric, Method I, Method II network, residual model; 5-fold cross-validation\n");
  std::vector<io::Calibration> cals{calib::nominal_calibration(d.robot, rows)};
  for (const std::string& m : calib::calibration_methods()) {
    calib::CalibrateOptions co;
    co.method = m;
    cals.push_back(calib::calibrate(d.robot, rows, co));
  }
  cv = calib::cross_validate(d.robot, rows, calib::CalibrateOptions{}, calib::calibration_methods());
  calib::decide_shipped(cv);
  d.out(format_text("demo: cross-validation ships %s (%s)\n", cv.shipped.c_str(), cv.reason.c_str()));
  for (auto& cal : cals) {
    if (cal.method == cv.shipped) cal.fit.cross_validation = cv;
    if (cal.method != "nominal") io::save_calibration(d.o.report_dir + "/calibration_" + cal.method + ".json", cal);
  }
  return cals;
}

/// One trial with one method's compensation: a Cartesian program through the circle, executed by
/// the real-time loop with the compensator correcting every 2 ms cycle, stopping to measure at
/// every 4th of the 100 circle points (25 per trial and method: the demo stays under 2 minutes;
/// `pa10cal experiment` evaluates all 100 directly on the twin).
TrialErrors run_trial(const Demo& d, int trial, const io::Calibration& cal, const std::vector<Vector3d>& targets, runtime::RtResult& r) {
  const auto params = io::make_compensator_params(cal);
  const auto program = runtime::program_through(targets, 0.4, 4);
  runtime::RtOptions ro;
  ro.run = d.c.run;
  ro.run.quiet = true;
  ro.policy = runtime::RtPolicy::kIgnore;
  EmbeddedOptions eo = d.e;
  eo.seed = d.e.seed * 100u + static_cast<unsigned>(trial);
  eo.sim_pace = 0;  // nobody watches a trial, only its numbers: simulated time as fast as it computes
  const std::string stem = d.o.report_dir + "/trial" + std::to_string(trial) + "_" + cal.method;
  ro.measurements_csv = stem + ".csv";
  ro.log_csv = stem + "_cycles.csv";
  std::filesystem::remove(ro.measurements_csv);
  const auto conn = connect(d.robot, ro.run, eo, true);
  r = runtime::run_program(params, program, conn.link, ro, d.stop);
  TrialErrors te;
  te.method = cal.method;
  te.trial = trial;
  if (d.stop) return te;
  if (!r.completed) d.out(format_text("demo: trial %d, %s: %s\n", trial, cal.method.c_str(), r.abort_reason.c_str()));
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
  return te;
}

/// Step 3: Trials 1-3 with every method; false when interrupted.
bool run_trials(const Demo& d, ExperimentResult& er, std::vector<ReportRtRun>& rt_stats) {
  d.out("demo: 3/3 trials on the emulated arm, commands from each method's compensator\n");
  summarise_fits(er);
  for (int trial = 1; trial <= 3; ++trial) {
    const auto targets = calib::transform(d.T, calib::trial_circle_base(d.box, trial));
    for (const auto& cal : er.calibrations) {
      runtime::RtResult r;
      TrialErrors te = run_trial(d, trial, cal, targets, r);
      if (d.stop) return false;
      rt_stats.push_back({trial, cal.method, r});
      er.trials.push_back(te);
    }
    d.out(format_text("demo: trial %d done\n", trial));
  }
  return true;
}

/// The real-time loop's own numbers for every trial run.
std::string rt_table(const Demo& d, const std::vector<ReportRtRun>& rt_stats, bool simulated) {
  const auto& run = d.c.run;
  std::string t = "Real-time loop (" + std::to_string(run.can == "loopback" ? fw::kCycleUs : run.cycle_us) + " us cycle, CAN " + run.can +
                  (simulated ? "; simulated time: periods exact by construction, compensator times measured):\n"
                             : "; this machine is not a real-time one):\n") +
                  "trial method      cycles  period p99/max [us]  overruns  missed fb  compensator median/p99/max [us]\n";
  for (const auto& x : rt_stats) {
    t += format_text("%5d %-10s %7ld  %8.0f /%8.0f  %8ld  %9ld  %6.2f /%6.2f /%7.2f%s\n", x.trial, x.method.c_str(), x.r.cycles,
                       x.r.period_us.p99, x.r.period_us.max, x.r.overruns, x.r.missed_feedback, x.r.compensator_us.median,
                       x.r.compensator_us.p99, x.r.compensator_us.max, x.r.completed ? "" : "  ABORTED");
  }
  return t;
}

/// ISO 9283 with the shipped calibration: the uncompensated (k = 0) and the compensated plan
/// (k = 1), measured by the campaign; false when interrupted.
bool iso_before_after(const Demo& d, const io::Calibration& shipped, std::optional<iso::Result>& before, std::optional<iso::Result>& after) {
  d.out(format_text("demo: ISO 9283, %d cycles of P1-P5 before and after the %s compensation\n", d.o.iso_cycles, shipped.method.c_str()));
  iso::PlanOptions s;
  s.robot = d.robot;
  s.registration = shipped.nominal_registered;
  s.cube = iso::cube_in(d.box);
  s.cycles = d.o.iso_cycles;
  const auto shipped_params = std::make_unique<CompensatorParams>(io::make_compensator_params(shipped));
  for (int k = 0; k < 2; ++k) {
    s.compensator = k ? shipped_params.get() : nullptr;
    const auto plan = iso::make_plan(s);
    const std::string stem = d.o.report_dir + (k ? "/iso9283_compensated" : "/iso9283_uncompensated");
    iso::write_plan(stem + "_plan.csv", plan, k ? "joints: compensated (" + shipped.method + ")" : "joints: nominal IK");
    std::vector<runtime::CampaignPoint> pts;
    for (const auto& r : plan) pts.push_back({r.visit, r.q_rad});
    std::filesystem::remove(stem + ".csv");
    EmbeddedOptions ie = d.e;
    ie.sim_pace = 0;  // (as the trials: the same simulated run, not held back to the wall clock)
    const auto conn = connect(d.robot, d.c.run, ie, true);
    const auto cr = runtime::run_campaign(pts, stem + ".csv", false, conn.link, d.c, d.stop);
    if (cr.interrupted) return false;
    auto res = iso::evaluate(iso::measured_visits(plan, stem + "_plan.csv", io::read_csv(stem + ".csv"), calib::tracker_from_base(s.registration)));
    (k ? after : before) = res;
  }
  return true;
}

/// The joints the arm's own controller commands for a program's Cartesian targets: its nominal
/// IK, each from the previous target's posture (the first from the reference posture); empty
/// where it does not reach the target.
std::vector<std::optional<JointVector>> controller_joints(const calib::ProgramCorrector& c, const io::RobotProgram& p,
                                                          const Eigen::Isometry3d& tcp, const JointVector& reference) {
  std::vector<std::optional<JointVector>> q;
  JointVector prev = reference;
  for (const auto& x : p.items) {
    if (x.kind != io::ProgramItem::Kind::kPose) continue;
    const auto f = c.pose_target(x.pose, tcp, prev);
    if (f.status == calib::TargetStatus::kUnreachable) {
      q.emplace_back();
      continue;
    }
    prev = f.q_nominal_rad;
    q.emplace_back(prev);
  }
  return q;
}

/// A robot program for the arm's own controller (an arm on its vendor's controller executes
/// programs through its nominal kinematics): the Trial 1 circle as 25 URScript movel targets with
/// the TCP at the reflector, each with the orientation the arm has there in its working posture
/// (the nominal position IK from the reference posture: a program taught by jogging the arm
/// through the circle, in the postures the grid campaign measured), filtered with the shipped
/// calibration; both programs executed as the controller would (its nominal IK) on the emulated
/// arm and measured; false when interrupted.
bool program_step(const Demo& d, const io::Calibration& shipped, ReportProgram& out) {
  d.out(format_text("demo: a URScript program of the Trial 1 circle, filtered with the %s calibration, executed by the nominal "
                    "controller before and after\n", shipped.method.c_str()));
  calib::PoseFilterOptions po;
  po.max_correction_m = 0.05;  // the default twin's errors are about ten times a real arm's
  po.max_correction_rad = 0.15;
  const calib::ProgramCorrector corrector(shipped, po);
  Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();
  tcp.translation() = d.robot.reflector_in_flange_m;
  const auto circle = calib::trial_circle_base(d.box, 1);
  std::string text = "# pa10cal demo: the Trial 1 circle of " + d.arm_label +
                     " as a URScript program (every 4th of its 100 points; the TCP at the reflector, the orientation of the "
                     "arm's working posture there; base frame)\ndef demo_program():\n  set_tcp(" +
                     io::urscript_pose(tcp, Vector3d::Zero()) + ")\n";
  const KinematicModel nominal = d.robot.nominal_model();
  const JointLimits lim{d.robot.lower_limits(), d.robot.upper_limits()};
  const JointVector& qref = d.robot.reference_posture_rad;
  for (std::size_t i = 0; i < circle.size(); i += 4) {
    const auto ik = solve_position_ik(nominal, lim, d.T * circle[i], qref, qref);
    if (ik.status != IkStatus::kConverged) continue;
    const Eigen::Isometry3d T = corrector.nominal_tcp(ik.q_rad, tcp);
    text += "  movel(" + io::urscript_pose(T, rotation_log(T.linear())) + ", a=1.2, v=0.25)\n";
  }
  text += "end\n";
  out.program = "program.script";
  out.filtered = "program_filtered.script";
  io::write_text_file(d.o.report_dir + "/" + out.program, text);
  const io::RobotProgram prog = io::parse_urscript(text, d.o.report_dir + "/" + out.program);
  const auto r = calib::filter_program(prog, corrector);
  io::write_text_file(d.o.report_dir + "/" + out.filtered, r.text());
  const io::RobotProgram filtered = io::parse_urscript(r.text(), out.filtered);
  const Eigen::Isometry3d T_tracker_prog = calib::tracker_from_base(shipped.nominal_registered);
  std::vector<std::vector<double>> errors(2);
  std::vector<std::vector<bool>> reached(2);
  for (int k = 0; k < 2; ++k) {
    const auto q = controller_joints(corrector, k ? filtered : prog, tcp, d.robot.reference_posture_rad);
    std::vector<runtime::CampaignPoint> pts;
    for (std::size_t i = 0; i < q.size(); ++i) {
      if (q[i]) pts.push_back({static_cast<int>(i), *q[i]});
    }
    const std::string csv = d.o.report_dir + (k ? "/program_filtered_measured.csv" : "/program_measured.csv");
    std::filesystem::remove(csv);
    EmbeddedOptions pe = d.e;
    pe.sim_pace = 0;
    const auto conn = connect(d.robot, d.c.run, pe, true);
    const auto cr = runtime::run_campaign(pts, csv, false, conn.link, d.c, d.stop);
    if (cr.interrupted) return false;
    errors[k].assign(q.size(), 0.0);
    reached[k].assign(q.size(), false);
    for (std::size_t j = 0; j < cr.rows.size() && j < pts.size(); ++j) {
      const std::size_t i = static_cast<std::size_t>(pts[j].id);
      const Vector3d goal = prog.items[i + 1].pose.translation();  // items[0] is set_tcp
      errors[k][i] = (T_tracker_prog.inverse() * cr.rows[j].p_tracker_m - goal).norm() * 1e3;
      reached[k][i] = true;
    }
  }
  double sb = 0, sa = 0;
  int n = 0;
  for (std::size_t i = 0; i < r.targets.size(); ++i) {
    const auto& t = r.targets[i];
    ReportProgramTarget rt;
    rt.line = t.item.line;
    rt.command = t.item.command;
    rt.status = std::string(calib::to_string(t.result.status));
    rt.correction_mm = t.result.correction_m * 1e3;
    rt.measured = i < errors[0].size() && reached[0][i] && reached[1][i];
    if (rt.measured) {
      rt.before_mm = errors[0][i];
      rt.after_mm = errors[1][i];
      sb += rt.before_mm;
      sa += rt.after_mm;
      ++n;
    }
    out.targets.push_back(rt);
  }
  out.note = "The Trial 1 circle as a URScript program of " + std::to_string(r.targets.size()) +
             " movel targets (TCP at the reflector), filtered by `pa10cal filter` with the shipped calibration (" + shipped.method +
             "; corrections up to 50 mm allowed: the default twin's errors are about ten times a real arm's); the original and "
             "the filtered program executed as the arm's own controller would, through the nominal IK, on the emulated arm and "
             "measured by the tracker. The program's frame is the nominal model's base registered on the calibration's data.";
  if (n > 0) d.out(format_text("demo: program of %d targets: error %.3f mm before filter, %.3f mm after (mean)\n", n, sb / n, sa / n));
  return true;
}

/// The Trial 1 error histograms of every method (gnuplot, from Fig. 10's data).
void write_histogram(const std::string& dir) {
  std::ostringstream h;
  h << "set terminal pngcairo size 800,450 noenhanced\nset output '" << dir << "/histogram_trial1.png'\n"
    << "set datafile separator ','\nset title 'Trial 1 error histogram (emulated arm)'\nset xlabel 'error [mm]'\n"
    << "set ylabel 'points'\nset style fill transparent solid 0.4\nbinwidth=0.02\nbin(x)=binwidth*floor(x/binwidth)\n"
    << "set xrange [0:0.8]\nplot ";
  bool first = true;
  for (const std::string& m : calib::calibration_methods()) {
    h << (first ? "'" + dir + "/fig10_trial1.csv'" : std::string(", ''")) << " every ::1 using (bin(column('" << m
      << "_mm'))):(1.0) smooth freq with boxes title '" << calib::method_label(m) << "'";
    first = false;
  }
  h << "\n";
  if (!run_gnuplot(dir + "/hist.gp", h.str()) && gnuplot_available()) pa10::log::warn("demo", "gnuplot failed");
}

/// What the report page says the demo did.
std::string setup_text(const Demo& d) {
  const auto& run = d.c.run;
  const bool pa10_can = run.can != "loopback" || resolve(d.e.arm, d.robot) == EmbeddedArmKind::kPa10Can;
  return "The arm: " + d.arm_label + ", its digital twin (" + io::display_path(d.e.twin_path) +
         "). A measurement campaign on 100 teaching points (a 5 x 5 x 4 grid over the working box) through " +
         (pa10_can ? "the PA10 driver (controller emulator on CAN " + run.can + ")" : std::string("the embedded simulated arm (no bus; simulated time)")) +
         " and the emulated SMART310 laser tracker; every method calibrated on them; Trials 1-3 (circles in the working box) executed "
         "by the real-time loop with each method's compensation, measured by the tracker at every 4th of the 100 circle points (25 "
         "poses per trial and method).";
}

/// The ISO 9283 paragraph of the page.
std::string iso_text(const Demo& d, const std::string& shipped) {
  const auto cube = iso::cube_in(d.box);
  const std::string where = format_text("a %.0f mm cube centred at (%.0f, %.0f, %.0f) mm", cube.side_m * 1e3, cube.center_base_m.x() * 1e3,
                                          cube.center_base_m.y() * 1e3, cube.center_base_m.z() * 1e3);
  return "The five ISO 9283 test poses on the diagonal plane of " + where + " (base frame), " + std::to_string(d.o.iso_cycles) +
         " cycles each measured by the campaign with the nominal IK's joints (uncompensated) and with the joints compensated by the "
         "shipped calibration (" + shipped + "); the standard asks for 30 cycles (`pa10cal iso9283`).";
}

/// The report folder's page.
std::string write_demo_report(const Demo& d, const ExperimentResult& er, const std::string& shipped, const std::vector<ReportRtRun>& rt,
                              bool simulated, const SelectionExperimentResult& sel, const std::optional<iso::Result>& iso_before,
                              const std::optional<iso::Result>& iso_after, const std::optional<ReportProgram>& program) {
  ReportInput ri;
  ri.title = "pa10cal demo: " + d.arm_label + ", digital twin";
  ri.setup = setup_text(d);
  ri.experiment = &er;
  ri.shipped_label = shipped;
  ri.rt = rt;
  ri.rt_note = simulated ? "Simulated time: the 2 ms periods are exact by construction; the compensator times are measured on the real clock."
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
    ri.iso_note = iso_text(d, shipped);
  }
  if (program) {
    ri.program = &*program;
  }
  ri.data_files = {"grid_measurements.csv"};
  for (const std::string& m : calib::calibration_methods()) ri.data_files.push_back("calibration_" + m + ".json");
  ri.data_files.push_back("fig10_trial1.csv");
  if (iso_before) {
    for (const char* f : {"iso9283_uncompensated_plan.csv", "iso9283_uncompensated.csv", "iso9283_compensated_plan.csv", "iso9283_compensated.csv"}) {
      ri.data_files.push_back(f);
    }
  }
  if (program) {
    for (const char* f : {"program.script", "program_filtered.script", "program_measured.csv", "program_filtered_measured.csv"}) {
      ri.data_files.push_back(f);
    }
  }
  return write_report(ri, d.o.report_dir);
}

/// OI against the verification error for 8-point sets (the paper's Fig. 12/13).
SelectionExperimentResult selection_step(const Demo& d) {
  d.out("demo: OI vs verification error for 8-point sets (GA, 1000 generations)\n");
  SelectionExperimentOptions so;
  so.twin_path = d.e.twin_path;
  if (d.e.twin_of_robot) so.robot = d.robot;
  so.seed = d.e.seed;
  so.ks = {8};
  so.quiet = true;
  return run_selection_experiment(so);
}
}  // namespace

DemoResult run_demo(const DemoOptions& o, const TextSink& out, const std::atomic<bool>& stop) {
  const auto t0 = std::chrono::steady_clock::now();
  Demo d{o, out, stop, o.embedded, {}, {}, {}, o.campaign, {}};
  // The demo's arm: the given robot with the twin's errors on it, else the twin's own robot.
  d.e.twin_of_robot = o.robot.has_value();
  d.robot = o.robot ? *o.robot : io::load_robot_yaml(vcan::load_twin_config(d.e.twin_path).robot_path);
  d.arm_label = d.robot.name + " (" + std::to_string(d.robot.joint_count()) + " joints)";
  d.box = calib::working_box(d.robot);
  std::filesystem::create_directories(o.report_dir);
  d.c.run.readings = 3;
  d.c.run.quiet = false;
  d.c.run.max_velocity_rad_s = 2.0;  // the demo moves briskly; the emulated joints allow twice this
  d.c.run.max_acceleration_rad_s2 = 10.0;
  d.T = calib::tracker_from_base(d.robot.nominal_parameters());
  if (d.c.run.can != "loopback" && d.c.run.tracker.empty()) throw Error("demo: with --can " + d.c.run.can + " give --tracker tcp://HOST:PORT");
  out(format_text("demo: %s, working box [%.0f %.0f %.0f] .. [%.0f %.0f %.0f] mm (base frame)\n", d.arm_label.c_str(), d.box.lo_m.x() * 1e3,
                    d.box.lo_m.y() * 1e3, d.box.lo_m.z() * 1e3, d.box.hi_m.x() * 1e3, d.box.hi_m.y() * 1e3, d.box.hi_m.z() * 1e3));
  DemoResult result;
  const CampaignResult grid = grid_campaign(d);
  if ((result.interrupted = grid.interrupted)) return result;
  out(format_text("demo: %d points measured in %.1f s -> %s\n", grid.measured, grid.seconds, (o.report_dir + "/grid_measurements.csv").c_str()));
  io::CrossValidation cv;
  ExperimentResult er;
  er.calibrations = calibrate_all(d, grid.rows, cv);
  std::vector<ReportRtRun> rt_stats;
  if ((result.interrupted = !run_trials(d, er, rt_stats))) return result;
  out(format_table(er));
  const bool simulated = d.c.run.can == "loopback" && !d.e.wall_clock;
  out(rt_table(d, rt_stats, simulated));
  std::optional<iso::Result> iso_before, iso_after;
  if (o.iso_cycles >= 2) {
    if ((result.interrupted = !iso_before_after(d, io::find_method(er.calibrations, cv.shipped), iso_before, iso_after))) return result;
    out(format_iso9283(*iso_before, &*iso_after, "the calibration's registration"));
  }
  // An arm on its vendor's controller (not the PA10's CAN driver) gets a filtered program.
  std::optional<ReportProgram> program;
  if (!d.robot.pa10_can()) {
    program.emplace();
    if ((result.interrupted = !program_step(d, io::find_method(er.calibrations, cv.shipped), *program))) return result;
  }
  const std::string png = write_fig10(er, o.report_dir);
  const auto sel = selection_step(d);
  (void)write_fig12_13(sel, o.report_dir);
  out(format_selection_table(sel));
  write_histogram(o.report_dir);
  result.report = write_demo_report(d, er, cv.shipped, rt_stats, simulated, sel, iso_before, iso_after, program);
  result.plots = !png.empty();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out(format_text("demo: report in %s/index.html (%.0f s)%s\n", o.report_dir.c_str(), secs, png.empty() ? " (gnuplot missing: no plots)" : ""));
  return result;
}

}  // namespace pa10::experiments
