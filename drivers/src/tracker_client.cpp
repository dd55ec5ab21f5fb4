#include "pa10/drivers/tracker_client.hpp"

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/serial_port.hpp>
#include <boost/asio/write.hpp>

#include <cmath>
#include <deque>
#include <thread>

namespace pa10::drivers {

namespace asio = boost::asio;
using Clock = std::chrono::steady_clock;

struct TrackerClient::Impl {
  asio::io_context io;
  std::unique_ptr<asio::ip::tcp::socket> tcp;
  std::unique_ptr<asio::serial_port> serial;
  bool is_serial = false;
  tracker::PacketAssembler assembler;
  std::string line_buf;
  std::deque<tracker::Reply> pending;

  /// Run `start(handler)` until it completes or the deadline passes (then cancel). Returns the
  /// error code; asio::error::timed_out on the deadline.
  template <class Start>
  boost::system::error_code run_until(Start&& start, Clock::time_point deadline, std::size_t* n = nullptr) {
    boost::system::error_code result = asio::error::would_block;
    std::size_t bytes = 0;
    start([&](const boost::system::error_code& ec, std::size_t k) {
      result = ec;
      bytes = k;
    });
    io.restart();
    while (result == asio::error::would_block) {
      const auto now = Clock::now();
      if (now >= deadline) break;
      io.run_one_for(deadline - now);
    }
    if (result == asio::error::would_block) {
      if (tcp) tcp->cancel();
      if (serial) serial->cancel();
      io.restart();
      io.run_for(std::chrono::milliseconds(50));  // let the cancelled op finish
      return asio::error::timed_out;
    }
    if (n) *n = bytes;
    return result;
  }
  void write(const void* data, std::size_t n, Clock::time_point deadline) {
    const auto ec = run_until(
        [&](auto h) {
          if (is_serial) {
            asio::async_write(*serial, asio::buffer(data, n), h);
          } else {
            asio::async_write(*tcp, asio::buffer(data, n), h);
          }
        },
        deadline);
    if (ec == asio::error::timed_out) throw TrackerTimeout("tracker: write timed out");
    if (ec) throw TrackerDisconnected("tracker: write failed: " + ec.message());
  }
  /// Read what is there (at least one byte) until the deadline; false on timeout.
  bool read_some(Clock::time_point deadline) {
    std::array<std::uint8_t, 4096> buf;
    std::size_t n = 0;
    const auto ec = run_until(
        [&](auto h) {
          if (is_serial) {
            serial->async_read_some(asio::buffer(buf), h);
          } else {
            tcp->async_read_some(asio::buffer(buf), h);
          }
        },
        deadline, &n);
    if (ec == asio::error::timed_out) return false;
    if (ec) throw TrackerDisconnected("tracker: connection lost: " + ec.message());
    if (is_serial) {
      line_buf.append(reinterpret_cast<const char*>(buf.data()), n);
    } else {
      assembler.feed(buf.data(), n);
    }
    return true;
  }
  /// Next decoded reply from the buffers, if complete.
  std::optional<std::variant<tracker::Reply, tracker::ProtocolError>> next() {
    if (is_serial) {
      const auto nl = line_buf.find('\n');
      if (nl == std::string::npos) {
        if (line_buf.size() > tracker::kMaxLineLength) {
          line_buf.clear();
          return tracker::ProtocolError{"serial line longer than " + std::to_string(tracker::kMaxLineLength) + " characters"};
        }
        return std::nullopt;
      }
      std::string line = line_buf.substr(0, nl);
      line_buf.erase(0, nl + 1);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.empty()) return std::nullopt;
      return tracker::decode_reply_line(line);
    }
    auto r = assembler.next(false);
    if (!r) return std::nullopt;
    if (auto* e = std::get_if<tracker::ProtocolError>(&*r)) return *e;
    return std::get<tracker::Reply>(*r);
  }
};

TrackerClient::TrackerClient(const TrackerClientOptions& cfg) : cfg_(cfg), impl_(std::make_unique<Impl>()) {}
TrackerClient::~TrackerClient() = default;

