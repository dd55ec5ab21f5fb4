// Robot programs: the languages' registry, reading a program file, and writing the rewritten
// literals back into its files (robot_program.hpp). Each language is its own file:
// program_urscript.cpp, program_rapid.cpp, program_krl.cpp, program_inform.cpp, program_csv.cpp.
#include "pa10/io/robot_program.hpp"

#include "program_text.hpp"

#include "pa10/compensator/errors.hpp"

#include <algorithm>
#include <cmath>

namespace pa10::io {

using program_text::unused_external;

std::string RobotProgram::where(std::size_t source, int line) const {
  return (source < sources.size() ? sources[source].path : std::string("?")) + ":" + std::to_string(line);
}

RobotProgram ProgramLanguage::read(const std::string& path, const std::vector<std::string>& references) const {
  std::vector<ProgramSource> s = {{path, read_text_file(path, "the program"), false}};
  for (const auto& r : references) s.push_back({r, read_text_file(r, "the controller's data"), true});
  return parse(std::move(s));
}

void ProgramLanguage::seed_configuration(const ProgramItem&, const AxisMap&, std::vector<double>&) const {}
bool ProgramLanguage::turn_solution(const ProgramItem&, const AxisMap&, std::vector<double>&) const { return false; }

AxisMap ProgramLanguage::axes(const ArmAxes& a) const {
  if (robot_axes() > 0) return axis_map(robot_axes(), a);
  if (!a.external_joints.empty()) throw Error(std::string(name()) + " lists every joint of the arm: it has no external axes to name");
  if (!a.pulses_per_unit.empty()) throw Error(std::string(name()) + " writes joints in degrees or rad, not in pulses");
  return chain_order(a.prismatic);
}

AxisMap chain_order(const std::vector<bool>& prismatic) {
  AxisMap m;
  m.prismatic = prismatic;
  m.held.assign(prismatic.size(), std::nan(""));
  for (int j = 0; j < m.joints(); ++j) m.robot.push_back(j);
  return m;
}

AxisMap axis_map(int robot_axes, const ArmAxes& a) {
  AxisMap m;
  m.prismatic = a.prismatic;
  const int n = m.joints();
  m.held.assign(static_cast<std::size_t>(n), std::nan(""));
  std::vector<int> driven;
  for (int j = 0; j < n; ++j) {
    if (a.is_held(j)) {
      m.held[static_cast<std::size_t>(j)] = a.held[static_cast<std::size_t>(j)];
    } else {
      driven.push_back(j);
    }
  }
  std::vector<int> ext = a.external_joints;
  if (ext.empty() && static_cast<int>(driven.size()) == robot_axes + 1) {
    // A track: the first prismatic driven joint; else a seven-axis arm's third joint (ABB's
    // joint 7 in eax_a, KUKA LBR's E1, Yaskawa's E).
    const auto p = std::find_if(driven.begin(), driven.end(), [&](int j) { return a.prismatic[static_cast<std::size_t>(j)]; });
    ext = {p != driven.end() ? *p : driven[std::min<std::size_t>(2, driven.size() - 1)]};
  }
  std::vector<bool> taken(static_cast<std::size_t>(n), false);
  for (const int j : ext) {
    if (j < 0 || j >= n) throw Error("external joint " + std::to_string(j + 1) + ": the arm has joints 1.." + std::to_string(n));
    if (a.is_held(j)) throw Error("external joint " + std::to_string(j + 1) + " is locked: no axis of the controller's program drives it");
    if (taken[static_cast<std::size_t>(j)]) throw Error("external joint " + std::to_string(j + 1) + " named twice");
    taken[static_cast<std::size_t>(j)] = true;
  }
  m.external = ext;
  for (const int j : driven) {
    if (!taken[static_cast<std::size_t>(j)]) m.robot.push_back(j);
  }
  if (static_cast<int>(m.robot.size()) > robot_axes) {
    throw Error("the arm's " + std::to_string(driven.size()) + " driven joints leave " + std::to_string(m.robot.size()) +
                " robot axes; the controller has " + std::to_string(robot_axes) +
                ": name the joints its external axes drive (--external-joints)");
  }
  if (!a.pulses_per_unit.empty()) {
    const std::vector<int> order = m.axes();
    if (a.pulses_per_unit.size() != order.size()) {
      throw Error("--pulses-per-degree gives " + std::to_string(a.pulses_per_unit.size()) + " values; the controller has " +
                  std::to_string(order.size()) + " axes (its robot axes, then " + std::to_string(m.external.size()) + " external)");
    }
    m.pulses_per_si.assign(static_cast<std::size_t>(n), 0.0);
    for (std::size_t k = 0; k < order.size(); ++k) {
      const double u = a.pulses_per_unit[k];
      if (!(u > 0) || !std::isfinite(u)) throw Error("--pulses-per-degree: axis " + std::to_string(k + 1) + " is not a positive number");
      const auto j = static_cast<std::size_t>(order[k]);
      m.pulses_per_si[j] = joint_written(u, JointUnits::kDeg, m.prismatic[j]);  // per degree -> per rad; per mm -> per m
    }
  }
  return m;
}

std::vector<int> AxisMap::axes() const {
  std::vector<int> v = robot;
  v.insert(v.end(), external.begin(), external.end());
  return v;
}

std::string AxisMap::describe(const char* first) const {
  std::string s;
  if (!first || !*first) return s;
  for (std::size_t k = 0; k < external.size(); ++k) {
    std::string axis(first);
    axis.back() = static_cast<char>(axis.back() + static_cast<char>(k));  // eax_a, eax_b; E1, E2
    s += (k ? ", " : "") + std::string("joint ") + std::to_string(external[k] + 1) + " is " + axis;
  }
  return s;
}

std::vector<double> chain_joints(const ProgramItem& x, const AxisMap& m) {
  std::vector<double> q(m.held.begin(), m.held.end());
  q.resize(static_cast<std::size_t>(m.joints()), 0.0);
  auto si = [&](double v, int j) { return joint_si(v, x.joint_units, m.prismatic[static_cast<std::size_t>(j)]); };
  if (x.pulses) {  // INFORM: every axis in the pulse list, the robot axes then E
    const std::vector<int> order = m.axes();
    if (x.joints.size() != order.size()) {
      throw Error("a pulse position of " + std::to_string(x.joints.size()) + " axes; the controller drives " +
                  std::to_string(order.size()) + " of the arm's joints");
    }
    if (m.pulses_per_si.empty()) {
      throw Error("a pulse position: give the controller's pulses per degree of each axis (--pulses-per-degree S,L,U,R,B,T)");
    }
    for (std::size_t k = 0; k < order.size(); ++k) {
      const auto j = static_cast<std::size_t>(order[k]);
      q[j] = x.joints[k] / m.pulses_per_si[j];
    }
    return q;
  }
  if (x.joints.size() != m.robot.size()) {
    throw Error("a joint list of " + std::to_string(x.joints.size()) + " values; the arm has " + std::to_string(m.joints()) + " joints" +
                (m.robot.size() == static_cast<std::size_t>(m.joints()) ? std::string()
                                                                         : ", " + std::to_string(m.robot.size()) + " of them robot axes"));
  }
  for (std::size_t i = 0; i < m.robot.size(); ++i) q[static_cast<std::size_t>(m.robot[i])] = si(x.joints[i], m.robot[i]);
  for (std::size_t k = 0; k < m.external.size(); ++k) {
    const std::string axis = k < x.external_fields.size() ? x.external_fields[k].name : "external axis " + std::to_string(k + 1);
    if (k >= x.external.size() || unused_external(x.external[k])) {
      throw Error(axis + " (the arm's joint " + std::to_string(m.external[k] + 1) + ") is " +
                  (k >= x.external.size() ? "not written" : "written as not used (9E9)"));
    }
    q[static_cast<std::size_t>(m.external[k])] = si(x.external[k], m.external[k]);
  }
  return q;
}

void seed_external(const ProgramItem& x, const AxisMap& m, std::vector<double>& seed) {
  for (std::size_t k = 0; k < m.external.size() && k < x.external.size(); ++k) {
    const auto j = static_cast<std::size_t>(m.external[k]);
    if (!unused_external(x.external[k]) && j < seed.size()) seed[j] = joint_si(x.external[k], x.joint_units, m.prismatic[j]);
  }
}

std::vector<const ProgramLanguage*> program_languages() {
  return {&urscript_language(), &rapid_language(), &krl_language(), &inform_language(), &csv_language()};
}

const ProgramLanguage& program_language(ProgramFormat f) {
  for (const ProgramLanguage* l : program_languages()) {
    if (l->format() == f) return *l;
  }
  throw Error("no such program language");
}

const ProgramLanguage& program_language_of(const std::string& path) {
  const std::string p = ascii_lower(path);
  std::string known;
  for (const ProgramLanguage* l : program_languages()) {
    std::string names;
    for (const auto e : l->extensions()) {
      if (p.ends_with(e)) return *l;
      names += (names.empty() ? "" : ", ") + std::string(e);
    }
    known += (known.empty() ? "" : "; ") + names + " for " + std::string(l->name());
  }
  throw Error(path + ": not a program format pa10cal reads (by its name: " + known + ")");
}

ProgramFormat program_format_of(const std::string& path) { return program_language_of(path).format(); }

RobotProgram read_program(const std::string& path, const std::vector<std::string>& references) {
  return program_language_of(path).read(path, references);
}

std::string replace_ranges(const std::string& text, std::vector<Replacement> r) {
  std::sort(r.begin(), r.end(), [](const Replacement& a, const Replacement& b) { return a.begin < b.begin; });
  std::string out;
  out.reserve(text.size() + 64 * r.size());
  std::size_t at = 0;
  for (const auto& x : r) {
    if (x.begin < at || x.end < x.begin || x.end > text.size()) throw Error("replace_ranges: overlapping or out-of-range replacement");
    out.append(text, at, x.begin - at);
    out += x.text;
    at = x.end;
  }
  out.append(text, at, std::string::npos);
  return out;
}

std::vector<ProgramSource> apply(const RobotProgram& p, const std::vector<Replacement>& r) {
  std::vector<ProgramSource> out;
  for (std::size_t s = 0; s < p.sources.size(); ++s) {
    if (p.sources[s].reference) continue;
    std::vector<Replacement> mine;
    for (const auto& x : r) {
      if (x.source == s) mine.push_back(x);
    }
    out.push_back({p.sources[s].path, replace_ranges(p.sources[s].text, std::move(mine)), false});
  }
  return out;
}

}  // namespace pa10::io
