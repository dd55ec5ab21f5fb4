// libFuzzer harness: the robot program readers (URScript, ABB RAPID, KUKA KRL as a .src and as
// the .dat of a .src that moves to its points, Yaskawa INFORM, CSV programs), each target written
// back in place by its language's writer and its configuration data applied to a seed and to a
// solution. Bad input must be a pa10::Error (which names file, line and field),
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
          for (const auto& f : x.external_fields) {
            if (f.end < f.begin || f.end > prog.sources[x.source].text.size()) __builtin_trap();
          }
          // A seven-joint arm where the language has external axes (its third joint one of them),
          // else the joints as the item lists them.
          const bool seven = l->robot_axes() > 0 && (x.kind == io::ProgramItem::Kind::kPose || x.joints.size() == 6);
          io::ArmAxes arm;
          arm.prismatic.assign(seven ? 7 : x.joints.size(), false);
          if (seven) arm.pulses_per_unit.assign(7, 100.0);  // INFORM's pulses: every axis, E last
          const io::AxisMap m = seven ? l->axes(arm) : io::chain_order(arm.prismatic);
          std::vector<io::Replacement> e;
          if (x.kind == io::ProgramItem::Kind::kPose) e = l->write_pose(x, x.pose, seven ? std::vector<double>(7, -0.1) : x.joints, m);
          if (x.kind == io::ProgramItem::Kind::kJoints) e = l->write_joints(x, io::chain_joints(x, m), m);
          std::vector<double> seed(static_cast<std::size_t>(m.joints()), 0.1);
          io::seed_external(x, m, seed);
          l->seed_configuration(x, m, seed);
          (void)l->turn_solution(x, m, seed);
          edits.insert(edits.end(), e.begin(), e.end());
        }
        (void)io::apply(prog, edits);
      } catch (const Error&) {
      }
    }
  }
  return 0;
}