void TrackerClient::disconnect() {
  boost::system::error_code ec;
  if (impl_->tcp) impl_->tcp->close(ec);
  if (impl_->serial) impl_->serial->close(ec);
  impl_ = std::make_unique<Impl>();
}

void TrackerClient::connect() {
  disconnect();
  const auto deadline = Clock::now() + cfg_.connect_timeout;
  const std::string& a = cfg_.address;
  if (a.rfind("tcp://", 0) == 0) {
    const auto colon = a.rfind(':');
    if (colon == std::string::npos || colon < 6) throw TrackerError("tracker address '" + a + "': expected tcp://HOST:PORT");
    const std::string host = a.substr(6, colon - 6), port = a.substr(colon + 1);
    asio::ip::tcp::resolver res(impl_->io);
    boost::system::error_code rec;
    const auto eps = res.resolve(host, port, rec);
    if (rec) throw TrackerError("tracker address '" + a + "': " + rec.message());
    impl_->tcp = std::make_unique<asio::ip::tcp::socket>(impl_->io);
    const auto ec = impl_->run_until(
        [&](auto h) { asio::async_connect(*impl_->tcp, eps, [h](const boost::system::error_code& e, const auto&) { h(e, 0); }); },
        deadline);
    if (ec == asio::error::timed_out) throw TrackerTimeout("tracker " + a + ": connect timed out");
    if (ec) throw TrackerDisconnected("tracker " + a + ": connect failed: " + ec.message());
    impl_->tcp->set_option(asio::ip::tcp::no_delay(true));
  } else if (a.rfind("serial:", 0) == 0) {
    impl_->is_serial = true;
    impl_->serial = std::make_unique<asio::serial_port>(impl_->io);
    boost::system::error_code ec;
    impl_->serial->open(a.substr(7), ec);
    if (ec) throw TrackerDisconnected("tracker " + a + ": cannot open: " + ec.message());
    impl_->serial->set_option(asio::serial_port::baud_rate(115200), ec);
  } else {
    throw TrackerError("tracker address '" + a + "': expected tcp://HOST:PORT or serial:/dev/...");
  }
  tracker::Request r;
  r.command = tracker::kCmdInitialize;
  request(r);
  r.command = tracker::kCmdSetUnits;
  r.units = {};  // mm, rad, Celsius, mbar, %RH
  request(r);
  r.command = tracker::kCmdSetMeasurementMode;
  r.meas_mode = tracker::kMmStationary;
  request(r);
  mode_ = tracker::kMmStationary;
  r.command = tracker::kCmdSetStationaryModeParams;
  request(r);
}

void TrackerClient::set_mode(tracker::MeasMode mode) {
  if (mode == mode_) return;
  tracker::Request r;
  r.command = tracker::kCmdSetMeasurementMode;
  r.meas_mode = mode;
  request(r);
  mode_ = mode;
}

void TrackerClient::point_at(const Vector3d& p) {
  tracker::Request r;
  r.command = tracker::kCmdPointLaser;
  for (int i = 0; i < 3; ++i) r.point[i] = p[i] * 1e3;  // mm, set at connect
  request(r);
}

void TrackerClient::reconnect() {
  auto backoff = cfg_.backoff_initial;
  for (int attempt = 1;; ++attempt) {
    try {
      ++stats_.reconnects;
      connect();
      return;
    } catch (const TrackerError&) {
      if (attempt >= cfg_.reconnect_attempts) throw;
      std::this_thread::sleep_for(backoff);
      backoff *= 2;
    }
  }
}

tracker::Reply TrackerClient::wait_reply(Clock::time_point deadline) {
  for (;;) {
    while (auto r = impl_->next()) {
      if (auto* e = std::get_if<tracker::ProtocolError>(&*r)) {
        ++stats_.protocol_errors;
        throw TrackerProtocolError("tracker: " + e->message);
      }
      const auto& rep = std::get<tracker::Reply>(*r);
      if (std::holds_alternative<tracker::UnknownPacket>(rep)) {
        ++stats_.unknown_packets;
        continue;
      }
      if (std::holds_alternative<tracker::StatusChangeEvent>(rep)) {
        ++stats_.status_events;
        continue;
      }
      return rep;
    }
    if (!impl_->read_some(deadline)) {
      ++stats_.timeouts;
      throw TrackerTimeout("tracker: no reply within " + std::to_string(cfg_.request_timeout.count()) + " ms");
    }
  }
}

