// Campaign over the in-process bus with the embedded emulators: interrupted and resumed, the file
// holds every point exactly once and agrees with an uninterrupted run within tracker noise.
#include "campaign.hpp"
#include "pa10/calib/robot_io.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/ik.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <map>
#include <thread>

using namespace pa10;

namespace {
std::vector<tools::CampaignPoint> points(const RobotDescription& r, int n) {
  const KinematicModel m(r.nominal_parameters());
  const JointLimits lim{r.lower_limits(), r.upper_limits()};
  const auto T = calib::tracker_from_base(r.nominal_parameters());
  const auto grid = calib::paper_grid_base();
  std::vector<tools::CampaignPoint> p;
  for (int i = 0; i < n; ++i) {
    p.push_back({i, solve_position_ik(m, lim, T * grid[static_cast<std::size_t>(i * 7 % 100)], r.reference_posture_rad,
                                      r.reference_posture_rad).q_rad});
  }
  return p;
}
std::map<int, Vector3d> read_rows(const std::string& path) {
  const auto t = calib::read_csv(path);
  const auto pos = calib::positions_from(t);
  std::map<int, Vector3d> out;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const int id = static_cast<int>(t.number(i, t.column("point_id")));
    REQUIRE(out.count(id) == 0);  // never measured twice
    out[id] = pos[i];
  }
  return out;
}
}  // namespace

TEST_CASE("campaign interrupted and resumed: every point exactly once, equal within noise", "[campaign]") {
  const std::string twin = std::string(PA10_SOURCE_DIR) + "/twins/default.yaml";
  const auto robot = calib::load_robot_yaml(std::string(PA10_SOURCE_DIR) + "/robots/pa10-7c.yaml");
  const auto pts = points(robot, 8);
  const std::string dir = "/tmp/pa10_campaign_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  tools::CampaignOptions o;
  o.twin_path = twin;
  o.quiet = true;
  o.max_velocity_rad_s = 2.0;
  o.max_acceleration_rad_s2 = 10.0;
  // Uninterrupted reference.
  std::atomic<bool> never{false};
  const auto full = tools::run_campaign(robot, pts, dir + "/full.csv", false, o, never);
  REQUIRE(full.measured == 8);
  // Interrupted after about 3 points, then resumed.
  std::atomic<bool> stop{false};
  std::thread stopper([&] {
    // (No Catch2 assertions on this thread: count rows with the plain reader.)
    auto rows = [&] {
      try {
        return calib::read_csv(dir + "/part.csv").size();
      } catch (...) {
        return std::size_t{0};
      }
    };
    while (rows() < 3) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    stop = true;
  });
  const auto first = tools::run_campaign(robot, pts, dir + "/part.csv", false, o, stop);
  stopper.join();
  CHECK(first.interrupted);
  CHECK(first.measured >= 3);
  CHECK(first.measured < 8);
  CHECK_THROWS(tools::run_campaign(robot, pts, dir + "/part.csv", false, o, never));  // no silent overwrite
  const auto second = tools::run_campaign(robot, pts, dir + "/part.csv", true, o, never);
  CHECK(second.skipped == first.measured);
  CHECK(first.measured + second.measured == 8);
  const auto a = read_rows(dir + "/full.csv"), b = read_rows(dir + "/part.csv");
  REQUIRE(b.size() == 8);
  for (const auto& [id, p] : a) CHECK((b.at(id) - p).norm() < 1e-4);  // tracker noise is ~10 um
  std::filesystem::remove_all(dir);
}
