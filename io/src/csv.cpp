#include <algorithm>
#include "pa10/io/csv.hpp"

#include "pa10/compensator/errors.hpp"

#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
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
  return {"point_id", "smr", "qw", "qx", "qy", "qz", "u_mm", "ux_mm", "uy_mm", "uz_mm", "urot_mrad", "pose_id", "t_s", "drift_check", "session"};
}

std::vector<std::string> measurement_header(int joints, const MeasurementColumns& c) {
  std::vector<std::string> h;
  if (c.point_id) h.push_back("point_id");
  for (auto& n : joint_columns(joints)) h.push_back(n);
  for (auto& n : position_columns()) h.push_back(n);
  if (c.smr) h.push_back("smr");
  if (c.orientation) h.insert(h.end(), {"qw", "qx", "qy", "qz"});
  if (c.uncertainty) h.insert(h.end(), {"ux_mm", "uy_mm", "uz_mm"});
  if (c.rot_uncertainty) h.push_back("urot_mrad");
  if (c.pose_id) h.push_back("pose_id");
  if (c.t_s) h.push_back("t_s");
  if (c.drift_check) h.push_back("drift_check");
  if (c.session) h.push_back("session");
  return h;
}

MeasurementColumns measurement_columns_of(const CsvTable& t) {
  MeasurementColumns c;
  c.point_id = t.has_column("point_id");
  c.smr = t.has_column("smr");
  c.orientation = t.has_column("qw");
  c.uncertainty = t.has_column("ux_mm");
  c.rot_uncertainty = t.has_column("urot_mrad");
  c.pose_id = t.has_column("pose_id");
  c.t_s = t.has_column("t_s");
  c.drift_check = t.has_column("drift_check");
  c.session = t.has_column("session");
  return c;
}

MeasurementColumns measurement_columns_of(const std::vector<Measurement>& m) {
  auto any = [&](auto pred) { return std::any_of(m.begin(), m.end(), pred); };
  MeasurementColumns c;
  c.point_id = any([](const Measurement& x) { return x.point_id.has_value(); });
  // The optional columns only where some row has them (a plain campaign's file stays as it was).
  c.smr = any([](const Measurement& x) { return x.smr != 0; });
  c.orientation = any([](const Measurement& x) { return x.has_orientation; });
  c.uncertainty = any([](const Measurement& x) { return x.has_uncertainty(); });
  c.rot_uncertainty = c.orientation && any([](const Measurement& x) { return x.sigma_rot_rad > 0; });
  c.pose_id = any([](const Measurement& x) { return x.pose_id >= 0; });
  c.t_s = any([](const Measurement& x) { return x.has_time(); });
  c.drift_check = any([](const Measurement& x) { return x.drift_check; });
  c.session = any([](const Measurement& x) { return x.session >= 0; });
  return c;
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

/// An integer cell in [lo, hi]; else an error naming the column: "<what>, not <cell>".
int integer_cell(const CsvTable& t, std::size_t r, int col, double lo, double hi, const std::string& what) {
  const double v = t.number(r, col);
  if (v < lo || v > hi || v != std::floor(v)) {
    throw FileError(t.origin, t.lines[r], t.columns[static_cast<std::size_t>(col)], what + ", not " + t.cells[r][static_cast<std::size_t>(col)]);
  }
  return static_cast<int>(v);
}

/// The optional columns of every row (the joints and positions are read by the caller).
std::vector<Measurement> measurements_with(const CsvTable& t, const std::vector<JointVector>& q) {
  const auto p = positions_from(t);
  const int point = optional_column(t, "point_id");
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
    if (point >= 0) x.point_id = integer_cell(t, r, point, -2e9, 2e9, "a point id is an integer");
    if (smr >= 0) x.smr = integer_cell(t, r, smr, 0, kMaxReflectors - 1, "a reflector id is an integer from 0 to " + std::to_string(kMaxReflectors - 1));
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
    if (pid >= 0) x.pose_id = integer_cell(t, r, pid, 0, 2e9, "the acquisition order is a non-negative integer");
    if (ts >= 0) x.t_s = t.number(r, ts);
    if (dc >= 0) x.drift_check = integer_cell(t, r, dc, 0, 1, "is 0 or 1") == 1;
    if (ses >= 0) x.session = integer_cell(t, r, ses, 0, 1e6, "a session is a non-negative integer");
  }
  return m;
}
}  // namespace

std::vector<Measurement> measurements_from(const CsvTable& t, const RobotDescription& robot) {
  return measurements_with(t, joints_from(t, robot));
}

