// A calibration checked against a new campaign: the station, the errors, the change tests.
#include "pa10/calib/validation.hpp"

#include "pa10/calib/identification.hpp"

#include <boost/math/distributions/chi_squared.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

namespace pa10::calib {

std::vector<int> spread_rows(const std::vector<Measurement>& m, int n) {
  // Greedy V-optimal design for a rigid station: each next row is the one that most lowers the
  // station's mean position variance over the campaign's poses (at most 400 of them, evenly).
  std::vector<int> out;
  if (m.empty() || n <= 0) return out;
  Vector3d c = Vector3d::Zero();
  for (const auto& x : m) c += x.p_tracker_m;
  c /= static_cast<double>(m.size());
  using J6 = Eigen::Matrix<double, 3, 6>;
  std::vector<J6> jac(m.size());
  for (std::size_t i = 0; i < m.size(); ++i) {
    const Vector3d x = m[i].p_tracker_m - c;  // about the centroid: better conditioned
    jac[i].leftCols<3>().setIdentity();
    jac[i].rightCols<3>() << 0, x.z(), -x.y(), -x.z(), 0, x.x(), x.y(), -x.x(), 0;
  }
  std::vector<std::size_t> eval;
  const std::size_t stride = std::max<std::size_t>(1, m.size() / 400);
  for (std::size_t i = 0; i < m.size(); i += stride) eval.push_back(i);
  Eigen::Matrix<double, 6, 6> N = 1e-9 * Eigen::Matrix<double, 6, 6>::Identity();
  std::vector<bool> taken(m.size(), false);
  for (int k = 0; k < n && k < static_cast<int>(m.size()); ++k) {
    int best = -1;
    double best_v = 0;
    for (std::size_t i = 0; i < m.size(); ++i) {
      if (taken[i]) continue;
      const J6& Ji = jac[i];
      const Eigen::Matrix<double, 6, 6> Ninv = (N + Ji.transpose() * Ji).inverse();
      double v = 0;
      for (std::size_t j : eval) {
        const J6& Jj = jac[j];
        v += (Jj * Ninv * Jj.transpose()).trace();
      }
      if (best < 0 || v < best_v) {
        best = static_cast<int>(i);
        best_v = v;
      }
    }
    taken[static_cast<std::size_t>(best)] = true;
    const J6& Jb = jac[static_cast<std::size_t>(best)];
    N += Jb.transpose() * Jb;
    out.push_back(best);
  }
  std::sort(out.begin(), out.end());
  return out;
}

namespace {

/// The errors of every pose: each by a station fitted on the others (leave-one-out), or all by
/// the station of the registration rows.
void check_poses(const Expected& e, const std::vector<Measurement>& m, const ValidationOptions& o, Validation& v) {
  const std::size_t n = e.size();
  std::vector<bool> reg(n, false);
  for (int i : o.register_on) {
    if (i < 0 || static_cast<std::size_t>(i) >= n) throw Error("validate: registration row " + std::to_string(i) + " is not in the file");
    reg[static_cast<std::size_t>(i)] = true;
  }
  v.leave_one_out = o.register_on.empty();
  std::vector<int> all(n);
  std::iota(all.begin(), all.end(), 0);
  v.station = fit_station(e, v.leave_one_out ? all : o.register_on, o.registration);
  std::vector<double> norms;
  int in1 = 0, in2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    PoseCheck p;
    p.row = static_cast<int>(i);
    p.line = m[i].line;
    p.pose_id = m[i].pose_id;
    p.measured_m = e.measured_m[i];
    p.registration = reg[i];
    Station s = v.station;
    if (v.leave_one_out && o.registration != Registration::kNone) {
      std::vector<int> others;
      for (std::size_t k = 0; k < n; ++k) {
        if (k != i) others.push_back(static_cast<int>(k));
      }
      s = fit_station(e, others, o.registration);
    }
    p.error_m = e.measured_m[i] - s.apply(e.position_cal_m[i], e.R_cal_flange[i]);
    p.sigma_m = std::hypot(e.sigma_m[i], s.sigma_m(e.position_cal_m[i], e.R_cal_flange[i]));
    if (!p.registration) {
      norms.push_back(p.error_m.norm());
      for (int a = 0; a < 3; ++a) {
        in1 += std::abs(p.error_m[a]) <= p.sigma_m;
        in2 += std::abs(p.error_m[a]) <= 2 * p.sigma_m;
      }
    }
    v.poses.push_back(p);
  }
  v.evaluated = static_cast<int>(norms.size());
  v.errors = error_stats(norms);
  if (!norms.empty()) {
    v.within_1sigma = in1 / (3.0 * static_cast<double>(norms.size()));
    v.within_2sigma = in2 / (3.0 * static_cast<double>(norms.size()));
  }
}

/// Poses visited more than once: AP and RP against the prediction (tracker_new).
void repeated_poses(const Expected& e, const std::vector<Measurement>& m, Validation& v) {
  std::map<std::vector<double>, std::vector<int>> visits;  // key: point_id and smr, or the joints and smr
  for (std::size_t i = 0; i < m.size(); ++i) {
    std::vector<double> key;
    if (m[i].point_id) {
      key = {static_cast<double>(*m[i].point_id)};
    } else {
      key.assign(m[i].q_rad.data(), m[i].q_rad.data() + m[i].q_rad.size());
    }
    key.push_back(m[i].smr);
    visits[key].push_back(static_cast<int>(i));
  }
  for (const auto& [key, rows] : visits) {
    if (rows.size() < 2) continue;
    std::vector<Vector3d> attained;
    for (int i : rows) attained.push_back(e.measured_m[i]);
    const int first = rows.front();
    iso9283::PositionResult r = iso9283::position_characteristics(v.station.apply(e.position_cal_m[first], e.R_cal_flange[first]), attained);
    r.pose = m[first].point_id ? *m[first].point_id : m[first].pose_id;
    v.repeated.push_back(r);
  }
}

/// A group of columns of the linearised measurement equations (whitened, 3 rows per pose).
struct Group {
  std::string id, label;
  std::vector<std::string> parameters;
  std::vector<bool> angle;
  std::vector<int> params;  ///< indices into the calibration's parameters (-1: none)
  Eigen::MatrixXd X;        ///< 3n x k
  int zero_of = -1;         ///< a joint's zero: its column is the joint's (any convention)
};

/// The groups, and in `full` (resized by the caller, or left empty) every parameter's whitened
/// columns.
std::vector<Group> parameter_groups(const Calibration& c, const std::vector<Measurement>& m, const Expected& e, const Station& s,
                                    bool tool, Eigen::MatrixXd& full) {
  const KinematicModel model = c.model();
  const ChainStructure& cs = model.structure();
  const Eigen::Index rows = 3 * static_cast<Eigen::Index>(m.size());
  std::vector<Group> g;
  for (int j = 0; j < cs.joints(); ++j) {
    if (cs.joint(j).locked) continue;
    const std::string nj = std::to_string(j + 1);
    const std::string named = c.robot.joints[static_cast<std::size_t>(j)].name.empty() ? "" : " (" + c.robot.joints[static_cast<std::size_t>(j)].name + ")";
    Group zero{"j" + nj + "_zero", "joint " + nj + named + " zero", {"dq" + nj}, {cs.joint(j).type == JointType::kRevolute},
               {cs.joint_param(j, "theta")}, Eigen::MatrixXd(rows, 1), j};
    Group link{"j" + nj + "_link", "joint " + nj + named + " link", {}, {}, {}, Eigen::MatrixXd()};
    const auto& fields = geometric_fields(cs.joint(j).convention);
    const auto table = cs.parameter_table();
    for (int f = 0; f < static_cast<int>(fields.size()); ++f) {
      if (fields[static_cast<std::size_t>(f)] == "theta") continue;
      const int k = cs.joint_param(j, f);
      link.params.push_back(k);
      link.parameters.push_back(table[static_cast<std::size_t>(k)].name);
      link.angle.push_back(table[static_cast<std::size_t>(k)].unit == ParamUnit::kRadian);
    }
    link.X.resize(rows, static_cast<Eigen::Index>(link.params.size()));
    g.push_back(std::move(zero));
    g.push_back(std::move(link));
  }
  if (tool) {
    const int r = cs.reflector();
    g.push_back(Group{"tool", "the tool (reflector offset)", {"reflector_x", "reflector_y", "reflector_z"}, {false, false, false},
                      {r, r + 1, r + 2}, Eigen::MatrixXd(rows, 3)});
  }
  const Matrix3d R = s.T_new_cal.linear();
  for (std::size_t i = 0; i < m.size(); ++i) {
    Vector3d p;
    JointJacobian Jq;
    ParamJacobian Jp;
    model.position_and_jacobian(m[i].q_rad, p, Jq);
    model.parameter_jacobian(m[i].q_rad, p, Jp);
    const double w = 1.0 / std::max(e.sigma_noise_m[i], 1e-12);
    if (full.size()) full.middleRows(static_cast<Eigen::Index>(3 * i), 3) = w * R * Jp;
    const auto r0 = static_cast<Eigen::Index>(3 * i);
    for (auto& grp : g) {
      if (grp.zero_of >= 0) {
        grp.X.block<3, 1>(r0, 0) = w * R * Jq.col(grp.zero_of);
        continue;
      }
      for (std::size_t k = 0; k < grp.params.size(); ++k) grp.X.block<3, 1>(r0, static_cast<Eigen::Index>(k)) = w * R * Jp.col(grp.params[k]);
    }
  }
  return g;
}

/// The whitened station columns at the fitted station.
Eigen::MatrixXd station_columns(const Expected& e, const Station& s) {
  Eigen::MatrixXd A(3 * static_cast<Eigen::Index>(e.size()), s.unknowns());
  for (std::size_t i = 0; i < e.size(); ++i) {
    const double w = 1.0 / std::max(e.sigma_noise_m[i], 1e-12);
    A.middleRows(static_cast<Eigen::Index>(3 * i), 3) = w * s.jacobian(e.position_cal_m[i], e.R_cal_flange[i]);
  }
  return A;
}

/// Orthonormal basis of the column space of A (its thin QR, the rank it has).
Eigen::MatrixXd basis(const Eigen::MatrixXd& A) {
  if (A.cols() == 0) return Eigen::MatrixXd(A.rows(), 0);
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  qr.setThreshold(1e-10);
  const Eigen::Index r = qr.rank();
  return Eigen::MatrixXd(qr.householderQ()).leftCols(r);
}

/// Group g's test against residual r (whitened) beside the nuisance basis Q. `JC` is the
/// calibration's own uncertainty seen in the equations, J C^(1/2) (whitened; empty: none).
ChangeTest test_group(const Group& g, const Eigen::MatrixXd& Q, const Eigen::VectorXd& r, const Eigen::MatrixXd& JC) {
  ChangeTest t;
  t.group = g.id;
  t.label = g.label;
  t.parameters = g.parameters;
  t.angle = g.angle;
  const Eigen::Index k = g.X.cols();
  t.estimate = Eigen::VectorXd::Zero(k);
  t.std = Eigen::VectorXd::Zero(k);
  const Eigen::VectorXd D = g.X.colwise().norm().transpose().cwiseMax(1e-300).cwiseInverse();
  Eigen::MatrixXd G = g.X * D.asDiagonal();
  G -= Q * (Q.transpose() * G);  // what the station (and the groups already named) cannot explain
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(G, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& sv = svd.singularValues();
  // A direction is testable where at least 1e-3 of its unit column survives the projection.
  while (t.rank < sv.size() && sv[t.rank] > 1e-3) ++t.rank;
  if (t.rank == 0) return t;
  const Eigen::MatrixXd U = svd.matrixU().leftCols(t.rank);
  const Eigen::MatrixXd V = svd.matrixV().leftCols(t.rank);
  const Eigen::VectorXd s = sv.head(t.rank);
  const Eigen::VectorXd y = U.transpose() * r;
  // Scale: the residual's reduced chi-square after the group, where that exceeds 1.
  const double dof = static_cast<double>(r.size() - Q.cols() - t.rank);
  const double s2 = dof > 0 ? std::max(1.0, (r.squaredNorm() - y.squaredNorm()) / dof) : 1.0;
  t.estimate = D.asDiagonal() * (V * s.cwiseInverse().asDiagonal() * y);
  const Eigen::MatrixXd cov = s2 * (D.asDiagonal() * V * s.cwiseAbs2().cwiseInverse().asDiagonal() * V.transpose() * D.asDiagonal());
  t.std = cov.diagonal().cwiseMax(0.0).cwiseSqrt();
  // y's covariance if the group did not change: the noise, plus the calibration's own
  // uncertainty (all its parameters, correlated as they were estimated) seen along U.
  Eigen::MatrixXd Cy = s2 * Eigen::MatrixXd::Identity(t.rank, t.rank);
  if (JC.size()) {
    const Eigen::MatrixXd B = U.transpose() * JC;
    Cy += B * B.transpose();
  }
  t.statistic = y.dot(Cy.ldlt().solve(y));
  t.p_value = boost::math::cdf(boost::math::complement(boost::math::chi_squared(t.rank), t.statistic));
  t.explained = r.squaredNorm() > 0 ? y.squaredNorm() / r.squaredNorm() : 0.0;
  return t;
}

/// Forward selection: test every group beside the station and the ones named so far; name the
/// most significant while its p-value is below the threshold.
void detect_changes(const Calibration& c, const std::vector<Measurement>& m, const Expected& e, const ValidationOptions& o,
                    Validation& v) {
  const Station& s = v.station;
  Eigen::VectorXd r(3 * static_cast<Eigen::Index>(e.size()));
  for (std::size_t i = 0; i < e.size(); ++i) {
    const double w = 1.0 / std::max(e.sigma_noise_m[i], 1e-12);
    r.segment<3>(static_cast<Eigen::Index>(3 * i)) = w * (e.measured_m[i] - s.apply(e.position_cal_m[i], e.R_cal_flange[i]));
  }
  // The calibration's parameter covariance where the rows do not already carry it (a residual
  // model's posterior does).
  const auto& C = c.parameter_covariance;
  const bool with_cov = !c.residual && C.rows() == c.parameters.size() && C.rows() > 0;
  Eigen::MatrixXd full = with_cov ? Eigen::MatrixXd(r.size(), C.cols()) : Eigen::MatrixXd();
  const std::vector<Group> groups = parameter_groups(c, m, e, s, o.registration != Registration::kRigidTool, full);
  Eigen::MatrixXd JC;
  if (with_cov) {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(C);
    JC = full * eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  }
  // Every group's test beside the station and the groups `named` (group `skip` left out of them).
  const Eigen::MatrixXd A0 = station_columns(e, s);
  auto tests_beside = [&](const std::vector<int>& named, int skip) {
    Eigen::Index cols = A0.cols();
    for (int j : named) cols += j == skip ? 0 : groups[static_cast<std::size_t>(j)].X.cols();
    Eigen::MatrixXd A(A0.rows(), cols);
    A.leftCols(A0.cols()) = A0;
    Eigen::Index at = A0.cols();
    for (int j : named) {
      if (j == skip) continue;
      const auto& X = groups[static_cast<std::size_t>(j)].X;
      A.middleCols(at, X.cols()) = X;
      at += X.cols();
    }
    const Eigen::MatrixXd Q = basis(A);
    const Eigen::VectorXd res = r - Q * (Q.transpose() * r);
    std::vector<ChangeTest> t;
    for (const auto& g : groups) t.push_back(test_group(g, Q, res, JC));
    return t;
  };
  auto is_named = [](const std::vector<int>& named, std::size_t k) { return std::find(named.begin(), named.end(), static_cast<int>(k)) != named.end(); };
  // Forward: name the most significant group while it is below the threshold.
  std::vector<int> named;
  std::vector<ChangeTest> tests = tests_beside(named, -1);
  int testable = 0;
  for (const auto& t : tests) testable += t.rank > 0;
  v.p_threshold = testable ? o.change_alpha / testable : 0.0;
  while (static_cast<int>(named.size()) < o.max_changes) {
    int best = -1;
    for (std::size_t k = 0; k < tests.size(); ++k) {
      if (is_named(named, k) || tests[k].rank == 0) continue;
      if (best < 0 || tests[k].p_value < tests[static_cast<std::size_t>(best)].p_value) best = static_cast<int>(k);
    }
    if (best < 0 || tests[static_cast<std::size_t>(best)].p_value >= v.p_threshold) break;
    named.push_back(best);
    tests = tests_beside(named, -1);
  }
  // Backward: each named group beside the others; one the others explain as well (forward
  // selection took it first for another's change) is dropped, the least significant first.
  std::vector<ChangeTest> fits;
  while (!named.empty()) {
    fits.clear();
    for (int k : named) fits.push_back(tests_beside(named, k)[static_cast<std::size_t>(k)]);
    const auto worst = std::max_element(fits.begin(), fits.end(), [](const ChangeTest& a, const ChangeTest& b) { return a.p_value < b.p_value; });
    if (worst->p_value < v.p_threshold) break;
    named.erase(named.begin() + (worst - fits.begin()));
    fits.clear();
  }
  // The report: the others beside the named, the named beside the others.
  v.tests = tests_beside(named, -1);
  for (std::size_t k = 0; k < named.size(); ++k) {
    fits[k].named = true;
    v.tests[static_cast<std::size_t>(named[k])] = fits[k];
    v.changes.push_back(fits[k]);
  }
}

}  // namespace

Validation validate(const Calibration& c, const std::vector<Measurement>& m, const ValidationOptions& o) {
  if (m.empty()) throw Error("validate: no measurements");
  Validation v;
  v.registration = o.registration;
  const Expected e = expected_at(c, m);
  check_poses(e, m, o, v);
  repeated_poses(e, m, v);
  if (o.detect_changes) detect_changes(c, m, e, o, v);
  return v;
}

}  // namespace pa10::calib
