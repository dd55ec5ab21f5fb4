#pragma once
/// @file robot_program.hpp
/// Robot programs in a vendor's language, read for their targets and written back with only
/// those targets' literals changed (docs/program-filter.md). Everything else in the files (names,
/// speeds, zones, comments, blank lines, line ends) stays byte for byte. Each language is one
/// object (ProgramLanguage): how its files are named and read, how it writes a target, how its
/// configuration data picks among the IK's solutions, and how it writes a campaign's stops.
///
/// URScript (Universal Robots, "The URScript Programming Language", SW 5.x, "Module motion":
/// movej, movel, movep, movec, servoj, set_tcp, get_inverse_kin): a pose `p[x, y, z, rx, ry, rz]`
/// is a position in m and a rotation vector (axis x angle, rad) of the TCP in the base frame; a
/// joint position is a list of floats in rad. A move's first argument is its target (movec: its
/// first two, the via and the end pose): a pose literal, a joint list literal, a variable assigned
/// a literal (`name = p[...]`, `global name = p[...]`, as Polyscope writes waypoints), or
/// `get_inverse_kin(pose, qnear=joints)`, whose qnear is the configuration the controller picks.
/// `set_tcp(p[...])` declares the TCP on the flange from its line on (in the file's order).
///
/// ABB RAPID (a module, .mod / .modx / .prg / .sys; "Technical reference manual - RAPID
/// Instructions, Functions and Data types": MoveJ, MoveL, MoveC, MoveAbsJ; robtarget,
/// jointtarget, tooldata, wobjdata, confdata): a `robtarget` `[[x, y, z], [q1, q2, q3, q4],
/// [cf1, cf4, cf6, cfx], [eax_a, ...]]` is the TCP in mm and a unit quaternion (q1 the scalar)
/// in the work object's object frame; a `jointtarget` `[[rax_1, ...], [eax_a, ...]]` the axes
/// in degrees (mm for a linear axis). A move's target is a literal or a data name declared
/// CONST, PERS or VAR with a literal value; its tool names a `tooldata` (its tframe the TCP on
/// the flange; tool0 the flange), its `\WObj` a `wobjdata` (uframe * oframe in the world,
/// which pa10cal takes as the base frame). Only the position and the orientation of a
/// robtarget are rewritten; its confdata and external axes stay as written, but for the external
/// axis that drives a joint of the arm (AxisMap: a seven-axis arm's eax_a).
///
/// KUKA KRL (KUKA System Software 8.x, "Operating and Programming Instructions for System
/// Integrators": "Motion programming: KRL syntax" (PTP, LIN, CIRC, SPTP, SLIN, SCIRC), "Data
/// types" (E6POS, POS, E6AXIS, AXIS, FRAME, FDAT), "Status and Turn"): a program is its `.src`
/// (the motions) and the `.dat` of the same name beside it (the points, as the teach pendant's
/// inline forms write them: `DECL E6POS XP1={X 500.0,Y 0.0,Z 800.0,A 0.0,B 90.0,C 0.0,S 2,T 35,...}`
/// and `DECL FDAT FP1={TOOL_NO 1,BASE_NO 0,...}`). A Cartesian point is the TCP in mm in the
/// active base, its orientation A, B, C in degrees with R = Rz(A) Ry(B) Rx(C); an axis point
/// the axes A1..A6 (E1.. the external axes) in degrees (mm for a linear axis). The tool and the
/// base are `$TOOL = TOOL_DATA[n]` / `$BASE = BASE_DATA[n]`, `BAS(#TOOL, n)` / `BAS(#BASE, n)`, or
/// the `FDAT_ACT` of an inline form (its TOOL_NO, BASE_NO), sequential in the file's order; the
/// frames TOOL_DATA[n] / BASE_DATA[n] are read from the controller's `$config.dat` where one is
/// given (KrlOptions), else the program's TCP and frame options stand for them. BASE_DATA[0] and
/// TOOL_DATA[0] are the null frame (the world, which pa10cal takes as $ROBROOT, the base; the
/// flange). Only X, Y, Z, A, B, C of a point are rewritten, and its T where the corrected joints
/// change a sign (Turn bit n is set when axis n+1 is negative); S and the external axes stay, but
/// for those that drive a joint of the arm (AxisMap: a seven-joint arm's E1).
///
/// Yaskawa INFORM (a job file, .JBI, as the YRC1000, DX200, FS100 and DX100 write it to their
/// external memory; YASKAWA, "INFORM language" manuals: MOVJ, MOVL, MOVC, MOVS; the job's
/// positions, ///POSTYPE, ///PULSE, ///RECTAN, ///TOOL, ///USER): a move's target is one of the
/// job's positions `C00000=...` (a position variable P/LP is the controller's at run time, named
/// as a gap). A pulse position lists every axis in the controller's order (S, L, U, R, B, T, and E,
/// a seven-axis arm's third joint) in encoder pulses, which the controller's pulses per degree
/// convert (ArmAxes::pulses_per_unit); a rectangular one is X, Y, Z in mm and Rx, Ry, Rz in degrees,
/// R = Rz Ry Rx, of the TCP in the robot frame (POSTYPE ROBOT, BASE: the base) or in a user frame
/// (POSTYPE USER: --frame stands for it). The tool is a tool file of the controller (///TOOL n:
/// --tcp stands for it). Only the values are rewritten; ///RCONF stays as written.
///
/// CSV (a program of poses or joints as any tool exports them; docs/program-filter.md): a
/// header row, one target per row in the order moved to, `#` comments; the pose columns
/// x_m|x_mm, y_.., z_.. with an orientation qw, qx, qy, qz or rx_rad, ry_rad, rz_rad (a rotation
/// vector), or joint columns q1_rad|q1_deg ..; both: the pose is the target and the joints its
/// configuration, rewritten to the command. Other columns (a name, a speed) stay as written.
#include "pa10/compensator/kinematics.hpp"
#include "pa10/io/joint_units.hpp"

