// The real-time correction loop: programs, a full run over the embedded emulators (loopback CAN,
// tracker on 127.0.0.1 TCP), no allocation on the loop thread, Ctrl-C, the enforce policy.
#include "alloc_hook.hpp"
#include "pa10/experiments/embedded.hpp"
#include "pa10/runtime/realtime.hpp"
#include "pa10/runtime/rt_loop.hpp"
#include "pa10/io/calibration_file.hpp"
#include "pa10/io/csv.hpp"
#include "pa10/calib/pipeline.hpp"
#include "pa10/io/robot_io.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/errors.hpp"

#include <catch2/catch.hpp>

#include <cstdio>

#include <pthread.h>
#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

using namespace pa10;


namespace {
const std::string kSrc = PA10_SOURCE_DIR;
std::string tmp(const std::string& name) { return "/tmp/pa10_rt_" + std::to_string(::getpid()) + "_" + name; }
experiments::EmbeddedOptions embedded() {
  experiments::EmbeddedOptions e;
  e.twin_path = kSrc + "/twins/default.yaml";
  e.sim_pace = 0;  // simulated time as fast as it computes
  return e;
}
std::vector<Vector3d> circle_tracker(const RobotDescription& robot, std::size_t n) {
  auto c = calib::transform(calib::tracker_from_base(robot.nominal_parameters()), calib::trial_circle_base(1));
  c.resize(n);
  return c;
}
}  // namespace

TEST_CASE("Cartesian programs: interpolation, generated programs, errors name the line", "[rt]") {
  runtime::CartesianProgram p;
  p.waypoints = {{0.0, Vector3d(0, 0, 0), false, 0}, {1.0, Vector3d(1, 0, 0), false, 1}, {3.0, Vector3d(1, 2, 0), true, 2}};
  CHECK(p.at(-1.0).isApprox(Vector3d(0, 0, 0)));
  CHECK(p.at(0.25).isApprox(Vector3d(0.25, 0, 0)));
  CHECK(p.at(2.0).isApprox(Vector3d(1, 1, 0)));
  CHECK(p.at(9.0).isApprox(Vector3d(1, 2, 0)));
  CHECK(p.duration_s() == 3.0);
  // Generated: passes through every target, stops at every 2nd with zero speed, peak speed bound.
  const std::vector<Vector3d> t{{0, 0, 0}, {0.1, 0, 0}, {0.1, 0.1, 0}, {0, 0.1, 0}, {0, 0, 0}};
  const auto g = runtime::program_through(t, 0.2, 2);
  int stops = 0;
  double vmax = 0;
  for (std::size_t i = 0; i + 1 < g.waypoints.size(); ++i) {
    const auto& a = g.waypoints[i];
    const auto& b = g.waypoints[i + 1];
    REQUIRE(b.t_s > a.t_s);
    vmax = std::max(vmax, (b.p_m - a.p_m).norm() / (b.t_s - a.t_s));
    stops += a.measure;
  }
  stops += g.waypoints.back().measure;
  CHECK(stops == 3);  // targets 0, 2 and 4
  CHECK(vmax <= 0.2 * 1.01);
  CHECK(vmax > 0.15);
  for (const auto& w : g.waypoints) {
    if (w.point_id >= 0) CHECK((w.p_m - t[static_cast<std::size_t>(w.point_id)]).norm() < 1e-12);
  }
  // Round trip through the file, and bad files.
  const std::string f = tmp("prog.csv");
  runtime::save_program(f, g);
  const auto r = runtime::load_program(f);
  REQUIRE(r.waypoints.size() == g.waypoints.size());
  CHECK((r.at(0.3) - g.at(0.3)).norm() < 1e-12);
  auto bad = [&](const std::string& body, const std::string& expect) {
    std::ofstream(f) << body;
    try {
      runtime::load_program(f);
      FAIL("accepted: " << body);
    } catch (const FileError& e) {
      INFO(e.what());
      CHECK(std::string(e.what()).find(expect) != std::string::npos);
    }
  };
  bad("t_s,x_mm,y_mm,z_mm\n0,1,2,3\n0.5,1,2,3\n0.5,1,2,4\n", ":4: t_s: times must increase");
  bad("t_s,x_mm,y_mm,z_mm\n0.1,1,2,3\n", ":2: t_s: the first waypoint must be at t_s = 0");
  bad("t_s,x_mm,y_mm,z_mm,measure\n0,1,2,3,2\n", ":2: measure: must be 0 or 1");
  bad("t_s,x_mm,y_mm\n0,1,2\n", "z_mm");
  bad("t_s,x_mm,y_mm,z_mm\n0,1,nan,3\n", ":2: y_mm");
  std::filesystem::remove(f);
}

