#pragma once
// Measurement campaigns: drive the arm over CAN through joint configurations, settle, measure
// with the tracker, append + fsync each row; resumable. Embedded mode ("loopback") runs the
// controller emulator and the tracker emulator (127.0.0.1 TCP) inside the process.
#include "pa10/io/calibration_file.hpp"
#include "pa10/io/csv.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/compensator/robot.hpp"
#include "pa10/drivers/pa10_driver.hpp"
#include "pa10/runtime/session.hpp"

#include <atomic>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace pa10::runtime {

/// One reading of a point: reflector `smr` (0: the chain's own), in 3D or, for the 6-DoF probe
/// (smr 0 only), in the tracker's 6-DoF stationary mode.
struct CampaignTarget {
  int smr = 0;
  bool six_dof = false;
};

/// The targets of a tool: its probe (6-DoF, smr 0) or its reflectors smr 0 and the tool's
/// ids, in that order. A probe and further reflectors in one campaign are refused (the file
/// would mix rows with and without an orientation).
std::vector<CampaignTarget> campaign_targets(const io::Tool& tool);

struct CampaignOptions {
  RunOptions run;  ///< bus, tracker, speeds, settling, tracker readings
  /// When set: true while the arm is enabled and streamed (after bring-up, before the hold and
  /// servo-off), for fault injectors that must hit a moving arm.
  std::atomic<bool>* streaming = nullptr;
  /// SCHED_FIFO priority of the campaign's thread where granted (ignore policy).
  int priority = 20;
  /// What is measured at every point, in this order, one row each (empty: the chain's
  /// reflector, smr 0, in 3D). See campaign_targets().
  std::vector<CampaignTarget> targets;
  /// Where reflector `smr` is expected at joints q (tracker frame, m): the beam is pointed there
  /// before each reflector is measured when there are several. Required then.
  std::function<Vector3d(int smr, const JointVector& q)> aim;
  /// Drift checks: every this many points (0: none) the arm returns to `drift_reference` and
  /// every target is measured there, rows marked `drift_check` (point ids -1, -2, ...), also at
  /// the start of a run and at its end. A check farther than `max_drift_m` from the campaign's
  /// first ends the campaign (the arm held and switched off; CampaignResult::drift_exceeded).
  int drift_check_every = 0;
  JointVector drift_reference;
  double max_drift_m = std::numeric_limits<double>::infinity();
};

/// The arm faulted during a campaign (it has been held and switched off): which driver fault.
class ArmFaulted : public Error {
 public:
  ArmFaulted(drivers::DriverFault f, const std::string& msg) : Error(msg), fault_(f) {}
  drivers::DriverFault fault() const { return fault_; }

 private:
  drivers::DriverFault fault_;
};

struct CampaignPoint {
  int id = 0;
  JointVector q_rad;  ///< commanded joints (the arm's joint count)
};

/// The campaign's points for targets (tracker frame): each solved by the nominal IK from the
/// description's reference posture, ids 0, 1, ...; an unreachable target is an error naming it.
std::vector<CampaignPoint> points_from_targets(const RobotDescription& robot, const std::vector<Vector3d>& targets);
/// Postures straight from a joints CSV (e.g. `select-points --candidates` output), each within the
/// joint limits (else an error naming the file, line and column); ids are the row numbers, so a
/// resumed campaign on the same file skips the same points.
std::vector<CampaignPoint> points_from_joints(const RobotDescription& robot, const io::CsvTable& t);

struct CampaignResult {
  int measured = 0, skipped = 0, failed = 0;  ///< readings (one per target and point)
  bool interrupted = false;
  int drift_checks = 0;       ///< drift checks measured in this run
  double max_drift_m = 0;     ///< the largest distance of a check from the campaign's first
  bool drift_exceeded = false;
  std::vector<io::Measurement> rows;  ///< this run's rows (joints from feedback)
  double seconds = 0;
};

/// Drive through `points` on the arm behind `link`, appending to `out_csv` (columns point_id,
/// q1_rad..qN_rad, x_mm..z_mm, ux_mm..uz_mm, and smr / qw..qz, urot_mrad for a tool with
/// several reflectors / a probe; joints as the arm reports them when the measurement begins):
/// at every point each target in turn. With `resume`, the (point, reflector) readings already
/// in the file are skipped (a point whose readings are all there is not visited); without it an
/// existing file is an error. `stop` interrupts safely. On every way out (return, fault, exception) the arm is
/// held and switched off; a driver fault throws ArmFaulted after that.
CampaignResult run_campaign(const std::vector<CampaignPoint>& points, const std::string& out_csv, bool resume, const ArmLink& link,
                            const CampaignOptions& o, const std::atomic<bool>& stop);

}  // namespace pa10::runtime
