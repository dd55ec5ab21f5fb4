// How calibrate --method auto grows with the campaign (issue 37, item 6): on the UR5e twin
// (twins/default.yaml for its chain), n poses drawn in the working box, the whole auto pipeline
// (5-fold CV of every method, then the shipped one refitted), its time, the CV's time per method,
// the process's peak memory, and the shipped model's error on 300 fresh poses. A program that
// prints numbers, not a test. Usage: pa10_bench_scaling [n ...] (default 150 600)
#include "pa10/calib/pipeline.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/ik.hpp"
#include "pa10/io/robot_io.hpp"
#include "pa10/vcan/twin.hpp"

#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>

using namespace pa10;

namespace {

std::vector<io::Measurement> measure(const vcan::DigitalTwin& twin, const RobotDescription& r, int n, unsigned seed) {
  const auto box = calib::working_box(r);
  const KinematicModel nominal = r.nominal_model();
  const JointLimits lim{r.lower_limits(), r.upper_limits()};
  const Eigen::Isometry3d T = calib::tracker_from_base(r.nominal_parameters());
  std::mt19937_64 rng(seed), noise(seed + 1000);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<io::Measurement> m;
  while (static_cast<int>(m.size()) < n) {
    const Vector3d b = box.lo_m + (box.hi_m - box.lo_m).cwiseProduct(Vector3d(u(rng), u(rng), u(rng)));
    const auto ik = solve_position_ik(nominal, lim, T * b, r.reference_posture_rad, r.reference_posture_rad);
    if (ik.status != IkStatus::kConverged) continue;
    m.push_back({ik.q_rad, twin.measure(ik.q_rad, noise), static_cast<int>(m.size()) + 2});
  }
  return m;
}

double peak_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> sizes;
  for (int i = 1; i < argc; ++i) sizes.push_back(std::atoi(argv[i]));
  if (sizes.empty()) sizes = {150, 600};
  const RobotDescription robot = io::load_robot_yaml(std::string(PA10_SOURCE_DIR) + "/robots/ur5e.yaml");
  const vcan::DigitalTwin twin(robot, vcan::for_robot(vcan::load_twin_config(std::string(PA10_SOURCE_DIR) + "/twins/default.yaml"), robot));
  const auto fresh = measure(twin, robot, 300, 99);
  std::printf("calibrate --method auto on the UR5e twin: poses, seconds, peak MiB, shipped, held-out mean mm (300 fresh poses); "
              "CV seconds per method\n");
  for (int n : sizes) {
    const auto m = measure(twin, robot, n, 1);
    calib::CalibrateOptions o;
    o.method = "auto";
    const auto t0 = std::chrono::steady_clock::now();
    const io::Calibration c = calib::calibrate(robot, m, o);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto p = std::make_unique<CompensatorParams>(io::make_compensator_params(c));
    double held = 0;
    for (const auto& x : fresh) held += (calib::predict(*p, x.q_rad) - x.p_tracker_m).norm();
    held /= static_cast<double>(fresh.size());
    std::printf("%6d %9.1f %9.0f %-18s %.4f  |", n, secs, peak_mib(), c.method.c_str(), held * 1e3);
    if (c.fit.cross_validation) {
      for (const auto& r : c.fit.cross_validation->rows) std::printf(" %s %.1f", r.method.c_str(), r.seconds);
    }
    std::printf("\n");
    std::fflush(stdout);
  }
  return 0;
}
