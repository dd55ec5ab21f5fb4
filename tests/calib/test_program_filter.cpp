// Compensated robot programs (issue 36): URScript read for its targets and written back literal
// by literal; the filter on a UR5e twin, executed by the nominal IK as the controller would.
#include "pa10/calib/program_filter.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/compensator/rotation.hpp"
#include "pa10/io/import.hpp"
#include "pa10/io/robot_program.hpp"
#include "validation_util.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>

using namespace pa10;

namespace {

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

RobotDescription shipped_ur5e() { return io::load_robot_yaml(test::source_path("robots/ur5e.yaml")); }

/// The calibration that says the arm is its nominal model (registered): what the filter must
/// leave alone.
io::Calibration identity_of(io::Calibration c) {
  c.parameters = c.nominal_registered;
  c.method = "geometric";
  c.residual.reset();
  c.temporal_residual.reset();
  c.network.reset();
  return c;
}

}  // namespace

TEST_CASE("URScript: targets found as Polyscope writes them, literals in calls, qnear, set_tcp, computed targets named",
          "[program][urscript]") {
  const std::string text =
      "def prog():\n"
      "  # movel(p[9, 9, 9, 0, 0, 0]) in a comment is not a target\n"
      "  set_tcp(p[0, 0, 0.1, 0, 0, 0])\n"
      "  global A_p=p[-0.5, -0.2, 0.3, 2.2, 2.2, 0]\n"
      "  global A_q=[0.1, -1.4, 1.4, -1.57, -1.57, 0]\n"
      "  s = \"movel(p[1, 2, 3, 4, 5, 6])\"\n"
      "  movej(get_inverse_kin(A_p, qnear=A_q), a=1.4, v=1.05)\n"
      "  movel(p[-0.4,-0.1,0.35,2.6,1.7,0], a=1.2, v=0.25)\n"
      "  movel(A_p)\n"
      "  movej([0, -1.5708, 1.5708, -1.5708, -1.5708, 0], r=0.01)\n"
      "  movel(pose_trans(A_p, p[0, 0, -0.05, 0, 0, 0]))\n"
      "  movec(p[-0.45, 0, 0.3, 2.2, 2.2, 0], A_p)\n"
      "end\n";
  const io::RobotProgram p = io::parse_urscript(text, "t.script");
  // set_tcp, A_p (used three times: one target), the inline movel, the joint movej, movec's via.
  REQUIRE(p.items.size() == 5);
  CHECK(p.items[0].kind == io::ProgramItem::Kind::kTool);
  CHECK(p.items[0].pose.translation().z() == Approx(0.1));
  const io::ProgramItem& a = p.items[1];
  CHECK(a.kind == io::ProgramItem::Kind::kPose);
  CHECK(a.name == "A_p");
  CHECK(a.command == "movej");
  CHECK(a.line == 4);
  CHECK(a.seed == std::vector<double>{0.1, -1.4, 1.4, -1.57, -1.57, 0});
  CHECK(text.substr(a.begin, a.end - a.begin) == "p[-0.5, -0.2, 0.3, 2.2, 2.2, 0]");
  CHECK(a.rotation_vector.isApprox(Vector3d(2.2, 2.2, 0)));
  CHECK(p.items[2].separator == ",");
  CHECK(p.items[2].line == 8);
  CHECK(p.items[3].kind == io::ProgramItem::Kind::kJoints);
  CHECK(p.items[3].joints.size() == 6);
  CHECK(p.items[4].command == "movec");
  REQUIRE(p.gaps.size() == 1);
  CHECK(p.gaps[0].line == 11);
  CHECK(p.gaps[0].why.find("pose_trans(A_p, p[0, 0, -0.05, 0, 0, 0])") != std::string::npos);
  // Errors with the line.
  CHECK_THROWS_WITH(io::parse_urscript("movel(p[1, 2, 3])\n", "b.script"), Catch::Contains("b.script:1") && Catch::Contains("6 values"));
  CHECK_THROWS_WITH(io::parse_urscript("x = 1\nmovel(p[1, 2, 3, 4, 5, 6]\n", "c.script"), Catch::Contains("c.script:2"));
  CHECK_THROWS_WITH(io::parse_urscript("popup(\"no end)\n", "d.script"), Catch::Contains("d.script:1") && Catch::Contains("not closed"));
  CHECK_THROWS_WITH(io::program_format_of("prog.txt"), Catch::Contains("prog.txt") && Catch::Contains(".script"));
  // The literal writer keeps the branch of the rotation vector it is given.
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation_exp(Vector3d(0, 0, 3.1));
  CHECK(io::urscript_pose(T, Vector3d(0, 0, 3.1)) == "p[0.0000000, 0.0000000, 0.0000000, 0.0000000, 0.0000000, 3.1000000]");
  CHECK(io::urscript_pose(T, Vector3d(0, 0, -3.1)) == "p[0.0000000, 0.0000000, 0.0000000, 0.0000000, 0.0000000, -3.1831853]");
}

TEST_CASE("filter: an identity calibration gives the sample program back byte for byte, and the twin's calibration rewrites only its targets",
          "[program][filter]") {
  const RobotDescription robot = shipped_ur5e();
  const vcan::DigitalTwin twin(robot, test::twin_config(robot, 4));
  const io::Calibration cal = test::calibrated(robot, twin, "residual", 2);
  const std::string path = test::source_path("programs/ur5e_pick_place.script");
  const io::RobotProgram prog = io::read_program(path);
  {
    const calib::ProgramCorrector identity(identity_of(cal));
    const auto r = calib::filter_program(prog, identity);
    CHECK(r.refused == 0);
    CHECK(r.targets.size() == 7);
    CHECK(r.text() == prog.text());
    // The sample's poses as a CSV program (mm, quaternions, a name and a speed column): the same.
    std::string csv = "# the sample's poses\nname,x_mm,y_mm,z_mm,qw,qx,qy,qz,speed_mm_s\n";
    for (const auto& x : prog.items) {
      if (x.kind != io::ProgramItem::Kind::kPose) continue;
      const Eigen::Quaterniond qq(x.pose.linear());
      char b[200];
      std::snprintf(b, sizeof b, "\"%s, line %d\",%.4f,%.4f,%.4f,%.9f,%.9f,%.9f,%.9f,250\r\n", x.name.c_str(), x.line, x.pose.translation().x() * 1e3,
                    x.pose.translation().y() * 1e3, x.pose.translation().z() * 1e3, qq.w(), qq.x(), qq.y(), qq.z());
      csv += b;
    }
    const io::RobotProgram cp = io::parse_program_csv(csv, "sample.csv");
    CHECK(cp.items.size() == 5);
    calib::ProgramFilterOptions fo;
    fo.T_flange_tcp = prog.items[0].pose;  // the sample's set_tcp
    const auto rc = calib::filter_program(cp, identity, fo);
    CHECK(rc.refused == 0);
    CHECK(rc.text() == csv);
  }
  const calib::ProgramCorrector corrector(cal);
  const auto r = calib::filter_program(prog, corrector);
  CHECK(r.refused == 0);
  CHECK(r.gaps.size() == 1);
  // Only the literals changed: the text outside every target's literal is the same, byte for byte.
  auto outside_targets = [](const io::RobotProgram& p) {
    auto items = p.items;
    std::sort(items.begin(), items.end(), [](const auto& a, const auto& b) { return a.begin < b.begin; });
    std::string kept;
    std::size_t at = 0;
    for (const auto& x : items) {
      if (x.kind == io::ProgramItem::Kind::kTool) continue;
      kept += p.text().substr(at, x.begin - at);
      at = x.end;
    }
    return kept + p.text().substr(at);
  };
  const io::RobotProgram out = io::parse_urscript(r.text(), "out.script");
  REQUIRE(out.items.size() == prog.items.size());
  CHECK(outside_targets(prog) == outside_targets(out));
  for (const auto& t : r.targets) {
    INFO("line " << t.item.line << ": " << calib::to_string(t.result.status) << " " << t.result.detail);
    CHECK(t.rewritten);
    CHECK(t.result.correction_m > 1e-4);
    CHECK(t.result.correction_m < 0.02);
  }
  // A joint list of the wrong length is named with its line.
  const io::RobotProgram bad = io::parse_urscript("movej([0, 1, 2])\n", "bad.script");
  CHECK_THROWS_WITH(calib::filter_program(bad, corrector), Catch::Contains("bad.script:1") && Catch::Contains("6 joints"));
}

