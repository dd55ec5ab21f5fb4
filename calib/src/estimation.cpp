// The estimation engine of every kinematic fit (geometric, Method I): measurements of every kind
// (a reflector position, further reflectors on the tool, a 6-DoF probe's orientation), each row
// whitened by its covariance, a robust loss by iteratively reweighted least squares, the noise
// level from the data, and Levenberg-Marquardt underneath. docs/calibration.md, "Weights and
// robust loss", has the formulas.
#include "pa10/calib/identification.hpp"
#include "robust.hpp"

#include "pa10/compensator/errors.hpp"
#include "pa10/compensator/rotation.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/QR>
#include <Eigen/SVD>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>

namespace pa10::calib {

const EnumNames<Loss>& loss_names() {
  static const EnumNames<Loss> names{"loss", {{"squared", Loss::kSquared}, {"huber", Loss::kHuber}, {"cauchy", Loss::kCauchy}}};
  return names;
}
Loss parse_loss(const std::string& name) { return loss_names().parse(name); }
std::string to_string(Loss loss) { return loss_names().name(loss); }

const EnumNames<NoisePrior>& noise_prior_names() {
  static const EnumNames<NoisePrior> names{"prior", {{"auto", NoisePrior::kAuto}, {"description", NoisePrior::kDescription}, {"off", NoisePrior::kOff}}};
  return names;
}
NoisePrior parse_noise_prior(const std::string& name) { return noise_prior_names().parse(name); }
std::string to_string(NoisePrior p) { return noise_prior_names().name(p); }

// Quantiles of the chi distribution with 3 and 6 degrees of freedom (a position row, a position
// and an orientation): sqrt of chi-square's median, 95 % and 99.9 % points.
double chi_median(int d) { return d == 6 ? 2.3126012 : 1.5381722; }  // sqrt(5.348121), sqrt(2.365974)

double median_of(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

double loss_threshold(int d) { return d == 6 ? 3.5485018 : 2.7954834; }          // sqrt(12.59159), sqrt(7.814728)
double gross_error_threshold(int d) { return d == 6 ? 4.7390190 : 4.0331192; }   // sqrt(22.45774), sqrt(16.26624)

int FitResult::downweighted() const {
  return static_cast<int>(std::count_if(rows.begin(), rows.end(), [](const RowFit& r) { return r.weight < 1; }));
}
int FitResult::gross() const {
  return static_cast<int>(std::count_if(rows.begin(), rows.end(), [](const RowFit& r) { return r.gross; }));
}

namespace {

/// The chain with reflector `smr`'s offset in place of its own (0: the chain as it is).
KinematicModel with_reflector(const KinematicModel& model, const Tool& tool, int smr) {
  if (smr == 0) return model;
  const int k = tool.index_of(smr);
  if (k < 0) throw Error("the tool has no reflector " + std::to_string(smr));
  ParamVector p = model.parameters();
  p.segment<3>(model.structure().reflector()) = tool.offset_m[static_cast<std::size_t>(k)];
  return KinematicModel(model.structure(), p);
}

Matrix3d flange_rotation(const KinematicModel& model, const JointVector& q) {
  const JointVector qe = model.has_nongeometric() ? JointVector(q + model.joint_deflection(q)) : q;
  Matrix3d R;
  Vector3d t;
  model.flange_pose(qe, R, t);
  return R;
}

}  // namespace

Vector3d predicted_position(const KinematicModel& model, const Tool& tool, int smr, const JointVector& q) {
  return with_reflector(model, tool, smr).position(q);
}

Matrix3d predicted_orientation(const KinematicModel& model, const Tool& tool, const JointVector& q) {
  return flange_rotation(model, q) * tool.R_flange_probe;
}

Tool tool_for(const KinematicModel& model, const std::vector<Measurement>& m) {
  Tool t;
  std::set<int> ids;
  for (const auto& x : m) {
    if (x.smr > 0) ids.insert(x.smr);
    t.probe = t.probe || x.has_orientation;
  }
  const Vector3d own = model.parameters().segment<3>(model.structure().reflector());
  for (int id : ids) {
    t.smr.push_back(id);
    t.offset_m.push_back(own);
    t.offset_std_m.push_back(Vector3d::Zero());
  }
  if (t.probe) {
    // The chordal mean of R_flange^T R_measured: the rotation nearest (Frobenius) to their sum.
    Matrix3d S = Matrix3d::Zero();
    for (const auto& x : m) {
      if (x.has_orientation) S += flange_rotation(model, x.q_rad).transpose() * x.orientation.toRotationMatrix();
    }
    t.R_flange_probe = nearest_rotation(S);
  }
  return t;
}

Measurement as_primary(const KinematicModel& model, const Tool& tool, const Measurement& m) {
  Measurement out = m;
  out.has_orientation = false;
  out.sigma_rot_rad = 0;
  if (m.smr != 0) {
    out.p_tracker_m = m.p_tracker_m + predicted_position(model, tool, 0, m.q_rad) - predicted_position(model, tool, m.smr, m.q_rad);
    out.smr = 0;
  }
  return out;
}

std::vector<Measurement> as_primary(const KinematicModel& model, const Tool& tool, const std::vector<Measurement>& m) {
  std::vector<Measurement> out;
  out.reserve(m.size());
  for (const auto& x : m) out.push_back(as_primary(model, tool, x));
  return out;
}

namespace {

/// The unknowns of a fit: the chain's parameters, then the tool's (3 per further reflector, the
/// probe's rotation as a small rotation vector applied on the flange side of its start), then the
/// drift's (7 per session or knot that is not the reference: io/drift.hpp's [d, w, s]).
struct Layout {
  ChainStructure cs;
  Tool tool0;  ///< the start (the probe's rotation is relative to it)
  int chain = 0, drift0 = 0, drift_blocks = 0, total = 0;
  Layout(const ChainStructure& s, const Tool& t, int blocks = 0)
      : cs(s), tool0(t), chain(s.size()), drift0(s.size() + t.size()), drift_blocks(blocks), total(s.size() + t.size() + 7 * blocks) {}
  /// The unknowns at the start: the chain's parameters `p`, the tool's offsets, no rotation, the
  /// drift's `d` (one per block; empty: none).
  Eigen::VectorXd start(const ParamVector& p, const std::vector<DriftVector>& d = {}) const {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(total);
    x.head(chain) = p;
    int k = chain;
    for (const auto& o : tool0.offset_m) {
      x.segment<3>(k) = o;
      k += 3;
    }
    if (tool0.probe) x.segment<3>(k).setZero();
    if (static_cast<int>(d.size()) >= drift_blocks) {
      for (int b = 0; b < drift_blocks; ++b) x.segment<7>(drift0 + 7 * b) = d[static_cast<std::size_t>(b)];
    }
    return x;
  }
  KinematicModel chain_model(const Eigen::VectorXd& x) const { return KinematicModel(cs, x.head(chain)); }
  Tool tool(const Eigen::VectorXd& x) const {
    Tool t = tool0;
    int k = chain;
    for (auto& o : t.offset_m) {
      o = x.segment<3>(k);
      k += 3;
    }
    if (t.probe) t.R_flange_probe = tool0.R_flange_probe * rotation_exp(x.segment<3>(k));
    return t;
  }
};

/// Where a measurement's time falls among the drift's blocks: the drift at its time is
/// w0 x[block b0] + w1 x[block b1] (b = -1: the reference, 0).
struct DriftRow {
  int b0 = -1, b1 = -1;
  double w0 = 0, w1 = 0;
};
struct DriftRows {
  Vector3d centre = Vector3d::Zero();
  std::vector<DriftRow> rows;  ///< one per measurement
};

DriftVector drift_value(const Layout& L, const Eigen::VectorXd& x, const DriftRow& d) {
  DriftVector v = DriftVector::Zero();
  if (d.b0 >= 0) v += d.w0 * x.segment<7>(L.drift0 + 7 * d.b0);
  if (d.b1 >= 0) v += d.w1 * x.segment<7>(L.drift0 + 7 * d.b1);
  return v;
}

Matrix3d skew(const Vector3d& w) {
  Matrix3d S;
  S << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return S;
}

/// The drift's blocks for measurements `m` (0: no drift) and where each one's time falls among them.
int drift_layout(const Drift& d, const std::vector<Measurement>& m, DriftRows& out) {
  out.rows.assign(m.size(), DriftRow{});
  if (d.kind == Drift::Kind::kNone || m.empty()) return 0;
  if (d.time_column != "pose_id" && d.time_column != "t_s") throw Error("drift: the time column is pose_id or t_s, not '" + d.time_column + "'");
  out.centre = d.centre_m;
  if (out.centre.isZero()) {
    for (const auto& y : m) out.centre += y.p_tracker_m;
    out.centre /= static_cast<double>(m.size());
  }
  const std::vector<double> t = io::times_of(m, d.time_column);
  if (!std::is_sorted(d.times.begin(), d.times.end())) throw Error("drift: the session starts or knots are not in order");
  if (d.kind == Drift::Kind::kSessions) {
    const int blocks = static_cast<int>(d.times.size());  // sessions 0..K-1, the last the reference
    for (std::size_t i = 0; i < m.size(); ++i) {
      const int k = d.session_of(t[i]);
      if (k < blocks) out.rows[i] = DriftRow{k, -1, 1.0, 0.0};
    }
    return blocks;
  }
  if (d.times.size() < 2) throw Error("drift: a spline needs two knots at least");
  const int blocks = static_cast<int>(d.times.size()) - 1;  // knots 0..K, the last the reference
  for (std::size_t i = 0; i < m.size(); ++i) {
    const double ti = std::clamp(t[i], d.times.front(), d.times.back());
    int k = static_cast<int>(std::upper_bound(d.times.begin(), d.times.end(), ti) - d.times.begin()) - 1;
    k = std::clamp(k, 0, blocks - 1);
    const double a = (ti - d.times[static_cast<std::size_t>(k)]) / (d.times[static_cast<std::size_t>(k) + 1] - d.times[static_cast<std::size_t>(k)]);
    out.rows[i] = DriftRow{k, k + 1 < blocks ? k + 1 : -1, 1 - a, a};
  }
  return blocks;
}

/// Per-row whitening, relative to the position noise sigma_ref (so that rows of the plain kind
/// stay in metres, exactly as the unweighted fit): sigma_i / sigma_ref per position axis and per
/// rotation axis [1/m... rad/m], and the loss's weight.
struct RowNoise {
  Vector3d pos = Vector3d::Ones();
  double rot = 1;
  double weight = 1;
};

/// The models of one parameter vector: the chain and one per further reflector, and the drift.
struct Models {
  const Layout& L;
  Eigen::VectorXd x;
  const DriftRows* drift;
  Tool tool;
  std::vector<KinematicModel> by_smr;  ///< index 0: the chain; k: tool.smr[k - 1]
  Models(const Layout& layout, const Eigen::VectorXd& xv, const DriftRows* d = nullptr) : L(layout), x(xv), drift(d), tool(layout.tool(xv)) {
    const KinematicModel chain = L.chain_model(x);
    by_smr.push_back(chain);
    for (int id : tool.smr) by_smr.push_back(with_reflector(chain, tool, id));
  }
  const KinematicModel& of(int smr) const { return by_smr[static_cast<std::size_t>(smr == 0 ? 0 : tool.index_of(smr) + 1)]; }
  /// The drift at measurement i's time (0 without a drift).
  DriftVector drift_at(std::size_t i) const {
    return drift && L.drift_blocks > 0 ? drift_value(L, x, drift->rows[i]) : DriftVector::Zero();
  }
  /// Where measurement i (reflector smr, posture q) reads in the tracker frame at its time.
  Vector3d position(const Measurement& y, std::size_t i) const {
    const Vector3d p = of(y.smr).position(y.q_rad);
    if (!drift || L.drift_blocks == 0) return p;
    return io::drifted(drift_at(i), drift->centre, p);
  }
  /// The probe's orientation as read at measurement i's time.
  Matrix3d orientation(const Measurement& y, std::size_t i) const {
    const Matrix3d R = flange_rotation(by_smr[0], y.q_rad) * tool.R_flange_probe;
    if (!drift || L.drift_blocks == 0) return R;
    return rotation_exp(drift_at(i).segment<3>(3)) * R;
  }
};

int dof(const Measurement& x) { return x.has_orientation ? 6 : 3; }

/// Unwhitened residual of measurement i (measured - predicted; rotation: Log(R_meas R_pred^T)).
void raw_residual(const Models& M, const Measurement& x, std::size_t i, Vector3d& rp, Vector3d& rr) {
  rp = x.p_tracker_m - M.position(x, i);
  rr.setZero();
  if (x.has_orientation) rr = rotation_log(x.orientation.toRotationMatrix() * M.orientation(x, i).transpose());
}

/// The whitened equations of measurements `m` at x: residuals (model - measured, as LM wants
/// them, each row times sqrt(weight) / sigma) and, if J, their Jacobian over the columns `cols`
/// of x. Position rows analytically (a further reflector's rows move its offset instead of the
/// chain's reflector; the drift's columns where `drift` is given); orientation rows by forward
/// differences.
void equations(const Layout& L, const Eigen::VectorXd& x, const std::vector<Measurement>& m, const DriftRows* drift,
               const std::vector<RowNoise>& noise, const std::vector<Eigen::Index>& cols, Eigen::VectorXd& res, Eigen::MatrixXd* J) {
  Eigen::Index rows = 0;
  for (const auto& y : m) rows += dof(y);
  res.resize(rows);
  if (J) J->setZero(rows, static_cast<Eigen::Index>(cols.size()));
  const bool drifts = drift && L.drift_blocks > 0;
  const Models M(L, x, drifts ? drift : nullptr);
  const int refl = L.cs.reflector();
  // Where each column of x sits among `cols` (-1: not estimated).
  std::vector<Eigen::Index> where(static_cast<std::size_t>(L.total), -1);
  for (std::size_t c = 0; c < cols.size(); ++c) where[static_cast<std::size_t>(cols[c])] = static_cast<Eigen::Index>(c);
  Eigen::Index r = 0;
  Vector3d p;
  ParamJacobian Jp;
  for (std::size_t i = 0; i < m.size(); ++i) {
    const Measurement& y = m[i];
    const RowNoise& n = noise[i];
    const double sw = std::sqrt(n.weight);
    Vector3d rp, rr;
    raw_residual(M, y, i, rp, rr);
    res.segment<3>(r) = -sw * rp.cwiseQuotient(n.pos);
    if (J) {
      M.of(y.smr).parameter_jacobian(y.q_rad, p, Jp);
      if (drifts) {
        // The drift moves the whole prediction: d p_t / d theta = A d p / d theta, A = (1 + s) I + [w]x;
        // and its own columns: d, -[p - c]x for w, p - c for s, times the row's block weights.
        const DriftVector v = M.drift_at(i);
        const Matrix3d A = (1 + v[6]) * Matrix3d::Identity() + skew(v.segment<3>(3));
        Jp = (A * Jp).eval();
        const Vector3d rc = p - drift->centre;
        const DriftRow& d = drift->rows[i];
        Eigen::Matrix<double, 3, 7> D;
        D.leftCols<3>().setIdentity();
        D.block<3, 3>(0, 3) = -skew(rc);
        D.col(6) = rc;
        for (const auto& [b, wb] : {std::pair<int, double>{d.b0, d.w0}, std::pair<int, double>{d.b1, d.w1}}) {
          if (b < 0) continue;
          for (int k = 0; k < 7; ++k) {
            const Eigen::Index w = where[static_cast<std::size_t>(L.drift0 + 7 * b + k)];
            if (w >= 0) J->block<3, 1>(r, w) = sw * wb * D.col(k).cwiseQuotient(n.pos);
          }
        }
      }
      const int k = y.smr == 0 ? -1 : M.tool.index_of(y.smr);
      for (int c = 0; c < L.chain; ++c) {
        const Eigen::Index w = where[static_cast<std::size_t>(c)];
        const bool own_reflector = c >= refl && c < refl + 3;
        if (own_reflector && k >= 0) {
          // This nest's offset is the tool's, not the chain's reflector.
          const Eigen::Index wt = where[static_cast<std::size_t>(L.chain + 3 * k + (c - refl))];
          if (wt >= 0) J->block<3, 1>(r, wt) = sw * Jp.col(c).cwiseQuotient(n.pos);
          continue;
        }
        if (w >= 0) J->block<3, 1>(r, w) = sw * Jp.col(c).cwiseQuotient(n.pos);
      }
    }
    r += 3;
    if (y.has_orientation) {
      // Model - measured as a rotation vector: -Log(R_meas R_pred^T).
      res.segment<3>(r) = -sw * rr / n.rot;
      if (J) {
        constexpr double h = 1e-7;
        for (std::size_t c = 0; c < cols.size(); ++c) {
          Eigen::VectorXd xh = x;
          xh[cols[c]] += h;
          const Models Mh(L, xh, M.drift);
          const Vector3d rrh = rotation_log(y.orientation.toRotationMatrix() * Mh.orientation(y, i).transpose());
          J->block<3, 1>(r, static_cast<Eigen::Index>(c)) = -sw * (rrh - rr) / (h * n.rot);
        }
      }
      r += 3;
    }
  }
}

/// The shapes of the row variances from the reported uncertainties: each axis' u^2 relative to
/// their mean over the rows that report one, mixed with a uniform part: (1 - f) + f u^2 / mean(u^2).
struct UncertaintyShape {
  std::vector<Vector3d> pos;  ///< u^2 / mean(u^2) per axis (1 where a row reports none)
  std::vector<double> rot;
  bool has_pos = false, has_rot = false;
};

UncertaintyShape uncertainty_shape(const std::vector<Measurement>& m, bool use) {
  UncertaintyShape s;
  s.pos.assign(m.size(), Vector3d::Ones());
  s.rot.assign(m.size(), 1.0);
  if (!use) return s;
  double sp = 0, sr = 0;
  int np = 0, nr = 0;
  for (const auto& x : m) {
    if (x.has_uncertainty()) {
      sp += x.sigma_m.squaredNorm();
      np += 3;
    }
    if (x.has_orientation && x.sigma_rot_rad > 0) {
      sr += x.sigma_rot_rad * x.sigma_rot_rad;
      ++nr;
    }
  }
  s.has_pos = np > 0 && sp > 0;
  s.has_rot = nr > 0 && sr > 0;
  for (std::size_t i = 0; i < m.size(); ++i) {
    if (s.has_pos && m[i].has_uncertainty()) s.pos[i] = m[i].sigma_m.cwiseAbs2() / (sp / np);
    if (s.has_rot && m[i].has_orientation && m[i].sigma_rot_rad > 0) s.rot[i] = m[i].sigma_rot_rad * m[i].sigma_rot_rad / (sr / nr);
  }
  return s;
}

/// The maximum-likelihood share f in [0, 0.99] of the reported uncertainty in the variance
/// v = lambda ((1 - f) + f shape), lambda profiled out, given (weighted) squared residuals.
double ml_share(const std::vector<double>& r2, const std::vector<double>& shape, const std::vector<double>& w) {
  double best = -std::numeric_limits<double>::infinity(), best_f = 0;
  for (int k = 0; k <= 99; ++k) {
    const double f = 0.01 * k;
    double sw = 0, s = 0, logv = 0;
    for (std::size_t i = 0; i < r2.size(); ++i) {
      const double v = (1 - f) + f * shape[i];
      if (!(v > 0)) continue;
      s += w[i] * r2[i] / v;
      logv += w[i] * std::log(v);
      sw += w[i];
    }
    if (!(sw > 0) || !(s > 0)) continue;
    const double lambda = s / sw;
    const double L = -0.5 * (sw * std::log(lambda) + logv);
    if (L > best + 1e-12) {
      best = L;
      best_f = f;
    }
  }
  return best_f;
}

}  // namespace

std::vector<Measurement> remove_drift(const Drift& d, const std::vector<Measurement>& m) {
  if (!d.active()) return m;
  std::vector<Measurement> out = m;
  const std::vector<double> times = io::times_of(m, d.time_column);
  for (std::size_t i = 0; i < out.size(); ++i) {
    Measurement& y = out[i];
    const double t = times[i];
    y.p_tracker_m = d.remove(y.p_tracker_m, t);
    if (y.has_orientation) {
      y.orientation = Eigen::Quaterniond(rotation_exp(-d.at(t).segment<3>(3)) * y.orientation.toRotationMatrix());
    }
  }
  return out;
}

Identifiability identifiability_of_columns(const Eigen::MatrixXd& Bfull, const std::vector<int>& candidates, double rel) {
  Identifiability id;
  id.relative_threshold = rel;
  id.candidates = candidates;
  // A column that is zero to rounding (a parameter that moves nothing at these postures, e.g. a
  // rotation about an axis the rest of the chain lies on) is unidentifiable as it is: scaled to
  // unit norm, its rounding noise would look independent of every other column.
  double largest = 0;
  for (int i : candidates) largest = std::max(largest, Bfull.col(i).norm());
  std::vector<int> kept;
  for (int i : candidates) (Bfull.col(i).norm() > 1e-9 * largest ? kept : id.unidentifiable).push_back(i);
  Eigen::MatrixXd B(Bfull.rows(), static_cast<Eigen::Index>(kept.size()));
  for (std::size_t k = 0; k < kept.size(); ++k) B.col(static_cast<Eigen::Index>(k)) = Bfull.col(kept[k]);
  const Eigen::VectorXd sc = column_scales(B);
  for (Eigen::Index c = 0; c < B.cols(); ++c) B.col(c) /= sc[c];
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(B);
  id.singular_values = svd.singularValues();
  const double smax = id.singular_values.size() ? id.singular_values[0] : 0.0;
  for (Eigen::Index i = 0; i < id.singular_values.size(); ++i) {
    if (id.singular_values[i] > rel * smax) ++id.effective_rank;
  }
  // Column-pivoted QR: the first r pivots are a well-conditioned independent subset.
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(B);
  const auto& perm = qr.colsPermutation().indices();
  std::vector<bool> keep(kept.size(), false);
  for (int k = 0; k < id.effective_rank; ++k) keep[static_cast<std::size_t>(perm[k])] = true;
  for (std::size_t k = 0; k < kept.size(); ++k) (keep[k] ? id.identifiable : id.unidentifiable).push_back(kept[k]);
  std::sort(id.unidentifiable.begin(), id.unidentifiable.end());
  return id;
}

void flag_gross_errors(std::vector<RowFit>& rows, const std::vector<Measurement>& m) {
  if (rows.size() != m.size()) throw Error("flag_gross_errors: " + std::to_string(rows.size()) + " rows for " + std::to_string(m.size()) + " measurements");
  const std::size_t n = m.size();
  const std::size_t k = std::min<std::size_t>(kGrossNeighbours, n > 0 ? n - 1 : 0);
  std::vector<std::pair<double, std::size_t>> d(n);
  for (std::size_t i = 0; i < n; ++i) {
    RowFit& r = rows[i];
    if (!std::isfinite(r.standardized)) {  // left out of the fit as a gross error already
      r.gross = true;
      continue;
    }
    r.gross = false;
    if (r.standardized <= gross_error_threshold(r.dof) || k == 0) continue;
    // The local level: the median residual of the k nearest postures (joint space), itself
    // excluded (a median: another gross error among them does not raise it).
    for (std::size_t j = 0; j < n; ++j) d[j] = {j == i ? std::numeric_limits<double>::infinity() : (m[j].q_rad - m[i].q_rad).squaredNorm(), j};
    std::partial_sort(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
    std::vector<double> near;
    for (std::size_t a = 0; a < k; ++a) {
      const RowFit& o = rows[d[a].second];
      if (std::isfinite(o.standardized)) near.push_back(o.residual_m.norm());
    }
    const double local = median_of(near);
    r.gross = !(local > 0) || r.residual_m.norm() > kGrossLocalRatio * local;
  }
}

namespace {

/// The noise from the data (LmOptions::estimate_noise): the residual variance of the
/// unregularised fit of the parameters the measured postures identify, sigma^2 = weighted SSR /
/// (N - p), where its N - p degrees of freedom are at least p (else the data cannot tell, and the
/// declared value stays). The regularised fit then balances the prior against that level, and
/// the evidence maximum over the noise and the prior's scale refines both. (Maximising the
/// evidence over the noise alone runs away to "the prior explains everything" when the
/// tolerances are tighter than the arm's real errors: a UR5e twin's 40 poses went from 0.08 to
/// 3.2 mm.)
FitResult fit_noise_from_data(const KinematicModel& start_model, const std::vector<Measurement>& m, const ParamMask& mask,
                              const LmOptions& s) {
  LmOptions plain = s;
  plain.estimate_noise = false;
  plain.prior_noise_m = 0;
  plain.prior_std = ParamVector();
  plain.design_postures.clear();
  double sigma = s.prior_noise_m;
  std::string source = "description (too few measurements to tell: " + std::to_string(m.size()) + ")";
  try {
    const FitResult pf = fit_parameters(start_model, m, mask, plain);
    Eigen::Index rows = 0;
    for (const auto& y : m) rows += dof(y);
    const double p = static_cast<double>(pf.identifiability.identifiable.size());
    if (static_cast<double>(rows) - p >= p) {
      sigma = pf.noise.position_m;
      source = "data (the unregularised fit's residual, " + std::to_string(static_cast<int>(static_cast<double>(rows) - p)) + " degrees of freedom)";
    }
  } catch (const NumericalError&) {
    // The plain fit cannot be made from these measurements: the declared level stays.
  }
  LmOptions main = s;
  main.estimate_noise = false;
  main.prior_noise_m = sigma;
  main.prior_centre = s.prior_centre.size() == start_model.parameters().size() ? s.prior_centre : start_model.parameters();
  FitResult r = fit_parameters(start_model, m, mask, main);
  main.drift.values = r.drift.values;
  double tau = 1;
  if (source.rfind("data", 0) == 0) {
    // The evidence maximum over the noise sigma and the prior's scale tau (the tolerances times
    // tau): MacKay's fixed point, sigma^2 = weighted SSR / (N - gamma), tau^2 = |(p - p0) /
    // tolerance|^2 / gamma_prior (gamma: the parameters the data determine; gamma_prior: those
    // of them the prior constrains). Tolerances tighter than the arm's real deviations give
    // tau > 1 instead of a noise that swallows the model.
    const ParamVector& c0 = main.prior_centre;
    // With a drift the fixed point settles to the fit's own noise only (the loss's weights and
    // the drift trade a little from round to round): a looser tolerance and fewer rounds.
    const bool drifting = s.drift.kind != Drift::Kind::kNone;
    const double tol = drifting ? 2e-2 : 1e-3;
    for (int round = 0; round < (drifting ? 12 : 30); ++round) {
      const NoiseEstimate& e = r.noise;
      double w2 = 0;
      for (int i = 0; i < s.prior_std.size() && i < r.parameters.size(); ++i) {
        if (s.prior_std[i] > 0 && r.identified.test(static_cast<std::size_t>(i))) {
          w2 += std::pow((r.parameters[i] - c0[i]) / s.prior_std[i], 2);
        }
      }
      const double sigma_new = std::sqrt(e.weighted_ssr_m2 / std::max(e.weighted_rows - e.effective_parameters, 1.0));
      const double tau_new = std::clamp(std::sqrt(w2 / std::max(e.prior_gamma, 1e-3)), 1e-2, 1e3);
      const bool settled = std::abs(std::log(sigma_new / sigma)) < tol && std::abs(std::log(tau_new / tau)) < tol;
      sigma = sigma_new;
      tau = tau_new;
      main.prior_noise_m = sigma;
      main.prior_std = s.prior_std * tau;
      main.drift.values = r.drift.values;
      r = fit_parameters(r.model(), m, mask, main);
      if (settled) break;
    }
    source = "data (the evidence maximum over the noise and the tolerances' scale, x" + std::to_string(tau).substr(0, 5) + ")";
  }
  r.noise.source = source;
  r.noise.first_guess_m = s.prior_noise_m;
  r.noise.prior_scale = tau;
  return r;
}

/// A row of the drift's prior: sigma (x_a - x_b) / std, a and b the columns' places among the
/// free ones (b = -1: none).
struct DriftPriorRow {
  Eigen::Index a = -1, b = -1;
  double inv_std = 0;
};

/// The estimation problem at fixed row weights (as Ceres separates its Problem from the solver):
/// the unknowns that are estimated (`free`, columns of the Layout), the whitened measurement
/// equations, the prior rows (the chain's MAP prior, the drift's), their residuals and Jacobian.
struct Problem {
  Problem(const Layout& layout, const std::vector<Measurement>& meas, const DriftRows* drift, const std::vector<RowNoise>& row_noise,
          const NoiseEstimate& noise_estimate, ParamVector prior_centre, ParamVector prior_std, double threshold)
      : L(layout), m(meas), drows(drift), noise(row_noise), ne(noise_estimate), centre(std::move(prior_centre)),
        prior_std_of(std::move(prior_std)), relative_threshold(threshold) {}
  const Layout& L;
  const std::vector<Measurement>& m;
  const DriftRows* drows;
  const std::vector<RowNoise>& noise;  ///< the rows' sigmas and the loss's weights (the reweighting sets them)
  const NoiseEstimate& ne;             ///< its position noise scales the prior rows
  ParamVector centre;                  ///< the chain prior's centre
  ParamVector prior_std_of;            ///< the chain prior's sigmas (empty or 0: none)
  double relative_threshold = 1e-3;    ///< the identifiability threshold (scaled singular values)
  std::vector<Eigen::Index> free;
  Eigen::Index n = 0, rows = 0;
  std::vector<Eigen::Index> prior_cols;  ///< the free columns with a chain prior row, in `free`'s places
  std::vector<DriftPriorRow> drift_prior;
  /// The drift prior's scale (x drift_prior_std), from the evidence in the reweighting rounds
  /// (MacKay's fixed point): where the data do not ask for a drift, it tightens and the
  /// registration stays rigid.
  double tau_d = 1;
  Eigen::Index chain_priors = 0, total = 0;

  double prior_std(int i) const { return i < prior_std_of.size() ? prior_std_of[i] : 0.0; }
  /// A drift prior row's whitened value (before the noise factor) at x.
  double drift_prior_value(const DriftPriorRow& d, const Eigen::VectorXd& x) const {
    return (x[free[d.a]] - (d.b >= 0 ? x[free[d.b]] : 0.0)) * d.inv_std / tau_d;
  }
  void residuals(const Eigen::VectorXd& x, Eigen::VectorXd& res) const {
    Eigen::VectorXd eq;
    equations(L, x, m, drows, noise, free, eq, nullptr);
    res.resize(total);
    res.head(rows) = eq;
    for (std::size_t k = 0; k < prior_cols.size(); ++k) {
      const int pi = static_cast<int>(free[prior_cols[k]]);
      res[rows + static_cast<Eigen::Index>(k)] = ne.position_m * (x[pi] - centre[pi]) / prior_std(pi);
    }
    for (std::size_t k = 0; k < drift_prior.size(); ++k) {
      res[rows + chain_priors + static_cast<Eigen::Index>(k)] = ne.position_m * drift_prior_value(drift_prior[k], x);
    }
  }
  void jacobian(const Eigen::VectorXd& x, Eigen::MatrixXd& Jr) const {
    Eigen::VectorXd eq;
    Eigen::MatrixXd Je;
    equations(L, x, m, drows, noise, free, eq, &Je);
    Jr.setZero(total, n);
    Jr.topRows(rows) = Je;
    for (std::size_t k = 0; k < prior_cols.size(); ++k) {
      Jr(rows + static_cast<Eigen::Index>(k), prior_cols[k]) = ne.position_m / prior_std(static_cast<int>(free[prior_cols[k]]));
    }
    for (std::size_t k = 0; k < drift_prior.size(); ++k) {
      const DriftPriorRow& d = drift_prior[k];
      const Eigen::Index row = rows + chain_priors + static_cast<Eigen::Index>(k);
      Jr(row, d.a) = ne.position_m * d.inv_std / tau_d;
      if (d.b >= 0) Jr(row, d.b) = -ne.position_m * d.inv_std / tau_d;
    }
  }
  double unwhitened_rms_mm(const Eigen::VectorXd& x) const {
    const Models M(L, x, drows);
    double ss = 0;
    for (std::size_t i = 0; i < m.size(); ++i) ss += (m[i].p_tracker_m - M.position(m[i], i)).squaredNorm();
    return std::sqrt(ss / std::max<double>(1.0, 3.0 * static_cast<double>(m.size()))) * 1e3;
  }
  /// The effective number of parameters the data determine, gamma = tr(A^-1 B^T B) with A the
  /// whole (data + prior) normal matrix, in scaled coordinates; without a prior, the rank. Also,
  /// where asked, the scaled covariance A^-1 and its column scales, and the prior rows' shares.
  double effective_parameters(const Eigen::VectorXd& x, Eigen::MatrixXd* covariance_scaled, Eigen::VectorXd* scales,
                              double* prior_gamma = nullptr, double* drift_gamma = nullptr) const {
    Eigen::MatrixXd Jr;
    jacobian(x, Jr);
    const Eigen::VectorXd D = column_scales(Jr);
    const Eigen::MatrixXd Js = Jr * D.cwiseInverse().asDiagonal();
    const Eigen::MatrixXd A = Js.transpose() * Js;
    const Eigen::MatrixXd Bd = Js.topRows(rows);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(A);
    const Eigen::VectorXd lam = eig.eigenvalues();
    const double lmax = lam.size() ? lam.maxCoeff() : 0.0;
    Eigen::VectorXd inv = Eigen::VectorXd::Zero(n);
    const double rel = relative_threshold;
    for (Eigen::Index k = 0; k < n; ++k) {
      if (lam[k] > rel * rel * lmax) inv[k] = 1.0 / lam[k];
    }
    const Eigen::MatrixXd Ainv = eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
    if (covariance_scaled) *covariance_scaled = Ainv;
    if (scales) *scales = D;
    if (prior_gamma) {
      // The prior's share: n_prior - tr(A^-1 Lambda), Lambda the prior rows' normal matrix.
      const Eigen::MatrixXd Jp = Js.middleRows(rows, chain_priors);
      *prior_gamma = static_cast<double>(prior_cols.size()) - (Ainv * (Jp.transpose() * Jp)).trace();
    }
    if (drift_gamma) {
      const Eigen::MatrixXd Jd = Js.bottomRows(static_cast<Eigen::Index>(drift_prior.size()));
      *drift_gamma = static_cast<double>(drift_prior.size()) - (Ainv * (Jd.transpose() * Jd)).trace();
    }
    return (Ainv * (Bd.transpose() * Bd)).trace();
  }
};

/// What one solver run did (as Ceres' Solver::Summary).
struct LmSummary {
  int iterations = 0;
  std::string termination;
};

/// One Levenberg-Marquardt run of `P` at fixed row weights, from x (left at the minimum). The
/// step is taken in the eigenbasis of the column-scaled normal matrix, truncated below the
/// identifiability threshold. Throws NumericalError if it does not converge.
LmSummary solve_lm(const Problem& P, Eigen::VectorXd& x, const LmOptions& s) {
  LmSummary sum;
  const Eigen::Index n = P.n;
  Eigen::VectorXd res, res_new;
  Eigen::MatrixXd Jr;
  P.residuals(x, res);
  double cost = 0.5 * res.squaredNorm();
  P.jacobian(x, Jr);
  // Column scaling from the start Jacobian (fixed for the whole run, like MINPACK's diag).
  const Eigen::VectorXd D = column_scales(Jr);
  double mu = s.initial_mu;
  bool converged = false;
  sum.termination = "iteration limit reached";
  int it = 0;
  for (; it < s.max_iterations; ++it) {
    const Eigen::MatrixXd Js = Jr * D.cwiseInverse().asDiagonal();
    const Eigen::MatrixXd H = Js.transpose() * Js;
    const Eigen::VectorXd g = Js.transpose() * res;
    if (g.lpNorm<Eigen::Infinity>() < 1e-15 * std::max(1.0, res.norm())) {
      converged = true;
      sum.termination = "gradient vanished";
      break;
    }
    // Step in the eigenbasis of the (scaled) normal matrix, truncated: directions whose singular
    // value is below the identifiability threshold get no step at all (they would only crawl
    // along a flat valley, driven by noise), the rest a Levenberg-damped Gauss-Newton step.
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(H);
    const Eigen::VectorXd lam = eig.eigenvalues().cwiseMax(0.0);
    const double lmax = lam.maxCoeff();
    const double cut = P.relative_threshold * P.relative_threshold * lmax;
    const Eigen::VectorXd vg = eig.eigenvectors().transpose() * g;
    bool accepted = false;
    for (int tries = 0; tries < 30 && !accepted; ++tries) {
      Eigen::VectorXd c = Eigen::VectorXd::Zero(n);
      for (Eigen::Index k = 0; k < n; ++k) {
        if (lam[k] > cut) c[k] = -vg[k] / (lam[k] + mu * lmax);
      }
      const Eigen::VectorXd dz = eig.eigenvectors() * c;
      const Eigen::VectorXd dx = D.cwiseInverse().cwiseProduct(dz);
      Eigen::VectorXd xn = x;
      for (Eigen::Index k = 0; k < n; ++k) xn[P.free[k]] += dx[k];
      P.residuals(xn, res_new);
      const double cost_new = 0.5 * res_new.squaredNorm();
      if (std::isfinite(cost_new) && cost_new < cost) {
        const double rel_decrease = (cost - cost_new) / std::max(cost, 1e-300);
        Eigen::VectorXd z(n);
        for (Eigen::Index k = 0; k < n; ++k) z[k] = D[k] * x[P.free[k]];
        const double rel_step = dz.norm() / (z.norm() + s.step_tolerance);
        x = xn;
        res = res_new;
        cost = cost_new;
        mu = std::max(mu / 10.0, 1e-18);
        accepted = true;
        if (rel_decrease < s.function_tolerance || rel_step < s.step_tolerance) {
          converged = true;
          sum.termination = "converged (relative cost decrease " + std::to_string(rel_decrease) + ")";
        }
      } else {
        mu *= 10.0;
      }
    }
    if (!accepted) {
      // No step reduces the cost: we are at a minimum to machine precision.
      converged = true;
      sum.termination = "converged (no further decrease possible)";
      break;
    }
    if (converged) {
      ++it;
      break;
    }
    P.jacobian(x, Jr);
  }
  sum.iterations = std::min(it, s.max_iterations);
  if (!converged) {
    throw NumericalError("calibration did not converge after " + std::to_string(it) + " iterations (RMS residual " +
                         std::to_string(P.unwhitened_rms_mm(x)) + " mm); nothing written");
  }
  return sum;
}

/// One fit at a given noise prior: the problem set up from the measurements (the noise's first
/// guess, the identifiable columns, the prior rows), the solver, and the robust reweighting /
/// noise-level loop around it (docs/calibration.md, "Weights and robust loss").
class Estimator {
 public:
  Estimator(const KinematicModel& start_model, const std::vector<Measurement>& m, const ParamMask& mask, const LmOptions& s)
      : start_model_(start_model), m_(m), mask_(mask), s_(s), t0_(std::chrono::steady_clock::now()) {}

  FitResult run() {
    check_and_lay_out();
    first_noise();
    set_sigmas();
    identify();
    set_up_priors();
    // Reweighting rounds: fit at fixed weights, then the noise per kind (unless declared and
    // fixed), the uncertainty's share, the robust scale and the loss's weights, until they settle.
    Eigen::VectorXd x = x0_;
    const bool reweight = s_.loss != Loss::kSquared || has_rot_ || shape_.has_pos || shape_.has_rot || blocks_ > 0;
    const int max_rounds = reweight ? std::max(1, s_.max_rounds) : 1;
    e_.assign(m_.size(), 0.0);
    r_.before = model_errors(start_model_, as_primary(start_model_, L().tool0, m_));
    for (ne_.rounds = 1;; ++ne_.rounds) {
      lm(x);
      if (ne_.rounds >= max_rounds) break;
      if (reweighting_round(x) < 1e-4) {
        lm(x);
        break;
      }
    }
    r_.iterations = total_iterations_;
    r_.converged = true;
    if (ne_.rounds > 1) r_.termination += ", " + std::to_string(ne_.rounds) + " reweighting rounds";
    standardise(x);
    finish(x);
    r_.parameters = x.head(L().chain);
    r_.after = model_errors(r_.model(), as_primary(r_.model(), r_.tool, blocks_ > 0 ? remove_drift(r_.drift, m_) : m_));
    r_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    return std::move(r_);
  }

 private:
  const Layout& L() const { return *layout_; }

  /// The measurements fit the chain and the tool; the unknowns' layout and their start.
  void check_and_lay_out() {
    const ChainStructure& cs = start_model_.structure();
    r_.structure = cs;
    r_.loss = to_string(s_.loss);
    for (const auto& x : m_) {
      if (x.q_rad.size() != cs.joints()) {
        throw Error("calibration: a measurement (line " + std::to_string(x.line) + ") has " + std::to_string(x.q_rad.size()) +
                    " joint values for a chain of " + std::to_string(cs.joints()));
      }
    }
    const Tool wanted = tool_for(start_model_, m_);
    // The drift's blocks and where each measurement's time falls among them (io/drift.hpp).
    blocks_ = drift_layout(s_.drift, m_, drift_rows_);
    drows_ = blocks_ > 0 ? &drift_rows_ : nullptr;
    layout_.emplace(cs, s_.tool.empty() ? wanted : s_.tool, blocks_);
    for (int id : wanted.smr) {
      if (L().tool0.index_of(id) < 0) throw Error("calibration: the measurements use reflector " + std::to_string(id) + ", the start tool has none");
    }
    if (wanted.probe && !L().tool0.probe) throw Error("calibration: the measurements carry orientations, the start tool has no probe");
    x0_ = L().start(start_model_.parameters(), s_.drift.values);
    centre_ = s_.prior_centre.size() == cs.size() ? s_.prior_centre : start_model_.parameters();
    has_rot_ = L().tool0.probe;
    shape_ = uncertainty_shape(m_, s_.use_uncertainty);
  }

  /// The noise per kind: the declared value where there is one, else the start's residuals (a
  /// robust RMS: the median's chi quantile). It is re-estimated by the reweighting unless it is
  /// declared and fixed (NoisePrior::kDescription).
  void first_noise() {
    fixed_pos_ = s_.prior_noise_m > 0;
    noise_.assign(m_.size(), RowNoise{});
    const Models M(L(), x0_, drows_);
    std::vector<double> ep, er;
    for (std::size_t i = 0; i < m_.size(); ++i) {
      const Measurement& y = m_[i];
      Vector3d rp, rr;
      raw_residual(M, y, i, rp, rr);
      ep.push_back(rp.norm());
      if (y.has_orientation) er.push_back(rr.norm());
    }
    ne_.position_m = s_.prior_noise_m > 0 ? s_.prior_noise_m : std::max(median_of(ep) / chi_median(3), 1e-9);
    ne_.rotation_rad = has_rot_ ? std::max(median_of(er) / chi_median(3), 1e-9) : 0.0;
    ne_.first_guess_m = s_.prior_noise_m;
  }

  /// Every row's sigmas from the noise per kind and the tracker uncertainty's share.
  void set_sigmas() {
    for (std::size_t i = 0; i < m_.size(); ++i) {
      noise_[i].pos = ne_.tracker_share > 0
                          ? Vector3d(((1 - ne_.tracker_share) * Vector3d::Ones() + ne_.tracker_share * shape_.pos[i]).cwiseSqrt())
                          : Vector3d::Ones();
      noise_[i].rot =
          has_rot_ ? ne_.rotation_rad / ne_.position_m * std::sqrt((1 - ne_.rotation_share) + ne_.rotation_share * shape_.rot[i]) : 1.0;
    }
  }

  /// The design measurements: the measured ones, or every kind of row the measurements have at
  /// each design posture (and their row noise).
  void design_rows(std::vector<Measurement>& design, std::vector<RowNoise>& dn) const {
    if (s_.design_postures.empty()) {
      design = m_;
      dn = noise_;
      return;
    }
    std::set<std::pair<int, bool>> kinds;
    for (const auto& y : m_) kinds.insert({y.smr, y.has_orientation});
    for (const auto& q : s_.design_postures) {
      for (const auto& [smr, rot] : kinds) {
        Measurement y;
        y.q_rad = q;
        y.p_tracker_m.setZero();
        y.smr = smr;
        y.has_orientation = rot;
        // Where the model puts it (the Jacobian does not depend on the reading, but the
        // orientation's logarithm must stay away from pi).
        if (rot) y.orientation = Eigen::Quaterniond(predicted_orientation(start_model_, L().tool0, q));
        design.push_back(y);
        RowNoise n;
        n.rot = has_rot_ ? ne_.rotation_rad / ne_.position_m : 1.0;
        dn.push_back(n);
      }
    }
  }

  /// The candidates: the chain's masked parameters and every tool parameter. Which of them the
  /// postures determine, from the whitened equations of the design postures; the free columns.
  void identify() {
    const ChainStructure& cs = L().cs;
    std::vector<int> candidates;
    for (int i = 0; i < cs.size(); ++i) {
      if (mask_.test(i)) candidates.push_back(i);
    }
    for (int i = L().chain; i < L().drift0; ++i) candidates.push_back(i);
    {
      std::vector<Measurement> design;
      std::vector<RowNoise> dn;
      design_rows(design, dn);
      std::vector<Eigen::Index> all(static_cast<std::size_t>(L().total));
      for (int i = 0; i < L().total; ++i) all[static_cast<std::size_t>(i)] = i;
      Eigen::VectorXd dummy;
      Eigen::MatrixXd B;
      equations(L(), x0_, design, nullptr, dn, all, dummy, &B);
      r_.identifiability = identifiability_of_columns(B, candidates, s_.relative_threshold);
    }
    problem_.emplace(L(), m_, drows_, noise_, ne_, centre_, s_.prior_std, r_.identifiability.relative_threshold);
    Problem& P = *problem_;
    for (int i : r_.identifiability.identifiable) P.free.push_back(i);
    // The drift's columns are always estimated (their prior keeps every one defined); the scale where asked.
    for (int b = 0; b < blocks_; ++b) {
      for (int k = 0; k < (s_.drift.scale ? 7 : 6); ++k) P.free.push_back(L().drift0 + 7 * b + k);
    }
    std::sort(P.free.begin(), P.free.end());
    P.n = static_cast<Eigen::Index>(P.free.size());
    for (const auto& y : m_) P.rows += dof(y);
    const bool all_priors = s_.prior_noise_m > 0 && std::all_of(P.free.begin(), P.free.end(), [&](Eigen::Index i) {
      return i >= L().drift0 || (i < L().chain && P.prior_std(static_cast<int>(i)) > 0);
    });
    if (P.rows < P.n && !all_priors) {
      throw NumericalError("calibration: " + std::to_string(m_.size()) + " measurements give " + std::to_string(P.rows) +
                           " equations for " + std::to_string(P.n) + " parameters");
    }
    for (Eigen::Index i : P.free) {
      if (i < L().chain) r_.identified.set(static_cast<std::size_t>(i));
    }
  }

  /// A Gaussian prior on some chain parameters (MAP): one whitened row each, (p - centre) /
  /// prior_std; without a declared noise level there is none (the plain fit). The drift's prior
  /// (io/drift.hpp): sessions, each block's [d, w, s] about 0 (the reference session's); spline,
  /// each step between neighbouring knots (the last knot 0), with a variance in proportion to the
  /// time between them (a random walk: the whole campaign's change has drift_prior_std).
  void set_up_priors() {
    Problem& P = *problem_;
    if (s_.prior_noise_m > 0) {
      for (Eigen::Index k = 0; k < P.n; ++k) {
        if (P.free[k] < L().chain && P.prior_std(static_cast<int>(P.free[k])) > 0) P.prior_cols.push_back(k);
      }
    }
    if (blocks_ > 0) {
      std::vector<Eigen::Index> at(static_cast<std::size_t>(L().total), -1);
      for (Eigen::Index k = 0; k < P.n; ++k) at[static_cast<std::size_t>(P.free[k])] = k;
      const Drift& d = s_.drift;
      const double span = d.kind == io::Drift::Kind::kSpline ? d.times.back() - d.times.front() : 1.0;
      for (int bl = 0; bl < blocks_; ++bl) {
        const double share = d.kind == io::Drift::Kind::kSpline
                                 ? std::sqrt((d.times[static_cast<std::size_t>(bl) + 1] - d.times[static_cast<std::size_t>(bl)]) / span)
                                 : 1.0;
        for (int k = 0; k < 7; ++k) {
          const Eigen::Index a = at[static_cast<std::size_t>(L().drift0 + 7 * bl + k)];
          if (a < 0) continue;
          DriftPriorRow pr;
          pr.a = a;
          if (d.kind == io::Drift::Kind::kSpline && bl + 1 < blocks_) pr.b = at[static_cast<std::size_t>(L().drift0 + 7 * (bl + 1) + k)];
          pr.inv_std = 1.0 / (s_.drift_prior_std[k] * share);
          P.drift_prior.push_back(pr);
        }
      }
    }
    P.chain_priors = static_cast<Eigen::Index>(P.prior_cols.size());
    P.total = P.rows + P.chain_priors + static_cast<Eigen::Index>(P.drift_prior.size());
  }

  void lm(Eigen::VectorXd& x) {
    const LmSummary sum = solve_lm(*problem_, x, s_);
    r_.termination = sum.termination;
    total_iterations_ += sum.iterations;
  }

  /// Every row's standardised residual e_i at xs and the robust scale (median of e_i / m_d).
  void standardise(const Eigen::VectorXd& xs) {
    const Models M(L(), xs, drows_);
    for (std::size_t i = 0; i < m_.size(); ++i) {
      Vector3d rp, rr;
      raw_residual(M, m_[i], i, rp, rr);
      double e2 = rp.cwiseQuotient(noise_[i].pos).squaredNorm();
      if (m_[i].has_orientation) e2 += (rr / noise_[i].rot).squaredNorm();
      e_[i] = std::sqrt(e2) / ne_.position_m;
    }
    std::vector<double> u;
    for (std::size_t i = 0; i < m_.size(); ++i) u.push_back(e_[i] / chi_median(dof(m_[i])));
    scale_ = std::max(median_of(u), 1e-12);
  }

  /// One round: the noise level of each kind (the position's unless declared: sigma^2 = weighted
  /// SSR / (N_w - gamma), gamma the effective number of parameters, shared between the kinds by
  /// rows), the drift prior's scale, the uncertainty's shares, then the loss's weights. Returns
  /// how much they changed.
  double reweighting_round(const Eigen::VectorXd& x) {
    Problem& P = *problem_;
    const Models M(L(), x, drows_);
    double drift_gamma = 0;
    const double gamma = P.effective_parameters(x, nullptr, nullptr, nullptr, &drift_gamma);
    ne_.effective_parameters = gamma;
    const double old_tau_d = P.tau_d;
    if (!P.drift_prior.empty()) {
      double w2 = 0;  // at the current scale
      for (const auto& d : P.drift_prior) w2 += std::pow(P.drift_prior_value(d, x), 2);
      // Never wider than drift_prior_std: the prior is the physical bound of a tracker's drift
      // (where the robot's own error sweeps with time, the data would ask for more, and get the
      // robot's error as a drift).
      P.tau_d = std::clamp(P.tau_d * std::sqrt(w2 / std::max(drift_gamma, 1e-3)), 1e-4, 1.0);
    }
    std::vector<double> rp2, rr2, wp, wr, shp, shr;
    double ssp = 0, ssr = 0, np = 0, nr = 0;
    for (std::size_t i = 0; i < m_.size(); ++i) {
      Vector3d rp, rr;
      raw_residual(M, m_[i], i, rp, rr);
      const double w = noise_[i].weight;
      for (int a = 0; a < 3; ++a) {
        rp2.push_back(rp[a] * rp[a]);
        wp.push_back(w);
        shp.push_back(shape_.pos[i][a]);
      }
      const Vector3d pos_shape = ((1 - ne_.tracker_share) * Vector3d::Ones() + ne_.tracker_share * shape_.pos[i]);
      ssp += w * rp.cwiseAbs2().cwiseQuotient(pos_shape).sum();
      np += 3 * w;
      if (m_[i].has_orientation) {
        const double rs = (1 - ne_.rotation_share) + ne_.rotation_share * shape_.rot[i];
        for (int a = 0; a < 3; ++a) {
          rr2.push_back(rr[a] * rr[a]);
          wr.push_back(w);
          shr.push_back(shape_.rot[i]);
        }
        ssr += w * rr.squaredNorm() / rs;
        nr += 3 * w;
      }
    }
    const double old_pos = ne_.position_m, old_rot = ne_.rotation_rad, old_f = ne_.tracker_share, old_fr = ne_.rotation_share;
    const double gp = gamma * np / std::max(np + nr, 1e-300), gr = gamma - gp;
    if (!fixed_pos_) ne_.position_m = std::max(std::sqrt(ssp / std::max(np - gp, 1.0)), 1e-9);
    if (has_rot_) ne_.rotation_rad = std::max(std::sqrt(ssr / std::max(nr - gr, 1.0)), 1e-12);
    if (shape_.has_pos) ne_.tracker_share = ml_share(rp2, shp, wp);
    if (shape_.has_rot) ne_.rotation_share = ml_share(rr2, shr, wr);
    set_sigmas();
    // The loss's weights from the standardised residuals at the new noise.
    standardise(x);
    double change = std::abs(std::log(ne_.position_m / old_pos)) + (has_rot_ ? std::abs(std::log(ne_.rotation_rad / old_rot)) : 0.0) +
                    std::abs(ne_.tracker_share - old_f) + std::abs(ne_.rotation_share - old_fr) + std::abs(std::log(P.tau_d / old_tau_d)) / 10;
    for (std::size_t i = 0; i < m_.size(); ++i) {
      const double u = e_[i] / scale_, k = loss_threshold(dof(m_[i]));
      double w = 1;
      if (s_.loss == Loss::kHuber) w = u <= k ? 1.0 : k / u;
      if (s_.loss == Loss::kCauchy) w = 1.0 / (1.0 + (u / k) * (u / k));
      change = std::max(change, std::abs(w - noise_[i].weight));
      noise_[i].weight = w;
    }
    return change;
  }

  /// The final noise of the covariance: where the level is not declared, the weighted residual
  /// variance with gamma's degrees of freedom (for one kind and plain least squares: s^2 =
  /// SSR / (3m - p), the classical estimate); the covariance, the tool and the drift with their
  /// sigmas, every row's residual and weight.
  void finish(const Eigen::VectorXd& x) {
    const Problem& P = *problem_;
    const ChainStructure& cs = L().cs;
    const Models M(L(), x, drows_);
    Eigen::MatrixXd Cs;
    Eigen::VectorXd D;
    const double gamma = P.effective_parameters(x, &Cs, &D, &ne_.prior_gamma, &ne_.drift_gamma);
    ne_.drift_rows = static_cast<int>(P.drift_prior.size());
    ne_.drift_w2 = 0;
    for (const auto& d : P.drift_prior) ne_.drift_w2 += std::pow(P.drift_prior_value(d, x), 2);
    ne_.drift_prior_scale = P.tau_d;
    ne_.effective_parameters = gamma;
    double ss = 0, nw = 0;
    for (std::size_t i = 0; i < m_.size(); ++i) {
      Vector3d rp, rr;
      raw_residual(M, m_[i], i, rp, rr);
      double e2 = rp.cwiseQuotient(noise_[i].pos).squaredNorm();
      if (m_[i].has_orientation) e2 += (rr / noise_[i].rot).squaredNorm();
      ss += noise_[i].weight * e2 / (ne_.position_m * ne_.position_m);
      nw += noise_[i].weight * dof(m_[i]);
    }
    // Whitened residuals of unit variance have ss / (nw - gamma) = 1; the factor corrects the
    // covariance where the level was assumed rather than declared.
    ne_.weighted_ssr_m2 = ss * ne_.position_m * ne_.position_m;
    ne_.weighted_rows = nw;
    const double f2 = fixed_pos_ ? 1.0 : (nw > gamma ? ss / (nw - gamma) : 1.0);
    // The equations are whitened relative to sigma_ref = the position noise: Cov = sigma_ref^2 A^-1.
    const double sref2 = ne_.position_m * ne_.position_m;
    if (!fixed_pos_) {
      ne_.position_m *= std::sqrt(f2);
      ne_.rotation_rad *= std::sqrt(f2);
    }
    ne_.source = fixed_pos_ ? "description" : "data (residual RMS)";
    ne_.scale = scale_;
    r_.covariance = Eigen::MatrixXd::Zero(cs.size(), cs.size());
    r_.parameter_std = ParamVector::Zero(cs.size());
    r_.tool = L().tool(x);
    r_.drift = s_.drift;
    if (blocks_ > 0) {
      r_.drift.centre_m = drift_rows_.centre;
      r_.drift.values.assign(static_cast<std::size_t>(blocks_) + 1, DriftVector::Zero());
      r_.drift.stds.assign(static_cast<std::size_t>(blocks_) + 1, DriftVector::Zero());
      for (int b = 0; b < blocks_; ++b) r_.drift.values[static_cast<std::size_t>(b)] = x.segment<7>(L().drift0 + 7 * b);
    }
    const auto& free = P.free;
    for (Eigen::Index a = 0; a < P.n; ++a) {
      const double sa = std::sqrt(std::max(sref2 * f2 * Cs(a, a), 0.0)) / D[a];
      if (free[a] < L().chain) {
        r_.parameter_std[free[a]] = sa;
        for (Eigen::Index b = 0; b < P.n; ++b) {
          if (free[b] < L().chain) r_.covariance(free[a], free[b]) = sref2 * f2 * Cs(a, b) / (D[a] * D[b]);
        }
      } else if (free[a] >= L().drift0) {
        const int t = static_cast<int>(free[a] - L().drift0);
        r_.drift.stds[static_cast<std::size_t>(t / 7)][t % 7] = sa;
      } else {
        const int t = static_cast<int>(free[a] - L().chain);
        if (t < 3 * static_cast<int>(r_.tool.smr.size())) {
          r_.tool.offset_std_m[static_cast<std::size_t>(t / 3)][t % 3] = sa;
        } else {
          r_.tool.probe_std_rad[t - 3 * static_cast<int>(r_.tool.smr.size())] = sa;
        }
      }
    }
    r_.rows.resize(m_.size());
    for (std::size_t i = 0; i < m_.size(); ++i) {
      RowFit& rf = r_.rows[i];
      raw_residual(M, m_[i], i, rf.residual_m, rf.rotation_residual_rad);
      rf.dof = dof(m_[i]);
      rf.standardized = e_[i] / scale_;
      rf.weight = noise_[i].weight;
    }
    flag_gross_errors(r_.rows, m_);
  }

  const KinematicModel& start_model_;
  const std::vector<Measurement>& m_;
  const ParamMask& mask_;
  const LmOptions& s_;
  std::chrono::steady_clock::time_point t0_;
  FitResult r_;
  NoiseEstimate& ne_ = r_.noise;
  DriftRows drift_rows_;
  int blocks_ = 0;
  const DriftRows* drows_ = nullptr;
  std::optional<Layout> layout_;
  Eigen::VectorXd x0_;
  ParamVector centre_;
  bool has_rot_ = false, fixed_pos_ = false;
  UncertaintyShape shape_;
  std::vector<RowNoise> noise_;
  std::vector<double> e_;
  double scale_ = 1;
  int total_iterations_ = 0;
  std::optional<Problem> problem_;
};

}  // namespace

FitResult fit_parameters(const KinematicModel& start_model, const std::vector<Measurement>& m, const ParamMask& mask,
                         const LmOptions& s) {
  if (s.estimate_noise && s.prior_noise_m > 0) return fit_noise_from_data(start_model, m, mask, s);
  return Estimator(start_model, m, mask, s).run();
}

std::vector<Measurement> design_measurements(const KinematicModel& model, const Tool& tool, const std::vector<JointVector>& q) {
  std::vector<Measurement> m;
  for (const auto& x : q) {
    Measurement y;
    y.q_rad = x;
    y.p_tracker_m = model.position(x);
    y.has_orientation = tool.probe;
    // Where the model puts it (the Jacobian does not depend on the reading, but the orientation's
    // logarithm must stay away from pi).
    if (tool.probe) y.orientation = Eigen::Quaterniond(predicted_orientation(model, tool, x));
    m.push_back(y);
    for (int id : tool.smr) {
      Measurement z = y;
      z.smr = id;
      z.has_orientation = false;
      m.push_back(z);
    }
  }
  return m;
}

Eigen::MatrixXd design_jacobian(const KinematicModel& model, const Tool& tool, const std::vector<Measurement>& m, double sigma_pos_m,
                                double sigma_rot_rad) {
  if (!(sigma_pos_m > 0) || (tool.probe && !(sigma_rot_rad > 0))) throw Error("design_jacobian: the noise levels must be > 0");
  const Layout L(model.structure(), tool);
  const Eigen::VectorXd x = L.start(model.parameters());
  std::vector<RowNoise> noise(m.size());
  for (auto& n : noise) n.rot = tool.probe ? sigma_rot_rad / sigma_pos_m : 1.0;
  for (const auto& y : m) {
    if (y.smr != 0 && tool.index_of(y.smr) < 0) throw Error("design_jacobian: the tool has no reflector " + std::to_string(y.smr));
    if (y.has_orientation && !tool.probe) throw Error("design_jacobian: an orientation row for a tool without a probe");
  }
  std::vector<Eigen::Index> all(static_cast<std::size_t>(L.total));
  for (int i = 0; i < L.total; ++i) all[static_cast<std::size_t>(i)] = i;
  Eigen::VectorXd res;
  Eigen::MatrixXd B;
  equations(L, x, m, nullptr, noise, all, res, &B);
  return B;
}

}  // namespace pa10::calib
