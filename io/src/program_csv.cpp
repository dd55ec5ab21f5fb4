// A program as a CSV of poses or joints (robot_program.hpp): read for its targets, written back
// cell by cell, and the campaign's stops written as one (the controller log `import` reads).
#include "program_text.hpp"

#include "pa10/compensator/errors.hpp"
#include "pa10/compensator/rotation.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>

namespace pa10::io {

using namespace program_text;

namespace {

struct Cell {
  std::string text;  // without quotes and surrounding blanks
  std::size_t begin = 0, end = 0;  // the bytes the writer replaces (inside quotes, blanks outside)
};

/// The cells of the line [b, e) split at commas (a cell in double quotes keeps its commas).
std::vector<Cell> cells_of(const std::string& s, std::size_t b, std::size_t e) {
  std::vector<Cell> c;
  std::size_t i = b;
  while (true) {
    std::size_t cb = i;
    bool quoted = false;
    while (i < e && (quoted || s[i] != ',')) {
      if (s[i] == '"') quoted = !quoted;
      ++i;
    }
    std::size_t x = cb, y = i;
    while (x < y && (s[x] == ' ' || s[x] == '\t')) ++x;
    while (y > x && (s[y - 1] == ' ' || s[y - 1] == '\t' || s[y - 1] == '\r')) --y;
    if (y - x >= 2 && s[x] == '"' && s[y - 1] == '"') {
      ++x;
      --y;
    }
    c.push_back({s.substr(x, y - x), x, y});
    if (i >= e) return c;
    ++i;  // the comma
  }
}

std::optional<double> number(const std::string& s) {
  if (s.empty()) return std::nullopt;
  char* endp = nullptr;
  const double x = std::strtod(s.c_str(), &endp);
  if (endp != s.c_str() + s.size() || !std::isfinite(x)) return std::nullopt;
  return x;
}

/// The columns a program CSV names, found in its header.
struct Columns {
  int xyz[3] = {-1, -1, -1};
  double length = 1;  // m per unit of x, y, z
  int quat[4] = {-1, -1, -1, -1};
  int rv[3] = {-1, -1, -1};
  std::vector<int> q;
  JointUnits units = JointUnits::kRad;
  int name = -1;
  std::vector<std::string> names;  // the header, lower case
  bool pose() const { return xyz[0] >= 0; }
};

Columns columns_of(const std::vector<Cell>& h, const std::string& origin, int line) {
  Columns c;
  std::map<std::string, int> at;
  for (std::size_t k = 0; k < h.size(); ++k) {
    const std::string n = ascii_lower(h[k].text);
    if (at.count(n)) throw FileError(origin, line, h[k].text, "a column named twice");
    at[n] = static_cast<int>(k);
    c.names.push_back(n);
  }
  auto col = [&](const std::string& n) { return at.count(n) ? at[n] : -1; };
  const char* axes[3] = {"x", "y", "z"};
  for (const auto& [unit, m] : {std::pair<const char*, double>{"_m", 1.0}, {"_mm", 1e-3}}) {
    if (col(std::string("x") + unit) < 0) continue;
    c.length = m;
    for (int k = 0; k < 3; ++k) {
      c.xyz[k] = col(axes[k] + std::string(unit));
      if (c.xyz[k] < 0) throw FileError(origin, line, axes[k] + std::string(unit), "missing: x" + std::string(unit) + " is given");
    }
  }
  const char* qn[4] = {"qw", "qx", "qy", "qz"};
  const char* rn[3] = {"rx_rad", "ry_rad", "rz_rad"};
  for (int k = 0; k < 4; ++k) c.quat[k] = col(qn[k]);
  for (int k = 0; k < 3; ++k) c.rv[k] = col(rn[k]);
  const bool any_q = c.quat[0] >= 0 || c.quat[1] >= 0 || c.quat[2] >= 0 || c.quat[3] >= 0;
  const bool any_rv = c.rv[0] >= 0 || c.rv[1] >= 0 || c.rv[2] >= 0;
  if (any_q && std::count(c.quat, c.quat + 4, -1) > 0) throw FileError(origin, line, "qw,qx,qy,qz", "a quaternion needs all four columns");
  if (any_rv && std::count(c.rv, c.rv + 3, -1) > 0) throw FileError(origin, line, "rx_rad,ry_rad,rz_rad", "a rotation vector needs all three columns");
  if (any_q && any_rv) throw FileError(origin, line, "qw", "an orientation as a quaternion and as a rotation vector: give one");
  if (c.pose() && !any_q && !any_rv) {
    throw FileError(origin, line, "x", "a pose needs its orientation: qw,qx,qy,qz or rx_rad,ry_rad,rz_rad");
  }
  if (!c.pose() && (any_q || any_rv)) throw FileError(origin, line, "x_m", "an orientation without a position (x_m or x_mm, y, z)");
  for (const auto& [suffix, units] : {std::pair{"_rad", JointUnits::kRad}, std::pair{"_deg", JointUnits::kDeg}}) {
    if (col("q1" + std::string(suffix)) < 0) continue;
    c.units = units;
    for (int j = 1; col("q" + std::to_string(j) + suffix) >= 0; ++j) c.q.push_back(col("q" + std::to_string(j) + suffix));
  }
  if (!c.pose() && c.q.empty()) {
    throw FileError(origin, line, "x_m", "a program CSV has pose columns (x_m|x_mm, y, z and qw,qx,qy,qz or rx_rad,ry_rad,rz_rad) or "
                                         "joint columns (q1_rad.. or q1_deg..)");
  }
  for (const char* n : {"name", "point", "target", "label"}) {
    if (c.name < 0) c.name = col(n);
  }
  return c;
}

RobotProgram parse_csv_text(const std::string& text, const std::string& origin) {
  RobotProgram prog;
  prog.format = ProgramFormat::kCsv;
  prog.sources.push_back({origin, text, false});
  std::optional<Columns> cols;
  std::size_t width = 0;
  int line = 0;
  for (std::size_t b = 0; b < text.size();) {
    std::size_t e = text.find('\n', b);
    if (e == std::string::npos) e = text.size();
    ++line;
    const std::size_t first = text.find_first_not_of(" \t\r", b);
    const bool blank = first == std::string::npos || first >= e;
    if (!blank && text[first] != '#') {
      const auto c = cells_of(text, b, e);
      if (!cols) {
        cols = columns_of(c, origin, line);
        width = c.size();
      } else {
        if (c.size() != width) {
          throw FileError(origin, line, "", std::to_string(c.size()) + " cells; the header has " + std::to_string(width));
        }
        ProgramItem x;
        x.line = line;
        x.begin = b;
        x.end = e;
        x.used_at = b;
        x.command = "row";
        if (cols->name >= 0) x.name = c[static_cast<std::size_t>(cols->name)].text;
        auto value = [&](int k) {
          const auto& cell = c[static_cast<std::size_t>(k)];
          const auto v = number(cell.text);
          if (!v) throw FileError(origin, line, cols->names[static_cast<std::size_t>(k)], "not a number: `" + cell.text + "`");
          return *v;
        };
        // Each value the writer rewrites, by its column's name.
        auto add_field = [&](int k) {
          x.fields.push_back({cols->names[static_cast<std::size_t>(k)], c[static_cast<std::size_t>(k)].begin, c[static_cast<std::size_t>(k)].end});
        };
        std::vector<double> q;
        for (const int k : cols->q) {
          q.push_back(value(k));
          add_field(k);
        }
        if (cols->pose()) {
          x.kind = ProgramItem::Kind::kPose;
          x.pose.translation() = Vector3d(value(cols->xyz[0]), value(cols->xyz[1]), value(cols->xyz[2])) * cols->length;
          for (const int k : cols->xyz) add_field(k);
          if (cols->quat[0] >= 0) {
            x.quaternion = Eigen::Quaterniond(value(cols->quat[0]), value(cols->quat[1]), value(cols->quat[2]), value(cols->quat[3]));
            if (std::abs(x.quaternion.norm() - 1) > 1e-3) {
              throw FileError(origin, line, "qw", "not a unit quaternion: norm " + std::to_string(x.quaternion.norm()));
            }
            x.pose.linear() = x.quaternion.normalized().toRotationMatrix();
            for (const int k : cols->quat) add_field(k);
          } else {
            x.rotation_vector = Vector3d(value(cols->rv[0]), value(cols->rv[1]), value(cols->rv[2]));
            x.pose.linear() = rotation_exp(x.rotation_vector);
            for (const int k : cols->rv) add_field(k);
          }
          x.joint_units = cols->units;
          x.joints = q;  // the configuration, as written
        } else {
          x.kind = ProgramItem::Kind::kJoints;
          x.joints = q;
          x.joint_units = cols->units;
        }
        prog.items.push_back(std::move(x));
      }
    }
    b = e + 1;
  }
  if (!cols) throw FileError(origin, 0, "", "no header row");
  return prog;
}

class Csv final : public ProgramLanguage {
 public:
  ProgramFormat format() const override { return ProgramFormat::kCsv; }
  std::string_view name() const override { return "CSV"; }
  std::vector<std::string_view> extensions() const override { return {".csv"}; }
  RobotProgram parse(std::vector<ProgramSource> s) const override { return parse_csv_text(s.at(0).text, s.at(0).path); }
  std::vector<Replacement> write_pose(const ProgramItem& x, const Eigen::Isometry3d& T, const std::vector<double>& q, const AxisMap& m) const override {
    Eigen::Quaterniond qq(T.linear());
    qq.normalize();
    if (qq.coeffs().dot(x.quaternion.coeffs()) < 0) qq.coeffs() = -qq.coeffs();
    const Vector3d w = rotation_vector_near(T.linear(), x.rotation_vector);
    std::vector<Replacement> r;
    for (const auto& f : x.fields) {
      const std::string& n = f.name;
      std::string v;
      if (n == "x_m" || n == "y_m" || n == "z_m") v = fixed(T.translation()[n[0] - 'x'], 7);
      if (n == "x_mm" || n == "y_mm" || n == "z_mm") v = fixed(T.translation()[n[0] - 'x'] * 1e3, 4);
      if (n == "qw") v = fixed(qq.w(), 9);
      if (n == "qx" || n == "qy" || n == "qz") v = fixed(qq.coeffs()[n[1] - 'x'], 9);
      if (n == "rx_rad" || n == "ry_rad" || n == "rz_rad") v = fixed(w[n[1] - 'x'], 7);
      if (n[0] == 'q' && std::isdigit(static_cast<unsigned char>(n[1]))) {
        // The configuration columns become the command the controller reaches the pose with.
        const std::size_t j = static_cast<std::size_t>(std::stoi(n.substr(1)) - 1);
        if (j < q.size()) v = joint_cell(q[j], x.joint_units, j < m.prismatic.size() && m.prismatic[j]);
      }
      if (!v.empty()) r.push_back({f.begin, f.end, v, x.source});
    }
    return r;
  }
  std::vector<Replacement> write_joints(const ProgramItem& x, const std::vector<double>& q, const AxisMap& m) const override {
    std::vector<Replacement> r;
    for (std::size_t j = 0; j < q.size() && j < x.fields.size(); ++j) {
      r.push_back({x.fields[j].begin, x.fields[j].end, joint_cell(q[j], x.joint_units, j < m.prismatic.size() && m.prismatic[j]), x.source});
    }
    return r;
  }
  std::vector<ProgramSource> plan(const std::vector<PlannedStop>& stops, const PlanOptions& o, const std::string& stem) const override {
    const std::size_t n = stops.empty() ? 0 : stops.front().q_rad.size();
    std::string s = "# " + o.name + ": a measuring campaign of " + std::to_string(stops.size()) +
                    " stops written by pa10cal plan; drive the arm to each, still for " + fixed(o.dwell_s, 3) +
                    " s while the tracker measures; pa10cal import reads this file as the controller log\nname";
    for (std::size_t j = 0; j < n; ++j) s += ",q" + std::to_string(j + 1) + "_rad";
    s += "\n";
    for (const auto& st : stops) {
      s += st.name;
      for (double v : st.q_rad) s += "," + fixed(v, 9);
      s += "\n";
    }
    return {{stem + ".csv", s}};
  }

 private:
  static std::string joint_cell(double q, JointUnits u, bool prismatic) {
    return fixed(joint_written(q, u, prismatic), u == JointUnits::kRad ? 9 : 6);
  }
};

}  // namespace

const ProgramLanguage& csv_language() {
  static const Csv l;
  return l;
}

RobotProgram parse_program_csv(const std::string& text, const std::string& origin) { return parse_csv_text(text, origin); }

}  // namespace pa10::io