namespace {

struct TwinRun {
  double before_mm = 0, after_mm = 0, own_mm = 0, before_mrad = 0, after_mrad = 0;
  int refused = 0;
};

/// The tool is rigid with the reflectors: on the twin it moves with them, from their nominal
/// places to their true ones (the rigid motion of the nests, flange frame; one reflector: its shift).
Eigen::Isometry3d true_tool_motion(const RobotDescription& robot, const vcan::DigitalTwin& twin) {
  const Vector3d n0 = robot.reflector_in_flange_m, t0 = twin.true_parameters().segment<3>(robot.structure().reflector());
  const io::Tool &nom = twin.nominal_tool(), &truth = twin.true_tool();
  if (nom.probe) {  // the probe turned on the flange about its centre, the reflector
    Eigen::Isometry3d B = Eigen::Isometry3d::Identity();
    B.linear() = truth.R_flange_probe * nom.R_flange_probe.transpose();
    B.translation() = t0 - B.linear() * n0;
    return B;
  }
  if (nom.smr.size() < 2) return Eigen::Isometry3d(Eigen::Translation3d(t0 - n0));
  Eigen::Matrix3Xd a(3, static_cast<Eigen::Index>(nom.smr.size()) + 1), b(3, a.cols());
  a.col(0) = n0;
  b.col(0) = t0;
  for (std::size_t k = 0; k < nom.smr.size(); ++k) {
    a.col(static_cast<Eigen::Index>(k) + 1) = nom.offset_m[k];
    b.col(static_cast<Eigen::Index>(k) + 1) = truth.offset_m[static_cast<std::size_t>(truth.index_of(nom.smr[k]))];
  }
  return Eigen::Isometry3d(Eigen::umeyama(a, b, false));
}

/// The 50 targets (base frame) as a program in `format` (module.., its files).
std::vector<io::ProgramSource> fifty_program(io::ProgramFormat format, const std::vector<Eigen::Isometry3d>& targets,
                                             const Eigen::Isometry3d& tcp, const Eigen::Isometry3d& wobj,
                                             const calib::ProgramCorrector& corrector, const JointVector& reference) {
  char b[512];
  switch (format) {
    case io::ProgramFormat::kUrScript: {
      const Vector3d rv = rotation_log(tcp.linear());
      std::snprintf(b, sizeof b, "def prog():\n  set_tcp(p[%.6f, %.6f, %.6f, %.6f, %.6f, %.6f])\n", tcp.translation().x(),
                    tcp.translation().y(), tcp.translation().z(), rv.x(), rv.y(), rv.z());
      std::string text = b;
      for (const auto& T : targets) text += "  movel(" + io::urscript_pose(T, rotation_log(T.linear())) + ", a=1.2, v=0.25)\n";
      return {{"fifty.script", text + "end\n"}};
    }
    case io::ProgramFormat::kRapid: {
      const Eigen::Quaterniond qt(tcp.linear()), qw(wobj.linear());
      std::snprintf(b, sizeof b,
                    "MODULE Fifty\n  PERS tooldata tTool:=[TRUE,[[%.6f,%.6f,%.6f],[%.9f,%.9f,%.9f,%.9f]],[1,[0,0,50],[1,0,0,0],0,0,0]];\n"
                    "  PERS wobjdata wObj:=[FALSE,TRUE,\"\",[[%.6f,%.6f,%.6f],[%.9f,%.9f,%.9f,%.9f]],[[0,0,0],[1,0,0,0]]];\n"
                    "  PROC main()\n",
                    tcp.translation().x() * 1e3, tcp.translation().y() * 1e3, tcp.translation().z() * 1e3, qt.w(), qt.x(), qt.y(), qt.z(),
                    wobj.translation().x() * 1e3, wobj.translation().y() * 1e3, wobj.translation().z() * 1e3, qw.w(), qw.x(), qw.y(), qw.z());
      std::string text = b;
      for (const auto& T : targets) {
        const Eigen::Isometry3d in_wobj = wobj.inverse() * T;
        text += "    MoveL [" + io::rapid_pose(in_wobj, Eigen::Quaterniond(in_wobj.linear()), ",", ",") +
                ",[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]], v500, z10, tTool\\WObj:=wObj;\n";
      }
      return {{"fifty.mod", text + "  ENDPROC\nENDMODULE\n"}};
    }
    case io::ProgramFormat::kKrl: {
      auto frame = [&](const Eigen::Isometry3d& T) {
        const Vector3d p = T.translation() * 1e3, abc = io::krl_abc(T.linear()) * 180 / std::numbers::pi;
        std::snprintf(b, sizeof b, "{X %.4f,Y %.4f,Z %.4f,A %.5f,B %.5f,C %.5f", p.x(), p.y(), p.z(), abc.x(), abc.y(), abc.z());
        return std::string(b);
      };
      const std::string config = "DEFDAT $CONFIG\nDECL FRAME TOOL_DATA[16]\nTOOL_DATA[1]=" + frame(tcp) + "}\nBASE_DATA[1]=" + frame(wobj) +
                                 "}\nENDDAT\n";
      std::string src = "DEF fifty( )\n  $TOOL=TOOL_DATA[1]\n  BAS(#BASE, 1)\n", dat = "DEFDAT fifty\n";
      JointVector q = reference;
      for (std::size_t i = 0; i < targets.size(); ++i) {
        q = corrector.pose_target(targets[i], tcp, q).q_nominal_rad;
        int turn = 0;
        for (int j = 0; j < 6; ++j) turn |= (q[j] < 0 ? 1 : 0) << j;
        const std::string p = "XP" + std::to_string(i + 1);
        src += "  LIN " + p + " C_DIS\n";
        dat += "DECL E6POS " + p + "=" + frame(wobj.inverse() * targets[i]) + ",S 2,T " + std::to_string(turn) + ",E1 0.0,E2 0.0}\n";
      }
      return {{"fifty.src", src + "END\n"}, {"fifty.dat", dat + "ENDDAT\n"}, {"$config.dat", config, true}};
    }
    case io::ProgramFormat::kInform: {
      // The robot frame (POSTYPE ROBOT), a tool file the filter's --tcp stands for.
      std::string text = "/JOB\r\n//NAME FIFTY\r\n//POS\r\n///NPOS 50,0,0,0,0,0\r\n///TOOL 1\r\n///POSTYPE ROBOT\r\n///RECTAN\r\n"
                         "///RCONF 0,0,0,0,0,0,0,0\r\n";
      std::string inst = "//INST\r\n///DATE 2026/12/25 00:00\r\n///ATTR SC,RW\r\n///GROUP1 RB1\r\nNOP\r\n";
      for (std::size_t i = 0; i < targets.size(); ++i) {
        const Vector3d p = targets[i].translation() * 1e3, abc = io::krl_abc(targets[i].linear()) * 180 / std::numbers::pi;
        std::snprintf(b, sizeof b, "C%05zu=%.3f,%.3f,%.3f,%.4f,%.4f,%.4f\r\n", i, p.x(), p.y(), p.z(), abc[2], abc[1], abc[0]);
        text += b;
        std::snprintf(b, sizeof b, "MOVL C%05zu V=100.0 PL=0\r\n", i);
        inst += b;
      }
      return {{"fifty.jbi", text + inst + "END\r\n"}};
    }
    case io::ProgramFormat::kCsv: {
      std::string text = "# fifty poses\nname,x_mm,y_mm,z_mm,qw,qx,qy,qz,speed_mm_s\n";
      for (std::size_t i = 0; i < targets.size(); ++i) {
        const Vector3d p = targets[i].translation() * 1e3;
        const Eigen::Quaterniond q(targets[i].linear());
        std::snprintf(b, sizeof b, "P%zu,%.4f,%.4f,%.4f,%.9f,%.9f,%.9f,%.9f,250\n", i + 1, p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z());
        text += b;
      }
      return {{"fifty.csv", text}};
    }
  }
  return {};
}

/// 50 movel targets in the working box with the TCP `tcp`, orientations the reference posture's
/// turned by up to 30 degrees about a random axis; filtered, then both programs executed as the
/// controller would (the nominal IK from the previous posture) and the real TCP taken from the
/// twin, in the program's frame. `own`: the calibration's own error at the executed poses.
TwinRun fifty_movel(const RobotDescription& robot, const vcan::DigitalTwin& twin, const io::Calibration& cal,
                    const calib::ProgramCorrector& corrector, const Eigen::Isometry3d& tcp,
                    io::ProgramFormat format = io::ProgramFormat::kUrScript) {
  const auto box = calib::working_box(robot);
  const Eigen::Isometry3d ref = corrector.nominal_tcp(robot.reference_posture_rad, tcp);
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> n01(0.0, 1.0);
  // RAPID: the targets in a work object turned 10 degrees and moved, the tool a tooldata; KRL:
  // the same frame as BASE_DATA[1] and the tool as TOOL_DATA[1] of a $config.dat, the points in
  // the .dat with the Turn of the configuration the controller reaches them in; URScript: the
  // tool by set_tcp; CSV: the tool given to the filter.
  Eigen::Isometry3d wobj = Eigen::Isometry3d::Identity();
  wobj.translation() = Vector3d(0.05, -0.04, 0.03);
  wobj.linear() = rotation_exp(Vector3d(0, 0, 10.0 * std::numbers::pi / 180));
  std::vector<Eigen::Isometry3d> targets;
  for (int i = 0; i < 50; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    // The box is the reflector's; a TCP further out needs room: the middle 60 % of it.
    const Vector3d lo = box.lo_m + 0.2 * (box.hi_m - box.lo_m), hi = box.hi_m - 0.2 * (box.hi_m - box.lo_m);
    T.translation() = lo + (hi - lo).cwiseProduct(Vector3d(u(rng), u(rng), u(rng)));
    const Vector3d axis = Vector3d(n01(rng), n01(rng), n01(rng)).normalized();
    T.linear() = rotation_exp(axis * (u(rng) * 30.0 * std::numbers::pi / 180)) * ref.linear();
    targets.push_back(T);
  }
  const std::vector<io::ProgramSource> sources = fifty_program(format, targets, tcp, wobj, corrector, robot.reference_posture_rad);
  const io::ProgramLanguage& language = io::program_language(format);
  const io::RobotProgram prog = language.parse(sources);
  REQUIRE(prog.items.size() == (format == io::ProgramFormat::kUrScript ? 51 : 50));
  REQUIRE(prog.gaps.empty());
  calib::ProgramFilterOptions fo;
  fo.T_flange_tcp = tcp;  // CSV: the program declares none
  const auto r = calib::filter_program(prog, corrector, fo);
  std::vector<io::ProgramSource> out = r.files;
  for (const auto& s : sources) {
    if (s.reference) out.push_back(s);
  }
  const io::RobotProgram filtered = language.parse(out);
  REQUIRE(filtered.items.size() == prog.items.size());
  const Eigen::Isometry3d T_prog_tracker = calib::tracker_from_base(cal.nominal_registered).inverse();
  const Eigen::Isometry3d B = true_tool_motion(robot, twin);
  auto true_tcp = [&](const JointVector& q) { return T_prog_tracker * twin.true_flange_pose(q) * B * tcp; };
  TwinRun run;
  run.refused = r.refused;
  for (const auto& t : r.targets) {
    if (calib::refused(t.result.status)) {
      UNSCOPED_INFO("first refused: line " << t.item.line << ": " << calib::to_string(t.result.status) << ": " << t.result.detail);
      break;
    }
  }
  auto execute = [&](const io::RobotProgram& p, double& pos, double& rot, double* own) {
    JointVector q = robot.reference_posture_rad;
    for (std::size_t i = 0; i < p.items.size(); ++i) {
      if (p.items[i].kind == io::ProgramItem::Kind::kTool) continue;
      q = corrector.pose_target(p.items[i].frame * p.items[i].pose, tcp, q).q_nominal_rad;  // the controller's IK
      const Eigen::Isometry3d goal = prog.items[i].frame * prog.items[i].pose, got = true_tcp(q);
      pos += (got.translation() - goal.translation()).norm() * 1e3 / 50;
      rot += rotation_log(got.linear() * goal.linear().transpose()).norm() * 1e3 / 50;
      if (own) *own += (corrector.real_tcp(q, tcp).translation() - got.translation()).norm() * 1e3 / 50;
    }
  };
  execute(prog, run.before_mm, run.before_mrad, nullptr);
  execute(filtered, run.after_mm, run.after_mrad, &run.own_mm);
  return run;
}

/// A calibration from a campaign that covers a program's work: 150 poses in the box with the
/// wrist turned by up to 0.6 rad per joint from the reference posture's (the programs'
/// orientations vary by 30 degrees). `residual`: the method `auto` ships on these campaigns
/// (measured), fitted directly: auto's cross-validation of every method would take a minute of
/// the sanitizer suite.
io::Calibration wrist_campaign_calibration(const RobotDescription& robot, const vcan::DigitalTwin& twin, unsigned pose_seed,
                                           unsigned wrist_seed, unsigned noise_seed) {
  auto q = test::poses(robot, 150, pose_seed);
  std::mt19937_64 wr(wrist_seed);
  std::uniform_real_distribution<double> wrist(-0.6, 0.6);
  for (auto& x : q) {
    for (int j = 3; j < 6; ++j) x[j] += wrist(wr);
  }
  calib::CalibrateOptions co;
  co.method = "residual";
  return calib::calibrate(robot, test::campaign(twin, q, noise_seed, Eigen::Isometry3d::Identity()).m, co);
}

/// A TCP 150 mm out along the flange's z.
Eigen::Isometry3d out_tcp() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Vector3d(0, 0, 0.15);
  return T;
}

