#pragma once
/// @file tracker_client.hpp
/// One client API for the SMART310 over TCP (emScon binary) and RS-232 (our ASCII lines), on
/// Boost.Asio: connect with a timeout, every request with a deadline, partial reads reassembled,
/// malformed packets rejected with a clear error, unknown packets skipped and counted, beam break
/// and missing reflector as typed errors, reconnect with back-off (docs/tracker-protocol.md).
#include "pa10/compensator/parameters.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/drivers/tracker_protocol.hpp"

#include <Eigen/Geometry>

#include <chrono>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

namespace pa10::drivers {

/// The tracker could not be reached or refused a measurement (one root: pa10::Error).
class TrackerError : public Error {
 public:
  using Error::Error;
};
class TrackerBeamBroken : public TrackerError {
 public:
  using TrackerError::TrackerError;
};
class TrackerNoReflector : public TrackerError {
 public:
  using TrackerError::TrackerError;
};
class TrackerTimeout : public TrackerError {
 public:
  using TrackerError::TrackerError;
};
class TrackerProtocolError : public TrackerError {
 public:
  using TrackerError::TrackerError;
};
class TrackerDisconnected : public TrackerError {
 public:
  using TrackerError::TrackerError;
};
/// A stationary measurement whose spread exceeds the bound.
class TrackerNoisy : public TrackerError {
 public:
  using TrackerError::TrackerError;
};

struct TrackerClientOptions {
  std::string address;  ///< "tcp://127.0.0.1:PORT" or "serial:/dev/pts/N"
  std::chrono::milliseconds connect_timeout{2000};
  std::chrono::milliseconds request_timeout{2000};
  int reconnect_attempts = 5;
  std::chrono::milliseconds backoff_initial{20};  ///< doubles per attempt
};

struct TrackerMeasurement {
  Vector3d p_tracker_m = Vector3d::Zero();  ///< mean of the readings, tracker frame
  Vector3d spread_m = Vector3d::Zero();     ///< standard deviation of the readings per axis
  /// The tracker's own uncertainty of the mean (1 sigma per tracker axis): the RMS of the
  /// reported per-reading standard deviations over sqrt(readings). Zero when it reports none.
  Vector3d std_m = Vector3d::Zero();
  /// A 6-DoF measurement (MeasureRequest::six_dof): the probe's orientation, R_tracker_probe
  /// (the readings' mean), the readings' spread and the tracker's uncertainty of the mean [rad].
  bool has_orientation = false;
  Eigen::Quaterniond q_tracker_probe = Eigen::Quaterniond::Identity();
  double rot_spread_rad = 0, rot_std_rad = 0;
  int readings = 0;
  int retries = 0;
};

/// What one campaign measurement asks of the tracker.
struct MeasureRequest {
  int readings = 3;            ///< stationary readings averaged
  double max_spread_m = 50e-6; ///< per axis; above it the set is measured again (TrackerNoisy)
  double max_rot_spread_rad = 1e-3;  ///< the same for a 6-DoF probe's orientation
  int max_retries = 3;
  bool six_dof = false;        ///< the probe's 6-DoF stationary mode (ES_MM_6DStationary)
  /// Point the beam here first (tracker frame, m): the tracker locks on the reflector there
  /// (several reflectors on one tool). Empty: measure the reflector the tracker follows.
  std::optional<Vector3d> aim_m;
};

struct TrackerStats {
  long requests = 0, unknown_packets = 0, status_events = 0, reconnects = 0, retries = 0, protocol_errors = 0, timeouts = 0;
};

class TrackerClient {
 public:
  explicit TrackerClient(const TrackerClientOptions& cfg);
  ~TrackerClient();
  TrackerClient(const TrackerClient&) = delete;
  TrackerClient& operator=(const TrackerClient&) = delete;

  /// Connect and initialise (Initialize, units mm, stationary mode). Throws TrackerError.
  void connect();
  /// connect(), retried with back-off (backoff_initial, doubling) up to reconnect_attempts
  /// times; each attempt counts in stats().reconnects. Throws the last TrackerError.
  void reconnect();
  void disconnect();
  /// One request; returns the matching CommandReply. Throws the typed error of an ErrorReply,
  /// TrackerTimeout after the deadline, TrackerProtocolError / TrackerDisconnected.
  tracker::CommandReply request(const tracker::Request& r);
  /// One stationary reading [m] (3D mode).
  tracker::MeasResult measure_once();
  /// One 6-DoF stationary reading [m, the quaternion] (after set_mode(kMm6DStationary)).
  tracker::ProbeResult measure_once_6d();
  /// SetMeasurementMode (kept until the next connect; asked again only when it changes).
  void set_mode(tracker::MeasMode mode);
  /// PointLaser at p (tracker frame, m).
  void point_at(const Vector3d& p_m);
  /// Campaign measurement: `n` readings averaged; rejected (TrackerNoisy) when the per-axis
  /// spread exceeds `max_spread_m`; beam breaks retried, lost connections re-established with
  /// back-off, up to `max_retries` times in all; then the last error is thrown.
  TrackerMeasurement measure(int n, double max_spread_m, int max_retries);
  /// The same, in full: the mode and the aim are (re)applied on every attempt, after a
  /// reconnect too. A 6-DoF set is also measured again when its orientation spread is above
  /// max_rot_spread_rad.
  TrackerMeasurement measure(const MeasureRequest& r);
  const TrackerStats& stats() const { return stats_; }

  struct Impl;

 private:
  tracker::Reply wait_reply(std::chrono::steady_clock::time_point deadline);
  tracker::Reply start_measurement();
  tracker::MeasMode mode_ = tracker::kMmStationary;
  TrackerClientOptions cfg_;
  std::unique_ptr<Impl> impl_;
  TrackerStats stats_;
};

}  // namespace pa10::drivers
