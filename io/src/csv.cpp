#include <algorithm>
#include "pa10/io/csv.hpp"

#include "pa10/compensator/errors.hpp"

#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <set>

namespace pa10::io {
namespace {

std::string trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
  return std::string(s.substr(b, e - b));
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t pos = line.find(',', start);
    out.push_back(trim(std::string_view(line).substr(start, pos == std::string::npos ? std::string::npos : pos - start)));
    if (pos == std::string::npos) break;
    start = pos + 1;
  }
  return out;
}

}  // namespace

int CsvTable::column(std::string_view name) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == name) return static_cast<int>(i);
  }
  throw FileError(origin, 1, std::string(name), "required column missing from the header");
}

bool CsvTable::has_column(std::string_view name) const {
  for (const auto& c : columns) {
    if (c == name) return true;
  }
  return false;
}

double CsvTable::number(std::size_t row, int col) const {
  const std::string& s = cells[row][col];
  double v = 0.0;
  const char* b = s.data();
  const char* e = s.data() + s.size();
  const auto [ptr, ec] = std::from_chars(b, e, v);
  if (s.empty() || ec != std::errc() || ptr != e) {
    throw FileError(origin, lines[row], columns[col], "not a number: '" + s + "'");
  }
  if (!std::isfinite(v)) throw FileError(origin, lines[row], columns[col], "not finite: '" + s + "'");
  return v;
}

CsvTable parse_csv(std::istream& in, const std::string& origin) {
  CsvTable t;
  t.origin = origin;
  std::string line;
  int lineno = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string s = trim(line);
    if (s.empty() || s[0] == '#') continue;
    auto fields = split(s);
    if (!header) {
      std::set<std::string> seen;
      for (const auto& f : fields) {
        if (f.empty()) throw FileError(origin, lineno, "", "empty column name in the header");
        if (!seen.insert(f).second) throw FileError(origin, lineno, f, "duplicate column in the header");
      }
      t.columns = std::move(fields);
      header = true;
      continue;
    }
    if (fields.size() != t.columns.size()) {
      throw FileError(origin, lineno, "",
                      "row has " + std::to_string(fields.size()) + " fields, the header has " +
                          std::to_string(t.columns.size()));
    }
    t.cells.push_back(std::move(fields));
    t.lines.push_back(lineno);
  }
  if (!header) throw FileError(origin, lineno, "", "no header row (a CSV file needs column names)");
  return t;
}

CsvTable read_csv(const std::string& path) {
  if (path == "-") return parse_csv(std::cin, "<stdin>");
  std::ifstream in(path);
  if (!in) throw FileError(path, 0, "", std::string("cannot open: ") + std::strerror(errno));
  return parse_csv(in, path);
}

std::vector<std::string> joint_columns(int joints) {
  std::vector<std::string> c;
  for (int j = 1; j <= joints; ++j) c.push_back("q" + std::to_string(j) + "_rad");
  return c;
}

std::vector<std::string> position_columns() { return {"x_mm", "y_mm", "z_mm"}; }

namespace {
/// A joint column beyond the arm's `n` joints: the file is for another arm (`arm` names ours).
void refuse_joint_beyond(const CsvTable& t, int n, const std::string& arm) {
  for (const std::string& c : t.columns) {
    if (c.size() > 5 && c[0] == 'q' && c.compare(c.size() - 4, 4, "_rad") == 0) {
      const std::string num = c.substr(1, c.size() - 5);
      // (A long digit string is beyond any arm: no std::stoi on it, it would overflow.)
      if (num.find_first_not_of("0123456789") == std::string::npos && (num.size() > 2 || std::stoi(num) > n)) {
        throw FileError(t.origin, 1, c, "joint column beyond the " + std::to_string(n) + " joints of " + arm + ": is this file for another arm?");
      }
    }
  }
}
}  // namespace

std::vector<JointVector> joints_from(const CsvTable& t, int joints) {
  refuse_joint_beyond(t, joints, "this arm");
  std::vector<int> idx;
  for (const auto& c : joint_columns(joints)) idx.push_back(t.column(c));
  std::vector<JointVector> out(t.size(), JointVector::Zero(joints));
  for (std::size_t r = 0; r < t.size(); ++r) {
    for (int j = 0; j < joints; ++j) out[r][j] = t.number(r, idx[static_cast<std::size_t>(j)]);
  }
  return out;
}

