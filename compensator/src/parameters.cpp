#include "pa10/compensator/parameters.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace pa10 {
namespace {
/// "j<joint>_<field>", appended piece by piece: GCC 12's -Wrestrict misfires on the
/// operator+ chain of std::string at -O2/-O3 (GCC bug 105329).
std::string joint_field_name(int joint, std::string_view field) {
  std::string s = "j";
  s += std::to_string(joint + 1);
  s += '_';
  s += field;
  return s;
}

bool is_length(Convention c, int f) {
  switch (c) {
    case Convention::kStandardDh:
    case Convention::kModifiedDh:
    case Convention::kHayati: return f == 1 || f == 2;
    case Convention::kPlacement: return f < 3;
  }
  return false;
}
}  // namespace

std::string_view to_string(JointType t) { return t == JointType::kPrismatic ? "prismatic" : "revolute"; }

std::string_view to_string(Convention c) {
  switch (c) {
    case Convention::kStandardDh: return "standard_dh";
    case Convention::kModifiedDh: return "modified_dh";
    case Convention::kHayati: return "hayati";
    case Convention::kPlacement: return "placement";
  }
  return "unknown";
}

const std::vector<std::string_view>& geometric_fields(Convention c) {
  static const std::vector<std::string_view> dh{"theta", "d", "a", "alpha"};
  static const std::vector<std::string_view> hayati{"theta", "d", "a", "alpha", "beta"};
  static const std::vector<std::string_view> placement{"x", "y", "z", "roll", "pitch", "yaw"};
  switch (c) {
    case Convention::kHayati: return hayati;
    case Convention::kPlacement: return placement;
    default: return dh;
  }
}

int geometric_count(Convention c) { return static_cast<int>(geometric_fields(c).size()); }

ChainStructure::ChainStructure(int joints, const std::array<JointStructure, kMaxJoints>& j,
                               const std::vector<ComplianceTerm>& compliance)
    : n_(joints), j_(j) {
  if (joints < 1 || joints > kMaxJoints) {
    throw std::invalid_argument("a chain has 1 to " + std::to_string(kMaxJoints) + " joints, not " +
                                std::to_string(joints));
  }
  for (int i = 0; i < n_; ++i) {
    const JointStructure& s = j_[static_cast<std::size_t>(i)];
    const std::string where = "joint " + std::to_string(i + 1) + ": ";
    if (s.periods < 0 || s.periods > kMaxPeriods) {
      throw std::invalid_argument(where + "0 to " + std::to_string(kMaxPeriods) + " transmission periods");
    }
    for (int k = 0; k < s.periods; ++k) {
      if (!(s.period[static_cast<std::size_t>(k)] > 0) || !std::isfinite(s.period[static_cast<std::size_t>(k)])) {
        throw std::invalid_argument(where + "transmission periods must be positive");
      }
    }
    if (s.wobble < 0 || s.wobble > kMaxWobble) {
      throw std::invalid_argument(where + "wobble order 0 to " + std::to_string(kMaxWobble) + ", not " + std::to_string(s.wobble));
    }
    if (s.wobble > 0 && (s.locked || s.type != JointType::kRevolute)) {
      throw std::invalid_argument(where + "a wobble is a Fourier series of a driven revolute joint's angle (this joint is " +
                                  (s.locked ? std::string("locked") : std::string("prismatic")) + ")");
    }
    if (!s.axis.allFinite() || std::abs(s.axis.norm() - 1.0) > 1e-9) {
      throw std::invalid_argument(where + "axis must be a unit vector");
    }
    if (s.gravity_sign != 1.0 && s.gravity_sign != -1.0) throw std::invalid_argument(where + "gravity sign must be +1 or -1");
    if (!std::isfinite(s.locked_value) || !std::isfinite(s.gravity_offset_rad)) {
      throw std::invalid_argument(where + "non-finite locked value or gravity offset");
    }
  }
  int harmonics = 0;
  for (int i = 0; i < n_; ++i) harmonics += j_[static_cast<std::size_t>(i)].wobble;
  if (harmonics > kMaxWobbleHarmonics) {
    throw std::invalid_argument("the joints' wobble orders sum to " + std::to_string(harmonics) + ", at most " +
                                std::to_string(kMaxWobbleHarmonics) + " in one chain");
  }
  if (compliance.size() > static_cast<std::size_t>(kMaxCompliance)) {
    throw std::invalid_argument("at most " + std::to_string(kMaxCompliance) + " compliance terms");
  }
  for (const ComplianceTerm& t : compliance) {
    if (t.joint < 0 || t.joint >= n_ || (t.torque ? t.set != 0 : t.set == 0) || (t.set >> n_) != 0) {
      throw std::invalid_argument("compliance term on joint " + std::to_string(t.joint + 1) + ": outside the chain");
    }
    if (j_[static_cast<std::size_t>(t.joint)].locked) {
      throw std::invalid_argument("compliance on joint " + std::to_string(t.joint + 1) + ", which is locked");
    }
    if (t.torque && (j_[static_cast<std::size_t>(t.joint)].type != JointType::kRevolute ||
                     !(j_[static_cast<std::size_t>(t.joint)].torque_scale_nm > 0))) {
      throw std::invalid_argument("compliance on joint " + std::to_string(t.joint + 1) +
                                  ": the torque form needs a revolute joint with link masses beyond it");
    }
    c_[static_cast<std::size_t>(nc_++)] = t;
  }
  layout();
}

