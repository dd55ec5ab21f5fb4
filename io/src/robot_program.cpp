// Robot programs: the languages' registry, reading a program file, and writing the rewritten
// literals back into its files (robot_program.hpp). Each language is its own file:
// program_urscript.cpp, program_rapid.cpp, program_krl.cpp, program_csv.cpp.
#include "pa10/io/robot_program.hpp"

#include "program_text.hpp"

#include "pa10/compensator/errors.hpp"

#include <algorithm>

namespace pa10::io {

std::string RobotProgram::where(std::size_t source, int line) const {
  return (source < sources.size() ? sources[source].path : std::string("?")) + ":" + std::to_string(line);
}

RobotProgram ProgramLanguage::read(const std::string& path, const std::vector<std::string>& references) const {
  std::vector<ProgramSource> s = {{path, read_text_file(path, "the program"), false}};
  for (const auto& r : references) s.push_back({r, read_text_file(r, "the controller's data"), true});
  return parse(std::move(s));
}

void ProgramLanguage::seed_configuration(const ProgramItem&, std::vector<double>&) const {}

std::vector<const ProgramLanguage*> program_languages() {
  return {&urscript_language(), &rapid_language(), &krl_language(), &csv_language()};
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

std::vector<double> joints_si(const ProgramItem& x, const std::vector<bool>& prismatic) {
  std::vector<double> q(x.joints.size());
  for (std::size_t j = 0; j < q.size(); ++j) q[j] = joint_si(x.joints[j], x.joint_units, j < prismatic.size() && prismatic[j]);
  return q;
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
