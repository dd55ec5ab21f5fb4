#include "pa10/calib/residual.hpp"
#include "robust.hpp"

#include "pa10/compensator/errors.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <string>

namespace pa10::calib {
namespace {

using io::feature_matrix;

constexpr double kLog2Pi = 1.8378770664093453;
/// The weight of a gross error in the residual model: its noise variance 10^6 times the others'
/// (left out in effect, the kernel matrix stays the same size and well conditioned).
constexpr double kLeftOutWeight = 1e-6;

ResidualInputs choose_inputs(const std::vector<Measurement>& m, bool position, double threshold,
                             const KinematicModel* model) {
  ResidualInputs in;
  in.joints = m.empty() ? 0 : static_cast<int>(m.front().q_rad.size());
  for (int j = 0; j < in.joints; ++j) {
    double mean = 0;
    for (const auto& x : m) mean += x.q_rad[j];
    mean /= static_cast<double>(m.size());
    double var = 0;
    for (const auto& x : m) var += (x.q_rad[j] - mean) * (x.q_rad[j] - mean);
    in.joint_used[j] = std::sqrt(var / static_cast<double>(m.size())) > threshold;
  }
  in.position_used = position && model;
  if (in.position_used) {
    Vector3d c = Vector3d::Zero();
    for (const auto& x : m) c += model->position(x.q_rad);
    in.position_center_m = c / static_cast<double>(m.size());
  }
  return in;
}

/// The inputs of poses Q (rows) scaled by the inverse length scales: z = W f(q).
Eigen::MatrixXd scaled_inputs(const ResidualModel& r, const KinematicModel& model, const Eigen::MatrixXd& Q) {
  return feature_matrix(r.inputs, model, Q) * r.inverse_length.asDiagonal();
}

/// |a_i - b_j|^2 for the rows of A and B.
Eigen::MatrixXd squared_distances(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  Eigen::MatrixXd D = (-2.0 * A * B.transpose()).colwise() + A.rowwise().squaredNorm();
  D.rowwise() += B.rowwise().squaredNorm().transpose();
  return D.cwiseMax(0.0);
}

/// The squared-exponential kernel sf2 exp(-|a_i - b_j|^2 / 2) on scaled inputs.
Eigen::MatrixXd kernel(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double sf2) {
  return sf2 * (-0.5 * squared_distances(A, B).array()).exp().matrix();
}

/// Log marginal likelihood of the three outputs Y under theta = [log w (d), log sf, log sn],
/// and its gradient.
double log_ml(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Y, const Eigen::VectorXd& theta,
              Eigen::VectorXd* grad, const Eigen::VectorXd& inv_w) {
  const Eigen::Index n = F.rows(), d = F.cols();
  const Eigen::VectorXd w = theta.head(d).array().exp();
  const double sf2 = std::exp(2 * theta[d]), sn2 = std::exp(2 * theta[d + 1]);
  const Eigen::MatrixXd Z = F * w.asDiagonal();
  const Eigen::MatrixXd Kf = kernel(Z, Z, sf2);
  Eigen::MatrixXd K = Kf;
  K.diagonal().array() += sn2 * inv_w.array();  // a down-weighted pose: its noise variance / weight
  const Eigen::LLT<Eigen::MatrixXd> llt(K);
  if (llt.info() != Eigen::Success) return -INFINITY;
  const Eigen::MatrixXd A = llt.solve(Y);
  const double logdet = 2.0 * llt.matrixLLT().diagonal().array().log().sum();
  const double L = -0.5 * (Y.array() * A.array()).sum() - 0.5 * static_cast<double>(Y.cols()) * logdet -
                   0.5 * static_cast<double>(n * Y.cols()) * kLog2Pi;
  if (grad) {
    const Eigen::MatrixXd Kinv = llt.solve(Eigen::MatrixXd::Identity(n, n));
    const Eigen::MatrixXd W = A * A.transpose() - static_cast<double>(Y.cols()) * Kinv;
    const Eigen::MatrixXd M = W.cwiseProduct(Kf);
    const Eigen::VectorXd msum = M.rowwise().sum();
    const Eigen::MatrixXd MZ = M * Z;
    grad->resize(d + 2);
    for (Eigen::Index c = 0; c < d; ++c) {
      // dK/dlog w_c = -Kf .* (z_ic - z_jc)^2; sum_ij M_ij (z_i - z_j)^2 = 2 (z^2 . msum - z . M z).
      const double s = 2.0 * (Z.col(c).array().square() * msum.array()).sum() - 2.0 * Z.col(c).dot(MZ.col(c));
      (*grad)[c] = -0.25 * s;
    }
    (*grad)[d] = M.sum();                 // 0.5 tr(W dK/dlog sf), dK/dlog sf = 2 Kf
    (*grad)[d + 1] = sn2 * W.diagonal().dot(inv_w);  // 0.5 tr(W 2 sn^2 diag(1 / w))
  }
  return L;
}

}  // namespace

double coverage_radius(const ResidualModel& r, const KinematicModel& model) {
  // The largest distance of a calibration pose to the nearest support pose other than itself.
  const Eigen::MatrixXd Zs = scaled_inputs(r, model, r.support_q);
  const Eigen::MatrixXd Zd = scaled_inputs(r, model, r.data_q.rows() ? r.data_q : r.support_q);
  double worst = 0;
  for (Eigen::Index i = 0; i < Zd.rows(); ++i) {
    double best = INFINITY;
    for (Eigen::Index k = 0; k < Zs.rows(); ++k) {
      const double d2 = (Zd.row(i) - Zs.row(k)).squaredNorm();
      if (d2 > 0) best = std::min(best, d2);  // itself (distance 0) does not count
    }
    if (std::isfinite(best)) worst = std::max(worst, best);
  }
  return std::sqrt(worst);
}

std::vector<std::size_t> within_gross_error_limit(const KinematicModel& model, const std::vector<Measurement>& all, double factor) {
  std::vector<double> norms;
  for (const auto& x : all) norms.push_back((x.p_tracker_m - model.position(x.q_rad)).norm());
  std::vector<std::size_t> kept;
  if (norms.empty()) return kept;
  const double limit = factor * median_of(norms);
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (norms[i] <= limit) kept.push_back(i);
  }
  return kept;
}