void ChainStructure::layout() {
  int k = 6;
  for (int i = 0; i < n_; ++i) {
    joint_[static_cast<std::size_t>(i)] = k;
    k += geometric_count(j_[static_cast<std::size_t>(i)].convention);
  }
  reflector_ = k;
  k += 3;
  for (int i = 0; i < n_; ++i) {
    const JointStructure& s = j_[static_cast<std::size_t>(i)];
    if (s.locked || s.periods == 0) {
      gear_[static_cast<std::size_t>(i)] = -1;
    } else {
      gear_[static_cast<std::size_t>(i)] = k;
      k += 2 * s.periods;
    }
  }
  compliance_ = k;
  k += nc_;
  for (int i = 0; i < n_; ++i) {
    const int w = j_[static_cast<std::size_t>(i)].wobble;
    wobble_[static_cast<std::size_t>(i)] = w > 0 ? k : -1;
    k += 2 * kWobbleComponents * w;
  }
  size_ = k;
}

int ChainStructure::wobble_harmonics() const {
  int h = 0;
  for (int i = 0; i < n_; ++i) h += j_[static_cast<std::size_t>(i)].wobble;
  return h;
}

std::vector<ComplianceTerm> ChainStructure::compliance_terms(const std::vector<int>& joints) {
  std::vector<ComplianceTerm> terms;
  for (std::size_t i = 0; i < joints.size(); ++i) {
    for (std::size_t m = i; m < joints.size(); ++m) {
      ComplianceTerm t;
      t.joint = joints[i];
      for (std::size_t l = 0; l <= m; ++l) t.set = static_cast<std::uint16_t>(t.set | (1u << joints[l]));
      terms.push_back(t);
    }
  }
  return terms;
}

std::vector<ComplianceTerm> ChainStructure::torque_compliance_terms(const std::vector<int>& joints) {
  std::vector<ComplianceTerm> terms;
  for (int j : joints) {
    ComplianceTerm t;
    t.joint = j;
    t.torque = true;
    terms.push_back(t);
  }
  return terms;
}

int ChainStructure::driven_joints() const {
  int d = 0;
  for (int i = 0; i < n_; ++i) d += j_[static_cast<std::size_t>(i)].locked ? 0 : 1;
  return d;
}

int ChainStructure::joint_param(int j, std::string_view field) const {
  const auto& f = geometric_fields(joint(j).convention);
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f[i] == field) return joint_param(j, static_cast<int>(i));
  }
  return -1;
}