std::vector<Measurement> measurements_from(const CsvTable& t, int joints) { return measurements_with(t, joints_from(t, joints)); }

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& columns) : CsvWriter(path, columns, false) {}

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& columns, bool append)
    : path_(path), ncols_(columns.size()) {
  if (path == "-") {
    if (append) throw Error("CsvWriter: stdout cannot be continued");
    f_ = stdout;
  } else {
    f_ = std::fopen(path.c_str(), append ? "a" : "w");
    if (!f_) throw FileError(path, 0, "", std::string("cannot write: ") + std::strerror(errno));
    own_ = true;
  }
  if (append) return;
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
  if (std::fflush(f_) != 0 || (own_ && ::fsync(::fileno(f_)) != 0)) throw FileError(path_, 0, "", "write failed (disk full?)");
}

MeasurementWriter::MeasurementWriter(const std::string& path, int joints, const MeasurementColumns& columns, bool append)
    : path_(path), joints_(joints), cols_(columns), w_(path, measurement_header(joints, columns), append) {}

void MeasurementWriter::write(const Measurement& x) {
  auto refuse = [&](const std::string& why) {
    throw Error("measurements " + path_ + (x.line > 0 ? " (the row of line " + std::to_string(x.line) + ")" : std::string()) + ": " + why);
  };
  if (x.q_rad.size() != joints_) refuse("a row of " + std::to_string(x.q_rad.size()) + " joints for a file of " + std::to_string(joints_));
  if (cols_.point_id && !x.point_id) refuse("a file with point_id needs one in every row");
  if (x.smr != 0 && !cols_.smr) refuse("a row of reflector " + std::to_string(x.smr) + " for a file without an smr column");
  if (x.has_orientation != cols_.orientation) {
    refuse(cols_.orientation ? "a file with orientations needs one in every row" : "a 6-DoF row for a file without orientation columns");
  }
  if ((cols_.pose_id && x.pose_id < 0) || (cols_.t_s && !x.has_time())) refuse("a file with acquisition times needs them in every row");
  if (x.drift_check && !cols_.drift_check) refuse("a drift check for a file without a drift_check column");
  if (cols_.session && x.session < 0) refuse("a file with sessions needs one in every row");
  std::vector<double> r;
  r.reserve(static_cast<std::size_t>(joints_) + 16);
  if (cols_.point_id) r.push_back(*x.point_id);
  r.insert(r.end(), x.q_rad.data(), x.q_rad.data() + x.q_rad.size());
  for (int k = 0; k < 3; ++k) r.push_back(x.p_tracker_m[k] * 1e3);
  if (cols_.smr) r.push_back(x.smr);
  if (cols_.orientation) r.insert(r.end(), {x.orientation.w(), x.orientation.x(), x.orientation.y(), x.orientation.z()});
  if (cols_.uncertainty) r.insert(r.end(), {x.sigma_m[0] * 1e3, x.sigma_m[1] * 1e3, x.sigma_m[2] * 1e3});  // 0: none reported
  if (cols_.rot_uncertainty) r.push_back(x.sigma_rot_rad * 1e3);
  if (cols_.pose_id) r.push_back(x.pose_id);
  if (cols_.t_s) r.push_back(x.t_s);
  if (cols_.drift_check) r.push_back(x.drift_check ? 1.0 : 0.0);
  if (cols_.session) r.push_back(x.session);
  w_.row(r);
}

std::string drop_torn_last_row(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path, 0, "", std::string("cannot open: ") + std::strerror(errno));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  if (text.empty() || text.back() == '\n') return {};
  const std::size_t keep = text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1;
  std::error_code ec;
  std::filesystem::resize_file(path, keep, ec);
  if (ec) throw FileError(path, 0, "", "cannot remove the row cut at its end: " + ec.message());
  return text.substr(keep);
}

void write_measurements(const std::string& path, const std::vector<Measurement>& m, const std::string& comment) {
  MeasurementWriter w(path, m.empty() ? 0 : static_cast<int>(m.front().q_rad.size()), measurement_columns_of(m));
  if (!comment.empty()) w.comment(comment);
  for (const auto& x : m) w.write(x);
}

void write_joints(const std::string& path, const std::vector<JointVector>& q,
                  const std::string& comment) {
  if (q.empty()) throw FileError(path, 0, "", "no postures to write (the joint count comes from them)");
  CsvWriter w(path, joint_columns(static_cast<int>(q.front().size())));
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
