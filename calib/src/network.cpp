#include "pa10/calib/network.hpp"

#include "pa10/compensator/errors.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>

namespace pa10::calib {

Eigen::VectorXd NetworkWeights::evaluate(const Eigen::VectorXd& x) const {
  const Eigen::VectorXd xn = (x - in_mean).cwiseQuotient(in_scale);
  const Eigen::VectorXd h = (W1 * xn + b1).array().tanh().matrix();
  return out_mean + out_scale.cwiseProduct(W2 * h + b2);
}

namespace {

struct Net {
  Eigen::MatrixXd W1, W2;
  Eigen::VectorXd b1, b2;
};

/// Mean squared error over samples (columns) and its gradient.
double loss_and_grad(const Net& n, const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, Net* g) {
  const Eigen::Index N = X.cols();
  const Eigen::MatrixXd A = ((n.W1 * X).colwise() + n.b1).array().tanh().matrix();
  const Eigen::MatrixXd out = (n.W2 * A).colwise() + n.b2;
  const Eigen::MatrixXd E = out - Y;
  const double loss = E.squaredNorm() / static_cast<double>(N * Y.rows());
  if (g) {
    const Eigen::MatrixXd dOut = E * (2.0 / static_cast<double>(N * Y.rows()));
    g->W2 = dOut * A.transpose();
    g->b2 = dOut.rowwise().sum();
    const Eigen::MatrixXd dA = (n.W2.transpose() * dOut).array() * (1.0 - A.array().square());
    g->W1 = dA * X.transpose();
    g->b1 = dA.rowwise().sum();
  }
  return loss;
}

/// iRPROP+ update of one parameter block.
template <class M>
void rprop(M& wm, M& gm, M& gprevm, M& deltam, M& dwm, bool error_increased, const TrainSettings& s) {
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

}  // namespace

TrainResult train_network(const Eigen::MatrixXd& Xin, const Eigen::MatrixXd& Yin, const std::string& kind,
                          const TrainSettings& s) {
  const auto t0 = std::chrono::steady_clock::now();
  if (Xin.rows() != Yin.rows() || Xin.rows() < 5) {
    throw NumericalError("network training needs >= 5 samples with one target row each");
  }
  const Eigen::Index N = Xin.rows(), In = Xin.cols(), Out = Yin.cols();
  TrainResult r;
  NetworkWeights& nw = r.weights;
  nw.input = kind;
  nw.in_mean = Xin.colwise().mean().transpose();
  nw.out_mean = Yin.colwise().mean().transpose();
  nw.in_scale.resize(In);
  nw.out_scale.resize(Out);
  for (Eigen::Index c = 0; c < In; ++c) {
    const double sd = std::sqrt((Xin.col(c).array() - nw.in_mean[c]).square().mean());
    nw.in_scale[c] = sd > 1e-12 ? sd : 1.0;  // a constant input (e.g. a fixed axis) stays unscaled
  }
  for (Eigen::Index c = 0; c < Out; ++c) {
    const double sd = std::sqrt((Yin.col(c).array() - nw.out_mean[c]).square().mean());
    nw.out_scale[c] = sd > 1e-12 ? sd : 1.0;
  }
  // Normalised data, samples as columns.
  const Eigen::MatrixXd Xn = ((Xin.rowwise() - nw.in_mean.transpose()).array().rowwise() / nw.in_scale.transpose().array()).matrix().transpose();
  const Eigen::MatrixXd Yn = ((Yin.rowwise() - nw.out_mean.transpose()).array().rowwise() / nw.out_scale.transpose().array()).matrix().transpose();
  // Seeded split.
  std::mt19937_64 rng(s.seed);
  std::vector<int> idx(N);
  std::iota(idx.begin(), idx.end(), 0);
  std::shuffle(idx.begin(), idx.end(), rng);
  const Eigen::Index nval = std::max<Eigen::Index>(1, static_cast<Eigen::Index>(std::lround(s.validation_fraction * static_cast<double>(N))));
  const Eigen::Index ntr = N - nval;
  Eigen::MatrixXd Xt(In, ntr), Yt(Out, ntr), Xv(In, nval), Yv(Out, nval);
  for (Eigen::Index i = 0; i < ntr; ++i) {
    Xt.col(i) = Xn.col(idx[i]);
    Yt.col(i) = Yn.col(idx[i]);
  }
  for (Eigen::Index i = 0; i < nval; ++i) {
    Xv.col(i) = Xn.col(idx[ntr + i]);
    Yv.col(i) = Yn.col(idx[ntr + i]);
  }
  r.n_train = static_cast<std::size_t>(ntr);
  r.n_validation = static_cast<std::size_t>(nval);
  // Xavier-uniform initialisation.
  Net n;
  const int H = s.hidden;
  auto init = [&](Eigen::MatrixXd& M, Eigen::Index rows, Eigen::Index cols) {
    const double lim = std::sqrt(6.0 / static_cast<double>(rows + cols));
    std::uniform_real_distribution<double> u(-lim, lim);
    M.resize(rows, cols);
    for (Eigen::Index i = 0; i < M.size(); ++i) M(i) = u(rng);
  };
  init(n.W1, H, In);
  init(n.W2, Out, H);
  n.b1 = Eigen::VectorXd::Zero(H);
  n.b2 = Eigen::VectorXd::Zero(Out);
  Net g, gprev, delta, dw;
  auto like = [&](Net& x, double v) {
    x.W1 = Eigen::MatrixXd::Constant(H, In, v);
    x.W2 = Eigen::MatrixXd::Constant(Out, H, v);
    x.b1 = Eigen::VectorXd::Constant(H, v);
    x.b2 = Eigen::VectorXd::Constant(Out, v);
  };
  like(gprev, 0);
  like(delta, s.delta0);
  like(dw, 0);
  Net best = n;
  double best_val = loss_and_grad(n, Xv, Yv, nullptr);
  double prev_loss = std::numeric_limits<double>::infinity();
  int since_best = 0;
  for (r.epochs = 1; r.epochs <= s.max_epochs; ++r.epochs) {
    const double loss = loss_and_grad(n, Xt, Yt, &g);
    const bool increased = loss > prev_loss;
    prev_loss = loss;
    rprop(n.W1, g.W1, gprev.W1, delta.W1, dw.W1, increased, s);
    rprop(n.W2, g.W2, gprev.W2, delta.W2, dw.W2, increased, s);
    rprop(n.b1, g.b1, gprev.b1, delta.b1, dw.b1, increased, s);
    rprop(n.b2, g.b2, gprev.b2, delta.b2, dw.b2, increased, s);
    const double val = loss_and_grad(n, Xv, Yv, nullptr);
    if (val < best_val) {
      best_val = val;
      best = n;
      r.best_epoch = r.epochs;
      since_best = 0;
    } else if (++since_best >= s.patience) {
      break;
    }
  }
  r.epochs = std::min(r.epochs, s.max_epochs);
  nw.W1 = best.W1;
  nw.b1 = best.b1;
  nw.W2 = best.W2;
  nw.b2 = best.b2;
  // RMSE in output units.
  auto rmse = [&](const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y) {
    const Eigen::MatrixXd A = ((best.W1 * X).colwise() + best.b1).array().tanh().matrix();
    const Eigen::MatrixXd E = ((best.W2 * A).colwise() + best.b2 - Y).array().colwise() * nw.out_scale.array();
    return std::sqrt(E.squaredNorm() / static_cast<double>(E.size()));
  };
  r.train_rmse = rmse(Xt, Yt);
  r.validation_rmse = rmse(Xv, Yv);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace pa10::calib