/// The default twin's errors (12 mm, 12 mrad per DH parameter: about ten times a real arm's)
/// make corrections beyond the bounds a real arm wants.
calib::PoseFilterOptions twin_bounds() {
  calib::PoseFilterOptions po;
  po.max_correction_m = 0.05;
  po.max_correction_rad = 0.15;
  return po;
}

/// The 50 targets with the TCP at the reflector in `format`, filtered and executed: the position
/// as good as the calibration there and a tenth of the unfiltered error; the orientation, one
/// reflector's, kept as the calibrated chain turns from the unfiltered posture (measured: -0.006 %
/// on the UR5e, +0.26 % on the IRB 140, +0.06 % on the KR 6: what the chain's rotations miss).
void check_fifty_at_reflector(const RobotDescription& robot, const vcan::DigitalTwin& twin, const io::Calibration& cal,
                              const calib::ProgramCorrector& corrector, io::ProgramFormat format, const std::string& label) {
  Eigen::Isometry3d at_reflector = Eigen::Isometry3d::Identity();
  at_reflector.translation() = robot.reflector_in_flange_m;
  const TwinRun a = fifty_movel(robot, twin, cal, corrector, at_reflector, format);
  std::printf("filter, %s, TCP at the reflector: %.3f -> %.3f mm (the calibration's own %.3f mm), %.3f -> %.3f mrad\n", label.c_str(),
              a.before_mm, a.after_mm, a.own_mm, a.before_mrad, a.after_mrad);
  CHECK(a.refused == 0);
  CHECK(a.after_mm <= 1.3 * a.own_mm);
  CHECK(a.after_mm <= 0.1 * a.before_mm);
  CHECK(a.after_mrad <= 1.01 * a.before_mrad);
}

}  // namespace

TEST_CASE("filter on the UR5e twin: 50 movel targets with orientations varied by 30 degrees, executed by the nominal IK",
          "[program][filter]") {
  const RobotDescription robot = shipped_ur5e();
  const vcan::DigitalTwin twin(robot, test::twin_config(robot, 6));
  const io::Calibration cal = wrist_campaign_calibration(robot, twin, 3, 4, 103);
  const calib::ProgramCorrector corrector(cal, twin_bounds());
  // The TCP at the reflector (a tool whose point the reflector marks): positions are what the
  // campaign measured.
  Eigen::Isometry3d at_reflector = Eigen::Isometry3d::Identity();
  at_reflector.translation() = robot.reflector_in_flange_m;
  const TwinRun a = fifty_movel(robot, twin, cal, corrector, at_reflector);
  std::printf("filter, UR5e twin, 50 movel, TCP at the reflector: %.3f -> %.3f mm (the calibration's own %.3f mm), %.3f -> %.3f mrad\n",
              a.before_mm, a.after_mm, a.own_mm, a.before_mrad, a.after_mrad);
  CHECK(a.refused == 0);
  CHECK(a.after_mm <= 1.3 * a.own_mm);
  CHECK(a.after_mm <= 0.1 * a.before_mm);
  // One reflector: the orientation kept as the calibrated chain turns from the unfiltered posture
  // (the arm's, but for what the chain's rotations miss: measured -0.006 % here, +0.26 % on the
  // IRB 140).
  CHECK(a.after_mrad <= 1.01 * a.before_mrad);
  // A TCP 150 mm out along the flange's z, 110 mm from the reflector: the orientation a
  // one-reflector campaign leaves (the flange's tilt about the reflector, which positions do not
  // show) moves it; the filter still does what the calibration says, and no worse in orientation.
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.translation() = Vector3d(0, 0, 0.15);
  const TwinRun b = fifty_movel(robot, twin, cal, corrector, out);
  std::printf("filter, UR5e twin, 50 movel, TCP 150 mm out: %.3f -> %.3f mm (the calibration's own %.3f mm), %.3f -> %.3f mrad\n",
              b.before_mm, b.after_mm, b.own_mm, b.before_mrad, b.after_mrad);
  CHECK(b.refused == 0);
  CHECK(b.after_mm <= 1.3 * b.own_mm);
  CHECK(b.after_mm < b.before_mm);
  CHECK(b.after_mrad <= 1.01 * b.before_mrad);
  // The same targets as a CSV of poses (mm, quaternions), the TCP given to the filter.
  check_fifty_at_reflector(robot, twin, cal, corrector, io::ProgramFormat::kCsv, "UR5e twin, CSV of 50 poses");
}

TEST_CASE("RAPID: robtargets, jointtargets, tooldata and wobjdata read as RobotStudio writes them, computed targets named",
          "[program][rapid]") {
  const io::RobotProgram p = io::read_program(test::source_path("programs/irb140_pick.mod"));
  CHECK(p.format == io::ProgramFormat::kRapid);
  // jHome (twice: one target), pApproach, pPick (in wTable), the inline MoveL, pPlace.
  REQUIRE(p.items.size() == 5);
  const io::ProgramItem& home = p.items[0];
  CHECK(home.kind == io::ProgramItem::Kind::kJoints);
  CHECK(home.name == "jHome");
  CHECK(home.joints == std::vector<double>{0, 20, -10, 0, 60, 0});
  CHECK(p.text().substr(home.begin, home.end - home.begin) == "[0,20,-10,0,60,0]");
  CHECK(home.tcp.translation().isApprox(Vector3d(0, 0, 0.12)));
  const io::ProgramItem& pick = p.items[2];
  CHECK(pick.name == "pPick");
  CHECK(pick.config == std::vector<int>{0, 0, 0, 0});
  CHECK(pick.frame.translation().isApprox(Vector3d(0.5, 0, 0.3)));
  CHECK((pick.frame * pick.pose).translation().isApprox(Vector3d(0.63063, 0, 0.45046)));
  CHECK(p.text().substr(pick.begin, pick.end - pick.begin) == "[130.63,0.00,150.46],[0.173648,0,0.984808,0]");
  CHECK(p.items[1].config == std::vector<int>{0, 0, -1, 0});
  CHECK(p.items[3].name.empty());
  REQUIRE(p.gaps.size() == 1);
  CHECK(p.gaps[0].line == 19);
  CHECK(p.gaps[0].why.find("Offs(pApproach,0,0,50)") != std::string::npos);
  // The writer: the quaternion keeps the literal's sign.
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Vector3d(0.1, -0.2, 0.3);
  CHECK(io::rapid_pose(T, Eigen::Quaterniond(-1, 0, 0, 0), ",", ",") ==
        "[100.0000,-200.0000,300.0000],[-1.000000000,0.000000000,0.000000000,0.000000000]");
  CHECK(io::rapid_joints({0.0, std::numbers::pi / 2, 0.25}, {false, false, true}, ", ") == "[0.00000, 90.00000, 250.00000]");
  // Errors with the line.
  CHECK_THROWS_WITH(io::parse_rapid("MODULE M\nPROC main()\nMoveL [[1,2],[1,0,0,0],[0,0,0,0],[9E9]], v100, z10, tool0;\nENDPROC\nENDMODULE\n", "m.mod"),
                    Catch::Contains("m.mod:3") && Catch::Contains("robtarget"));
  CHECK_THROWS_WITH(io::parse_rapid("MODULE M\nPROC main()\nMoveL p1, v100;\nENDPROC\nENDMODULE\n", "n.mod"),
                    Catch::Contains("n.mod:3") && Catch::Contains("a tool"));
  const io::RobotProgram unknown = io::parse_rapid("MODULE M\nCONST robtarget p1:=[[1,2,3],[1,0,0,0],[0,0,0,0],[9E9]];\n"
                                                   "PROC main()\nMoveL p1, v100, z10, tGun;\nENDPROC\nENDMODULE\n", "u.mod");
  // A declaration cut short at the end of the file (found by the fuzzer: read past the tokens).
  CHECK(io::parse_rapid("MODULE M\n  CONST robtarget pPick:=", "cut.mod").items.empty());
  REQUIRE(unknown.gaps.size() == 1);
  CHECK(unknown.gaps[0].why.find("tool `tGun` is not declared") != std::string::npos);
}

