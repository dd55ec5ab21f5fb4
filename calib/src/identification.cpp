#include "pa10/calib/identification.hpp"

#include "pa10/compensator/errors.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/QR>
#include <Eigen/SVD>

#include <algorithm>
#include <chrono>
#include <random>
#include <cmath>
#include <limits>

namespace pa10::calib {

KinematicModel register_base(const KinematicModel& start, const std::vector<Measurement>& m) {
  if (m.size() < 3) throw NumericalError("registration needs at least 3 measurements, got " + std::to_string(m.size()));
  const ParamVector& p = start.parameters();
  ParamVector base_free = p;
  base_free.head<6>().setZero();  // model points in the base frame
  const KinematicModel model(start.structure(), base_free);
  Eigen::Matrix3Xd src(3, m.size()), dst(3, m.size());
  for (std::size_t i = 0; i < m.size(); ++i) {
    src.col(i) = model.position(m[i].q_rad);
    dst.col(i) = m[i].p_tracker_m;
  }
  const Eigen::Matrix4d T = Eigen::umeyama(src, dst, false);
  const Eigen::Matrix3d R = T.block<3, 3>(0, 0);
  ParamVector out = p;
  out.head<3>() = T.block<3, 1>(0, 3);
  // R = Rz(yaw) Ry(pitch) Rx(roll)
  out[4] = -std::asin(std::clamp(R(2, 0), -1.0, 1.0));  // pitch
  out[3] = std::atan2(R(2, 1), R(2, 2));                 // roll
  out[5] = std::atan2(R(1, 0), R(0, 0));                 // yaw
  return KinematicModel(start.structure(), out);
}

Summary error_stats(const std::vector<double>& e) { return summarize(e); }

Summary model_errors(const KinematicModel& model, const std::vector<Measurement>& m) {
  std::vector<double> e;
  e.reserve(m.size());
  for (const auto& x : m) e.push_back((model.position(x.q_rad) - x.p_tracker_m).norm());
  return error_stats(e);
}

ResidualStructure residual_structure(const KinematicModel& model, const std::vector<Measurement>& m) {
  ResidualStructure s;
  if (m.size() < 2) return s;
  std::vector<Vector3d> r(m.size());
  for (std::size_t i = 0; i < m.size(); ++i) r[i] = model.position(m[i].q_rad) - m[i].p_tracker_m;
  double num = 0, den = 0, dist = 0;
  for (std::size_t i = 0; i < m.size(); ++i) {
    std::size_t nn = i;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < m.size(); ++j) {
      const double d = (m[i].p_tracker_m - m[j].p_tracker_m).norm();
      if (j != i && d < best) {
        best = d;
        nn = j;
      }
    }
    num += r[i].dot(r[nn]);
    den += r[i].squaredNorm();
    dist += best;
  }
  const double n = static_cast<double>(m.size());
  s.rms_per_axis_m = std::sqrt(den / (3.0 * n));
  s.neighbour_distance_m = dist / n;
  s.neighbour_correlation = den > 0 ? num / den : 0;
  return s;
}

UnmodelledField fit_unmodelled_field(const std::vector<Vector3d>& p, const std::vector<Vector3d>& r) {
  if (p.size() != r.size()) throw Error("fit_unmodelled_field: " + std::to_string(p.size()) + " positions, " + std::to_string(r.size()) + " residuals");
  UnmodelledField f;
  const std::size_t n = p.size();
  if (n < 2) return f;
  double var = 0;
  for (const auto& x : r) var += x.squaredNorm();
  var /= static_cast<double>(n);
  f.rms_per_axis_m = std::sqrt(var / 3.0);
  if (!(var > 0)) return f;
  constexpr double kBin = 0.05;  // m
  std::vector<double> num, cnt;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const auto b = static_cast<std::size_t>((p[i] - p[j]).norm() / kBin);
      if (b >= num.size()) {
        num.resize(b + 1, 0.0);
        cnt.resize(b + 1, 0.0);
      }
      num[b] += r[i].dot(r[j]);
      cnt[b] += 1;
      ++f.pairs;
    }
  }
  // Weighted least squares over the bins with enough pairs: for each length on a log grid the
  // best amplitude a = 1 - nugget in closed form (clamped to [0, 1]), the length of least misfit.
  double best = std::numeric_limits<double>::infinity();
  for (double len = 2 * kBin; len <= 5.0; len *= 1.02) {  // shorter than two bins: not told from the nugget
    double sgg = 0, sgr = 0, srr = 0;
    for (std::size_t b = 0; b < num.size(); ++b) {
      if (cnt[b] < 10) continue;
      const double d = (static_cast<double>(b) + 0.5) * kBin, rho = num[b] / cnt[b] / var;
      const double g = std::exp(-d * d / (2 * len * len));
      sgg += cnt[b] * g * g;
      sgr += cnt[b] * g * rho;
      srr += cnt[b] * rho * rho;
    }
    if (!(sgg > 0)) continue;
    const double a = std::clamp(sgr / sgg, 0.0, 1.0);
    const double misfit = srr - 2 * a * sgr + a * a * sgg;
    if (misfit < best) {
      best = misfit;
      f.length_m = len;
      f.nugget = 1 - a;
    }
  }
  if (f.nugget >= 1) f.length_m = 0;
  return f;
}

