#include "pa10/experiments/experiment.hpp"
#include "pa10/experiments/plot.hpp"
#include "pa10/compensator/log.hpp"
#include "pa10/compensator/stats.hpp"

#include "pa10/calib/identification.hpp"
#include "pa10/calib/point_selection.hpp"
#include "pa10/io/robot_io.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/errors.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numeric>
#include <random>
#include <sstream>
#include <tuple>

namespace pa10::experiments {

namespace {
/// Mean, spread and extremes of errors (m) over sets or runs.
/// The summary of a set's verification errors; every field -1 when there are none (all failed).
Summary spread_of(const std::vector<double>& e) {
  if (!e.empty()) return summarize(e);
  Summary s;
  s.mean = s.median = s.p10 = s.p90 = s.min = s.max = -1;
  return s;
}
void set_spread(CandidateRow& row, const Summary& s) {
  row.error_mean_m = s.mean;
  row.error_median_m = s.median;
  row.error_p10_m = s.p10;
  row.error_p90_m = s.p90;
  row.error_min_m = s.min;
  row.error_max_m = s.max;
}
}  // namespace

const TrialErrors& ExperimentResult::at(const std::string& method, int trial) const {
  for (const auto& t : trials) {
    if (t.method == method && t.trial == trial) return t;
  }
  throw Error("experiment: no result for " + method + " trial " + std::to_string(trial));
}

void summarise_fits(ExperimentResult& r) {
  const io::FitSummary& g = *io::find_method(r.calibrations, "geometric").fit.geometric;
  r.effective_rank_geometric = g.effective_rank;
  r.geometric_candidates = g.candidates;
  r.unidentifiable_geometric = g.unidentifiable;
  r.geometric_seconds = g.seconds;
  for (const auto& c : r.calibrations) {
    if (c.fit.network) r.network_seconds = c.fit.network->seconds;
  }
}

ExperimentResult run_experiment(const ExperimentOptions& o) {
  vcan::TwinConfig cfg = vcan::load_twin_config(o.twin_path);
  if (o.twin_seed > 0) cfg.seed = o.twin_seed;
  const RobotDescription robot = io::load_robot_yaml(cfg.robot_path);
  const vcan::DigitalTwin twin(robot, cfg);
  const auto T = calib::tracker_from_base(robot.nominal_parameters());
  auto say = [&](const std::string& s) {
    if (!o.quiet) log::info("experiment", s);
  };
  // Teaching set: the grid, joint angles by nominal IK, measured on the twin.
  const std::vector<io::Measurement> teach = vcan::measure_teaching_grid(twin, o.seed);
  say("measured " + std::to_string(teach.size()) + " teaching points on the twin");
  ExperimentResult r;
  r.calibrations.push_back(calib::nominal_calibration(robot, teach));
  r.labels.push_back("nominal");
  for (const auto& method : o.methods) {
    calib::CalibrateOptions co;
    co.method = method;
    co.network_input = o.network_input;
    co.seed = o.seed;
    co.verbose = !o.quiet;
    r.calibrations.push_back(calib::calibrate(robot, teach, co));
    r.labels.push_back(method);
  }
  summarise_fits(r);
  // Verification: targets in the tracker (world) frame; each method computes the commands through
  // the compensator, the twin executes them and the tracker measures where the tip went.
  const RobotDescription::Box work_box = calib::working_box(robot);
  for (std::size_t ci = 0; ci < r.calibrations.size(); ++ci) {
    const io::Calibration& cal = r.calibrations[ci];
    const auto params_ptr = std::make_unique<CompensatorParams>(io::make_compensator_params(cal));
    const CompensatorParams& params = *params_ptr;
    for (int trial = 1; trial <= 3; ++trial) {
      std::mt19937_64 trng(o.seed * 1000u + static_cast<unsigned>(trial));
      const auto targets = calib::transform(T, calib::trial_circle_base(work_box, trial));
      const auto cmds = calib::correct_targets(params, targets);
      TrialErrors te;
      te.method = r.labels[ci];
      te.trial = trial;
      for (std::size_t i = 0; i < targets.size(); ++i) {
        if (cmds[i].status != CorrectionStatus::kOk) {
          ++te.refused;
          continue;
        }
        te.errors_m.push_back((twin.measure(cmds[i].q_rad, trng) - targets[i]).norm());
      }
      const auto st = calib::error_stats(te.errors_m);
      te.mean_m = st.mean;
      te.max_m = st.max;
      r.trials.push_back(te);
    }
  }
  return r;
}

std::string format_table(const ExperimentResult& r) {
  std::ostringstream o;
  char buf[256];
  o << "Table II equivalent: positioning error on the twin, commands from each method's compensation\n";
  std::snprintf(buf, sizeof buf, "%-17s %19s %19s %19s\n", "method", "Trial 1 mean/max", "Trial 2 mean/max",
                "Trial 3 mean/max");
  o << buf;
  std::vector<std::string> rows = r.labels;
  if (rows.empty()) {
    for (const auto& c : r.calibrations) rows.push_back(c.method);
  }
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::string& m = rows[i];
    // rows[i] labels calibrations[i]; auto's row says what it shipped.
    const std::string label = m == "auto" ? "auto: " + r.calibrations[i].method : m;
    std::snprintf(buf, sizeof buf, "%-17s", label.c_str());
    o << buf;
    for (int t = 1; t <= 3; ++t) {
      const auto& e = r.at(m, t);
      std::snprintf(buf, sizeof buf, "   %7.3f / %6.3f mm", e.mean_m * 1e3, e.max_m * 1e3);
      o << buf;
      if (e.refused) o << " (" << e.refused << " refused)";
    }
    o << "\n";
  }
  o << "geometric identification: effective rank " << r.effective_rank_geometric << " of " << r.geometric_candidates
    << "; fixed at nominal: ";
  for (std::size_t i = 0; i < r.unidentifiable_geometric.size(); ++i) o << (i ? ", " : "") << r.unidentifiable_geometric[i];
  std::snprintf(buf, sizeof buf, "\ngeometric LM %.1f ms, network training %.2f s\n", r.geometric_seconds * 1e3,
                r.network_seconds);
  o << buf;
  return o.str();
}

