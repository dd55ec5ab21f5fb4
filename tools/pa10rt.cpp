// pa10rt: the real-time correction loop as its own program (= pa10cal run).
#include "commands.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/drivers/can_bus.hpp"

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  CLI::App app{"pa10rt: execute a Cartesian program on the PA10 at 2 ms with the calibrated compensator in the loop "
               "(SCHED_FIFO + mlockall, --rt-policy enforce|ignore). Same as `pa10cal run`."};
  pa10::tools::Action run;
  pa10::tools::setup_run_command(app, run);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    return run ? run() : 0;
  } catch (const pa10::drivers::CanError& e) {
    std::fprintf(stderr, "pa10rt: CAN error: %s\n", e.what());
    return 2;
  } catch (const pa10::Error& e) {
    std::fprintf(stderr, "pa10rt: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pa10rt: unexpected error: %s\n", e.what());
    return 3;
  }
}