UnmodelledField estimate_unmodelled_field(const KinematicModel& model, const std::vector<Measurement>& m) {
  std::vector<Vector3d> p, r;
  for (const auto& x : m) {
    p.push_back(x.p_tracker_m);
    r.push_back(model.position(x.q_rad) - x.p_tracker_m);
  }
  return fit_unmodelled_field(p, r);
}

Eigen::MatrixXd stacked_parameter_jacobian(const KinematicModel& model, const std::vector<JointVector>& q) {
  const int np = model.structure().size();
  Eigen::MatrixXd B(3 * q.size(), np);
  Vector3d p;
  ParamJacobian J;
  for (std::size_t i = 0; i < q.size(); ++i) {
    model.parameter_jacobian(q[i], p, J);
    B.block(3 * static_cast<Eigen::Index>(i), 0, 3, np) = J;
  }
  return B;
}

Eigen::VectorXd column_scales(const Eigen::MatrixXd& B) {
  Eigen::VectorXd s(B.cols());
  for (Eigen::Index c = 0; c < B.cols(); ++c) {
    const double n = B.col(c).norm();
    s[c] = n > 0 ? n : 1.0;
  }
  return s;
}

Identifiability analyse_identifiability(const KinematicModel& model, const std::vector<JointVector>& q,
                                        const ParamMask& mask, double rel) {
  std::vector<int> candidates;
  for (int i = 0; i < model.structure().size(); ++i) {
    if (mask.test(i)) candidates.push_back(i);
  }
  return identifiability_of_columns(stacked_parameter_jacobian(model, q), candidates, rel);
}

ParamVector geometric_prior_std(const RobotDescription& robot) {
  const ChainStructure cs = robot.structure();
  ParamVector sd = ParamVector::Zero(cs.size());
  const auto& t = robot.tolerances;
  if (!t.present()) return sd;
  const auto table = cs.parameter_table();
  for (int i = 0; i < 3; ++i) sd[i] = t.base_length_m;
  for (int i = 3; i < 6; ++i) sd[i] = t.base_angle_rad;
  // Every joint parameter by its unit: lengths (d, a, x, y, z) and angles (theta, alpha, beta, rpy).
  for (int i = 6; i < cs.reflector(); ++i) {
    sd[i] = table[static_cast<std::size_t>(i)].unit == ParamUnit::kMetre ? t.dh_length_m : t.dh_angle_rad;
  }
  for (int i = 0; i < 3; ++i) sd[cs.reflector() + i] = t.reflector_m;
  return sd;
}

std::vector<JointVector> workspace_postures(const RobotDescription& robot, int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  const JointVector lo = robot.lower_limits(), hi = robot.upper_limits();
  const int nj = robot.joint_count();
  std::vector<JointVector> q(static_cast<std::size_t>(n), JointVector::Zero(nj));
  for (auto& x : q) {
    for (int j = 0; j < nj; ++j) {
      const JointDescription& jd = robot.joints[static_cast<std::size_t>(j)];
      // A locked joint draws nothing: the same stream of numbers for the driven ones.
      x[j] = jd.locked ? jd.locked_value : std::uniform_real_distribution<double>(lo[j], hi[j])(rng);
    }
  }
  return q;
}

