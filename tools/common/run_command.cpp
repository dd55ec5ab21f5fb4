// pa10cal run / pa10rt: the real-time correction loop; pa10cal program: make a Cartesian program.
#include "cli.hpp"
#include "pa10/runtime/rt_loop.hpp"

#include <algorithm>
#include "pa10/io/calibration_file.hpp"
#include "pa10/io/csv.hpp"
#include "pa10/io/robot_io.hpp"
#include "pa10/compensator/errors.hpp"

#include <csignal>
#include <cstdio>
#include <memory>

namespace pa10::tools {
using namespace runtime;


void setup_run_command(CLI::App& cmd, Action& run, const RunCommandContext& ctx) {
  struct Opts {
    std::string calibration, program;
    RtOptions r;
  };
  auto o = std::make_shared<Opts>();
  o->r.run.can = ctx.default_can;
  o->r.policy = RtPolicy::kEnforce;  // the program refuses a machine that cannot run it in real time unless told
  auto robot_src = robot_option(cmd, "Robot description (the arm's joint limits and the tracker's place)");
  cmd.add_option("--calibration", o->calibration, "Calibration file (pa10cal calibrate --out); its compensator corrects every cycle")
      ->required()
      ->check(CLI::ExistingFile);
  cmd.add_option("--program", o->program, "Cartesian program CSV: t_s, x_mm, y_mm, z_mm (tracker frame)[, measure, point_id]")
      ->required()
      ->check(CLI::ExistingFile);
  add_run_options(cmd, o->r.run, ctx.can_help);
  if (ctx.add_options) ctx.add_options(cmd);
  add_enum_option(cmd, "--rt-policy", o->r.policy, {{"enforce", RtPolicy::kEnforce}, {"ignore", RtPolicy::kIgnore}},
                  "enforce: refuse to start without SCHED_FIFO and mlockall; ignore: warn and run (CI, developer machines)");
  cmd.add_option("--priority", o->r.priority, "SCHED_FIFO priority of the loop")->check(CLI::Range(1, 99))->capture_default_str();
  cmd.add_option("--log", o->r.log_csv, "Write the cycle log (ring buffer) here after the run");
  cmd.add_option("--log-capacity", o->r.log_capacity, "Cycles kept in the ring buffer")->check(CLI::Range(16, 1 << 24))->capture_default_str();
  cmd.add_option("--measurements", o->r.measurements_csv,
                 "Measured stops (point_id, q1_rad..qN_rad, x_mm..z_mm), fsync'ed per row; an existing file is continued");
  const Connector connect = ctx.connect;
  cmd.callback([o, &run, connect, robot_src] {
    run = [o, connect, robot_src] {
      const auto& stop = stop_on_signals();
      const auto robot = robot_src->load();
      const auto cal = io::load_calibration(o->calibration);
      const auto params = io::make_compensator_params(cal);
      const auto program = load_program(o->program);
      const bool stops = std::any_of(program.waypoints.begin(), program.waypoints.end(), [](const Waypoint& w) { return w.measure; });
      std::printf("rt: %zu waypoints, %.2f s, %s compensation, %s\n", program.waypoints.size(), program.duration_s(),
                  cal.method.c_str(), o->r.run.can.c_str());
      std::fflush(stdout);
      const auto link = connect(robot, o->r.run, stops);
      const auto res = run_program(params, program, *link, o->r, stop);
      std::printf("%s", format_rt_stats(res).c_str());
      for (const auto& s : res.stops) {
        if (!s.ok) std::printf("rt: stop %d not measured: %s\n", s.point_id, s.error.c_str());
      }
      if (!o->r.log_csv.empty()) std::printf("rt: cycle log in %s\n", o->r.log_csv.c_str());
      if (res.completed) return 0;
      return res.abort_reason.rfind("interrupted", 0) == 0 ? 130 : 1;
    };
  });
}

}  // namespace pa10::tools
