#pragma once
/// @file network.hpp
/// Method II: training of the In-H-7 network (tanh hidden layer, linear output) with iRPROP+
/// (Igel & Huesken 2000), full batch, normalised inputs and outputs, a seeded held-out
/// validation split and early stopping on the validation loss.
///
/// The loss is in the space that matters, the tip (train_network_tip): for sample i with joint
/// Jacobian J_i and tip error e_i = measured - model(q_i), mean |J_i dq(x_i) - e_i|^2. (A loss on
/// standardised joint corrections weighs a joint that moves the tip 1.9 mm per standard
/// deviation like one that moves it 0.008 mm.) Inputs that do not vary (a fixed axis) are no
/// inputs: their weights are zero, never a unit-variance noise. The weight decay is chosen on
/// the validation split from `weight_decays`; the shipped network is then trained on all samples
/// (the validation split included) for the epochs early stopping found. The hidden layer starts
/// Xavier-uniform, the output layer at zero (the network starts as no correction).
#include "pa10/compensator/kinematics.hpp"
#include "pa10/io/model_data.hpp"

#include <Eigen/Dense>

#include <string>
#include <vector>

namespace pa10::calib {

using io::NetworkWeights;

struct TrainOptions {
  int hidden = 100;
  int max_epochs = 4000;
  int patience = 400;             ///< epochs without validation improvement before stopping
  double validation_fraction = 0.2;
  unsigned seed = 1;
  /// Candidates of the L2 weight decay (times the sum of squared weights, loss normalised to 1 at
  /// zero output); the one with the lowest validation loss is used.
  std::vector<double> weight_decays{1e-4, 1e-3, 1e-2};
  bool refit_on_all = true;        ///< final network trained on every sample for the chosen epochs
  double constant_input = 1e-3;    ///< inputs with a standard deviation below this are dropped
  double delta0 = 0.01, delta_min = 1e-8, delta_max = 1.0, eta_plus = 1.2, eta_minus = 0.5;
  /// Per sample, the pose it stands for (0-based): the validation split keeps a pose's samples
  /// together (a taught network's samples near a pose). Empty: each sample its own.
  std::vector<int> groups;
};

struct TrainResult {
  NetworkWeights weights;
  int epochs = 0;
  int best_epoch = 0;
  double train_rmse = 0, validation_rmse = 0;  ///< joint loss: rad; tip loss: m (tip error left)
  std::size_t n_train = 0, n_validation = 0;
  double seconds = 0;
  double weight_decay = 0;          ///< the chosen one
  std::vector<int> dropped_inputs;  ///< inputs that did not vary
};

/// Tip-space targets of train_network_tip: per sample the model's joint Jacobian (3 x 7) at the
/// measured posture and the tip error measured - model [m].
struct TipTargets {
  std::vector<JointJacobian> J;
  Eigen::MatrixXd E;  ///< N x 3
};

/// X: N x In inputs, Y: N x 7 joint-correction targets; loss on the standardised Y (the
/// original formulation, kept for comparison). Deterministic for a given seed.
TrainResult train_network(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, const std::string& input_kind,
                          const TrainOptions& s);
/// X: N x In inputs; loss in tip space (above). Y (N x 7, the minimum-norm joint corrections)
/// only sets the output scale. Deterministic for a given seed.
TrainResult train_network_tip(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, const TipTargets& tip,
                              const std::string& input_kind, const TrainOptions& s);

}  // namespace pa10::calib
