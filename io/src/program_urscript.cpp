// URScript (robot_program.hpp): read for its targets, written back literal by literal, and the
// campaign's stops written as a program of movej and sleep.
#include "program_text.hpp"

#include "pa10/compensator/errors.hpp"
#include "pa10/compensator/rotation.hpp"

#include <algorithm>
#include <deque>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <set>

namespace pa10::io {

using namespace program_text;

namespace {

/// A literal list of numbers in tokens (open, close) exclusive: values, or nothing when an element
/// is not a number (an expression: computed at run time).
std::optional<std::vector<double>> numbers_in(const std::vector<Token>& t, std::size_t open, std::size_t close) {
  std::vector<double> v;
  std::size_t i = open + 1;
  if (i == close) return v;
  while (true) {
    const auto x = signed_number(t, i);
    if (!x || i > close) return std::nullopt;
    v.push_back(*x);
    if (i == close) return v;
    if (!punct(t, i, ',')) return std::nullopt;
    ++i;
  }
}

/// A literal at token i: `p[...]` (pose) or `[...]` (list), ending at token *last.
struct Literal {
  bool pose = false;
  std::size_t first = 0, last = 0;  // tokens
  std::optional<std::vector<double>> values;
};
std::optional<Literal> literal_at(const std::vector<Token>& t, const std::vector<std::size_t>& m, std::size_t i) {
  Literal L;
  if (ident(t, i, "p") && punct(t, i + 1, '[')) {
    L.pose = true;
    L.first = i;
    L.last = m[i + 1];
    L.values = numbers_in(t, i + 1, L.last);
    return L;
  }
  if (punct(t, i, '[')) {
    L.first = i;
    L.last = m[i];
    L.values = numbers_in(t, i, L.last);
    return L;
  }
  return std::nullopt;
}

std::string separator_of(const std::string& s, const std::vector<Token>& t, const Literal& L) {
  for (std::size_t i = L.first; i < L.last; ++i) {
    if (punct(t, i, ',')) {
      const std::size_t b = t[i].begin, e = t[i + 1].begin;
      std::string sep = s.substr(b, e - b);
      if (sep.find('\n') != std::string::npos) return ", ";
      return sep;
    }
  }
  return ", ";
}

/// A call's arguments: token ranges [begin, end) split at the top-level commas.
std::vector<std::pair<std::size_t, std::size_t>> arguments(const std::vector<Token>& t, const std::vector<std::size_t>& m,
                                                           std::size_t open) {
  std::vector<std::pair<std::size_t, std::size_t>> a;
  const std::size_t close = m[open];
  std::size_t b = open + 1;
  for (std::size_t i = open + 1; i < close; ++i) {
    if (punct(t, i, '(') || punct(t, i, '[')) {
      i = m[i];
    } else if (punct(t, i, ',')) {
      a.emplace_back(b, i);
      b = i + 1;
    }
  }
  if (b < close) a.emplace_back(b, close);
  return a;
}

Eigen::Isometry3d ur_pose(const std::vector<double>& v) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Vector3d(v[0], v[1], v[2]);
  T.linear() = rotation_exp(Vector3d(v[3], v[4], v[5]));
  return T;
}


/// One URScript file read for its targets (Universal Robots, "The URScript Programming Language",
/// SW 5.x, "Module motion": the move functions, pose and joint-list literals, set_tcp, get_inverse_kin).
class UrReader {
 public:
  UrReader(const std::string& text, const std::string& origin)
      : text_(text), origin_(origin), t_(tokenize(text, origin)), m_(match_brackets(t_, origin)) {
    prog_.format = ProgramFormat::kUrScript;
    prog_.sources.push_back({origin, text});
  }