std::string write_fig10(const ExperimentResult& r, const std::string& dir) {
  std::filesystem::create_directories(dir);
  // Every method measured on Trial 1, in the order of the table (the shipped one included).
  std::vector<const TrialErrors*> rows;
  for (const auto& t : r.trials) {
    if (t.trial == 1) rows.push_back(&t);
  }
  if (rows.empty()) throw Error("Fig. 10: no Trial 1 errors to plot");
  const std::string csv = dir + "/fig10_trial1.csv";
  {
    std::ofstream f(csv);
    f << "point";
    for (const auto* t : rows) f << "," << t->method << "_mm";
    f << "\n";
    for (std::size_t i = 0; i < rows.front()->errors_m.size(); ++i) {
      f << i;
      for (const auto* t : rows) f << "," << (i < t->errors_m.size() ? t->errors_m[i] * 1e3 : 0.0);
      f << "\n";
    }
  }
  const std::string png = dir + "/fig10_trial1.png";
  const std::string gp = dir + "/fig10_trial1.gp";
  std::ostringstream g;
  {
    g << "set terminal pngcairo size 900,500 noenhanced\nset output '" << png << "'\n"
      << "set datafile separator ','\nset title 'Fig. 10: position error along the Trial 1 circle (digital twin)'\n"
      << "set xlabel 'point on the circle'\nset ylabel 'error [mm]'\nset logscale y\nset key outside\nplot ";
    for (std::size_t k = 0; k < rows.size(); ++k) {
      g << (k ? ", " : "") << (k ? "''" : "'" + csv + "'") << " every ::1 using 1:" << k + 2 << " with lines title '"
        << method_name(rows[k]->method) << "'";
    }
    g << "\n";
  }
  return run_gnuplot(gp, g.str()) ? png : "";
}

}  // namespace pa10::experiments

#include "pa10/calib/point_selection.hpp"

namespace pa10::experiments {

const SelectionRow& SelectionExperimentResult::find(int k, const std::string& stage) const {
  for (const auto& r : rows) {
    if (r.k == k && r.stage == stage) return r;
  }
  throw Error("selection experiment: no row k=" + std::to_string(k) + " " + stage);
}

double SelectionExperimentResult::mean_random_oi(int k) const {
  double s = 0;
  int n = 0;
  for (const auto& r : rows) {
    if (r.k == k && r.stage == "random") {
      s += r.oi;
      ++n;
    }
  }
  return n ? s / n : 0;
}

namespace {
/// Mean O1 and the spread of the verification errors over runs of (O1, error) (error < 0: failed).
RunSummary summarise_runs(const std::vector<std::pair<double, double>>& v) {
  RunSummary s;
  s.runs = static_cast<int>(v.size());
  std::vector<double> ok;
  for (const auto& [oi, e] : v) {
    s.oi_mean += oi / static_cast<double>(v.size());
    if (e < 0) {
      ++s.failed;
    } else {
      ok.push_back(e);
    }
  }
  const Summary e = spread_of(ok);
  s.error_mean_m = e.mean;
  s.error_median_m = e.median;
  s.error_min_m = e.min;
  s.error_max_m = e.max;
  return s;
}

/// The point-selection experiment on the twin: what every step shares (the twin, the box's
/// problem, the verification targets, the measurement noise's one stream, in the order the steps
/// draw from it).
class SelectionRun {
 public:
  explicit SelectionRun(const SelectionExperimentOptions& o)
      : o_(o),
        cfg_(load_config(o)),
        robot_(o.robot ? *o.robot : io::load_robot_yaml(cfg_.robot_path)),
        twin_(robot_, o.robot ? vcan::for_robot(cfg_, robot_) : cfg_),  // (as the embedded arm's twin)
        nominal_(robot_.nominal_model()),
        lim_{robot_.lower_limits(), robot_.upper_limits()},
        T_(calib::tracker_from_base(robot_.nominal_parameters())),
        work_box_(calib::working_box(robot_)),  // the PA10's: the paper's 400x400x300 mm
        box_{work_box_.lo_m, work_box_.hi_m},
        prob_(nominal_, lim_, robot_.reference_posture_rad, T_, box_, {}),
        targets_(calib::transform(T_, calib::trial_circle_base(work_box_, 1))),
        noise_(o.seed * 7919u) {
    if (o.robot) cfg_ = vcan::for_robot(cfg_, robot_);
  }

  SelectionExperimentResult run() {
    SelectionExperimentResult r;
    r.box_base = work_box_;
    grid_row(r);
    dense_grid(r);
    k8_over_seeds(r);
    for (int k : o_.ks) rows_for(k, r);
    return r;
  }

 private:
  static vcan::TwinConfig load_config(const SelectionExperimentOptions& o) { return vcan::load_twin_config(o.twin_path); }

  /// The Trial 1 error of a geometric calibration from the poses qs measured on the twin (-1: failed, `note` says why).
  double verify_with(const RobotDescription& description, const std::vector<JointVector>& qs, std::string& note, std::mt19937_64& rng) const {
    std::vector<io::Measurement> m;
    for (const auto& q : qs) m.push_back({q, twin_.measure(q, rng), 0});
    try {
      calib::CalibrateOptions co;
      const auto cal = calib::calibrate(description, m, co);
      const auto params = io::make_compensator_params(cal);
      const auto cmds = calib::correct_targets(params, targets_);
      std::vector<double> e;
      for (std::size_t i = 0; i < targets_.size(); ++i) {
        if (cmds[i].status == CorrectionStatus::kOk) e.push_back((twin_.measure(cmds[i].q_rad, rng) - targets_[i]).norm());
      }
      if (e.size() < targets_.size()) note = std::to_string(targets_.size() - e.size()) + " targets refused";
      return calib::error_stats(e).mean;
    } catch (const Error& ex) {
      note = ex.what();
      return -1;
    }
  }
  double verify(const std::vector<JointVector>& qs, std::string& note) { return verify_with(robot_, qs, note, noise_); }
  std::vector<JointVector> joints_of(const std::vector<std::uint32_t>& codes) {
    std::vector<JointVector> qs;
    for (auto c : codes) {
      JointVector q(robot_.joint_count());
      if (prob_.joints(c, q)) qs.push_back(q);
    }
    return qs;
  }
  /// The GA settings of run t, 8 points; `offset` keeps the criteria's seed streams apart.
  calib::GaOptions ga8(unsigned offset, int t) const {
    calib::GaOptions gs;
    gs.points = 8;
    gs.generations = o_.generations;
    gs.seed = o_.seed * 1000u + offset + static_cast<unsigned>(t);
    return gs;
  }

