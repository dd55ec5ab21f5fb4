#include "pa10/io/import.hpp"

#include "pa10/compensator/errors.hpp"
#include "pa10/io/text_file.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <map>
#include <numbers>
#include <sstream>

namespace pa10::io {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}
/// A column name without case, spaces, underscores and a unit in brackets: "X [mm]" -> "x".
std::string key(const std::string& name) {
  std::string s = ascii_lower(trim(name));
  const auto br = s.find_first_of("[(");
  if (br != std::string::npos) s = s.substr(0, br);
  std::string out;
  for (char c : s) {
    if (c != ' ' && c != '_' && c != '-') out += c;
  }
  return out;
}
bool number(const std::string& s, double& v) {
  const std::string t = trim(s);
  if (t.empty()) return false;
  const char* b = t.data();
  const char* e = t.data() + t.size();
  if (*b == '+') ++b;  // from_chars takes no leading '+'
  const auto [ptr, ec] = std::from_chars(b, e, v);
  return ec == std::errc() && ptr == e && std::isfinite(v);
}
/// Fields of one line: `sep` a comma, semicolon or tab; 0 splits on runs of spaces and tabs. A
/// field in double quotes keeps its separators (a name with spaces).
std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> f;
  std::string cur;
  bool quoted = false, any = false;
  for (char c : line) {
    if (c == '"') {
      quoted = !quoted;
      any = true;
      continue;
    }
    const bool is_sep = !quoted && (sep ? c == sep : (c == ' ' || c == '\t'));
    if (is_sep) {
      if (sep || any || !cur.empty()) f.push_back(trim(cur));
      cur.clear();
      any = false;
    } else {
      cur += c;
    }
  }
  if (sep || any || !trim(cur).empty()) f.push_back(trim(cur));
  return f;
}
char separator_of(const std::string& line) {
  for (char c : {',', ';', '\t'}) {
    if (line.find(c) != std::string::npos) return c;
  }
  return 0;
}

}  // namespace