  RobotProgram read() {
    read_assignments();
    for (std::size_t i = 0; i + 1 < t_.size(); ++i) {
      if (ident(t_, i) && punct(t_, i + 1, '(') && !(i > 0 && ident(t_, i - 1, "def"))) read_call(i);  // not a definition
    }
    for (auto& [b, x] : items_) prog_.items.push_back(std::move(x));
    std::stable_sort(prog_.items.begin(), prog_.items.end(),
                     [](const ProgramItem& a, const ProgramItem& b) { return a.used_at < b.used_at; });
    return std::move(prog_);
  }

 private:
  /// A literal assigned to a name: `[global|local] name = literal` (the literal the whole value).
  struct Assignment {
    std::string name;
    Literal lit;
  };

  void read_assignments() {
    for (std::size_t i = 0; i + 2 < t_.size(); ++i) {
      if (!ident(t_, i) || !punct(t_, i + 1, '=') || punct(t_, i + 2, '=')) continue;
      if (i > 0 && t_[i - 1].kind == Token::Kind::kPunct && std::string("=<>!.").find(t_[i - 1].text[0]) != std::string::npos) continue;
      const auto L = literal_at(t_, m_, i + 2);
      if (!L) continue;
      // The literal must be the whole value: what follows is not an operator continuing it.
      const std::size_t next = L->last + 1;
      if (next < t_.size() && t_[next].kind == Token::Kind::kPunct && std::string("+-*/%[.").find(t_[next].text[0]) != std::string::npos &&
          t_[next].line == t_[L->last].line) {
        continue;
      }
      assigned_.push_back({t_[i].text, *L});
    }
  }

  /// The last literal assigned to `name` before byte `before`.
  const Assignment* last_assignment(const std::string& name, std::size_t before) const {
    const Assignment* best = nullptr;
    for (const auto& a : assigned_) {
      if (a.name == name && t_[a.lit.first].begin < before) best = &a;
    }
    return best;
  }

  /// One item per literal (by its first byte), used first at `used_at`.
  void add(const Literal& L, ProgramItem::Kind kind, const std::string& name, const std::string& command, std::size_t used_at,
           const std::vector<double>& seed) {
    const std::size_t b = t_[L.first].begin;
    auto it = items_.find(b);
    if (it != items_.end()) {
      it->second.used_at = std::min(it->second.used_at, used_at);
      return;
    }
    const std::vector<double>& v = *L.values;
    ProgramItem x;
    x.kind = kind;
    x.line = t_[L.first].line;
    x.begin = b;
    x.end = t_[L.last].end;
    x.name = name;
    x.command = command;
    x.used_at = used_at;
    x.seed = seed;
    x.separator = separator_of(text_, t_, L);
    if (kind == ProgramItem::Kind::kJoints) {
      x.joints = v;
    } else {
      x.pose = ur_pose(v);
      x.rotation_vector = Vector3d(v[3], v[4], v[5]);
    }
    items_.emplace(b, std::move(x));
  }

  void gap(std::size_t tok, const std::string& command, const std::string& why) { prog_.gaps.push_back({0, t_[tok].line, command, why}); }

  std::string text_of(std::size_t b, std::size_t e) const {
    return b < e ? text_.substr(t_[b].begin, t_[e - 1].end - t_[b].begin) : std::string();
  }

  /// The literal, or the variable assigned one, that tokens [b, e) of call `call` hold; false if
  /// they are neither (a gap is named for a variable without a literal).
  const Literal* literal_of(std::size_t b, std::size_t e, std::size_t call, const std::string& command, std::string& name, bool& named_gap) {
    named_gap = false;
    if (b >= e) return nullptr;
    if (const auto L = literal_at(t_, m_, b); L && L->last + 1 == e) {
      inline_.push_back(*L);
      return &inline_.back();
    }
    if (e != b + 1 || !ident(t_, b)) return nullptr;
    name = t_[b].text;
    // The value the name holds at the call: its last literal before it (else its last one, a
    // function defined before the assignment it reads).
    const Assignment* a = last_assignment(name, t_[call].begin);
    if (!a) a = last_assignment(name, text_.size());
    if (!a) {
      gap(call, command, "its target `" + name + "` is assigned no literal in the program (computed at run time)");
      named_gap = true;
      return nullptr;
    }
    return &a->lit;
  }