TEST_CASE("filter on the IRB 140 twin: a RAPID module of 50 MoveL targets in a work object, with a tooldata, executed by the nominal IK",
          "[program][filter][rapid]") {
  const RobotDescription robot = io::load_robot_yaml(test::source_path("robots/irb140.yaml"));
  const vcan::DigitalTwin twin(robot, test::twin_config(robot, 7));
  const io::Calibration cal = wrist_campaign_calibration(robot, twin, 5, 6, 105);
  const calib::ProgramCorrector corrector(cal, twin_bounds());
  check_fifty_at_reflector(robot, twin, cal, corrector, io::ProgramFormat::kRapid, "IRB 140 twin, RAPID, 50 MoveL in a work object");
  // The sample module: an identity calibration gives it back byte for byte.
  const io::RobotProgram sample = io::read_program(test::source_path("programs/irb140_pick.mod"));
  const calib::ProgramCorrector identity(identity_of(cal));
  CHECK(calib::filter_program(sample, identity).text() == sample.text());
}

TEST_CASE("KRL: points in the .dat and inline, tools and bases by inline forms, $TOOL, BAS and a $config.dat, computed targets named",
          "[program][krl]") {
  const std::string src_path = test::source_path("programs/kr6_pick.src");
  const io::RobotProgram p = io::read_program(src_path);
  CHECK(p.format == io::ProgramFormat::kKrl);
  REQUIRE(p.sources.size() == 2);  // the .src and the .dat beside it
  CHECK(p.sources[1].path.find("kr6_pick.dat") != std::string::npos);
  // XP1, XP2, XP3, the CIRC's XP4 and XP5 (in the .dat), the inline axis point (in the .src).
  REQUIRE(p.items.size() == 6);
  const io::ProgramItem& p1 = p.items[0];
  CHECK(p1.name == "XP1");
  CHECK(p1.source == 1);
  CHECK(p1.kind == io::ProgramItem::Kind::kPose);
  CHECK(p1.tool_ref == "TOOL_DATA[1]");  // no $config.dat: --tcp stands for it
  CHECK_FALSE(p1.has_tcp);
  CHECK(p1.has_frame);  // BASE_NO 0: the null frame
  CHECK(p1.config == std::vector<int>{2, 2});
  CHECK(p1.pose.translation().isApprox(Vector3d(0.58767, -0.103622, 0.350882)));
  CHECK(p.sources[1].text.substr(p1.begin, p1.end - p1.begin).rfind("{X 587.670,Y -103.622", 0) == 0);
  CHECK(p.items[3].command == "CIRC");
  CHECK(p.items[4].name == "XP5");
  const io::ProgramItem& axes = p.items[5];
  CHECK(axes.kind == io::ProgramItem::Kind::kJoints);
  CHECK(axes.source == 0);
  CHECK(axes.joints == std::vector<double>{5, -60, 100, 0, 50, 0});
  CHECK(axes.joint_units == io::JointUnits::kDeg);
  // XHOME (the controller's, in $config.dat: not read here) and XP2:{X -50} (computed).
  REQUIRE(p.gaps.size() == 2);
  CHECK(p.gaps[0].line == 25);  // PTP XHOME, moved with the tool FHOME names
  CHECK(p.gaps[0].why.find("FDAT_ACT = FHOME (line 22), which no file read declares") != std::string::npos);
  CHECK(p.gaps[1].why.find("XP2:{X -50}") != std::string::npos);
  CHECK(p.where(p.gaps[1].source, p.gaps[1].line) == src_path + ":44");
  // With the controller's $config.dat: TOOL_DATA[1] is known, and XHOME is named as declared
  // there (read, never rewritten).
  const std::string config = "DEFDAT $CONFIG\nTOOL_DATA[1]={X 120.0,Y 0.0,Z 0.0,A 0.0,B 0.0,C 0.0}\n"
                             "DECL E6AXIS XHOME={A1 0,A2 -90,A3 90,A4 0,A5 0,A6 0}\n"
                             "DECL FDAT FHOME={TOOL_NO 0,BASE_NO 0,IPO_FRAME #BASE}\nENDDAT\n";
  const io::RobotProgram c = io::parse_krl(p.sources[0].text, "kr6_pick.src", p.sources[1].text, "kr6_pick.dat", config, "$config.dat");
  REQUIRE(c.items.size() == 6);
  CHECK(c.items[0].has_tcp);
  CHECK(c.items[0].tcp.translation().isApprox(Vector3d(0.12, 0, 0)));
  REQUIRE(c.gaps.size() == 2);
  CHECK(c.gaps[0].why.find("declared in $config.dat, which pa10cal reads but does not rewrite") != std::string::npos);
  // A, B, C: R = Rz(A) Ry(B) Rx(C), the solution nearest the written one.
  const Vector3d abc(0.3, -0.4, 2.9);
  CHECK(io::krl_abc(io::krl_rotation(abc), abc).isApprox(abc));
  const Vector3d other = io::krl_abc(io::krl_rotation(abc), Vector3d(0.3 + std::numbers::pi, std::numbers::pi + 0.4, 2.9 - std::numbers::pi));
  CHECK(io::krl_rotation(other).isApprox(io::krl_rotation(abc)));
  CHECK((other - abc).norm() > 1);
  CHECK(io::krl_rotation(io::krl_abc(io::krl_rotation(Vector3d(0, std::numbers::pi / 2, 0.2)))).isApprox(
      io::krl_rotation(Vector3d(0, std::numbers::pi / 2, 0.2))));
  // Errors with the file and line.
  CHECK_THROWS_WITH(io::parse_krl("DEF a( )\nPTP XP1\nEND\n", "a.src", "DEFDAT a\nDECL E6POS XP1={X 1,Y 2,Z 3,A 0,B 0,C 0,T}\nENDDAT\n", "a.dat"),
                    Catch::Contains("a.dat:2"));
  CHECK_THROWS_WITH(io::parse_krl("DEF a( )\nPTP {A1 0,A2 -90,A4 0}\nEND\n", "b.src"), Catch::Contains("b.src:2") && Catch::Contains("A3"));
  CHECK_THROWS_WITH(io::parse_krl("DEF a( )\nPTP {X 1\nEND\n", "c.src"), Catch::Contains("c.src:2") && Catch::Contains("not closed"));
  // Two tools the files do not declare: --tcp cannot stand for both.
  const io::RobotProgram two = io::parse_krl("DEF a( )\n$TOOL=TOOL_DATA[1]\nPTP {X 500,Y 0,Z 400,A 0,B 90,C 0}\n$TOOL=TOOL_DATA[2]\n"
                                             "PTP {X 500,Y 0,Z 450,A 0,B 90,C 0}\nEND\n", "two.src");
  REQUIRE(two.items.size() == 2);
  CHECK(two.items[1].tool_ref == "TOOL_DATA[2]");
}

TEST_CASE("filter on a KUKA KR 6 twin: a KRL program of 50 LIN points in a base, with a tool from $config.dat, executed by the nominal IK",
          "[program][filter][krl]") {
  const RobotDescription robot = io::load_robot_yaml(test::source_path("robots/kr6r900sixx.yaml"));
  const vcan::DigitalTwin twin(robot, test::twin_config(robot, 8));
  const io::Calibration cal = wrist_campaign_calibration(robot, twin, 9, 10, 109);
  const calib::ProgramCorrector corrector(cal, twin_bounds());
  check_fifty_at_reflector(robot, twin, cal, corrector, io::ProgramFormat::kKrl, "KR 6 R900 twin, KRL, 50 LIN in a base");
  // The same targets as a Yaskawa INFORM job (the KR 6 stands for a six-axis arm: the language's
  // reading and writing is what differs).
  check_fifty_at_reflector(robot, twin, cal, corrector, io::ProgramFormat::kInform, "KR 6 R900 twin, INFORM, 50 MOVL in the robot frame");
  // The sample program: an identity calibration gives both files back byte for byte; the twin's
  // calibration rewrites only the points' values (--tcp standing for TOOL_DATA[1]).
  const io::RobotProgram sample = io::read_program(test::source_path("programs/kr6_pick.src"));
  const calib::ProgramCorrector identity(identity_of(cal));
  calib::ProgramFilterOptions fo;
  fo.T_flange_tcp.translation() = Vector3d(0.12, 0, 0);
  const auto same = calib::filter_program(sample, identity, fo);
  REQUIRE(same.files.size() == 2);
  CHECK(same.files[0].text == sample.sources[0].text);
  CHECK(same.files[1].text == sample.sources[1].text);
  const auto r = calib::filter_program(sample, corrector, fo);
  CHECK(r.refused == 0);
  CHECK(r.files[0].text.size() > 0);
  int changed_lines = 0;
  for (std::size_t k = 0; k < 2; ++k) {
    std::istringstream a_in(sample.sources[k].text), b_in(r.files[k].text);
    std::string la, lb;
    while (std::getline(a_in, la) && std::getline(b_in, lb)) changed_lines += la != lb;
  }
  CHECK(changed_lines == 6);  // five points' lines in the .dat, the inline axis point's in the .src
}