std::vector<Measurement> without_gross_errors(const KinematicModel& model, const std::vector<Measurement>& all, double factor,
                                              int* excluded) {
  std::vector<Measurement> m;
  for (std::size_t i : within_gross_error_limit(model, all, factor)) m.push_back(all[i]);
  if (excluded) *excluded = static_cast<int>(all.size() - m.size());
  return m;
}

namespace {

/// iRPROP- ascent of the log marginal likelihood on the log hyperparameters from theta:
/// sign-based steps, robust to the scale of the gradient, deterministic. Returns the best.
Eigen::VectorXd maximise_log_ml(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Y, Eigen::VectorXd theta, const Eigen::VectorXd& inv_w,
                                int max_iterations, double first_step, int& iterations, double& best_L) {
  const Eigen::Index d = F.cols();
  Eigen::VectorXd g, gprev = Eigen::VectorXd::Zero(d + 2), step = Eigen::VectorXd::Constant(d + 2, first_step);
  Eigen::VectorXd best = theta;
  best_L = log_ml(F, Y, theta, &g, inv_w);
  const double min_log_sn = std::log(1e-6);
  for (iterations = 1; iterations <= max_iterations; ++iterations) {
    for (Eigen::Index c = 0; c < d + 2; ++c) {
      const double prod = g[c] * gprev[c];
      if (prod > 0) {
        step[c] = std::min(step[c] * 1.2, 1.0);
      } else if (prod < 0) {
        step[c] = std::max(step[c] * 0.5, 1e-6);
        g[c] = 0;
      }
      theta[c] += (g[c] > 0 ? 1.0 : g[c] < 0 ? -1.0 : 0.0) * step[c];
      gprev[c] = g[c];
    }
    theta[d + 1] = std::max(theta[d + 1], min_log_sn);
    theta.head(d) = theta.head(d).cwiseMin(std::log(1e3)).cwiseMax(std::log(1e-3));
    Eigen::VectorXd gn;
    const double L = log_ml(F, Y, theta, &gn, inv_w);
    if (!std::isfinite(L)) {  // a step into a singular kernel: back to the best, smaller steps
      theta = best;
      step *= 0.25;
      gprev.setZero();
      log_ml(F, Y, theta, &g, inv_w);
      continue;
    }
    if (L > best_L + 1e-9 * std::abs(best_L)) {
      best_L = L;
      best = theta;
    }
    g = gn;
    if (step.maxCoeff() < 1e-4) break;
  }
  iterations = std::min(iterations, max_iterations);
  return best;
}

/// Leave-one-out residuals of the exact GP (Rasmussen & Williams 5.12): r_i = [K^-1 Y]_i /
/// [K^-1]_ii with predictive variance 1 / [K^-1]_ii per axis; `e` gets |r_i| / sqrt(var_i), the
/// variance with a trusted pose's noise sn^2 in place of its weighted one.
void leave_one_out(const Eigen::MatrixXd& Kf, const Eigen::MatrixXd& Y, double sn2, const Eigen::VectorXd& inv_w, Eigen::MatrixXd& r,
                   Eigen::VectorXd& e) {
  Eigen::MatrixXd K = Kf;
  K.diagonal().array() += sn2 * inv_w.array();
  const Eigen::LLT<Eigen::MatrixXd> llt(K);
  if (llt.info() != Eigen::Success) throw NumericalError("residual model: kernel matrix not positive definite");
  const Eigen::MatrixXd Kinv = llt.solve(Eigen::MatrixXd::Identity(K.rows(), K.cols()));
  const Eigen::MatrixXd A = Kinv * Y;
  r.resize(Y.rows(), 3);
  e.resize(Y.rows());
  for (Eigen::Index i = 0; i < Y.rows(); ++i) {
    r.row(i) = A.row(i) / Kinv(i, i);
    // 1 / [K^-1]_ii is the predictive variance of y_i from the others plus its own noise, which
    // the weight has inflated: standardise with the noise of a trusted pose, else a
    // down-weighted pose would look clean by its own weight.
    const double var = std::max(1.0 / Kinv(i, i) - sn2 * (inv_w[i] - 1.0), sn2);
    e[i] = r.row(i).norm() / std::sqrt(var);
  }
}

}  // namespace

