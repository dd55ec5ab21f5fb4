#include "pa10/io/robot_io.hpp"
#include "pa10/io/tool_io.hpp"
#include "pa10/compensator/errors.hpp"
#include "test_util.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <regex>

using namespace pa10;

namespace {
const char* kGood = R"(name: test
convention: standard_dh
joints:
  - {theta_deg: 0, d: 0.317, a: 0, alpha_deg: -90, lower_deg: -177, upper_deg: 177, gear_ratio: 160}
  - {theta_deg: 0, d: 0.0, a: 0, alpha_deg: 90, lower_deg: -94, upper_deg: 94, gear_ratio: 160}
  - {theta_deg: 0, d: 0.450, a: 0, alpha_deg: -90, lower_deg: -174, upper_deg: 174, gear_ratio: 120}
  - {theta_deg: 0, d: 0.0, a: 0, alpha_deg: 90, lower_deg: -137, upper_deg: 137, gear_ratio: 120}
  - {theta_deg: 0, d: 0.480, a: 0, alpha_deg: -90, lower_deg: -255, upper_deg: 255, gear_ratio: 100}
  - {theta_deg: 0, d: 0.0, a: 0, alpha_deg: 90, lower_deg: -165, upper_deg: 165, gear_ratio: 100}
  - {theta_deg: 0, d: 0.070, a: 0, alpha: 0, lower_deg: -255, upper_deg: 255, gear_ratio: 100}
base_in_tracker: {x: 1, y: 2, z: 3, roll: 0, pitch: 0, yaw_deg: 90}
reflector_in_flange: {x: 0, y: 0, z: 0.1}
)";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  REQUIRE(pos != std::string::npos);
  return s.replace(pos, from.size(), to);
}

/// Parse and expect a FileError whose message names the line and the field.
void expect_error(const std::string& text, int line, const std::string& field_part) {
  try {
    io::parse_robot_yaml(text, "bad.yaml");
    FAIL("no error raised");
  } catch (const FileError& e) {
    INFO(e.what());
    CHECK(e.file() == "bad.yaml");
    CHECK(e.line() == line);
    CHECK(std::string(e.what()).find(field_part) != std::string::npos);
    CHECK(std::string(e.what()).rfind("bad.yaml:" + std::to_string(line) + ":", 0) == 0);
  }
}
}  // namespace

TEST_CASE("shipped robot descriptions load with the documented values", "[robot]") {
  const auto pa10 = test::pa10_robot();
  CHECK(pa10.name == "PA10-7C");
  CHECK(pa10.joints[0].d_m == Approx(0.317));
  CHECK(pa10.joints[2].d_m == Approx(0.450));
  CHECK(pa10.joints[4].d_m == Approx(0.480));
  CHECK(pa10.joints[6].d_m == Approx(0.070));
  CHECK(pa10.joints[0].alpha_rad == Approx(-std::numbers::pi / 2));
  CHECK(pa10.joints[1].alpha_rad == Approx(std::numbers::pi / 2));
  CHECK(pa10.joints[6].alpha_rad == 0.0);
  CHECK(pa10.joints[3].upper_rad == Approx(137.0 * std::numbers::pi / 180));
  const auto mot = test::motoman_robot();
  CHECK(mot.joints[1].d_m == Approx(1.4159));
  CHECK(mot.joints[2].a_m == Approx(0.614));
  CHECK(mot.joints[0].alpha_rad == Approx(-15.0 * std::numbers::pi / 180));
  CHECK(mot.reflector_in_flange_m.z() == Approx(0.25));
}