LmOptions geometric_settings(const RobotDescription& robot, const LmOptions& s) {
  LmOptions ls = s;
  if (!s.use_tolerances || !robot.tolerances.present()) return ls;
  // The description's tolerances are the prior of every geometric parameter (unless the caller
  // gave one), its `unmodelled` the noise of the position equations, and the robot's workspace
  // (unless the caller gave the candidates) decides which parameters are identifiable at all.
  const ParamVector tol = geometric_prior_std(robot);
  if (ls.prior_std.size() != tol.size()) ls.prior_std = ParamVector::Zero(tol.size());
  for (int i = 0; i < robot.structure().geometric_size(); ++i) {
    if (ls.prior_std[i] <= 0) ls.prior_std[i] = tol[i];
  }
  if (ls.prior_noise_m <= 0) ls.prior_noise_m = robot.tolerances.unmodelled_m;
  if (ls.design_postures.empty()) ls.design_postures = workspace_postures(robot);
  return ls;
}

FitResult calibrate_geometric(const RobotDescription& robot, const std::vector<Measurement>& m,
                              const LmOptions& s) {
  const ChainStructure cs = robot.structure();
  const KinematicModel start = register_base(KinematicModel(cs, robot.nominal_parameters()), m);
  return fit_parameters(start, m, cs.geometric_mask(), geometric_settings(robot, s));
}

FitResult calibrate_method1(const FitResult& geometric, const std::vector<Measurement>& m,
                            const LmOptions& s) {
  LmOptions ls = s;
  if (s.nongeometric_prior_rad > 0) {
    // The non-geometric terms are small physical effects (transmission error of a gear, the
    // deflection of a joint under gravity): a prior of that size around zero keeps a weakly
    // observed harmonic from taking hundreds of mrad to fit noise. Its weight is the geometric
    // fit's residual per axis (what the data cannot explain geometrically).
    const ChainStructure& cs = geometric.structure;
    if (ls.prior_std.size() != cs.size()) {
      ParamVector ps = ParamVector::Zero(cs.size());
      ps.head(std::min<Eigen::Index>(ls.prior_std.size(), cs.size())) = ls.prior_std.head(std::min<Eigen::Index>(ls.prior_std.size(), cs.size()));
      ls.prior_std = ps;
    }
    // (A wobble's translations [m] take the same number: 5 mrad is 5 mm at a metre.)
    for (int i = cs.geometric_size(); i < cs.size(); ++i) ls.prior_std[i] = s.nongeometric_prior_rad;
    ls.prior_noise_m = std::max(geometric.after.rms / std::sqrt(3.0), 1e-9);
  }
  ls.tool = geometric.tool;  // the tool as the geometric stage found it
  ls.drift = geometric.drift;  // the drift's kind and times, its values the start: fitted again with the rest
  ls.estimate_noise = false; // the noise is what the geometric stage leaves (above), the prior's counterweight
  return fit_parameters(geometric.model(), m, geometric.structure.full_mask(), ls);
}

namespace {
// What both covariances need: the estimated parameters' indices, their stacked Jacobian at the
// measured postures with unit-norm columns (`sc` gets the divisors: p_scaled = p * sc), and the
// way back from a covariance of the scaled coordinates to sigmas and the 68 x 68 matrix.
std::vector<int> columns_of(const ParamMask& identified, int size) {
  std::vector<int> cols;
  for (int i = 0; i < size; ++i) {
    if (identified.test(i)) cols.push_back(i);
  }
  return cols;
}

Eigen::MatrixXd scaled_columns(const KinematicModel& model, const std::vector<Measurement>& m, const std::vector<int>& cols,
                               Eigen::VectorXd& sc) {
  std::vector<JointVector> q;
  for (const auto& x : m) q.push_back(x.q_rad);
  const Eigen::MatrixXd Bfull = stacked_parameter_jacobian(model, q);
  Eigen::MatrixXd B(Bfull.rows(), static_cast<Eigen::Index>(cols.size()));
  for (Eigen::Index c = 0; c < B.cols(); ++c) B.col(c) = Bfull.col(cols[static_cast<std::size_t>(c)]);
  sc = column_scales(B);
  return B * sc.cwiseInverse().asDiagonal();
}

ParamVector unscaled_std(const Eigen::MatrixXd& Cs, const std::vector<int>& cols, const Eigen::VectorXd& sc, Eigen::MatrixXd* covariance,
                         int size) {
  ParamVector out = ParamVector::Zero(size);
  for (Eigen::Index a = 0; a < Cs.rows(); ++a) {
    out[cols[a]] = std::sqrt(std::max(Cs(a, a), 0.0)) / sc[a];
    if (covariance) {
      for (Eigen::Index b = 0; b < Cs.rows(); ++b) (*covariance)(cols[a], cols[b]) = Cs(a, b) / (sc[a] * sc[b]);
    }
  }
  return out;
}
}  // namespace