namespace {
/// Every measurement's fate: the fitted ones (`index`) with their leave-one-out residual and
/// weight, the kinematic model's gross errors (and a subset's left-out poses) with weight 0.
void report_rows(const KinematicModel& model, const std::vector<Measurement>& all, const std::vector<std::size_t>& index,
                 const Eigen::MatrixXd& loo, const Eigen::VectorXd& e, double scale, const Eigen::VectorXd& inv_w, std::vector<RowFit>& rows) {
  const Eigen::Index n = static_cast<Eigen::Index>(index.size());
  // Every measurement's fate: the fitted ones with their leave-one-out residual and weight, the
  // kinematic model's gross errors (and a subset's left-out poses) with weight 0.
  rows.assign(all.size(), RowFit{});
  for (std::size_t i = 0; i < all.size(); ++i) {
    RowFit& rf = rows[i];
    rf.residual_m = all[i].p_tracker_m - model.position(all[i].q_rad);
    rf.weight = 0;
    rf.gross = true;
    rf.standardized = INFINITY;
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    RowFit& rf = rows[index[static_cast<std::size_t>(i)]];
    rf.residual_m = loo.row(i).transpose();
    rf.standardized = e[i] / scale;
    rf.weight = 1.0 / inv_w[i];
  }
  flag_gross_errors(rows, all);
}

/// The model's weights alpha at the fitted hyperparameters (scaled inputs Z, per-pose loss
/// weights 1/inv_w): the exact GP (max_support 0: every fitted pose a support pose), or a subset
/// of regressors on max_support inducing poses.
void solve_weights(const Eigen::MatrixXd& Z, const Eigen::MatrixXd& Y, double sf2, double sn2, const Eigen::VectorXd& inv_w, int max_support,
                   ResidualModel& r) {
  const Eigen::Index n = Z.rows(), d = Z.cols();
  const Eigen::VectorXd w = inv_w.cwiseInverse();
  if (max_support == 0) {
    // Exact GP: every fitted pose is a support pose.
    Eigen::MatrixXd K = kernel(Z, Z, sf2);
    K.diagonal().array() += sn2 * inv_w.array();
    const Eigen::LLT<Eigen::MatrixXd> llt(K);
    if (llt.info() != Eigen::Success) throw NumericalError("residual model: kernel matrix not positive definite");
    r.alpha = sf2 * llt.solve(Y);
  } else {
    // Subset of regressors on `max_support` inducing poses chosen by farthest-point sampling in
    // the scaled inputs (they cover the data evenly); every pose still informs the weights (by
    // its loss weight w):
    //   alpha = sf^2 (Kmn W Knm + sn^2 Kmm)^-1 Kmn W Y.
    std::vector<Eigen::Index> chosen;
    Eigen::VectorXd nearest = Eigen::VectorXd::Constant(n, INFINITY);
    Eigen::Index next = 0;
    (Z.rowwise() - Z.colwise().mean()).rowwise().squaredNorm().minCoeff(&next);
    for (int k = 0; k < max_support; ++k) {
      chosen.push_back(next);
      nearest = nearest.cwiseMin((Z.rowwise() - Z.row(next)).rowwise().squaredNorm());
      nearest.maxCoeff(&next);
    }
    Eigen::MatrixXd Zm(max_support, d);
    for (int k = 0; k < max_support; ++k) Zm.row(k) = Z.row(chosen[static_cast<std::size_t>(k)]);
    const Eigen::MatrixXd Kmn = kernel(Zm, Z, sf2);
    const Eigen::MatrixXd KmnW = Kmn * w.asDiagonal();
    Eigen::MatrixXd A = KmnW * Kmn.transpose() + sn2 * kernel(Zm, Zm, sf2);
    A.diagonal().array() += 1e-10 * A.trace() / static_cast<double>(max_support);  // jitter
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(A);
    if (ldlt.info() != Eigen::Success) throw NumericalError("residual model: inducing-point system not solvable");
    r.alpha = sf2 * ldlt.solve(KmnW * Y);
    r.data_q = r.support_q;  // all fitted poses (offline variance, coverage)
    Eigen::MatrixXd sq(max_support, r.inputs.joints);
    for (int k = 0; k < max_support; ++k) sq.row(k) = r.data_q.row(chosen[static_cast<std::size_t>(k)]);
    r.support_q = sq;
  }
}

/// Every fitted pose's residual as the hyperparameter subset leaves it: the subset's own
/// leave-one-out residuals (loo_h, e_h) at their rows, and for the other poses the subset GP's
/// prediction error, standardised by its predictive sigma with a trusted pose's noise.
void held_out_residuals(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Y, const std::vector<Eigen::Index>& hyper,
                        const Eigen::VectorXd& log_w, double sf2, double sn2, const Eigen::MatrixXd& Zh, const Eigen::MatrixXd& Kf,
                        const Eigen::MatrixXd& Yh, const Eigen::VectorXd& inv_wh, const Eigen::MatrixXd& loo_h, const Eigen::VectorXd& e_h,
                        Eigen::MatrixXd& loo, Eigen::VectorXd& e) {
  const Eigen::Index n = F.rows(), h = Zh.rows();
  std::vector<bool> in_h(static_cast<std::size_t>(n), false);
  for (Eigen::Index k = 0; k < h; ++k) {
    const Eigen::Index i = hyper[static_cast<std::size_t>(k)];
    in_h[static_cast<std::size_t>(i)] = true;
    loo.row(i) = loo_h.row(k);
    e[i] = e_h[k];
  }
  if (h == n) return;
  std::vector<Eigen::Index> out;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!in_h[static_cast<std::size_t>(i)]) out.push_back(i);
  }
  Eigen::MatrixXd Zo(static_cast<Eigen::Index>(out.size()), F.cols());
  for (std::size_t k = 0; k < out.size(); ++k) Zo.row(static_cast<Eigen::Index>(k)) = F.row(out[k]);
  Zo = Zo * log_w.array().exp().matrix().asDiagonal();
  Eigen::MatrixXd K = Kf;
  K.diagonal().array() += sn2 * inv_wh.array();
  const Eigen::LLT<Eigen::MatrixXd> llt(K);
  if (llt.info() != Eigen::Success) throw NumericalError("residual model: kernel matrix not positive definite");
  const Eigen::MatrixXd Koh = kernel(Zo, Zh, sf2);
  const Eigen::MatrixXd mean = Koh * llt.solve(Yh);
  const Eigen::MatrixXd V = llt.matrixL().solve(Koh.transpose());
  for (std::size_t k = 0; k < out.size(); ++k) {
    const Eigen::Index i = out[k];
    loo.row(i) = Y.row(i) - mean.row(static_cast<Eigen::Index>(k));
    const double var = std::max(sf2 - V.col(static_cast<Eigen::Index>(k)).squaredNorm(), 0.0) + sn2;
    e[i] = loo.row(i).norm() / std::sqrt(var);
  }
}

}  // namespace