std::vector<JointVector> joints_from(const CsvTable& t, const RobotDescription& robot) {
  const int n = robot.joint_count();
  refuse_joint_beyond(t, n, robot.name);
  std::vector<int> idx;
  const auto names = joint_columns(n);
  for (int j = 0; j < n; ++j) {
    const JointDescription& jd = robot.joints[static_cast<std::size_t>(j)];
    const bool have = std::find(t.columns.begin(), t.columns.end(), names[static_cast<std::size_t>(j)]) != t.columns.end();
    idx.push_back(jd.locked && !have ? -1 : t.column(names[static_cast<std::size_t>(j)]));
  }
  std::vector<JointVector> out(t.size(), JointVector::Zero(n));
  for (std::size_t r = 0; r < t.size(); ++r) {
    for (int j = 0; j < n; ++j) {
      const JointDescription& jd = robot.joints[static_cast<std::size_t>(j)];
      if (idx[static_cast<std::size_t>(j)] < 0) {
        out[r][j] = jd.locked_value;
        continue;
      }
      out[r][j] = t.number(r, idx[static_cast<std::size_t>(j)]);
      if (jd.locked && std::abs(out[r][j] - jd.locked_value) > kLockedTolerance) {
        throw FileError(t.origin, t.lines[r], names[static_cast<std::size_t>(j)],
                        "joint " + std::to_string(j + 1) + " is locked at " + std::to_string(jd.locked_value) +
                            " but reads " + std::to_string(out[r][j]) + " (more than " + std::to_string(kLockedTolerance) +
                            " away): the axis moved during the campaign");
      }
    }
  }
  return out;
}

std::vector<Vector3d> positions_from(const CsvTable& t) {
  std::vector<int> idx;
  for (const auto& c : position_columns()) idx.push_back(t.column(c));
  std::vector<Vector3d> out(t.size());
  for (std::size_t r = 0; r < t.size(); ++r) {
    for (int k = 0; k < 3; ++k) out[r][k] = t.number(r, idx[k]) * 1e-3;
  }
  return out;
}

std::vector<std::string> optional_measurement_columns() {
  return {"smr", "qw", "qx", "qy", "qz", "u_mm", "ux_mm", "uy_mm", "uz_mm", "urot_mrad", "pose_id", "t_s", "drift_check", "session"};
}

namespace {
/// The index of a column if the table has it, else -1.
int optional_column(const CsvTable& t, std::string_view name) { return t.has_column(name) ? t.column(name) : -1; }

/// A group of columns that come together (qw..qz, ux..uz): all of them or none.
std::vector<int> column_group(const CsvTable& t, const std::vector<std::string>& names) {
  std::vector<int> idx;
  std::string have, missing;
  for (const auto& n : names) {
    idx.push_back(optional_column(t, n));
    std::string& list = idx.back() >= 0 ? have : missing;
    list += (list.empty() ? "" : ",") + n;
  }
  if (!have.empty() && !missing.empty()) {
    throw FileError(t.origin, 1, missing, "the header has " + have + " but not " + missing + ": these columns come together");
  }
  if (missing.empty()) return idx;
  return {};
}

double non_negative(const CsvTable& t, std::size_t r, int col) {
  const double v = t.number(r, col);
  if (v < 0) throw FileError(t.origin, t.lines[r], t.columns[static_cast<std::size_t>(col)], "an uncertainty is not negative: " + t.cells[r][static_cast<std::size_t>(col)]);
  return v;
}
}  // namespace

