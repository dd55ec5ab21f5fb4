// Import (io/import.hpp): a controller's log of the stops and a tracker's point export, matched
// by name or by order; every error names the file, the line and the field.
#include "pa10/compensator/errors.hpp"
#include "pa10/io/import.hpp"

#include <catch2/catch.hpp>

#include <numbers>
#include <sstream>

using namespace pa10;
using Catch::Contains;

namespace {
io::CsvTable table(const std::string& text, const std::string& origin = "log.csv") {
  std::istringstream in(text);
  return io::parse_csv(in, origin);
}
/// An arm of `n` revolute joints (and, with `prismatic`, its last one prismatic).
RobotDescription arm(int n, bool prismatic = false) {
  RobotDescription r;
  r.name = "test";
  r.joints.resize(static_cast<std::size_t>(n));
  for (auto& j : r.joints) j.lower_rad = -4, j.upper_rad = 4;
  if (prismatic) r.joints.back().type = JointType::kPrismatic;
  return r;
}
}  // namespace

TEST_CASE("tracker export: SpatialAnalyzer and PolyWorks text, with and without a header, names and uncertainties", "[import]") {
  // SpatialAnalyzer: `//` comments, collection group target x y z (space-separated), then the
  // fields this reader ignores (a tolerance, a time stamp).
  const auto sa = io::parse_tracker_export(
      "// SA Version: 2023.1\n// Working frame: World\n\nA Grid P1 100.5 -200.25 300 0.01 12:00:01\nA Grid P2 1e2 2 3\n", "sa.txt");
  REQUIRE(sa.size() == 2);
  CHECK(sa[0].name == "A::Grid::P1");
  CHECK(sa[0].line == 4);
  CHECK((sa[0].p_m - Vector3d(0.1005, -0.20025, 0.3)).norm() < 1e-15);
  CHECK(sa[0].sigma_m == Vector3d::Zero());
  // Comma-separated, the name already joined; numbered points; unnamed ones.
  const auto comma = io::parse_tracker_export("A::G::P7, 1, 2, 3\n", "c.txt");
  CHECK(comma[0].name == "A::G::P7");
  const auto numbered = io::parse_tracker_export("1 10 20 30\n2 11 21 31\n", "n.txt");
  CHECK(numbered[1].name == "2");
  CHECK((numbered[1].p_m - Vector3d(0.011, 0.021, 0.031)).norm() < 1e-15);
  CHECK(io::parse_tracker_export("10;20;30\n", "u.txt")[0].name.empty());
  // A header: columns by name (case, spaces and units ignored), the uncertainty as a norm.
  const auto h = io::parse_tracker_export("Point Name\tX [mm]\tY [mm]\tZ [mm]\tU [mm]\n\"stop 1\"\t1\t2\t3\t0.03\n", "h.txt");
  REQUIRE(h.size() == 1);
  CHECK(h[0].name == "stop 1");
  CHECK(std::abs(h[0].sigma_m.norm() - 3e-5) < 1e-15);
  const auto axes = io::parse_tracker_export("name,x,y,z,ux,uy,uz\np,1,2,3,0.01,0.02,0.03\n", "a.txt");
  CHECK((axes[0].sigma_m - Vector3d(1e-5, 2e-5, 3e-5)).norm() < 1e-18);
  // Metres.
  io::TrackerExportOptions m;
  m.unit_m = 1.0;
  CHECK(io::parse_tracker_export("p 1 2 3\n", "m.txt", m)[0].p_m == Vector3d(1, 2, 3));
  // Errors: the file, the line, the field.
  CHECK_THROWS_WITH(io::parse_tracker_export("name,a,b\np,1,2\n", "bad.txt"), Contains("bad.txt:1") && Contains("without X, Y and Z"));
  CHECK_THROWS_WITH(io::parse_tracker_export("name,x,y,z\np,1,zz,3\n", "bad.txt"), Contains("bad.txt:2") && Contains("Y") && Contains("zz"));
  CHECK_THROWS_WITH(io::parse_tracker_export("// only\nP1 1 2\n", "bad.txt"), Contains("bad.txt:2") && Contains("X, Y, Z"));
  CHECK_THROWS_WITH(io::parse_tracker_export("name,x,y,z,ux,uy\np,1,2,3,1,1\n", "bad.txt"), Contains("all three or none"));
  CHECK_THROWS_WITH(io::parse_tracker_export("// nothing\n", "empty.txt"), Contains("empty.txt") && Contains("no points"));
  CHECK_THROWS_WITH(io::parse_tracker_export("name,x,y,z,u\np,1,2,3,-1\n", "neg.txt"), Contains("negative"));
}

