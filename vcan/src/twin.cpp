#include "pa10/vcan/twin.hpp"

#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/compensator/ik.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>

namespace pa10::vcan {

DigitalTwin::DigitalTwin(const RobotDescription& nominal, const TwinConfig& cfg)
    : nominal_(nominal), cfg_(cfg) {
  std::mt19937_64 rng(cfg.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> uphase(-std::numbers::pi, std::numbers::pi);
  ParamVector p = nominal.nominal_parameters();
  const double g = cfg.geometric_scale;
  for (int i = 0; i < 3; ++i) p[i] += g * cfg.base_length_sigma_m * n01(rng);
  for (int i = 3; i < 6; ++i) p[i] += g * cfg.base_angle_sigma_rad * n01(rng);
  for (int j = 0; j < kNumJoints; ++j) {
    p[param::dh(j, param::kTheta)] += g * cfg.dh_angle_sigma_rad * n01(rng);
    p[param::dh(j, param::kD)] += g * cfg.dh_length_sigma_m * n01(rng);
    p[param::dh(j, param::kA)] += g * cfg.dh_length_sigma_m * n01(rng);
    p[param::dh(j, param::kAlpha)] += g * cfg.dh_angle_sigma_rad * n01(rng);
  }
  for (int i = 0; i < 3; ++i) p[param::kReflector + i] += g * cfg.reflector_sigma_m * n01(rng);
  for (int j = 0; j < kNumJoints; ++j) {
    const double a1 = cfg.gear_scale * cfg.gear_amplitude_rad * std::abs(n01(rng));
    const double a2 = 0.5 * cfg.gear_scale * cfg.gear_amplitude_rad * std::abs(n01(rng));
    const double f1 = uphase(rng), f2 = uphase(rng);
    // P sin(q + phi) = P cos(phi) sin q + P sin(phi) cos q
    p[param::gear(j, param::kG1s)] = a1 * std::cos(f1);
    p[param::gear(j, param::kG1c)] = a1 * std::sin(f1);
    p[param::gear(j, param::kG2s)] = a2 * std::cos(f2);
    p[param::gear(j, param::kG2c)] = a2 * std::sin(f2);
    ripple_amp_[j] = cfg.gear_scale * cfg.motor_ripple_rad * std::abs(n01(rng));
    ripple_phase_[j] = uphase(rng);
  }
  // Gravity pulls the arm down: with q2 > 0 leaning forward, the joint sags further forward.
  p[param::kCompliance] = cfg.compliance_scale * cfg.compliance_j2_rad;
  p[param::kCompliance + 1] = cfg.compliance_scale * cfg.compliance_j2_forearm_rad;
  p[param::kCompliance + 2] = cfg.compliance_scale * cfg.compliance_j4_rad;
  p_true_ = p;
  model_ = KinematicModel(p_true_);
  nterms_ = cfg.unmodelled_terms;
  for (int j = 0; j < kNumJoints; ++j) {
    for (int k = 0; k < nterms_; ++k) {
      Term& t = terms_[j][k];
      for (int i = 0; i < kNumJoints; ++i) t.w[i] = 0.8 * n01(rng);  // low frequency, ~1 rad^-1
      t.amp = cfg.unmodelled_scale * cfg.unmodelled_amplitude_rad * n01(rng);
      t.phase = uphase(rng);
    }
  }
  scale_error_ = cfg.tracker_scale * cfg.accuracy_ppm * 1e-6 * n01(rng);
}

Vector7d DigitalTwin::unmodelled_deflection(const Vector7d& q) const {
  Vector7d d = Vector7d::Zero();
  for (int j = 0; j < kNumJoints; ++j) {
    d[j] = ripple_amp_[j] * std::sin(2.0 * nominal_.joints[j].gear_ratio * q[j] + ripple_phase_[j]);
    for (int k = 0; k < nterms_; ++k) d[j] += terms_[j][k].amp * std::sin(terms_[j][k].w.dot(q) + terms_[j][k].phase);
  }
  return d;
}

Vector3d DigitalTwin::true_position(const Vector7d& q) const {
  // Model deflections (Eq. 2-4) act on the commanded angle; the unmodelled ones add on top.
  const Vector7d extra = unmodelled_deflection(q);
  const Vector7d qe = q + joint_deflection<double, double>(q, p_true_) + extra;
  ParamVector geo = p_true_;
  geo.tail<kNumParams - kNumGeometricParams>().setZero();
  return reflector_in_tracker<double, double>(qe, geo);
}

Vector3d DigitalTwin::tracker_reading(const Vector3d& p, std::mt19937_64& rng) const {
  std::normal_distribution<double> n01(0.0, 1.0);
  const double r = p.norm();
  if (r == 0.0) return p;
  const Vector3d u = p / r;
  // Two directions transverse to the line of sight.
  Vector3d a = u.cross(Vector3d::UnitZ());
  if (a.norm() < 1e-6) a = u.cross(Vector3d::UnitX());
  a.normalize();
  const Vector3d b = u.cross(a);
  const double sig = cfg_.tracker_scale * cfg_.repeatability_ppm * 1e-6 * r;
  const double radial = r * scale_error_ + sig * n01(rng);
  return p + u * radial + a * (sig * n01(rng)) + b * (sig * n01(rng));
}

Vector3d DigitalTwin::visit_offset(std::mt19937_64& rng) const {
  if (cfg_.visit_scatter_m == 0.0) return Vector3d::Zero();
  std::normal_distribution<double> n(0.0, cfg_.visit_scatter_m);
  const double x = n(rng), y = n(rng), z = n(rng);
  return {x, y, z};
}

Vector3d DigitalTwin::measure(const Vector7d& q, std::mt19937_64& rng) const {
  const Vector3d scatter = visit_offset(rng);
  return tracker_reading(true_position(q) + scatter, rng);
}

Vector3d VisitScatter::at(const Vector7d& q) {
  std::lock_guard<std::mutex> l(m_);
  // A stop is a new visit when any joint moved by more than 1 urad (far below a step of any
  // campaign, far above the settled servo's numerical jitter).
  if (!have_ || (q - q_).cwiseAbs().maxCoeff() > 1e-6) {
    offset_ = twin_.visit_offset(rng_);
    q_ = q;
    have_ = true;
  }
  return offset_;
}

std::vector<io::Measurement> measure_teaching_grid(const DigitalTwin& twin, std::uint64_t seed) {
  const RobotDescription& r = twin.nominal();
  const KinematicModel nominal(r.nominal_parameters());
  const JointLimits lim{r.lower_limits(), r.upper_limits()};
  const auto T = calib::tracker_from_base(r.nominal_parameters());
  std::mt19937_64 rng(seed);
  std::vector<io::Measurement> m;
  for (const auto& pb : calib::paper_grid_base()) {
    const IkResult ik = solve_position_ik(nominal, lim, T * pb, r.reference_posture_rad, r.reference_posture_rad);
    if (ik.status != IkStatus::kConverged) throw Error("teaching grid: nominal IK failed on a grid point");
    m.push_back({ik.q_rad, twin.measure(ik.q_rad, rng), 0});
  }
  return m;
}

}  // namespace pa10::vcan
