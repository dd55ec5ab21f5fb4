#pragma once
// Real-time scheduling for the calling thread, shared by the campaign and the real-time loop:
// SCHED_FIFO at a priority plus mlockall(MCL_CURRENT | MCL_FUTURE). The thread's previous
// policy and priority come back when the scope ends (locked memory stays locked: mlockall is
// per process and harmless to keep).
#include <string>

namespace pa10::runtime {

class RealtimeScope {
 public:
  explicit RealtimeScope(int priority);
  ~RealtimeScope();
  RealtimeScope(const RealtimeScope&) = delete;
  RealtimeScope& operator=(const RealtimeScope&) = delete;

  /// Both SCHED_FIFO and mlockall took effect.
  bool realtime() const { return why_not_.empty(); }
  /// What was refused and why (errno text), "" when real-time.
  const std::string& why_not() const { return why_not_; }

 private:
  int old_policy_ = 0;
  int old_priority_ = 0;
  bool restore_ = false;
  std::string why_not_;
};

}  // namespace pa10::runtime