std::vector<ParamInfo> ChainStructure::parameter_table() const {
  std::vector<ParamInfo> t(static_cast<std::size_t>(size_));
  const char* base[6] = {"base_x", "base_y", "base_z", "base_roll", "base_pitch", "base_yaw"};
  for (int i = 0; i < 6; ++i) t[static_cast<std::size_t>(i)] = {base[i], i < 3 ? ParamUnit::kMetre : ParamUnit::kRadian, true};
  for (int j = 0; j < n_; ++j) {
    const Convention c = joint(j).convention;
    const auto& f = geometric_fields(c);
    for (std::size_t k = 0; k < f.size(); ++k) {
      t[static_cast<std::size_t>(joint_param(j, static_cast<int>(k)))] = {
          joint_field_name(j, f[k]), is_length(c, static_cast<int>(k)) ? ParamUnit::kMetre : ParamUnit::kRadian, true};
    }
  }
  const char* refl[3] = {"reflector_x", "reflector_y", "reflector_z"};
  for (int i = 0; i < 3; ++i) t[static_cast<std::size_t>(reflector_ + i)] = {refl[i], ParamUnit::kMetre, true};
  for (int j = 0; j < n_; ++j) {
    if (gear(j) < 0) continue;
    const ParamUnit u = joint(j).type == JointType::kPrismatic ? ParamUnit::kMetre : ParamUnit::kRadian;
    for (int k = 0; k < joint(j).periods; ++k) {
      std::string g = "g";
      g += std::to_string(k + 1);
      t[static_cast<std::size_t>(gear(j) + 2 * k)] = {joint_field_name(j, g + "s"), u, false};
      t[static_cast<std::size_t>(gear(j) + 2 * k + 1)] = {joint_field_name(j, g + "c"), u, false};
    }
  }
  for (int i = 0; i < nc_; ++i) {
    std::string c = "c";
    c += std::to_string(i + 1);
    t[static_cast<std::size_t>(compliance_ + i)] = {c, ParamUnit::kRadian, false};
  }
  static const char* comp[kWobbleComponents] = {"x", "y", "z", "rx", "ry", "rz"};
  for (int j = 0; j < n_; ++j) {
    for (int k = 1; k <= joint(j).wobble; ++k) {
      for (int c = 0; c < kWobbleComponents; ++c) {
        for (int cs = 0; cs < 2; ++cs) {
          std::string w = "w";
          w += std::to_string(k);
          w += cs ? "c_" : "s_";
          w += comp[c];
          t[static_cast<std::size_t>(wobble(j) + 2 * kWobbleComponents * (k - 1) + 2 * c + cs)] = {
              joint_field_name(j, w), c < 3 ? ParamUnit::kMetre : ParamUnit::kRadian, false};
        }
      }
    }
  }
  return t;
}

int ChainStructure::parameter_index(std::string_view name) const {
  const auto t = parameter_table();
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

ParamMask ChainStructure::geometric_mask() const {
  ParamMask m;
  for (int i = 0; i < geometric_size(); ++i) m.set(static_cast<std::size_t>(i));
  return m;
}

ParamMask ChainStructure::full_mask() const {
  ParamMask m;
  for (int i = 0; i < size_; ++i) m.set(static_cast<std::size_t>(i));
  return m;
}

bool ChainStructure::operator==(const ChainStructure& o) const {
  if (n_ != o.n_ || nc_ != o.nc_ || gravity_ != o.gravity_) return false;
  for (int i = 0; i < n_; ++i) {
    const JointStructure &a = j_[static_cast<std::size_t>(i)], &b = o.j_[static_cast<std::size_t>(i)];
    if (a.type != b.type || a.convention != b.convention || a.locked != b.locked || a.locked_value != b.locked_value ||
        a.axis != b.axis || a.periods != b.periods || a.wobble != b.wobble || a.gravity_offset_rad != b.gravity_offset_rad ||
        a.gravity_sign != b.gravity_sign || a.mass_kg != b.mass_kg || a.com_m != b.com_m || a.torque_scale_nm != b.torque_scale_nm) {
      return false;
    }
    for (int k = 0; k < a.periods; ++k) {
      if (a.period[static_cast<std::size_t>(k)] != b.period[static_cast<std::size_t>(k)]) return false;
    }
  }
  for (int t = 0; t < nc_; ++t) {
    if (c_[static_cast<std::size_t>(t)].joint != o.c_[static_cast<std::size_t>(t)].joint ||
        c_[static_cast<std::size_t>(t)].set != o.c_[static_cast<std::size_t>(t)].set ||
        c_[static_cast<std::size_t>(t)].torque != o.c_[static_cast<std::size_t>(t)].torque) {
      return false;
    }
  }
  return true;
}

std::string_view unit_name(ParamUnit u) { return u == ParamUnit::kMetre ? "m" : "rad"; }

}  // namespace pa10
