// pa10cal soak: campaign passes while a seeded injector sends faults; nothing lost, nothing twice.
#include "commands.hpp"
#include "pa10/experiments/soak.hpp"
#include "pa10/runtime/campaign.hpp"

#include <cstdio>
#include <memory>

namespace pa10::tools {

CLI::App* add_soak(CLI::App& app, Action& run) {
  struct Opts {
    std::string targets, out;
    experiments::SoakOptions s;
    int min_points = 0;
    double max_spontaneous = 1.0;
  };
  auto o = std::make_shared<Opts>();
  o->s.campaign.run.can = "vcan0";
  o->s.campaign.run.max_velocity_rad_s = 0.5;
  o->s.embedded.twin_path = shipped_twin();
  auto* sk = app.add_subcommand(
      "soak",
      "Fault soak: campaign passes over --targets while a seeded injector sends --faults faults (CAN drops, corruption, "
      "bus-off, late/out-of-range/out-of-sequence feedback; tracker beam breaks, no reflector, disconnects) through the "
      "emulators' test hook. Over SocketCAN against the emulator processes (real time), or --can loopback on the embedded "
      "arm in simulated time (deterministic for a seed). Every fault that stops the arm ends the run (held, servo off) and "
      "the soak resumes it. Prints the faults, the runs and their causes (attributed to an injected fault or spontaneous), "
      "and the points lost or measured twice (exit 1 unless both are 0 and the --min-points / --max-spontaneous bounds hold).");
  auto robot = robot_option(*sk, "Robot description");
  sk->add_option("--targets", o->targets, "Targets CSV (x_mm,y_mm,z_mm, tracker frame)")->required();
  sk->add_option("--out", o->out, "Measurements CSV (replaced)")->required();
  add_run_options(*sk, o->s.campaign.run, "SocketCAN interface with the emulator processes on it, or loopback (simulated time)");
  sk->add_option("--twin", o->s.embedded.twin_path, "Digital twin of the embedded arm (--can loopback)")->capture_default_str();
  sk->add_option("--faults", o->s.faults, "Faults to inject")->check(CLI::Range(1, 1000000))->capture_default_str();
  sk->add_option("--seed", o->s.seed, "Injector seed")->capture_default_str();
  sk->add_option("--gap-min", o->s.min_gap_cycles, "Fewest streamed cycles between two faults")->check(CLI::Range(1, 100000))->capture_default_str();
  sk->add_option("--gap-max", o->s.max_gap_cycles, "Most streamed cycles between two faults")->check(CLI::Range(1, 100000))->capture_default_str();
  sk->add_option("--capture", o->s.capture_path, "--can loopback: write every frame of the bus here (candump -L format)");
  sk->add_option("--min-points", o->min_points, "Fail unless at least this many points were measured")->capture_default_str();
  sk->add_option("--max-spontaneous", o->max_spontaneous, "Fail if more than this share of the runs stopped without an injected fault")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  sk->add_option("--max-seconds", o->s.max_seconds, "Give up after this long")->capture_default_str();
  sk->callback([o, robot, &run] {
    run = [o, robot] {
      const auto& stop = stop_on_signals();
      if (o->s.min_gap_cycles > o->s.max_gap_cycles) throw Error("soak: --gap-min is larger than --gap-max");
      const auto r = robot->load();
      const auto t = io::positions_from(io::read_csv(o->targets));
      const auto res = experiments::run_soak(r, runtime::points_from_targets(r, t), o->out, o->s, stop);
      std::printf("%s", experiments::format_soak(res).c_str());
      const double spont = res.runs ? static_cast<double>(res.spontaneous) / res.runs : 0.0;
      bool ok = res.lost == 0 && res.duplicated == 0 && res.injected >= o->s.faults;
      if (res.points_in_file < o->min_points) {
        std::printf("soak: FAIL: %d points measured, fewer than --min-points %d\n", res.points_in_file, o->min_points);
        ok = false;
      }
      if (spont > o->max_spontaneous) {
        std::printf("soak: FAIL: %.1f %% of the runs stopped spontaneously, more than --max-spontaneous %.1f %%\n", 100 * spont,
                    100 * o->max_spontaneous);
        ok = false;
      }
      return ok ? 0 : 1;
    };
  });
  return sk;
}

}  // namespace pa10::tools
