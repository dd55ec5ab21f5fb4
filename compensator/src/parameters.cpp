#include "pa10/compensator/parameters.hpp"

#include <string>

namespace pa10 {
namespace {
/// "j<joint>_<field>", appended piece by piece: GCC 12's -Wrestrict misfires on the
/// operator+ chain of std::string at -O2/-O3 (GCC bug 105329).
std::string joint_field_name(int joint, const char* field) {
  std::string s = "j";
  s += std::to_string(joint + 1);
  s += '_';
  s += field;
  return s;
}
}  // namespace

const std::array<ParamInfo, kNumParams>& parameter_table() {
  static const std::array<ParamInfo, kNumParams> table = [] {
    std::array<ParamInfo, kNumParams> t{};
    const char* base[6] = {"base_x", "base_y", "base_z", "base_roll", "base_pitch", "base_yaw"};
    for (int i = 0; i < 6; ++i) t[i] = {base[i], i < 3 ? ParamUnit::kMetre : ParamUnit::kRadian, true};
    const char* dhn[4] = {"theta", "d", "a", "alpha"};
    for (int j = 0; j < kNumJoints; ++j) {
      for (int k = 0; k < 4; ++k) {
        t[param::dh(j, static_cast<param::DhField>(k))] = {
            joint_field_name(j, dhn[k]),
            (k == 1 || k == 2) ? ParamUnit::kMetre : ParamUnit::kRadian, true};
      }
    }
    const char* refl[3] = {"reflector_x", "reflector_y", "reflector_z"};
    for (int i = 0; i < 3; ++i) t[param::kReflector + i] = {refl[i], ParamUnit::kMetre, true};
    const char* gn[4] = {"g1s", "g1c", "g2s", "g2c"};
    for (int j = 0; j < kNumJoints; ++j) {
      for (int k = 0; k < 4; ++k) {
        t[param::gear(j, static_cast<param::GearField>(k))] = {
            joint_field_name(j, gn[k]), ParamUnit::kRadian, false};
      }
    }
    const char* cn[3] = {"c1", "c2", "c3"};
    for (int i = 0; i < 3; ++i) t[param::kCompliance + i] = {cn[i], ParamUnit::kRadian, false};
    return t;
  }();
  return table;
}

int parameter_index(std::string_view name) {
  const auto& t = parameter_table();
  for (int i = 0; i < kNumParams; ++i) {
    if (t[i].name == name) return i;
  }
  return -1;
}

ParamMask geometric_mask() {
  ParamMask m;
  for (int i = 0; i < kNumGeometricParams; ++i) m.set(i);
  return m;
}

ParamMask method1_mask() { return ParamMask{}.set(); }

std::string_view unit_name(ParamUnit u) { return u == ParamUnit::kMetre ? "m" : "rad"; }

}  // namespace pa10