ResidualModel fit_residual(const KinematicModel& model, const std::vector<Measurement>& all,
                           const ResidualOptions& s, std::vector<RowFit>* rows_out) {
  if (all.size() < 10) throw Error("residual model: needs at least 10 measurements, got " + std::to_string(all.size()));
  ResidualModel r;
  // The poses fitted: all but the gross errors of the kinematic model (`outlier_factor` x the
  // median error), and beyond kMaxFitted an evenly spaced subset (the offline predictor's
  // variance is O(n^3) once); `index` maps them back to `all`.
  std::vector<std::size_t> index = within_gross_error_limit(model, all, s.outlier_factor);
  r.excluded = static_cast<int>(all.size() - index.size());
  constexpr std::size_t kMaxFitted = 1500;
  constexpr Eigen::Index kHyperPoses = 500;
  if (index.size() > kMaxFitted) {
    std::vector<std::size_t> sub;
    const double step = static_cast<double>(index.size()) / static_cast<double>(kMaxFitted);
    for (std::size_t i = 0; i < kMaxFitted; ++i) sub.push_back(index[static_cast<std::size_t>(static_cast<double>(i) * step)]);
    r.excluded += static_cast<int>(index.size() - sub.size());
    index = std::move(sub);
  }
  std::vector<Measurement> m;
  for (std::size_t i : index) m.push_back(all[i]);
  const int max_support = std::min(s.max_support, kResidualMaxSupport);
  if (max_support < 1) throw Error("residual model: max_support must be >= 1");
  r.inputs = choose_inputs(m, s.position_input, s.varying_threshold_rad, &model);
  const bool temporal = !s.time_column.empty();
  // The inputs: f(q), and the time where the model is temporal (its own length scale, last).
  const Eigen::Index n = static_cast<Eigen::Index>(m.size()), dq = r.inputs.count(), d = dq + (temporal ? 1 : 0);
  if (dq == 0) throw Error("residual model: no joint varies in the measurements");
  r.support_q.resize(n, r.inputs.joints);
  Eigen::MatrixXd Y(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    r.support_q.row(i) = m[i].q_rad.transpose();
    Y.row(i) = (m[i].p_tracker_m - model.position(m[i].q_rad)).transpose();
  }
  Eigen::MatrixXd F = feature_matrix(r.inputs, model, r.support_q);
  double span = 1;
  if (temporal) {
    r.time_column = s.time_column;
    const std::vector<double> t = io::times_of(m, s.time_column);
    r.support_t = Eigen::Map<const Eigen::VectorXd>(t.data(), n);
    span = std::max(r.support_t.maxCoeff() - r.support_t.minCoeff(), 1e-9);
    F.conservativeResize(n, d);
    F.col(dq) = r.support_t / span;  // the campaign's fraction: the length scale's bounds hold in any unit
  }
  const double rms = std::sqrt(Y.squaredNorm() / static_cast<double>(Y.size()));
  Eigen::VectorXd theta(d + 2);
  for (Eigen::Index c = 0; c < dq; ++c) {
    const bool pos = r.inputs.position_used && c >= dq - 3;
    theta[c] = -std::log(pos ? s.initial_length_position_m : s.initial_length_joint);
  }
  if (temporal) theta[dq] = -std::log(s.initial_length_time_fraction);
  const bool warm = s.start && s.start->has_mean() && s.start->inverse_length.size() == dq;
  if (warm) theta.head(dq) = s.start->inverse_length.array().log();
  theta[d] = std::log(std::max(warm ? s.start->signal_std_m : rms, 1e-9));
  theta[d + 1] = std::log(std::max(warm ? s.start->noise_std_m : 0.3 * rms, 1e-9));
  // The hyperparameters from at most kHyperPoses of the fitted poses (evenly spaced in the
  // measurement order; each marginal-likelihood iteration is O(h^3)); the others are held out
  // of that fit, their loss weights from the residual its GP leaves them, and every fitted pose
  // informs the weights (solve_weights: the subset of regressors is O(n m^2)).
  std::vector<Eigen::Index> hyper;
  const Eigen::Index h = std::min<Eigen::Index>(n, kHyperPoses);
  for (Eigen::Index k = 0; k < h; ++k) hyper.push_back(k * n / h);
  Eigen::MatrixXd Fh(h, d), Yh(h, 3);
  std::vector<Measurement> mh;
  for (Eigen::Index k = 0; k < h; ++k) {
    Fh.row(k) = F.row(hyper[static_cast<std::size_t>(k)]);
    Yh.row(k) = Y.row(hyper[static_cast<std::size_t>(k)]);
    mh.push_back(m[static_cast<std::size_t>(hyper[static_cast<std::size_t>(k)])]);
  }
  Eigen::VectorXd inv_w = Eigen::VectorXd::Ones(n), inv_wh = Eigen::VectorXd::Ones(h);
  double best_L = 0;
  Eigen::VectorXd best = maximise_log_ml(Fh, Yh, theta, inv_wh, s.max_iterations, 0.1, r.iterations, best_L);

  // The robust loss on the model's own leave-one-out residuals (the held-out poses: the
  // hyperparameter subset's GP's residual): a pose its neighbours do not predict gets its noise
  // variance divided by the loss's weight (iteratively reweighted at the fitted
  // hyperparameters, which are then refitted once with the weights).
  Eigen::MatrixXd loo(n, 3);
  Eigen::VectorXd e(n);
  double scale = 1;
  auto reweight = [&](const Eigen::VectorXd& th) {
    const Eigen::MatrixXd Zh = Fh * th.head(d).array().exp().matrix().asDiagonal();
    const double sf2 = std::exp(2 * th[d]), sn2 = std::exp(2 * th[d + 1]);
    const Eigen::MatrixXd Kf = kernel(Zh, Zh, sf2);
    Eigen::MatrixXd loo_h;
    Eigen::VectorXd e_h;
    for (int round = 0; round < 30; ++round) {
      leave_one_out(Kf, Yh, sn2, inv_wh, loo_h, e_h);
      held_out_residuals(F, Y, hyper, th.head(d), sf2, sn2, Zh, Kf, Yh, inv_wh, loo_h, e_h, loo, e);
      scale = std::max(median_of(std::vector<double>(e.data(), e.data() + e.size())) / chi_median(3), 1e-12);
      if (s.loss == Loss::kSquared) return;
      double change = 0;
      const double k = loss_threshold(3);
      // The gross errors (flag_gross_errors on the leave-one-out residuals) are left out: a
      // Gaussian process interpolates, and even a down-weighted 10 mm reading bends it around
      // itself. The others get the loss's weight.
      std::vector<RowFit> fr(static_cast<std::size_t>(n));
      for (Eigen::Index i = 0; i < n; ++i) {
        fr[static_cast<std::size_t>(i)].residual_m = loo.row(i).transpose();
        fr[static_cast<std::size_t>(i)].standardized = e[i] / scale;
      }
      flag_gross_errors(fr, m);
      for (Eigen::Index i = 0; i < n; ++i) {
        const double u = e[i] / scale;
        double w = s.loss == Loss::kHuber ? (u <= k ? 1.0 : k / u) : 1.0 / (1.0 + (u / k) * (u / k));
        if (fr[static_cast<std::size_t>(i)].gross) w = kLeftOutWeight;
        change = std::max(change, std::abs(1.0 / inv_w[i] - w));
        inv_w[i] = 1.0 / w;
      }
      for (Eigen::Index k2 = 0; k2 < h; ++k2) inv_wh[k2] = inv_w[hyper[static_cast<std::size_t>(k2)]];
      if (change < 1e-4) return;
    }
  };
  reweight(best);
  if (s.loss != Loss::kSquared && (inv_wh.array() > 1.0).any()) {
    int more = 0;
    best = maximise_log_ml(Fh, Yh, best, inv_wh, s.max_iterations / 3, 0.02, more, best_L);
    r.iterations += more;
    reweight(best);
  }
  if (rows_out) report_rows(model, all, index, loo, e, scale, inv_w, *rows_out);
  r.inverse_length = best.head(dq).array().exp();
  if (temporal) r.time_inverse_length = std::exp(best[dq]) / span;
  r.signal_std_m = std::exp(best[d]);
  r.noise_std_m = std::exp(best[d + 1]);
  r.log_marginal_likelihood = best_L;
  const Eigen::MatrixXd Z = F * best.head(d).array().exp().matrix().asDiagonal();
  const double sf2 = r.signal_std_m * r.signal_std_m, sn2 = r.noise_std_m * r.noise_std_m;
  solve_weights(Z, Y, sf2, sn2, inv_w, n <= max_support || temporal ? 0 : max_support, r);
  r.coverage_radius = coverage_radius(r, model);
  return r;
}