std::vector<Stop> parse_controller_log(const CsvTable& t, const RobotDescription& robot, const ControllerLogOptions& o) {
  const int joints = robot.joint_count();
  std::vector<std::string> names = o.joint_columns.empty() ? joint_columns(joints) : o.joint_columns;
  if (static_cast<int>(names.size()) != joints) {
    throw FileError(t.origin, 0, "--joint-columns",
                    std::to_string(names.size()) + " columns named for the arm's " + std::to_string(joints) + " joints (q1 first)");
  }
  std::vector<int> col;
  for (const auto& n : names) {
    if (!t.has_column(n)) {
      std::string have;
      for (const auto& c : t.columns) have += (have.empty() ? "" : ", ") + c;
      throw FileError(t.origin, 1, n, "no such column (the log has: " + have + "; name the joints with --joint-columns)");
    }
    col.push_back(t.column(n));
  }
  int name_col = -1;
  if (!o.name_column.empty()) {
    name_col = t.column(o.name_column);
  } else {
    for (const char* n : {"name", "point", "point_name", "stop", "target", "label", "id"}) {
      for (std::size_t c = 0; c < t.columns.size() && name_col < 0; ++c) {
        if (key(t.columns[c]) == key(n)) name_col = static_cast<int>(c);
      }
    }
  }
  if (t.size() == 0) throw FileError(t.origin, 0, "", "no stops (a header and no rows)");
  std::vector<Stop> out;
  std::map<std::string, int> seen;
  for (std::size_t r = 0; r < t.size(); ++r) {
    Stop s;
    s.line = t.lines[r];
    s.q_rad = JointVector::Zero(joints);
    for (int j = 0; j < joints; ++j) {
      const double v = t.number(r, col[static_cast<std::size_t>(j)]);
      const bool prismatic = robot.joints[static_cast<std::size_t>(j)].type == JointType::kPrismatic;
      s.q_rad[j] = joint_si(v, o.units, prismatic);
    }
    if (name_col >= 0) {
      s.name = trim(t.cells[r][static_cast<std::size_t>(name_col)]);
      if (s.name.empty()) throw FileError(t.origin, s.line, t.columns[static_cast<std::size_t>(name_col)], "empty stop name");
      if (const auto [it, fresh] = seen.emplace(s.name, s.line); !fresh) {
        throw FileError(t.origin, s.line, t.columns[static_cast<std::size_t>(name_col)],
                        "stop '" + s.name + "' again (first on line " + std::to_string(it->second) + ")");
      }
    }
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<Stop> read_controller_log(const std::string& path, const RobotDescription& robot, const ControllerLogOptions& o) {
  return parse_controller_log(read_csv(path), robot, o);
}

std::vector<TrackerPoint> parse_tracker_export(const std::string& text, const std::string& origin, const TrackerExportOptions& o) {
  if (!(o.unit_m > 0) || !std::isfinite(o.unit_m)) throw FileError(origin, 0, "--point-units", "the unit must be a positive length");
  std::istringstream in(text);
  std::string line;
  int n = 0;
  char sep = 0;
  bool first = true, header = false;
  int c_name = -1, c_x = -1, c_y = -1, c_z = -1, c_ux = -1, c_uy = -1, c_uz = -1, c_u = -1;
  std::size_t header_fields = 0;
  std::vector<TrackerPoint> out;
  while (std::getline(in, line)) {
    ++n;
    const std::string t = trim(line);
    if (t.empty() || t.rfind("//", 0) == 0 || t[0] == '#') continue;
    if (first) {
      sep = separator_of(t);
      const auto f = split(t, sep);
      double v = 0;
      header = std::none_of(f.begin(), f.end(), [&](const std::string& s) { return number(s, v); });
      first = false;
      if (header) {
        header_fields = f.size();
        for (std::size_t i = 0; i < f.size(); ++i) {
          const std::string k = key(f[i]);
          const int c = static_cast<int>(i);
          if (k == "x" || k == "xmm" || k == "xm") c_x = c;
          else if (k == "y" || k == "ymm" || k == "ym") c_y = c;
          else if (k == "z" || k == "zmm" || k == "zm") c_z = c;
          else if (k == "ux" || k == "uxmm" || k == "sigmax") c_ux = c;
          else if (k == "uy" || k == "uymm" || k == "sigmay") c_uy = c;
          else if (k == "uz" || k == "uzmm" || k == "sigmaz") c_uz = c;
          else if (k == "u" || k == "umm" || k == "uncertainty" || k == "sigma") c_u = c;
          else if (c_name < 0 && (k == "name" || k == "point" || k == "pointname" || k == "target" || k == "id" || k == "label")) c_name = c;
        }
        if (c_x < 0 || c_y < 0 || c_z < 0) {
          throw FileError(origin, n, "", "a header without X, Y and Z columns (found: " + t + ")");
        }
        const int per_axis = (c_ux >= 0) + (c_uy >= 0) + (c_uz >= 0);
        if (per_axis != 0 && per_axis != 3) {
          throw FileError(origin, n, "", "uncertainty columns ux, uy, uz: give all three or none");
        }
        continue;
      }
    }
    const auto f = split(t, sep);
    TrackerPoint p;
    p.line = n;
    const auto coordinate = [&](int c, const char* what) {
      double v = 0;
      if (c >= static_cast<int>(f.size())) throw FileError(origin, n, what, "missing (the line has " + std::to_string(f.size()) + " fields)");
      if (!number(f[static_cast<std::size_t>(c)], v)) throw FileError(origin, n, what, "not a number: '" + f[static_cast<std::size_t>(c)] + "'");
      return v;
    };
    if (header) {
      if (f.size() > header_fields) throw FileError(origin, n, "", std::to_string(f.size()) + " fields under a header of " + std::to_string(header_fields));
      p.p_m = Vector3d(coordinate(c_x, "X"), coordinate(c_y, "Y"), coordinate(c_z, "Z")) * o.unit_m;
      if (c_name >= 0 && c_name < static_cast<int>(f.size())) p.name = f[static_cast<std::size_t>(c_name)];
      if (c_ux >= 0) {
        p.sigma_m = Vector3d(coordinate(c_ux, "ux"), coordinate(c_uy, "uy"), coordinate(c_uz, "uz")) * o.unit_m;
      } else if (c_u >= 0) {
        p.sigma_m = Vector3d::Constant(coordinate(c_u, "u") / std::sqrt(3.0)) * o.unit_m;
      }
      if ((p.sigma_m.array() < 0).any()) throw FileError(origin, n, "u", "a negative uncertainty");
    } else {
      // The name's parts, then X, Y, Z: the first field that starts three numbers in a row, after
      // at least one name field unless the line is numbers only.
      std::vector<bool> num(f.size());
      double v = 0;
      for (std::size_t i = 0; i < f.size(); ++i) num[i] = number(f[i], v);
      const bool all = std::all_of(num.begin(), num.end(), [](bool b) { return b; });
      std::size_t at = f.size();
      if (all) {
        if (f.size() == 3) at = 0;
        else if (f.size() >= 4) at = 1;
      } else {
        for (std::size_t i = 1; i + 2 < f.size(); ++i) {
          if (num[i] && num[i + 1] && num[i + 2] && !num[i - 1]) {
            at = i;
            break;
          }
        }
      }
      if (at + 3 > f.size()) {
        throw FileError(origin, n, "", "expected a point name and X, Y, Z (got: " + t + ")");
      }
      for (std::size_t i = 0; i < at; ++i) p.name += (i ? "::" : "") + f[i];
      p.p_m = Vector3d(coordinate(static_cast<int>(at), "X"), coordinate(static_cast<int>(at + 1), "Y"),
                       coordinate(static_cast<int>(at + 2), "Z")) *
              o.unit_m;
    }
    out.push_back(std::move(p));
  }
  if (out.empty()) throw FileError(origin, 0, "", "no points");
  return out;
}

std::vector<TrackerPoint> read_tracker_export(const std::string& path, const TrackerExportOptions& o) {
  return parse_tracker_export(read_text_file(path, "the tracker export"), path, o);
}

namespace {
/// A point's name matches a stop's: equal, or ends with "::stop".
bool names_match(const std::string& point, const std::string& stop) {
  if (point == stop) return true;
  return point.size() > stop.size() + 2 && point.compare(point.size() - stop.size(), stop.size(), stop) == 0 &&
         point.compare(point.size() - stop.size() - 2, 2, "::") == 0;
}
Measurement measurement_of(const Stop& s, const TrackerPoint& p, int pose) {
  Measurement m;
  m.q_rad = s.q_rad;
  m.p_tracker_m = p.p_m;
  m.sigma_m = p.sigma_m;
  m.line = s.line;
  m.pose_id = pose;
  return m;
}
}  // namespace

ImportResult match_stops(const std::vector<Stop>& stops, const std::vector<TrackerPoint>& points, MatchBy by,
                         const std::string& stops_origin, const std::string& points_origin) {
  ImportResult r;
  const bool named = !stops.empty() && !points.empty() && !stops.front().name.empty() &&
                     std::all_of(points.begin(), points.end(), [](const TrackerPoint& p) { return !p.name.empty(); });
  if (by == MatchBy::kAuto) {
    bool some = false;
    for (const auto& s : stops) {
      for (const auto& p : points) some = some || (named && names_match(p.name, s.name));
      if (some) break;
    }
    by = some ? MatchBy::kName : MatchBy::kOrder;
  }
  r.matched_by = by;
  if (by == MatchBy::kOrder) {
    if (stops.size() != points.size()) {
      throw FileError(points_origin, 0, "",
                      std::to_string(points.size()) + " points for the " + std::to_string(stops.size()) + " stops of " + stops_origin +
                          ": matching by order needs one point per stop (name them to match by name)");
    }
    for (std::size_t i = 0; i < stops.size(); ++i) r.measurements.push_back(measurement_of(stops[i], points[i], static_cast<int>(i)));
    return r;
  }
  if (stops.empty() || stops.front().name.empty()) throw FileError(stops_origin, 0, "", "matching by name: the log has no name column");
  std::vector<bool> used(points.size(), false);
  for (std::size_t i = 0; i < stops.size(); ++i) {
    int found = -1;
    for (std::size_t k = 0; k < points.size(); ++k) {
      if (!names_match(points[k].name, stops[i].name)) continue;
      if (found >= 0) {
        throw FileError(points_origin, points[k].line, points[k].name,
                        "a second point for stop '" + stops[i].name + "' (the first on line " +
                            std::to_string(points[static_cast<std::size_t>(found)].line) + ")");
      }
      found = static_cast<int>(k);
    }
    if (found < 0) {
      r.unmatched_stops.push_back(stops[i]);
      continue;
    }
    used[static_cast<std::size_t>(found)] = true;
    r.measurements.push_back(measurement_of(stops[i], points[static_cast<std::size_t>(found)], static_cast<int>(i)));
  }
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (!used[k]) r.unmatched_points.push_back(points[k]);
  }
  return r;
}

}  // namespace pa10::io
