// pa10cal program: a Cartesian program through a targets file, for `run`.
#include "commands.hpp"
#include "pa10/runtime/rt_loop.hpp"

#include <cstdio>
#include <memory>

namespace pa10::tools {

CLI::App* add_program(CLI::App& app, Action& run) {
  struct Opts {
    std::string targets, out;
    double speed = 0.1;
    int measure_every = 0;
  };
  auto o = std::make_shared<Opts>();
  auto* p = app.add_subcommand("program",
                               "Make a Cartesian program from a targets CSV (x_mm,y_mm,z_mm): straight lines through the "
                               "targets, smooth (quintic) start and stop at every measurement stop, peak speed --speed.");
  p->add_option("--targets", o->targets, "Targets CSV (tracker frame), e.g. pa10cal points --set circle1")->required()->check(CLI::ExistingFile);
  p->add_option("--speed", o->speed, "Peak Cartesian speed, m/s")->check(CLI::Range(1e-3, 1.0))->capture_default_str();
  p->add_option("--measure-every", o->measure_every, "Stop and measure at every N-th target (0: never)")->check(CLI::Range(0, 100000))->capture_default_str();
  p->add_option("--out", o->out, "Program CSV")->required();
  p->callback([o, &run] {
    run = [o] {
      const auto prog = runtime::program_through(io::positions_from(io::read_csv(o->targets)), o->speed, o->measure_every);
      runtime::save_program(o->out, prog);
      std::printf("program: %zu waypoints, %.2f s -> %s\n", prog.waypoints.size(), prog.duration_s(), o->out.c_str());
      return 0;
    };
  });
  return p;
}

}  // namespace pa10::tools
