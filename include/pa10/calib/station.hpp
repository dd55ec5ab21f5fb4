#pragma once
/// @file station.hpp
/// A calibration at another tracker station (docs/validation.md).
///
/// Frames: `tracker_cal` is the tracker frame the calibration was made in (its base pose is
/// T_cal_base); `tracker_new` is the tracker's frame where it stands now, set up anew. A station
/// is the rigid transform T_new_cal between the two, and, for a reflector that was taken off and
/// put back (`rigid+tool`), the reflector's shift on the flange (flange frame). The arm's own
/// model (its chain, its non-geometric terms, its residual model or network) is not refitted.
#include "pa10/calib/io_types.hpp"
#include "pa10/compensator/names.hpp"

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace pa10::calib {

/// What a station fit estimates: the tracker's pose (6), the pose and the reflector's shift on
/// the flange (9), or nothing (the campaign in the calibration's own tracker frame).
enum class Registration { kRigid, kRigidTool, kNone };
/// rigid | rigid+tool | none
const EnumNames<Registration>& registration_names();

struct Station {
  Registration registration = Registration::kRigid;
  Eigen::Isometry3d T_new_cal = Eigen::Isometry3d::Identity();
  Vector3d reflector_shift_m = Vector3d::Zero();  ///< flange frame (rigid+tool; else 0)
  /// Covariance of the fit's perturbation: [dt (m), w (rad, a rotation vector), both in
  /// tracker_new and about its origin; the reflector's shift (m, flange frame) for rigid+tool].
  /// Scaled by the fit's reduced chi-square where that exceeds 1. Empty for `none`.
  Eigen::MatrixXd covariance;
  int poses = 0;      ///< fitted on
  double rms_m = 0;   ///< RMS per axis of the fitted poses' residuals
  double chi2_dof = 0;  ///< their reduced chi-square against the expected sigma (1: as predicted)

  /// Where a position the calibration expects in tracker_cal, at flange orientation R_cal_flange,
  /// is in tracker_new.
  Vector3d apply(const Vector3d& p_cal, const Matrix3d& R_cal_flange) const;
  /// The 1-sigma per axis the station's uncertainty adds to that position (sqrt(trace / 3)).
  double sigma_m(const Vector3d& p_cal, const Matrix3d& R_cal_flange) const;
  /// The fit's unknowns: 6 (rigid), 9 (rigid+tool), 0 (none).
  int unknowns() const;
  /// d apply / d [dt, w, dtool]: the left perturbation x -> exp(w) x + dt of tracker_new and
  /// the reflector's shift (3 x unknowns()).
  using Jacobian = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 9>;
  Jacobian jacobian(const Vector3d& p_cal, const Matrix3d& R_cal_flange) const;
  /// The rotation's 1-sigma, largest over the axes [rad].
  double rotation_sigma_rad() const;
};

/// What a calibration expects at the rows of a new campaign, in its own tracker frame: the
/// positions predict() gives (at no time: the arm's own error, without the old campaign's
/// drift), the flange's orientation, and the predictive 1-sigma per axis (the calibration's
/// own: its model's uncertainty, calib::predicted_sigma_m, and the noise it found, combined).
/// Rows of further reflectors are moved to the chain's reflector (as_primary).
struct Expected {
  std::vector<Vector3d> position_cal_m;
  std::vector<Matrix3d> R_cal_flange;
  std::vector<double> sigma_m;
  /// The share of sigma_m that is not the parameter covariance propagated (the noise, and the
  /// residual model's posterior where there is one): what a test that carries the covariance
  /// itself whitens by.
  std::vector<double> sigma_noise_m;
  std::vector<Vector3d> measured_m;  ///< the readings (tracker_new), the chain's reflector
  std::size_t size() const { return measured_m.size(); }
};
Expected expected_at(const Calibration& c, const std::vector<Measurement>& m);
/// The noise per axis a calibration found for a new reading beside its model's uncertainty:
/// the residual model's noise where it has one, else its last fit's noise [m].
double calibration_noise_m(const Calibration& c);

/// The station that best maps the expected positions of rows `use` onto their readings:
/// weighted Gauss-Newton (1 / sigma^2) from the unweighted closed form (Umeyama). Throws
/// pa10::NumericalError saying what to add when the rows cannot pin it: fewer than 3 poses,
/// poses on one line (the rotation about it), or for rigid+tool flange orientations that do
/// not vary (the reflector's shift is then a translation); "pinned" means a rotation 1 sigma
/// within 1 mrad and a reflector shift within 1 mm at the expected sigma.
Station fit_station(const Expected& e, const std::vector<int>& use, Registration r);
/// All rows.
Station fit_station(const Expected& e, Registration r);

/// The calibration in tracker_new: the base pose (of the calibrated and of the registered
/// nominal model) T_new_cal T_cal_base, the reflector moved by the shift, the residual model's
/// weights turned into the new frame and its position inputs taken along the old axes
/// (ResidualInputs::position_axes), a position network's input layer likewise. The old
/// campaign's drift and its model over time are dropped (they describe a campaign that is
/// over); the base pose's covariance is the station's, uncorrelated with the arm's.
Calibration moved_to_station(const Calibration& c, const Station& s);

/// Re-stationing: fit_station on every row of `m`, and the calibration moved there.
struct Restation {
  Station station;
  Calibration calibration;
  std::vector<Vector3d> residual_m;  ///< reading - expected, per row (tracker_new)
  /// The station's 1-sigma per axis over the calibration's data poses (its data region), or
  /// over the fitted poses where the file has none: mean and largest.
  double sigma_mean_m = 0, sigma_max_m = 0;
};
Restation restation(const Calibration& c, const std::vector<Measurement>& m, Registration r);

}  // namespace pa10::calib
