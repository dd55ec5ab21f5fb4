// The embedded simulated arm of any description (vcan::SimulatedArm): its rules counted in cycles
// on simulated time, and the runtime (campaign, resume, real-time loop with compensation) moving a
// 6-axis arm through it, measured by the tracker emulator over 127.0.0.1 TCP.
#include "pa10/calib/pipeline.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/compensator/ik.hpp"
#include "pa10/experiments/embedded.hpp"
#include "pa10/io/calibration_file.hpp"
#include "pa10/io/robot_io.hpp"
#include "pa10/runtime/campaign.hpp"
#include "pa10/runtime/rt_loop.hpp"
#include "pa10/vcan/simulated_arm.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <unistd.h>

using namespace pa10;

namespace {
const std::string kSrc = PA10_SOURCE_DIR;

vcan::SimulatedArmOptions six_axis() {
  vcan::SimulatedArmOptions o;
  o.name = "six";
  o.lower = JointVector::Constant(6, -1.0);
  o.upper = JointVector::Constant(6, 1.0);
  o.initial = JointVector::Zero(6);
  return o;
}

void wait_cycles(vcan::SimClock& clock, int n) {
  for (int k = 0; k < n; ++k) clock.sleep_until(clock.now() + std::chrono::microseconds(2000));
}

runtime::CampaignOptions brisk() {
  runtime::CampaignOptions o;
  o.run.quiet = true;
  o.run.max_velocity_rad_s = 2.0;
  o.run.max_acceleration_rad_s2 = 10.0;
  return o;
}

experiments::EmbeddedOptions embedded_on_robot() {
  experiments::EmbeddedOptions e;
  e.twin_path = kSrc + "/twins/default.yaml";
  e.sim_pace = 0;
  e.twin_of_robot = true;  // the default twin's errors on the UR5e
  return e;
}

std::vector<runtime::CampaignPoint> grid_points(const RobotDescription& r, int n) {
  const KinematicModel m = r.nominal_model();
  const JointLimits lim{r.lower_limits(), r.upper_limits()};
  const auto T = calib::tracker_from_base(r.nominal_parameters());
  const auto grid = calib::teaching_grid_base(calib::working_box(r));
  std::vector<runtime::CampaignPoint> p;
  for (int i = 0; i < n; ++i) {
    const auto ik = solve_position_ik(m, lim, T * grid[static_cast<std::size_t>(i * 37 % 100)], r.reference_posture_rad, r.reference_posture_rad);
    REQUIRE(ik.status == IkStatus::kConverged);
    p.push_back({i, ik.q_rad});
  }
  return p;
}
}  // namespace

TEST_CASE("simulated arm: targets beyond a limit or the step bound are refused, the previous one held", "[simulated-arm]") {
  vcan::SimClock clock;
  vcan::SimulatedPlant plant(clock, six_axis());
  vcan::SimulatedArm arm(plant);
  REQUIRE(arm.joints() == 6);
  arm.bring_up();
  JointVector t = JointVector::Zero(6);
  t[2] = 0.005;
  CHECK(arm.cycle(t) == drivers::CycleStatus::kOk);
  wait_cycles(clock, 1);
  JointVector far = t;
  far[2] += 0.02;  // beyond 0.01 per cycle
  CHECK(arm.cycle(far) == drivers::CycleStatus::kTargetRefused);
  CHECK(arm.last_target()[2] == 0.005);
  wait_cycles(clock, 1);
  JointVector out = JointVector::Constant(6, 0.0);
  out[0] = 1.001;  // beyond the upper limit, within a step of nothing: still refused
  CHECK(arm.cycle(out) == drivers::CycleStatus::kTargetRefused);
  CHECK(arm.cycle(JointVector::Zero(7)) == drivers::CycleStatus::kTargetRefused);  // another joint count
  CHECK(arm.stats().refused == 3);
  for (int k = 0; k < 150; ++k) {  // (a step: the servo's acceleration bound needs ~80 cycles to settle it)
    arm.cycle(t);
    wait_cycles(clock, 1);
  }
  CHECK(std::abs(plant.true_position()[2] - 0.005) < 1e-9);  // it went to the accepted target
  CHECK(std::abs(arm.position()[2] - 0.005) <= 0.5e-6 + 1e-12);  // reported at the encoder's resolution
  CHECK(arm.fault() == drivers::DriverFault::kNone);
}