namespace {
[[noreturn]] void throw_status(tracker::Command c, tracker::Status s) {
  const std::string what = "tracker: command " + std::to_string(c) + " failed with status " + std::to_string(s);
  if (s == tracker::kRsMeasurementStatusNotReady) throw TrackerBeamBroken(what + " (beam broken)");
  if (s == tracker::kRsWrongCurrentReflector) throw TrackerNoReflector(what + " (no reflector)");
  throw TrackerError(what);
}
}  // namespace

tracker::CommandReply TrackerClient::request(const tracker::Request& r) {
  if (!impl_->tcp && !impl_->serial) throw TrackerDisconnected("tracker: not connected");
  ++stats_.requests;
  const auto deadline = Clock::now() + cfg_.request_timeout;
  if (impl_->is_serial) {
    const std::string line = tracker::encode_request_line(r);
    impl_->write(line.data(), line.size(), deadline);
  } else {
    const auto b = tracker::encode_request(r);
    impl_->write(b.data(), b.size(), deadline);
  }
  for (;;) {
    const tracker::Reply rep = wait_reply(deadline);
    if (const auto* c = std::get_if<tracker::CommandReply>(&rep)) {
      if (c->command != r.command) continue;  // a stale answer to an earlier request
      if (c->status != tracker::kRsAllOk) throw_status(c->command, c->status);
      return *c;
    }
    if (const auto* e = std::get_if<tracker::ErrorReply>(&rep)) {
      if (e->command != r.command) continue;
      throw_status(e->command, e->status);
    }
    // A measurement result without a request for it: stale, skip.
  }
}

tracker::Reply TrackerClient::start_measurement() {
  tracker::Request r;
  r.command = tracker::kCmdStartMeasurement;
  request(r);
  const auto deadline = Clock::now() + cfg_.request_timeout;
  for (;;) {
    const tracker::Reply rep = wait_reply(deadline);
    if (std::holds_alternative<tracker::MeasResult>(rep) || std::holds_alternative<tracker::ProbeResult>(rep)) return rep;
    if (const auto* e = std::get_if<tracker::ErrorReply>(&rep)) {
      if (e->command == tracker::kCmdStartMeasurement) throw_status(e->command, e->status);
    }
  }
}

tracker::ProbeResult TrackerClient::measure_once_6d() {
  const tracker::Reply rep = start_measurement();
  const auto* m = std::get_if<tracker::ProbeResult>(&rep);
  if (!m) throw TrackerProtocolError("tracker: a 3D result where a 6-DoF one was asked for (measurement mode lost?)");
  if (m->status != tracker::kRsAllOk) throw_status(tracker::kCmdStartMeasurement, m->status);
  tracker::ProbeResult out = *m;
  for (double* v : {&out.x, &out.y, &out.z, &out.std_x, &out.std_y, &out.std_z, &out.std_total}) *v *= 1e-3;  // mm, set at connect
  return out;
}

tracker::MeasResult TrackerClient::measure_once() {
  for (;;) {
    const tracker::Reply rep = start_measurement();
    if (std::holds_alternative<tracker::ProbeResult>(rep)) {
      throw TrackerProtocolError("tracker: a 6-DoF result where a 3D one was asked for");
    }
    if (const auto* m = std::get_if<tracker::MeasResult>(&rep)) {
      if (m->status != tracker::kRsAllOk) throw_status(tracker::kCmdStartMeasurement, m->status);
      tracker::MeasResult out = *m;
      out.x *= 1e-3;  // the client set mm at connect
      out.y *= 1e-3;
      out.z *= 1e-3;
      out.std_x *= 1e-3;
      out.std_y *= 1e-3;
      out.std_z *= 1e-3;
      out.std_total *= 1e-3;
      return out;
    }
  }
}

TrackerMeasurement TrackerClient::measure(int n, double max_spread_m, int max_retries) {
  MeasureRequest r;
  r.readings = n;
  r.max_spread_m = max_spread_m;
  r.max_retries = max_retries;
  return measure(r);
}