  /// Tokens [b, e) of call `call` as a target (or the tool); false if they are not a literal.
  bool resolve(std::size_t b, std::size_t e, std::size_t call, bool pose_wanted, const std::string& command,
               const std::vector<double>& seed, bool as_tool) {
    std::string name;
    bool named_gap = false;
    const Literal* lit = literal_of(b, e, call, command, name, named_gap);
    if (!lit) return named_gap;
    if (!lit->values) {
      gap(call, command, "its target `" + text_of(lit->first, lit->last + 1) + "` is not a literal (computed at run time)");
      return true;
    }
    const int line = t_[lit->first].line;
    const std::size_t used_at = t_[call].begin;
    if (pose_wanted && !lit->pose) throw FileError(origin_, line, command, "expects a pose p[x, y, z, rx, ry, rz], not a joint list");
    if (as_tool) {
      if (!lit->pose || lit->values->size() != 6) throw FileError(origin_, line, command, "expects a pose p[x, y, z, rx, ry, rz]");
      add(*lit, ProgramItem::Kind::kTool, name, command, used_at, {});
    } else if (lit->pose) {
      if (lit->values->size() != 6) {
        throw FileError(origin_, line, command,
                        "a pose has 6 values (x, y, z in m, rx, ry, rz a rotation vector in rad), not " +
                            std::to_string(lit->values->size()));
      }
      add(*lit, ProgramItem::Kind::kPose, name, command, used_at, seed);
    } else {
      if (lit->values->empty()) throw FileError(origin_, line, command, "an empty joint list");
      add(*lit, ProgramItem::Kind::kJoints, name, command, used_at, seed);
    }
    return true;
  }

  /// A joint list in tokens [b, e) (a literal or a variable assigned one): qnear's configuration.
  std::vector<double> seed_of(std::size_t b, std::size_t e, std::size_t call) const {
    const auto L = literal_at(t_, m_, b);
    if (L && L->last + 1 == e && !L->pose && L->values) return *L->values;
    if (e == b + 1 && ident(t_, b)) {
      const Assignment* a = last_assignment(t_[b].text, t_[call].begin);
      if (a && !a->lit.pose && a->lit.values) return *a->lit.values;
    }
    return {};
  }

  /// The call at token i: a move's targets (movec: its via and end points), set_tcp's tool.
  void read_call(std::size_t i) {
    static const std::set<std::string> moves = {"movej", "movel", "movep", "servoj", "movec"};
    const std::string& f = t_[i].text;
    const bool move = moves.count(f) > 0, tcp = f == "set_tcp";
    if (!move && !tcp) return;
    const auto args = arguments(t_, m_, i + 1);
    if (args.empty()) throw FileError(origin_, t_[i].line, f, "no target given");
    if (tcp) {
      if (!resolve(args[0].first, args[0].second, i, true, f, {}, true)) {
        gap(i, f, "its tool `" + text_of(args[0].first, args[0].second) + "` is not a literal; the filter needs the TCP");
      }
      return;
    }
    const std::size_t ntargets = f == "movec" ? std::min<std::size_t>(2, args.size()) : 1;
    for (std::size_t k = 0; k < ntargets; ++k) {
      const auto [b, e] = args[k];
      if (resolve(b, e, i, false, f, {}, false)) continue;
      // get_inverse_kin(pose, qnear=q): the pose is the target, qnear the configuration.
      if (ident(t_, b, "get_inverse_kin") && punct(t_, b + 1, '(') && m_[b + 1] + 1 == e) {
        const auto inner = arguments(t_, m_, b + 1);
        std::vector<double> seed;
        for (std::size_t a = 1; a < inner.size(); ++a) {
          auto [ib, ie] = inner[a];
          if (ident(t_, ib, "qnear") && punct(t_, ib + 1, '=')) ib += 2;
          if (a == 1 || ident(t_, inner[a].first, "qnear")) seed = seed_of(ib, ie, i);
        }
        if (!inner.empty() && resolve(inner[0].first, inner[0].second, i, true, f, seed, false)) continue;
      }
      gap(i, f, "its target `" + text_of(b, e) + "` is computed at run time; pa10cal rewrites literals only");
    }
  }

