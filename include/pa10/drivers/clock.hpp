#pragma once
/// @file clock.hpp
/// The time seam of everything that runs in bus cycles (the PA10 driver, the controller
/// emulator, the runtime's loops): a monotonic clock that can also wait, and the one cycle pacer
/// built on it. The process's clock is CLOCK_MONOTONIC; tests and the embedded default run on a
/// simulated clock (pa10/vcan/sim.hpp) whose time moves only when someone waits, so every rule
/// counted in cycles is tested at the real 2 ms cycle without depending on the machine's
/// scheduling.
#include <chrono>

namespace pa10::drivers {

class Clock {
 public:
  virtual ~Clock() = default;
  /// Monotonic time since an arbitrary origin.
  virtual std::chrono::nanoseconds now() = 0;
  /// Return at `t` or later (at once when `t` has passed). Never throws, never allocates.
  virtual void sleep_until(std::chrono::nanoseconds t) = 0;
};

/// CLOCK_MONOTONIC with clock_nanosleep(TIMER_ABSTIME) (interrupted sleeps resume).
Clock& monotonic_clock();

/// Absolute-deadline pacing at a fixed period, the way every loop that streams the arm paces
/// itself. A cycle that ends after its successor should have started is an overrun; a loop more
/// than one period behind re-phases to now (instead of bursting cycles to catch up) and counts
/// the periods it skipped.
class Pacer {
 public:
  Pacer(Clock& clock, std::chrono::nanoseconds period) : clock_(&clock), period_(period) { restart(); }
  /// The next deadline is one period from now.
  void restart() { next_ = clock_->now(); }
  /// Sleep until the next deadline (see the class comment). Allocation-free.
  void wait() {
    next_ += period_;
    const auto now = clock_->now();
    if (now > next_) {
      ++overruns_;
      if (now > next_ + period_) {
        skipped_ += (now - next_) / period_;
        next_ = now;
      }
    }
    clock_->sleep_until(next_);
  }
  Clock& clock() const { return *clock_; }
  std::chrono::nanoseconds period() const { return period_; }
  long overruns() const { return overruns_; }
  long skipped() const { return skipped_; }

 private:
  Clock* clock_;
  std::chrono::nanoseconds period_;
  std::chrono::nanoseconds next_{0};
  long overruns_ = 0, skipped_ = 0;
};

}  // namespace pa10::drivers
