#pragma once
/// @file iso9283.hpp
/// ISO 9283:1998 pose characteristics from position measurements (docs/iso9283.md): the five
/// test poses on the test cube's diagonal plane, the cycle order, and per pose the pose accuracy
/// AP (7.2.1) and pose repeatability RP (7.2.2), and the distance accuracy AD and repeatability
/// RD between P2 and P4 (7.4). Positions only: a single reflector gives no orientation, so the
/// orientation parts (AP_a, AP_b, AP_c, RP_a, ...) are not computed.
///
/// Frames: everything here is in the robot base frame [m]; the caller maps tracker readings
/// into it with the registration it used for the commanded poses.
#include "pa10/calib/io_types.hpp"
#include "pa10/compensator/compensator.hpp"
#include "pa10/compensator/robot.hpp"

#include <Eigen/Geometry>

#include <array>
#include <functional>
#include <string>
#include <vector>

namespace pa10::calib::iso9283 {

/// The test cube (ISO 9283 6.8.2): axes parallel to the base frame, centre and edge length.
struct Cube {
  Vector3d center_base_m = Vector3d::Zero();
  double side_m = 0.0;
};

/// The default test cube for the PA10-7C: the paper's teaching volume (the 5 x 5 x 4 grid's box),
/// centre (500, 100, 600) mm in the base frame, side 300 mm (its smallest extent).
inline const Cube kPaperCube{Vector3d(0.5, 0.1, 0.6), 0.3};
/// The largest cube of a working box's horizontal extent, centred in it: edge 3/4 of the smaller
/// horizontal extent, at most the box's height (the PA10's box gives kPaperCube).
Cube cube_in(const RobotDescription::Box& box);

/// P1..P5 (index 0 = P1) on the cube's diagonal plane C1-C2-C7-C8, a rectangle through the
/// bottom edge C1-C2 (z = -a/2, y = -a/2; C1 at x = -a/2, C2 at x = +a/2) and the top edge C7-C8
/// (z = +a/2, y = +a/2; C7 at x = -a/2, C8 at x = +a/2), offsets from the centre. P1 is the
/// cube's centre; P2..P5 lie on the plane's diagonals C1-C8 and C2-C7 at 10 % of the diagonal's
/// length from C1 (P2), C2 (P3), C8 (P4) and C7 (P5) (6.8.3): P2-P4 is one diagonal, P3-P5 the
/// other, and the cycle P1, P5, P4, P3, P2 goes round the rectangle.
std::array<Vector3d, 5> test_poses(const Cube& cube);

/// The poses of one cycle in the order the standard moves through them: P1, P5, P4, P3, P2
/// (then P1 of the next cycle), so every pose is always approached from the same pose.
constexpr std::array<int, 5> kCycleOrder{1, 5, 4, 3, 2};

/// One measured visit of a test pose.
struct Visit {
  int cycle = 0;                          ///< 1-based
  int pose = 0;                           ///< 1..5
  Vector3d commanded_base_m = Vector3d::Zero();
  Vector3d attained_base_m = Vector3d::Zero();
  /// A 6-DoF probe's reading: the attained orientation R_base_probe, and the commanded one where
  /// it is known (has_commanded_orientation).
  bool has_orientation = false, has_commanded_orientation = false;
  Matrix3d attained_R_base = Matrix3d::Identity();
  Matrix3d commanded_R_base = Matrix3d::Identity();
};

/// The position characteristics of one pose visited n times: AP_P (7.2.1) and RP_l (7.2.2).
/// The frame is the caller's (the base frame here; `validate` uses the tracker's).
struct PositionResult {
  int pose = 0;
  int n = 0;                              ///< visits
  Vector3d commanded_base_m = Vector3d::Zero();
  Vector3d mean_base_m = Vector3d::Zero();  ///< barycentre of the attained positions
  Vector3d ap_xyz_m = Vector3d::Zero();   ///< AP_x, AP_y, AP_z: barycentre - commanded
  double ap_m = 0.0;                      ///< AP_P = |barycentre - commanded|
  double l_mean_m = 0.0;                  ///< mean distance of the attained from the barycentre
  double s_l_m = 0.0;                     ///< their standard deviation (n - 1)
  double rp_m = 0.0;                      ///< RP_l = l_mean + 3 S_l
};
/// AP and RP of the visits `attained` of a pose commanded at `commanded` (pose 0).
PositionResult position_characteristics(const Vector3d& commanded, const std::vector<Vector3d>& attained);

struct PoseResult : PositionResult {
  /// Orientation (every visit of the pose a 6-DoF reading): the deviations as small rotations
  /// about the base axes (a, b, c about x, y, z), of the visits from their mean orientation (the
  /// chordal mean) and of the mean from the commanded one.
  bool orientation = false;
  bool orientation_accuracy = false;      ///< the commanded orientation was known
  Vector3d ap_abc_rad = Vector3d::Zero(); ///< AP_a, AP_b, AP_c (7.2.1): mean - commanded
  Vector3d s_abc_rad = Vector3d::Zero();  ///< S_a, S_b, S_c: the visits' standard deviations (n - 1)
  Vector3d rp_abc_rad = Vector3d::Zero(); ///< RP_a, RP_b, RP_c = +-3 S (7.2.2)
};

struct DistanceResult {
  int from = 2, to = 4;
  int n = 0;                              ///< cycles with both poses measured
  double commanded_m = 0.0;               ///< D_c = |P_c,from - P_c,to|
  double mean_m = 0.0;                    ///< mean attained distance
  double ad_m = 0.0;                      ///< AD_P = mean - D_c
  double s_d_m = 0.0;                     ///< standard deviation of the attained distances
  double rd_m = 0.0;                      ///< RD = 3 S_D (the standard writes it as +- RD)
};

struct Result {
  std::array<PoseResult, 5> poses{};
  DistanceResult distance;
  int cycles = 0;                         ///< distinct cycles among the visits
};

/// Evaluate visits (any order). Throws pa10::Error when a pose has fewer than 2 visits, when
/// one pose's visits disagree on its commanded position, or when a (cycle, pose) appears twice.
Result evaluate(const std::vector<Visit>& visits);

/// One row of a plan: the visit the campaign makes (its point_id is `visit`).
struct PlanRow {
  int visit = 0;                             ///< 0-based row, the campaign's point_id
  int cycle = 0;                             ///< 1-based
  int pose = 0;                              ///< 1..5
  Vector3d commanded_base_m = Vector3d::Zero();
  Vector3d commanded_tracker_m = Vector3d::Zero();  ///< the same point, registered
  JointVector q_rad;                         ///< the joints the campaign drives
};

/// How a plan is made. `registration` is the nominal model whose base pose places the robot in
/// the tracker frame (a calibration's `nominal_registered`, or the description's nominal);
/// without a compensator, the joints are its IK from the reference posture (the uncompensated
/// arm); with one, they are the compensator's commands for the registered targets.
struct PlanOptions {
  RobotDescription robot;
  ParamVector registration;  ///< the parameters of robot's chain
  Cube cube;
  int cycles = 30;
  const CompensatorParams* compensator = nullptr;
};

/// The plan: every cycle visits P1, P5, P4, P3, P2 with the same joints per pose. Throws
/// pa10::Error naming the pose (and why) when one is unreachable or its correction refused.
std::vector<PlanRow> make_plan(const PlanOptions& s);

/// Plan CSV: visit, cycle, pose, x_base_mm..z_base_mm (commanded, base frame), x_mm..z_mm (the
/// same, tracker frame), q1_rad..q7_rad. `campaign --joints` drives it as it is.
void write_plan(const std::string& path, const std::vector<PlanRow>& plan, const std::string& comment = {});
/// Read one back; errors name the file, line and column (a pose outside 1..5, a commanded
/// position that changes between visits of the same pose, a visit number out of order).
std::vector<PlanRow> plan_from(const CsvTable& t);

/// The visits of `plan` measured in `measurements` (a campaign's file: point_id, q1_rad..q7_rad,
/// x_mm..z_mm, tracker frame), mapped into the base frame by `tracker_from_base`. Of a tool with
/// several reflectors only the chain's own (smr 0) is the pose's; the others' rows are skipped
/// and counted in `others`. A 6-DoF row (qw..qz) gives the visit its orientation, and with
/// `commanded_R_tracker` (the commanded orientation at the planned joints, tracker frame) the
/// commanded one. Checks that
/// the plan's two commanded columns agree under that registration (else the plan was made with
/// another one), that every point_id is a visit of the plan and that its joints are the plan's;
/// errors name file, line and column. Planned visits that were not measured are counted in
/// `missing` (the evaluation then runs on the others).
std::vector<Visit> measured_visits(const std::vector<PlanRow>& plan, const std::string& plan_origin, const CsvTable& measurements,
                                   const Eigen::Isometry3d& tracker_from_base, int* missing = nullptr, int* others = nullptr,
                                   const std::function<Matrix3d(const JointVector&)>& commanded_R_tracker = {});

}  // namespace pa10::calib::iso9283
