// libFuzzer harness: the CSV readers (measurements, joints, targets/positions, Cartesian
// programs, ISO 9283 plans and their measurements), and import's readers (a controller log, a
// tracker's point export) and their matching. Bad input must be a pa10::Error (which names file, line and column), nothing else.
#include "pa10/io/csv.hpp"
#include "pa10/io/import.hpp"
#include "pa10/calib/iso9283.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/runtime/rt_loop.hpp"

#include <cstdint>
#include <sstream>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pa10;
  static const RobotDescription robot = [] {
    RobotDescription r;
    r.name = "fuzz";
    r.joints.resize(7);  // seven joints, one locked: the PA10's count, any arm's columns
    for (auto& j : r.joints) {
      j.lower_rad = -3;
      j.upper_rad = 3;
    }
    r.joints[0].locked = true;  // a locked joint's column is optional and checked
    return r;
  }();
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<io::TrackerPoint> points;
  try {
    points = io::parse_tracker_export(text, "fuzz.txt");
  } catch (const Error&) {
  }
  std::istringstream in(text);
  try {
    const auto t = io::parse_csv(in, "fuzz.csv");
    try { (void)io::measurements_from(t, robot); } catch (const Error&) {}
    try { (void)io::joints_from(t, robot); } catch (const Error&) {}
    try { (void)io::positions_from(t); } catch (const Error&) {}
    try {
      // The table as a controller log (q1_rad.. or the vendor's A1..A7 in degrees), matched with
      // the same bytes read as a tracker export.
      io::ControllerLogOptions o;
      if (t.has_column("A1")) {
        o.joint_columns = {"A1", "A2", "A3", "A4", "A5", "A6", "A7"};
        o.units = io::JointUnits::kDeg;
      }
      const auto stops = io::parse_controller_log(t, robot, o);
      for (auto by : {io::MatchBy::kAuto, io::MatchBy::kName, io::MatchBy::kOrder}) {
        try {
          (void)io::match_stops(stops, points, by, "fuzz.csv", "fuzz.txt");
        } catch (const Error&) {
        }
      }
    } catch (const Error&) {
    }
    try {
      // The same table as a plan, and as the measurements of that plan.
      const auto plan = calib::iso9283::plan_from(t);
      (void)calib::iso9283::evaluate(calib::iso9283::measured_visits(plan, "fuzz.csv", t, Eigen::Isometry3d::Identity()));
    } catch (const Error&) {
    }
    try {
      const auto p = runtime::program_from_table(t);
      (void)p.at(0.5 * p.duration_s());
    } catch (const Error&) {
    }
  } catch (const Error&) {
  }
  return 0;
}
