// ABB RAPID (robot_program.hpp): a module read for its targets, written back literal by literal,
// and the campaign's stops written as a module of MoveAbsJ and WaitTime.
#include "program_text.hpp"

#include "pa10/compensator/errors.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <set>

namespace pa10::io {

using namespace program_text;

namespace {

/// An aggregate `[a, b, ...]` or a scalar, as token ranges.
struct Node {
  std::size_t first = 0, last = 0;  // tokens, inclusive
  std::vector<Node> items;          // an aggregate's elements
  bool aggregate = false;
  std::optional<double> number;     // a (signed) number
};

/// Parse the value at token i (an aggregate or a scalar up to the next ',' / ']' / ';').
Node parse_node(const std::vector<Token>& t, const std::vector<std::size_t>& m, std::size_t i, std::size_t end,
                const std::string& origin, int depth = 0) {
  Node n;
  n.first = i;
  if (i >= end || i >= t.size()) {
    throw FileError(origin, t.empty() ? 0 : t[std::min(i, t.size()) - 1].line, "", "a value is missing");
  }
  if (punct(t, i, '[')) {
    // RAPID's data types nest four deep (tooldata's tload); deeper is not a target's.
    if (depth > 16) throw FileError(origin, t[i].line, "", "an aggregate nested more than 16 deep");
    n.aggregate = true;
    n.last = m[i];
    std::size_t k = i + 1;
    while (k < n.last) {
      Node c = parse_node(t, m, k, n.last, origin, depth + 1);
      k = c.last + 1;
      n.items.push_back(std::move(c));
      if (punct(t, k, ',')) ++k;
    }
    return n;
  }
  const Scalar x = scalar_at(t, m, i, end, ",];");
  n.last = x.last;
  n.number = x.number;
  return n;
}

/// The numbers of an aggregate of scalars, or nothing when it is not one of `count` numbers
/// (count 0: any).
std::optional<std::vector<double>> numbers_of(const Node& n, std::size_t count = 0) {
  if (!n.aggregate || (count && n.items.size() != count)) return std::nullopt;
  std::vector<double> v;
  for (const auto& c : n.items) {
    if (!c.number) return std::nullopt;
    v.push_back(*c.number);
  }
  return v;
}

/// A pose aggregate [[x, y, z], [q1, q2, q3, q4]] (mm, a quaternion) as an isometry in m.
std::optional<Eigen::Isometry3d> pose_of(const Node& trans, const Node& rot, Eigen::Quaterniond* q_out = nullptr) {
  const auto p = numbers_of(trans, 3), q = numbers_of(rot, 4);
  if (!p || !q) return std::nullopt;
  Eigen::Quaterniond qq((*q)[0], (*q)[1], (*q)[2], (*q)[3]);
  if (std::abs(qq.norm() - 1) > 1e-3) return std::nullopt;
  if (q_out) *q_out = qq;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = qq.normalized().toRotationMatrix();
  T.translation() = Vector3d((*p)[0], (*p)[1], (*p)[2]) * 1e-3;
  return T;
}

/// One module read: its tokens, its declarations, then its moves.
class RapidReader {
 public:
  RapidReader(const std::string& text, const std::string& origin)
      : text_(text), origin_(origin), t_(tokenize(text, origin, {'!', false})), m_(match_brackets(t_, origin)) {
    prog_.format = ProgramFormat::kRapid;
    prog_.sources.push_back({origin, text});
  }

  RobotProgram read() {
    read_declarations();
    static const std::set<std::string> moves = {"movej", "movel", "movec", "moveabsj"};
    for (std::size_t i = 0; i < t_.size(); ++i) {
      if (ident(t_, i) && moves.count(ascii_lower(t_[i].text))) i = read_move(i);
    }
    for (auto& [b0, x] : items_) prog_.items.push_back(std::move(x));
    std::stable_sort(prog_.items.begin(), prog_.items.end(), [](const ProgramItem& a, const ProgramItem& b) { return a.used_at < b.used_at; });
    return std::move(prog_);
  }

 private:
  struct Decl {
    std::string type;
    Node value;
    bool array = false;
  };

  std::size_t statement_end(std::size_t i) const {
    while (i < t_.size() && !punct(t_, i, ';')) {
      if (opens(t_, i)) i = m_[i];
      ++i;
    }
    return i;
  }
  std::string text_of(std::size_t b, std::size_t e) const {
    return b <= e && e < t_.size() ? text_.substr(t_[b].begin, t_[e].end - t_[b].begin) : std::string();
  }
  void gap(std::size_t tok, const std::string& command, const std::string& why) { prog_.gaps.push_back({0, t_[tok].line, command, why}); }