TEST_CASE("a robot description round-trips through YAML", "[robot]") {
  const auto a = test::pa10_robot();
  const auto b = io::parse_robot_yaml(io::robot_to_yaml(a), "roundtrip");
  CHECK(a.nominal_parameters() == b.nominal_parameters());
  CHECK(a.lower_limits() == b.lower_limits());
  CHECK(a.reference_posture_rad == b.reference_posture_rad);
  // With tolerances (Motoman right ships them).
  const auto c = io::load_robot_yaml(test::source_path("robots/motoman-right.yaml"));
  REQUIRE(c.tolerances.present());
  CHECK(c.tolerances.unmodelled_m == Approx(0.0015));
  CHECK(c.tolerances.base_angle_rad == Approx(0.005));
  const auto d = io::parse_robot_yaml(io::robot_to_yaml(c), "roundtrip");
  CHECK(d.tolerances.dh_length_m == c.tolerances.dh_length_m);
  CHECK(d.tolerances.unmodelled_m == c.tolerances.unmodelled_m);
  CHECK(c.tolerances.unmodelled_length_m > 0);  // and the unmodelled error as a smooth field
  CHECK(d.tolerances.unmodelled_length_m == c.tolerances.unmodelled_length_m);
  CHECK(d.tolerances.unmodelled_nugget == c.tolerances.unmodelled_nugget);
  CHECK(!a.tolerances.present());
}

