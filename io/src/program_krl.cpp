// KUKA KRL (robot_program.hpp): a .src and its .dat read for their points, written back value by
// value, and the campaign's stops written as a .src of PTP and WAIT SEC with its .dat.
#include "program_text.hpp"

#include "pa10/compensator/errors.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <optional>
#include <set>

namespace pa10::io {

using namespace program_text;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Component;
/// A KRL value: an aggregate `{[TYPE:] NAME value, ...}` or a scalar, as token ranges.
struct Value {
  std::size_t first = 0, last = 0;  // tokens, inclusive
  bool aggregate = false;
  std::string type;                 // an aggregate's `TYPE:` prefix (lower case), if any
  std::vector<Component> fields;    // in the file's order
  std::optional<double> number;
  const Value* field(const std::string& name) const;
};
/// An aggregate's component, by its upper-case name.
struct Component {
  std::string name;
  Value value;
};
const Value* Value::field(const std::string& name) const {
  for (const auto& c : fields) {
    if (c.name == name) return &c.value;
  }
  return nullptr;
}

std::string upper(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

/// One file's tokens and brackets.
struct KrlFile {
  std::size_t source = 0;
  std::string origin;
  const std::string* text = nullptr;
  std::vector<Token> t;
  std::vector<std::size_t> m;
  /// A statement starts at token i: the first token of its line.
  bool starts(std::size_t i) const { return i < t.size() && (i == 0 || t[i - 1].line != t[i].line); }
  /// The statement's end: its line's last token, past the brackets it opens.
  std::size_t end_of(std::size_t i) const {
    std::size_t k = i;
    while (k + 1 < t.size()) {
      if (opens(t, k)) {
        k = m[k];
        continue;
      }
      if (t[k + 1].line != t[k].line) break;
      ++k;
    }
    return k;
  }
  std::string text_of(std::size_t b, std::size_t e) const {
    return b <= e && e < t.size() ? text->substr(t[b].begin, t[e].end - t[b].begin) : std::string();
  }

  /// The value at token i, up to `end` (exclusive) or the next top-level ',' or '}'.
  Value value_at(std::size_t i, std::size_t end, int depth = 0) const {
    Value v;
    v.first = i;
    if (i >= end || i >= t.size()) throw FileError(origin, t.empty() ? 0 : t[std::min(i, t.size() - 1)].line, "", "a value is missing");
    if (punct(t, i, '{')) {
      if (depth > 8) throw FileError(origin, t[i].line, "", "an aggregate nested more than 8 deep");
      v.aggregate = true;
      v.last = m[i];
      std::size_t k = i + 1;
      if (ident(t, k) && punct(t, k + 1, ':') && !punct(t, k + 2, '=')) {
        v.type = ascii_lower(t[k].text);
        k += 2;
      }
      while (k < v.last) {
        if (!ident(t, k)) throw FileError(origin, t[k].line, "", "an aggregate's component is `NAME value`, not `" + t[k].text + "`");
        std::string name = upper(t[k].text);
        ++k;
        if (punct(t, k, '[')) k = m[k] + 1;  // POINT2[] " "
        if (k >= v.last || punct(t, k, ',')) throw FileError(origin, t[k < t.size() ? k : k - 1].line, name, "a component without a value");
        Value c = value_at(k, v.last, depth + 1);
        k = c.last + 1;
        v.fields.push_back({std::move(name), std::move(c)});
        if (punct(t, k, ',')) ++k;
      }
      return v;
    }
    const Scalar x = scalar_at(t, m, i, end, ",}");
    v.last = x.last;
    v.number = x.number;
    return v;
  }
};

struct Decl {
  std::string type;  // lower case
  std::size_t file = 0;  // index into the reader's files
  Value value;
};

/// A frame aggregate {X, Y, Z, A, B, C} (mm, degrees) as an isometry in m; nothing if one is
/// missing or not a number.
std::optional<Eigen::Isometry3d> frame_of(const Value& v, std::string* missing = nullptr) {
  if (!v.aggregate) return std::nullopt;
  double c[6];
  const char* names[6] = {"X", "Y", "Z", "A", "B", "C"};
  for (int k = 0; k < 6; ++k) {
    const Value* f = v.field(names[k]);
    if (!f || !f->number) {
      if (missing) *missing = names[k];
      return std::nullopt;
    }
    c[k] = *f->number;
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Vector3d(c[0], c[1], c[2]) * 1e-3;
  T.linear() = krl_rotation(Vector3d(c[3], c[4], c[5]) * kDeg);
  return T;
}

/// A tool or a base as the program sets it: a frame, or a reference the filter's options stand
/// for, or why it is not known.
struct Frame {
  bool known = true;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  std::string ref;  // TOOL_DATA[n] without a value in the files read
  std::string why;  // set at run time, an external TCP
  bool set = false;  // the program sets it (else the filter's option)
};

class KrlReader {
 public:
  explicit KrlReader(std::vector<ProgramSource> sources) {
    prog_.format = ProgramFormat::kKrl;
    prog_.sources = std::move(sources);
    for (std::size_t s = 0; s < prog_.sources.size(); ++s) {
      KrlFile f;
      f.source = s;
      f.origin = prog_.sources[s].path;
      f.text = &prog_.sources[s].text;
      f.t = tokenize(*f.text, f.origin, {';', true});
      f.m = match_brackets(f.t, f.origin);
      files_.push_back(std::move(f));
    }
  }

  RobotProgram read() {
    // Declarations: the $config.dat first, then the .dat, then the .src (a later one shadows).
    for (std::size_t k = files_.size(); k-- > 0;) read_declarations(k);
    read_motions(files_[0]);
    for (auto& [at, x] : items_) prog_.items.push_back(std::move(x));
    std::stable_sort(prog_.items.begin(), prog_.items.end(), [](const ProgramItem& a, const ProgramItem& b) { return a.used_at < b.used_at; });
    return std::move(prog_);
  }

 private:
  static bool pose_type(const std::string& t) { return t == "e6pos" || t == "pos" || t == "frame"; }
  static bool axis_type(const std::string& t) { return t == "e6axis" || t == "axis"; }

  /// [GLOBAL] DECL [GLOBAL] TYPE NAME = value, and NAME[i] = {...} (the $config.dat's TOOL_DATA[1]).
  void read_declarations(std::size_t k) {
    const KrlFile& f = files_[k];
    const auto& t = f.t;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (!f.starts(i)) continue;
      const std::size_t end = f.end_of(i);
      std::size_t j = i;
      if (keyword(t, j, "global")) ++j;
      const bool decl = keyword(t, j, "decl");
      if (decl) ++j;
      if (keyword(t, j, "global")) ++j;
      if (decl && ident(t, j) && ident(t, j + 1) && punct(t, j + 2, '=') && j + 3 <= end) {
        decl_[ascii_lower(t[j + 1].text)] = {ascii_lower(t[j].text), k, f.value_at(j + 3, end + 1)};
      } else if (!decl && k > 0 && ident(t, j) && punct(t, j + 1, '[') && f.m[j + 1] + 2 <= end && punct(t, f.m[j + 1] + 1, '=') &&
                 punct(t, f.m[j + 1] + 2, '{')) {
        // An array element with a value (TOOL_DATA[1]={X ...} in $config.dat).
        const std::string name = ascii_lower(t[j].text + f.text_of(j + 1, f.m[j + 1]));
        decl_[name] = {"frame", k, f.value_at(f.m[j + 1] + 2, end + 1)};
      } else if (!decl && k == 0 && ident(t, j) && punct(t, j + 1, '=') && !punct(t, j + 2, '=')) {
        assigned_.insert(ascii_lower(t[j].text));  // a point given a value in the .src: computed at run time
      }
      i = end;
    }
  }

  /// TOOL_DATA[n] / BASE_DATA[n]: 0 is the null frame, else its value where declared.
  Frame numbered(const std::string& array, int n) const {
    Frame fr;
    fr.set = true;
    if (n == 0) return fr;
    const std::string name = array + "[" + std::to_string(n) + "]";
    const auto it = decl_.find(ascii_lower(name));
    if (it != decl_.end()) {
      if (const auto T = frame_of(it->second.value)) {
        fr.T = *T;
        return fr;
      }
      fr.known = false;
      fr.why = upper(name) + ", which is not a frame literal {X, Y, Z, A, B, C}";
      return fr;
    }
    fr.ref = upper(name);
    return fr;
  }
  /// The right-hand side of `$TOOL =` / `$BASE =` at tokens [b, e].
  Frame frame_rhs(const KrlFile& f, std::size_t b, std::size_t e, const char* array) const {
    const auto& t = f.t;
    if (b == e && (keyword(t, b, "$nullframe") || keyword(t, b, "$world") || keyword(t, b, "$robroot"))) {
      Frame fr;
      fr.set = true;
      return fr;
    }
    if (keyword(t, b, array) && punct(t, b + 1, '[') && f.m[b + 1] == e && b + 3 == e && whole(t[b + 2])) {
      return numbered(array, *whole(t[b + 2]));
    }
    if (punct(t, b, '{') && f.m[b] == e) {
      if (const auto T = frame_of(f.value_at(b, e + 1))) {
        Frame fr;
        fr.set = true;
        fr.T = *T;
        return fr;
      }
    }
    Frame fr;
    fr.set = true;
    fr.known = false;
    fr.why = "set to `" + f.text_of(b, e) + "`, computed at run time";
    return fr;
  }

  void read_motions(const KrlFile& f) {
    const auto& t = f.t;
    static const std::set<std::string> moves = {"ptp", "lin", "circ", "sptp", "slin", "scirc"};
    static const std::set<std::string> relative = {"ptp_rel", "lin_rel", "circ_rel", "sptp_rel", "slin_rel", "scirc_rel"};
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (!f.starts(i) || !ident(t, i)) continue;
      const std::size_t end = f.end_of(i);
      const std::string w = ascii_lower(t[i].text);
      if ((w == "$tool" || w == "$base") && punct(t, i + 1, '=') && i + 2 <= end) {
        (w == "$tool" ? tool_ : base_) = frame_rhs(f, i + 2, end, w == "$tool" ? "tool_data" : "base_data");
      } else if (w == "bas" && punct(t, i + 1, '(') && punct(t, i + 2, '#') && ident(t, i + 3) && punct(t, i + 4, ',') &&
                 i + 5 < t.size() && whole(t[i + 5]) && punct(t, i + 6, ')')) {
        const std::string what = ascii_lower(t[i + 3].text);
        const int n = *whole(t[i + 5]);
        if (what == "tool") tool_ = numbered("tool_data", n);
        if (what == "base") base_ = numbered("base_data", n);
      } else if (w == "fdat_act" && punct(t, i + 1, '=') && ident(t, i + 2) && i + 2 == end) {
        fdat(t[i + 2].text, t[i].line);
      } else if (relative.count(w)) {
        gap(f, i, t[i].text, "a relative motion: its target is the arm's position at run time plus an offset");
      } else if (moves.count(w)) {
        motion(f, i, end);
      }
      i = end;
    }
  }

  /// FDAT_ACT = name: the inline form's tool and base (BAS(#PTP_PARAMS) / BAS(#CP_PARAMS) set them).
  void fdat(const std::string& name, int line) {
    const auto it = decl_.find(ascii_lower(name));
    if (it == decl_.end() || it->second.type != "fdat" || !it->second.value.aggregate) {
      tool_ = base_ = Frame{false, Eigen::Isometry3d::Identity(), "", "set by FDAT_ACT = " + name + " (line " + std::to_string(line) +
                                 "), which no file read declares (the controller's $config.dat: --data)", true};
      return;
    }
    const Value& v = it->second.value;
    const Value *tn = v.field("TOOL_NO"), *bn = v.field("BASE_NO"), *ipo = v.field("IPO_FRAME");
    if (ipo && ascii_lower(files_[it->second.file].text_of(ipo->first, ipo->last)) == "#tcp") {
      tool_ = base_ = Frame{false, Eigen::Isometry3d::Identity(), "", "given by " + name + " with IPO_FRAME #TCP (a fixed tool, the part on the flange): pa10cal filters robot-held tools", true};
      return;
    }
    if (tn && tn->number && whole(*tn->number)) tool_ = numbered("tool_data", *whole(*tn->number));
    if (bn && bn->number && whole(*bn->number)) base_ = numbered("base_data", *whole(*bn->number));
  }

  void gap(const KrlFile& f, std::size_t tok, const std::string& command, const std::string& why) {
    prog_.gaps.push_back({f.source, f.t[tok].line, command, why});
  }

  /// PTP / LIN / CIRC / SPTP / SLIN / SCIRC at token i.
  void motion(const KrlFile& f, std::size_t i, std::size_t end) {
    const auto& t = f.t;
    const std::string command = upper(t[i].text);
    const bool circ = command == "CIRC" || command == "SCIRC";
    // The targets: the first term (CIRC: the auxiliary and the end point, apart by a comma); what
    // follows (C_DIS, CA, WITH ...) is the motion's, not the target's. A term is a name, an
    // aggregate, an array element or a call, joined by the geometric operator ':'.
    auto term = [&](std::size_t j) {
      std::size_t e = j;
      for (;;) {
        if (opens(t, e)) e = f.m[e];
        if (e + 1 <= end && (punct(t, e + 1, '[') || punct(t, e + 1, '('))) {
          e = f.m[e + 1];
        } else if (e + 2 <= end && punct(t, e + 1, ':')) {
          e += 2;
        } else {
          return e;
        }
      }
    };
    std::vector<std::pair<std::size_t, std::size_t>> args;
    if (i + 1 <= end && !punct(t, i + 1, ',')) {
      args.emplace_back(i + 1, term(i + 1));
      if (circ && args[0].second + 2 <= end && punct(t, args[0].second + 1, ',')) {
        args.emplace_back(args[0].second + 2, term(args[0].second + 2));
      }
    }
    if (args.empty()) throw FileError(f.origin, t[i].line, command, "no target given");
    if (!tool_.known || !base_.known) {
      gap(f, i, command, !tool_.known ? "its tool is " + tool_.why : "its base is " + base_.why);
      return;
    }
    for (const auto& [ab, ae] : args) target(f, i, command, ab, ae);
  }

  void target(const KrlFile& f, std::size_t call, const std::string& command, std::size_t ab, std::size_t ae) {
    const auto& t = f.t;
    std::string name, type;
    const KrlFile* in = &f;
    Value inline_value;
    const Value* v = nullptr;
    if (punct(t, ab, '{') && f.m[ab] == ae) {
      inline_value = f.value_at(ab, ae + 1);
      v = &inline_value;
      type = inline_value.type;
    } else if (ab == ae && ident(t, ab)) {
      name = t[ab].text;
      const auto it = decl_.find(ascii_lower(name));
      if (it == decl_.end()) {
        gap(f, call, command, "its target `" + name + "` is not declared with a value in the .src or its .dat (computed at run time)");
        return;
      }
      if (assigned_.count(ascii_lower(name))) {
        gap(f, call, command, "its target `" + name + "` is given a value in the .src (computed at run time)");
        return;
      }
      if (prog_.sources[files_[it->second.file].source].reference) {
        gap(f, call, command, "its target `" + name + "` is declared in " + files_[it->second.file].origin +
                                  ", which pa10cal reads but does not rewrite: declare the point in the program's .dat");
        return;
      }
      in = &files_[it->second.file];
      v = &it->second.value;
      type = it->second.type;
    } else {
      gap(f, call, command, "its target `" + f.text_of(ab, ae) + "` is computed at run time; pa10cal rewrites literals only");
      return;
    }
    if (!v->aggregate) {
      gap(f, call, command, "its target `" + (name.empty() ? f.text_of(ab, ae) : name) + "` is not an aggregate");
      return;
    }
    const bool joints = axis_type(type) || (type.empty() && v->field("A1") && !v->field("X"));
    if (!joints && !(pose_type(type) || (type.empty() && v->field("X")))) {
      gap(f, call, command, "its target `" + (name.empty() ? f.text_of(ab, ae) : name) + "` is a " + (type.empty() ? "value" : type) +
                                ", not a point (E6POS, POS, FRAME, E6AXIS, AXIS)");
      return;
    }
    const std::size_t at = in->t[v->first].begin;
    const auto key = std::make_pair(in->source, at);
    if (const auto found = items_.find(key); found != items_.end()) {
      ProgramItem& x = found->second;
      if ((x.tcp.matrix() - tool_.T.matrix()).norm() > 1e-12 || (x.frame.matrix() - base_.T.matrix()).norm() > 1e-12 ||
          x.tool_ref != tool_.ref || x.frame_ref != base_.ref) {
        gap(f, call, command, "its target `" + name + "` (line " + std::to_string(x.line) +
                                  ") is moved to with another tool or base than at its first use; give each use its own point");
      }
      x.used_at = std::min(x.used_at, t[call].begin);
      return;
    }
    ProgramItem x;
    x.source = in->source;
    x.name = name;
    x.command = command;
    x.used_at = t[call].begin;
    x.line = in->t[v->first].line;
    x.begin = at;
    x.end = in->t[v->last].end;
    x.has_tcp = tool_.set && tool_.ref.empty();
    x.tcp = tool_.T;
    x.tool_ref = tool_.ref;
    x.has_frame = base_.set && base_.ref.empty();
    x.frame = base_.T;
    x.frame_ref = base_.ref;
    auto field_of = [&](const std::string& n, const Value& c) { return ProgramField{n, in->t[c.first].begin, in->t[c.last].end}; };
    if (joints) {
      // A1..An: the axes as far as they run without a gap.
      x.kind = ProgramItem::Kind::kJoints;
      x.joint_units = JointUnits::kDeg;
      for (int a = 1; a <= 6; ++a) {
        const Value* c = v->field("A" + std::to_string(a));
        if (!c) break;
        if (!c->number) throw FileError(in->origin, in->t[c->first].line, "A" + std::to_string(a), "not a number");
        x.joints.push_back(*c->number);
        x.fields.push_back(field_of("A" + std::to_string(a), *c));
      }
      if (x.joints.empty()) throw FileError(in->origin, x.line, command, "an axis point without A1");
      external_of(*v, x, field_of);
      for (int a = static_cast<int>(x.joints.size()) + 1; a <= 6; ++a) {
        if (v->field("A" + std::to_string(a))) {
          throw FileError(in->origin, x.line, "A" + std::to_string(x.joints.size() + 1), "missing between the axes given");
        }
      }
    } else {
      std::string missing;
      const auto T = frame_of(*v, &missing);
      if (!T) {
        gap(f, call, command, "its target `" + (name.empty() ? f.text_of(ab, ae) : name) + "` has no number for " + missing +
                                  " (a partial point takes the rest from the arm's position at run time)");
        return;
      }
      x.kind = ProgramItem::Kind::kPose;
      x.pose = *T;
      x.euler = Vector3d(*v->field("A")->number, *v->field("B")->number, *v->field("C")->number) * kDeg;
      for (const char* n : {"X", "Y", "Z", "A", "B", "C"}) x.fields.push_back(field_of(n, *v->field(n)));
      const Value *s = v->field("S"), *tu = v->field("T");
      if (s && tu && s->number && tu->number && whole(*s->number) && whole(*tu->number)) {
        x.config = {*whole(*s->number), *whole(*tu->number)};
        x.fields.push_back(field_of("T", *tu));
      }
      external_of(*v, x, field_of);
    }
    items_.emplace(key, std::move(x));
  }

  /// E1..E6: the external axes as far as they run (deg, mm for a linear axis).
  template <class FieldOf>
  static void external_of(const Value& v, ProgramItem& x, FieldOf field_of) {
    x.joint_units = JointUnits::kDeg;
    for (int e = 1; e <= 6; ++e) {
      const Value* c = v.field("E" + std::to_string(e));
      if (!c || !c->number) break;
      x.external.push_back(*c->number);
      x.external_fields.push_back(field_of("E" + std::to_string(e), *c));
    }
  }

  RobotProgram prog_;
  std::vector<KrlFile> files_;
  std::map<std::string, Decl> decl_;  // by lower-case name
  std::set<std::string> assigned_;
  std::map<std::pair<std::size_t, std::size_t>, ProgramItem> items_;
  Frame tool_{true, Eigen::Isometry3d::Identity(), "", "", false}, base_{true, Eigen::Isometry3d::Identity(), "", "", false};
};

/// Turn: bit n set where robot axis n+1 is negative (q in the chain's order).
int turn_of(const std::vector<double>& q, const AxisMap& m) {
  int t = 0;
  for (std::size_t a = 0; a < m.robot.size() && a < 6; ++a) t |= (q.at(static_cast<std::size_t>(m.robot[a])) < 0 ? 1 : 0) << a;
  return t;
}

/// An E6AXIS's components: A1.. the robot axes, E1..E6 the external axes (0 where not used).
std::string axis_values(const std::vector<double>& q, const AxisMap& m) {
  std::string s;
  for (std::size_t a = 0; a < m.robot.size(); ++a) s += (a ? "," : "") + std::string("A") + std::to_string(a + 1) + " " + axis_degrees(q, m, m.robot[a]);
  for (std::size_t k = 0; k < 6; ++k) s += ",E" + std::to_string(k + 1) + " " + (k < m.external.size() ? axis_degrees(q, m, m.external[k]) : std::string("0.0"));
  return s;
}

class Krl final : public ProgramLanguage {
 public:
  ProgramFormat format() const override { return ProgramFormat::kKrl; }
  std::string_view name() const override { return "KUKA KRL"; }
  std::vector<std::string_view> extensions() const override { return {".src"}; }
  RobotProgram parse(std::vector<ProgramSource> s) const override { return KrlReader(std::move(s)).read(); }
  RobotProgram read(const std::string& path, const std::vector<std::string>& references) const override {
    std::vector<ProgramSource> s = {{path, read_text_file(path, "the program"), false}};
    // The .dat of the same name beside it (KRL: the module's data list), where there is one.
    std::filesystem::path dat(path);
    dat.replace_extension(".dat");
    if (!std::filesystem::exists(dat)) dat.replace_extension(".DAT");
    if (std::filesystem::exists(dat)) s.push_back({dat.string(), read_text_file(dat.string(), "the program's .dat"), false});
    for (const auto& r : references) s.push_back({r, read_text_file(r, "the controller's data"), true});
    return parse(std::move(s));
  }
  int robot_axes() const override { return 6; }
  const char* first_external_axis() const override { return "E1"; }
  std::vector<Replacement> write_pose(const ProgramItem& x, const Eigen::Isometry3d& T, const std::vector<double>& q, const AxisMap& m) const override {
    const Vector3d p = T.translation() * 1e3, abc = krl_abc(T.linear(), x.euler) / kDeg;
    const double v[6] = {p[0], p[1], p[2], abc[0], abc[1], abc[2]};
    static const char* const names[6] = {"X", "Y", "Z", "A", "B", "C"};
    std::vector<Replacement> r = write_six(x, names, v, 4, 5, "KRL");
    // The Turn the corrected joints have, where it differs from the one written (a joint the
    // correction moved across zero): the controller picks its solution by S and T.
    if (const ProgramField* tf = field_named(x, "T"); tf && x.config.size() == 2 && turn_of(q, m) != x.config[1]) {
      r.push_back({tf->begin, tf->end, std::to_string(turn_of(q, m)), x.source});
    }
    // The joints the external axes drive (a seven-joint arm's E1), where the point writes them.
    for (std::size_t k = 0; k < m.external.size() && k < x.external_fields.size(); ++k) {
      r.push_back({x.external_fields[k].begin, x.external_fields[k].end, axis_degrees(q, m, m.external[k]), x.source});
    }
    return r;
  }
  std::vector<Replacement> write_joints(const ProgramItem& x, const std::vector<double>& q, const AxisMap& m) const override {
    std::vector<Replacement> r;
    for (std::size_t a = 0; a < m.robot.size() && a < x.fields.size(); ++a) {
      r.push_back({x.fields[a].begin, x.fields[a].end, axis_degrees(q, m, m.robot[a]), x.source});
    }
    for (std::size_t k = 0; k < m.external.size() && k < x.external_fields.size(); ++k) {
      r.push_back({x.external_fields[k].begin, x.external_fields[k].end, axis_degrees(q, m, m.external[k]), x.source});
    }
    return r;
  }
  /// Turn: a seed joint on the other side of zero than T says starts mirrored.
  void seed_configuration(const ProgramItem& x, const AxisMap& m, std::vector<double>& seed) const override {
    if (x.config.size() != 2 || seed.size() != m.prismatic.size()) return;
    for (std::size_t a = 0; a < m.robot.size() && a < 6; ++a) {
      double& s = seed[static_cast<std::size_t>(m.robot[a])];
      const bool negative = (x.config[1] >> a) & 1;
      if ((s < 0) != negative) s = s == 0 ? (negative ? -1e-3 : 1e-3) : -s;
    }
  }
  std::vector<ProgramSource> plan(const std::vector<PlannedStop>& stops, const PlanOptions& o, const std::string& stem) const override {
    // The controller requires a module's file name to be its DEF's and DEFDAT's name.
    const std::string name = std::filesystem::path(stem).filename().string();
    const bool valid = !name.empty() && name.size() <= 24 && !std::isdigit(static_cast<unsigned char>(name[0])) &&
                       std::all_of(name.begin(), name.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
    if (!valid) {
      throw Error(stem + ".src: a KRL module's file name is its DEF's name: letters, digits and _ (up to 24, not starting with a "
                         "digit); name the output so");
    }
    std::string src = "&ACCESS RVP\n&REL 1\nDEF " + name + "( )\n"
                      "; A measuring campaign of " + std::to_string(stops.size()) + " stops written by pa10cal plan (docs/campaign.md,\n"
                      "; \"Your own controller\"). At each stop the arm stands still for the dwell while the tracker\n"
                      "; measures the reflector; the stop's name is in the comment above its PTP and in its point's name.\n"
                      "  BAS(#INITMOV, 0)\n"
                      "  BAS(#VEL_PTP, " + std::to_string(std::max(1, static_cast<int>(std::lround(100 * o.speed_fraction)))) + ")\n"
                      "  BAS(#ACC_PTP, " + std::to_string(std::max(1, static_cast<int>(std::lround(100 * o.speed_fraction)))) + ")\n";
    std::string dat = "&ACCESS RVP\n&REL 1\nDEFDAT " + name + "\n";
    const AxisMap m = axes(plan_arm(stops, o));
    if (!m.external.empty()) src += "; the arm's joints driven as external axes: " + m.describe(first_external_axis()) + "\n";
    for (std::size_t i = 0; i < stops.size(); ++i) {
      const std::string p = "XS" + std::to_string(i + 1);
      src += "  ; stop " + stops[i].name + "\n  PTP " + p + "\n  WAIT SEC " + fixed(o.dwell_s, 3) + "\n";
      dat += "  DECL E6AXIS " + p + "={" + axis_values(stops[i].q_rad, m) + "}\n";
    }
    return {{stem + ".src", src + "END\n"}, {stem + ".dat", dat + "ENDDAT\n"}};
  }
};

}  // namespace

const ProgramLanguage& krl_language() {
  static const Krl l;
  return l;
}

RobotProgram parse_krl(const std::string& src, const std::string& src_origin, const std::string& dat, const std::string& dat_origin,
                       const std::string& config, const std::string& config_origin) {
  std::vector<ProgramSource> s = {{src_origin, src, false}};
  if (!dat.empty()) s.push_back({dat_origin, dat, false});
  if (!config.empty()) s.push_back({config_origin, config, true});
  return KrlReader(std::move(s)).read();
}

Eigen::Matrix3d krl_rotation(const Vector3d& abc) {
  return (Eigen::AngleAxisd(abc[0], Vector3d::UnitZ()) * Eigen::AngleAxisd(abc[1], Vector3d::UnitY()) *
          Eigen::AngleAxisd(abc[2], Vector3d::UnitX()))
      .toRotationMatrix();
}

Vector3d krl_abc(const Eigen::Matrix3d& R, const Vector3d& near) {
  const double b = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
  Vector3d first(std::atan2(R(1, 0), R(0, 0)), b, std::atan2(R(2, 1), R(2, 2)));
  if (std::hypot(R(0, 0), R(1, 0)) < 1e-9) {  // B = +-90 deg: only A - C (B > 0) or A + C is fixed; keep A
    first[0] = near[0];
    const Eigen::Matrix3d rest = (Eigen::AngleAxisd(first[0], Vector3d::UnitZ()) * Eigen::AngleAxisd(b, Vector3d::UnitY())).toRotationMatrix().transpose() * R;
    first[2] = std::atan2(rest(2, 1), rest(1, 1));
  }
  const Vector3d second(first[0] + std::numbers::pi, std::numbers::pi - first[1], first[2] + std::numbers::pi);
  auto wrapped = [&](Vector3d v) {
    for (int k = 0; k < 3; ++k) v[k] = near[k] + std::remainder(v[k] - near[k], 2 * std::numbers::pi);
    return v;
  };
  const Vector3d a = wrapped(first), c = wrapped(second);
  return (a - near).norm() <= (c - near).norm() ? a : c;
}

}  // namespace pa10::io