  /// [LOCAL|TASK] CONST|PERS|VAR type name [{dims}] := value;
  void read_declarations() {
    for (std::size_t i = 0; i + 3 < t_.size(); ++i) {
      if (!(keyword(t_, i, "const") || keyword(t_, i, "pers") || keyword(t_, i, "var"))) continue;
      if (!ident(t_, i + 1) || !ident(t_, i + 2)) continue;
      const std::string type = ascii_lower(t_[i + 1].text), name = ascii_lower(t_[i + 2].text);
      std::size_t k = i + 3;
      bool array = false;
      if (punct(t_, k, '{')) {
        array = true;
        k = m_[k] + 1;
      }
      if (!(punct(t_, k, ':') && punct(t_, k + 1, '='))) continue;
      const std::size_t end = statement_end(k + 2);
      if (k + 2 >= end) continue;  // no value (a declaration cut short): nothing to read
      decl_[name] = {type, parse_node(t_, m_, k + 2, end, origin_), array};
      i = end;
    }
  }

  /// A tool by name: its tframe, or why not.
  std::string tool_frame(const std::string& name, Eigen::Isometry3d& T) const {
    const std::string n = ascii_lower(name);
    T.setIdentity();
    if (n == "tool0") return "";
    const auto it = decl_.find(n);
    if (it == decl_.end() || it->second.type != "tooldata") return "its tool `" + name + "` is not declared in this module";
    const Node& v = it->second.value;
    if (!v.aggregate || v.items.size() < 2 || !v.items[1].aggregate || v.items[1].items.size() != 2) {
      return "its tool `" + name + "` is not a tooldata literal";
    }
    if (ascii_lower(text_of(v.items[0].first, v.items[0].last)) != "true") {
      return "its tool `" + name + "` is stationary (robhold FALSE): pa10cal filters robot-held tools";
    }
    const auto T0 = pose_of(v.items[1].items[0], v.items[1].items[1]);
    if (!T0) return "its tool `" + name + "`'s tframe is not a pose literal";
    T = *T0;
    return "";
  }
  /// A work object by name: uframe * oframe, or why not.
  std::string wobj_frame(const std::string& name, Eigen::Isometry3d& T) const {
    const std::string n = ascii_lower(name);
    T.setIdentity();
    if (n.empty() || n == "wobj0") return "";
    const auto it = decl_.find(n);
    if (it == decl_.end() || it->second.type != "wobjdata") return "its work object `" + name + "` is not declared in this module";
    const Node& v = it->second.value;
    if (!v.aggregate || v.items.size() < 5) return "its work object `" + name + "` is not a wobjdata literal";
    if (ascii_lower(text_of(v.items[0].first, v.items[0].last)) != "false" ||
        text_of(v.items[2].first, v.items[2].last).find_first_not_of("\" ") != std::string::npos) {
      return "its work object `" + name + "` is robot-held or moved by a mechanical unit: pa10cal filters fixed work objects";
    }
    const Node &uf = v.items[3], &of = v.items[4];
    if (!uf.aggregate || uf.items.size() != 2 || !of.aggregate || of.items.size() != 2) return "its work object `" + name + "` has no frames";
    const auto U = pose_of(uf.items[0], uf.items[1]), O = pose_of(of.items[0], of.items[1]);
    if (!U || !O) return "its work object `" + name + "`'s frames are not pose literals";
    T = *U * *O;
    return "";
  }

  /// A move's positional arguments (tokens [first, last]) and its \WObj; optional arguments
  /// (\Name, \Name:=value) set apart.
  std::vector<std::pair<std::size_t, std::size_t>> move_arguments(std::size_t i, std::size_t end, std::string& wobj) const {
    std::vector<std::pair<std::size_t, std::size_t>> args;
    std::size_t b = i + 1;
    auto close_arg = [&](std::size_t e) {  // tokens [b, e)
      std::size_t stop = e;
      for (std::size_t j = b; j < e; ++j) {
        if (opens(t_, j)) {
          j = m_[j];
          continue;
        }
        if (punct(t_, j, '\\')) {
          if (stop == e) stop = j;
          if (keyword(t_, j + 1, "wobj") && punct(t_, j + 2, ':') && punct(t_, j + 3, '=') && ident(t_, j + 4)) wobj = t_[j + 4].text;
        }
      }
      if (b < stop) args.emplace_back(b, stop - 1);
    };
    for (std::size_t j = i + 1; j < end; ++j) {
      if (opens(t_, j)) {
        j = m_[j];
      } else if (punct(t_, j, ',')) {
        close_arg(j);
        b = j + 1;
      }
    }
    close_arg(end);
    return args;
  }