TEST_CASE("real-time loop on the embedded arm: program completes, stops measured, commands as offline, no allocation",
          "[rt][loopback]") {
  const auto robot = io::load_robot_yaml(kSrc + "/robots/pa10-7c.yaml");
  const auto cal = io::load_calibration(PA10_GENERATED_CALIBRATION);
  const auto params = io::make_compensator_params(cal);
  const auto targets = circle_tracker(robot, 21);
  const auto program = runtime::program_through(targets, 0.4, 4);
  runtime::RtOptions o;
  o.policy = runtime::RtPolicy::kIgnore;
  o.run.quiet = true;
  o.log_csv = tmp("log.csv");
  o.measurements_csv = tmp("m.csv");
  std::filesystem::remove(o.measurements_csv);
  std::size_t loop_allocations = 999;
  o.loop_probe = [&](bool start) {
    if (start) {
      test::start_counting_this_thread();
    } else {
      loop_allocations = test::stop_counting_this_thread();
    }
  };
  std::atomic<bool> never{false};
  experiments::EmbeddedArm arm(robot, o.run, embedded(), true);
  const auto r = runtime::run_program(params, program, arm.link(), o, never);
  INFO(runtime::format_rt_stats(r));
  REQUIRE(r.completed);
  CHECK(r.simulated);
  if (test::counting_supported()) {
    CHECK(loop_allocations == 0);
  } else {
    WARN("sanitizer build: allocations on the loop thread are not counted");
  }
  CHECK(r.refused == 0);
  REQUIRE(r.stops.size() == 6);  // targets 0, 4, 8, 12, 16, 20
  // Each stop's command is the offline correction of its target (same compensator, warm start
  // in the loop vs one call offline: equal to the IK tolerance), and the twin's reflector is
  // where the Method II calibration says (its Trial 1 error on the twin is ~0.15 mm).
  const auto offline = calib::correct_targets(params, targets);
  double worst = 0;
  for (const auto& s : r.stops) {
    REQUIRE(s.ok);
    const auto& off = offline[static_cast<std::size_t>(s.point_id)];
    REQUIRE(off.status == CorrectionStatus::kOk);
    CHECK((s.q_cmd_rad - off.q_rad).cwiseAbs().maxCoeff() < 1e-6);
    worst = std::max(worst, (s.measured_m - targets[static_cast<std::size_t>(s.point_id)]).norm());
  }
  INFO("worst error at a stop " << worst * 1e3 << " mm");
  CHECK(worst < 0.4e-3);
  // The files: one measurement row per stop, one log row per cycle.
  const auto m = io::read_csv(o.measurements_csv);
  CHECK(m.size() == 6);
  const auto log = io::read_csv(o.log_csv);
  CHECK(static_cast<long>(log.size()) == r.cycles);
  CHECK(log.has_column("compensator_us"));
  CHECK(r.cycles > static_cast<long>(program.duration_s() / 0.002));
  // Simulated time: every period is the cycle, exactly; the driver missed nothing.
  CHECK(r.period_us.median == 2000.0);
  CHECK(r.period_us.max == 2000.0);
  CHECK(r.missed_feedback == 0);
  CHECK(r.overruns == 0);
  // The arm ends held and servo-off.
  const auto e = arm.controller().snapshot();
  CHECK(e.state == fw::State::kSwitchOnDisabled);
  CHECK(e.brake_engaged);
  std::filesystem::remove(o.log_csv);
  std::filesystem::remove(o.measurements_csv);
}

