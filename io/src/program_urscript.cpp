// URScript (robot_program.hpp): read for its targets, written back literal by literal, and the
// campaign's stops written as a program of movej and sleep.
#include "program_text.hpp"

#include "pa10/compensator/errors.hpp"
#include "pa10/compensator/rotation.hpp"

#include <algorithm>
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


RobotProgram parse_text(const std::string& text, const std::string& origin) {
  RobotProgram prog;
  prog.format = ProgramFormat::kUrScript;
  prog.sources.push_back({origin, text});
  const auto t = tokenize(text, origin);
  const auto m = match_brackets(t, origin);

  // Literals assigned to names: `[global|local] name = literal` (the literal the whole value).
  struct Assignment {
    std::string name;
    Literal lit;
  };
  std::vector<Assignment> assigned;
  for (std::size_t i = 0; i + 2 < t.size(); ++i) {
    if (!ident(t, i) || !punct(t, i + 1, '=') || punct(t, i + 2, '=')) continue;
    if (i > 0 && t[i - 1].kind == Token::Kind::kPunct && std::string("=<>!.").find(t[i - 1].text[0]) != std::string::npos) continue;
    const auto L = literal_at(t, m, i + 2);
    if (!L) continue;
    // The literal must be the whole value: what follows is not an operator continuing it.
    const std::size_t next = L->last + 1;
    if (next < t.size() && t[next].kind == Token::Kind::kPunct && std::string("+-*/%[.").find(t[next].text[0]) != std::string::npos &&
        t[next].line == t[L->last].line) {
      continue;
    }
    assigned.push_back({t[i].text, *L});
  }
  auto last_assignment = [&](const std::string& name, std::size_t before) -> const Assignment* {
    const Assignment* best = nullptr;
    for (const auto& a : assigned) {
      if (a.name == name && t[a.lit.first].begin < before) best = &a;
    }
    return best;
  };

  std::map<std::size_t, ProgramItem> items;  // by the literal's first byte: one item per literal
  auto add = [&](const Literal& L, ProgramItem::Kind kind, const std::string& name, const std::string& command, std::size_t used_at,
                 const std::vector<double>& seed) {
    const std::size_t b = t[L.first].begin;
    auto it = items.find(b);
    if (it != items.end()) {
      it->second.used_at = std::min(it->second.used_at, used_at);
      return;
    }
    const std::vector<double>& v = *L.values;
    ProgramItem x;
    x.kind = kind;
    x.line = t[L.first].line;
    x.begin = b;
    x.end = t[L.last].end;
    x.name = name;
    x.command = command;
    x.used_at = used_at;
    x.seed = seed;
    x.separator = separator_of(text, t, L);
    if (kind == ProgramItem::Kind::kJoints) {
      x.joints = v;
    } else {
      x.pose = ur_pose(v);
      x.rotation_vector = Vector3d(v[3], v[4], v[5]);
    }
    items.emplace(b, std::move(x));
  };
  auto gap = [&](std::size_t tok, const std::string& command, const std::string& why) {
    prog.gaps.push_back({0, t[tok].line, command, why});
  };
  auto text_of = [&](std::size_t b, std::size_t e) {
    return b < e ? text.substr(t[b].begin, t[e - 1].end - t[b].begin) : std::string();
  };
  // A literal (or a variable assigned one) in tokens [b, e) as `kind`; false if it is neither.
  auto resolve = [&](std::size_t b, std::size_t e, std::size_t call, bool pose_wanted, const std::string& command,
                     const std::vector<double>& seed, bool as_tool) -> bool {
    if (b >= e) return false;
    const auto L = literal_at(t, m, b);
    const Literal* lit = nullptr;
    std::string name;
    if (L && L->last + 1 == e) {
      lit = &*L;
    } else if (e == b + 1 && ident(t, b)) {
      name = t[b].text;
      // The value the name holds at the call: its last literal before it (else its last one, a
      // function defined before the assignment it reads).
      const Assignment* a = last_assignment(name, t[call].begin);
      if (!a) a = last_assignment(name, text.size());
      if (!a) {
        gap(call, command, "its target `" + name + "` is assigned no literal in the program (computed at run time)");
        return true;
      }
      lit = &a->lit;
    } else {
      return false;
    }
    if (!lit->values) {
      gap(call, command, "its target `" + text_of(lit->first, lit->last + 1) + "` is not a literal (computed at run time)");
      return true;
    }
    const bool pose = lit->pose;
    if (pose_wanted && !pose) {
      throw FileError(origin, t[lit->first].line, command, "expects a pose p[x, y, z, rx, ry, rz], not a joint list");
    }
    if (as_tool) {
      if (!lit->pose || lit->values->size() != 6) {
        throw FileError(origin, t[lit->first].line, command, "expects a pose p[x, y, z, rx, ry, rz]");
      }
      add(*lit, ProgramItem::Kind::kTool, name, command, t[call].begin, {});
      return true;
    }
    if (pose) {
      if (lit->values->size() != 6) {
        throw FileError(origin, t[lit->first].line, command,
                        "a pose has 6 values (x, y, z in m, rx, ry, rz a rotation vector in rad), not " +
                            std::to_string(lit->values->size()));
      }
      add(*lit, ProgramItem::Kind::kPose, name, command, t[call].begin, seed);
    } else {
      if (lit->values->empty()) throw FileError(origin, t[lit->first].line, command, "an empty joint list");
      add(*lit, ProgramItem::Kind::kJoints, name, command, t[call].begin, seed);
    }
    return true;
  };
  auto seed_of = [&](std::size_t b, std::size_t e, std::size_t call) -> std::vector<double> {
    const auto L = literal_at(t, m, b);
    if (L && L->last + 1 == e && !L->pose && L->values) return *L->values;
    if (e == b + 1 && ident(t, b)) {
      const Assignment* a = last_assignment(t[b].text, t[call].begin);
      if (a && !a->lit.pose && a->lit.values) return *a->lit.values;
    }
    return {};
  };

  static const std::set<std::string> moves = {"movej", "movel", "movep", "servoj", "movec"};
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    if (!ident(t, i) || !punct(t, i + 1, '(')) continue;
    if (i > 0 && ident(t, i - 1, "def")) continue;  // a definition, not a call
    const std::string& f = t[i].text;
    const bool move = moves.count(f) > 0, tcp = f == "set_tcp";
    if (!move && !tcp) continue;
    const auto args = arguments(t, m, i + 1);
    if (args.empty()) throw FileError(origin, t[i].line, f, "no target given");
    if (tcp) {
      if (!resolve(args[0].first, args[0].second, i, true, f, {}, true)) {
        gap(i, f, "its tool `" + text_of(args[0].first, args[0].second) + "` is not a literal; the filter needs the TCP");
      }
      continue;
    }
    const std::size_t ntargets = f == "movec" ? std::min<std::size_t>(2, args.size()) : 1;
    for (std::size_t k = 0; k < ntargets; ++k) {
      const auto [b, e] = args[k];
      if (resolve(b, e, i, false, f, {}, false)) continue;
      // get_inverse_kin(pose, qnear=q): the pose is the target, qnear the configuration.
      if (ident(t, b, "get_inverse_kin") && punct(t, b + 1, '(') && m[b + 1] + 1 == e) {
        const auto inner = arguments(t, m, b + 1);
        std::vector<double> seed;
        for (std::size_t a = 1; a < inner.size(); ++a) {
          auto [ib, ie] = inner[a];
          if (ident(t, ib, "qnear") && punct(t, ib + 1, '=')) ib += 2;
          if (a == 1 || ident(t, inner[a].first, "qnear")) seed = seed_of(ib, ie, i);
        }
        if (!inner.empty() && resolve(inner[0].first, inner[0].second, i, true, f, seed, false)) continue;
      }
      gap(i, f, "its target `" + text_of(b, e) + "` is computed at run time; pa10cal rewrites literals only");
    }
  }
  for (auto& [b, x] : items) prog.items.push_back(std::move(x));
  std::stable_sort(prog.items.begin(), prog.items.end(), [](const ProgramItem& a, const ProgramItem& b) { return a.used_at < b.used_at; });
  return prog;
}


class UrScript final : public ProgramLanguage {
 public:
  ProgramFormat format() const override { return ProgramFormat::kUrScript; }
  std::string_view name() const override { return "URScript"; }
  std::vector<std::string_view> extensions() const override { return {".script", ".urscript"}; }
  RobotProgram parse(std::vector<ProgramSource> s) const override { return parse_text(s.at(0).text, s.at(0).path); }
  std::vector<Replacement> write_pose(const ProgramItem& x, const Eigen::Isometry3d& T, const std::vector<double>&) const override {
    return {{x.begin, x.end, urscript_pose(T, x.rotation_vector, x.separator), x.source}};
  }
  std::vector<Replacement> write_joints(const ProgramItem& x, const std::vector<double>& q, const std::vector<bool>&) const override {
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