TEST_CASE("controller log: the vendor's joint names in degrees, the stop's name, errors by file, line and column", "[import]") {
  io::ControllerLogOptions o;
  o.joint_columns = {"A1", "A2", "A3"};
  o.units = io::JointUnits::kDeg;
  const auto stops = io::parse_controller_log(table("Point,A1,A2,A3,speed\nP1,90,-45,0,10\nP2,0,0,180,10\n"), arm(3), o);
  REQUIRE(stops.size() == 2);
  CHECK(stops[0].name == "P1");
  CHECK(stops[0].line == 2);
  CHECK(std::abs(stops[0].q_rad[0] - std::numbers::pi / 2) < 1e-15);
  CHECK(std::abs(stops[1].q_rad[2] - std::numbers::pi) < 1e-15);
  // Defaults: q1_rad..qN_rad, no name column.
  const auto plain = io::parse_controller_log(table("q1_rad,q2_rad\n0.1,0.2\n"), arm(2), {});
  CHECK(plain[0].name.empty());
  CHECK(plain[0].q_rad[1] == 0.2);
  CHECK_THROWS_WITH(io::parse_controller_log(table("Point,A1,A2\nP1,1,2\n"), arm(3), o), Contains("log.csv:1") && Contains("A3") && Contains("no such column"));
  CHECK_THROWS_WITH(io::parse_controller_log(table("Point,A1,A2,A3\nP1,1,x,3\n"), arm(3), o), Contains("log.csv:2") && Contains("A2"));
  CHECK_THROWS_WITH(io::parse_controller_log(table("Point,A1,A2,A3\nP1,1,2,3\nP1,1,2,3\n"), arm(3), o),
                    Contains("log.csv:3") && Contains("stop 'P1' again (first on line 2)"));
  // Degrees: a prismatic joint's column is in mm.
  CHECK(io::parse_controller_log(table("Point,A1,A2,A3\nP1,0,0,250\n"), arm(3, true), o)[0].q_rad[2] == Approx(0.25).margin(1e-15));
  o.joint_columns = {"A1", "A2"};
  CHECK_THROWS_WITH(io::parse_controller_log(table("Point,A1,A2\nP1,1,2\n"), arm(3), o), Contains("2 columns named for the arm's 3 joints"));
}

TEST_CASE("matching stops and points: by name (a collection::group::target ends with the stop's name), by order, what did not match", "[import]") {
  std::vector<io::Stop> stops(3);
  for (int i = 0; i < 3; ++i) {
    stops[static_cast<std::size_t>(i)].name = "P" + std::to_string(i + 1);
    stops[static_cast<std::size_t>(i)].q_rad = JointVector::Constant(2, 0.1 * i);
    stops[static_cast<std::size_t>(i)].line = i + 2;
  }
  const auto points = io::parse_tracker_export("A Grid P3 3 3 3\nA Grid P1 1 1 1\nA Grid P9 9 9 9\n", "pts.txt");
  auto r = io::match_stops(stops, points, io::MatchBy::kAuto, "log.csv", "pts.txt");
  CHECK(r.matched_by == io::MatchBy::kName);
  REQUIRE(r.measurements.size() == 2);
  CHECK(r.measurements[0].p_tracker_m == Vector3d::Constant(1e-3));  // P1, in the log's order
  CHECK(r.measurements[0].pose_id == 0);
  CHECK(r.measurements[1].p_tracker_m == Vector3d::Constant(3e-3));
  CHECK(r.measurements[1].pose_id == 2);
  REQUIRE(r.unmatched_stops.size() == 1);
  CHECK(r.unmatched_stops[0].name == "P2");
  REQUIRE(r.unmatched_points.size() == 1);
  CHECK(r.unmatched_points[0].name == "A::Grid::P9");
  // "P1" does not match "A::Grid::XP1".
  const auto near = io::parse_tracker_export("A Grid XP1 1 1 1\n", "pts.txt");
  CHECK(io::match_stops({stops[0]}, near, io::MatchBy::kName, "log.csv", "pts.txt").measurements.empty());
  // Two points for one stop.
  const auto twice = io::parse_tracker_export("A G P1 1 1 1\nB G P1 2 2 2\n", "pts.txt");
  CHECK_THROWS_WITH(io::match_stops(stops, twice, io::MatchBy::kName, "log.csv", "pts.txt"),
                    Contains("pts.txt:2") && Contains("a second point for stop 'P1' (the first on line 1)"));
  // By order: one point per stop; auto falls back to it where no name matches.
  const auto unnamed = io::parse_tracker_export("1 1 1\n2 2 2\n3 3 3\n", "pts.txt");
  r = io::match_stops(stops, unnamed, io::MatchBy::kAuto, "log.csv", "pts.txt");
  CHECK(r.matched_by == io::MatchBy::kOrder);
  CHECK(r.measurements[2].p_tracker_m == Vector3d::Constant(3e-3));
  const auto two = io::parse_tracker_export("1 1 1\n2 2 2\n", "pts.txt");
  CHECK_THROWS_WITH(io::match_stops(stops, two, io::MatchBy::kOrder, "log.csv", "pts.txt"), Contains("2 points for the 3 stops of log.csv"));
}
