#pragma once
/// @file csv.hpp
/// The CSV files of pa10cal (docs/file-formats.md). A header row is required; `#` starts a
/// comment line; blank lines are skipped; extra columns are kept as text and ignored by readers
/// that do not need them. Units are in the column names: joints `q1_rad..q7_rad`, positions
/// `x_mm,y_mm,z_mm` (tracker frame unless a file says otherwise). Every error names the line.
#include "pa10/compensator/robot.hpp"

#include <Eigen/Geometry>

#include <iosfwd>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pa10::io {

struct CsvTable {
  std::string origin;                          ///< file name for messages
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> cells;  ///< one vector per data row, same size as columns
  std::vector<int> lines;                       ///< 1-based file line of every data row

  /// Index of a column; throws FileError naming the file if it is missing.
  int column(std::string_view name) const;
  bool has_column(std::string_view name) const;
  /// Numeric value of a cell; throws FileError naming file, line and column if not a finite number.
  double number(std::size_t row, int col) const;
  std::size_t size() const { return cells.size(); }
};

/// Parse CSV text; `origin` names it in messages.
CsvTable parse_csv(std::istream& in, const std::string& origin);
/// Read a file ("-" reads stdin).
CsvTable read_csv(const std::string& path);

/// Column names q1_rad..q<joints>_rad.
std::vector<std::string> joint_columns(int joints);
/// Column names x_mm, y_mm, z_mm.
std::vector<std::string> position_columns();

/// A locked joint's column may be absent (its value is then the description's); when present it
/// must stay within this of the locked value [rad or m].
inline constexpr double kLockedTolerance = 1e-3;
/// The robot's joints q1_rad..qN_rad from a table. A column beyond the robot's joints, a missing
/// one, or a locked joint that moved is an error naming the column (and line).
std::vector<JointVector> joints_from(const CsvTable& t, const RobotDescription& robot);
/// Columns q1_rad..q<joints>_rad as they are (no description to check them against).
std::vector<JointVector> joints_from(const CsvTable& t, int joints);
/// Positions in m (the file holds mm).
std::vector<Vector3d> positions_from(const CsvTable& t);

/// Reflector ids a measurements file may use (`smr` 0 .. kMaxReflectors - 1).
inline constexpr int kMaxReflectors = 8;

/// One tracker reading at one posture (docs/file-formats.md, "Measurements"). Frames:
/// docs/frames.md. Every field beyond q_rad and p_tracker_m is optional in the file.
struct Measurement {
  JointVector q_rad;
  Vector3d p_tracker_m;  ///< the reflector's (or the probe's) centre in the tracker frame [m]
  int line = 0;          ///< where it came from
  /// Which reflector on the tool (`smr`): 0 is the chain's own (reflector_in_flange), 1.. are
  /// further nests whose offsets on the flange the calibration estimates.
  int smr = 0;
  /// A 6-DoF probe's orientation R_tracker_probe (`qw,qx,qy,qz`, unit quaternion), as a T-Mac
  /// reports it; the probe frame's orientation on the flange is calibrated.
  bool has_orientation = false;
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  /// The tracker's reported 1-sigma uncertainty per tracker axis [m] (`ux_mm,uy_mm,uz_mm`, or
  /// `u_mm` = their norm, spread evenly: u / sqrt(3) each); 0: not reported.
  Vector3d sigma_m = Vector3d::Zero();
  /// The reported orientation uncertainty [rad] (`urot_mrad`); 0: not reported.
  double sigma_rot_rad = 0;
  /// When it was measured: `pose_id`, the acquisition order of the poses (one id per stop,
  /// shared by the rows of its reflectors; -1: not in the file), and `t_s`, seconds on a clock
  /// that only moves forward over the campaign (NaN: not in the file).
  int pose_id = -1;
  double t_s = std::numeric_limits<double>::quiet_NaN();
  /// A reading of the campaign's reference posture (`drift_check` 1), taken every N points to
  /// see the campaign's drift, not a calibration pose of its own.
  bool drift_check = false;
  /// The measuring session it belongs to (`session`, a non-negative integer; -1: not in the file):
  /// the tracker set up again, a break, a warm-up. The drift model (io/drift.hpp) gives each
  /// session its own registration when the file marks them.
  int session = -1;
  /// The campaign's point (`point_id`; a drift check's are -1, -2, ...); absent: not in the file.
  std::optional<int> point_id = std::nullopt;
  bool has_uncertainty() const { return sigma_m.squaredNorm() > 0; }
  bool has_time() const { return std::isfinite(t_s); }
};
/// The optional columns a measurements file may carry beside the joints and x_mm,y_mm,z_mm.
std::vector<std::string> optional_measurement_columns();

