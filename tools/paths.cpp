// What the pa10cal and pa10rt programs share: the shipped files' paths, the error handling.
#include "commands.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/drivers/can_bus.hpp"

#include <cstdio>
#include <exception>

namespace pa10::tools {
std::string shipped_robot(const std::string& name) { return std::string(PA10_SOURCE_DIR) + "/robots/" + name + ".yaml"; }
std::string shipped_twin() { return std::string(PA10_SOURCE_DIR) + "/twins/default.yaml"; }

int parse_and_run(CLI::App& app, Action& run, int argc, char** argv, const char* program) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    return run ? run() : 0;
  } catch (const drivers::CanError& e) {
    std::fprintf(stderr, "%s: CAN error: %s\n", program, e.what());
    return 2;
  } catch (const Error& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: unexpected error: %s\n", program, e.what());
    return 3;
  }
}
}  // namespace pa10::tools
