#pragma once
/// @file tracker_client.hpp
/// One client API for the SMART310 over TCP (emScon binary) and RS-232 (our ASCII lines), on
/// Boost.Asio: connect with a timeout, every request with a deadline, partial reads reassembled,
/// malformed packets rejected with a clear error, unknown packets skipped and counted, beam break
/// and missing reflector as typed errors, reconnect with back-off (docs/tracker-protocol.md).
#include "pa10/compensator/parameters.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/drivers/tracker_protocol.hpp"

#include <chrono>
#include <memory>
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
  int readings = 0;
  int retries = 0;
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
  /// One stationary reading [m].
  tracker::MeasResult measure_once();
  /// Campaign measurement: `n` readings averaged; rejected (TrackerNoisy) when the per-axis
  /// spread exceeds `max_spread_m`; beam breaks retried, lost connections re-established with
  /// back-off, up to `max_retries` times in all; then the last error is thrown.
  TrackerMeasurement measure(int n, double max_spread_m, int max_retries);
  const TrackerStats& stats() const { return stats_; }

  struct Impl;

 private:
  tracker::Reply wait_reply(std::chrono::steady_clock::time_point deadline);
  TrackerClientOptions cfg_;
  std::unique_ptr<Impl> impl_;
  TrackerStats stats_;
};

}  // namespace pa10::drivers