TEST_CASE("CSV programs: poses and joints by their columns, other cells kept, errors named", "[program][csv]") {
  const std::string text = "# a program\nname,x_mm,y_mm,z_mm,qw,qx,qy,qz,q1_deg,q2_deg,q3_deg,q4_deg,q5_deg,q6_deg,speed\n"
                           "\"pick, 1\",500.0,0,300,0,0,1,0,0,20,-10,0,60,0,250\n";
  const io::RobotProgram p = io::parse_program_csv(text, "p.csv");
  REQUIRE(p.items.size() == 1);
  CHECK(p.items[0].name == "pick, 1");
  CHECK(p.items[0].kind == io::ProgramItem::Kind::kPose);
  CHECK(p.items[0].pose.translation().isApprox(Vector3d(0.5, 0, 0.3)));
  CHECK(p.items[0].joints.size() == 6);  // the configuration
  CHECK(p.items[0].line == 3);
  const io::RobotProgram j = io::parse_program_csv("q1_rad,q2_rad,q3_rad\n0.1,0.2,0.3\n", "j.csv");
  REQUIRE(j.items.size() == 1);
  CHECK(j.items[0].kind == io::ProgramItem::Kind::kJoints);
  CHECK_THROWS_WITH(io::parse_program_csv("x_mm,y_mm,z_mm,qw,qx,qy,qz\n1,2,3,1,0,0,0\n1,2,x,1,0,0,0\n", "e.csv"),
                    Catch::Contains("e.csv:3") && Catch::Contains("z_mm"));
  CHECK_THROWS_WITH(io::parse_program_csv("x_mm,y_mm,z_mm\n1,2,3\n", "o.csv"), Catch::Contains("o.csv:1") && Catch::Contains("orientation"));
  CHECK_THROWS_WITH(io::parse_program_csv("x_mm,y_mm,z_mm,qw,qx,qy,qz\n1,2,3,2,0,0,0\n", "u.csv"), Catch::Contains("u.csv:2") && Catch::Contains("unit"));
  CHECK_THROWS_WITH(io::parse_program_csv("speed\n1\n", "n.csv"), Catch::Contains("n.csv:1"));
}

TEST_CASE("plan then import on the twin: each language's program drives the planned poses, and the measured ones import back",
          "[program][plan]") {
  const RobotDescription robot = io::load_robot_yaml(test::source_path("robots/kr6r900sixx.yaml"));
  const vcan::DigitalTwin twin(robot, test::twin_config(robot, 11));
  const auto q = test::poses(robot, 20, 12);
  std::vector<io::PlannedStop> stops;
  for (std::size_t i = 0; i < q.size(); ++i) stops.push_back({"P" + std::to_string(i + 1), std::vector<double>(q[i].data(), q[i].data() + 6)});
  io::PlanOptions po;
  po.arm.prismatic.assign(6, false);
  const std::vector<bool> prismatic(6, false);
  // The controller log every plan comes with (the CSV language's plan): import's --stops.
  const auto log = io::program_language(io::ProgramFormat::kCsv).plan(stops, po, "plan_stops");
  for (const io::ProgramLanguage* l : io::program_languages()) {
    INFO(l->name());
    // INFORM's pulses: a Yaskawa arm's pulses per degree are about a thousand (its parameters').
    io::PlanOptions lo = po;
    if (l->format() == io::ProgramFormat::kInform) lo.arm.pulses_per_unit = {1341, 1341, 1092, 775, 775, 443};
    const auto files = l->plan(stops, lo, "plan");
    const io::RobotProgram p = l->parse(files);
    REQUIRE(p.gaps.empty());
    REQUIRE(p.items.size() == stops.size());
    // The robot executes the program: its joint targets in order, measured by the tracker.
    std::mt19937_64 rng(13);
    std::string export_text = "// SpatialAnalyzer export\n";
    double worst_rad = 0;
    for (std::size_t i = 0; i < p.items.size(); ++i) {
      REQUIRE(p.items[i].kind == io::ProgramItem::Kind::kJoints);
      const std::vector<double> qi = io::chain_joints(p.items[i], l->axes(lo.arm));
      REQUIRE(qi.size() == 6);
      const JointVector qe = Eigen::Map<const Eigen::VectorXd>(qi.data(), 6);
      worst_rad = std::max(worst_rad, (qe - q[i]).cwiseAbs().maxCoeff());
      const Vector3d m = twin.measure(qe, rng) * 1e3;
      char b[160];
      std::snprintf(b, sizeof b, "A::B::%s %.6f %.6f %.6f\n", stops[i].name.c_str(), m.x(), m.y(), m.z());
      export_text += b;
    }
    // The joints as written: degrees with 5 decimals (RAPID, KRL: 1e-5 deg / 2 = 8.7e-8 rad);
    // INFORM's whole pulses (half a pulse of 1/443 degree: 2.0e-5 rad).
    CHECK(worst_rad < (l->format() == io::ProgramFormat::kInform ? 0.5 / 443 * std::numbers::pi / 180 + 1e-12 : 1e-7));
    const auto points = io::parse_tracker_export(export_text, "export.txt");
    std::istringstream log_in(log.at(0).text);
    const auto stops_read = io::parse_controller_log(io::parse_csv(log_in, "plan_stops.csv"), robot, {});
    const auto imported = io::match_stops(stops_read, points, io::MatchBy::kName, "plan_stops.csv", "export.txt");
    REQUIRE(imported.measurements.size() == stops.size());
    CHECK(imported.unmatched_points.empty());
    double pose_err = 0, pos_err = 0;
    for (std::size_t i = 0; i < stops.size(); ++i) {
      pose_err = std::max(pose_err, (imported.measurements[i].q_rad - q[i]).cwiseAbs().maxCoeff());
      pos_err = std::max(pos_err, (imported.measurements[i].p_tracker_m - twin.true_position(q[i])).norm());
    }
    CHECK(pose_err < 1e-9);  // the log's 9 decimals of rad
    CHECK(pos_err < 1e-4);   // the tracker's noise (about 10 um), nothing more
  }
}

