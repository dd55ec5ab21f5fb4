#include "pa10/runtime/realtime.hpp"

#include <cerrno>
#include <cstring>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

namespace pa10::runtime {

RealtimeScope::RealtimeScope(int priority) {
  sched_param old{};
  restore_ = ::pthread_getschedparam(::pthread_self(), &old_policy_, &old) == 0;
  old_priority_ = old.sched_priority;
  sched_param sp{};
  sp.sched_priority = priority;
  const int e1 = ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &sp);
  const int e2 = ::mlockall(MCL_CURRENT | MCL_FUTURE) == 0 ? 0 : errno;
  if (e1) why_not_ += "SCHED_FIFO priority " + std::to_string(priority) + " refused (" + std::strerror(e1) + ")";
  if (e2) why_not_ += std::string(why_not_.empty() ? "" : "; ") + "mlockall refused (" + std::strerror(e2) + ")";
}

RealtimeScope::~RealtimeScope() {
  if (!restore_) return;
  sched_param sp{};
  sp.sched_priority = old_priority_;
  (void)::pthread_setschedparam(::pthread_self(), old_policy_, &sp);
}

}  // namespace pa10::runtime
