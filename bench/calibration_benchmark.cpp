// Benchmark of the offline chain on the default twin's 100-point grid (a program, not a test):
// geometric calibration (registration + LM), Method I, network training; and point selection,
// 12 of 400 Motoman right workspace postures by each criterion. Prints median and max of
// repeated runs.
#include "pa10/calib/identification.hpp"
#include "pa10/calib/pipeline.hpp"
#include "pa10/calib/point_selection.hpp"
#include "pa10/calib/io_types.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/stats.hpp"
#include "pa10/compensator/ik.hpp"
#include "pa10/vcan/twin.hpp"

#include <chrono>
#include <cstdio>

using namespace pa10;

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::atoi(argv[1]) : 20;
  const auto cfg = vcan::load_twin_config(std::string(PA10_SOURCE_DIR) + "/twins/default.yaml");
  const auto robot = calib::load_robot_yaml(cfg.robot_path);
  const vcan::DigitalTwin twin(robot, cfg);
  const auto m = vcan::measure_teaching_grid(twin, 1);
  auto time = [&](const char* name, int n, auto&& f) {
    std::vector<double> t;
    for (int i = 0; i < n; ++i) {
      const auto a = std::chrono::steady_clock::now();
      f();
      t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
    }
    const auto s = summarize(t);
    std::printf("%-40s %10.2f %10.2f %6d\n", name, s.median, s.max, n);
  };
  std::printf("pa10cal calibration benchmark (default twin, 100 grid points, milliseconds)\n");
  std::printf("%-40s %10s %10s %6s\n", "step", "median", "max", "runs");
  calib::FitResult geo;
  time("geometric (registration + LM, 37)", reps, [&] { geo = calib::calibrate_geometric(robot, m); });
  std::printf("  -> %d iterations, rank %d, mean residual %.4f mm\n", geo.iterations, geo.identifiability.effective_rank,
              geo.after.mean * 1e3);
  time("method I (LM, 68, from geometric)", reps, [&] { (void)calib::calibrate_method1(geo, m); });
  calib::CalibrateOptions o;
  o.method = "nn";
  time("method II (geometric + targets + RPROP)", std::max(1, reps / 4), [&] { (void)calib::calibrate(robot, m, o); });
  o.network_input = NetworkInput::kJoints;
  time("method II, joint-space input", std::max(1, reps / 4), [&] { (void)calib::calibrate(robot, m, o); });

  // select-points --candidates --count 12 (the default optimiser among candidates: GA + exchange).
  std::printf("point selection: 12 of 400 Motoman right workspace postures, GA (1000 generations) + exchange\n");
  auto right = calib::load_robot_yaml(std::string(PA10_SOURCE_DIR) + "/robots/motoman-right.yaml");
  const KinematicModel rm = right.nominal_model();
  const auto cand = calib::workspace_postures(right, 400, 3);
  calib::GaOptions gs;
  gs.points = 12;
  const int sel_reps = std::max(1, reps / 4);
  auto select = [&](const char* name, calib::SelectionProblem& p) {
    time(name, sel_reps, [&] { (void)calib::select_points_ga_exchange(p, gs, calib::polish_budget(12, cand.size())); });
  };
  calib::CandidateSelectionProblem o1(rm, cand, {});
  select("O1", o1);
  auto field = calib::accuracy_problem(right, rm, cand);
  select("accuracy, smooth unmodelled field", field);
  right.tolerances.unmodelled_length_m = 0;
  auto independent = calib::accuracy_problem(right, rm, cand);
  select("accuracy, independent unmodelled", independent);
  return 0;
}
