#include "pa10/calib/network.hpp"

#include "pa10/compensator/errors.hpp"

#include <Eigen/SVD>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>

namespace pa10::calib {

namespace {

struct Net {
  Eigen::MatrixXd W1, W2;
  Eigen::VectorXd b1, b2;
};

/// The weight of the null-space pin relative to a tip error of the same joint-space size (see Data::P).
constexpr double kNullWeight = 0.01;

/// Normalised training data: samples as columns.
struct Data {
  Eigen::MatrixXd X;               ///< In x N
  Eigen::MatrixXd Y;               ///< 7 x N, joint loss
  std::vector<JointJacobian> J;      ///< tip loss: J_i diag(out_scale)
  Eigen::MatrixXd E;               ///< 3 x N, tip loss: e_i - J_i out_mean [m]
  double tip_norm = 1.0;           ///< tip loss divided by this (mean |e|^2 per axis)
  /// Tip loss: per sample the projector on the null space of J_i (the corrections that do not
  /// move the tip) and its weight |J_i|_F^2 / 3 (a null-space correction costs what a tip error
  /// of the same size in joint space would). Training only.
  std::vector<Eigen::MatrixXd> P;
  std::vector<double> null_weight;
  bool tip = false;
  Eigen::Index n() const { return X.cols(); }
};

/// Data loss (mean squared error, normalised) plus lambda |W|^2; gradient of the sum. Returns
/// the data loss only (what validation compares).
double loss_and_grad(const Net& n, const Data& d, double lambda, Net* g) {
  const Eigen::Index N = d.n();
  const Eigen::MatrixXd A = ((n.W1 * d.X).colwise() + n.b1).array().tanh().matrix();
  const Eigen::MatrixXd out = (n.W2 * A).colwise() + n.b2;
  double loss = 0;
  Eigen::MatrixXd dOut;
  if (d.tip) {
    const double k = 1.0 / (static_cast<double>(N * 3) * d.tip_norm);
    dOut.resize(out.rows(), N);
    for (Eigen::Index i = 0; i < N; ++i) {
      const auto u = static_cast<std::size_t>(i);
      const Vector3d r = d.J[u] * out.col(i) - d.E.col(i);
      loss += r.squaredNorm();
      if (g) {
        dOut.col(i) = 2.0 * k * (d.J[u].transpose() * r);
        // The tip loss leaves the null space free (a 6- or 7-joint arm, a 3-D tip): the part of
        // the correction there moves no tip, only spends the compensator's bound. Pinned to the
        // minimum-norm correction (0 there) while training.
        if (!d.P.empty()) {
          const Eigen::VectorXd z = d.P[u] * out.col(i);
          loss += d.null_weight[u] * z.squaredNorm();
          dOut.col(i) += 2.0 * k * d.null_weight[u] * (d.P[u] * z);
        }
      }
    }
    loss *= k;
  } else {
    const Eigen::MatrixXd E = out - d.Y;
    loss = E.squaredNorm() / static_cast<double>(N * d.Y.rows());
    if (g) dOut = E * (2.0 / static_cast<double>(N * d.Y.rows()));
  }
  if (g) {
    g->W2 = dOut * A.transpose() + 2.0 * lambda * n.W2;
    g->b2 = dOut.rowwise().sum();
    const Eigen::MatrixXd dA = (n.W2.transpose() * dOut).array() * (1.0 - A.array().square());
    g->W1 = dA * d.X.transpose() + 2.0 * lambda * n.W1;
    g->b1 = dA.rowwise().sum();
  }
  return loss;
}

/// iRPROP+ update of one parameter block.
template <class M>
void rprop(M& wm, M& gm, M& gprevm, M& deltam, M& dwm, bool error_increased, const TrainOptions& s) {
  double* w = wm.data();
  const double* g = gm.data();
  double* gprev = gprevm.data();
  double* delta = deltam.data();
  double* dw = dwm.data();
  for (Eigen::Index i = 0; i < wm.size(); ++i) {
    const double prod = g[i] * gprev[i];
    if (prod > 0) {
      delta[i] = std::min(delta[i] * s.eta_plus, s.delta_max);
      dw[i] = -(g[i] > 0 ? 1.0 : -1.0) * delta[i];
      w[i] += dw[i];
      gprev[i] = g[i];
    } else if (prod < 0) {
      delta[i] = std::max(delta[i] * s.eta_minus, s.delta_min);
      if (error_increased) w[i] -= dw[i];
      dw[i] = 0;
      gprev[i] = 0;
    } else {
      dw[i] = g[i] == 0 ? 0.0 : -(g[i] > 0 ? 1.0 : -1.0) * delta[i];
      w[i] += dw[i];
      gprev[i] = g[i];
    }
  }
}

struct RunResult {
  Net net;
  int epochs = 0, best_epoch = 0;
  double best_val = INFINITY;
};

/// Train from `init`: with a validation set, early stopping (best network kept); without, exactly
/// `epochs` epochs (the refit on all samples).
RunResult run(const Net& init, const Data& train, const Data* val, double lambda, int epochs, const TrainOptions& s) {
  RunResult r;
  Net n = init, g, gprev, delta, dw;
  auto like = [&](Net& x, double v) {
    x.W1 = Eigen::MatrixXd::Constant(n.W1.rows(), n.W1.cols(), v);
    x.W2 = Eigen::MatrixXd::Constant(n.W2.rows(), n.W2.cols(), v);
    x.b1 = Eigen::VectorXd::Constant(n.b1.size(), v);
    x.b2 = Eigen::VectorXd::Constant(n.b2.size(), v);
  };
  like(gprev, 0);
  like(delta, s.delta0);
  like(dw, 0);
  r.net = n;
  if (val) r.best_val = loss_and_grad(n, *val, 0.0, nullptr);
  double prev_loss = INFINITY;
  int since_best = 0;
  for (r.epochs = 1; r.epochs <= epochs; ++r.epochs) {
    const double data_loss = loss_and_grad(n, train, lambda, &g);
    const double loss = data_loss + lambda * (n.W1.squaredNorm() + n.W2.squaredNorm());
    const bool increased = loss > prev_loss;
    prev_loss = loss;
    rprop(n.W1, g.W1, gprev.W1, delta.W1, dw.W1, increased, s);
    rprop(n.W2, g.W2, gprev.W2, delta.W2, dw.W2, increased, s);
    rprop(n.b1, g.b1, gprev.b1, delta.b1, dw.b1, increased, s);
    rprop(n.b2, g.b2, gprev.b2, delta.b2, dw.b2, increased, s);
    if (!val) continue;
    const double v = loss_and_grad(n, *val, 0.0, nullptr);
    if (v < r.best_val) {
      r.best_val = v;
      r.net = n;
      r.best_epoch = r.epochs;
      since_best = 0;
    } else if (++since_best >= s.patience) {
      break;
    }
  }
  r.epochs = std::min(r.epochs, epochs);
  if (!val) {
    r.net = n;
    r.best_epoch = r.epochs;
  }
  return r;
}

Data subset(const Data& d, const std::vector<int>& idx) {
  Data o;
  o.tip = d.tip;
  o.tip_norm = d.tip_norm;
  const Eigen::Index n = static_cast<Eigen::Index>(idx.size());
  o.X.resize(d.X.rows(), n);
  if (d.tip) {
    o.E.resize(3, n);
  } else {
    o.Y.resize(d.Y.rows(), n);
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    o.X.col(i) = d.X.col(idx[i]);
    if (d.tip) {
      o.E.col(i) = d.E.col(idx[i]);
      o.J.push_back(d.J[static_cast<std::size_t>(idx[i])]);
      if (!d.P.empty()) {
        o.P.push_back(d.P[static_cast<std::size_t>(idx[i])]);
        o.null_weight.push_back(d.null_weight[static_cast<std::size_t>(idx[i])]);
      }
    } else {
      o.Y.col(i) = d.Y.col(idx[i]);
    }
  }
  return o;
}

/// The whole training: normalisation, split, weight decay chosen on the validation split,
/// refit on all samples.
TrainResult train(const Eigen::MatrixXd& Xin, const Eigen::MatrixXd& Yin, const TipTargets* tip, const std::string& kind,
                  const TrainOptions& s) {
  const auto t0 = std::chrono::steady_clock::now();
  if (Xin.rows() != Yin.rows() || Xin.rows() < 5) {
    throw NumericalError("network training needs >= 5 samples with one target row each");
  }
  if (tip && (tip->E.rows() != Xin.rows() || tip->J.size() != static_cast<std::size_t>(Xin.rows()))) {
    throw NumericalError("network training: one Jacobian and one tip error per sample needed");
  }
  if (s.weight_decays.empty()) throw NumericalError("network training: no weight decay candidate");
  const Eigen::Index N = Xin.rows(), In = Xin.cols(), Out = Yin.cols();
  TrainResult r;
  NetworkWeights& nw = r.weights;
  nw.input = kind;
  nw.in_mean = Xin.colwise().mean().transpose();
  nw.in_scale.resize(In);
  std::vector<bool> dropped(static_cast<std::size_t>(In), false);
  for (Eigen::Index c = 0; c < In; ++c) {
    const double sd = std::sqrt((Xin.col(c).array() - nw.in_mean[c]).square().mean());
    // An input that does not vary carries no information: dropped (weights zero), not scaled up.
    dropped[static_cast<std::size_t>(c)] = !(sd > s.constant_input);
    if (dropped[static_cast<std::size_t>(c)]) r.dropped_inputs.push_back(static_cast<int>(c));
    nw.in_scale[c] = dropped[static_cast<std::size_t>(c)] ? 1.0 : sd;
  }
  nw.out_mean = tip ? Eigen::VectorXd::Zero(Out) : Eigen::VectorXd(Yin.colwise().mean().transpose());
  nw.out_scale.resize(Out);
  if (tip) {
    // One scale for every joint: the loss, not the scaling, weighs the joints.
    const double rms = std::sqrt(Yin.squaredNorm() / static_cast<double>(Yin.size()));
    nw.out_scale.setConstant(rms > 1e-12 ? rms : 1.0);
  } else {
    for (Eigen::Index c = 0; c < Out; ++c) {
      const double sd = std::sqrt((Yin.col(c).array() - nw.out_mean[c]).square().mean());
      nw.out_scale[c] = sd > 1e-12 ? sd : 1.0;
    }
  }
  Data all;
  all.X = ((Xin.rowwise() - nw.in_mean.transpose()).array().rowwise() / nw.in_scale.transpose().array()).matrix().transpose();
  for (Eigen::Index c = 0; c < In; ++c) {
    if (dropped[static_cast<std::size_t>(c)]) all.X.row(c).setZero();
  }
  if (tip) {
    all.tip = true;
    all.E = tip->E.transpose();
    all.J.reserve(static_cast<std::size_t>(N));
    for (Eigen::Index i = 0; i < N; ++i) {
      const JointJacobian& J = tip->J[static_cast<std::size_t>(i)];
      all.J.push_back(J * nw.out_scale.asDiagonal());
      all.E.col(i) -= J * nw.out_mean;
      // The null-space projector of the scaled Jacobian: I - J+ J (J+ from its SVD, rank <= 3).
      const Eigen::MatrixXd Js = all.J.back();
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Js, Eigen::ComputeFullV);
      const Eigen::VectorXd& sv = svd.singularValues();
      Eigen::MatrixXd P = Eigen::MatrixXd::Identity(Js.cols(), Js.cols());
      for (Eigen::Index c = 0; c < sv.size(); ++c) {
        if (sv[c] > 1e-9 * sv[0]) P -= svd.matrixV().col(c) * svd.matrixV().col(c).transpose();
      }
      all.P.push_back(P);
      all.null_weight.push_back(kNullWeight * Js.squaredNorm() / 3.0);
    }
    all.tip_norm = std::max(all.E.squaredNorm() / static_cast<double>(all.E.size()), 1e-30);
  } else {
    all.Y = ((Yin.rowwise() - nw.out_mean.transpose()).array().rowwise() / nw.out_scale.transpose().array()).matrix().transpose();
  }
  // Seeded split.
  std::mt19937_64 rng(s.seed);
  std::vector<int> idx(static_cast<std::size_t>(N));
  std::iota(idx.begin(), idx.end(), 0);
  Eigen::Index nval = 0;
  if (s.groups.empty()) {
    std::shuffle(idx.begin(), idx.end(), rng);
    nval = std::max<Eigen::Index>(1, static_cast<Eigen::Index>(std::lround(s.validation_fraction * static_cast<double>(N))));
  } else {
    // The poses shuffled, the last of them (their every sample) the validation split.
    if (static_cast<Eigen::Index>(s.groups.size()) != N) throw Error("train_network: one group per sample");
    const int G = *std::max_element(s.groups.begin(), s.groups.end()) + 1;
    std::vector<int> order(static_cast<std::size_t>(G)), rank(static_cast<std::size_t>(G));
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    for (int g = 0; g < G; ++g) rank[static_cast<std::size_t>(order[static_cast<std::size_t>(g)])] = g;
    const auto group_rank = [&](int i) { return rank[static_cast<std::size_t>(s.groups[static_cast<std::size_t>(i)])]; };
    std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) { return group_rank(a) < group_rank(b); });
    const int gval = std::max(1, static_cast<int>(std::lround(s.validation_fraction * G)));
    nval = std::count_if(idx.begin(), idx.end(), [&](int i) { return group_rank(i) >= G - gval; });
  }
  const Eigen::Index ntr = N - nval;
  const Data tr = subset(all, std::vector<int>(idx.begin(), idx.begin() + ntr));
  const Data va = subset(all, std::vector<int>(idx.begin() + ntr, idx.end()));
  r.n_train = static_cast<std::size_t>(ntr);
  r.n_validation = static_cast<std::size_t>(nval);
  // Xavier-uniform hidden layer, output layer zero: the network starts as "no correction" (the
  // model alone) and grows only what the data support. One initialisation, shared by every
  // weight-decay candidate and the refit. (On Motoman right, joint input, seeds 1-5: 1.11-1.17 mm
  // CV mean, where a Xavier output layer gave 1.10-1.25.)
  Net init;
  const int H = s.hidden;
  auto fill = [&](Eigen::MatrixXd& M, Eigen::Index rows, Eigen::Index cols) {
    const double lim = std::sqrt(6.0 / static_cast<double>(rows + cols));
    std::uniform_real_distribution<double> u(-lim, lim);
    M.resize(rows, cols);
    for (Eigen::Index i = 0; i < M.size(); ++i) M(i) = u(rng);
  };
  fill(init.W1, H, In);
  init.W2 = Eigen::MatrixXd::Zero(Out, H);
  for (Eigen::Index c = 0; c < In; ++c) {
    if (dropped[static_cast<std::size_t>(c)]) init.W1.col(c).setZero();
  }
  init.b1 = Eigen::VectorXd::Zero(H);
  init.b2 = Eigen::VectorXd::Zero(Out);
  RunResult best;
  for (double lambda : s.weight_decays) {
    RunResult cand = run(init, tr, &va, lambda, s.max_epochs, s);
    if (cand.best_val < best.best_val) {
      best = std::move(cand);
      r.weight_decay = lambda;
    }
  }
  r.epochs = best.epochs;
  r.best_epoch = best.best_epoch;
  Net final_net = best.net;
  if (s.refit_on_all && best.best_epoch > 0) final_net = run(init, all, nullptr, r.weight_decay, best.best_epoch, s).net;
  for (Eigen::Index c = 0; c < In; ++c) {
    if (dropped[static_cast<std::size_t>(c)]) final_net.W1.col(c).setZero();
  }
  nw.W1 = final_net.W1;
  nw.b1 = final_net.b1;
  nw.W2 = final_net.W2;
  nw.b2 = final_net.b2;
  // RMSE in output units (joint loss: rad per joint) or tip units (m per axis).
  auto rmse = [&](const Net& n, const Data& d) {
    const double l = loss_and_grad(n, d, 0.0, nullptr);
    if (d.tip) return std::sqrt(l * d.tip_norm);
    const Eigen::MatrixXd A = ((n.W1 * d.X).colwise() + n.b1).array().tanh().matrix();
    const Eigen::MatrixXd E = ((n.W2 * A).colwise() + n.b2 - d.Y).array().colwise() * nw.out_scale.array();
    return std::sqrt(E.squaredNorm() / static_cast<double>(E.size()));
  };
  r.train_rmse = rmse(final_net, all);
  r.validation_rmse = rmse(best.net, va);  // the early-stopped network on the held-out split
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace

TrainResult train_network(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, const std::string& kind,
                          const TrainOptions& s) {
  return train(X, Y, nullptr, kind, s);
}

TrainResult train_network_tip(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, const TipTargets& tip,
                              const std::string& kind, const TrainOptions& s) {
  return train(X, Y, &tip, kind, s);
}

}  // namespace pa10::calib
