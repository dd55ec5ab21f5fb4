// Paths of the shipped robot descriptions and digital twin (in the source tree).
#include "commands.hpp"

namespace pa10::tools {
std::string shipped_robot(const std::string& name) { return std::string(PA10_SOURCE_DIR) + "/robots/" + name + ".yaml"; }
std::string shipped_twin() { return std::string(PA10_SOURCE_DIR) + "/twins/default.yaml"; }
}  // namespace pa10::tools
