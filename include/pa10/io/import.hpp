#pragma once
/// @file import.hpp
/// Measurements from any controller: the controller's log of the stops (a CSV with the vendor's
/// joint names, in degrees or radians) and the tracker software's point export (a name and X, Y,
/// Z per line, as SpatialAnalyzer's and PolyWorks' ASCII exports write them), matched by point
/// name or by order into the measurements pa10cal calibrates from (docs/file-formats.md,
/// "Import").
#include "pa10/io/csv.hpp"
#include "pa10/io/joint_units.hpp"

#include <string>
#include <vector>

namespace pa10::io {

struct ControllerLogOptions {
  /// The log's column of each joint, q1 first; empty: q1_rad..qN_rad.
  std::vector<std::string> joint_columns;
  JointUnits units = JointUnits::kRad;
  /// The stop's name; empty: the first of name, point, point_name, stop, target, label, id present, else none
  /// (the stops then match the points by order).
  std::string name_column;
};
struct Stop {
  std::string name;  ///< empty without a name column
  JointVector q_rad;
  int line = 0;
};
/// The stops of a controller log (CSV, comma-separated, header row, `#` comments), one joint
/// value per joint of `robot` (its joint types decide what degrees mean). Throws
/// FileError naming the file, line and column: a missing joint column, a value that is not a
/// number, a duplicate stop name, no rows.
std::vector<Stop> read_controller_log(const std::string& path, const RobotDescription& robot, const ControllerLogOptions& o);
std::vector<Stop> parse_controller_log(const CsvTable& t, const RobotDescription& robot, const ControllerLogOptions& o);

struct TrackerPoint {
  std::string name;  ///< as exported (SpatialAnalyzer's collection::group::target joined by "::")
  Vector3d p_m = Vector3d::Zero();      ///< tracker frame (the export's working frame)
  Vector3d sigma_m = Vector3d::Zero();  ///< per axis, 0 where the export gives none
  int line = 0;
};
struct TrackerExportOptions {
  double unit_m = 1e-3;  ///< one unit of the export's coordinates in m (mm: 1e-3)
};
/// The points of a tracker export. Lines starting with `//` (SpatialAnalyzer's comments) or `#`
/// and blank lines are skipped; fields are separated by commas, semicolons, tabs or spaces (the
/// first data line decides). With a header row (a first line whose fields are not numbers):
/// the columns are found by name, case and units in brackets ignored: the name (name, point,
/// point name, target, id, label), X, Y, Z, and the uncertainty where given (ux, uy, uz; or u,
/// uncertainty, sigma: the norm, spread evenly over the axes). Without one: each line is the
/// name's parts (SpatialAnalyzer: collection, group, target; any of them omitted), then X, Y, Z,
/// then fields this reader ignores; a line of only numbers with four or more is a numbered point
/// (its first field the name), of three an unnamed one. Throws FileError naming the file, line
/// and field.
std::vector<TrackerPoint> read_tracker_export(const std::string& path, const TrackerExportOptions& o = {});
std::vector<TrackerPoint> parse_tracker_export(const std::string& text, const std::string& origin, const TrackerExportOptions& o = {});

enum class MatchBy { kAuto, kName, kOrder };
struct ImportResult {
  std::vector<Measurement> measurements;  ///< one per matched stop, in the log's order; pose_id its index
  MatchBy matched_by = MatchBy::kName;
  std::vector<Stop> unmatched_stops;           ///< stops no point matched
  std::vector<TrackerPoint> unmatched_points;  ///< points no stop matched
};
/// Match the stops and the points. By name: a stop named S takes the point named S, or whose name
/// ends with "::S" (the target of a collection::group::target name); two points for one stop is
/// an error naming both lines. By order: the i-th stop takes the i-th point (the counts must
/// agree). Auto: by name where both sides have names and some match, else by order.
ImportResult match_stops(const std::vector<Stop>& stops, const std::vector<TrackerPoint>& points, MatchBy by,
                         const std::string& stops_origin, const std::string& points_origin);

}  // namespace pa10::io