std::vector<Measurement> measurements_from(const CsvTable& t, const RobotDescription& robot) {
  const auto q = joints_from(t, robot);
  const auto p = positions_from(t);
  const int smr = optional_column(t, "smr");
  const std::vector<int> quat = column_group(t, {"qw", "qx", "qy", "qz"});
  const std::vector<int> u3 = column_group(t, {"ux_mm", "uy_mm", "uz_mm"});
  const int u = optional_column(t, "u_mm");
  const int urot = optional_column(t, "urot_mrad");
  const int pid = optional_column(t, "pose_id");
  const int ts = optional_column(t, "t_s");
  const int dc = optional_column(t, "drift_check");
  const int ses = optional_column(t, "session");
  if (urot >= 0 && quat.empty()) throw FileError(t.origin, 1, "urot_mrad", "an orientation uncertainty without an orientation (qw,qx,qy,qz)");
  std::vector<Measurement> m(t.size());
  for (std::size_t r = 0; r < t.size(); ++r) {
    Measurement& x = m[r];
    x.q_rad = q[r];
    x.p_tracker_m = p[r];
    x.line = t.lines[r];
    if (smr >= 0) {
      const double v = t.number(r, smr);
      if (v < 0 || v > kMaxReflectors - 1 || v != std::floor(v)) {
        throw FileError(t.origin, t.lines[r], "smr", "a reflector id is an integer from 0 to " + std::to_string(kMaxReflectors - 1) + ", not " + t.cells[r][static_cast<std::size_t>(smr)]);
      }
      x.smr = static_cast<int>(v);
    }
    if (!quat.empty()) {
      const Eigen::Vector4d wxyz(t.number(r, quat[0]), t.number(r, quat[1]), t.number(r, quat[2]), t.number(r, quat[3]));
      // A tracker writes its quaternion to a few digits; anything further from unit norm is not one.
      if (std::abs(wxyz.norm() - 1.0) > 1e-3) {
        throw FileError(t.origin, t.lines[r], "qw", "not a unit quaternion: norm " + std::to_string(wxyz.norm()));
      }
      x.has_orientation = true;
      x.orientation = Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]).normalized();
    }
    if (!u3.empty()) {
      for (int k = 0; k < 3; ++k) x.sigma_m[k] = non_negative(t, r, u3[static_cast<std::size_t>(k)]) * 1e-3;
    } else if (u >= 0) {
      x.sigma_m.setConstant(non_negative(t, r, u) * 1e-3 / std::sqrt(3.0));
    }
    if (urot >= 0) x.sigma_rot_rad = non_negative(t, r, urot) * 1e-3;
    if (pid >= 0) {
      const double v = t.number(r, pid);
      if (v < 0 || v != std::floor(v) || v > 2e9) {
        throw FileError(t.origin, t.lines[r], "pose_id", "the acquisition order is a non-negative integer, not " + t.cells[r][static_cast<std::size_t>(pid)]);
      }
      x.pose_id = static_cast<int>(v);
    }
    if (ts >= 0) x.t_s = t.number(r, ts);
    if (dc >= 0) {
      const double v = t.number(r, dc);
      if (v != 0 && v != 1) throw FileError(t.origin, t.lines[r], "drift_check", "is 0 or 1, not " + t.cells[r][static_cast<std::size_t>(dc)]);
      x.drift_check = v == 1;
    }
    if (ses >= 0) {
      const double v = t.number(r, ses);
      if (v < 0 || v != std::floor(v) || v > 1e6) {
        throw FileError(t.origin, t.lines[r], "session", "a session is a non-negative integer, not " + t.cells[r][static_cast<std::size_t>(ses)]);
      }
      x.session = static_cast<int>(v);
    }
  }
  return m;
}

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& columns)
    : path_(path), ncols_(columns.size()) {
  if (path == "-") {
    f_ = stdout;
  } else {
    f_ = std::fopen(path.c_str(), "w");
    if (!f_) throw FileError(path, 0, "", std::string("cannot write: ") + std::strerror(errno));
    own_ = true;
  }
  std::string h;
  for (std::size_t i = 0; i < columns.size(); ++i) h += (i ? "," : "") + columns[i];
  std::fprintf(f_, "%s\n", h.c_str());
}

CsvWriter::~CsvWriter() {
  if (own_ && f_) std::fclose(f_);
  else if (f_) std::fflush(f_);
}

void CsvWriter::comment(const std::string& text) {
  // One comment line per line of text (a newline inside would otherwise start a data row).
  std::size_t start = 0;
  while (true) {
    const std::size_t end = text.find('\n', start);
    std::fprintf(f_, "# %s\n", text.substr(start, end == std::string::npos ? std::string::npos : end - start).c_str());
    if (end == std::string::npos) break;
    start = end + 1;
  }
}

void CsvWriter::row(const std::vector<double>& v) {
  if (v.size() != ncols_) throw Error("CsvWriter(" + path_ + "): row size does not match the header");
  for (std::size_t i = 0; i < v.size(); ++i) std::fprintf(f_, i ? ",%.17g" : "%.17g", v[i]);
  std::fputc('\n', f_);
  if (std::ferror(f_)) throw FileError(path_, 0, "", "write failed");
}

void CsvWriter::sync() {
  std::fflush(f_);
  if (own_) ::fsync(::fileno(f_));
}