TEST_CASE("bad robot descriptions are rejected naming file, line and field", "[robot]") {
  REQUIRE_NOTHROW(io::parse_robot_yaml(kGood, "good.yaml"));
  SECTION("a joint fewer is a 6-joint arm; its reference posture must list 6") {
    std::string t = kGood;
    const auto pos = t.find("  - {theta_deg: 0, d: 0.070");
    t.erase(pos, t.find('\n', pos) - pos + 1);
    CHECK(io::parse_robot_yaml(t, "six.yaml").joint_count() == 6);
    expect_error(t + "reference_posture: [0, 0, 0, 0, 0, 0, 0]\n", 12, "expected a list of 6 joint values");
  }
  SECTION("unknown joint type") { expect_error(replace(kGood, "{theta_deg: 0, d: 0.450", "{type: screw, theta_deg: 0, d: 0.450"), 6, "joints[3].type: unknown joint type 'screw'"); }
  SECTION("beta on a standard-DH joint") { expect_error(replace(kGood, "d: 0.450, a: 0,", "d: 0.450, a: 0, beta: 0.1,"), 6, "joints[3].beta: only the hayati convention"); }
  SECTION("placement keys on a DH joint") { expect_error(replace(kGood, "d: 0.450, a: 0,", "d: 0.450, a: 0, xyz: [0, 0, 0],"), 6, "belong to the placement convention"); }
  SECTION("locked value outside the limits") { expect_error(replace(kGood, "lower_deg: -94, upper_deg: 94,", "lower_deg: -94, upper_deg: 94, locked: true, value_deg: 100,"), 5, "joints[2].value: outside the joint limits"); }
  SECTION("compliance on a locked joint") {
    expect_error(replace(kGood, "lower_deg: -94, upper_deg: 94,", "lower_deg: -94, upper_deg: 94, locked: true,") + "compliance: [2, 4]\n", 13,
                 "compliance[1]: joint 2 is locked");
  }
  SECTION("compliance joints not increasing") { expect_error(std::string(kGood) + "compliance: [4, 2]\n", 13, "compliance[2]: joint numbers must increase"); }
  SECTION("compliance beyond the chain") { expect_error(std::string(kGood) + "compliance: [8]\n", 13, "compliance[1]: not a joint number 1..7"); }
  SECTION("too many joints (9; at most 8)") {
    const std::string j = "  - {d: 0, a: 0, alpha: 0, lower: -1, upper: 1, gear_ratio: 1}\n";
    expect_error(replace(kGood, "base_in_tracker", j + j + "base_in_tracker"), 4, "expected 1 to 8 joints, got 9");
  }
  SECTION("NaN") { expect_error(replace(kGood, "d: 0.450", "d: .nan"), 6, "joints[3].d"); }
  SECTION("text in a number") { expect_error(replace(kGood, "a: 0, alpha_deg: 90, lower_deg: -137", "a: abc, alpha_deg: 90, lower_deg: -137"), 7, "joints[4].a"); }
  SECTION("limits reversed") {
    expect_error(replace(kGood, "lower_deg: -94, upper_deg: 94", "lower_deg: 94, upper_deg: -94"), 5,
                 "limits reversed");
  }
  SECTION("unknown key") { expect_error(replace(kGood, "gear_ratio: 160}", "gear_ratio: 160, inertia: 3}"), 4, "joints[1].inertia: unknown key"); }
  SECTION("unknown top-level key") { expect_error(std::string(kGood) + "colour: red\n", 13, "colour: unknown key"); }
  SECTION("missing field") { expect_error(replace(kGood, "d: 0.480, ", ""), 8, "joints[5].d: missing"); }
  SECTION("angle given twice") { expect_error(replace(kGood, "alpha: 0,", "alpha: 0, alpha_deg: 0,"), 10, "given both"); }
  SECTION("non-positive gear ratio") { expect_error(replace(kGood, "gear_ratio: 120}", "gear_ratio: 0}"), 6, "gear_ratio: must be > 0"); }
  SECTION("unknown convention") { expect_error(replace(kGood, "standard_dh", "craig_dh"), 2, "convention: unsupported 'craig_dh'"); }
  SECTION("YAML syntax error") { expect_error(replace(kGood, "reflector_in_flange: {", "reflector_in_flange: {{"), 12, "YAML syntax"); }
  // Found by fuzz/fuzz_yaml_loaders: a key or a name that is not a plain scalar escaped as a
  // yaml-cpp exception (std::terminate in the programs); now a FileError naming the line.
  SECTION("a mapping as a key (fuzzer)") { expect_error("{{a: 1}: 2}\n", 1, "keys must be plain names"); }
  SECTION("tolerances: a key missing, a value <= 0, an unknown key") {
    const std::string tol = "tolerances: {dh_length: 0.0005, dh_angle: 0.0005, base_length: 0.002, base_angle: 0.005, reflector: 0.001";
    expect_error(std::string(kGood) + tol + "}\n", 13, "tolerances.unmodelled: missing");
    expect_error(std::string(kGood) + tol + ", unmodelled: 0}\n", 13, "tolerances.unmodelled: must be > 0");
    expect_error(std::string(kGood) + tol + ", unmodelled: 0.001, mass: 1}\n", 13, "tolerances.mass: unknown key");
    expect_error(std::string(kGood) + tol + ", unmodelled: 0.001, unmodelled_nugget: 0.2}\n", 13,
                 "tolerances.unmodelled_nugget: needs tolerances.unmodelled_length");
    expect_error(std::string(kGood) + tol + ", unmodelled: 0.001, unmodelled_length: 0.4, unmodelled_nugget: 1.5}\n", 13,
                 "tolerances.unmodelled_nugget: must be in [0, 1]");
    expect_error(std::string(kGood) + tol + ", unmodelled: 0.001, unmodelled_length: -0.4}\n", 13,
                 "tolerances.unmodelled_length: must be > 0");
    REQUIRE_NOTHROW(io::parse_robot_yaml(std::string(kGood) + tol + ", unmodelled: 0.001}\n", "good.yaml"));
  }
  SECTION("a list as the name") { expect_error(replace(kGood, "name: ", "name: [a, b] #"), 1, "bad value"); }
}

TEST_CASE("a missing robot file is reported by name", "[robot]") {
  CHECK_THROWS_WITH(io::load_robot_yaml("/nonexistent/robot.yaml"),
                    Catch::Contains("/nonexistent/robot.yaml"));
}

