// pa10cal drive: bring the arm up over CAN, stream a smooth joint motion at 2 ms, shut down;
// prints cycle statistics. The CAN integration tests drive the emulator with it.
#include "commands.hpp"
#include "pa10/runtime/session.hpp"
#include "pa10/compensator/stats.hpp"
#include "pa10/drivers/pa10_driver.hpp"
#include "pa10/firmware_iface/protocol.hpp"

#include <csignal>
#include <cmath>
#include <cstdio>
#include <memory>
#include <thread>

#include <sys/mman.h>

namespace pa10::tools {

CLI::App* add_drive(CLI::App& app, Action& run) {
  struct Opts {
    std::string can = "vcan0";
    double seconds = 10, amplitude_deg = 10;
    int feedback_timeout_us = 0;  // 0: 3/4 of the cycle
    int cycle_us = 2000;
  };
  auto o = std::make_shared<Opts>();
  auto* d = app.add_subcommand("drive",
                               "Bring the PA10 controller up over CAN, stream a smooth sinusoidal joint motion at 2 ms for "
                               "--seconds, hold and shut down. Prints cycle statistics; on any fault, holds the arm, names "
                               "the fault and exits 1.");
  d->add_option("--can", o->can, "SocketCAN interface")->capture_default_str();
  d->add_option("--seconds", o->seconds, "Duration of the motion")->capture_default_str();
  d->add_option("--amplitude-deg", o->amplitude_deg, "Amplitude per joint")->capture_default_str();
  d->add_option("--cycle-us", o->cycle_us, "Bus cycle (2000 on the PA10; longer only for slow test kernels such as UML)")
      ->check(CLI::Range(500, 100000))
      ->capture_default_str();
  d->add_option("--feedback-timeout-us", o->feedback_timeout_us, "Wait this long for a cycle's feedback (default 3/4 of the cycle)")
      ->check(CLI::Range(0, 99000));
  d->callback([o, &run] {
    run = [o] {
      auto bus = drivers::open_socketcan(o->can);
      drivers::DriverOptions cfg;
      cfg.lower_rad = Vector7d::Constant(-2.5);
      cfg.upper_rad = Vector7d::Constant(2.5);
      cfg.set_cycle(std::chrono::microseconds(o->cycle_us));
      if (o->feedback_timeout_us > 0) cfg.feedback_timeout = std::chrono::microseconds(o->feedback_timeout_us);
      if (cfg.feedback_timeout >= cfg.cycle_period) throw std::runtime_error("drive: --feedback-timeout-us must be shorter than the cycle");
      const double dt = o->cycle_us * 1e-6;
      runtime::ArmLink link;
      link.bus = bus.get();
      link.driver = cfg;
      link.joints = fw::kJoints;  // drive is the PA10's command
      // Everything the loop touches is allocated and paged in before the arm is enabled: a page
      // fault costs milliseconds under user-mode Linux, and the controller allows 3 cycles.
      const int n = static_cast<int>(o->seconds / dt);
      std::vector<double> periods(static_cast<std::size_t>(n) + 1, 0.0);
      periods.clear();
      if (::mlockall(MCL_CURRENT | MCL_FUTURE) != 0) std::fprintf(stderr, "drive: mlockall failed (not fatal)\n");
      runtime::ArmSession session(link);  // its guard holds and switches the arm off on every way out
      drivers::Arm& drv = session.arm();
      session.bring_up();
      const JointVector q0 = drv.position();
      auto prev = session.clock().now();
      int faulted_at = -1;
      const double A = o->amplitude_deg * 3.14159265358979 / 180.0;
      for (int k = 0; k < n; ++k) {
        const double t = k * dt;
        JointVector q = q0;
        // Smooth start: amplitude ramps over 1 s; 0.25 Hz sine per joint with phase offsets.
        const double ramp = std::min(1.0, t);
        for (int j = 0; j < drv.joints(); ++j) q[j] += ramp * ramp * A * std::sin(2 * 3.14159265358979 * 0.25 * t + j);
        const auto s = drv.cycle(q);
        const auto now = session.clock().now();
        if (k) periods.push_back(std::chrono::duration<double, std::micro>(now - prev).count());
        prev = now;
        if (s == drivers::CycleStatus::kFaulted) {
          faulted_at = k;
          break;
        }
        session.pacer().wait();
      }
      // (No I/O between enabling and streaming: the controller's watchdog allows 3 cycles.)
      std::printf("drive: operation enabled at q = [%s] rad\n", [&] {
        std::string s;
        for (int j = 0; j < drv.joints(); ++j) s += (j ? " " : "") + std::to_string(q0[j]).substr(0, 7);
        return s;
      }().c_str());
      const auto st = summarize(periods);
      std::printf("drive: %ld cycles, missed %ld, late %ld, refused %ld; period median %.1f us, p99 %.1f us, max %.1f us\n",
                  drv.stats().cycles, drv.stats().missed, drv.stats().late, drv.stats().refused, st.median, st.p99, st.max);
      if (faulted_at >= 0) {
        std::printf("drive: FAULT %s (cycle %d); holding\n", drv.fault_message().c_str(), faulted_at);
        std::fflush(stdout);
        session.shutdown();
        return 1;
      }
      session.shutdown();
      std::printf("drive: done, arm held and servo off\n");
      return 0;
    };
  });
  return d;
}

}  // namespace pa10::tools