TEST_CASE("real-time loop interrupted (Ctrl-C): the arm is held, the log and the measurements stay valid", "[rt][loopback]") {
  const auto robot = io::load_robot_yaml(kSrc + "/robots/pa10-7c.yaml");
  const auto params = io::make_compensator_params(io::load_calibration(PA10_GENERATED_CALIBRATION));
  const auto program = runtime::program_through(circle_tracker(robot, 60), 0.1, 3);
  runtime::RtOptions o;
  o.policy = runtime::RtPolicy::kIgnore;
  o.run.quiet = true;
  o.log_csv = tmp("log2.csv");
  o.log_capacity = 256;  // smaller than the run: the ring keeps the last 256 cycles
  o.measurements_csv = tmp("m2.csv");
  std::filesystem::remove(o.measurements_csv);
  std::atomic<bool> stop{false};
  experiments::EmbeddedArm arm(robot, o.run, embedded(), true);
  // Ctrl-C once 3 rows are in the file (the signal handler only sets this flag).
  std::thread t([&] {
    auto rows = [&] {
      try {
        return io::read_csv(o.measurements_csv).size();
      } catch (...) {
        return std::size_t{0};
      }
    };
    while (rows() < 3) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    stop = true;
  });
  const auto r = runtime::run_program(params, program, arm.link(), o, stop);
  t.join();
  INFO(runtime::format_rt_stats(r));
  CHECK_FALSE(r.completed);
  CHECK(r.abort_reason.rfind("interrupted", 0) == 0);
  CHECK(r.logged == 256);
  CHECK(r.log_overwritten == static_cast<std::size_t>(r.cycles) - 256);
  CHECK(io::read_csv(o.log_csv).size() == 256);
  // Every stop measured before the interruption is in the file, each once.
  long measured = 0;
  for (const auto& s : r.stops) measured += s.ok;
  CHECK(measured >= 3);
  CHECK(measured < static_cast<long>(r.stops.size()));
  CHECK(static_cast<long>(io::read_csv(o.measurements_csv).size()) == measured);
  const auto e = arm.controller().snapshot();
  CHECK(e.state == fw::State::kSwitchOnDisabled);
  CHECK(e.brake_engaged);
  std::filesystem::remove(o.log_csv);
  std::filesystem::remove(o.measurements_csv);
}

TEST_CASE("real-time loop: a failing bus in the approach, the program or a measurement stop ends held and servo-off, files intact",
          "[rt][loopback][exit-paths]") {
  const auto robot = io::load_robot_yaml(kSrc + "/robots/pa10-7c.yaml");
  const auto params = io::make_compensator_params(io::load_calibration(PA10_GENERATED_CALIBRATION));
  const auto program = runtime::program_through(circle_tracker(robot, 13), 0.4, 4);  // stops at 0, 4, 8, 12
  // Where: in the approach (the n-th cycle of it), during the first measurement stop (after the
  // tracker's first reading, while the measurement's duration passes with the arm held), and in
  // the program between two stops. Each as a failed send, a failed receive and a bus-off
  // error frame. All on simulated time: the same cycle every run.
  runtime::RtOptions o;
  o.policy = runtime::RtPolicy::kIgnore;
  o.run.quiet = true;
  for (const char* phase : {"approach", "measurement stop", "program"}) {
    for (const auto kind : {vcan::FaultyBus::Kind::kSend, vcan::FaultyBus::Kind::kReceive, vcan::FaultyBus::Kind::kBusOff}) {
      DYNAMIC_SECTION(phase << ", " << (kind == vcan::FaultyBus::Kind::kSend ? "send fails" : kind == vcan::FaultyBus::Kind::kReceive ? "receive fails" : "bus-off")) {
        o.measurements_csv = tmp("m_fail.csv");
        o.log_csv = tmp("log_fail.csv");
        std::filesystem::remove(o.measurements_csv);
        experiments::EmbeddedArm arm(robot, o.run, embedded(), true);
        vcan::FaultyBus bus(*arm.link().bus);
        auto link = arm.link();
        link.bus = &bus;
        vcan::TrackerEmulator& trk = *arm.tracker();
        const std::string where = phase;
        long program_start = -1;
        o.loop_probe = [&](bool start) {
          if (start) program_start = bus.sends();
        };
        std::function<bool()> trigger;
        if (where == "approach") {
          trigger = [&] { return bus.sends() == 20; };  // bring-up is ~5 cycles; the approach ~240
        } else if (where == "measurement stop") {
          trigger = [&] { return trk.measurements() >= 1; };
        } else {
          // 50 cycles after the arm moves again once the first stop is measured: on the way to
          // the second stop.
          trigger = [&, moving_from = -1L]() mutable {
            if (moving_from < 0 && trk.measurements() >= 3 && arm.controller().snapshot().v_rad_s.norm() > 1e-3) moving_from = bus.sends();
            return moving_from >= 0 && bus.sends() >= moving_from + 50;
          };
        }
        bus.fail_when(trigger, kind, kind == vcan::FaultyBus::Kind::kSend ? ENOBUFS : EIO);
        std::atomic<bool> never{false};
        runtime::RtResult r;
        REQUIRE_NOTHROW(r = runtime::run_program(params, program, link, o, never));
        INFO(r.abort_reason);
        REQUIRE(bus.triggered());
        if (where == "approach") CHECK(r.abort_reason.find("before the program started") != std::string::npos);
        if (where != "approach") CHECK(program_start >= 0);
        if (where == "program") CHECK(r.abort_reason.find("(program time 0.000 s)") == std::string::npos);
        CHECK_FALSE(r.completed);
        CHECK(r.abort_reason.find("driver fault") != std::string::npos);
        const auto e = arm.controller().snapshot();
        CHECK(e.state == fw::State::kSwitchOnDisabled);
        CHECK(e.brake_engaged);
        CHECK(e.v_rad_s.norm() == 0.0);
        // The log has every cycle run; the measurement file holds exactly the stops measured.
        CHECK(static_cast<long>(io::read_csv(o.log_csv).size()) == r.cycles);
        long measured = 0;
        for (const auto& s : r.stops) measured += s.ok;
        // The stop being measured when the bus failed is finished (the arm held still) and kept.
        if (where != "approach") CHECK(measured >= 1);
        if (std::filesystem::exists(o.measurements_csv)) {
          CHECK(static_cast<long>(io::read_csv(o.measurements_csv).size()) == measured);
        } else {
          CHECK(measured == 0);
        }
        std::filesystem::remove(o.log_csv);
        std::filesystem::remove(o.measurements_csv);
      }
    }
  }
}

