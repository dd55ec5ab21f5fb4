#include "soak.hpp"

#include "pa10/calib/csv.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/drivers/can_bus.hpp"
#include "pa10/drivers/tracker_client.hpp"
#include "pa10/firmware_iface/protocol.hpp"
#include "pa10/vcan/controller_emulator.hpp"
#include "pa10/vcan/tracker_emulator.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <random>
#include <set>
#include <sstream>
#include <thread>

namespace pa10::tools {

namespace {
struct Kind {
  const char* name;
  bool tracker;
  int code, count, param;  ///< param < 0: 1.5 cycles of delay in 100 us units
};
// Every CAN kind is one the driver must stop the arm for (a drop of 5 > 3 missed cycles, …).
constexpr Kind kCanKinds[] = {
    {"can-drop-5", false, static_cast<int>(vcan::InjectedFault::kDrop), 5, 0},
    {"can-late-40", false, static_cast<int>(vcan::InjectedFault::kDelay), 40, -1},
    {"can-corrupt-dlc", false, static_cast<int>(vcan::InjectedFault::kCorrupt), 1, 0},
    {"can-bus-off-10", false, static_cast<int>(vcan::InjectedFault::kBusOff), 10, 0},
    {"can-out-of-range", false, static_cast<int>(vcan::InjectedFault::kOutOfRange), 1, 0},
    {"can-wrong-sequence", false, static_cast<int>(vcan::InjectedFault::kWrongSequence), 1, 0},
};
constexpr Kind kTrackerKinds[] = {
    {"tracker-beam-break", true, static_cast<int>(vcan::TrackerFault::kBeamBreak), 1, 0},
    {"tracker-beam-break-2", true, static_cast<int>(vcan::TrackerFault::kBeamBreak), 2, 0},
    {"tracker-no-reflector", true, static_cast<int>(vcan::TrackerFault::kNoReflector), 1, 0},
    {"tracker-disconnect", true, static_cast<int>(vcan::TrackerFault::kDisconnect), 1, 0},
};
}  // namespace

SoakResult run_soak(const RobotDescription& robot, const std::vector<runtime::CampaignPoint>& points, const std::string& out_csv,
                    const SoakOptions& o, const std::atomic<bool>& stop) {
  if (o.campaign.run.can == "loopback") throw Error("soak: needs a SocketCAN bus with the emulators as processes (e.g. --can vcan0)");
  if (points.empty()) throw Error("soak: no points");
  const auto t0 = std::chrono::steady_clock::now();
  SoakResult res;
  std::atomic<bool> streaming{false}, done{false};
  std::atomic<int> injected{0};
  std::mutex m;
  // The injector: its own socket on the bus; counts streamed cycles by the clock while the arm
  // is enabled, then sends one fault.
  std::thread injector([&] {
    auto bus = drivers::open_socketcan(o.campaign.run.can);
    std::mt19937_64 rng(o.seed);
    std::uniform_int_distribution<int> gap(o.min_gap_cycles, o.max_gap_cycles);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const auto cycle = std::chrono::microseconds(o.campaign.run.cycle_us);
    while (!done && injected < o.faults) {
      const int g = gap(rng);
      for (int k = 0; k < g && !done;) {
        std::this_thread::sleep_for(cycle);
        if (streaming) ++k;
      }
      if (done || !streaming) continue;
      const bool trk = u(rng) < o.tracker_share;
      const Kind& kd = trk ? kTrackerKinds[rng() % std::size(kTrackerKinds)] : kCanKinds[rng() % std::size(kCanKinds)];
      const int param = kd.param < 0 ? 15 * o.campaign.run.cycle_us / 1000 : kd.param;
      fw::Frame f{fw::kIdFaultInject, 8, {}};
      f.data[0] = static_cast<std::uint8_t>(kd.tracker ? fw::kInjectTrackerBase + kd.code : kd.code);
      f.data[1] = static_cast<std::uint8_t>(kd.count & 0xff);
      f.data[2] = static_cast<std::uint8_t>(kd.count >> 8);
      f.data[3] = static_cast<std::uint8_t>(param & 0xff);
      f.data[4] = static_cast<std::uint8_t>(param >> 8);
      bus->send(f);
      std::lock_guard<std::mutex> l(m);
      ++injected;
      ++res.injected_by_kind[kd.name];
      ++(kd.tracker ? res.injected_tracker : res.injected_can);
    }
  });
  runtime::CampaignOptions co = o.campaign;
  co.streaming = &streaming;
  co.run.quiet = true;
  std::filesystem::remove(out_csv);
  const int P = static_cast<int>(points.size());
  std::string error, last_cause;
  int consecutive_same = 0;
  try {
    for (int pass = 0; !stop; ++pass) {
      std::vector<runtime::CampaignPoint> pts = points;
      for (int i = 0; i < P; ++i) pts[static_cast<std::size_t>(i)].id = pass * P + i;
      for (;;) {  // until every point of this pass is in the file
        if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > o.max_seconds) {
          throw Error("soak: gave up after " + std::to_string(o.max_seconds) + " s (" + std::to_string(injected.load()) + " faults injected)");
        }
        ++res.runs;
        std::string cause;
        try {
          const auto link = runtime::open_socketcan_link(robot, co.run);
          const auto r = runtime::run_campaign(pts, out_csv, true, link.link, co, stop);
          if (r.interrupted) break;
          if (r.failed == 0) break;
          cause = "points not measured (tracker faults beyond the retries)";
        } catch (const drivers::CanError& e) {
          cause = std::string("CAN error: ") + e.what();
        } catch (const drivers::TrackerError& e) {
          cause = std::string("tracker: ") + e.what();
        } catch (const runtime::ArmFaulted& e) {
          cause = std::string(drivers::to_string(e.fault()));
        } catch (const Error& e) {
          cause = e.what();
        }
        ++res.stops_by_cause[cause];
        // A run that stops before streaming again and again is a broken set-up, not a fault.
        consecutive_same = cause == last_cause ? consecutive_same + 1 : 1;
        last_cause = cause;
        if (consecutive_same >= 20) throw Error("soak: 20 runs in a row ended with: " + cause);
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        if (!o.quiet) {
          std::fprintf(stderr, "\rsoak: pass %d, %d/%d faults injected, %d runs   ", pass + 1, injected.load(), o.faults, res.runs);
        }
      }
      res.passes = pass + 1;
      if (injected >= o.faults) break;
    }
  } catch (const std::exception& e) {
    error = e.what();
  }
  done = true;
  injector.join();
  if (!o.quiet) std::fprintf(stderr, "\n");
  if (!error.empty()) throw Error(error);
  res.injected = injected;
  // Every point of every pass exactly once.
  res.points_expected = res.passes * P;
  std::map<int, int> seen;
  if (std::filesystem::exists(out_csv)) {
    const auto t = calib::read_csv(out_csv);
    const int c = t.column("point_id");
    for (std::size_t r = 0; r < t.size(); ++r) ++seen[static_cast<int>(t.number(r, c))];
    res.points_in_file = static_cast<int>(t.size());
  }
  for (int id = 0; id < res.points_expected; ++id) {
    const auto it = seen.find(id);
    if (it == seen.end()) {
      ++res.lost;
    } else if (it->second > 1) {
      res.duplicated += it->second - 1;
    }
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

std::string format_soak(const SoakResult& r) {
  std::ostringstream s;
  s << "soak: " << r.injected << " faults injected (" << r.injected_can << " CAN, " << r.injected_tracker << " tracker) in " << r.seconds
    << " s\n";
  for (const auto& [k, n] : r.injected_by_kind) s << "  injected " << k << ": " << n << "\n";
  s << "soak: " << r.runs << " campaign runs; runs ended by a fault (arm held, servo off, resumed):\n";
  for (const auto& [k, n] : r.stops_by_cause) s << "  " << k << ": " << n << "\n";
  s << "soak: " << r.passes << " passes, " << r.points_expected << " points expected, " << r.points_in_file << " rows in the file, "
    << r.lost << " lost, " << r.duplicated << " measured twice\n";
  return s.str();
}

}  // namespace pa10::tools
