// A calibration at another tracker station: the station's fit and the calibration moved there.
#include "pa10/calib/station.hpp"

#include "pa10/calib/identification.hpp"
#include "pa10/calib/pipeline.hpp"
#include "pa10/calib/residual.hpp"
#include "pa10/compensator/rotation.hpp"
#include "pa10/compensator/text.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>

namespace pa10::calib {

const EnumNames<Registration>& registration_names() {
  static const EnumNames<Registration> t{
      "registration", {{"rigid", Registration::kRigid}, {"rigid+tool", Registration::kRigidTool}, {"none", Registration::kNone}}};
  return t;
}

namespace {

Matrix3d skew(const Vector3d& v) {
  Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

/// The station's 1 sigma beyond which a set of poses does not pin it (at the expected sigma).
constexpr double kMaxRotationSigma_rad = 1e-3;
constexpr double kMaxShiftSigma_m = 1e-3;

int unknowns(Registration r) { return r == Registration::kRigidTool ? 9 : r == Registration::kRigid ? 6 : 0; }

/// What to add, from the (column-scaled, unit) direction the poses leave free.
std::string degenerate_advice(const Eigen::VectorXd& null, Registration r) {
  if (r == Registration::kRigidTool && null.tail<3>().norm() > 0.5) {
    return "the flange's orientation hardly varies between them, so the reflector's shift cannot be told from the "
           "tracker's translation: add poses with the wrist turned differently (or register rigid)";
  }
  return "they lie on one line, so the rotation about it is free: add poses off that line (at least 3 not on one line, "
         "well spread over the working box)";
}

}  // namespace

Vector3d Station::apply(const Vector3d& p_cal, const Matrix3d& R_cal_flange) const {
  return T_new_cal * (p_cal + R_cal_flange * reflector_shift_m);
}

int Station::unknowns() const { return calib::unknowns(registration); }

Station::Jacobian Station::jacobian(const Vector3d& p_cal, const Matrix3d& R_cal_flange) const {
  Jacobian J(3, unknowns());
  if (registration == Registration::kNone) return J;
  J.leftCols<3>().setIdentity();
  J.middleCols<3>(3) = -skew(apply(p_cal, R_cal_flange));
  if (registration == Registration::kRigidTool) J.rightCols<3>() = T_new_cal.linear() * R_cal_flange;
  return J;
}

double Station::sigma_m(const Vector3d& p_cal, const Matrix3d& R_cal_flange) const {
  if (covariance.rows() == 0) return 0.0;
  const auto J = jacobian(p_cal, R_cal_flange);
  return std::sqrt(std::max(0.0, (J * covariance * J.transpose()).trace() / 3.0));
}

double Station::rotation_sigma_rad() const {
  if (covariance.rows() < 6) return 0.0;
  return std::sqrt(covariance.block<3, 3>(3, 3).diagonal().maxCoeff());
}

double calibration_noise_m(const Calibration& c) {
  if (c.residual && c.residual->has_mean()) return c.residual->noise_std_m;
  if (const auto* f = c.fit.last()) return f->noise_mm * 1e-3;
  return 0.0;
}

Expected expected_at(const Calibration& c, const std::vector<Measurement>& m) {
  const auto p = std::make_unique<CompensatorParams>(make_compensator_params(c));
  const KinematicModel model = c.model();
  const std::vector<Measurement> rows = as_primary(model, c.tool, m);
  std::vector<JointVector> q;
  q.reserve(rows.size());
  for (const auto& x : rows) q.push_back(x.q_rad);
  const std::vector<double> model_sigma = predicted_sigma_m(c, q);
  const double noise = calibration_noise_m(c);
  Expected e;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    e.position_cal_m.push_back(predict(*p, rows[i].q_rad));
    e.R_cal_flange.push_back(predicted_orientation(model, io::Tool{}, rows[i].q_rad));
    e.sigma_m.push_back(std::hypot(model_sigma[i], noise));
    e.sigma_noise_m.push_back(c.residual ? e.sigma_m.back() : noise);
    e.measured_m.push_back(rows[i].p_tracker_m);
  }
  return e;
}

Station fit_station(const Expected& e, const std::vector<int>& use, Registration r) {
  Station s;
  s.registration = r;
  s.poses = static_cast<int>(use.size());
  if (r == Registration::kNone) {
    double ss = 0;
    for (int i : use) ss += (e.measured_m[i] - e.position_cal_m[i]).squaredNorm();
    s.rms_m = use.empty() ? 0.0 : std::sqrt(ss / (3.0 * static_cast<double>(use.size())));
    return s;
  }
  const int n = unknowns(r);
  const int need = r == Registration::kRigidTool ? 4 : 3;
  if (static_cast<int>(use.size()) < need) {
    throw NumericalError("a " + registration_names().name(r) + " station needs at least " + std::to_string(need) + " poses, got " +
                         std::to_string(use.size()) + ": add poses well spread over the working box");
  }
  // The closed form (no weights, no tool), then Gauss-Newton with the weights.
  Eigen::Matrix3Xd src(3, use.size()), dst(3, use.size());
  for (std::size_t k = 0; k < use.size(); ++k) {
    src.col(static_cast<Eigen::Index>(k)) = e.position_cal_m[use[k]];
    dst.col(static_cast<Eigen::Index>(k)) = e.measured_m[use[k]];
  }
  s.T_new_cal = Eigen::Isometry3d(Eigen::umeyama(src, dst, false));
  // The weighted normal equations of the rows at station s: N, J^T W r, chi-square, sum of r^2.
  struct Normal {
    Eigen::MatrixXd N;
    Eigen::VectorXd g;
    double chi2 = 0, ss = 0;
  };
  auto normal = [&](const Station& at) {
    Normal q{Eigen::MatrixXd::Zero(n, n), Eigen::VectorXd::Zero(n)};
    for (int i : use) {
      const Vector3d res = e.measured_m[i] - at.apply(e.position_cal_m[i], e.R_cal_flange[i]);
      const double w = 1.0 / std::max(e.sigma_m[i] * e.sigma_m[i], 1e-24);
      const auto J = at.jacobian(e.position_cal_m[i], e.R_cal_flange[i]);
      q.N.noalias() += w * J.transpose() * J;
      q.g.noalias() += w * J.transpose() * res;
      q.chi2 += w * res.squaredNorm();
      q.ss += res.squaredNorm();
    }
    return q;
  };
  const std::string poses = "the " + std::to_string(use.size()) + " poses do not pin the station";
  for (int it = 0; it < 20; ++it) {
    const Normal q = normal(s);
    // Degenerate sets: the column-scaled normal matrix's smallest eigenvalue against its largest.
    const Eigen::VectorXd d = q.N.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(d.asDiagonal() * q.N * d.asDiagonal());
    if (eig.eigenvalues()[0] < 1e-12 * eig.eigenvalues()[n - 1]) throw NumericalError(poses + ": " + degenerate_advice(eig.eigenvectors().col(0), r));
    const Eigen::VectorXd step = q.N.ldlt().solve(q.g);
    const Eigen::Isometry3d D(Eigen::Translation3d(step.head<3>()) * Eigen::AngleAxisd(rotation_exp(step.segment<3>(3))));
    s.T_new_cal = D * s.T_new_cal;
    if (r == Registration::kRigidTool) s.reflector_shift_m += step.tail<3>();
    if (step.head<3>().norm() < 1e-12 && step.segment<3>(3).norm() < 1e-12 && step.tail(n - 6).norm() < 1e-12) break;
  }
  // The residuals and the information at the converged station.
  const Normal q = normal(s);
  const double chi2 = q.chi2, ss = q.ss;
  const Eigen::MatrixXd& N = q.N;
  const int dof = 3 * static_cast<int>(use.size()) - n;
  s.rms_m = std::sqrt(ss / (3.0 * static_cast<double>(use.size())));
  s.chi2_dof = dof > 0 ? chi2 / dof : 0.0;
  const Eigen::MatrixXd C = N.inverse();
  // Pinned in name only: a station whose rotation or reflector shift the poses leave this
  // uncertain (at the expected sigma) moves the working box by more than any calibration is worth.
  const double rot = std::sqrt(C.block<3, 3>(3, 3).diagonal().maxCoeff());
  if (r == Registration::kRigidTool && std::sqrt(C.bottomRightCorner<3, 3>().diagonal().maxCoeff()) > kMaxShiftSigma_m) {
    throw NumericalError(poses + ": " + degenerate_advice(Eigen::VectorXd::Unit(n, n - 1), r));
  }
  if (rot > kMaxRotationSigma_rad) {
    throw NumericalError(poses + format_text(" (its rotation 1 sigma %.3f mrad): ", rot * 1e3) + degenerate_advice(Eigen::VectorXd::Unit(n, 3), r));
  }
  s.covariance = C * std::max(1.0, s.chi2_dof);
  return s;
}

Station fit_station(const Expected& e, Registration r) {
  std::vector<int> all(e.size());
  std::iota(all.begin(), all.end(), 0);
  return fit_station(e, all, r);
}

namespace {

Eigen::Isometry3d base_pose(const ParamVector& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = p.head<3>();
  T.linear() = rpy_to_matrix(p[3], p[4], p[5]);
  return T;
}

void set_base_pose(ParamVector& p, const Eigen::Isometry3d& T) {
  const auto v = xyz_rpy(T);
  for (int k = 0; k < 6; ++k) p[k] = v[static_cast<std::size_t>(k)];
}

/// A residual model (its weights and position inputs) expressed in tracker_new.
void move_residual(io::ResidualModel& r, const Eigen::Isometry3d& T) {
  const Matrix3d R = T.linear();
  if (r.has_mean()) r.alpha = r.alpha * R.transpose();
  if (r.inputs.position_used) {
    r.inputs.position_axes = r.inputs.position_axes * R.transpose();
    r.inputs.position_center_m = T * r.inputs.position_center_m;
  }
}

/// d (base x y z roll pitch yaw) / d (dt, w) at the station, by central differences.
Eigen::Matrix<double, 6, 6> base_parameter_jacobian(const Eigen::Isometry3d& T_new_base) {
  Eigen::Matrix<double, 6, 6> G;
  for (int k = 0; k < 6; ++k) {
    const double h = 1e-7;
    Eigen::Matrix<double, 6, 1> v = Eigen::Matrix<double, 6, 1>::Zero();
    auto at = [&](double sign) {
      v[k] = sign * h;
      const Eigen::Isometry3d D(Eigen::Translation3d(v.head<3>()) * Eigen::AngleAxisd(rotation_exp(v.tail<3>())));
      ParamVector p(6);
      set_base_pose(p, D * T_new_base);
      return Eigen::Matrix<double, 6, 1>(p.head<6>());
    };
    Eigen::Matrix<double, 6, 1> d = at(1.0) - at(-1.0);
    for (int a = 3; a < 6; ++a) d[a] = std::remainder(d[a], 2.0 * M_PI);  // across the angles' cut
    G.col(k) = d / (2.0 * h);
  }
  return G;
}

}  // namespace

Calibration moved_to_station(const Calibration& c, const Station& s) {
  Calibration out = c;
  const Eigen::Isometry3d& T = s.T_new_cal;
  const int refl = c.robot.structure().reflector();
  for (ParamVector* p : {&out.parameters, &out.nominal_registered}) {
    if (p->size() < refl + 3) continue;
    set_base_pose(*p, T * base_pose(*p));
    p->segment<3>(refl) += s.reflector_shift_m;
  }
  if (out.residual) move_residual(*out.residual, T);
  if (out.data_region) move_residual(*out.data_region, T);
  if (out.network && out.network->input == "position") {
    auto& n = *out.network;
    const Matrix3d R = T.linear();
    const Eigen::Vector3d scale = n.in_scale;
    n.W1 = n.W1 * scale.cwiseInverse().asDiagonal() * R.transpose() * scale.asDiagonal();
    n.in_mean = T * Eigen::Vector3d(n.in_mean);
  }
  out.drift = io::Drift{};
  out.temporal_residual.reset();
  // The base pose's (and the reflector's) uncertainty is now the station's.
  auto& C = out.parameter_covariance;
  if (C.rows() == out.parameters.size() && s.covariance.rows() >= 6) {
    const auto G = base_parameter_jacobian(base_pose(out.parameters));
    C.topRows<6>().setZero();
    C.leftCols<6>().setZero();
    C.topLeftCorner<6, 6>() = G * s.covariance.topLeftCorner<6, 6>() * G.transpose();
    if (s.registration == Registration::kRigidTool) {
      C.middleRows(refl, 3).setZero();
      C.middleCols(refl, 3).setZero();
      C.block<3, 3>(refl, refl) = s.covariance.bottomRightCorner<3, 3>();
    }
    for (int k = 0; k < C.rows(); ++k) out.parameter_std[k] = std::sqrt(std::max(0.0, C(k, k)));
  }
  return out;
}

Restation restation(const Calibration& c, const std::vector<Measurement>& m, Registration r) {
  if (r == Registration::kNone) throw Error("restation: the registration must be rigid or rigid+tool");
  const Expected e = expected_at(c, m);
  Restation out;
  out.station = fit_station(e, r);
  out.calibration = moved_to_station(c, out.station);
  for (std::size_t i = 0; i < e.size(); ++i) out.residual_m.push_back(e.measured_m[i] - out.station.apply(e.position_cal_m[i], e.R_cal_flange[i]));
  // How well the station holds over the calibration's own poses (where the arm works).
  std::vector<JointVector> q;
  const io::ResidualModel* region = c.residual ? &*c.residual : c.data_region ? &*c.data_region : nullptr;
  if (region) {
    const Eigen::MatrixXd& Q = region->data_q.rows() ? region->data_q : region->support_q;
    for (Eigen::Index i = 0; i < Q.rows(); ++i) q.push_back(Q.row(i).transpose());
  }
  std::vector<Vector3d> p;
  std::vector<Matrix3d> R;
  if (q.empty()) {
    p = e.position_cal_m;
    R = e.R_cal_flange;
  } else {
    const KinematicModel model = c.model();
    for (const auto& x : q) {
      p.push_back(model.position(x));
      R.push_back(predicted_orientation(model, io::Tool{}, x));
    }
  }
  double sum = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double sg = out.station.sigma_m(p[i], R[i]);
    sum += sg;
    out.sigma_max_m = std::max(out.sigma_max_m, sg);
  }
  out.sigma_mean_m = p.empty() ? 0.0 : sum / static_cast<double>(p.size());
  return out;
}

}  // namespace pa10::calib
