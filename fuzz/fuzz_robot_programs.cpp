// libFuzzer harness: the robot program readers (URScript, ABB RAPID, KUKA KRL as a .src and as
// the .dat of a .src that moves to its points, CSV programs), each target written back in place
// by its language's writer. Bad input must be a pa10::Error (which names file, line and field),
// nothing else; every literal's bytes lie inside its file.
#include "pa10/compensator/errors.hpp"
#include "pa10/io/robot_program.hpp"

#include <cstdint>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pa10;
  const std::string text(reinterpret_cast<const char*>(data), size);
  // The text as a program in each language (KRL: as the .src, and as its .dat beside a .src
  // that moves to the points it declares): read for its targets, each written back in place.
  for (const io::ProgramLanguage* l : io::program_languages()) {
    std::vector<std::vector<io::ProgramSource>> inputs = {{{"fuzz", text, false}}};
    if (l->format() == io::ProgramFormat::kKrl) {
      inputs.push_back({{"fuzz.src", "DEF fuzz( )\nPTP XP1\nLIN XP2 C_DIS\nCIRC XP3, XP4\nPTP XA1\nEND\n", false}, {"fuzz.dat", text, false}});
    }
    for (auto& in : inputs) {
      try {
        const auto prog = l->parse(in);
        std::vector<io::Replacement> edits;
        for (const auto& x : prog.items) {
          if (x.source >= prog.sources.size() || x.end < x.begin || x.end > prog.sources[x.source].text.size()) __builtin_trap();
          std::vector<io::Replacement> e;
          if (x.kind == io::ProgramItem::Kind::kPose) e = l->write_pose(x, x.pose, x.joints);
          if (x.kind == io::ProgramItem::Kind::kJoints) e = l->write_joints(x, io::joints_si(x, {}), {});
          std::vector<double> seed(6, 0.1);
          l->seed_configuration(x, seed);
          edits.insert(edits.end(), e.begin(), e.end());
        }
        (void)io::apply(prog, edits);
      } catch (const Error&) {
      }
    }
  }
  return 0;
}