  const std::string& text_;
  const std::string& origin_;
  const std::vector<Token> t_;
  const std::vector<std::size_t> m_;
  std::vector<Assignment> assigned_;
  std::deque<Literal> inline_;  // the literals written in a call (stable addresses)
  std::map<std::size_t, ProgramItem> items_;  // by the literal's first byte
  RobotProgram prog_;
};

RobotProgram parse_text(const std::string& text, const std::string& origin) { return UrReader(text, origin).read(); }

class UrScript final : public ProgramLanguage {
 public:
  ProgramFormat format() const override { return ProgramFormat::kUrScript; }
  std::string_view name() const override { return "URScript"; }
  std::vector<std::string_view> extensions() const override { return {".script", ".urscript"}; }
  RobotProgram parse(std::vector<ProgramSource> s) const override { return parse_text(s.at(0).text, s.at(0).path); }
  std::vector<Replacement> write_pose(const ProgramItem& x, const Eigen::Isometry3d& T, const std::vector<double>&, const AxisMap&) const override {
    return {{x.begin, x.end, urscript_pose(T, x.rotation_vector, x.separator), x.source}};
  }
  std::vector<Replacement> write_joints(const ProgramItem& x, const std::vector<double>& q, const AxisMap&) const override {
    return {{x.begin, x.end, urscript_joints(q, x.separator), x.source}};
  }
  std::vector<ProgramSource> plan(const std::vector<PlannedStop>& stops, const PlanOptions& o, const std::string& stem) const override {
    std::string s = "# " + o.name + ": a measuring campaign of " + std::to_string(stops.size()) +
                    " stops written by pa10cal plan (docs/campaign.md, \"Your own controller\").\n"
                    "# At each stop the arm stands still for the dwell while the tracker measures the reflector;\n"
                    "# textmsg names the stop in the controller's log, the name the tracker's point takes.\n"
                    "def " + o.name + "():\n";
    for (const auto& st : stops) {
      s += "  movej(" + urscript_joints(st.q_rad) + ", a=" + fixed(1.4 * o.speed_fraction, 3) + ", v=" + fixed(3.14 * o.speed_fraction, 3) +
           ")\n  textmsg(\"pa10cal stop " + st.name + "\")\n  sleep(" + fixed(o.dwell_s, 3) + ")\n";
    }
    return {{stem + ".script", s + "end\n"}};
  }
};

}  // namespace

const ProgramLanguage& urscript_language() {
  static const UrScript l;
  return l;
}

RobotProgram parse_urscript(const std::string& text, const std::string& origin) { return parse_text(text, origin); }

std::string urscript_pose(const Eigen::Isometry3d& pose, const Vector3d& near_rv, const std::string& sep) {
  const Vector3d w = rotation_vector_near(pose.linear(), near_rv);
  const Vector3d& p = pose.translation();
  auto num = [](double x) { return fixed(x, 7); };
  return "p[" + num(p[0]) + sep + num(p[1]) + sep + num(p[2]) + sep + num(w[0]) + sep + num(w[1]) + sep + num(w[2]) + "]";
}

std::string urscript_joints(const std::vector<double>& q, const std::string& sep) {
  std::string s = "[";
  for (std::size_t i = 0; i < q.size(); ++i) s += (i ? sep : "") + fixed(q[i], 7);
  return s + "]";
}

}  // namespace pa10::io