TEST_CASE("simulated arm: three cycles without a command are allowed, the fourth brakes it and faults", "[simulated-arm]") {
  vcan::SimClock clock;
  vcan::SimulatedPlant plant(clock, six_axis());
  vcan::SimulatedArm arm(plant);
  arm.bring_up();
  JointVector t = JointVector::Zero(6);
  // Moving at speed (0.005 rad per cycle), then the commands stop.
  for (int k = 1; k <= 60; ++k) {
    t[1] = 0.005 * k;
    REQUIRE(arm.cycle(t) == drivers::CycleStatus::kOk);
    wait_cycles(clock, 1);
  }
  wait_cycles(clock, 2);  // 3 ticks since the last command (one counted above)
  CHECK(plant.state() == vcan::PlantState::kEnabled);
  CHECK(arm.cycle(t) == drivers::CycleStatus::kOk);  // commands again in time
  wait_cycles(clock, 4);  // 4 ticks without one
  CHECK(plant.state() == vcan::PlantState::kFault);
  CHECK(plant.watchdog_trips() == 1);
  CHECK(arm.cycle(t) == drivers::CycleStatus::kFaulted);
  CHECK(arm.fault() == drivers::DriverFault::kControllerFault);
  CHECK_THAT(arm.fault_message(), Catch::Contains("3 cycles without a command"));
  CHECK(arm.cycle(t) == drivers::CycleStatus::kFaulted);  // stays faulted: the first fault is kept
  arm.hold_and_shutdown();
  CHECK(plant.standing());
  // The next session resets the controller's fault and holds where the arm stands.
  vcan::SimulatedArm again(plant);
  again.bring_up();
  CHECK(plant.state() == vcan::PlantState::kEnabled);
  CHECK((again.last_target() - plant.reported()).norm() < 1e-12);
}

TEST_CASE("simulated arm: the quick stop brings a moving arm to a stand within its cycles and switches it off", "[simulated-arm]") {
  vcan::SimClock clock;
  auto o = six_axis();
  o.max_acceleration = 20.0;
  vcan::SimulatedPlant plant(clock, o);
  {
    vcan::SimulatedArm arm(plant);
    arm.bring_up();
    JointVector t = JointVector::Zero(6);
    for (int k = 1; k <= 100; ++k) {
      t[0] = std::min(0.8, 0.008 * k);  // 4 rad/s is beyond the joints' 2 rad/s: the plant lags, moving at 2 rad/s
      arm.cycle(t);
      wait_cycles(clock, 1);
    }
    const auto t0 = clock.now();
    arm.hold_and_shutdown();
    // 2 rad/s at 20 rad/s^2: 0.1 s = 50 cycles of braking; the options allow 10 cycles of hold,
    // so the stop is cut short and the brake (state off) holds the rest: the plant stands still.
    CHECK(clock.now() - t0 <= std::chrono::microseconds(2000 * o.quick_stop_cycles));
    CHECK(plant.state() == vcan::PlantState::kOff);
    CHECK(plant.standing());
  }  // the destructor does nothing more
  CHECK(plant.state() == vcan::PlantState::kOff);
}

