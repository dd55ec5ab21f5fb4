// libFuzzer harness: the robot description, tool and digital-twin loaders (YAML). Bad input must be a
// pa10::Error naming the file, line and field, nothing else.
#include "pa10/io/robot_io.hpp"
#include "pa10/io/tool_io.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/vcan/twin.hpp"

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pa10;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto r = io::parse_robot_yaml(text, "fuzz.yaml");
    (void)io::robot_to_yaml(r);
    (void)r.nominal_parameters();
  } catch (const Error&) {
  }
  try {
    (void)io::parse_tool_yaml(text, "fuzz-tool.yaml");
  } catch (const Error&) {
  }
  try {
    (void)vcan::parse_twin_config(text, "/fuzz/twin.yaml");
  } catch (const Error&) {
  }
  return 0;
}