TEST_CASE("filter on the UR5e twin after a three-reflector or a 6-DoF probe campaign: the tool's orientation corrected as well as its position",
          "[program][filter][tool]") {
  const RobotDescription robot = shipped_ur5e();
  for (const bool probe : {false, true}) {
    INFO((probe ? "probe" : "three reflectors"));
    // Three nests on one bracket: the chain's reflector (40 mm off axis 6, 50 mm out) and two
    // more completing a triangle about the flange axis; or a T-Mac class probe at the chain's
    // reflector, its axes nominally the flange's. Each pose measured at every nest, or the probe's
    // position and orientation.
    vcan::TwinConfig cfg = test::twin_config(robot, 6);
    if (probe) {
      cfg.tool.probe = true;
    } else {
      cfg.tool.smr = {1, 2};
      cfg.tool.offset_m = {Vector3d(-0.02, 0.034641, 0.05), Vector3d(-0.02, -0.034641, 0.05)};
    }
    // The chain's nest deviates from its drawing as the bracket's others do (the twin's
    // tool_sigma, 0.3 mm), not by the 10 mm of a reflector glued anywhere: the twin does so
    // when it has a tool.
    const vcan::DigitalTwin twin(robot, cfg);
    auto q = test::poses(robot, 60, 3);
    std::mt19937_64 wr(4), noise(103);
    std::uniform_real_distribution<double> wrist(-0.6, 0.6);
    std::vector<io::Measurement> m;
    for (auto& x : q) {
      for (int j = 3; j < 6; ++j) x[j] += wrist(wr);
      for (int id = 0; id <= (probe ? 0 : 2); ++id) {
        io::Measurement r;
        r.q_rad = x;
        r.p_tracker_m = twin.tracker_reading(twin.true_position(x, id), noise);
        r.smr = id;
        r.line = static_cast<int>(m.size()) + 2;
        if (probe) {
          r.has_orientation = true;
          r.orientation = Eigen::Quaterniond(twin.orientation_reading(twin.true_orientation(x), noise));
        }
        m.push_back(r);
      }
    }
    calib::CalibrateOptions co;
    co.method = "geometric";
    const io::Calibration cal = calib::calibrate(robot, m, co);
    REQUIRE(cal.tool.probe == probe);
    REQUIRE(cal.tool.smr.size() == (probe ? 0u : 2u));
    CHECK_THROWS_WITH(calib::ProgramCorrector(cal, twin_bounds()), Catch::Contains("tool file"));
    // The TCP 150 mm out turns with the twin's 100 mrad orientation error: corrections reach 52 mm.
    calib::PoseFilterOptions bounds = twin_bounds();
    bounds.max_correction_m = 0.08;
    const calib::ProgramCorrector corrector(cal, bounds, &cfg.tool);
    // Calibrated with the tool file (calibrate --tool): the nests start at their nominal places and
    // reach the same fit; the calibration keeps the file, and the filter needs it no more.
    co.nominal_tool = cfg.tool;
    const io::Calibration kept = io::from_json(io::to_json(calib::calibrate(robot, m, co)), "kept");
    REQUIRE(kept.nominal_tool);
    CHECK(kept.nominal_tool->smr == cfg.tool.smr);
    CHECK(kept.nominal_tool->probe == probe);
    const calib::ProgramCorrector own(kept, bounds), given(kept, bounds, &cfg.tool);
    double moved_m = 0, moved_rad = 0;
    for (const auto& x : q) {
      const Eigen::Isometry3d a = own.real_tcp(x, out_tcp()), b0 = corrector.real_tcp(x, out_tcp());
      CHECK(a.matrix() == given.real_tcp(x, out_tcp()).matrix());
      // The fit from the other start: its parameters differ by the gauge the nests' offsets trade
      // with the flange's orientation, the TCP it predicts does not.
      moved_m = std::max(moved_m, (a.translation() - b0.translation()).norm());
      moved_rad = std::max(moved_rad, rotation_log(a.linear() * b0.linear().transpose()).norm());
    }
    INFO("the TCP from the nominal nests' start against the chain reflector's: " << moved_m * 1e6 << " um, " << moved_rad * 1e6 << " urad");
    // Below one tracker reading's noise (5 ppm at 2 m) and a tenth of the orientation error the
    // filter leaves (about 1 mrad): measured 1.5 um and 9 urad (three nests), 0.6 um and 2.7 urad (probe).
    CHECK(moved_m < 1e-5);
    CHECK(moved_rad < 1e-4);
    // A TCP 150 mm out along the flange's z, 100 mm beyond the nests: its orientation now counts.
    const TwinRun b = fifty_movel(robot, twin, cal, corrector, out_tcp());
    std::printf("filter, UR5e twin, %s (%s), 50 movel, TCP 150 mm out: %.3f -> %.3f mm (the calibration's own %.3f mm), "
                "%.3f -> %.3f mrad\n", probe ? "6-DoF probe" : "three reflectors", cal.method.c_str(), b.before_mm, b.after_mm, b.own_mm,
                b.before_mrad, b.after_mrad);
    CHECK(b.refused == 0);
    CHECK(b.after_mm <= 1.3 * b.own_mm);
    CHECK(b.after_mm <= 0.1 * b.before_mm);
    CHECK(b.after_mrad <= 0.2 * b.before_mrad);
  }
}

namespace {

std::string deg5(double rad) {
  char b[32];
  std::snprintf(b, sizeof b, "%.5f", rad * 180 / std::numbers::pi);
  return b;
}

}  // namespace

TEST_CASE("seven joints: RAPID's eax_a and KRL's E1 carry the arm's third joint (a track: its first), planned and read back",
          "[program][plan][seven]") {
  // The maps: six robot axes, then the external ones.
  auto arm_of = [](std::vector<bool> prismatic, std::vector<int> external = {}, std::vector<double> held = {}) {
    io::ArmAxes a;
    a.prismatic = std::move(prismatic);
    a.external_joints = std::move(external);
    a.held = std::move(held);
    return a;
  };
  const std::vector<bool> seven(7, false);
  const io::AxisMap arm = io::axis_map(6, arm_of(seven));
  CHECK(arm.robot == std::vector<int>{0, 1, 3, 4, 5, 6});
  CHECK(arm.external == std::vector<int>{2});
  CHECK(arm.describe("eax_a") == "joint 3 is eax_a");
  std::vector<bool> track(7, false);
  track[0] = true;  // a six-axis arm on a linear track
  CHECK(io::axis_map(6, arm_of(track)).external == std::vector<int>{0});
  CHECK(io::axis_map(6, arm_of(seven, {6})).robot == std::vector<int>{0, 1, 2, 3, 4, 5});
  const io::AxisMap eight = io::axis_map(6, arm_of(std::vector<bool>(8, false), {0, 2}));
  CHECK(eight.robot == std::vector<int>{1, 3, 4, 5, 6, 7});
  CHECK(eight.describe("E1") == "joint 1 is E1, joint 3 is E2");
  CHECK(io::axis_map(6, arm_of(std::vector<bool>(6, false))).external.empty());
  // A locked joint (the Motoman's turntable) is no axis: six driven joints, no external one.
  const double nan = std::nan("");
  const io::AxisMap turntable = io::axis_map(6, arm_of(seven, {}, {0.25, nan, nan, nan, nan, nan, nan}));
  CHECK(turntable.robot == std::vector<int>{1, 2, 3, 4, 5, 6});
  CHECK(turntable.external.empty());
  CHECK_THROWS_WITH(io::axis_map(6, arm_of(seven, {0}, {0.25, nan, nan, nan, nan, nan, nan})), Catch::Contains("locked"));
  CHECK_THROWS_WITH(io::axis_map(6, arm_of(std::vector<bool>(8, false))), Catch::Contains("--external-joints") && Catch::Contains("8 robot axes"));
  CHECK_THROWS_WITH(io::axis_map(6, arm_of(seven, {7})), Catch::Contains("external joint 8") && Catch::Contains("1..7"));
  CHECK_THROWS_WITH(io::axis_map(6, arm_of(std::vector<bool>(8, false), {2, 2})), Catch::Contains("named twice"));
  CHECK_THROWS_WITH(io::program_language(io::ProgramFormat::kUrScript).axes(arm_of(seven, {2})), Catch::Contains("no external axes"));

  // The PA10's stops in each language, read back in the chain's order.
  const RobotDescription robot = io::load_robot_yaml(test::source_path("robots/pa10-7c.yaml"));
  REQUIRE(robot.joint_count() == 7);
  const auto q = test::poses(robot, 12, 21);
  std::vector<io::PlannedStop> stops;
  for (std::size_t i = 0; i < q.size(); ++i) stops.push_back({"P" + std::to_string(i + 1), std::vector<double>(q[i].data(), q[i].data() + 7)});
  io::PlanOptions po;
  po.arm.prismatic = seven;
  for (const io::ProgramLanguage* l : io::program_languages()) {
    INFO(l->name());
    io::PlanOptions lo = po;  // INFORM: S, L, U, R, B, T, E's pulses per degree
    if (l->format() == io::ProgramFormat::kInform) lo.arm.pulses_per_unit = {1000, 1000, 900, 800, 700, 600, 1100};
    const auto files = l->plan(stops, lo, "seven");
    const io::RobotProgram p = l->parse(files);
    REQUIRE(p.items.size() == stops.size());
    double worst = 0;
    for (std::size_t i = 0; i < stops.size(); ++i) {
      const std::vector<double> qi = io::chain_joints(p.items[i], l->axes(lo.arm));
      REQUIRE(qi.size() == 7);
      for (int j = 0; j < 7; ++j) worst = std::max(worst, std::abs(qi[static_cast<std::size_t>(j)] - q[i][j]));
    }
    // 5 decimals of a degree; INFORM: half a pulse of 1/600 degree.
    CHECK(worst < (l->format() == io::ProgramFormat::kInform ? 0.5 / 600 * std::numbers::pi / 180 + 1e-12 : 1e-7));
  }
  // INFORM's pulses: S, L, U, R, B, T, then E (Yaskawa's seven-axis arms: E is the third joint).
  io::PlanOptions jo = po;
  jo.arm.pulses_per_unit = {1000, 1000, 900, 800, 700, 600, 1100};
  const std::string jbi = io::program_language(io::ProgramFormat::kInform).plan(stops, jo, "seven").at(0).text;
  auto pulse = [](double rad, double per_deg) { return std::to_string(std::llround(rad * 180 / std::numbers::pi * per_deg)); };
  const JointVector& qa = q[0];
  CHECK(jbi.find("C00000=" + pulse(qa[0], 1000) + "," + pulse(qa[1], 1000) + "," + pulse(qa[3], 900) + "," + pulse(qa[4], 800) + "," +
                 pulse(qa[5], 700) + "," + pulse(qa[6], 600) + "," + pulse(qa[2], 1100) + "\r\n") != std::string::npos);
  CHECK(jbi.find("'the arm's joints driven as external axes: joint 3 is E\r\n") != std::string::npos);
  CHECK_THROWS_WITH(io::program_language(io::ProgramFormat::kInform).plan(stops, po, "seven"), Catch::Contains("--pulses-per-degree"));
  jo.arm.pulses_per_unit.pop_back();
  CHECK_THROWS_WITH(io::program_language(io::ProgramFormat::kInform).plan(stops, jo, "seven"),
                    Catch::Contains("gives 6 values") && Catch::Contains("7 axes"));
  // As written: RAPID's robax joints 1, 2, 4-7, eax_a joint 3; KRL's A3 joint 4, E1 joint 3.
  const JointVector& q0 = q[0];
  const std::string mod = io::program_language(io::ProgramFormat::kRapid).plan(stops, po, "seven").at(0).text;
  const std::string robax = "[" + deg5(q0[0]) + "," + deg5(q0[1]) + "," + deg5(q0[3]) + "," + deg5(q0[4]) + "," + deg5(q0[5]) + "," + deg5(q0[6]) + "]";
  CHECK(mod.find("CONST jointtarget j1:=[" + robax + ",[" + deg5(q0[2]) + ",9E+09,9E+09,9E+09,9E+09,9E+09]];") != std::string::npos);
  CHECK(mod.find("! the arm's joints driven as external axes: joint 3 is eax_a\n") != std::string::npos);
  const auto krl = io::program_language(io::ProgramFormat::kKrl).plan(stops, po, "seven");
  CHECK(krl.at(1).text.find("DECL E6AXIS XS1={A1 " + deg5(q0[0]) + ",A2 " + deg5(q0[1]) + ",A3 " + deg5(q0[3])) != std::string::npos);
  CHECK(krl.at(1).text.find(",E1 " + deg5(q0[2]) + ",E2 0.0") != std::string::npos);
  CHECK(krl.at(0).text.find("; the arm's joints driven as external axes: joint 3 is E1\n") != std::string::npos);
  // A seven-joint program whose external axis is not used, or a six-axis list for seven joints.
  const io::RobotProgram unused = io::parse_rapid("MODULE M\nPROC main()\nMoveAbsJ [[0,0,0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]], v100, fine, tool0;\n"
                                                  "ENDPROC\nENDMODULE\n", "u.mod");
  REQUIRE(unused.items.size() == 1);
  CHECK_THROWS_WITH(io::chain_joints(unused.items[0], arm), Catch::Contains("eax_a") && Catch::Contains("joint 3") && Catch::Contains("9E9"));
  // The turntable's joint at its held value, the six axes on the others.
  const std::vector<double> on_turntable = io::chain_joints(unused.items[0], turntable);
  CHECK(on_turntable == std::vector<double>{0.25, 0, 0, 0, 0, 0, 0});
  CHECK_THROWS_WITH(io::chain_joints(unused.items[0], io::chain_order(seven)), Catch::Contains("6 values") && Catch::Contains("7 joints"));
}

