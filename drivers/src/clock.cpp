#include "pa10/drivers/clock.hpp"

#include <cerrno>
#include <ctime>

namespace pa10::drivers {
namespace {
class MonotonicClock final : public Clock {
 public:
  std::chrono::nanoseconds now() override {
    timespec ts{};
    ::clock_gettime(CLOCK_MONOTONIC, &ts);
    return std::chrono::seconds(ts.tv_sec) + std::chrono::nanoseconds(ts.tv_nsec);
  }
  void sleep_until(std::chrono::nanoseconds t) override {
    const auto s = std::chrono::duration_cast<std::chrono::seconds>(t);
    const timespec ts{static_cast<time_t>(s.count()), static_cast<long>((t - s).count())};
    while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
  }
};
}  // namespace

Clock& monotonic_clock() {
  static MonotonicClock c;
  return c;
}

}  // namespace pa10::drivers