void write_measurements(const std::string& path, const std::vector<Measurement>& m,
                        const std::string& comment) {
  auto cols = joint_columns(m.empty() ? kNumJoints : static_cast<int>(m.front().q_rad.size()));
  for (const auto& c : position_columns()) cols.push_back(c);
  // The optional columns only where some row has them (a plain campaign's file stays as it was).
  const bool smr = std::any_of(m.begin(), m.end(), [](const Measurement& x) { return x.smr != 0; });
  const bool rot = std::any_of(m.begin(), m.end(), [](const Measurement& x) { return x.has_orientation; });
  const bool unc = std::any_of(m.begin(), m.end(), [](const Measurement& x) { return x.has_uncertainty(); });
  const bool urot = rot && std::any_of(m.begin(), m.end(), [](const Measurement& x) { return x.sigma_rot_rad > 0; });
  const bool pid = std::any_of(m.begin(), m.end(), [](const Measurement& x) { return x.pose_id >= 0; });
  const bool ts = std::any_of(m.begin(), m.end(), [](const Measurement& x) { return x.has_time(); });
  const bool dc = std::any_of(m.begin(), m.end(), [](const Measurement& x) { return x.drift_check; });
  const bool ses = std::any_of(m.begin(), m.end(), [](const Measurement& x) { return x.session >= 0; });
  if (smr) cols.push_back("smr");
  if (rot) cols.insert(cols.end(), {"qw", "qx", "qy", "qz"});
  if (unc) cols.insert(cols.end(), {"ux_mm", "uy_mm", "uz_mm"});
  if (urot) cols.push_back("urot_mrad");
  if (pid) cols.push_back("pose_id");
  if (ts) cols.push_back("t_s");
  if (dc) cols.push_back("drift_check");
  if (ses) cols.push_back("session");
  CsvWriter w(path, cols);
  if (!comment.empty()) w.comment(comment);
  for (const auto& x : m) {
    if (rot && !x.has_orientation) throw Error("write_measurements(" + path + "): a file with orientations needs one in every row (line " + std::to_string(x.line) + " has none)");
    std::vector<double> r(x.q_rad.data(), x.q_rad.data() + x.q_rad.size());
    for (int k = 0; k < 3; ++k) r.push_back(x.p_tracker_m[k] * 1e3);
    if (smr) r.push_back(x.smr);
    if (rot) r.insert(r.end(), {x.orientation.w(), x.orientation.x(), x.orientation.y(), x.orientation.z()});
    if (unc) r.insert(r.end(), {x.sigma_m[0] * 1e3, x.sigma_m[1] * 1e3, x.sigma_m[2] * 1e3});
    if (urot) r.push_back(x.sigma_rot_rad * 1e3);
    if ((pid && x.pose_id < 0) || (ts && !x.has_time())) {
      throw Error("write_measurements(" + path + "): a file with acquisition times needs them in every row (line " + std::to_string(x.line) + " has none)");
    }
    if (pid) r.push_back(x.pose_id);
    if (ts) r.push_back(x.t_s);
    if (dc) r.push_back(x.drift_check ? 1.0 : 0.0);
    if (ses) {
      if (x.session < 0) throw Error("write_measurements(" + path + "): a file with sessions needs one in every row (line " + std::to_string(x.line) + " has none)");
      r.push_back(x.session);
    }
    w.row(r);
  }
}

void write_joints(const std::string& path, const std::vector<JointVector>& q,
                  const std::string& comment) {
  CsvWriter w(path, joint_columns(q.empty() ? kNumJoints : static_cast<int>(q.front().size())));
  if (!comment.empty()) w.comment(comment);
  for (const auto& x : q) w.row(std::vector<double>(x.data(), x.data() + x.size()));
}

void write_positions(const std::string& path, const std::vector<Vector3d>& p_m,
                     const std::string& comment) {
  CsvWriter w(path, position_columns());
  if (!comment.empty()) w.comment(comment);
  for (const auto& x : p_m) w.row({x[0] * 1e3, x[1] * 1e3, x[2] * 1e3});
}

void write_rows(const std::string& path, const CsvTable& t, const std::vector<std::size_t>& rows,
                const std::string& comment) {
  std::FILE* f = path == "-" ? stdout : std::fopen(path.c_str(), "w");
  if (!f) throw FileError(path, 0, "", std::string("cannot write: ") + std::strerror(errno));
  std::string line;
  for (std::size_t i = 0; i < t.columns.size(); ++i) line += (i ? "," : "") + t.columns[i];
  std::fprintf(f, "%s\n", line.c_str());
  if (!comment.empty()) std::fprintf(f, "# %s\n", comment.c_str());
  for (std::size_t r : rows) {
    if (r >= t.cells.size()) {
      if (f != stdout) std::fclose(f);
      throw Error("write_rows(" + path + "): row " + std::to_string(r) + " is not in " + t.origin);
    }
    line.clear();
    for (std::size_t i = 0; i < t.cells[r].size(); ++i) line += (i ? "," : "") + t.cells[r][i];
    std::fprintf(f, "%s\n", line.c_str());
  }
  const bool bad = std::ferror(f) != 0;
  if (f == stdout) {
    std::fflush(f);
  } else if (std::fclose(f) != 0 || bad) {
    throw FileError(path, 0, "", "write failed");
  }
  if (bad) throw FileError(path, 0, "", "write failed");
}

}  // namespace pa10::io
