// libFuzzer harness: the URDF import (urdfdom, then the chain from a base to a tip link). Bad
// input must be a pa10::Error naming the file and the link or joint, nothing else; what it
// accepts must be a description whose model evaluates.
#include "pa10/io/robot_io.hpp"
#include "pa10/io/urdf_io.hpp"
#include "pa10/compensator/errors.hpp"

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pa10;
  const std::string text(reinterpret_cast<const char*>(data), size);
  // Without a base link: the error that lists the tree's root and its chains' ends.
  try {
    (void)io::parse_robot_urdf(text, "fuzz.urdf", io::UrdfImportOptions{.tip_link = "t"});
  } catch (const Error&) {
  }
  // The seeds' chain runs from link "b" to link "t".
  try {
    io::UrdfImportOptions o;
    o.base_link = "b";
    o.tip_link = "t";
    o.compliance = {1};
    const RobotDescription r = io::parse_robot_urdf(text, "fuzz.urdf", o);
    (void)io::robot_to_yaml(r);
    (void)r.nominal_model().position(r.reference());
  } catch (const Error&) {
  }
  return 0;
}