  /// MoveJ/L/C/AbsJ at token i; returns the statement's last token.
  std::size_t read_move(std::size_t i) {
    const std::string command = t_[i].text, cmd = ascii_lower(command);
    const std::size_t end = statement_end(i + 1);
    std::string wobj;
    const auto args = move_arguments(i, end, wobj);
    const std::size_t ntargets = cmd == "movec" ? 2 : 1;
    if (args.size() < ntargets + 3) throw FileError(origin_, t_[i].line, command, "expects its target(s), a speed, a zone and a tool");
    const auto [tool_b, tool_e] = args[ntargets + 2];
    Eigen::Isometry3d tcp, frame;
    std::string why = tool_b != tool_e || !ident(t_, tool_b) ? "its tool `" + text_of(tool_b, tool_e) + "` is not a name"
                                                            : tool_frame(t_[tool_b].text, tcp);
    if (why.empty()) why = wobj_frame(wobj, frame);
    if (!why.empty()) {
      gap(i, command, why);
      return end;
    }
    const bool joints = cmd == "moveabsj";
    for (std::size_t k = 0; k < ntargets; ++k) {
      const auto [ab, ae] = args[k];
      Node inline_node;
      const Node* node = nullptr;
      std::string name;
      if (punct(t_, ab, '[') && m_[ab] == ae) {
        inline_node = parse_node(t_, m_, ab, ae + 1, origin_);
        node = &inline_node;
      } else if (ab == ae && ident(t_, ab)) {
        name = t_[ab].text;
        const auto it = decl_.find(ascii_lower(name));
        if (it == decl_.end() || it->second.array || it->second.type != (joints ? "jointtarget" : "robtarget")) {
          gap(i, command, "its target `" + name + "` is not a " + (joints ? "jointtarget" : "robtarget") +
                              " declared with a literal in this module (computed at run time)");
          continue;
        }
        node = &it->second.value;
      } else {
        gap(i, command, "its target `" + text_of(ab, ae) + "` is computed at run time; pa10cal rewrites literals only");
        continue;
      }
      add_target(*node, joints, name, command, i, tcp, frame, !wobj.empty());
    }
    return end;
  }

  void add_target(const Node& node, bool joints, const std::string& name, const std::string& command, std::size_t call,
                  const Eigen::Isometry3d& tcp, const Eigen::Isometry3d& frame, bool has_frame) {
    const std::size_t at = t_[node.first].begin;
    if (const auto found = items_.find(at); found != items_.end()) {
      ProgramItem& x = found->second;
      if ((x.tcp.matrix() - tcp.matrix()).norm() > 1e-12 || (x.frame.matrix() - frame.matrix()).norm() > 1e-12) {
        gap(call, command, "its target `" + name + "` (line " + std::to_string(x.line) +
                               ") is moved to with another tool or work object than at its first use; give each use its own target");
      }
      x.used_at = std::min(x.used_at, t_[call].begin);
      return;
    }
    ProgramItem x;
    x.name = name;
    x.command = command;
    x.used_at = t_[call].begin;
    x.line = t_[node.first].line;
    x.has_tcp = true;
    x.tcp = tcp;
    x.frame = frame;
    x.has_frame = has_frame;  // without \WObj: wobj0, the world, which --frame places (the base by default)
    auto between = [&](const Node& a, const Node& b) { return text_.substr(t_[a.last].end, t_[b.first].begin - t_[a.last].end); };
    if (joints) {
      const auto v = node.aggregate && !node.items.empty() ? numbers_of(node.items[0]) : std::nullopt;
      if (!v) throw FileError(origin_, x.line, command, "a jointtarget is [[rax_1, ..., rax_6], [eax_a, ...]] with numbers");
      const Node& robax = node.items[0];
      x.kind = ProgramItem::Kind::kJoints;
      x.joints = *v;
      x.joint_units = JointUnits::kDeg;
      x.begin = t_[robax.first].begin;
      x.end = t_[robax.last].end;
      x.separator = robax.items.size() > 1 ? between(robax.items[0], robax.items[1]) : ",";
      if (node.items.size() > 1) external_of(node.items[1], x);
    } else {
      if (!node.aggregate || node.items.size() < 3) {
        throw FileError(origin_, x.line, command, "a robtarget is [[x, y, z], [q1, q2, q3, q4], [cf1, cf4, cf6, cfx], [eax_a, ...]]");
      }
      const auto T = pose_of(node.items[0], node.items[1], &x.quaternion);
      if (!T) {
        throw FileError(origin_, x.line, command, "a robtarget's position is 3 numbers (mm) and its orientation a unit quaternion [q1, q2, q3, q4]");
      }
      x.kind = ProgramItem::Kind::kPose;
      x.pose = *T;
      if (const auto cf = numbers_of(node.items[2], 4)) {
        for (double c : *cf) x.config.push_back(whole(std::round(c)).value_or(0));
      }
      if (node.items.size() > 3) external_of(node.items[3], x);
      const Node &tr = node.items[0], &ro = node.items[1];
      x.begin = t_[tr.first].begin;
      x.end = t_[ro.last].end;
      x.middle = between(tr, ro);
      x.separator = between(tr.items[0], tr.items[1]);
    }
    items_.emplace(at, std::move(x));
  }

