// pa10cal run / pa10rt: the real-time correction loop; pa10cal program: make a Cartesian program.
#include "commands.hpp"
#include "rt_loop.hpp"
#include "pa10/calib/calibration_file.hpp"
#include "pa10/calib/csv.hpp"
#include "pa10/calib/robot_io.hpp"
#include "pa10/compensator/errors.hpp"

#include <csignal>
#include <cstdio>
#include <memory>

namespace pa10::tools {


namespace {
std::atomic<bool> g_stop{false};
void on_sigint(int) { g_stop = true; }
}  // namespace

void setup_run_command(CLI::App& cmd, Action& run) {
  struct Opts {
    std::string robot = shipped_robot("pa10-7c"), calibration, program, policy = "enforce";
    RtOptions r;
  };
  auto o = std::make_shared<Opts>();
  o->r.twin_path = shipped_twin();
  cmd.add_option("--robot", o->robot, "Robot description")->capture_default_str();
  cmd.add_option("--calibration", o->calibration, "Calibration file (pa10cal calibrate --out); its compensator corrects every cycle")
      ->required()
      ->check(CLI::ExistingFile);
  cmd.add_option("--program", o->program, "Cartesian program CSV: t_s, x_mm, y_mm, z_mm (tracker frame)[, measure, point_id]")
      ->required()
      ->check(CLI::ExistingFile);
  cmd.add_option("--can", o->r.can, "loopback (embedded emulators), vcan0, can0, …")->capture_default_str();
  cmd.add_option("--tracker", o->r.tracker, "tcp://HOST:PORT or serial:/dev/… for the measurement stops (default with loopback: embedded)");
  cmd.add_option("--twin", o->r.twin_path, "Digital twin of the embedded emulators")->capture_default_str();
  cmd.add_option("--rt-policy", o->policy,
                 "enforce: refuse to start without SCHED_FIFO and mlockall; ignore: warn and run (CI, developer machines)")
      ->check(CLI::IsMember({"enforce", "ignore"}))
      ->capture_default_str();
  cmd.add_option("--priority", o->r.priority, "SCHED_FIFO priority of the loop")->check(CLI::Range(1, 99))->capture_default_str();
  cmd.add_option("--log", o->r.log_csv, "Write the cycle log (ring buffer) here after the run");
  cmd.add_option("--log-capacity", o->r.log_capacity, "Cycles kept in the ring buffer")->check(CLI::Range(16, 1 << 24))->capture_default_str();
  cmd.add_option("--measurements", o->r.measurements_csv, "Measured stops (point_id, q1_rad..q7_rad, x_mm..z_mm), fsync'ed per row");
  cmd.add_option("--seed", o->r.seed, "Tracker noise seed (embedded)")->capture_default_str();
  cmd.add_option("--cycle-us", o->r.cycle_us, "Bus cycle over SocketCAN (2000 on the PA10; longer only for slow test kernels)")
      ->check(CLI::Range(500, 100000))
      ->capture_default_str();
  cmd.callback([o, &run] {
    run = [o] {
      std::signal(SIGINT, on_sigint);
      std::signal(SIGTERM, on_sigint);
      o->r.policy = o->policy == "enforce" ? RtPolicy::kEnforce : RtPolicy::kIgnore;
      const auto robot = calib::load_robot_yaml(o->robot);
      const auto cal = calib::load_calibration(o->calibration);
      const auto params = calib::make_compensator_params(cal);
      const auto program = load_program(o->program);
      std::printf("rt: %zu waypoints, %.2f s, %s compensation, %s\n", program.waypoints.size(), program.duration_s(),
                  cal.method.c_str(), o->r.can.c_str());
      std::fflush(stdout);
      const auto res = run_program(robot, params, program, o->r, g_stop);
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

void add_run_commands(CLI::App& app, Action& run) {
  auto* r = app.add_subcommand("run",
                               "The real-time loop (same as the pa10rt program): execute a Cartesian program at 2 ms, the "
                               "compensator correcting every cycle, joint targets through the PA10 driver; measurement stops "
                               "measured by the tracker. Prints cycle statistics (period jitter, overruns, compensator time, "
                               "missed feedback).");
  setup_run_command(*r, run);

  struct ProgOpts {
    std::string targets, out;
    double speed = 0.1;
    int measure_every = 0;
  };
  auto po = std::make_shared<ProgOpts>();
  auto* p = app.add_subcommand("program",
                               "Make a Cartesian program from a targets CSV (x_mm,y_mm,z_mm): straight lines through the "
                               "targets, smooth (quintic) start and stop at every measurement stop, peak speed --speed.");
  p->add_option("--targets", po->targets, "Targets CSV (tracker frame), e.g. pa10cal points --set circle1")->required()->check(CLI::ExistingFile);
  p->add_option("--speed", po->speed, "Peak Cartesian speed, m/s")->check(CLI::Range(1e-3, 1.0))->capture_default_str();
  p->add_option("--measure-every", po->measure_every, "Stop and measure at every N-th target (0: never)")->check(CLI::Range(0, 100000))->capture_default_str();
  p->add_option("--out", po->out, "Program CSV")->required();
  p->callback([po, &run] {
    run = [po] {
      const auto prog = program_through(calib::positions_from(calib::read_csv(po->targets)), po->speed, po->measure_every);
      save_program(po->out, prog);
      std::printf("program: %zu waypoints, %.2f s -> %s\n", prog.waypoints.size(), prog.duration_s(), po->out.c_str());
      return 0;
    };
  });
}

}  // namespace pa10::tools