  /// Reference: the 100-point grid.
  void grid_row(SelectionExperimentResult& r) {
    for (const auto& p : calib::teaching_grid_base(work_box_)) grid_.push_back(prob_.encode(p));
    SelectionRow row{100, "grid", prob_.fitness(grid_), 0, ""};
    row.error_mean_m = verify(joints_of(grid_), row.note);
    r.rows.push_back(row);
  }

  /// A dense grid measured (7 x 7 x 6): the structure of what a geometric model leaves.
  void dense_grid(SelectionExperimentResult& r) {
    for (int i = 0; i < 7; ++i) {
      for (int j = 0; j < 7; ++j) {
        for (int l = 0; l < 6; ++l) {
          const Vector3d p = box_.lo_m + (box_.hi_m - box_.lo_m).cwiseProduct(Vector3d(i / 6.0, j / 6.0, l / 5.0));
          const std::uint32_t c = prob_.encode(p);
          JointVector q(robot_.joint_count());
          if (prob_.joints(c, q)) dense_.push_back({q, twin_.measure(q, noise_), 0});
        }
      }
    }
    r.residuals = calib::residual_structure(calib::calibrate_geometric(robot_, dense_).model(), dense_);
  }

  /// k = 8 over many seeds: one GA run and ten random sets say little about either.
  void k8_over_seeds(SelectionExperimentResult& r) {
    std::vector<std::pair<double, double>> ga, rnd;
    std::string note;
    for (int t = 0; t < o_.seed_runs; ++t) {
      const auto res = calib::select_points_ga(prob_, ga8(500u, t));
      ga.emplace_back(res.oi, verify(joints_of(res.codes), note));
    }
    std::mt19937_64 rng(o_.seed * 1000u + 777u);
    for (int t = 0; t < 2 * o_.seed_runs; ++t) {
      const auto codes = calib::random_codes(8, rng);
      rnd.emplace_back(prob_.fitness(codes), verify(joints_of(codes), note));
    }
    r.ga8_seeds = summarise_runs(ga);
    r.random8_sets = summarise_runs(rnd);
    if (o_.accuracy) accuracy8(r);
  }

  /// Few poses that pay off (issue 15): the prior is the twin's own error distribution, the
  /// noise what a geometric model leaves on the dense grid; choose among that grid's postures
  /// for the Trial 1 circle (the work), calibrate every set with the prior.
  void accuracy8(SelectionExperimentResult& r) {
    TwinAccuracySummary& a = r.accuracy8;
    std::string note;
    std::mt19937_64 acc_noise(o_.seed * 7919u + 1u);  // its own stream: the rows above and below are unchanged
    const double g = cfg_.geometric_scale;
    a.tolerances = {cfg_.dh_length_sigma_m * g, cfg_.dh_angle_sigma_rad * g, cfg_.base_length_sigma_m * g,
                    cfg_.base_angle_sigma_rad * g, cfg_.reflector_sigma_m * g, r.residuals.rms_per_axis_m};
    RobotDescription prior_robot = robot_;
    prior_robot.tolerances = a.tolerances;
    std::vector<JointVector> cand, work;
    for (const auto& d : dense_) cand.push_back(d.q_rad);
    for (const auto& p : calib::trial_circle_base(work_box_, 1)) {
      JointVector q(robot_.joint_count());
      if (prob_.joints(prob_.encode(p), q)) work.push_back(q);
    }
    a.candidates = cand.size();
    auto acc = calib::accuracy_problem(prior_robot, nominal_, cand, work);
    auto cand_joints = [&](const std::vector<std::uint32_t>& codes) {
      std::vector<JointVector> qs;
      for (auto i : acc.distinct(codes)) qs.push_back(cand[i]);
      return qs;
    };
    std::vector<std::pair<double, double>> chosen, rmap, rplain;
    double pred = 0;
    for (int t = 0; t < o_.seed_runs; ++t) {
      const auto res = calib::select_points_ga(acc, ga8(900u, t));
      pred += calib::predicted_mean_error_m(acc.predicted_rms_m(res.codes), a.tolerances.unmodelled_m) / o_.seed_runs;
      chosen.emplace_back(0.0, verify_with(prior_robot, cand_joints(res.codes), note, acc_noise));
    }
    std::mt19937_64 pick(o_.seed * 1000u + 999u);
    for (int t = 0; t < 2 * o_.seed_runs; ++t) {
      std::vector<std::uint32_t> codes;
      for (auto i : calib::sample_distinct(cand.size(), 8, pick)) codes.push_back(acc.code_of(i));
      const auto qs = cand_joints(codes);
      rmap.emplace_back(0.0, verify_with(prior_robot, qs, note, acc_noise));
      rplain.emplace_back(0.0, verify_with(robot_, qs, note, acc_noise));
    }
    a.chosen = summarise_runs(chosen);
    a.random_map = summarise_runs(rmap);
    a.random_plain = summarise_runs(rplain);
    a.predicted_m = pred;
    a.grid_map_m = verify_with(prior_robot, joints_of(grid_), note, acc_noise);
  }

