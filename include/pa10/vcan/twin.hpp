#pragma once
/// @file twin.hpp
/// The digital twin: a simulated arm (any description) that is *not* the nominal model, and a simulated
/// SMART310 reading of it. Shared by `pa10cal simulate`, the experiment and the emulators.
///
/// What the twin adds to the nominal description (each scaled from the twin file):
///  - geometric deviations: seeded normal deviations of every DH entry, the base pose and the
///    reflector offset;
///  - gear transmission error (Eq. 2): first and second output harmonics per joint, plus a
///    motor-side ripple at 2 x gear_ratio x q (not in any model of this project);
///  - gravity compliance of the joints the description lists (Eq. 3-4; the PA10: joints 2 and 4);
///  - unmodelled smooth errors: per joint, a sum of low-frequency sinusoids of the whole
///    configuration, sin(w . q + phi) (no model in pa10cal names them).
///  - positioning scatter: at every stop the arm settles a little off the place the same command
///    reached before (the repeatability ISO 9283 measures), an isotropic normal offset of the
///    reflector drawn per visit;
///  - tracker: noise of the SMART310 class: distance repeatability (ppm of range, random per
///    reading), a fixed distance scale error (accuracy, ppm, fixed per seed), and transverse
///    noise from the angle encoders of the same relative size. With `uncertainty_spread` the
///    noise's scale differs per stop (air turbulence along the beam, incidence on the
///    reflector): a log-normal factor, which the tracker reports with the reading;
///  - the tool (`tool`, a tool file): further reflectors on the flange and a 6-DoF probe, whose
///    true offsets and orientation deviate from the file's by `tool_sigma_m` / `probe_sigma_rad`,
///    and the probe's orientation noise `orientation_noise_rad` per reading.
#include "pa10/io/calibration_file.hpp"
#include "pa10/io/csv.hpp"
#include "pa10/compensator/kinematics.hpp"
#include "pa10/compensator/robot.hpp"

#include <Eigen/Geometry>

#include <array>
#include <mutex>
#include <random>
#include <string>
#include <vector>

namespace pa10::vcan {

struct TwinConfig {
  std::string robot_path;  ///< robot description the twin deviates from
  unsigned seed = 1;
  // Geometric deviations (1 sigma).
  double dh_length_sigma_m = 0.6e-3;
  double dh_angle_sigma_rad = 0.6e-3;
  double base_length_sigma_m = 2e-3;
  double base_angle_sigma_rad = 2e-3;
  double reflector_sigma_m = 0.5e-3;  ///< times geometric_scale; with a tool: tool_sigma_m
  double geometric_scale = 1.0;
  // Gear transmission (amplitude of the first harmonic, 1 sigma; second is half).
  double gear_amplitude_rad = 1.0e-4;
  double motor_ripple_rad = 1.0e-5;
  double gear_scale = 1.0;
  // Compliance [rad at full gravity torque], one per compliance term of the robot's chain
  // (parameters.hpp; the PA10: c1 sin q2, c2 sin(q2 + q4) on joint 2, c3 sin(q2 + q4) on joint 4).
  // Fewer values than terms: the last one repeats; none: no compliance.
  std::vector<double> compliance_rad{2.0e-4, 1.0e-4, 1.5e-4};
  double compliance_scale = 1.0;
  // Axis wobble (parameters.hpp): joints whose 6-DoF placement varies with their own angle.
  // Harmonic k's coefficients are drawn N(0, 1) times amplitude / k, from a stream of their own
  // (a twin without a wobble draws what it drew before).
  struct Wobble {
    int joint = 0;               ///< 0-based
    int order = 1;               ///< harmonics 1..order (1..kMaxWobble)
    double translation_m = 0;    ///< per translation coefficient (1 sigma, first harmonic)
    double rotation_rad = 0;     ///< per rotation coefficient
  };
  std::vector<Wobble> wobble;
  // Unmodelled smooth errors (amplitude per term, 1 sigma).
  double unmodelled_amplitude_rad = 3e-5;
  int unmodelled_terms = 3;
  double unmodelled_scale = 1.0;
  // Positioning scatter per visit (1 sigma per axis) [m]; 0 (the struct's default) = none.
  double visit_scatter_m = 0.0;
  // Tracker.
  double repeatability_ppm = 5.0;
  double accuracy_ppm = 10.0;
  double tracker_scale = 1.0;
  /// Log-normal spread (sigma of the log) of the tracker noise's scale per stop; 0: none.
  double uncertainty_spread = 0.0;
  // The tool (nominal, as in a tool file; empty: the chain's reflector only) and its deviations.
  io::Tool tool;
  double tool_sigma_m = 0.3e-3;
  double probe_sigma_rad = 3e-3;
  double orientation_noise_rad = 0.17e-3;  ///< per reading, per axis (T-Mac class, 0.01 deg)
};

/// The twin's magnitudes for another chain (`demo --robot`, any-arm benchmarks): the same file,
/// its compliance values beyond `robot`'s compliance terms dropped.
TwinConfig for_robot(TwinConfig cfg, const RobotDescription& robot);

/// Load a twin file (YAML; docs/digital-twin.md). `robot` in it is relative to the file.
TwinConfig load_twin_config(const std::string& path);
/// The same from text; errors name `origin` (a relative robot path is taken relative to it).
TwinConfig parse_twin_config(const std::string& text, const std::string& origin);

class DigitalTwin {
 public:
  DigitalTwin(const RobotDescription& nominal, const TwinConfig& cfg);