TEST_CASE("seven joints: filtered joint targets on the PA10 twin, RAPID's and URScript's the same command, the error a tenth",
          "[program][filter][seven]") {
  const RobotDescription robot = io::load_robot_yaml(test::source_path("robots/pa10-7c.yaml"));
  const vcan::DigitalTwin twin(robot, test::twin_config(robot, 8));
  const io::Calibration cal = test::calibrated(robot, twin, "geometric", 9);
  const calib::ProgramCorrector corrector(cal, twin_bounds());
  const auto q = test::poses(robot, 20, 23);
  std::vector<io::PlannedStop> stops;
  for (std::size_t i = 0; i < q.size(); ++i) stops.push_back({"P" + std::to_string(i + 1), std::vector<double>(q[i].data(), q[i].data() + 7)});
  io::PlanOptions po;
  po.arm.prismatic.assign(7, false);
  // The same joint moves as a RAPID module (MoveAbsJ, joint 3 in eax_a) and as URScript (movej).
  std::vector<std::vector<std::vector<double>>> commands;
  Eigen::Isometry3d at_reflector = Eigen::Isometry3d::Identity();
  at_reflector.translation() = robot.reflector_in_flange_m;
  const Eigen::Isometry3d T_prog_tracker = calib::tracker_from_base(cal.nominal_registered).inverse();
  for (const io::ProgramFormat f : {io::ProgramFormat::kRapid, io::ProgramFormat::kUrScript, io::ProgramFormat::kInform}) {
    const io::ProgramLanguage& l = io::program_language(f);
    INFO(l.name());
    io::PlanOptions lo = po;
    if (f == io::ProgramFormat::kInform) lo.arm.pulses_per_unit = {4000, 4000, 4000, 4000, 4000, 4000, 4000};
    std::vector<io::ProgramSource> files = l.plan(stops, lo, "seven");
    if (f == io::ProgramFormat::kRapid) {  // the moves with a tooldata at the reflector, as the URScript's TCP
      std::string& t = files.at(0).text;
      const Vector3d r_mm = robot.reflector_in_flange_m * 1e3;
      char decl[160];
      std::snprintf(decl, sizeof decl, "  PERS tooldata tRefl:=[TRUE,[[%.4f,%.4f,%.4f],[1,0,0,0]],[1,[0,0,50],[1,0,0,0],0,0,0]];\n", r_mm.x(),
                    r_mm.y(), r_mm.z());
      t.insert(t.find('\n') + 1, decl);
      for (std::size_t at = t.find("tool0;"); at != std::string::npos; at = t.find("tool0;", at)) t.replace(at, 5, "tRefl");
    }
    const io::RobotProgram prog = l.parse(files);
    calib::ProgramFilterOptions fo;
    fo.T_flange_tcp = at_reflector;
    fo.pulses_per_unit = lo.arm.pulses_per_unit;
    const auto r = calib::filter_program(prog, corrector, fo);
    REQUIRE(r.refused == 0);
    const io::RobotProgram out = l.parse(r.files);
    REQUIRE(out.items.size() == stops.size());

    commands.emplace_back();
    double before = 0, after = 0, own = 0;
    for (std::size_t i = 0; i < stops.size(); ++i) {
      const std::vector<double> c = io::chain_joints(out.items[i], l.axes(lo.arm));
      commands.back().push_back(c);
      const JointVector qc = Eigen::Map<const Eigen::VectorXd>(c.data(), 7);
      // A joint target means the pose the nominal model gives its joints.
      const Vector3d goal = corrector.nominal_tcp(q[i], at_reflector).translation();
      before += (T_prog_tracker * twin.true_position(q[i]) - goal).norm() * 1e3 / 20;
      after += (T_prog_tracker * twin.true_position(qc) - goal).norm() * 1e3 / 20;
      own += (corrector.real_tcp(qc, at_reflector).translation() - T_prog_tracker * twin.true_position(qc)).norm() * 1e3 / 20;
    }
    std::printf("filter, PA10 twin, %s, 20 joint targets: %.3f -> %.3f mm (the calibration's own %.3f mm)\n", std::string(l.name()).c_str(),
                before, after, own);
    CHECK(after <= 0.1 * before);
    CHECK(after <= 1.3 * own + 0.002);  // + the joints as written (5 decimals of a degree: 1 um at 1 m)
  }
  // The languages command the same joints: to what RAPID's 5 decimals of a degree keep (8.7e-8
  // rad in the program read, again in the one written, carried through the solve; a joint put on
  // the wrong axis would differ by degrees; measured 2.0e-7 rad), INFORM's whole pulses of 1/4000
  // degree (2.2e-6 rad each way).
  double worst = 0, worst_pulses = 0;
  for (std::size_t i = 0; i < stops.size(); ++i) {
    for (std::size_t j = 0; j < 7; ++j) {
      worst = std::max(worst, std::abs(commands[0][i][j] - commands[1][i][j]));
      worst_pulses = std::max(worst_pulses, std::abs(commands[2][i][j] - commands[1][i][j]));
    }
  }
  INFO("RAPID's command against URScript's: " << worst << " rad; INFORM's: " << worst_pulses << " rad");
  CHECK(worst < 1e-6);
  CHECK(worst_pulses < 2e-5);
}