TEST_CASE("real-time policy: enforce refuses to start without SCHED_FIFO, ignore runs", "[rt]") {
  const auto robot = io::load_robot_yaml(kSrc + "/robots/pa10-7c.yaml");
  const auto params = io::make_compensator_params(io::load_calibration(PA10_GENERATED_CALIBRATION));
  const auto program = runtime::program_through(circle_tracker(robot, 2), 0.2, 0);
  runtime::RtOptions o;
  o.run.quiet = true;
  o.policy = runtime::RtPolicy::kEnforce;
  // The policy is about the real clock: the embedded arm on the wall clock.
  auto wall = embedded();
  wall.wall_clock = true;
  // As root SCHED_FIFO is always granted: test the refusal in a child without privileges.
  if (::geteuid() != 0) {
    SUCCEED("not root: the policy is tested as it is");
  }
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    std::atomic<bool> never{false};
    try {
      // The arm (and the twin file it reads) before the privileges go: the source tree may sit in
      // a directory only root can enter (a clean clone in a mktemp -d folder).
      experiments::EmbeddedArm arm(robot, o.run, wall, false);
      if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(3);
      const auto r = runtime::run_program(params, program, arm.link(), o, never);
      ::_exit(r.realtime ? 4 : 1);  // ran: fine only if real time was really granted
    } catch (const Error& e) {
      const std::string w = e.what();
      const bool refused = w.find("enforce") != std::string::npos && w.find("SCHED_FIFO") != std::string::npos;
      if (!refused) std::fprintf(stderr, "child: unexpected error: %s\n", w.c_str());
      ::_exit(refused ? 0 : 2);
    }
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  REQUIRE(WIFEXITED(status));
  const int code = WEXITSTATUS(status);
  INFO("child exit " << code);
  CHECK((code == 0 || code == 4));
  // Ignore mode runs the same program (warning only).
  o.policy = runtime::RtPolicy::kIgnore;
  std::atomic<bool> never{false};
  experiments::EmbeddedArm arm(robot, o.run, embedded(), false);
  CHECK(runtime::run_program(params, program, arm.link(), o, never).completed);
}

TEST_CASE("real-time scope: SCHED_FIFO inside when granted, the caller's policy back after", "[rt]") {
  int before = -1;
  sched_param p{};
  REQUIRE(::pthread_getschedparam(::pthread_self(), &before, &p) == 0);
  const int prio_before = p.sched_priority;
  {
    const runtime::RealtimeScope rt(15);
    int inside = -1;
    REQUIRE(::pthread_getschedparam(::pthread_self(), &inside, &p) == 0);
    if (rt.realtime()) {
      CHECK(inside == SCHED_FIFO);
      CHECK(p.sched_priority == 15);
      CHECK(rt.why_not().empty());
    } else {
      INFO(rt.why_not());
      CHECK_FALSE(rt.why_not().empty());
      WARN("not granted here: " << rt.why_not());
    }
  }
  int after = -1;
  REQUIRE(::pthread_getschedparam(::pthread_self(), &after, &p) == 0);
  CHECK(after == before);
  CHECK(p.sched_priority == prio_before);
}