  const RobotDescription& nominal() const { return nominal_; }
  /// The twin's true parameters (geometric deviations + Eq. 2-4 terms + a wobble; the robot's
  /// chain, with the wobble's harmonics where the config gives one: true_model().structure()).
  const ParamVector& true_parameters() const { return p_true_; }
  const KinematicModel& true_model() const { return model_; }
  /// Joint deflection that no model names (motor ripple + unmodelled terms) [rad].
  JointVector unmodelled_deflection(const JointVector& q) const;
  /// True reflector position in the tracker frame [m] for commanded joints q.
  Vector3d true_position(const JointVector& q) const;
  /// The same for reflector `smr` of the tool (0: the chain's reflector). Throws pa10::Error
  /// for an id the tool does not have.
  Vector3d true_position(const JointVector& q, int smr) const;
  /// The probe frame's true orientation in the tracker frame, R_tracker_probe (any tool).
  Matrix3d true_orientation(const JointVector& q) const;
  /// The flange's true pose in the tracker frame at command q (every deflection applied).
  Eigen::Isometry3d true_flange_pose(const JointVector& q) const;
  /// The true tool: the nests' offsets and the probe's orientation on the flange (the chain's
  /// reflector, smr 0, is in true_parameters()).
  const io::Tool& true_tool() const { return tool_; }
  /// The tool the twin was made with (nominal: what a campaign is told).
  const io::Tool& nominal_tool() const { return cfg_.tool; }
  /// One stop's noise scale (log-normal, median 1; 1 and nothing drawn without a spread).
  double noise_factor(std::mt19937_64& rng) const;
  /// The tracker's 1 sigma per tracker axis of one reading at p, at noise scale `factor`.
  Vector3d tracker_sigma(const Vector3d& p_true, double factor = 1.0) const;
  /// A 6-DoF reading of the probe's orientation (R_tracker_probe with its noise).
  Matrix3d orientation_reading(const Matrix3d& R_true, std::mt19937_64& rng, double factor = 1.0) const;
  /// Its 1 sigma per axis [rad] at noise scale `factor`.
  double orientation_sigma(double factor = 1.0) const { return cfg_.orientation_noise_rad * factor; }
  /// One visit of q measured once: the true position plus this visit's positioning scatter,
  /// then a tracker reading of it (both drawn from `rng`).
  Vector3d measure(const JointVector& q, std::mt19937_64& rng) const;
  /// A positioning-scatter draw (zero, and nothing drawn, when visit_scatter_m is 0).
  Vector3d visit_offset(std::mt19937_64& rng) const;
  /// Noise for a given true position (the tracker sits at the tracker-frame origin).
  Vector3d tracker_reading(const Vector3d& p_true, std::mt19937_64& rng) const;
  /// The same at noise scale `factor` (one stop's, noise_factor).
  Vector3d tracker_reading(const Vector3d& p_true, std::mt19937_64& rng, double factor) const;

 private:
  RobotDescription nominal_;
  TwinConfig cfg_;
  ParamVector p_true_;
  KinematicModel model_, geometric_;
  std::array<double, kMaxJoints> ripple_amp_{}, ripple_phase_{};
  struct Term {
    JointVector w;
    double amp = 0;
    double phase = 0;
  };
  std::array<std::array<Term, 8>, kMaxJoints> terms_{};
  int nterms_ = 0;
  double scale_error_ = 0.0;  ///< fixed distance scale error of this tracker
  io::Tool tool_;             ///< the true tool
};

/// The positioning scatter of an arm that is measured several times per stop (the emulators):
/// the offset is drawn again whenever the joints have moved since the last draw, so every
/// reading of one stop shares it. Thread-safe.
class VisitScatter {
 public:
  VisitScatter(const DigitalTwin& twin, std::uint64_t seed) : twin_(twin), rng_(seed) {}
  /// This stop's offset [m] for the arm at q.
  Vector3d at(const JointVector& q);
  /// This stop's tracker noise scale (DigitalTwin::noise_factor), drawn with the offset.
  double factor(const JointVector& q);

 private:
  const DigitalTwin& twin_;
  std::mt19937_64 rng_;
  std::mutex m_;
  bool have_ = false;
  JointVector q_;
  Vector3d offset_ = Vector3d::Zero();
  double factor_ = 1.0;
  void visit(const JointVector& q);
};

/// The scatter's seed for an emulator whose reading noise has `seed` (a separate stream).
constexpr std::uint64_t scatter_seed(std::uint64_t seed) { return seed * 0x9E3779B97F4A7C15ull + 0x5CA77E12ull; }

/// The 5x5x4 teaching grid of the arm's working box (calib::working_box; the PA10: the paper's) measured on the twin: joints by the nominal IK from the
/// reference posture (grid in the base frame, via the description's nominal base pose), one
/// tracker reading each, noise from `seed`. Throws pa10::Error if a grid point is unreachable.
std::vector<io::Measurement> measure_teaching_grid(const DigitalTwin& twin, std::uint64_t seed);

}  // namespace pa10::vcan