Vector3d temporal_residual(const ResidualModel& r, const KinematicModel& model, const JointVector& q, double t) {
  if (!r.temporal() || !r.has_mean()) throw Error("temporal_residual: not a residual model over joints and time");
  const Eigen::MatrixXd Q = q.transpose();
  const Eigen::RowVectorXd z = (feature_matrix(r.inputs, model, Q) * r.inverse_length.asDiagonal()).row(0);
  const Eigen::MatrixXd Zs = feature_matrix(r.inputs, model, r.support_q) * r.inverse_length.asDiagonal();
  Vector3d out = Vector3d::Zero();
  for (Eigen::Index i = 0; i < Zs.rows(); ++i) {
    const double dt = (t - r.support_t[i]) * r.time_inverse_length;
    out += std::exp(-0.5 * ((Zs.row(i) - z).squaredNorm() + dt * dt)) * r.alpha.row(i).transpose();
  }
  return out;
}

ResidualModel data_region(const std::vector<Measurement>& all, double length, double threshold) {
  ResidualModel r;
  std::vector<Measurement> m = all;
  if (m.size() > static_cast<std::size_t>(kResidualMaxSupport)) {
    r.data_q.resize(static_cast<Eigen::Index>(m.size()), static_cast<Eigen::Index>(m.front().q_rad.size()));
    for (std::size_t i = 0; i < m.size(); ++i) r.data_q.row(static_cast<Eigen::Index>(i)) = m[i].q_rad.transpose();
  }
  if (m.size() > static_cast<std::size_t>(kResidualMaxSupport)) {
    std::vector<Measurement> sub;
    const double step = static_cast<double>(m.size()) / kResidualMaxSupport;
    for (int i = 0; i < kResidualMaxSupport; ++i) sub.push_back(m[static_cast<std::size_t>(i * step)]);
    m = std::move(sub);
  }
  if (m.empty()) return r;
  r.inputs = choose_inputs(m, false, threshold, nullptr);
  r.inverse_length = Eigen::VectorXd::Constant(r.inputs.count(), 1.0 / length);
  r.support_q.resize(static_cast<Eigen::Index>(m.size()), r.inputs.joints);
  for (std::size_t i = 0; i < m.size(); ++i) r.support_q.row(static_cast<Eigen::Index>(i)) = m[i].q_rad.transpose();
  if (r.inputs.count() == 0) {
    r.support_q.resize(0, r.inputs.joints);
    return r;
  }
  r.coverage_radius = coverage_radius(r, KinematicModel());  // joint inputs only: the model is not read
  return r;
}

