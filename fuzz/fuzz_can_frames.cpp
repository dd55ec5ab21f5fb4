// libFuzzer harness: the PA10 driver's handling of whatever arrives on the bus (the CAN frame
// decoders of firmware_iface and the driver's rules), cycle by cycle, on a fake clock.
// Property checked besides no crash / sanitizer report: every target the driver puts on the bus
// is within the joint limits, whatever it received.
#include "pa10/drivers/pa10_driver.hpp"

#include <cstdint>
#include <cstdlib>
#include <cstring>

namespace {
using namespace pa10;

class FakeClock final : public drivers::Clock {
 public:
  std::chrono::nanoseconds now() override { return t; }
  void sleep_until(std::chrono::nanoseconds u) override { t = std::max(t, u); }
  std::chrono::nanoseconds t{1'000'000'000};
};

/// Frames from the fuzz input: per frame 11 bytes (id selector, dlc, 8 data, flags); flags bit 0
/// ends the cycle's frames, bit 1 makes it an error frame, bit 2 a bus-off one.
class FuzzBus final : public drivers::CanBus {
 public:
  FuzzBus(const std::uint8_t* d, std::size_t n, FakeClock& c) : d_(d), n_(n), clock_(c) {}
  void send(const fw::Frame& f) override { check(f); }
  std::optional<drivers::Received> receive(std::chrono::microseconds) override { return std::nullopt; }
  int try_receive(std::chrono::microseconds timeout, drivers::Received& out) noexcept override {
    if (cycle_end_ || pos_ + 11 > n_) {
      clock_.t += timeout;  // the wait passes
      return 0;
    }
    static constexpr std::uint32_t kIds[] = {fw::kIdTpdo1, fw::kIdTpdo2, fw::kIdTpdo3, fw::kIdEmcy, fw::kIdHeartbeat,
                                             fw::kIdSync,  fw::kIdRpdo1, fw::kIdNmt,   fw::kIdFaultInject};
    const std::uint8_t* p = d_ + pos_;
    pos_ += 11;
    out = {};
    out.frame.id = p[0] < 200 ? kIds[p[0] % std::size(kIds)] : (p[0] == 255 ? 0x7FFu : p[0]);
    out.frame.dlc = static_cast<std::uint8_t>(p[1] % 9);
    std::memcpy(out.frame.data.data(), p + 2, 8);
    out.error_frame = (p[10] & 2) != 0;
    out.bus_off = (p[10] & 4) != 0;
    out.timestamp = clock_.t;
    cycle_end_ = (p[10] & 1) != 0;
    return 1;
  }
  int try_send_batch(const fw::Frame* f, std::size_t n) noexcept override {
    for (std::size_t i = 0; i < n; ++i) check(f[i]);
    cycle_end_ = false;
    return 0;
  }
  void set_filters(const std::vector<std::uint32_t>&) override {}
  std::string name() const override { return "fuzz"; }
  bool exhausted() const { return pos_ + 11 > n_; }

 private:
  void check(const fw::Frame& f) {
    if (f.id != fw::kIdRpdo1 && f.id != fw::kIdRpdo2 && f.id != fw::kIdRpdo3) return;
    if (f.id == fw::kIdRpdo3) {
      if (std::abs(fw::to_rad(fw::decode_command(f).joint7_counts)) > 3.0 + 1e-3) std::abort();
      return;
    }
    for (auto c : fw::decode_positions(f).counts) {
      if (std::abs(fw::to_rad(c)) > 3.0 + 1e-3) std::abort();  // outside DriverOptions's limits
    }
  }
  const std::uint8_t* d_;
  std::size_t n_, pos_ = 0;
  FakeClock& clock_;
  bool cycle_end_ = false;
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FakeClock clock;
  FuzzBus bus(data, size, clock);
  drivers::DriverOptions cfg;  // limits +-3 rad
  drivers::Pa10Driver drv(bus, cfg, clock);
  drv.command(fw::cw::kEnableOperation);
  Vector7d q = JointVector::Zero(kNumJoints);
  for (int k = 0; k < 64 && !bus.exhausted(); ++k) {
    q[k % 7] += 0.004 * ((k % 3) - 1);
    (void)drv.cycle(q);
    clock.t += std::chrono::microseconds(500);
  }
  (void)drv.fault_message();
  drv.hold_and_shutdown();
  return 0;
}