ParamVector parameter_std(const KinematicModel& model, const std::vector<Measurement>& m, const ParamMask& identified,
                          Eigen::MatrixXd* covariance) {
  const int np = model.structure().size();
  if (covariance) covariance->setZero(np, np);
  const std::vector<int> cols = columns_of(identified, np);
  const Eigen::Index p = static_cast<Eigen::Index>(cols.size()), rows = 3 * static_cast<Eigen::Index>(m.size());
  if (p == 0 || rows <= p) return ParamVector::Zero(np);
  double ssr = 0;
  for (const auto& x : m) ssr += (model.position(x.q_rad) - x.p_tracker_m).squaredNorm();
  Eigen::VectorXd sc;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled_columns(model, m, cols, sc), Eigen::ComputeThinV);
  const Eigen::VectorXd sv = svd.singularValues();
  const double s2 = ssr / static_cast<double>(rows - p);
  Eigen::VectorXd inv2 = Eigen::VectorXd::Zero(sv.size());
  for (Eigen::Index k = 0; k < sv.size(); ++k) {
    if (sv[k] > 1e-12 * sv[0]) inv2[k] = 1.0 / (sv[k] * sv[k]);
  }
  // Cov(scaled) = s^2 V S^-2 V^T.
  return unscaled_std(s2 * svd.matrixV() * inv2.asDiagonal() * svd.matrixV().transpose(), cols, sc, covariance, np);
}

ParamVector posterior_parameter_std(const KinematicModel& model, const std::vector<Measurement>& m, const ParamMask& identified,
                                    const ParamVector& prior_std, double noise_m, Eigen::MatrixXd* covariance) {
  const int np = model.structure().size();
  if (covariance) covariance->setZero(np, np);
  const std::vector<int> cols = columns_of(identified, np);
  const Eigen::Index p = static_cast<Eigen::Index>(cols.size());
  if (p == 0 || !(noise_m > 0)) return ParamVector::Zero(np);
  // Information in scaled coordinates (columns of unit norm), so metres and radians condition alike.
  Eigen::VectorXd sc;
  const Eigen::MatrixXd Bs = scaled_columns(model, m, cols, sc);
  Eigen::MatrixXd I = Bs.transpose() * Bs / (noise_m * noise_m);
  for (Eigen::Index a = 0; a < p; ++a) {
    const double sd = cols[a] < prior_std.size() ? prior_std[cols[a]] : 0.0;
    if (sd > 0) I(a, a) += 1.0 / (sd * sd * sc[a] * sc[a]);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(I);
  const Eigen::VectorXd lam = eig.eigenvalues();
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(p);
  for (Eigen::Index k = 0; k < p; ++k) {
    if (lam[k] > 1e-12 * lam.maxCoeff()) inv[k] = 1.0 / lam[k];
  }
  return unscaled_std(eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose(), cols, sc, covariance, np);
}

JointVector joint_correction_target(const KinematicModel& model, const Measurement& m, double* residual_m) {
  JointVector dq = JointVector::Zero(model.joints());
  Vector3d p;
  JointJacobian J;
  double err = 0;
  for (int it = 0; it < 20; ++it) {
    model.position_and_jacobian(m.q_rad + dq, p, J);
    model.zero_locked(J);
    const Vector3d e = m.p_tracker_m - p;
    err = e.norm();
    if (err < 1e-12) break;
    // Minimum-norm update that keeps dq the minimum-norm solution of the linearised system.
    const Eigen::Matrix3d JJt = J * J.transpose();
    const Vector3d rhs = e + J * dq;
    dq = J.transpose() * JJt.ldlt().solve(rhs);
  }
  if (residual_m) *residual_m = err;
  return dq;
}

}  // namespace pa10::calib
