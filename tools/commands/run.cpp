// pa10cal run: the real-time loop (as the pa10rt program), on the embedded default or SocketCAN.
#include "commands.hpp"

namespace pa10::tools {

CLI::App* add_run(CLI::App& app, Action& run) {
  auto* r = app.add_subcommand("run",
                               "The real-time loop (same as the pa10rt program): execute a Cartesian program at 2 ms, the "
                               "compensator correcting every cycle, joint targets through the PA10 driver; measurement stops "
                               "measured by the tracker. Prints cycle statistics (period jitter, overruns, compensator time, "
                               "missed feedback).");
  setup_run_command(*r, run, embedded_run_context());
  return r;
}

}  // namespace pa10::tools