  /// extax [eax_a, ..., eax_f]: the numbers as far as they run (deg, mm for a linear axis; 9E9 not used).
  void external_of(const Node& extax, ProgramItem& x) const {
    if (!extax.aggregate) return;
    x.joint_units = JointUnits::kDeg;
    for (std::size_t k = 0; k < extax.items.size() && k < 6; ++k) {
      const Node& c = extax.items[k];
      if (!c.number) break;
      x.external.push_back(*c.number);
      x.external_fields.push_back({"eax_" + std::string(1, static_cast<char>('a' + k)), t_[c.first].begin, t_[c.last].end});
    }
  }

  const std::string& text_;
  const std::string& origin_;
  const std::vector<Token> t_;
  const std::vector<std::size_t> m_;
  std::map<std::string, Decl> decl_;      // by lower-case name
  std::map<std::size_t, ProgramItem> items_;  // by the literal's first byte: one item per literal
  RobotProgram prog_;
};

class Rapid final : public ProgramLanguage {
 public:
  ProgramFormat format() const override { return ProgramFormat::kRapid; }
  std::string_view name() const override { return "ABB RAPID"; }
  std::vector<std::string_view> extensions() const override { return {".mod", ".modx", ".prg", ".sys"}; }
  RobotProgram parse(std::vector<ProgramSource> s) const override { return RapidReader(s.at(0).text, s.at(0).path).read(); }
  int robot_axes() const override { return 6; }
  const char* first_external_axis() const override { return "eax_a"; }
  std::vector<Replacement> write_pose(const ProgramItem& x, const Eigen::Isometry3d& T, const std::vector<double>& q, const AxisMap& m) const override {
    std::vector<Replacement> r = {{x.begin, x.end, rapid_pose(T, x.quaternion, x.separator, x.middle), x.source}};
    // A seven-axis arm's robtarget holds the joint its eax_a names (the arm angle the controller keeps).
    for (std::size_t k = 0; k < m.external.size() && k < x.external.size(); ++k) {
      if (!unused_external(x.external[k])) r.push_back(external_value(x, k, q, m));
    }
    return r;
  }
  std::vector<Replacement> write_joints(const ProgramItem& x, const std::vector<double>& q, const AxisMap& m) const override {
    std::vector<Replacement> r = {{x.begin, x.end, robax(q, m, x.separator, m.robot.size()), x.source}};
    for (std::size_t k = 0; k < m.external.size() && k < x.external_fields.size(); ++k) r.push_back(external_value(x, k, q, m));
    return r;
  }
  /// confdata: the quadrants of axes 1, 4 and 6 the controller picks; a seed outside one starts at its middle.
  void seed_configuration(const ProgramItem& x, const AxisMap& m, std::vector<double>& seed) const override {
    if (x.config.size() != 4 || m.robot.size() < 6 || seed.size() != m.prismatic.size()) return;
    for (const auto& [a, cf] : {std::pair{0, x.config[0]}, std::pair{3, x.config[1]}, std::pair{5, x.config[2]}}) {
      double& s = seed[static_cast<std::size_t>(m.robot[static_cast<std::size_t>(a)])];
      if (static_cast<int>(std::floor(s / (std::numbers::pi / 2))) != cf) s = (cf + 0.5) * std::numbers::pi / 2;
    }
  }
  std::vector<ProgramSource> plan(const std::vector<PlannedStop>& stops, const PlanOptions& o, const std::string& stem) const override {
    std::string s = "MODULE " + o.name + "\n"
                    "  ! A measuring campaign of " + std::to_string(stops.size()) + " stops written by pa10cal plan (docs/campaign.md,\n"
                    "  ! \"Your own controller\"). At each stop the arm stands still for the dwell while the tracker\n"
                    "  ! measures the reflector; TPWrite names the stop, the name the tracker's point takes.\n";
    const AxisMap m = axes(plan_arm(stops, o));
    if (!m.external.empty()) {
      s += "  ! the arm's joints driven as external axes: " + m.describe(first_external_axis()) + "\n";
    }
    for (std::size_t i = 0; i < stops.size(); ++i) {
      const std::vector<double>& q = stops[i].q_rad;
      std::string eax;
      for (std::size_t k = 0; k < 6; ++k) eax += (k ? "," : "") + (k < m.external.size() ? axis_degrees(q, m, m.external[k]) : "9E+09");
      // An arm with fewer axes leaves the rest of robax at 0.
      s += "  CONST jointtarget j" + std::to_string(i + 1) + ":=[" + robax(q, m, ",", 6) + ",[" + eax + "]];\n";
    }
    // The predefined speeddata nearest to the fraction of v1000 (mm/s; MoveAbsJ's axes follow it).
    std::string v = "v5";
    for (const int c : {5, 10, 20, 30, 40, 50, 60, 80, 100, 150, 200, 300, 400, 500, 600, 800, 1000}) {
      if (c <= 1000 * o.speed_fraction + 1e-9) v = "v" + std::to_string(c);
    }
    s += "\n  PROC main()\n";
    for (std::size_t i = 0; i < stops.size(); ++i) {
      s += "    MoveAbsJ j" + std::to_string(i + 1) + "\\NoEOffs, " + v + ", fine, tool0;\n"
           "    TPWrite \"pa10cal stop " + stops[i].name + "\";\n    WaitTime " + fixed(o.dwell_s, 3) + ";\n";
    }
    return {{stem + ".mod", s + "  ENDPROC\nENDMODULE\n"}};
  }

