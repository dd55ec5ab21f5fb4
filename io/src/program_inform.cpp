// Yaskawa INFORM (robot_program.hpp): a job file (.JBI) read for its positions, written back value
// by value, and the campaign's stops written as a job of pulse positions, MOVJ and TIMER.
//
// The job file as the controller writes it to its external memory (YASKAWA, "YRC1000 / DX200
// INFORM language" and "Concurrent I/O and parameters" manuals; the same layout the FS100 and
// DX100 use): lines ended by CR LF; `/JOB`, `//NAME` the job's name; `//POS` its positions:
// `///NPOS` their counts, then blocks of `///TOOL n`, `///USER n`, `///POSTYPE PULSE | BASE |
// ROBOT | USER | TOOL | MTOOL`, `///PULSE` or `///RECTAN`, `///RCONF` the configuration flags,
// and the values `C00000=...` (robot), `BC00000=...` (base axes), `EC00000=...` (station);
// `//INST` the instructions (`///DATE`, `///ATTR`, `///GROUP1`, `NOP`, ..., `END`), a line
// starting with ' a comment.
#include "program_text.hpp"

#include "pa10/compensator/errors.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <string_view>

namespace pa10::io {

using namespace program_text;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

/// One line of the file: its bytes [begin, end) without the line end, its number.
struct Line {
  std::size_t begin = 0, end = 0;
  int number = 0;
};

std::vector<Line> lines_of(const std::string& s) {
  std::vector<Line> v;
  std::size_t at = 0;
  int n = 1;
  while (at <= s.size()) {
    std::size_t e = s.find('\n', at);
    const std::size_t next = e == std::string::npos ? s.size() + 1 : e + 1;
    if (e == std::string::npos) e = s.size();
    std::size_t stop = e;
    if (stop > at && s[stop - 1] == '\r') --stop;
    v.push_back({at, stop, n++});
    at = next;
  }
  return v;
}

std::optional<double> number_of(std::string_view t) {
  while (!t.empty() && t.front() == ' ') t.remove_prefix(1);
  while (!t.empty() && t.back() == ' ') t.remove_suffix(1);
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  double v = 0;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

bool starts_with(std::string_view s, std::string_view p) { return s.substr(0, p.size()) == p; }

/// The block of positions a value line belongs to: what the `///` lines before it said.
struct Block {
  std::string postype = "PULSE";
  bool rectan = false;  // ///RECTAN (else ///PULSE)
  int tool = 0;
  int user = -1;
  std::vector<int> rconf;
};

/// A position declared in //POS.
struct Position {
  Line line;
  Block block;
  std::vector<double> values;
  std::vector<ProgramField> fields;
};

class InformReader {
 public:
  InformReader(const std::string& text, const std::string& origin) : text_(text), origin_(origin) {
    prog_.format = ProgramFormat::kInform;
    prog_.sources = {{origin, text, false}};
  }

  RobotProgram read() {
    const auto lines = lines_of(text_);
    enum class Part { kHead, kPos, kInst } part = Part::kHead;
    Block block;
    for (const Line& l : lines) {
      const std::string_view s(text_.data() + l.begin, l.end - l.begin);
      if (s == "//POS") {
        part = Part::kPos;
      } else if (s == "//INST") {
        part = Part::kInst;
      } else if (part == Part::kPos) {
        position_line(l, s, block);
      } else if (part == Part::kInst) {
        if (s == "END") break;
        instruction(l, s);
      }
    }
    for (auto& [at, x] : items_) prog_.items.push_back(std::move(x));
    std::sort(prog_.items.begin(), prog_.items.end(), [](const ProgramItem& a, const ProgramItem& b) { return a.used_at < b.used_at; });
    return std::move(prog_);
  }

 private:
  [[noreturn]] void fail(const Line& l, const std::string& field, const std::string& what) const {
    throw FileError(origin_, l.number, field, what);
  }

  int whole_after(const Line& l, std::string_view s, std::string_view key) const {
    const auto v = number_of(s.substr(key.size()));
    if (!v || !whole(*v)) fail(l, std::string(key.substr(3)), "not a whole number");
    return *whole(*v);
  }

  void position_line(const Line& l, std::string_view s, Block& block) {
    if (starts_with(s, "///POSTYPE ")) {
      block.postype = std::string(s.substr(11));
    } else if (s == "///PULSE") {
      block.rectan = false;
    } else if (s == "///RECTAN") {
      block.rectan = true;
    } else if (starts_with(s, "///TOOL ")) {
      block.tool = whole_after(l, s, "///TOOL ");
    } else if (starts_with(s, "///USER ")) {
      block.user = whole_after(l, s, "///USER ");
    } else if (starts_with(s, "///RCONF ")) {
      block.rconf.clear();
      std::size_t at = 9;
      while (at <= s.size()) {
        const std::size_t c = std::min(s.find(',', at), s.size());
        if (const auto v = number_of(s.substr(at, c - at)); v && whole(*v)) block.rconf.push_back(*whole(*v));
        at = c + 1;
      }
    } else if (s.size() > 1 && s[0] == 'P' && std::isdigit(static_cast<unsigned char>(s[1]))) {
      // P00001=...: a position variable's value saved with the job (the controller's global
      // variable, which other jobs and the pendant share): named where a move uses it.
      saved_variables_.insert(number_key(s.substr(0, std::min(s.find('='), s.size()))));
    } else if (s.size() > 1 && s[0] == 'C' && std::isdigit(static_cast<unsigned char>(s[1]))) {
      // C00000=v1,v2,...: the robot's position, its values as the block says.
      const std::size_t eq = s.find('=');
      if (eq == std::string_view::npos) fail(l, std::string(s.substr(0, 6)), "a position is C<number>=<values>");
      const std::string name(s.substr(0, eq));
      for (std::size_t k = 1; k < name.size(); ++k) {
        if (!std::isdigit(static_cast<unsigned char>(name[k]))) fail(l, name, "a position's name is C and its number");
      }
      Position p{l, block, {}, {}};
      std::size_t at = eq + 1;
      while (at <= s.size()) {
        const std::size_t c = std::min(s.find(',', at), s.size());
        const auto v = number_of(s.substr(at, c - at));
        if (!v) fail(l, name, "value " + std::to_string(p.values.size() + 1) + " is not a number");
        p.values.push_back(*v);
        p.fields.push_back({"value " + std::to_string(p.values.size()), l.begin + at, l.begin + c});
        at = c + 1;
      }
      if (block.rectan && p.values.size() < 6) fail(l, name, "a rectangular position is X, Y, Z (mm), Rx, Ry, Rz (deg)");
      positions_[number_key(name)] = std::move(p);
    }
  }

  /// C00003 and C3 name one position (P00001 and P001 one variable): the letter and the number.
  static std::string number_key(std::string_view name) {
    if (name.empty()) return {};
    std::size_t k = 1;
    while (k + 1 < name.size() && name[k] == '0') ++k;
    return std::string(name.substr(0, 1)) + std::string(name.substr(k));
  }

  void instruction(const Line& l, std::string_view s) {
    std::size_t i = 0;
    while (i < s.size() && s[i] == ' ') ++i;
    if (i >= s.size() || s[i] == '\'') return;  // a comment
    const std::size_t e = std::min(s.find(' ', i), s.size());
    const std::string command(s.substr(i, e - i));
    const bool move = command == "MOVJ" || command == "MOVL" || command == "MOVC" || command == "MOVS" || command == "SMOVJ" ||
                      command == "SMOVL" || command == "SMOVC" || command == "SMOVS";
    const bool relative = command == "IMOV" || command == "SIMOV";
    if (!move && !relative) return;
    // The target: the first term after the instruction (a position or a variable).
    std::size_t b = e;
    while (b < s.size() && s[b] == ' ') ++b;
    const std::string target(s.substr(b, std::min(s.find(' ', b), s.size()) - b));
    if (relative) {
      prog_.gaps.push_back({0, l.number, command, "a relative motion: its target is the arm's position at run time plus " + target});
      return;
    }
    if (target.size() < 2 || target[0] != 'C' || !std::isdigit(static_cast<unsigned char>(target[1]))) {
      const bool saved = saved_variables_.count(number_key(target)) > 0;
      prog_.gaps.push_back({0, l.number, command,
                            "its target `" + target + "` is not one of the job's positions (" +
                                (saved ? std::string("a position variable: the job saves its value, but the variable is the controller's, "
                                                     "shared with other jobs; teach it as a job position C to filter it")
                                       : std::string("a position variable P, LP or a computed one is the controller's value at run time")) +
                                ")"});
      return;
    }
    const auto it = positions_.find(number_key(target));
    if (it == positions_.end()) {
      prog_.gaps.push_back({0, l.number, command, "its position " + target + " is not declared in //POS"});
      return;
    }
    const Position& p = it->second;
    const std::size_t key = p.line.begin;
    if (const auto found = items_.find(key); found != items_.end()) {
      found->second.used_at = std::min(found->second.used_at, l.begin);
      return;
    }
    ProgramItem x;
    x.name = target;
    x.command = command;
    x.used_at = l.begin;
    x.line = p.line.number;
    x.begin = p.fields.front().begin;
    x.end = p.fields.back().end;
    x.tool_ref = "tool " + std::to_string(p.block.tool);  // a tool file of the controller: --tcp stands for it
    x.config = p.block.rconf;
    x.separator = ",";
    if (!p.block.rectan) {
      if (p.block.postype != "PULSE") fail(p.line, x.name, "a pulse position of POSTYPE " + p.block.postype);
      x.kind = ProgramItem::Kind::kJoints;
      x.pulses = true;
      x.joints = p.values;
      x.fields = p.fields;
    } else {
      if (p.block.postype == "ROBOT" || p.block.postype == "BASE") {
        x.has_frame = true;  // the robot's (its base) frame; BASE: the same where no base axis carries it
      } else if (p.block.postype == "USER") {
        x.frame_ref = "user frame " + std::to_string(p.block.user);  // --frame stands for it
      } else {
        prog_.gaps.push_back({0, l.number, command, "its position " + target + " is in the " + p.block.postype +
                                                        " frame, which moves with the arm"});
        return;
      }
      const std::vector<double>& v = p.values;
      x.kind = ProgramItem::Kind::kPose;
      x.euler = Vector3d(v[5], v[4], v[3]) * kDeg;  // Rz, Ry, Rx: R = Rz Ry Rx, as KRL's A, B, C
      x.pose = Eigen::Isometry3d::Identity();
      x.pose.translation() = Vector3d(v[0], v[1], v[2]) * 1e-3;
      x.pose.linear() = krl_rotation(x.euler);
      const char* names[6] = {"X", "Y", "Z", "Rx", "Ry", "Rz"};
      for (int k = 0; k < 6; ++k) x.fields.push_back({names[k], p.fields[static_cast<std::size_t>(k)].begin, p.fields[static_cast<std::size_t>(k)].end});
    }
    items_.emplace(key, std::move(x));
  }

  const std::string& text_;
  const std::string& origin_;
  RobotProgram prog_;
  std::map<std::string, Position> positions_;  // by C and its number without leading zeros
  std::map<std::size_t, ProgramItem> items_;   // by the declaration's first byte: one item per position
  std::set<std::string> saved_variables_;      // the position variables //POS saves (P and its number)
};

/// Joint j of q in pulses (the nearest whole pulse).
std::string pulses_of(const std::vector<double>& q, const AxisMap& m, int j) {
  const auto i = static_cast<std::size_t>(j);
  if (m.pulses_per_si.size() != q.size() || !(m.pulses_per_si[i] > 0)) {
    throw Error("INFORM: a pulse position needs the controller's pulses per degree of each axis (--pulses-per-degree)");
  }
  return std::to_string(std::llround(q[i] * m.pulses_per_si[i]));
}

class Inform final : public ProgramLanguage {
 public:
  ProgramFormat format() const override { return ProgramFormat::kInform; }
  std::string_view name() const override { return "Yaskawa INFORM"; }
  std::vector<std::string_view> extensions() const override { return {".jbi"}; }
  int robot_axes() const override { return 6; }
  const char* first_external_axis() const override { return "E"; }
  RobotProgram parse(std::vector<ProgramSource> s) const override { return InformReader(s.at(0).text, s.at(0).path).read(); }
  std::vector<Replacement> write_pose(const ProgramItem& x, const Eigen::Isometry3d& T, const std::vector<double>&, const AxisMap&) const override {
    const Vector3d p = T.translation() * 1e3, abc = krl_abc(T.linear(), x.euler) / kDeg;
    const double v[6] = {p[0], p[1], p[2], abc[2], abc[1], abc[0]};
    static const char* const names[6] = {"X", "Y", "Z", "Rx", "Ry", "Rz"};
    return write_six(x, names, v, 3, 4, "INFORM");
  }
  std::vector<Replacement> write_joints(const ProgramItem& x, const std::vector<double>& q, const AxisMap& m) const override {
    const std::vector<int> order = m.axes();
    std::vector<Replacement> r;
    for (std::size_t k = 0; k < order.size() && k < x.fields.size(); ++k) {
      r.push_back({x.fields[k].begin, x.fields[k].end, pulses_of(q, m, order[k]), x.source});
    }
    return r;
  }
  /// RCONF's turns (its 4th, 5th and 6th flags: R, T and S at 180 degrees or more, the angle
  /// from the axis's home position): the solution's angle moved by whole turns to the one the
  /// flag names within a turn either side of home, -180..180 degrees for 0, 180..360 or
  /// -360..-180 for 1 (10 degrees with the flag set: -350). Flip, upper or lower arm and front or
  /// back (the 1st to 3rd) are the posture the IK keeps from the previous target.
  bool turn_solution(const ProgramItem& x, const AxisMap& m, std::vector<double>& q) const override {
    if (x.config.size() < 6 || m.robot.size() < 6 || q.size() != m.prismatic.size()) return false;
    constexpr double kTurn = 2 * std::numbers::pi;
    bool moved = false;
    for (const auto& [axis, flag] : {std::pair{3, x.config[3]}, std::pair{5, x.config[4]}, std::pair{0, x.config[5]}}) {
      const auto j = static_cast<std::size_t>(m.robot[static_cast<std::size_t>(axis)]);
      if (m.prismatic[j]) continue;
      double v = std::remainder(q[j], kTurn);  // -180..180 degrees
      if (flag != 0) v -= std::copysign(kTurn, v);
      if (std::abs(v - q[j]) < 1e-9) continue;
      q[j] = v;
      moved = true;
    }
    return moved;
  }
  std::vector<ProgramSource> plan(const std::vector<PlannedStop>& stops, const PlanOptions& o, const std::string& stem) const override {
    // The job's name: letters, digits, _ and - (up to 32, the YRC1000's and DX200's), upper case.
    std::string name = std::filesystem::path(stem).filename().string();
    const bool valid = !name.empty() && name.size() <= 32 &&
                       std::all_of(name.begin(), name.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'; });
    if (!valid) throw Error(stem + ".JBI: a job's name is its file's: letters, digits, _ and - (up to 32); name the output so");
    for (auto& c : name) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    const AxisMap m = axes(plan_arm(stops, o));
    const std::vector<int> order = m.axes();
    const std::string nl = "\r\n";
    std::string s = "/JOB" + nl + "//NAME " + name + nl + "//POS" + nl + "///NPOS " + std::to_string(stops.size()) + ",0,0,0,0,0" + nl +
                    "///TOOL 0" + nl + "///POSTYPE PULSE" + nl + "///PULSE" + nl;
    char c[32];
    for (std::size_t i = 0; i < stops.size(); ++i) {
      std::snprintf(c, sizeof c, "C%05zu=", i);
      s += c;
      for (std::size_t k = 0; k < order.size(); ++k) s += (k ? "," : "") + pulses_of(stops[i].q_rad, m, order[k]);
      s += nl;
    }
    const std::time_t now = std::time(nullptr);
    std::tm utc{};
    gmtime_r(&now, &utc);
    char date[32];
    std::strftime(date, sizeof date, "%Y/%m/%d %H:%M", &utc);
    s += "//INST" + nl + "///DATE " + date + nl + "///COMM PA10CAL PLAN" + nl + "///ATTR SC,RW" + nl + "///GROUP1 RB1" + nl + "NOP" + nl;
    s += "'A measuring campaign of " + std::to_string(stops.size()) + " stops written by pa10cal plan (docs/campaign.md)." + nl +
         "'At each stop the arm stands still for the TIMER while the tracker measures the reflector;" + nl +
         "'the comment above each MOVJ names the stop, the name the tracker's point takes." + nl;
    if (!m.external.empty()) s += "'the arm's joints driven as external axes: " + m.describe(first_external_axis()) + nl;
    const double vj = std::clamp(100.0 * o.speed_fraction, 0.01, 100.0);
    for (std::size_t i = 0; i < stops.size(); ++i) {
      std::snprintf(c, sizeof c, "C%05zu", i);
      s += "'stop " + stops[i].name + nl + "MOVJ " + c + " VJ=" + fixed(vj, 2) + " PL=0" + nl + "TIMER T=" + fixed(o.dwell_s, 2) + nl;
    }
    return {{stem + ".JBI", s + "END" + nl}};
  }
};

}  // namespace

const ProgramLanguage& inform_language() {
  static const Inform l;
  return l;
}

RobotProgram parse_inform(const std::string& text, const std::string& origin) { return InformReader(text, origin).read(); }

}  // namespace pa10::io
