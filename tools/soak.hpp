#pragma once
// The fault soak: campaign passes over a SocketCAN bus while a seeded injector sends faults to the
// controller emulator (CAN drops, corruption, bus-off, late / out-of-range / out-of-sequence
// feedback) and to the tracker emulator (beam breaks, no reflector, disconnects) through the
// emulators' test hook (0x601, docs/can-protocol.md). Every fault that stops the arm ends that
// campaign run (held, servo off); the soak resumes it. At the end every point of every pass must
// be in the file exactly once.
#include "pa10/runtime/campaign.hpp"

#include <map>
#include <string>

namespace pa10::tools {

struct SoakOptions {
  runtime::CampaignOptions campaign;  ///< run: can (a SocketCAN interface), tracker, cycle_us, velocities
  int faults = 1000;            ///< faults to inject
  unsigned seed = 1;
  int min_gap_cycles = 8, max_gap_cycles = 30;  ///< streamed cycles between two injections
  double tracker_share = 0.3;   ///< fraction of the faults that go to the tracker
  double max_seconds = 3600;    ///< give up (error) after this long
  bool quiet = false;
};

struct SoakResult {
  int injected = 0, injected_can = 0, injected_tracker = 0;
  std::map<std::string, int> injected_by_kind;
  int runs = 0;                 ///< campaign runs (each fault that stops the arm ends one)
  std::map<std::string, int> stops_by_cause;  ///< why runs ended early (driver fault names)
  int passes = 0, points_expected = 0, points_in_file = 0, lost = 0, duplicated = 0;
  double seconds = 0;
};

SoakResult run_soak(const RobotDescription& robot, const std::vector<runtime::CampaignPoint>& points, const std::string& out_csv,
                    const SoakOptions& o, const std::atomic<bool>& stop);
std::string format_soak(const SoakResult& r);

}  // namespace pa10::tools
