#pragma once
// The fault soak: campaign passes while a seeded injector sends faults to the controller
// emulator (CAN drops, corruption, bus-off, late / out-of-range / out-of-sequence feedback) and
// to the tracker emulator (beam breaks, no reflector, disconnects) through the emulators' test
// hook (docs/can-protocol.md). Every fault that stops the arm ends that campaign run (held,
// servo off); the soak resumes it. At the end every point of every pass must be in the file
// exactly once, and every run that ended early is attributed to an injected fault or counted as
// spontaneous.
//
// Two rigs: over SocketCAN against the emulator processes (the vcan integration test, real
// time), or `--can loopback`: pa10cal's embedded arm on simulated time, where the injector is an
// event of the simulation (deterministic for a seed) and the whole bus can be written as a
// candump log for the capture check.
#include "pa10/runtime/campaign.hpp"
#include "pa10/experiments/embedded.hpp"

#include <map>
#include <string>

namespace pa10::experiments {

struct SoakOptions {
  runtime::CampaignOptions campaign;  ///< run: can, tracker, cycle_us, velocities
  EmbeddedOptions embedded;           ///< with can = loopback
  int faults = 1000;            ///< faults to inject
  unsigned seed = 1;
  int min_gap_cycles = 8, max_gap_cycles = 30;  ///< streamed cycles between two injections
  double tracker_share = 0.3;   ///< fraction of the faults that go to the tracker
  double max_seconds = 3600;    ///< give up (error) after this long
  std::string capture_path;     ///< loopback: every frame on the bus, candump -L format
  bool quiet = false;
};

struct SoakResult {
  int injected = 0, injected_can = 0, injected_tracker = 0;
  std::map<std::string, int> injected_by_kind;
  int runs = 0;                 ///< campaign runs (each fault that stops the arm ends one)
  std::map<std::string, int> stops_by_cause;  ///< why runs ended early (driver fault names)
  int attributed = 0;           ///< runs ended early with a fault of the same kind (CAN / tracker) injected during them
  int spontaneous = 0;          ///< runs ended early with none injected during them
  std::map<std::string, int> spontaneous_by_cause;
  int passes = 0, points_expected = 0, points_in_file = 0, lost = 0, duplicated = 0;
  double seconds = 0;
};

SoakResult run_soak(const RobotDescription& robot, const std::vector<runtime::CampaignPoint>& points, const std::string& out_csv,
                    const SoakOptions& o, const std::atomic<bool>& stop);
std::string format_soak(const SoakResult& r);

}  // namespace pa10::experiments