TEST_CASE("campaign on a 6-axis arm (UR5e): the simulated arm, rows in the arm's joint columns, resumed without a point twice", "[simulated-arm]") {
  const auto robot = io::load_robot_yaml(kSrc + "/robots/ur5e.yaml");
  const auto pts = grid_points(robot, 6);
  const std::string dir = "/tmp/pa10_simarm_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  const runtime::CampaignOptions o = brisk();
  std::atomic<bool> never{false};
  const std::string file = dir + "/m.csv";
  std::filesystem::remove(file);
  {
    experiments::EmbeddedArm arm(robot, o.run, embedded_on_robot(), true);
    REQUIRE(arm.plant() != nullptr);  // "auto": a 6-joint description gets the simulated arm
    CHECK_THROWS_AS(arm.controller(), Error);
    const auto r = runtime::run_campaign(pts, file, false, arm.link(), o, never);
    CHECK(r.measured == 6);
    CHECK(r.failed == 0);
    CHECK(arm.plant()->state() == vcan::PlantState::kOff);  // ended switched off
    // Each row is the twin's arm where it stood, measured by the tracker (noise ~ 10 um at 2.5 m).
    for (const auto& row : r.rows) {
      REQUIRE(row.q_rad.size() == 6);
      CHECK((row.p_tracker_m - arm.twin().true_position(row.q_rad)).norm() < 1e-4);
    }
  }
  const auto t = io::read_csv(file);
  CHECK(t.size() == 6);
  CHECK(t.column("q6_rad") >= 0);
  CHECK_THROWS(t.column("q7_rad"));
  {
    experiments::EmbeddedArm arm(robot, o.run, embedded_on_robot(), true);
    const auto r = runtime::run_campaign(pts, file, true, arm.link(), o, never);
    CHECK(r.skipped == 6);
    CHECK(r.measured == 0);
  }
  // A file of another arm (7 joint columns) is not continued.
  {
    std::ofstream f(dir + "/seven.csv");
    f << "point_id,q1_rad,q2_rad,q3_rad,q4_rad,q5_rad,q6_rad,q7_rad,x_mm,y_mm,z_mm\n0,0,0,0,0,0,0,0,1,2,3\n";
  }
  experiments::EmbeddedArm arm(robot, o.run, embedded_on_robot(), true);
  try {
    runtime::run_campaign(pts, dir + "/seven.csv", true, arm.link(), o, never);
    FAIL("a 7-joint file was resumed by a 6-joint arm");
  } catch (const FileError& e) {
    CHECK_THAT(std::string(e.what()), Catch::Contains("q7_rad"));
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("real-time loop on a 6-axis arm (UR5e): a geometric calibration from its own campaign compensates every cycle", "[simulated-arm]") {
  const auto robot = io::load_robot_yaml(kSrc + "/robots/ur5e.yaml");
  const std::string dir = "/tmp/pa10_simarm_rt_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  const runtime::CampaignOptions o = brisk();
  std::atomic<bool> never{false};
  std::vector<io::Measurement> rows;
  {
    experiments::EmbeddedArm arm(robot, o.run, embedded_on_robot(), true);
    rows = runtime::run_campaign(grid_points(robot, 40), dir + "/grid.csv", false, arm.link(), o, never).rows;
  }
  REQUIRE(rows.size() == 40);
  const auto geometric = calib::calibrate(robot, rows, calib::CalibrateOptions{});
  const auto nominal = calib::nominal_calibration(robot, rows);
  const auto T = calib::tracker_from_base(robot.nominal_parameters());
  const auto targets = calib::transform(T, calib::trial_circle_base(calib::working_box(robot), 1));
  auto mean_error = [&](const io::Calibration& cal) {
    const auto params = std::make_unique<CompensatorParams>(io::make_compensator_params(cal));
    runtime::RtOptions ro;
    ro.run = o.run;
    experiments::EmbeddedArm arm(robot, ro.run, embedded_on_robot(), true);
    const auto r = runtime::run_program(*params, runtime::program_through(targets, 0.2, 10), arm.link(), ro, never);
    REQUIRE(r.completed);
    CHECK(r.refused == 0);
    double sum = 0;
    int n = 0;
    for (const auto& st : r.stops) {
      REQUIRE(st.ok);
      REQUIRE(st.q_fb_rad.size() == 6);
      sum += (st.measured_m - targets[static_cast<std::size_t>(st.point_id)]).norm();
      ++n;
    }
    REQUIRE(n >= 10);  // every 10th of the 100 circle points
    return sum / n;
  };
  const double e_nominal = mean_error(nominal), e_geometric = mean_error(geometric);
  WARN("UR5e twin, the loop's stops on the trial circle: nominal " << e_nominal * 1e3 << " mm, geometric " << e_geometric * 1e3 << " mm");
  CHECK(e_nominal > 1e-3);              // the default twin's errors: millimetres
  CHECK(e_geometric < e_nominal / 10);  // the compensated loop removes most of it
  std::filesystem::remove_all(dir);
}
