// pa10rt: the real-time correction loop as its own program (= pa10cal run).
#include "common/cli.hpp"

int main(int argc, char** argv) {
  CLI::App app{"pa10rt: execute a Cartesian program on the PA10 at 2 ms with the calibrated compensator in the loop "
               "(SCHED_FIFO + mlockall, --rt-policy enforce|ignore). Same as `pa10cal run`."};
  pa10::tools::add_global_options(app, "pa10rt");
  pa10::tools::Action run;
  pa10::tools::setup_run_command(app, run, pa10::tools::RunCommandContext{});
  return pa10::tools::parse_and_run(app, run, argc, argv, "pa10rt");
}