  /// k points: random sets, the GA's stages, the exchange and the (1+1)-ES on the GA's budget.
  void rows_for(int k, SelectionExperimentResult& r) {
    const std::vector<int> snaps{0, 10, 30, 100, 300, o_.generations};
    std::mt19937_64 rng(o_.seed * 31u + static_cast<unsigned>(k));
    for (int i = 0; i < o_.random_sets; ++i) {
      const auto codes = calib::random_codes(k, rng);
      SelectionRow row{k, "random", prob_.fitness(codes), 0, ""};
      row.error_mean_m = verify(joints_of(codes), row.note);
      r.rows.push_back(row);
    }
    calib::GaOptions gs;
    gs.points = k;
    gs.generations = o_.generations;
    gs.seed = o_.seed + static_cast<unsigned>(k);
    const std::size_t ev0 = prob_.evaluations();
    const auto ga = calib::select_points_ga(prob_, gs, snaps);
    if (k == 8) {
      r.ga_seconds_k8 = ga.seconds;
      for (const auto& h : ga.history) r.ga_curve_k8.emplace_back(h.evaluations - ev0, h.best);
      for (auto c : ga.codes) r.ga8_points_base.push_back(prob_.decode(c));
    }
    for (const auto& [gen, codes] : ga.snapshots) {
      SelectionRow row{k, "ga gen " + std::to_string(gen), prob_.fitness(codes), 0, ""};
      row.error_mean_m = verify(joints_of(codes), row.note);
      r.rows.push_back(row);
    }
    const std::size_t budget = gs.evaluations();
    const auto ex = calib::select_points_exchange(prob_, k, 9, budget, o_.seed + 100u + static_cast<unsigned>(k));
    if (k == 8) {
      for (const auto& h : ex.history) r.exchange_curve_k8.emplace_back(h.evaluations, h.best);
    }
    SelectionRow row{k, "exchange", ex.oi, 0, ""};
    row.error_mean_m = verify(joints_of(ex.codes), row.note);
    r.rows.push_back(row);
    const auto es = calib::select_points_es(prob_, k, budget, o_.seed + 200u + static_cast<unsigned>(k));
    if (k == 8) {
      for (const auto& h : es.history) r.es_curve_k8.emplace_back(h.evaluations, h.best);
    }
    SelectionRow row2{k, "es", es.oi, 0, ""};
    row2.error_mean_m = verify(joints_of(es.codes), row2.note);
    r.rows.push_back(row2);
    if (!o_.quiet) log::info("select-experiment", "k = " + std::to_string(k) + " done");
  }