TEST_CASE("link masses: mass >= 0 in kg and com only with a mass and gravity a non-zero 3-vector and all of it written back as read", "[robot]") {
  const std::string good = replace(kGood, "gear_ratio: 160}", "gear_ratio: 160, mass: 3.5, com: [0.1, 0, 0.02]}");
  const auto r = io::parse_robot_yaml(good + "gravity: [0, 0, -9.80665]\n", "m.yaml");
  CHECK(r.joints[0].mass_kg == 3.5);
  CHECK(r.joints[0].com_m == Vector3d(0.1, 0, 0.02));
  CHECK(r.gravity_base == Vector3d(0, 0, -9.80665));
  const auto back = io::parse_robot_yaml(io::robot_to_yaml(r), "back.yaml");
  CHECK(back.joints[0].mass_kg == 3.5);
  CHECK(back.joints[0].com_m == Vector3d(0.1, 0, 0.02));
  CHECK(back.gravity_base == r.gravity_base);
  CHECK(back.structure() == r.structure());
  expect_error(replace(kGood, "gear_ratio: 160}", "gear_ratio: 160, mass: -1}"), 4, "joints[1].mass: must be >= 0");
  expect_error(replace(kGood, "gear_ratio: 160}", "gear_ratio: 160, com: [0, 0, 0]}"), 4, "a centre of mass without its link's mass");
  expect_error(std::string(kGood) + "gravity: [0, 0]\n", 13, "gravity: expected [gx, gy, gz]");
}

TEST_CASE("tool file: reflectors and a probe read, every error named by file, line and key", "[robot_io][tool]") {
  const auto t = io::parse_tool_yaml("reflectors:\n  - {smr: 2, offset_mm: [0, 60, 80]}\n  - {smr: 1, offset_mm: [60, 0, 80]}\n"
                                     "probe:\n  rpy_rad: [0, 0, 1.5707963267948966]\n",
                                     "t.yaml");
  REQUIRE(t.smr == std::vector<int>{1, 2});  // ascending, as the calibration keeps them
  CHECK((t.offset_m[0] - Vector3d(0.06, 0, 0.08)).norm() < 1e-15);
  CHECK((t.offset_m[1] - Vector3d(0, 0.06, 0.08)).norm() < 1e-15);
  CHECK(t.probe);
  CHECK((t.R_flange_probe * Vector3d::UnitX() - Vector3d::UnitY()).norm() < 1e-12);
  const auto shipped = io::load_tool_yaml(std::string(PA10_SOURCE_DIR) + "/robots/tools/pa10-three-smr.yaml");
  CHECK(shipped.smr.size() == 2);
  CHECK(io::load_tool_yaml(std::string(PA10_SOURCE_DIR) + "/robots/tools/pa10-tmac.yaml").probe);
  auto error_of = [](const std::string& text) {
    try {
      (void)io::parse_tool_yaml(text, "t.yaml");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(error_of("reflectors:\n  - {smr: 0, offset_mm: [1, 2, 3]}\n"), Catch::Contains("t.yaml:2") && Catch::Contains("smr"));
  CHECK_THAT(error_of("reflectors:\n  - {smr: 1, offset_mm: [1, 2, 3]}\n  - {smr: 1, offset_mm: [1, 2, 3]}\n"), Catch::Contains("twice"));
  CHECK_THAT(error_of("reflectors:\n  - {smr: 1, offset_mm: [1, 2]}\n"), Catch::Contains("offset_mm") && Catch::Contains("3 numbers"));
  CHECK_THAT(error_of("reflectors:\n  - {smr: 1, offset: [1, 2, 3]}\n"), Catch::Contains("offset_mm"));
  CHECK_THAT(error_of("probe:\n  rpy: [0, 0, 0]\n"), Catch::Contains("probe.rpy") && Catch::Contains("unknown"));
  CHECK_THAT(error_of("nests: []\n"), Catch::Contains("t.yaml:1") && Catch::Contains("unknown key"));
  CHECK_THAT(error_of("reflectors:\n  - {smr: x, offset_mm: [1, 2, 3]}\n"), Catch::Contains("integer"));
}