 private:
  /// The external axis k's new value: the chain joint it drives, in degrees (mm for a linear axis).
  static Replacement external_value(const ProgramItem& x, std::size_t k, const std::vector<double>& q, const AxisMap& m) {
    const ProgramField& f = x.external_fields.at(k);
    return {f.begin, f.end, axis_degrees(q, m, m.external[k]), x.source};
  }
  /// robax: the robot axes' joints of q (the chain's order), `count` of them (0 past the arm's).
  static std::string robax(const std::vector<double>& q, const AxisMap& m, const std::string& separator, std::size_t count) {
    std::vector<double> v(count, 0.0);
    std::vector<bool> linear(count, false);
    for (std::size_t a = 0; a < m.robot.size() && a < count; ++a) {
      v[a] = q.at(static_cast<std::size_t>(m.robot[a]));
      linear[a] = m.prismatic.at(static_cast<std::size_t>(m.robot[a]));
    }
    return rapid_joints(v, linear, separator);
  }
};

}  // namespace

const ProgramLanguage& rapid_language() {
  static const Rapid l;
  return l;
}

RobotProgram parse_rapid(const std::string& text, const std::string& origin) { return RapidReader(text, origin).read(); }

std::string rapid_pose(const Eigen::Isometry3d& pose, const Eigen::Quaterniond& near, const std::string& sep, const std::string& middle) {
  Eigen::Quaterniond q(pose.linear());
  q.normalize();
  if (q.coeffs().dot(near.coeffs()) < 0) q.coeffs() = -q.coeffs();
  const Vector3d p = pose.translation() * 1e3;
  return "[" + fixed(p[0], 4) + sep + fixed(p[1], 4) + sep + fixed(p[2], 4) + "]" + middle + "[" + fixed(q.w(), 9) + sep +
         fixed(q.x(), 9) + sep + fixed(q.y(), 9) + sep + fixed(q.z(), 9) + "]";
}

std::string rapid_joints(const std::vector<double>& q, const std::vector<bool>& prismatic, const std::string& sep) {
  std::string s = "[";
  for (std::size_t i = 0; i < q.size(); ++i) {
    const bool lin = i < prismatic.size() && prismatic[i];
    s += (i ? sep : "") + fixed(joint_written(q[i], JointUnits::kDeg, lin), 5);
  }
  return s + "]";
}

}  // namespace pa10::io
