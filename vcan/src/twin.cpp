#include "pa10/vcan/twin.hpp"

#include "pa10/calib/identification.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/compensator/ik.hpp"
#include "pa10/compensator/rotation.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>

namespace pa10::vcan {

DigitalTwin::DigitalTwin(const RobotDescription& nominal, const TwinConfig& cfg)
    : nominal_(nominal), cfg_(cfg) {
  // The truth's chain: the description's, with the config's wobble harmonics on top.
  RobotDescription truth = nominal;
  for (const auto& w : cfg.wobble) {
    if (w.joint < 0 || w.joint >= nominal.joint_count()) {
      throw Error("twin: wobble on joint " + std::to_string(w.joint + 1) + ", which " + nominal.name + " does not have");
    }
    if (w.order < 1 || w.order > kMaxWobble) throw Error("twin: wobble order 1 to " + std::to_string(kMaxWobble));
    auto& jd = truth.joints[static_cast<std::size_t>(w.joint)];
    jd.wobble = std::max(jd.wobble, w.order);
  }
  const ChainStructure cs = truth.structure();
  const int n = cs.joints();
  std::mt19937_64 rng(cfg.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> uphase(-std::numbers::pi, std::numbers::pi);
  ParamVector p = truth.nominal_parameters();
  const auto table = cs.parameter_table();
  const double g = cfg.geometric_scale;
  for (int i = 0; i < 3; ++i) p[i] += g * cfg.base_length_sigma_m * n01(rng);
  for (int i = 3; i < 6; ++i) p[i] += g * cfg.base_angle_sigma_rad * n01(rng);
  // Every joint parameter in layout order, by its unit (the PA10: theta, d, a, alpha per joint).
  for (int i = 6; i < cs.reflector(); ++i) {
    p[i] += g * (table[static_cast<std::size_t>(i)].unit == ParamUnit::kMetre ? cfg.dh_length_sigma_m : cfg.dh_angle_sigma_rad) * n01(rng);
  }
  // The chain's reflector: glued where the drawing says, within reflector_sigma_m (scaled with
  // the chain's errors); on a tool's bracket it is one of the nests and deviates as they do.
  const double reflector_sigma = cfg.tool.empty() ? g * cfg.reflector_sigma_m : cfg.tool_sigma_m;
  for (int i = 0; i < 3; ++i) p[cs.reflector() + i] += reflector_sigma * n01(rng);
  for (int j = 0; j < n; ++j) {
    const int gi = cs.gear(j);
    if (gi < 0) continue;  // locked: no transmission error, no ripple
    // Harmonic k has amplitude gear_amplitude / k (the first 1, the second half of it).
    const int np = cs.joint(j).periods;
    std::array<double, kMaxPeriods> amp{}, phase{};
    for (int k = 0; k < np; ++k) amp[static_cast<std::size_t>(k)] = cfg.gear_scale * cfg.gear_amplitude_rad / (k + 1) * std::abs(n01(rng));
    for (int k = 0; k < np; ++k) phase[static_cast<std::size_t>(k)] = uphase(rng);
    for (int k = 0; k < np; ++k) {
      // P sin(k q + phi) = P cos(phi) sin(k q) + P sin(phi) cos(k q)
      p[gi + 2 * k] = amp[static_cast<std::size_t>(k)] * std::cos(phase[static_cast<std::size_t>(k)]);
      p[gi + 2 * k + 1] = amp[static_cast<std::size_t>(k)] * std::sin(phase[static_cast<std::size_t>(k)]);
    }
    ripple_amp_[static_cast<std::size_t>(j)] = cfg.gear_scale * cfg.motor_ripple_rad * std::abs(n01(rng));
    ripple_phase_[static_cast<std::size_t>(j)] = uphase(rng);
  }
  // Gravity pulls the arm down: with q2 > 0 leaning forward, the joint sags further forward.
  if (cfg.compliance_rad.size() > static_cast<std::size_t>(cs.compliance_terms()) && cs.compliance_terms() > 0) {
    throw Error("twin: compliance_rad has " + std::to_string(cfg.compliance_rad.size()) + " values for the " +
                std::to_string(cs.compliance_terms()) + " compliance terms of " + nominal.name);
  }
  for (int t = 0; t < cs.compliance_terms(); ++t) {
    const double v = cfg.compliance_rad.empty() ? 0.0
                                                : cfg.compliance_rad[std::min(static_cast<std::size_t>(t), cfg.compliance_rad.size() - 1)];
    p[cs.compliance() + t] = cfg.compliance_scale * v;
  }
  std::mt19937_64 wrng(cfg.seed * 0x9E3779B97F4A7C15ull + 0x3017);
  for (const auto& w : cfg.wobble) {
    for (int k = 1; k <= w.order; ++k) {
      for (int c = 0; c < kWobbleComponents; ++c) {
        for (int sc = 0; sc < 2; ++sc) {
          p[cs.wobble(w.joint) + 2 * kWobbleComponents * (k - 1) + 2 * c + sc] = (c < 3 ? w.translation_m : w.rotation_rad) / k * n01(wrng);
        }
      }
    }
  }
  p_true_ = p;
  model_ = KinematicModel(cs, p_true_);
  geometric_ = model_.chain_only();  // the chain the deflections act on (its wobble included)
  nterms_ = cfg.unmodelled_terms;
  for (int j = 0; j < n; ++j) {
    if (cs.joint(j).locked) continue;
    for (int k = 0; k < nterms_; ++k) {
      Term& t = terms_[static_cast<std::size_t>(j)][static_cast<std::size_t>(k)];
      t.w = JointVector::Zero(n);
      for (int i = 0; i < n; ++i) t.w[i] = 0.8 * n01(rng);  // low frequency, ~1 rad^-1
      t.amp = cfg.unmodelled_scale * cfg.unmodelled_amplitude_rad * n01(rng);
      t.phase = uphase(rng);
    }
  }
  scale_error_ = cfg.tracker_scale * cfg.accuracy_ppm * 1e-6 * n01(rng);
  // The tool's deviations from a stream of their own (a twin without a tool draws the same as before).
  tool_ = cfg.tool;
  std::mt19937_64 trng(cfg.seed * 0x2545F4914F6CDD1Dull + 0x7001);
  for (auto& o : tool_.offset_m) {
    for (int i = 0; i < 3; ++i) o[i] += g * cfg.tool_sigma_m * n01(trng);
  }
  if (tool_.probe) {
    Vector3d w;
    for (int i = 0; i < 3; ++i) w[i] = g * cfg.probe_sigma_rad * n01(trng);
    tool_.R_flange_probe = tool_.R_flange_probe * rotation_exp(w);
  }
}

namespace {
JointVector effective(const KinematicModel& model, const DigitalTwin& twin, const JointVector& q) {
  return q + model.joint_deflection(q) + twin.unmodelled_deflection(q);
}
}  // namespace

Vector3d DigitalTwin::true_position(const JointVector& q, int smr) const {
  if (smr == 0) return true_position(q);
  if (tool_.index_of(smr) < 0) throw Error("twin: the tool has no reflector " + std::to_string(smr));
  return calib::predicted_position(geometric_, tool_, smr, effective(model_, *this, q));
}

Matrix3d DigitalTwin::true_orientation(const JointVector& q) const {
  return calib::predicted_orientation(geometric_, tool_, effective(model_, *this, q));
}

Eigen::Isometry3d DigitalTwin::true_flange_pose(const JointVector& q) const {
  Matrix3d R;
  Vector3d t;
  geometric_.flange_pose(effective(model_, *this, q), R, t);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}

double DigitalTwin::noise_factor(std::mt19937_64& rng) const {
  if (cfg_.uncertainty_spread == 0.0) return 1.0;
  std::normal_distribution<double> n01(0.0, 1.0);
  return std::exp(cfg_.uncertainty_spread * n01(rng));
}

Vector3d DigitalTwin::tracker_sigma(const Vector3d& p, double factor) const {
  // Radial and transverse noise of the same size: isotropic, the same on every tracker axis.
  return Vector3d::Constant(cfg_.tracker_scale * cfg_.repeatability_ppm * 1e-6 * p.norm() * factor);
}

Matrix3d DigitalTwin::orientation_reading(const Matrix3d& R, std::mt19937_64& rng, double factor) const {
  std::normal_distribution<double> n01(0.0, 1.0);
  Vector3d w;
  for (int i = 0; i < 3; ++i) w[i] = orientation_sigma(factor) * n01(rng);
  return rotation_exp(w) * R;
}

JointVector DigitalTwin::unmodelled_deflection(const JointVector& q) const {
  const int n = nominal_.joint_count();
  JointVector d = JointVector::Zero(n);
  for (int j = 0; j < n; ++j) {
    if (nominal_.joints[static_cast<std::size_t>(j)].locked) continue;
    const std::size_t u = static_cast<std::size_t>(j);
    d[j] = ripple_amp_[u] * std::sin(2.0 * nominal_.joints[u].gear_ratio * q[j] + ripple_phase_[u]);
    for (int k = 0; k < nterms_; ++k) {
      const Term& t = terms_[u][static_cast<std::size_t>(k)];
      d[j] += t.amp * std::sin(t.w.dot(q) + t.phase);
    }
  }
  return d;
}

Vector3d DigitalTwin::true_position(const JointVector& q) const {
  // Model deflections (Eq. 2-4) act on the commanded angle; the unmodelled ones add on top.
  return geometric_.position_of_effective(q + model_.joint_deflection(q) + unmodelled_deflection(q));
}

Vector3d DigitalTwin::tracker_reading(const Vector3d& p, std::mt19937_64& rng) const { return tracker_reading(p, rng, 1.0); }

Vector3d DigitalTwin::tracker_reading(const Vector3d& p, std::mt19937_64& rng, double factor) const {
  std::normal_distribution<double> n01(0.0, 1.0);
  const double r = p.norm();
  if (r == 0.0) return p;
  const Vector3d u = p / r;
  // Two directions transverse to the line of sight.
  Vector3d a = u.cross(Vector3d::UnitZ());
  if (a.norm() < 1e-6) a = u.cross(Vector3d::UnitX());
  a.normalize();
  const Vector3d b = u.cross(a);
  const double sig = cfg_.tracker_scale * cfg_.repeatability_ppm * 1e-6 * r * factor;
  const double radial = r * scale_error_ + sig * n01(rng);
  return p + u * radial + a * (sig * n01(rng)) + b * (sig * n01(rng));
}

Vector3d DigitalTwin::visit_offset(std::mt19937_64& rng) const {
  if (cfg_.visit_scatter_m == 0.0) return Vector3d::Zero();
  std::normal_distribution<double> n(0.0, cfg_.visit_scatter_m);
  const double x = n(rng), y = n(rng), z = n(rng);
  return {x, y, z};
}

Vector3d DigitalTwin::measure(const JointVector& q, std::mt19937_64& rng) const {
  const Vector3d scatter = visit_offset(rng);
  return tracker_reading(true_position(q) + scatter, rng);
}

void VisitScatter::visit(const JointVector& q) {
  // A stop is a new visit when any joint moved by more than 1 urad (far below a step of any
  // campaign, far above the settled servo's numerical jitter).
  if (!have_ || q.size() != q_.size() || (q - q_).cwiseAbs().maxCoeff() > 1e-6) {
    offset_ = twin_.visit_offset(rng_);
    factor_ = twin_.noise_factor(rng_);
    q_ = q;
    have_ = true;
  }
}

Vector3d VisitScatter::at(const JointVector& q) {
  std::lock_guard<std::mutex> l(m_);
  visit(q);
  return offset_;
}

double VisitScatter::factor(const JointVector& q) {
  std::lock_guard<std::mutex> l(m_);
  visit(q);
  return factor_;
}

std::vector<io::Measurement> measure_teaching_grid(const DigitalTwin& twin, std::uint64_t seed) {
  const RobotDescription& r = twin.nominal();
  const KinematicModel nominal = r.nominal_model();
  const JointLimits lim{r.lower_limits(), r.upper_limits()};
  const auto T = calib::tracker_from_base(r.nominal_parameters());
  std::mt19937_64 rng(seed);
  std::vector<io::Measurement> m;
  for (const auto& pb : calib::teaching_grid_base(calib::working_box(r))) {
    const IkResult ik = solve_position_ik(nominal, lim, T * pb, r.reference(), r.reference());
    if (ik.status != IkStatus::kConverged) throw Error("teaching grid: nominal IK failed on a grid point");
    m.push_back({ik.q_rad, twin.measure(ik.q_rad, rng), 0});
  }
  return m;
}

}  // namespace pa10::vcan