ResidualPredictor::ResidualPredictor(const ResidualModel& r, const KinematicModel& model)
    : r_(r), model_(model), field_(make_residual_field(r, model)) {
  if (!r.has_mean()) return;
  const double sf2 = r.signal_std_m * r.signal_std_m, sn2 = r.noise_std_m * r.noise_std_m;
  Z_ = scaled_inputs(r, model, r.support_q);
  const Eigen::MatrixXd Kmm = kernel(Z_, Z_, sf2);
  if (r.data_q.rows() == 0) {  // exact GP: var = sf^2 - k^T (K + sn^2 I)^-1 k
    Eigen::MatrixXd K = Kmm;
    K.diagonal().array() += sn2;
    llt_.compute(K);
    return;
  }
  // Subset of regressors (DTC variance): var = sf^2 - k^T Kmm^-1 k + sn^2 k^T (sn^2 Kmm + Kmn Knm)^-1 k.
  const Eigen::MatrixXd Kmn = kernel(Z_, scaled_inputs(r, model, r.data_q), sf2);
  Eigen::MatrixXd Kj = Kmm;
  Kj.diagonal().array() += 1e-8 * sf2;
  llt_.compute(Kj);
  Eigen::MatrixXd A = sn2 * Kmm + Kmn * Kmn.transpose();
  A.diagonal().array() += 1e-10 * A.trace() / static_cast<double>(A.rows());
  sor_.compute(A);
  sor_ready_ = true;
}