TEST_CASE("INFORM: a job's positions read as the controller writes them, pulses in its order, computed targets named, "
          "an identity calibration gives the job back byte for byte",
          "[program][inform]") {
  const io::RobotProgram p = io::read_program(test::source_path("programs/motoman_pick.jbi"));
  CHECK(p.format == io::ProgramFormat::kInform);
  // C00000 (twice: one target), C00001 (twice), C00002, C00003, C00004 in the user frame.
  REQUIRE(p.items.size() == 5);
  const io::ProgramItem& home = p.items[0];
  CHECK(home.kind == io::ProgramItem::Kind::kJoints);
  CHECK(home.pulses);
  CHECK(home.name == "C00000");
  CHECK(home.line == 8);
  CHECK(home.joints == std::vector<double>{-19889, 73275, 33398, -400, 58497, 738});
  CHECK(home.tool_ref == "tool 1");
  const io::ProgramItem& a = p.items[1];
  CHECK(a.kind == io::ProgramItem::Kind::kPose);
  CHECK(a.has_frame);  // POSTYPE ROBOT: the base
  CHECK(p.text().substr(a.begin, a.end - a.begin) == "-783.605,-1517.724,1110.309,23.0783,-135.2675,56.5523");
  CHECK(a.pose.translation().isApprox(Vector3d(-0.783605, -1.517724, 1.110309)));
  // R = Rz Ry Rx of Rx, Ry, Rz in degrees.
  const double d = std::numbers::pi / 180;
  const Matrix3d R = (Eigen::AngleAxisd(56.5523 * d, Vector3d::UnitZ()) * Eigen::AngleAxisd(-135.2675 * d, Vector3d::UnitY()) *
                      Eigen::AngleAxisd(23.0783 * d, Vector3d::UnitX())).toRotationMatrix();
  CHECK((a.pose.linear() - R).norm() < 1e-12);
  CHECK(a.config == std::vector<int>{0, 0, 0, 0, 0, 0, 0, 0});
  CHECK(p.items[4].frame_ref == "user frame 1");
  CHECK_FALSE(p.items[4].has_frame);
  REQUIRE(p.gaps.size() == 2);
  CHECK(p.gaps[0].line == 35);
  CHECK(p.gaps[0].why.find("P001") != std::string::npos);
  CHECK(p.gaps[1].command == "IMOV");
  // The pulses in the chain's order: the locked turntable held, S L U R B T by their pulses per degree.
  const RobotDescription robot = io::load_robot_yaml(test::source_path("robots/motoman-right.yaml"));
  io::ArmAxes arm;
  for (const auto& j : robot.joints) {
    arm.prismatic.push_back(j.type == JointType::kPrismatic);
    arm.held.push_back(j.locked ? j.locked_value : std::nan(""));
  }
  arm.pulses_per_unit = {1341, 1341, 1092, 775, 775, 443};
  const io::AxisMap m = io::program_language(io::ProgramFormat::kInform).axes(arm);
  const std::vector<double> q = io::chain_joints(home, m);
  REQUIRE(q.size() == 7);
  CHECK(q[0] == robot.joints[0].locked_value);
  CHECK(q[1] == Approx(-19889.0 / 1341 * d).epsilon(1e-12));
  CHECK(q[6] == Approx(738.0 / 443 * d).epsilon(1e-12));
  io::ArmAxes no_pulses = arm;
  no_pulses.pulses_per_unit.clear();
  CHECK_THROWS_WITH(io::chain_joints(home, io::program_language(io::ProgramFormat::kInform).axes(no_pulses)),
                    Catch::Contains("--pulses-per-degree"));
  // Errors with the line and the position.
  CHECK_THROWS_WITH(io::parse_inform("/JOB\r\n//POS\r\n///RECTAN\r\nC00001=1,2,x,0,0,0\r\n//INST\r\nMOVL C00001\r\nEND\r\n", "e.jbi"),
                    Catch::Contains("e.jbi:4") && Catch::Contains("C00001") && Catch::Contains("value 3"));
  CHECK_THROWS_WITH(io::parse_inform("/JOB\r\n//POS\r\n///RECTAN\r\nC00001=1,2,3\r\n//INST\r\nEND\r\n", "r.jbi"),
                    Catch::Contains("r.jbi:4") && Catch::Contains("X, Y, Z"));
  const io::RobotProgram undeclared = io::parse_inform("/JOB\r\n//POS\r\n//INST\r\nNOP\r\nMOVL C00007 V=10.0\r\nEND\r\n", "u.jbi");
  REQUIRE(undeclared.gaps.size() == 1);
  CHECK(undeclared.gaps[0].why.find("not declared") != std::string::npos);
  // A position variable the job saves in //POS (P00001, used as P001; the teach pendant's jobs do)
  // is still the controller's, shared with other jobs: named, with what to do; a move without a
  // target is named too.
  const io::RobotProgram saved = io::parse_inform("/JOB\r\n//POS\r\n///NPOS 0,0,0,1,0,0\r\n///POSTYPE PULSE\r\n///PULSE\r\n"
                                                  "P00001=1,2,3,4,5,6\r\n//INST\r\nNOP\r\nMOVJ P001 VJ=20.00\r\nMOVJ\r\nEND\r\n", "s.jbi");
  CHECK(saved.items.empty());
  REQUIRE(saved.gaps.size() == 2);
  CHECK(saved.gaps[0].line == 9);
  CHECK(saved.gaps[0].why.find("the job saves its value") != std::string::npos);
  CHECK(saved.gaps[0].why.find("job position C") != std::string::npos);
  CHECK(saved.gaps[1].line == 10);
  // A calibration of the Motoman twin that says the arm is its nominal model gives the job back
  // byte for byte (CR LF kept); the twin's own rewrites only the positions' values.
  const vcan::DigitalTwin twin(robot, test::twin_config(robot, 12));
  const io::Calibration cal = test::calibrated(robot, twin, "geometric", 13);
  calib::ProgramFilterOptions fo;
  fo.T_flange_tcp.translation() = Vector3d(0, 0, 0.1);
  fo.T_base_frame.translation() = Vector3d(0.1, 0, 0);
  fo.pulses_per_unit = arm.pulses_per_unit;
  const calib::ProgramCorrector identity(identity_of(cal));
  CHECK(calib::filter_program(p, identity, fo).text() == p.text());
  const auto r = calib::filter_program(p, calib::ProgramCorrector(cal, twin_bounds()), fo);
  CHECK(r.refused == 0);
  std::istringstream a_in(p.text()), b_in(r.text());
  std::string la, lb;
  int changed = 0, lines = 0;
  while (std::getline(a_in, la) && std::getline(b_in, lb)) {
    ++lines;
    if (la != lb) {
      ++changed;
      CHECK(la.substr(0, 7) == lb.substr(0, 7));  // C0000n= kept
      CHECK(lb.back() == '\r');
    }
  }
  CHECK(lines == 41);
  CHECK(changed == 5);  // the five positions' lines
}

TEST_CASE("INFORM: RCONF's turns pick the controller's solution: R, T and S at 180 degrees or more, the same posture",
          "[program][inform]") {
  // The Motoman right arm with S, R and T free over two turns, so that both turns of each are
  // within its limits.
  RobotDescription robot = io::load_robot_yaml(test::source_path("robots/motoman-right.yaml"));
  const double d = std::numbers::pi / 180;
  for (const int j : {1, 4, 6}) {
    robot.joints[static_cast<std::size_t>(j)].lower_rad = -360 * d;
    robot.joints[static_cast<std::size_t>(j)].upper_rad = 360 * d;
  }
  const vcan::DigitalTwin twin(robot, test::twin_config(robot, 12));
  const io::Calibration cal = test::calibrated(robot, twin, "geometric", 13);
  // S half a turn from the campaign's poses (outside its data): the twin's correction there is
  // about 0.1 m, which is not what this test is about.
  calib::PoseFilterOptions po = twin_bounds();
  po.max_correction_m = 0.5;
  const calib::ProgramCorrector corrector(cal, po);
  Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();
  tcp.translation() = Vector3d(0, 0, 0.1);
  // A target the arm reaches with S = -190, R = -190 and T = 190 degrees, or with each a turn
  // back (170, 170, -170): the IK from the reference posture finds the second.
  JointVector q = robot.reference_posture_rad;
  q[1] = -190 * d;
  q[4] = -190 * d;
  q[6] = 190 * d;
  const Eigen::Isometry3d T = corrector.nominal_tcp(q, tcp);
  char b[160];
  const Vector3d p = T.translation() * 1e3, abc = io::krl_abc(T.linear()) * 180 / std::numbers::pi;
  std::snprintf(b, sizeof b, "C00000=%.3f,%.3f,%.3f,%.4f,%.4f,%.4f\r\n", p.x(), p.y(), p.z(), abc[2], abc[1], abc[0]);
  auto job = [&](const std::string& rconf) {
    return io::parse_inform("/JOB\r\n//NAME TURN\r\n//POS\r\n///NPOS 1,0,0,0,0,0\r\n///TOOL 1\r\n///POSTYPE ROBOT\r\n///RECTAN\r\n///RCONF " +
                                rconf + "\r\n" + b + "//INST\r\n///DATE 2026/12/25 00:00\r\n///ATTR SC,RW\r\n///GROUP1 RB1\r\nNOP\r\n"
                                "MOVL C00000 V=100.0\r\nEND\r\n",
                            "turn.jbi");
  };
  calib::ProgramFilterOptions fo;
  fo.T_flange_tcp = tcp;
  // Flags 4-6 (R, T, S at 180 or more) set: the controller's solution is the one of those turns.
  const auto beyond = calib::filter_program(job("0,0,0,1,1,1,0,0"), corrector, fo);
  REQUIRE(beyond.targets.size() == 1);
  INFO(beyond.targets[0].result.detail);
  REQUIRE_FALSE(calib::refused(beyond.targets[0].result.status));  // outside the campaign's data, not refused
  const JointVector& qb = beyond.targets[0].result.q_nominal_rad;
  CHECK((qb - q).norm() < 2e-5);  // the job's values: 1e-3 mm and 1e-4 degrees
  // The corrected joints on the same turns.
  CHECK((beyond.targets[0].result.q_rad - q).cwiseAbs().maxCoeff() < 0.2);
  // Cleared: a turn back, the same posture; the command the same pose.
  const auto within = calib::filter_program(job("0,0,0,0,0,0,0,0"), corrector, fo);
  REQUIRE_FALSE(calib::refused(within.targets[0].result.status));
  const JointVector& qw = within.targets[0].result.q_nominal_rad;
  for (const int j : {1, 4, 6}) CHECK(qw[j] == Approx(q[j] + (q[j] < 0 ? 360 : -360) * d).margin(2e-5));
  CHECK(std::abs(qw[2] - q[2]) + std::abs(qw[3] - q[3]) + std::abs(qw[5] - q[5]) < 2e-5);
  CHECK((beyond.targets[0].result.pose.translation() - within.targets[0].result.pose.translation()).norm() < 1e-9);
  CHECK(beyond.targets[0].result.correction_m == Approx(within.targets[0].result.correction_m).margin(1e-9));
  // Only T set: S and R as the IK found them.
  const auto only_t = calib::filter_program(job("0,0,0,0,1,0,0,0"), corrector, fo);
  const JointVector& qt = only_t.targets[0].result.q_nominal_rad;
  CHECK(qt[6] == Approx(q[6]).margin(1e-6));
  CHECK(qt[4] == Approx(qw[4]).margin(1e-6));
  CHECK(qt[1] == Approx(qw[1]).margin(1e-6));
  // The arm's own limits (T within +-180 degrees): the turn the job names is outside them, refused.
  RobotDescription shipped = io::load_robot_yaml(test::source_path("robots/motoman-right.yaml"));
  io::Calibration narrow = cal;
  narrow.robot = shipped;
  const auto refused = calib::filter_program(job("0,0,0,0,1,0,0,0"), calib::ProgramCorrector(narrow, po), fo);
  CHECK(refused.refused == 1);
  CHECK(refused.targets[0].result.status == calib::TargetStatus::kOutsideLimits);
}
