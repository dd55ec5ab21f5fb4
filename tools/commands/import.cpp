// pa10cal import: measurements from any controller (its log of the stops) and any tracker
// software (its point export), matched by name or by order (io/import.hpp).
#include "commands.hpp"
#include "pa10/io/import.hpp"

#include <cstdio>
#include <fstream>
#include <memory>

namespace pa10::tools {

CLI::App* add_import(CLI::App& app, Action& run) {
  struct Opts {
    std::string stops, points, out, report;
    io::ControllerLogOptions log;
    std::string point_units = "mm";
    io::MatchBy match = io::MatchBy::kAuto;
    bool allow_unmatched = false;
  };
  auto o = std::make_shared<Opts>();
  auto* im = app.add_subcommand(
      "import",
      "Measurements from an arm pa10cal does not drive: the controller's log of the stops (CSV: a name column and the "
      "joints under the vendor's names, in rad or deg) and the tracker software's point export (SpatialAnalyzer or "
      "PolyWorks ASCII: a name and X, Y, Z per line, the uncertainty where given), matched by point name or by order, "
      "written as the measurements CSV `calibrate` reads. What did not match is listed, and stops the import unless "
      "--allow-unmatched.");
  auto robot = robot_option(*im, "Robot description (its joint count, and the limits `calibrate` checks)");
  im->add_option("--stops", o->stops, "The controller's log of the stops (CSV)")->required();
  im->add_option("--points", o->points, "The tracker's point export (text)")->required();
  im->add_option("--out", o->out, "Measurements CSV to write (q1_rad..qN_rad, x_mm,y_mm,z_mm, ...)")->required();
  im->add_option("--joint-columns", o->log.joint_columns,
                 "The log's joint columns, q1 first (the first moving joint from the base), comma-separated (default: "
                 "q1_rad..qN_rad)")
      ->delimiter(',');
  add_enum_option(*im, "--joint-units", o->log.units, {{"rad", io::JointUnits::kRad}, {"deg", io::JointUnits::kDeg}},
                  "The log's joint unit (deg: revolute joints in degrees, prismatic in mm)");
  im->add_option("--name-column", o->log.name_column,
                 "The log's column of the stop's name (default: name, point, point_name, stop, target, label or id, where present)");
  im->add_option("--point-units", o->point_units, "The export's length unit")->check(CLI::IsMember({"mm", "m"}))->capture_default_str();
  add_enum_option(*im, "--match", o->match, {{"auto", io::MatchBy::kAuto}, {"name", io::MatchBy::kName}, {"order", io::MatchBy::kOrder}},
                  "How stops and points pair: by name (a point named S or ...::S for stop S), by order, or auto (by name "
                  "where the names match, else by order)");
  im->add_option("--report", o->report, "Write what did not match as CSV (kind,name,line)");
  im->add_flag("--allow-unmatched", o->allow_unmatched, "Write the matched rows even where some stops or points did not match");
  im->callback([o, robot, &run] {
    run = [o, robot] {
      const RobotDescription r = robot->load();
      const auto stops = io::read_controller_log(o->stops, r, o->log);
      io::TrackerExportOptions to;
      to.unit_m = o->point_units == "m" ? 1.0 : 1e-3;
      const auto points = io::read_tracker_export(o->points, to);
      const io::ImportResult res = io::match_stops(stops, points, o->match, o->stops, o->points);
      std::printf("import: %zu stops, %zu points, matched by %s: %zu measurements\n", stops.size(), points.size(),
                  res.matched_by == io::MatchBy::kName ? "name" : "order", res.measurements.size());
      for (const auto& s : res.unmatched_stops) std::printf("  no point for stop '%s' (%s:%d)\n", s.name.c_str(), o->stops.c_str(), s.line);
      for (const auto& p : res.unmatched_points) {
        std::printf("  no stop for point '%s' (%s:%d)\n", p.name.c_str(), o->points.c_str(), p.line);
      }
      if (!o->report.empty()) {
        std::ofstream f(o->report);
        const auto quoted = [](const std::string& s) {
          std::string q = "\"";
          for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
          return q + "\"";
        };
        f << "kind,name,line\n";
        for (const auto& s : res.unmatched_stops) f << "stop," << quoted(s.name) << "," << s.line << "\n";
        for (const auto& p : res.unmatched_points) f << "point," << quoted(p.name) << "," << p.line << "\n";
        if (!f) throw Error("cannot write " + o->report);
      }
      const std::size_t unmatched = res.unmatched_stops.size() + res.unmatched_points.size();
      if (unmatched > 0 && !o->allow_unmatched) {
        throw Error("import: " + std::to_string(res.unmatched_stops.size()) + " stops and " + std::to_string(res.unmatched_points.size()) +
                    " points did not match (listed above; --allow-unmatched writes the " + std::to_string(res.measurements.size()) +
                    " that did)");
      }
      if (res.measurements.empty()) throw Error("import: nothing matched");
      io::write_measurements(o->out, res.measurements, "imported from " + o->stops + " and " + o->points);
      std::printf("wrote %s (%zu rows)\n", o->out.c_str(), res.measurements.size());
      return 0;
    };
  });
  return im;
}

}  // namespace pa10::tools
