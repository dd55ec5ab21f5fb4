// The real TCP pose a calibration predicts, the controller's nominal one, and the command between.
#include "pa10/calib/program_filter.hpp"

#include "pa10/calib/residual.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/compensator/rotation.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <numbers>

namespace pa10::calib {

std::string_view to_string(TargetStatus s) {
  switch (s) {
    case TargetStatus::kOk: return "ok";
    case TargetStatus::kOutsideData: return "outside_data";
    case TargetStatus::kUnreachable: return "unreachable";
    case TargetStatus::kOutsideLimits: return "outside_limits";
    case TargetStatus::kBeyondBound: return "beyond_bound";
  }
  return "?";
}

struct ProgramCorrector::Impl {
  Calibration c;
  CompensatorParams p;
  KinematicModel nominal;          // the controller's chain, base frame
  Eigen::Isometry3d T_base_tracker;
  // The tool's motion on the flange, nominal to calibrated: the reflector's shift (one reflector),
  // the nests' rigid motion, the probe's turn about its centre.
  Eigen::Isometry3d tool_motion = Eigen::Isometry3d::Identity();
  bool orientation_measured = false;  // three reflectors or a probe: the flange's orientation identified
  std::vector<bool> locked, prismatic;
  std::vector<double> held;  // per joint: a locked joint's value, NaN for a driven one
};

ProgramCorrector::ProgramCorrector(const Calibration& c, PoseFilterOptions o, const io::Tool* nominal_tool)
    : m_(std::make_unique<Impl>()), o_(o) {
  m_->c = c;
  m_->p = io::make_compensator_params(c);
  // The program's base frame is where the controller's nominal model places the base: the
  // nominal chain registered on the calibration's data (a program taught or planned on the
  // nominal arm lives there). The controller's chain is that nominal chain with its base at the
  // identity.
  ParamVector pn = c.nominal_registered.size() == c.parameters.size() ? c.nominal_registered : c.robot.nominal_parameters();
  m_->T_base_tracker = tracker_from_base(pn).inverse();
  pn.head(6).setZero();
  m_->nominal = KinematicModel(c.robot.structure(), pn);
  const ChainStructure s = c.robot.structure();
  for (int j = 0; j < s.joints(); ++j) {
    m_->locked.push_back(s.joint(j).locked);
    m_->prismatic.push_back(s.joint(j).type == JointType::kPrismatic);
    m_->held.push_back(s.joint(j).locked ? s.joint(j).locked_value : std::nan(""));
  }
  const Vector3d c0 = c.parameters.segment<3>(s.reflector()), n0 = c.robot.reflector_in_flange_m;
  m_->orientation_measured = c.tool.probe || c.tool.smr.size() >= 2;
  m_->tool_motion = Eigen::Translation3d(c0 - n0) * Eigen::Isometry3d::Identity();
  if (!m_->orientation_measured) return;
  if (!nominal_tool && c.nominal_tool) nominal_tool = &*c.nominal_tool;  // the one calibrate --tool kept
  if (!nominal_tool) {
    throw Error("the calibration measured " + std::string(c.tool.probe ? "a 6-DoF probe" : std::to_string(c.tool.smr.size() + 1) + " reflectors") +
                ": give the campaign's tool file (the nests' nominal places on the flange, which the TCP is rigid with), or "
                "calibrate with --tool to keep it in the calibration");
  }
  if (c.tool.probe) {
    // The probe's calibrated orientation against its nominal one, about its centre (the reflector).
    m_->tool_motion.linear() = c.tool.R_flange_probe * nominal_tool->R_flange_probe.transpose();
    m_->tool_motion.translation() = c0 - m_->tool_motion.linear() * n0;
    return;
  }
  Eigen::Matrix3Xd nom(3, static_cast<Eigen::Index>(c.tool.smr.size()) + 1), cal(3, nom.cols());
  nom.col(0) = n0;
  cal.col(0) = c0;
  for (std::size_t k = 0; k < c.tool.smr.size(); ++k) {
    const int at = nominal_tool->index_of(c.tool.smr[k]);
    if (at < 0) throw Error("the tool file has no reflector " + std::to_string(c.tool.smr[k]) + ", which the calibration measured");
    nom.col(static_cast<Eigen::Index>(k) + 1) = nominal_tool->offset_m[static_cast<std::size_t>(at)];
    cal.col(static_cast<Eigen::Index>(k) + 1) = c.tool.offset_m[k];
  }
  m_->tool_motion = Eigen::Isometry3d(Eigen::umeyama(nom, cal, false));
}

ProgramCorrector::~ProgramCorrector() = default;

int ProgramCorrector::joints() const { return m_->p.model.joints(); }
const std::vector<bool>& ProgramCorrector::prismatic() const { return m_->prismatic; }
const std::vector<double>& ProgramCorrector::held() const { return m_->held; }
const JointVector& ProgramCorrector::reference() const { return m_->p.reference; }
const JointLimits& ProgramCorrector::limits() const { return m_->p.limits; }

namespace {
Eigen::Isometry3d pose_of(const Matrix3d& R, const Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}
}  // namespace

Eigen::Isometry3d ProgramCorrector::nominal_tcp(const JointVector& q, const Eigen::Isometry3d& T_flange_tcp) const {
  Matrix3d R;
  Vector3d t;
  m_->nominal.flange_pose(q, R, t);
  return pose_of(R, t) * T_flange_tcp;
}

JointVector ProgramCorrector::effective(const JointVector& x) const {
  const CompensatorParams& p = m_->p;
  JointVector e = x;
  if (p.input == NetworkInput::kPosition) {
    e += p.net_position.evaluate(p.model.position(x));
  } else if (p.input == NetworkInput::kJoints) {
    e += p.net_joints.evaluate(x);
  }
  return e;
}

Eigen::Isometry3d ProgramCorrector::calibrated_flange(const JointVector& qe) const {
  const CompensatorParams& p = m_->p;
  Matrix3d R;
  Vector3d t;
  p.model.flange_pose(qe + p.model.joint_deflection(qe), R, t);  // Method I's deflection at its effective joints
  return pose_of(R, t);
}

Matrix3d ProgramCorrector::flange_turn(const JointVector& from) const {
  return (m_->T_base_tracker.linear() * calibrated_flange(effective(from)).linear()).transpose() *
         nominal_tcp(from, Eigen::Isometry3d::Identity()).linear();
}

Eigen::Isometry3d ProgramCorrector::real_tcp(const JointVector& q, const Eigen::Isometry3d& T_flange_tcp, const Matrix3d* flange_turn) const {
  const CompensatorParams& p = m_->p;
  // The real arm at command q is the calibrated model at q + dq (the network's correction) plus
  // the residual (docs/calibration.md, "Compensation").
  const JointVector qr = effective(q);
  if (!m_->orientation_measured) {
    // One reflector: the campaign measured a point, not the flange's orientation (which the fit
    // leaves free about that point). The reflector where the calibration puts it, its lever arm
    // to the TCP as the nominal chain has it; the orientation the nominal chain's, or the
    // calibrated flange's turned by flange_turn.
    Vector3d x = p.model.position(qr);
    if (p.residual.has_mean) x += p.residual.evaluate(qr, x);
    const Eigen::Isometry3d F = nominal_tcp(q, Eigen::Isometry3d::Identity());
    Eigen::Isometry3d T = F * T_flange_tcp;
    if (flange_turn) T.linear() = m_->T_base_tracker.linear() * calibrated_flange(qr).linear() * *flange_turn * T_flange_tcp.linear();
    T.translation() = m_->T_base_tracker * x + F.linear() * (T_flange_tcp.translation() - m_->c.robot.reflector_in_flange_m);
    return T;
  }
  // The tool carries the nests: their calibrated against their nominal places (which hold what
  // the flange's calibrated orientation trades with them) move the TCP with them.
  Eigen::Isometry3d T = calibrated_flange(qr) * m_->tool_motion * T_flange_tcp;
  if (p.residual.has_mean) T.translation() += p.residual.evaluate(qr, p.model.position(qr));
  return m_->T_base_tracker * T;
}

bool ProgramCorrector::solve(bool real, const Eigen::Isometry3d& T, const Eigen::Isometry3d& T_flange_tcp, const JointVector& q0,
                             JointVector& q, std::string* why) const {
  const int n = joints();
  const double L = o_.orientation_length_m;
  const Matrix3d G = real && !m_->orientation_measured ? flange_turn(q0) : Matrix3d::Identity();  // one reflector: from q0 on
  auto pose = [&](const JointVector& x) { return real ? real_tcp(x, T_flange_tcp, &G) : nominal_tcp(x, T_flange_tcp); };
  auto error = [&](const Eigen::Isometry3d& X) {
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = T.translation() - X.translation();
    e.tail<3>() = L * rotation_log(T.linear() * X.linear().transpose());
    return e;
  };
  q = q0;
  Eigen::Isometry3d X = pose(q);
  Eigen::Matrix<double, 6, 1> e = error(X);
  double lambda = 1e-6;
  const double h = 1e-6;
  for (int it = 0; it < o_.max_iterations; ++it) {
    Eigen::MatrixXd J(6, n);
    for (int j = 0; j < n; ++j) {
      if (m_->locked[static_cast<std::size_t>(j)]) {
        J.col(j).setZero();
        continue;
      }
      JointVector qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      const Eigen::Isometry3d Xp = pose(qp), Xm = pose(qm);
      J.col(j).head<3>() = (Xp.translation() - Xm.translation()) / (2 * h);
      J.col(j).tail<3>() = L * rotation_log(Xp.linear() * Xm.linear().transpose()) / (2 * h);
    }
    if (e.norm() < o_.tolerance_m) {
      if (n <= 6) return true;
      // Redundant: reached; the null-space pull toward q0 has settled when its step is small.
      const Eigen::MatrixXd Jp = J.completeOrthogonalDecomposition().pseudoInverse();
      const Eigen::VectorXd null = (Eigen::MatrixXd::Identity(n, n) - Jp * J) * (q0 - q);
      if (null.norm() < 1e-9) return true;
      const JointVector qn = q + 0.5 * null;
      const Eigen::Isometry3d Xn = pose(qn);
      q = qn;
      X = Xn;
      e = error(X);
      continue;
    }
    // Levenberg-Marquardt on the weighted pose error; for a redundant arm the minimum-norm step
    // plus a pull toward q0 in the null space (the posture-keeping solution).
    bool improved = false;
    for (int tries = 0; tries < 12 && !improved; ++tries) {
      const Eigen::MatrixXd A = J * J.transpose() + lambda * Eigen::MatrixXd::Identity(6, 6);
      Eigen::VectorXd dq = J.transpose() * A.ldlt().solve(e);
      if (n > 6) {
        const Eigen::MatrixXd Jp = J.completeOrthogonalDecomposition().pseudoInverse();
        dq += 0.5 * (Eigen::MatrixXd::Identity(n, n) - Jp * J) * (q0 - q);
      }
      const JointVector qt = q + dq;
      const Eigen::Isometry3d Xt = pose(qt);
      const Eigen::Matrix<double, 6, 1> et = error(Xt);
      if (et.norm() < e.norm() || (n > 6 && et.norm() < o_.tolerance_m)) {
        q = qt;
        X = Xt;
        e = et;
        lambda = std::max(lambda / 10, 1e-12);
        improved = true;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;  // stationary: the least-squares pose (fewer than 6 joints), or stuck
  }
  if (e.head<3>().norm() < 1e-7 && e.tail<3>().norm() < 1e-7 * L) return true;
  if (why) {
    *why = "the pose is not reached: " + std::to_string(e.head<3>().norm() * 1e3) + " mm and " +
           std::to_string(e.tail<3>().norm() / L * 1e3) + " mrad off after " + std::to_string(o_.max_iterations) +
           " iterations";
  }
  return false;
}

void ProgramCorrector::finish(FilteredTarget& f, const Eigen::Isometry3d& programmed, const Eigen::Isometry3d& T_flange_tcp) const {
  f.pose = nominal_tcp(f.q_rad, T_flange_tcp);
  f.correction_m = (f.pose.translation() - programmed.translation()).norm();
  f.correction_rad = rotation_log(f.pose.linear() * programmed.linear().transpose()).norm();
  f.sigma_m = predicted_sigma_m(m_->c, {f.q_rad}).front();
  const CompensatorParams& p = m_->p;
  if (!p.limits.contains(f.q_rad)) {
    f.status = TargetStatus::kOutsideLimits;
    f.detail = "the corrected joints leave the joint limits";
    return;
  }
  if (f.correction_m > o_.max_correction_m || f.correction_rad > o_.max_correction_rad) {
    f.status = TargetStatus::kBeyondBound;
    f.detail = "the correction (" + std::to_string(f.correction_m * 1e3) + " mm, " + std::to_string(f.correction_rad * 1e3) +
               " mrad) is beyond the bound (" + std::to_string(o_.max_correction_m * 1e3) + " mm, " +
               std::to_string(o_.max_correction_rad * 1e3) + " mrad)";
    return;
  }
  if (p.residual.empty()) {
    f.coverage = Coverage::kUnknown;
  } else {
    double distance = 0;
    p.residual.evaluate(f.q_rad, p.model.position(f.q_rad), &distance);
    f.coverage = p.residual.covers(distance) ? Coverage::kInside : Coverage::kOutside;
  }
  f.status = f.coverage == Coverage::kOutside ? TargetStatus::kOutsideData : TargetStatus::kOk;
}

FilteredTarget ProgramCorrector::pose_target(const Eigen::Isometry3d& T_base_tcp, const Eigen::Isometry3d& T_flange_tcp,
                                             const JointVector& seed) const {
  FilteredTarget f;
  f.pose = T_base_tcp;
  if (!solve(false, T_base_tcp, T_flange_tcp, seed, f.q_nominal_rad, &f.detail)) {
    f.detail = "the controller's nominal IK: " + f.detail;
    f.q_rad = f.q_nominal_rad;
    return f;
  }
  if (!solve(true, T_base_tcp, T_flange_tcp, f.q_nominal_rad, f.q_rad, &f.detail)) {
    f.detail = "the calibrated model: " + f.detail;
    return f;
  }
  finish(f, T_base_tcp, T_flange_tcp);
  return f;
}

FilteredTarget ProgramCorrector::joint_target(const JointVector& q_nominal, const Eigen::Isometry3d& T_flange_tcp) const {
  FilteredTarget f;
  f.q_nominal_rad = q_nominal;
  const Eigen::Isometry3d programmed = nominal_tcp(q_nominal, T_flange_tcp);
  f.pose = programmed;
  if (!solve(true, programmed, T_flange_tcp, q_nominal, f.q_rad, &f.detail)) {
    f.detail = "the calibrated model: " + f.detail;
    f.q_rad = q_nominal;
    return f;
  }
  finish(f, programmed, T_flange_tcp);
  return f;
}

ProgramFilterResult filter_program(const io::RobotProgram& program, const ProgramCorrector& corrector,
                                   const ProgramFilterOptions& options) {
  const io::ProgramLanguage& language = io::program_language(program.format);
  ProgramFilterResult r;
  r.gaps = program.gaps;
  const int n = corrector.joints();
  Eigen::Isometry3d tcp = options.T_flange_tcp;
  JointVector previous = corrector.reference();
  std::vector<io::Replacement> edits;
  // Which of the arm's joints each of the language's axes is (a seven-joint arm's external axis).
  io::ArmAxes arm;
  arm.prismatic = corrector.prismatic();
  arm.held = corrector.held();
  arm.external_joints = options.external_joints;
  arm.pulses_per_unit = options.pulses_per_unit;
  const io::AxisMap axes = language.axes(arm);
  // The one undeclared tool (and frame) the options stand for.
  std::string tool_ref, frame_ref;
  auto stand_in = [&](const io::ProgramItem& x, const std::string& ref, std::string& held, const char* option) {
    if (ref.empty()) return;
    if (!held.empty() && held != ref) {
      throw FileError(program.sources.at(x.source).path, x.line, x.command,
                      "moves with " + ref + " after " + held + ", neither declared in the files read: " + option +
                          " stands for one (give the controller's $config.dat)");
    }
    held = ref;
  };
  for (const io::ProgramItem& x : program.items) {
    if (x.kind == io::ProgramItem::Kind::kTool) {
      tcp = x.pose;
      continue;
    }
    stand_in(x, x.tool_ref, tool_ref, "--tcp");
    stand_in(x, x.frame_ref, frame_ref, "--frame");
    const Eigen::Isometry3d& tool = x.has_tcp ? x.tcp : x.tool_ref.empty() ? tcp : options.T_flange_tcp;
    const Eigen::Isometry3d& frame = x.has_frame ? x.frame : options.T_base_frame;
    FilteredItem f;
    f.item = x;
    if (x.kind == io::ProgramItem::Kind::kJoints) {
      std::vector<double> q;
      try {
        q = io::chain_joints(x, axes);
      } catch (const Error& e) {
        throw FileError(program.sources.at(x.source).path, x.line, x.command, std::string(e.what()) + " (the calibration's arm)");
      }
      f.result = corrector.joint_target(Eigen::Map<const Eigen::VectorXd>(q.data(), n), tool);
    } else {
      std::vector<double> seed(previous.data(), previous.data() + n);
      if (static_cast<int>(x.seed.size()) == n) seed = x.seed;
      if (static_cast<int>(x.joints.size()) == n) seed = io::chain_joints(x, axes);  // a CSV row's configuration
      io::seed_external(x, axes, seed);  // RAPID's eax_a of a seven-axis arm: the joint the controller keeps
      language.seed_configuration(x, axes, seed);
      f.result = corrector.pose_target(frame * x.pose, tool, Eigen::Map<const Eigen::VectorXd>(seed.data(), n));
      // The turn the item names (INFORM's RCONF), of the same posture: solved again from there.
      std::vector<double> turned(f.result.q_nominal_rad.data(), f.result.q_nominal_rad.data() + n);
      if (f.result.status != TargetStatus::kUnreachable && language.turn_solution(x, axes, turned)) {
        f.result = corrector.pose_target(frame * x.pose, tool, Eigen::Map<const Eigen::VectorXd>(turned.data(), n));
      }
    }
    if (refused(f.result.status)) {
      ++r.refused;
    } else {
      previous = f.result.q_nominal_rad;
      if (f.result.correction_m >= options.unchanged_below_m || f.result.correction_rad >= options.unchanged_below_rad) {
        const std::vector<double> q(f.result.q_rad.data(), f.result.q_rad.data() + n);
        const auto e = x.kind == io::ProgramItem::Kind::kJoints ? language.write_joints(x, q, axes)
                                                                : language.write_pose(x, frame.inverse() * f.result.pose, q, axes);
        edits.insert(edits.end(), e.begin(), e.end());
        f.rewritten = true;
      }
    }
    r.targets.push_back(std::move(f));
  }
  r.files = io::apply(program, edits);
  return r;
}

}  // namespace pa10::calib