ResidualPredictor::Result ResidualPredictor::operator()(const JointVector& q) const {
  Result out;
  const Vector3d x = model_.position(q);
  out.residual_m = field_.evaluate(q, x, &out.distance);
  out.covered = field_.covers(out.distance);
  if (r_.has_mean()) {
    Eigen::VectorXd f(r_.inputs.count());
    r_.inputs.features(q, x, f);
    const Eigen::MatrixXd z = f.cwiseProduct(r_.inverse_length).transpose();
    const Eigen::VectorXd k = kernel(Z_, z, r_.signal_std_m * r_.signal_std_m);
    double var = r_.signal_std_m * r_.signal_std_m - k.dot(llt_.solve(k));
    if (sor_ready_) var += r_.noise_std_m * r_.noise_std_m * k.dot(sor_.solve(k));
    out.sigma_m = std::sqrt(std::max(var, 0.0));
  }
  return out;
}

std::vector<double> predicted_sigma_m(const Calibration& c, const std::vector<JointVector>& qs) {
  const KinematicModel model = c.model();
  std::vector<double> out;
  if (c.residual) {
    const auto pred = std::make_unique<ResidualPredictor>(*c.residual, model);
    for (const auto& q : qs) out.push_back((*pred)(q).sigma_m);
    return out;
  }
  for (const auto& q : qs) {
    if (c.parameter_covariance.rows() != model.structure().size()) {
      out.push_back(0.0);
      continue;
    }
    Vector3d p;
    ParamJacobian J;
    model.parameter_jacobian(q, p, J);
    const double tr = (J * c.parameter_covariance * J.transpose()).trace();
    out.push_back(std::sqrt(std::max(tr, 0.0) / 3.0));
  }
  return out;
}

}  // namespace pa10::calib