TrackerMeasurement TrackerClient::measure(const MeasureRequest& req) {
  TrackerMeasurement out;
  const int n = std::max(1, req.readings);
  for (int attempt = 0;; ++attempt) {
    try {
      if (!impl_->tcp && !impl_->serial) reconnect();
      set_mode(req.six_dof ? tracker::kMm6DStationary : tracker::kMmStationary);
      if (req.aim_m) point_at(*req.aim_m);
      Vector3d sum = Vector3d::Zero(), sq = Vector3d::Zero(), var_reported = Vector3d::Zero();
      std::vector<Eigen::Quaterniond> rot;
      double rot_var_reported = 0;
      for (int i = 0; i < n; ++i) {
        Vector3d p, s;
        if (req.six_dof) {
          const auto m = measure_once_6d();
          p = {m.x, m.y, m.z};
          s = {m.std_x, m.std_y, m.std_z};
          rot.emplace_back(m.q0, m.q1, m.q2, m.q3);
          // The reported per-axis angle sigmas; their mean square is one axis' variance.
          rot_var_reported += (m.std_rx * m.std_rx + m.std_ry * m.std_ry + m.std_rz * m.std_rz) / 3.0;
        } else {
          const auto m = measure_once();
          p = {m.x, m.y, m.z};
          s = {m.std_x, m.std_y, m.std_z};
        }
        sum += p;
        sq += p.cwiseProduct(p);
        var_reported += s.cwiseProduct(s);
      }
      out.p_tracker_m = sum / n;
      out.spread_m.setZero();
      if (n > 1) {
        const Vector3d var = (sq / n - out.p_tracker_m.cwiseProduct(out.p_tracker_m)).cwiseMax(0.0) * (double(n) / (n - 1));
        out.spread_m = var.cwiseSqrt();
      }
      // The mean of n readings: each reading's reported variance over n.
      out.std_m = (var_reported / n / n).cwiseSqrt();
      out.has_orientation = req.six_dof;
      out.rot_spread_rad = out.rot_std_rad = 0;
      if (req.six_dof) {
        // The mean rotation: the sign-aligned quaternion sum, normalised (the readings lie
        // within milliradians of each other), and the readings' RMS angle from it.
        Eigen::Vector4d acc = Eigen::Vector4d::Zero();
        for (const auto& q : rot) acc += (q.coeffs().dot(rot.front().coeffs()) < 0 ? -1.0 : 1.0) * q.coeffs();
        out.q_tracker_probe = Eigen::Quaterniond(acc / acc.norm());
        double ss = 0;
        for (const auto& q : rot) ss += std::pow(q.angularDistance(out.q_tracker_probe), 2);
        if (n > 1) out.rot_spread_rad = std::sqrt(ss / (n - 1));
        out.rot_std_rad = std::sqrt(rot_var_reported / n / n);
      }
      out.readings = n;
      out.retries = attempt;
      if (out.spread_m.maxCoeff() > req.max_spread_m) {
        throw TrackerNoisy("tracker: spread " + std::to_string(out.spread_m.maxCoeff() * 1e6) + " um above the bound " +
                           std::to_string(req.max_spread_m * 1e6) + " um");
      }
      if (out.rot_spread_rad > req.max_rot_spread_rad) {
        throw TrackerNoisy("tracker: orientation spread " + std::to_string(out.rot_spread_rad * 1e3) + " mrad above the bound " +
                           std::to_string(req.max_rot_spread_rad * 1e3) + " mrad");
      }
      return out;
    } catch (const TrackerNoReflector&) {
      throw;  // retrying does not bring a reflector back
    } catch (const TrackerBeamBroken&) {
      if (attempt >= req.max_retries) throw;  // beam break: measure again
    } catch (const TrackerNoisy&) {
      if (attempt >= req.max_retries) throw;  // too much spread: measure again
    } catch (const TrackerError&) {
      // Lost connection, protocol error or timeout: the stream may be desynchronised, so
      // reconnect (with back-off, in the next attempt) before measuring again.
      if (attempt >= req.max_retries) throw;
      disconnect();
    }
    ++stats_.retries;
  }
}

}  // namespace pa10::drivers
