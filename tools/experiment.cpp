#include "experiment.hpp"

#include "pa10/calib/robot_io.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/errors.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace pa10::tools {

const TrialErrors& ExperimentResult::at(const std::string& method, int trial) const {
  for (const auto& t : trials) {
    if (t.method == method && t.trial == trial) return t;
  }
  throw Error("experiment: no result for " + method + " trial " + std::to_string(trial));
}

ExperimentResult run_experiment(const ExperimentOptions& o) {
  const vcan::TwinConfig cfg = vcan::load_twin_config(o.twin_path);
  const RobotDescription robot = calib::load_robot_yaml(cfg.robot_path);
  const vcan::DigitalTwin twin(robot, cfg);
  const KinematicModel nominal(robot.nominal_parameters());
  const JointLimits lim{robot.lower_limits(), robot.upper_limits()};
  const auto T = calib::tracker_from_base(robot.nominal_parameters());
  auto say = [&](const std::string& s) {
    if (!o.quiet) std::fprintf(stderr, "experiment: %s\n", s.c_str());
  };
  // Teaching set: the grid, joint angles by nominal IK, measured on the twin.
  std::mt19937_64 rng(o.seed);
  std::vector<calib::Measurement> teach;
  for (const auto& pb : calib::paper_grid_base()) {
    const IkResult ik = solve_position_ik(nominal, lim, T * pb, robot.reference_posture_rad, robot.reference_posture_rad);
    if (ik.status != IkStatus::kConverged) throw Error("experiment: nominal IK failed on a grid point");
    teach.push_back({ik.q_rad, twin.measure(ik.q_rad, rng), 0});
  }
  say("measured " + std::to_string(teach.size()) + " teaching points on the twin");
  ExperimentResult r;
  r.calibrations.push_back(calib::nominal_calibration(robot, teach));
  for (const char* method : {"geometric", "method1", "nn"}) {
    calib::CalibrateOptions co;
    co.method = method;
    co.network_input = o.network_input;
    co.seed = o.seed;
    if (!o.quiet) co.progress = [&](const std::string& s) { say(s); };
    r.calibrations.push_back(calib::calibrate(robot, teach, co));
  }
  {
    const auto& g = r.calibrations[1].fit["geometric"];
    r.effective_rank_geometric = g["effective_rank"].get<int>();
    r.unidentifiable_geometric = g["unidentifiable"].get<std::vector<std::string>>();
    r.geometric_seconds = g["seconds"].get<double>();
    r.network_seconds = r.calibrations[3].fit["network"]["seconds"].get<double>();
  }
  // Verification: targets in the tracker (world) frame; each method computes the commands through
  // the compensator, the twin executes them and the tracker measures where the tip went.
  for (const auto& cal : r.calibrations) {
    const CompensatorParams params = calib::make_compensator_params(cal);
    for (int trial = 1; trial <= 3; ++trial) {
      std::mt19937_64 trng(o.seed * 1000u + static_cast<unsigned>(trial));
      const auto targets = calib::transform(T, calib::trial_circle_base(trial));
      const auto cmds = calib::correct_targets(params, targets);
      TrialErrors te;
      te.method = cal.method;
      te.trial = trial;
      for (std::size_t i = 0; i < targets.size(); ++i) {
        if (cmds[i].status != CorrectionStatus::kOk) {
          ++te.refused;
          continue;
        }
        te.errors_m.push_back((twin.measure(cmds[i].q_rad, trng) - targets[i]).norm());
      }
      const auto st = calib::error_stats(te.errors_m);
      te.mean_m = st.mean_m;
      te.max_m = st.max_m;
      r.trials.push_back(te);
    }
  }
  return r;
}

std::string format_table(const ExperimentResult& r) {
  std::ostringstream o;
  char buf[256];
  o << "Table II equivalent: positioning error on the twin, commands from each method's compensation\n";
  std::snprintf(buf, sizeof buf, "%-12s %19s %19s %19s\n", "method", "Trial 1 mean/max", "Trial 2 mean/max",
                "Trial 3 mean/max");
  o << buf;
  for (const char* m : {"nominal", "geometric", "method1", "nn"}) {
    std::snprintf(buf, sizeof buf, "%-12s", m);
    o << buf;
    for (int t = 1; t <= 3; ++t) {
      const auto& e = r.at(m, t);
      std::snprintf(buf, sizeof buf, "   %7.3f / %6.3f mm", e.mean_m * 1e3, e.max_m * 1e3);
      o << buf;
      if (e.refused) o << " (" << e.refused << " refused)";
    }
    o << "\n";
  }
  o << "geometric identification: effective rank " << r.effective_rank_geometric << " of 37; fixed at nominal: ";
  for (std::size_t i = 0; i < r.unidentifiable_geometric.size(); ++i) o << (i ? ", " : "") << r.unidentifiable_geometric[i];
  std::snprintf(buf, sizeof buf, "\ngeometric LM %.1f ms, network training %.2f s\n", r.geometric_seconds * 1e3,
                r.network_seconds);
  o << buf;
  return o.str();
}

std::string write_fig10(const ExperimentResult& r, const std::string& dir) {
  std::filesystem::create_directories(dir);
  const std::string csv = dir + "/fig10_trial1.csv";
  {
    std::ofstream f(csv);
    f << "point,nominal_mm,geometric_mm,method1_mm,nn_mm\n";
    const auto& n = r.at("nominal", 1).errors_m;
    for (std::size_t i = 0; i < n.size(); ++i) {
      f << i;
      for (const char* m : {"nominal", "geometric", "method1", "nn"}) {
        const auto& e = r.at(m, 1).errors_m;
        f << "," << (i < e.size() ? e[i] * 1e3 : 0.0);
      }
      f << "\n";
    }
  }
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) return "";
  const std::string png = dir + "/fig10_trial1.png";
  const std::string gp = dir + "/fig10_trial1.gp";
  {
    std::ofstream g(gp);
    g << "set terminal pngcairo size 900,500 noenhanced\nset output '" << png << "'\n"
      << "set datafile separator ','\nset title 'Fig. 10: position error along the Trial 1 circle (digital twin)'\n"
      << "set xlabel 'point on the circle'\nset ylabel 'error [mm]'\nset logscale y\nset key outside\n"
      << "plot '" << csv << "' every ::1 using 1:2 with lines title 'nominal', "
      << "'' every ::1 using 1:3 with lines title 'geometric', "
      << "'' every ::1 using 1:4 with lines title 'method I', "
      << "'' every ::1 using 1:5 with lines title 'network'\n";
  }
  if (std::system(("gnuplot '" + gp + "' 2>/dev/null").c_str()) != 0) return "";
  return png;
}

}  // namespace pa10::tools