#include <Eigen/Geometry>

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace pa10::io {

enum class ProgramFormat { kUrScript, kRapid, kKrl, kCsv, kInform };

/// One file of a program (KRL: the .src and its .dat).
struct ProgramSource {
  std::string path;
  std::string text;
  bool reference = false;  ///< read for its declarations only (KRL's $config.dat), never rewritten
};

/// A value of a literal the writer rewrites in place (KRL's components, a CSV's cells).
struct ProgramField {
  std::string name;  ///< as the language names it (KRL "X", "A1"; CSV the column)
  std::size_t begin = 0, end = 0;
};

/// One literal of a program that pa10cal reads: a target, or a tool declaration.
struct ProgramItem {
  enum class Kind { kPose, kJoints, kTool };
  Kind kind = Kind::kPose;
  std::size_t source = 0;        ///< the file (RobotProgram::sources) that holds the literal
  int line = 0;                  ///< 1-based line of the literal in that file
  std::size_t begin = 0, end = 0;  ///< the literal's bytes [begin, end) in that file
  std::size_t used_at = 0;       ///< the order of execution (where the command that moves to it starts)
  std::string name;              ///< the variable it is assigned to ("" for a literal in a call)
  std::string command;           ///< the command it is the target of (movel, ...; set_tcp)
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< kPose, kTool [m], in `frame`
  Vector3d rotation_vector = Vector3d::Zero();  ///< URScript, CSV: the pose's own rotation vector (kept on its branch)
  std::vector<double> joints;    ///< kJoints: as written, in `joint_units`
  JointUnits joint_units = JointUnits::kRad;
  std::vector<double> seed;      ///< the configuration the controller picks (qnear; CSV's joints) [rad], empty if none
  std::string separator = ", ";  ///< between the literal's values, as the file writes them
  /// The frame the pose is written in (RAPID's work object uframe * oframe, KRL's base, in the
  /// base frame; the identity for none), the TCP the move names (RAPID's tooldata, KRL's tool;
  /// unset: the program's sequential tool, URScript), the configuration data (RAPID's cf1, cf4,
  /// cf6, cfx; KRL's S and T; INFORM's RCONF; empty if none), the literal's text between its position and its
  /// orientation (RAPID), the quaternion as written (its sign kept), the Euler angles as written
  /// (KRL's A, B, C, rad), and the values written in place (KRL, CSV).
  Eigen::Isometry3d frame = Eigen::Isometry3d::Identity();
  bool has_frame = false;        ///< unset: the frame the filter is given (--frame)
  bool has_tcp = false;          ///< unset: the program's sequential tool, else the one the filter is given (--tcp)
  Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();
  /// The tool and the frame the move names where the program does not declare them (KRL's
  /// TOOL_DATA[n] and BASE_DATA[n] without a $config.dat): the filter's --tcp and --frame stand
  /// for them, for one of each only.
  std::string tool_ref, frame_ref;
  std::vector<int> config;
  std::string middle = ",";
  Eigen::Quaterniond quaternion = Eigen::Quaterniond::Identity();
  Vector3d euler = Vector3d::Zero();
  std::vector<ProgramField> fields;
  /// The external axes as written (RAPID's eax_a..eax_f, 9E9 where not used; KRL's E1..E6), in
  /// joint_units, and where each is (named "eax_a", "E1", ...). A joint target's and a Cartesian
  /// one's: the joints the controller counts past its six robot axes (AxisMap).
  std::vector<double> external;
  std::vector<ProgramField> external_fields;
  /// INFORM's pulse positions: `joints` (with E, a seven-axis arm's) are encoder pulses, which
  /// AxisMap::pulses_per_si converts.
  bool pulses = false;
};

/// A target pa10cal cannot rewrite (computed at run time), with its place.
struct ProgramGap {
  std::size_t source = 0;
  int line = 0;
  std::string command;
  std::string why;
};

struct RobotProgram {
  ProgramFormat format = ProgramFormat::kUrScript;
  std::vector<ProgramSource> sources;  ///< [0] the program; KRL: [1] its .dat where it has one
  std::vector<ProgramItem> items;      ///< in the order of used_at
  std::vector<ProgramGap> gaps;        ///< targets that are not literals
  const std::string& origin() const { return sources.at(0).path; }
  const std::string& text() const { return sources.at(0).text; }
  /// "file:line" of an item or a gap.
  std::string where(std::size_t source, int line) const;
};

/// A literal's new text.
struct Replacement {
  std::size_t begin = 0, end = 0;
  std::string text;
  std::size_t source = 0;
};
/// The text with each [begin, end) replaced (non-overlapping, any order); every other byte kept.
std::string replace_ranges(const std::string& text, std::vector<Replacement> r);
/// Each of the program's files with the replacements that name it.
std::vector<ProgramSource> apply(const RobotProgram& p, const std::vector<Replacement>& r);

/// An arm's joints as a program sees them, and what the controller's axes are where the program
/// does not say (plan's and filter's options).
struct ArmAxes {
  std::vector<bool> prismatic;  ///< per joint
  /// Per joint: the value a locked joint is held at (rad, m; NaN for a driven joint); empty:
  /// every joint driven. A locked joint is none of a controller's axes (RAPID, KRL, INFORM).
  std::vector<double> held;
  /// The joints (0-based) the controller drives as its external axes, in its order; empty: the
  /// default (axis_map).
  std::vector<int> external_joints;
  /// INFORM: the encoder pulses per degree (per mm for a linear axis) of each of the
  /// controller's axes, in its order (S, L, U, R, B, T, then E); empty: not known.
  std::vector<double> pulses_per_unit;
  bool is_held(int j) const { return j < static_cast<int>(held.size()) && held[static_cast<std::size_t>(j)] == held[static_cast<std::size_t>(j)]; }
};

/// How a controller numbers a chain's joints (docs/program-filter.md, "Seven joints"). RAPID's
/// jointtarget, KRL's E6AXIS and INFORM's pulse positions hold six robot axes, then external
/// axes (eax_a, ...; E1, ...; Yaskawa's E): an arm of more joints gives the controller some of
/// them as external axes. ABB's seven-axis arms (IRB 14000, IRB 14050) number their third joint 7
/// and hold it in eax_a; KUKA's LBR under KRL calls its third joint E1; Yaskawa's seven-axis arms
/// order their pulses S, L, U, R, B, T, E with E their third joint; a six-axis arm on a track has
/// the track as its first external axis.
struct AxisMap {
  std::vector<int> robot;       ///< the chain joint (0-based) of each robot axis, in the controller's order
  std::vector<int> external;    ///< the chain joint of each external axis, in the controller's order
  std::vector<bool> prismatic;  ///< per chain joint
  std::vector<double> held;     ///< per chain joint: a locked joint's value, NaN where driven (ArmAxes::held)
  /// Per chain joint: INFORM's pulses per rad (per m); empty where not known.
  std::vector<double> pulses_per_si;
  int joints() const { return static_cast<int>(prismatic.size()); }
  /// The controller's axes in its order: the robot axes, then the external ones.
  std::vector<int> axes() const;
  /// "joint 3 is eax_a" for the program's comment and the command's output ("" for none).
  std::string describe(const char* first_external_name) const;
};
/// The map of an arm on a controller of `robot_axes` robot axes. Its driven joints (the locked
/// ones are no axis) in the chain's order, up to that many; past them `a.external_joints` are the
/// external axes and the rest the robot axes in the chain's order. Where none are named and one
/// driven joint is past them: the first prismatic driven joint (a track), else the third driven
/// joint (a seven-axis arm's). Throws pa10::Error for a joint named that is not the arm's, is
/// locked or is named twice, for more robot axes than the controller has (two joints past them
/// not named), and for pulses per unit not one per axis or not positive.
AxisMap axis_map(int robot_axes, const ArmAxes& a);
/// Every joint a robot axis, in the chain's order (URScript, CSV: a joint list holds every joint).
AxisMap chain_order(const std::vector<bool>& prismatic);

/// A joint target's joints in the chain's order, rad (m for a prismatic joint); a locked joint at
/// its held value. Throws pa10::Error saying what does not match: the count of axes, an external
/// axis not written or written as unused (9E9), pulses without their pulses per unit.
std::vector<double> chain_joints(const ProgramItem& x, const AxisMap& m);
/// The external axes a Cartesian target writes (RAPID's eax_a of a seven-axis arm: the joint the
/// controller holds there) put into a seed in the chain's order; unused ones (9E9) leave it.
void seed_external(const ProgramItem& x, const AxisMap& m, std::vector<double>& seed_rad);

/// A stop of a planned campaign (ProgramLanguage::plan).
struct PlannedStop {
  std::string name;
  std::vector<double> q_rad;
};
struct PlanOptions {
  std::string name = "pa10cal_plan";  ///< the program's (module's, KRL's DEF's) name
  double dwell_s = 2.0;               ///< the stop at each pose: the tracker's stable-point measurement
  double speed_fraction = 0.2;        ///< of the joints' speed (URScript rad/s, RAPID's v, KRL's %)
  ArmAxes arm;                        ///< the arm's joints (its types per joint: arm.prismatic)
};

/// One robot programming language.
class ProgramLanguage {
 public:
  virtual ~ProgramLanguage() = default;
  virtual ProgramFormat format() const = 0;
  virtual std::string_view name() const = 0;
  /// The file names it reads (".script", ...).
  virtual std::vector<std::string_view> extensions() const = 0;
  /// How many robot axes its joint targets hold before its external axes (RAPID, KRL: 6); a
  /// language whose joint lists hold every joint returns 0 (URScript, CSV).
  virtual int robot_axes() const { return 0; }
  /// The name of its first external axis (RAPID "eax_a", KRL "E1"; AxisMap::describe), "" for none.
  virtual const char* first_external_axis() const { return ""; }
  /// The map of an arm's joints on this language's axes (axis_map; chain_order where robot_axes() is 0).
  AxisMap axes(const ArmAxes& a) const;
  /// Read a program from its text(s); throws pa10::FileError (file:line) for what it cannot
  /// read: a pose literal without its numbers, an unterminated string or bracket.
  virtual RobotProgram parse(std::vector<ProgramSource> sources) const = 0;
  /// Read the program file at `path`, what the language reads with it (KRL's .dat of the same
  /// name beside it) and `references` (files read for their declarations: KRL's $config.dat).
  virtual RobotProgram read(const std::string& path, const std::vector<std::string>& references = {}) const;
  /// The replacements that write a pose target (T in the item's frame; q the joints the
  /// controller reaches it with, in the chain's order) or a joint target (q in rad, m, in the
  /// chain's order) in place of the item's; `m` (axes()) says which axis each joint is.
  virtual std::vector<Replacement> write_pose(const ProgramItem& x, const Eigen::Isometry3d& T_frame_tcp,
                                              const std::vector<double>& q_rad, const AxisMap& m) const = 0;
  virtual std::vector<Replacement> write_joints(const ProgramItem& x, const std::vector<double>& q_rad, const AxisMap& m) const = 0;
  /// The seed of the controller's IK for a Cartesian target (the chain's order), moved into the
  /// configuration the item's data names (RAPID's confdata, KRL's Turn, of its robot axes); the
  /// default keeps it.
  virtual void seed_configuration(const ProgramItem& x, const AxisMap& m, std::vector<double>& seed_rad) const;
  /// The controller's IK solution of a Cartesian target (the chain's order) moved by whole turns
  /// to the turn the item's data names (INFORM's RCONF: R, T and S at 180 degrees or more), the
  /// same posture; whether it moved a joint. The default moves none.
  virtual bool turn_solution(const ProgramItem& x, const AxisMap& m, std::vector<double>& q_rad) const;
  /// A program that drives a campaign's stops (joint moves, a dwell at each for the tracker) and
  /// names each stop as it reaches it; its files, named from `stem` (a path without extension).
  virtual std::vector<ProgramSource> plan(const std::vector<PlannedStop>& stops, const PlanOptions& o,
                                          const std::string& stem) const = 0;
};

/// The language of a format; of a file by its name (throws pa10::Error naming the file and the
/// names known); every one.
const ProgramLanguage& program_language(ProgramFormat f);
const ProgramLanguage& program_language_of(const std::string& path);
std::vector<const ProgramLanguage*> program_languages();
/// The format of a program file by its name (program_language_of).
ProgramFormat program_format_of(const std::string& path);

/// Read a program of one language from a text (tests, the fuzzer): parse({{origin, text}}).
RobotProgram parse_urscript(const std::string& text, const std::string& origin);
RobotProgram parse_rapid(const std::string& text, const std::string& origin);
/// KRL: the .src, its .dat (empty: none) and a $config.dat (empty: none).
RobotProgram parse_krl(const std::string& src, const std::string& src_origin, const std::string& dat = {},
                       const std::string& dat_origin = {}, const std::string& config = {}, const std::string& config_origin = {});
RobotProgram parse_program_csv(const std::string& text, const std::string& origin);
RobotProgram parse_inform(const std::string& text, const std::string& origin);
/// Read a program file in its language (program_language_of).
RobotProgram read_program(const std::string& path, const std::vector<std::string>& references = {});

/// The literals as a program writes them. URScript pose: `p[x, y, z, rx, ry, rz]` (7 decimals:
/// 0.1 um, 0.1 urad) with the rotation vector nearest to `near_rv`; joints: `[q1, ...]`.
std::string urscript_pose(const Eigen::Isometry3d& pose, const Vector3d& near_rv, const std::string& separator = ", ");
std::string urscript_joints(const std::vector<double>& q, const std::string& separator = ", ");
/// RAPID: a robtarget's position and orientation `[x, y, z],[q1, q2, q3, q4]` (mm, 4 decimals;
/// the quaternion with the sign of `near`, 9 decimals) with `middle` between them; a jointtarget's
/// robax `[a1, ...]` in degrees (5 decimals; mm for a prismatic joint).
std::string rapid_pose(const Eigen::Isometry3d& pose, const Eigen::Quaterniond& near, const std::string& separator,
                       const std::string& middle);
std::string rapid_joints(const std::vector<double>& q_rad, const std::vector<bool>& prismatic, const std::string& separator);
/// KRL: a frame's A, B, C (rad) with R = Rz(A) Ry(B) Rx(C), the solution nearest to `near`
/// (each angle within 2 pi of it); and its rotation.
Vector3d krl_abc(const Eigen::Matrix3d& R, const Vector3d& near = Vector3d::Zero());
Eigen::Matrix3d krl_rotation(const Vector3d& abc_rad);

}  // namespace pa10::io