/// Which of the optional columns a measurement file has (docs/file-formats.md, "Measurements").
/// One table for the reader, the writer and the campaign's log: the columns come in this order,
/// `point_id` first, then the joints and the position, then the others.
struct MeasurementColumns {
  bool point_id = false;         ///< `point_id`: the campaign's point
  bool smr = false;              ///< `smr`: the reflector of the row (a tool with several)
  bool orientation = false;      ///< `qw,qx,qy,qz`: a 6-DoF probe
  bool uncertainty = false;      ///< `ux_mm,uy_mm,uz_mm`: the tracker's reported uncertainty
  bool rot_uncertainty = false;  ///< `urot_mrad` (with an orientation only)
  bool pose_id = false;          ///< `pose_id`: the acquisition order
  bool t_s = false;              ///< `t_s`: the acquisition time
  bool drift_check = false;      ///< `drift_check`: the rows of the campaign's reference posture
  bool session = false;          ///< `session`: the measuring session
};
/// The header of a measurement file of `joints` joints with the columns `c`.
std::vector<std::string> measurement_header(int joints, const MeasurementColumns& c);
/// The writer's columns a table has, to continue it with (`u_mm` is read, never written: a file
/// with only `u_mm` is continued without an uncertainty).
MeasurementColumns measurement_columns_of(const CsvTable& t);
/// The columns rows need: each optional column where some row has it.
MeasurementColumns measurement_columns_of(const std::vector<Measurement>& m);

/// Measurements from a table: the robot's joints, the position, and the optional columns
/// (`point_id`, `smr`, `qw,qx,qy,qz`, `u_mm` or `ux_mm,uy_mm,uz_mm`, `urot_mrad`, `pose_id`, `t_s`,
/// `drift_check`, `session`). A malformed optional column (a negative uncertainty, a quaternion
/// that is not of unit norm, an incomplete group, a reflector id that is not a small
/// non-negative integer, a point id that is not an integer) is an error naming the column and
/// the line.
std::vector<Measurement> measurements_from(const CsvTable& t, const RobotDescription& robot);
/// The same with the joint columns q1_rad..q<joints>_rad as they are (no description to check
/// them against: a campaign's log on resume, an ISO 9283 plan's measurements).
std::vector<Measurement> measurements_from(const CsvTable& t, int joints);

/// A writer that goes to a file or, for "-", to stdout. Numbers are written with 17 significant
/// digits, so a double survives a write and a read exactly.
class CsvWriter {
 public:
  CsvWriter(const std::string& path, const std::vector<std::string>& columns);
  /// With `append`, continue an existing file ("a"), its header not written again.
  CsvWriter(const std::string& path, const std::vector<std::string>& columns, bool append);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  void comment(const std::string& text);  ///< one "# " line per line of text
  void row(const std::vector<double>& values);
  /// Flush to the OS and, for files, fsync (a measured point survives a crash).
  void sync();

 private:
  std::string path_;
  std::size_t ncols_;
  std::FILE* f_ = nullptr;
  bool own_ = false;
};

/// The one writer of measurement files: the header of `columns`, then one row per
/// measurement, each column from its field (positions m -> mm). A row that lacks a column the
/// file has (an orientation, a time, a session), or has what the file has no column for (a
/// reflector id, an orientation, a drift check), is an error naming the file. A point id or an
/// uncertainty the file has no column for is left out (a file continued without them).
class MeasurementWriter {
 public:
  /// Create `path` ("-": stdout), or with `append` continue it: the header is then the file's
  /// and is not written again (a last row cut by a crash must be removed first:
  /// drop_torn_last_row).
  MeasurementWriter(const std::string& path, int joints, const MeasurementColumns& columns, bool append = false);
  void comment(const std::string& text) { w_.comment(text); }
  void write(const Measurement& m);
  /// Flush and fsync: the rows written survive a crash.
  void sync() { w_.sync(); }
  const MeasurementColumns& columns() const { return cols_; }

 private:
  std::string path_;
  int joints_;
  MeasurementColumns cols_;
  CsvWriter w_;
};

/// A file whose last line does not end in a newline was cut in the middle of a row (a crash,
/// power lost while writing): that row is removed from the file, so that it can be continued.
/// Returns the removed text (empty: the file ended with a whole row).
std::string drop_torn_last_row(const std::string& path);

/// All of `m` as a measurement file, with the optional columns some row has
/// (measurement_columns_of(m)).
void write_measurements(const std::string& path, const std::vector<Measurement>& m,
                        const std::string& comment = {});
void write_joints(const std::string& path, const std::vector<JointVector>& q,
                  const std::string& comment = {});
void write_positions(const std::string& path, const std::vector<Vector3d>& p_m,
                     const std::string& comment = {});
/// Rows `rows` of a table, verbatim (all columns, as read), under its header.
void write_rows(const std::string& path, const CsvTable& t, const std::vector<std::size_t>& rows,
                const std::string& comment = {});

}  // namespace pa10::io