  const SelectionExperimentOptions& o_;
  vcan::TwinConfig cfg_;
  const RobotDescription robot_;
  const vcan::DigitalTwin twin_;
  const KinematicModel nominal_;
  const JointLimits lim_;
  const Eigen::Isometry3d T_;
  const RobotDescription::Box work_box_;
  const calib::Box box_;
  calib::PointSelectionProblem prob_;
  const std::vector<Vector3d> targets_;
  std::mt19937_64 noise_;
  std::vector<std::uint32_t> grid_;
  std::vector<io::Measurement> dense_;
};
}  // namespace

SelectionExperimentResult run_selection_experiment(const SelectionExperimentOptions& o) { return SelectionRun(o).run(); }

std::string format_selection_table(const SelectionExperimentResult& r) {
  std::ostringstream o;
  char buf[256];
  o << "Fig. 12 equivalent: observability index O1 and Trial 1 verification error (geometric calibration\n"
       "on the twin's measurements of the chosen points, commands through the compensator)\n";
  std::snprintf(buf, sizeof buf, "%4s %-14s %8s %14s\n", "k", "set", "O1", "error mean mm");
  o << buf;
  for (const auto& row : r.rows) {
    std::snprintf(buf, sizeof buf, "%4d %-14s %8.4f %14s %s\n", row.k, row.stage.c_str(), row.oi,
                  row.error_mean_m < 0 ? "failed" : std::to_string(row.error_mean_m * 1e3).substr(0, 6).c_str(),
                  row.note.c_str());
    o << buf;
  }
  o << "\nOI reached vs O1 evaluations, k = 8 (GA population 6; DETMAX-style exchange over 9^3 candidates;\n"
       "(1+1)-ES with 1/5th-rule step size):\n";
  std::snprintf(buf, sizeof buf, "%12s %10s %10s %10s\n", "evaluations", "GA", "exchange", "(1+1)-ES");
  o << buf;
  auto at = [](const std::vector<std::pair<std::size_t, double>>& c, std::size_t e) {
    double b = 0;
    for (const auto& [ev, v] : c) {
      if (ev <= e) b = std::max(b, v);
    }
    return b;
  };
  for (std::size_t e : {6u, 60u, 300u, 1000u, 3000u, 6006u}) {
    std::snprintf(buf, sizeof buf, "%12zu %10.4f %10.4f %10.4f\n", e, at(r.ga_curve_k8, e), at(r.exchange_curve_k8, e),
                  at(r.es_curve_k8, e));
    o << buf;
  }
  std::snprintf(buf, sizeof buf, "GA k = 8, 1000 generations: %.3f s\n", r.ga_seconds_k8);
  o << buf;
  const auto& grid = r.find(100, "grid");
  o << "\nk = 8 over seeds (one run says little):\n";
  for (const auto& [name, s] : {std::pair{"GA, 1000 generations", &r.ga8_seeds}, std::pair{"random sets", &r.random8_sets}}) {
    std::snprintf(buf, sizeof buf, "  %-22s %3d runs: O1 mean %.4f; error mean %.3f mm (min %.3f, max %.3f) = %.2fx the grid's%s\n", name,
                  s->runs, s->oi_mean, s->error_mean_m * 1e3, s->error_min_m * 1e3, s->error_max_m * 1e3,
                  s->error_mean_m / grid.error_mean_m, s->failed ? (", " + std::to_string(s->failed) + " failed").c_str() : "");
    o << buf;
  }
  std::snprintf(buf, sizeof buf, "  GA O1 = %.1fx the random mean; GA error = %.2fx the grid's\n",
                r.ga8_seeds.oi_mean / r.random8_sets.oi_mean, r.ga8_seeds.error_mean_m / grid.error_mean_m);
  o << buf;
  std::snprintf(buf, sizeof buf,
                "\nResiduals of a geometric calibration on a 7x7x6 grid of the box: %.4f mm RMS per axis, correlation with "
                "the nearest point (%.0f mm away) %.2f\n",
                r.residuals.rms_per_axis_m * 1e3, r.residuals.neighbour_distance_m * 1e3, r.residuals.neighbour_correlation);
  o << buf;
  const TwinAccuracySummary& a = r.accuracy8;
  if (a.chosen.runs > 0) {
    char line[512];
    std::snprintf(line, sizeof line,
                  "\nk = 8 by the accuracy criterion: prior = the twin's error sigmas (lengths %.1f mm, angles %.1f mrad,\n"
                  "base %.0f mm / %.0f mrad, reflector %.0f mm), noise %.3f mm per axis (the grid residual above); %zu candidates\n"
                  "(the 7x7x6 grid), work poses = the Trial 1 circle; every set calibrated with the prior unless said:\n",
                  a.tolerances.dh_length_m * 1e3, a.tolerances.dh_angle_rad * 1e3, a.tolerances.base_length_m * 1e3,
                  a.tolerances.base_angle_rad * 1e3, a.tolerances.reflector_m * 1e3, a.tolerances.unmodelled_m * 1e3, a.candidates);
    o << line;
    for (const auto& [name, s] : {std::pair{"GA, accuracy", &a.chosen}, std::pair{"random", &a.random_map},
                                  std::pair{"random, no prior", &a.random_plain}}) {
      std::snprintf(line, sizeof line, "  %-18s %3d runs: error mean %.3f mm, median %.3f (min %.3f, max %.3f)%s\n", name, s->runs,
                    s->error_mean_m * 1e3, s->error_median_m * 1e3, s->error_min_m * 1e3, s->error_max_m * 1e3,
                    s->failed ? (", " + std::to_string(s->failed) + " failed").c_str() : "");
      o << line;
    }
    std::snprintf(line, sizeof line,
                  "  grid, 100 points: %.3f mm with the prior (%.3f without)\n"
                  "  chosen = %.2fx the random median, %.2fx the grid's; predicted %.3f mm\n",
                  a.grid_map_m * 1e3, grid.error_mean_m * 1e3, a.chosen.error_mean_m / a.random_map.error_median_m,
                  a.chosen.error_mean_m / grid.error_mean_m, a.predicted_m * 1e3);
    o << line;
  }
  return o.str();
}

std::vector<std::string> write_fig12_13(const SelectionExperimentResult& r, const std::string& dir) {
  std::filesystem::create_directories(dir);
  {
    std::ofstream f(dir + "/fig12.csv");
    f << "k,stage,oi,error_mm\n";
    for (const auto& row : r.rows) {
      if (row.error_mean_m >= 0) f << row.k << "," << row.stage << "," << row.oi << "," << row.error_mean_m * 1e3 << "\n";
    }
    std::ofstream g(dir + "/fig13.csv");
    g << "x_mm,y_mm,z_mm\n";
    for (const auto& p : r.ga8_points_base) g << p.x() * 1e3 << "," << p.y() * 1e3 << "," << p.z() * 1e3 << "\n";
  }
  std::ostringstream g;
  {
    g << "set terminal pngcairo size 800,550 noenhanced\nset datafile separator ','\n"
      << "set output '" << dir << "/fig12.png'\nset title 'Fig. 12: observability index vs verification error'\n"
      << "set xlabel 'O1'\nset ylabel 'Trial 1 mean error [mm]'\nset logscale xy\nset key outside\n"
      << "plot '" << dir << "/fig12.csv' using (strcol(2) eq 'random' ? $3 : 1/0):4 with points pt 6 title 'random',"
      << " '' using (strcol(2) ne 'random' && strcol(2) ne 'grid' ? $3 : 1/0):4 with points pt 7 title 'GA / exchange',"
      << " '' using (strcol(2) eq 'grid' ? $3 : 1/0):4 with points pt 5 ps 2 title '100-point grid'\n"
      << "unset logscale\nset output '" << dir << "/fig13.png'\nset title 'Fig. 13: 8 points chosen by the GA (base frame)'\n"
      << "set xlabel 'x [mm]'\nset ylabel 'y [mm]'\nset zlabel 'z [mm]'\n";
    // The arm's own working box (the PA10's: the paper's 300..700, -100..300, 450..750 mm).
    const Vector3d lo = 1e3 * r.box_base.lo_m, hi = 1e3 * r.box_base.hi_m;
    char ranges[256];
    std::snprintf(ranges, sizeof ranges, "set xrange [%.0f:%.0f]\nset yrange [%.0f:%.0f]\nset zrange [%.0f:%.0f]\n", std::floor(lo.x()),
                  std::ceil(hi.x()), std::floor(lo.y()), std::ceil(hi.y()), std::floor(lo.z()), std::ceil(hi.z()));
    g << ranges << "set ticslevel 0\nsplot '" << dir
      << "/fig13.csv' every ::1 using 1:2:3 with points pt 7 ps 2 title 'GA points'\n";
  }
  if (!run_gnuplot(dir + "/fig12_13.gp", g.str())) return {};
  return {dir + "/fig12.png", dir + "/fig13.png"};
}

const CandidateRow& CandidateExperimentResult::find(int k, const std::string& set) const {
  for (const auto& r : rows) {
    if (r.k == k && r.set == set) return r;
  }
  throw Error("candidate experiment: no row for k = " + std::to_string(k) + ", " + set);
}

namespace {
/// A seeded split of the poses: the candidates, and the held-out test_fraction.
void split_candidates(const std::vector<io::Measurement>& all, const CandidateExperimentOptions& o, std::vector<io::Measurement>& cand,
                      std::vector<io::Measurement>& test) {
  if (!(o.test_fraction > 0 && o.test_fraction < 1)) throw Error("candidate experiment: the test fraction must be in (0, 1)");
  std::vector<std::size_t> idx(all.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::mt19937_64 rng(o.seed);
  std::shuffle(idx.begin(), idx.end(), rng);
  const auto ntest = static_cast<std::size_t>(std::lround(o.test_fraction * static_cast<double>(all.size())));
  for (std::size_t i = 0; i < idx.size(); ++i) (i < all.size() - ntest ? cand : test).push_back(all[idx[i]]);
  const int kmax = o.ks.empty() ? 0 : *std::max_element(o.ks.begin(), o.ks.end());
  if (test.empty() || cand.size() < static_cast<std::size_t>(kmax) + 1) {
    throw Error("candidate experiment: " + o.measurements_path + ": " + std::to_string(all.size()) +
                " poses are too few for k = " + std::to_string(kmax) + " and a test set");
  }
}
}  // namespace

CandidateExperimentResult run_candidate_experiment(const CandidateExperimentOptions& o) {
  const RobotDescription robot = io::load_robot_yaml(o.robot_path);
  const auto all = io::measurements_from(io::read_csv(o.measurements_path), robot);
  std::vector<io::Measurement> cand, test;
  split_candidates(all, o, cand, test);
  const int kmax = o.ks.empty() ? 0 : *std::max_element(o.ks.begin(), o.ks.end());
  // O1 over the parameters all candidates identify, on the registered nominal model.
  const KinematicModel model = calib::register_base(robot.nominal_model(), cand);
  std::vector<JointVector> qs;
  for (const auto& m : cand) qs.push_back(m.q_rad);
  calib::CandidateSelectionProblem prob(model, qs, {});
  calib::CandidateSelectionProblem prob4(model, qs, prob.scaling().params, calib::CandidateSelectionProblem::Index::kO4);
  CandidateExperimentResult r;
  // The accuracy criterion with the description's prior; its unmodelled error as the smooth field
  // the candidates' own all-candidates calibration shows (what an earlier campaign tells a user).
  const KinematicModel all_fit = calib::calibrate_geometric(robot, cand).model();
  RobotDescription crit = robot;
  if (robot.tolerances.present() && o.field_from_candidates) {
    r.field = calib::estimate_unmodelled_field(all_fit, cand);
    crit.tolerances.unmodelled_length_m = r.field.length_m;
    crit.tolerances.unmodelled_nugget = r.field.nugget;
  }
  std::unique_ptr<calib::AccuracySelectionProblem> acc, accw;
  if (robot.tolerances.present()) {
    acc = std::make_unique<calib::AccuracySelectionProblem>(calib::accuracy_problem(crit, model, qs));
    if (acc->correlated() && o.independent_rows) {
      RobotDescription white = crit;
      white.tolerances.unmodelled_length_m = 0;
      accw = std::make_unique<calib::AccuracySelectionProblem>(calib::accuracy_problem(white, model, qs));
    }
  }
  r.candidates = cand.size();
  r.test = test.size();
  r.identifiable = prob.scaling().params.size();
  auto verify = [&](const std::vector<std::uint32_t>& codes) -> double {
    std::vector<io::Measurement> m;
    for (auto i : prob.distinct(codes)) m.push_back(cand[i]);
    try {
      const auto fit = calib::calibrate_geometric(robot, m);
      return calib::model_errors(fit.model(), test).mean;
    } catch (const NumericalError&) {
      return -1;
    }
  };
  {
    // The reference: all candidates, one calibration for its error and its residuals.
    const KinematicModel& fit = all_fit;
    CandidateRow row;
    row.k = static_cast<int>(cand.size());
    row.set = "all";
    row.oi = prob.fitness(prob.exchange_candidates(0));
    row.error_mean_m = calib::model_errors(fit, test).mean;
    r.rows.push_back(row);
    r.residuals = calib::residual_structure(fit, all);
  }
  for (int k : o.ks) {
    CandidateRow rnd;
    rnd.k = k;
    rnd.set = "random";
    rnd.sets = 0;
    std::vector<double> e;
    double oi = 0;
    std::mt19937_64 pick(o.seed * 31u + static_cast<unsigned>(k));
    for (int t = 0; t < o.random_sets; ++t) {
      std::vector<std::uint32_t> codes;  // k distinct candidates, uniformly
      for (auto i : calib::sample_distinct(cand.size(), static_cast<std::size_t>(k), pick)) codes.push_back(prob.code_of(i));
      const double f = prob.fitness(codes);
      oi += f;
      const double err = verify(codes);
      if (err < 0) {
        ++rnd.failed;
      } else {
        e.push_back(err);
        r.sets.push_back({k, "random", f, err});
      }
      ++rnd.sets;
    }
    rnd.oi = oi / std::max(1, rnd.sets);
    set_spread(rnd, spread_of(e));
    r.rows.push_back(rnd);
    // The optimisers from several seeds (one run says little about a method): the GA and the
    // exchange on the problem `p`, a row each, with every set's O1 and held-out error and, for
    // the accuracy criterion, the plan's predicted mean error of the chosen sets.
    // With `polished_set`, also the GA's set polished by the exchange (select_points_ga_exchange,
    // the same GA run).
    const auto optimise = [&](calib::SelectionProblem& p, const char* ga_set, const char* exchange_set,
                              calib::AccuracySelectionProblem* predictor, const char* polished_set = nullptr) {
      CandidateRow g, x, gx;
      g.k = x.k = gx.k = k;
      g.set = ga_set;
      x.set = exchange_set;
      if (polished_set) gx.set = polished_set;
      g.sets = x.sets = gx.sets = 0;
      std::vector<double> eg, ex, egx;
      double pg = 0, px = 0, pgx = 0;
      for (int t = 0; t < o.optimiser_runs; ++t) {
        calib::GaOptions gs;
        gs.points = k;
        gs.generations = o.generations;
        gs.seed = o.seed + static_cast<unsigned>(1000 * t + k);
        const auto ga = calib::select_points_ga(p, gs);
        const auto xr = calib::select_points_exchange(p, k, 0, gs.evaluations(), gs.seed + 100u);
        std::vector<std::tuple<CandidateRow*, const calib::SelectionResult*, std::vector<double>*, double*>> runs{
            {&g, &ga, &eg, &pg}, {&x, &xr, &ex, &px}};
        calib::SelectionResult gxr;
        if (polished_set) {
          gxr = calib::improve_by_exchange(p, ga.codes, 0, calib::polish_budget(k, cand.size()));
          runs.emplace_back(&gx, &gxr, &egx, &pgx);
        }
        for (auto [row, res, errs, pred] : runs) {
          const double set_oi = prob.fitness(res->codes);  // O1 of the set, whatever the criterion
          row->oi += set_oi / o.optimiser_runs;
          if (predictor) *pred += predictor->predicted_mean_m(res->codes) / o.optimiser_runs;
          ++row->sets;
          const double err = verify(res->codes);
          if (err < 0) {
            ++row->failed;
          } else {
            errs->push_back(err);
            r.sets.push_back({k, row->set, set_oi, err});
          }
        }
      }
      std::vector<std::tuple<CandidateRow*, std::vector<double>*, double>> rows{{&g, &eg, pg}, {&x, &ex, px}};
      if (polished_set) rows.emplace_back(&gx, &egx, pgx);
      for (auto [row, errs, pred] : rows) {
        set_spread(*row, spread_of(*errs));
        if (predictor) row->predicted_mean_m = pred;
        r.rows.push_back(*row);
      }
    };
    optimise(prob, "ga", "exchange", nullptr);
    // O4 (noise amplification), the other classic index: 0 until a set has as many equations as parameters.
    if (o.o4) optimise(prob4, "o4-ga", "o4-exch", nullptr);
    // The accuracy criterion (the prior and noise of the description's tolerances).
    if (acc) optimise(*acc, "acc-ga", "acc-exch", acc.get(), "acc-ga+x");
    if (accw) optimise(*accw, "accw-ga", "accw-exch", accw.get(), "accw-ga+x");
    if (!o.quiet) log::info("select-experiment", "k = " + std::to_string(k) + " done");
  }
  if (acc) {
    // The plan's curve (greedy nested sets) well past the largest k, for the plot.
    const auto plan = calib::plan_selection(*acc, robot.tolerances.unmodelled_m, std::max(40, kmax), 0.0);
    r.plan_curve = plan.curve;
    r.plan_floor_m = plan.floor_mean_m;
  }
  return r;
}

std::string format_candidate_table(const CandidateExperimentResult& r) {
  std::ostringstream o;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "Point selection on real measurements: %zu candidate poses, %zu held out for verification;\n"
                "O1 over the %zu geometric parameters the candidates identify; each set calibrated (geometric)\n"
                "from its own measurements, error = mean over the held-out poses\n",
                r.candidates, r.test, r.identifiable);
  o << buf;
  std::snprintf(buf, sizeof buf,
                "residuals of the all-candidates calibration: %.4f mm RMS per axis, correlation with the nearest pose "
                "(%.0f mm away) %.2f\n",
                r.residuals.rms_per_axis_m * 1e3, r.residuals.neighbour_distance_m * 1e3, r.residuals.neighbour_correlation);
  o << buf;
  if (r.field.length_m > 0) {
    std::snprintf(buf, sizeof buf,
                  "the accuracy criterion's unmodelled field, fitted to the candidates' residual correlogram: length %.0f mm, "
                  "nugget %.2f (\"accw\": independent per pose)\n",
                  r.field.length_m * 1e3, r.field.nugget);
    o << buf;
  }
  std::snprintf(buf, sizeof buf, "%5s %-10s %8s %9s %9s %10s   %s\n", "k", "set", "O1 (mean)", "error mm", "median", "predicted",
                "spread of the error over the sets [mm]");
  o << buf;
  auto mm = [](double v) { return v < 0 ? std::string("failed") : std::to_string(v * 1e3).substr(0, 6); };
  for (const auto& row : r.rows) {
    std::string spread;
    if (row.set != "all") {
      // Many random sets: their percentiles; a few optimiser seeds: the range.
      const bool random = row.set == "random";
      spread = random ? "p10 " + mm(row.error_p10_m) + ", p90 " + mm(row.error_p90_m) + " (" + std::to_string(row.sets) + " sets"
                      : "min " + mm(row.error_min_m) + ", max " + mm(row.error_max_m) + " (" + std::to_string(row.sets) + " seeds";
      spread += row.failed ? ", " + std::to_string(row.failed) + " failed)" : ")";
    }
    std::snprintf(buf, sizeof buf, "%5d %-10s %9.4f %9s %9s %10s   %s\n", row.k, row.set.c_str(), row.oi, mm(row.error_mean_m).c_str(),
                  row.set == "all" ? "" : mm(row.error_median_m).c_str(), row.predicted_mean_m < 0 ? "" : mm(row.predicted_mean_m).c_str(),
                  spread.c_str());
    o << buf;
  }
  for (const auto& row : r.rows) {
    if (row.set != "ga") continue;
    const auto& rnd = r.find(row.k, "random");
    const auto& every = r.find(static_cast<int>(r.candidates), "all");
    const std::string oi_ratio = rnd.oi > 0 ? std::to_string(row.oi / rnd.oi).substr(0, 4) + "x the random mean"
                                            : std::string("0 for every set (fewer equations than parameters)");
    std::snprintf(buf, sizeof buf, "k = %2d: GA O1 = %s; GA error = %.2fx the random mean, %.2fx all candidates'\n", row.k,
                  oi_ratio.c_str(), row.error_mean_m / rnd.error_mean_m, row.error_mean_m / every.error_mean_m);
    o << buf;
  }
  return o.str();
}

std::string format_split_summary(const std::vector<CandidateExperimentResult>& splits, const std::vector<unsigned>& seeds) {
  if (splits.empty()) return "";
  std::ostringstream o;
  char buf[256];
  o << "Over " << splits.size() << " splits (seeds";
  for (auto s : seeds) o << ' ' << s;
  o << "): held-out mean error of each chosen set over its seeds, against the same split's random median\n"
       "and its all-candidates calibration; mean and worst over the splits\n";
  std::snprintf(buf, sizeof buf, "%5s %-10s %10s %12s %12s %12s %12s\n", "k", "set", "error mm", "/random med", "worst", "/all", "worst");
  o << buf;
  const CandidateExperimentResult& first = splits.front();
  std::vector<int> ks;
  for (const auto& row : first.rows) {
    if (row.set != "all" && std::find(ks.begin(), ks.end(), row.k) == ks.end()) ks.push_back(row.k);
  }
  for (int k : ks) {
    for (const auto& row : first.rows) {
      if (row.k != k || row.set == "all") continue;
      double err = 0, to_random = 0, worst_random = 0, to_all = 0, worst_all = 0;
      int n = 0;
      for (const auto& r : splits) {
        const auto& x = r.find(k, row.set);
        if (x.error_mean_m < 0) continue;
        const double all = r.find(static_cast<int>(r.candidates), "all").error_mean_m;
        const double med = r.find(k, "random").error_median_m;
        const double e = row.set == "random" ? x.error_median_m : x.error_mean_m;
        err += e;
        to_random += e / med;
        to_all += e / all;
        worst_random = std::max(worst_random, e / med);
        worst_all = std::max(worst_all, e / all);
        ++n;
      }
      if (n == 0) continue;
      std::snprintf(buf, sizeof buf, "%5d %-10s %10.4f %12.3f %12.3f %12.3f %12.3f\n", k, (row.set == "random" ? "random med" : row.set.c_str()),
                    err / n * 1e3, to_random / n, worst_random, to_all / n, worst_all);
      o << buf;
    }
  }
  double all = 0;
  for (const auto& r : splits) all += r.find(static_cast<int>(r.candidates), "all").error_mean_m;
  std::snprintf(buf, sizeof buf, "all candidates: %.4f mm (mean over the splits)\n", all / static_cast<double>(splits.size()) * 1e3);
  o << buf;
  return o.str();
}

std::string write_candidate_fig12(const CandidateExperimentResult& r, const std::string& dir) {
  std::filesystem::create_directories(dir);
  const std::string csv = dir + "/fig12_real.csv";
  {
    io::CsvWriter f(csv, {"k", "set", "oi", "error_mm"});
    f.comment("set: 0 random, 1 ga, 2 exchange (O1), 3 the accuracy criterion, 4 O4; error on the held-out poses");
    for (const auto& p : r.sets) {
      const double code = p.set == "random" ? 0.0 : p.set == "ga" ? 1.0 : p.set == "exchange" ? 2.0 : p.set.rfind("o4", 0) == 0 ? 4.0 : 3.0;
      f.row({double(p.k), code, p.oi, p.error_m * 1e3});
    }
  }
  const std::string png = dir + "/fig12_real.png";
  const double every_mm = r.find(static_cast<int>(r.candidates), "all").error_mean_m * 1e3;
  std::ostringstream g;
  {
    g << "set terminal pngcairo size 800,550 noenhanced\nset datafile separator ','\n"
      << "set output '" << png << "'\nset title 'Fig. 12 on real measurements: O1 vs held-out error (" << r.candidates
      << " candidates, " << r.test << " held out)'\n"
      << "set xlabel 'O1'\nset ylabel 'mean error on the held-out poses [mm]'\nset logscale y\nset key outside\n"
      << "set arrow from graph 0, first " << every_mm << " to graph 1, first " << every_mm << " nohead dt 2\n"
      << "plot '" << csv << "' using ($2 == 0 ? $3 : 1/0):4 with points pt 6 ps 0.6 title 'random',"
      << " '' using ($2 == 1 ? $3 : 1/0):4 with points pt 7 title 'GA',"
      << " '' using ($2 == 2 ? $3 : 1/0):4 with points pt 5 title 'exchange',"
      << " '' using ($2 == 3 ? $3 : 1/0):4 with points pt 9 title 'accuracy criterion (GA, exchange)',"
      << " '' using ($2 == 4 ? $3 : 1/0):4 with points pt 11 title 'O4 (GA, exchange)',"
      << " 1/0 with lines dt 2 lc black title 'all candidates'\n";
  }
  return run_gnuplot(dir + "/fig12_real.gp", g.str()) ? png : "";
}

void write_plan_curve(const std::string& csv, const std::vector<calib::SelectionPlanPoint>& curve, double floor_m) {
  io::CsvWriter w(csv, {"k", "predicted_mean_mm", "model_rms_mm"});
  w.comment("predicted mean verification error of a geometric calibration from k poses; floor " + std::to_string(floor_m * 1e3) +
            " mm");
  for (const auto& c : curve) w.row({double(c.k), c.predicted_mean_m * 1e3, c.model_rms_m * 1e3});
}

std::string write_plan_plot(const PlanPlot& p, const std::string& csv, const std::string& png) {
  write_plan_curve(csv, p.curve, p.floor_m);
  std::vector<std::string> sets;
  for (const auto& m : p.measured) {
    if (std::find(sets.begin(), sets.end(), m.set) == sets.end()) sets.push_back(m.set);
  }
  const std::string measured_csv = csv + ".measured.csv";
  if (!p.measured.empty()) {
    io::CsvWriter w(measured_csv, {"k", "set", "error_mm"});
    std::string legend = "set:";
    for (std::size_t i = 0; i < sets.size(); ++i) legend += " " + std::to_string(i) + " " + sets[i];
    w.comment(legend);
    for (const auto& m : p.measured) {
      const auto i = static_cast<double>(std::find(sets.begin(), sets.end(), m.set) - sets.begin());
      w.row({double(m.k), i, m.error_m * 1e3});
    }
  }
  const std::string gp = png + ".gp";
  std::ostringstream g;
  {
    g << "set terminal pngcairo size 850,550 noenhanced\nset datafile separator ','\nset output '" << png << "'\n"
      << "set title '" << p.title << "'\nset xlabel 'number of poses k'\nset ylabel 'mean verification error [mm]'\n"
      << "set logscale y\nset key top right\nset grid\n";
    if (p.chosen_k > 0) g << "set arrow from first " << p.chosen_k << ", graph 0 to first " << p.chosen_k << ", graph 1 nohead dt 3 lc rgb 'dark-green'\n"
                          << "set label 'chosen k = " << p.chosen_k << "' at first " << p.chosen_k << ", graph 0.95 offset 0.5,0\n";
    g << "plot '" << csv << "' using 1:2 with linespoints pt 7 ps 0.5 lc rgb 'navy' title 'predicted (plan)', "
      << p.floor_m * 1e3 << " with lines dt 2 lc rgb 'gray40' title 'floor (unmodelled error)'";
    if (p.target_m > 0) g << ", " << p.target_m * 1e3 << " with lines dt 4 lc rgb 'dark-green' title 'target'";
    if (p.all_m > 0) g << ", " << p.all_m * 1e3 << " with lines dt 1 lc rgb 'black' title 'all candidates (measured)'";
    const int pts[] = {6, 9, 5, 11, 13, 4};
    for (std::size_t i = 0; i < sets.size(); ++i) {
      g << ", '" << measured_csv << "' using ($2 == " << i << " ? $1 : 1/0):3 with points pt " << pts[i % 6] << " ps 1.3 title '"
        << sets[i] << " (measured)'";
    }
    g << "\n";
  }
  return run_gnuplot(gp, g.str()) ? png : "";
}

std::string write_candidate_plan(const CandidateExperimentResult& r, const std::string& dir) {
  if (r.plan_curve.empty()) return "";
  std::filesystem::create_directories(dir);
  PlanPlot p;
  p.title = "The plan on real measurements: predicted vs held-out error (" + std::to_string(r.candidates) + " candidates, " +
            std::to_string(r.test) + " held out)";
  p.curve = r.plan_curve;
  p.floor_m = r.plan_floor_m;
  for (const auto& row : r.rows) {
    if (row.set == "all") p.all_m = row.error_mean_m;
    if (row.error_mean_m < 0) continue;
    if (row.set == "acc-ga") p.measured.push_back({row.k, "GA, accuracy criterion (mean of seeds)", row.error_mean_m});
    if (row.set == "acc-ga+x") p.measured.push_back({row.k, "GA + exchange, accuracy criterion (mean of seeds)", row.error_mean_m});
    if (row.set == "acc-exch") p.measured.push_back({row.k, "exchange, accuracy criterion (mean of seeds)", row.error_mean_m});
    if (row.set == "random" && row.error_median_m > 0) p.measured.push_back({row.k, "random (median)", row.error_median_m});
  }
  return write_plan_plot(p, dir + "/plan_real.csv", dir + "/plan_real.png");
}

}  // namespace pa10::experiments
