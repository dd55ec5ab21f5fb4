#pragma once
/// @file can_bus.hpp
/// A CAN bus endpoint: SocketCAN (raw socket on Boost.Asio, kernel timestamps, receive filters,
/// error frames) or an in-process loopback hub (unit tests, the embedded default).
#include "pa10/compensator/errors.hpp"
#include "pa10/firmware_iface/protocol.hpp"

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace pa10::drivers {

/// A CAN interface could not be opened or used (outside the cycle; the cycle reports faults).
class CanError : public Error {
 public:
  using Error::Error;
};

struct Received {
  fw::Frame frame;
  std::chrono::nanoseconds timestamp{0};  ///< kernel receive time (SocketCAN) or steady clock
  bool error_frame = false;               ///< a CAN error frame (frame.id holds the error class)
  bool bus_off = false;                   ///< the error frame reports bus-off
};

class CanBus {
 public:
  virtual ~CanBus() = default;
  /// Send one frame; throws CanError on a failed write (the message names the interface).
  virtual void send(const fw::Frame& f) = 0;
  /// Send several frames in order (SocketCAN: one sendmmsg system call).
  virtual void send_batch(const fw::Frame* frames, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) send(frames[i]);
  }
  /// Next frame, or nullopt after `timeout`. Throws CanError on a failed read.
  virtual std::optional<Received> receive(std::chrono::microseconds timeout) = 0;
  /// The bus cycle's path (the driver's cycle calls only these two): never throws, never sleeps
  /// beyond `timeout`, never allocates (SocketCAN and the in-process buses). 0 when every frame
  /// was handed to the bus, else an errno value (ENOBUFS: transmit queue full; EIO: any other
  /// failure of a bus that only throws); frames after the first failed one were not sent.
  virtual int try_send_batch(const fw::Frame* frames, std::size_t n) noexcept;
  /// 1 with the next frame in `out`, 0 after `timeout` without one, or -errno on a failed read.
  virtual int try_receive(std::chrono::microseconds timeout, Received& out) noexcept;
  /// Accept only these identifiers (empty: all). Error frames always pass.
  virtual void set_filters(const std::vector<std::uint32_t>& ids) = 0;
  virtual std::string name() const = 0;
};

/// Raw SocketCAN on `ifname` (e.g. "vcan0"). Throws CanError naming the interface if the kernel
/// has no CAN or the interface does not exist.
std::unique_ptr<CanBus> open_socketcan(const std::string& ifname);

/// An in-process bus: every endpoint sees every frame the others send.
class LoopbackHub : public std::enable_shared_from_this<LoopbackHub> {
 public:
  static std::shared_ptr<LoopbackHub> create();
  std::unique_ptr<CanBus> endpoint(const std::string& name = "loopback");
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

/// "loopback" is not accepted here (it needs a hub); anything else is a SocketCAN interface.
std::unique_ptr<CanBus> open_bus(const std::string& spec, const std::shared_ptr<LoopbackHub>& hub = nullptr);

}  // namespace pa10::drivers
