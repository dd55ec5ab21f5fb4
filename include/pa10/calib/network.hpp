#pragma once
/// @file network.hpp
/// Method II: training of the In-H-7 network (tanh hidden layer, linear output) with iRPROP+
/// (Igel & Huesken 2000), full batch, normalised inputs and outputs, a seeded held-out
/// validation split and early stopping on the validation loss.
#include <Eigen/Dense>

#include <string>

namespace pa10::calib {

struct NetworkWeights {
  std::string input = "position";  ///< "position" (x, y, z in m, tracker frame) or "joints" (rad)
  std::string activation = "tanh";
  Eigen::MatrixXd W1;  ///< H x In
  Eigen::VectorXd b1;  ///< H
  Eigen::MatrixXd W2;  ///< 7 x H
  Eigen::VectorXd b2;  ///< 7
  Eigen::VectorXd in_mean, in_scale, out_mean, out_scale;
  int inputs() const { return static_cast<int>(W1.cols()); }
  int hidden() const { return static_cast<int>(W1.rows()); }
  Eigen::VectorXd evaluate(const Eigen::VectorXd& x) const;
};

struct TrainSettings {
  int hidden = 100;
  int max_epochs = 4000;
  int patience = 400;             ///< epochs without validation improvement before stopping
  double validation_fraction = 0.2;
  unsigned seed = 1;
  double delta0 = 0.01, delta_min = 1e-8, delta_max = 1.0, eta_plus = 1.2, eta_minus = 0.5;
};

struct TrainResult {
  NetworkWeights weights;
  int epochs = 0;
  int best_epoch = 0;
  double train_rmse = 0, validation_rmse = 0;  ///< in output units (rad)
  std::size_t n_train = 0, n_validation = 0;
  double seconds = 0;
};

/// X: N x In inputs, Y: N x 7 targets. Deterministic for a given seed.
TrainResult train_network(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, const std::string& input_kind,
                          const TrainSettings& s);

}  // namespace pa10::calib
