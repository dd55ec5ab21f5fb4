#include "pa10/io/csv.hpp"
#include "pa10/compensator/errors.hpp"

#include "test_util.hpp"

#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>
#include <sstream>

using namespace pa10;

namespace {
io::CsvTable parse(const std::string& s) {
  std::istringstream in(s);
  return io::parse_csv(in, "m.csv");
}
const std::string kHeader = "q1_rad,q2_rad,q3_rad,q4_rad,q5_rad,q6_rad,q7_rad,x_mm,y_mm,z_mm\n";

void expect_line_error(const std::string& text, int line, const std::string& part) {
  try {
    io::measurements_from(parse(text), test::pa10_robot());
    FAIL("accepted a broken file");
  } catch (const FileError& e) {
    INFO(e.what());
    CHECK(e.line() == line);
    CHECK(std::string(e.what()).find(part) != std::string::npos);
  }
}
}  // namespace

TEST_CASE("measurement CSV: comments, extra columns, units", "[csv]") {
  const auto t = parse("# a comment\npose_id,label," + kHeader +
                       "7,left,0,0.1,0.2,0.3,0.4,0.5,0.6,1000,-2000.5,3.25\n\n# end\n");
  const auto m = io::measurements_from(t, test::pa10_robot());
  REQUIRE(m.size() == 1);
  CHECK(m[0].line == 3);
  CHECK(m[0].q_rad[6] == 0.6);
  CHECK(m[0].p_tracker_m.x() == Approx(1.0));
  CHECK(m[0].p_tracker_m.y() == Approx(-2.0005));
}

TEST_CASE("broken measurement files are rejected with their line number", "[csv]") {
  const std::string ok = "0,0,0,0,0,0,0,1,2,3\n";
  expect_line_error(kHeader + ok + "0,0,0,0,0,0,0,1,2\n", 3, "9 fields");
  expect_line_error(kHeader + ok + ok + "0,0,0,nan,0,0,0,1,2,3\n", 4, "q4_rad");
  expect_line_error(kHeader + "0,0,0,0,0,0,0,1,abc,3\n", 2, "y_mm: not a number: 'abc'");
  expect_line_error(kHeader + "0,0,0,0,0,0,0,1,2e,3\n", 2, "not a number");
  expect_line_error(kHeader + "0,0,0,0,0,0,0,1,,3\n", 2, "not a number");
  expect_line_error(kHeader + "0,0,0,0,0,0,0,1,inf,3\n", 2, "not finite");
  expect_line_error("q1_rad,q1_rad\n", 1, "duplicate column");
  expect_line_error("# only a comment\n", 1, "no header");
  expect_line_error("q1_rad,q2_rad,q3_rad,q4_rad,q5_rad,q6_rad,x_mm,y_mm,z_mm\n" + std::string("0,0,0,0,0,0,1,2,3\n"), 1,
                    "q7_rad: required column missing");
}

TEST_CASE("measurement CSV written and read back is identical to 1e-9", "[csv]") {
  const std::string path = "/tmp/pa10_test_csv_" + std::to_string(::getpid()) + ".csv";
  std::vector<io::Measurement> m(3);
  for (int i = 0; i < 3; ++i) {
    m[i].q_rad = Vector7d::Constant(0.123456789 * (i + 1));
    m[i].p_tracker_m = Vector3d(1.23456789, -2.5 * i, 0.001);
  }
  io::write_measurements(path, m, "test");
  const auto back = io::measurements_from(io::read_csv(path), test::pa10_robot());
  REQUIRE(back.size() == 3);
  for (int i = 0; i < 3; ++i) {
    CHECK((back[i].q_rad - m[i].q_rad).norm() < 1e-9);
    CHECK((back[i].p_tracker_m - m[i].p_tracker_m).norm() < 1e-9);
  }
  std::remove(path.c_str());
}
