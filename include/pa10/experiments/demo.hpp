#pragma once
// The one-command demo (`pa10cal demo`) on the embedded default: a campaign on the 100-point
// teaching grid, every method calibrated on it, Trials 1-3 executed by the real-time loop with
// each method's compensation and measured, ISO 9283 before and after the shipped compensation,
// the observability experiment for 8 points, and the report folder (index.html with its plots).
#include "pa10/compensator/robot.hpp"
#include "pa10/experiments/embedded.hpp"
#include "pa10/runtime/campaign.hpp"

#include <atomic>
#include <functional>
#include <optional>
#include <string>

namespace pa10::experiments {

struct DemoOptions {
  std::string report_dir = "report";
  /// The demo's arm, with the twin's errors on it; empty: the twin file's own robot (the PA10-7C).
  std::optional<RobotDescription> robot;
  /// ISO 9283 cycles before and after the shipped compensation (fewer than 2: skipped).
  int iso_cycles = 10;
  /// The bus and the tracker (`run`: loopback for the embedded emulators), the speeds.
  runtime::CampaignOptions campaign;
  EmbeddedOptions embedded;
};

struct DemoResult {
  bool interrupted = false;  ///< `stop` was raised: nothing after the step it interrupted
  std::string report;        ///< the page (DIR/index.html)
  bool plots = false;        ///< gnuplot drew the figures
};

/// Where the demo's text goes (the tables and its progress lines, as it prints them).
using TextSink = std::function<void(const std::string&)>;

/// The whole demo; `stop` interrupts it between moves (the arm held, switched off).
DemoResult run_demo(const DemoOptions& o, const TextSink& out, const std::atomic<bool>& stop);

}  // namespace pa10::experiments
