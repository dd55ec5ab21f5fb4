#include "pa10/experiments/soak.hpp"
#include "pa10/compensator/log.hpp"

#include "pa10/io/csv.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/drivers/can_bus.hpp"
#include "pa10/drivers/tracker_client.hpp"
#include "pa10/firmware_iface/protocol.hpp"
#include "pa10/vcan/controller_emulator.hpp"
#include "pa10/vcan/sim.hpp"
#include "pa10/vcan/tracker_emulator.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <thread>

namespace pa10::experiments {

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

/// The faults, in the order a seed gives them, and what has been injected so far.
class Injector {
 public:
  Injector(const SoakOptions& o, SoakResult& res) : o_(o), res_(res), rng_(o.seed), gap_(o.min_gap_cycles, o.max_gap_cycles) {}
  int next_gap() { return gap_(rng_); }
  /// The next fault's frame for the test hook (kind, count, parameter); `kind` set to its entry.
  fw::Frame next(const Kind*& kind) {
    const bool trk = u_(rng_) < o_.tracker_share;
    kind = trk ? &kTrackerKinds[rng_() % std::size(kTrackerKinds)] : &kCanKinds[rng_() % std::size(kCanKinds)];
    const int param = kind->param < 0 ? 15 * o_.campaign.run.cycle_us / 1000 : kind->param;
    fw::Frame f{fw::kIdFaultInject, 8, {}};
    f.data[0] = static_cast<std::uint8_t>(kind->tracker ? fw::kInjectTrackerBase + kind->code : kind->code);
    f.data[1] = static_cast<std::uint8_t>(kind->count & 0xff);
    f.data[2] = static_cast<std::uint8_t>(kind->count >> 8);
    f.data[3] = static_cast<std::uint8_t>(param & 0xff);
    f.data[4] = static_cast<std::uint8_t>(param >> 8);
    return f;
  }
  void count(const Kind& k) {
    std::lock_guard<std::mutex> l(m_);
    ++res_.injected_by_kind[k.name];
    ++(k.tracker ? tracker_ : can_);
  }
  int total() const { return can_.load() + tracker_.load(); }
  int can() const { return can_.load(); }
  int tracker() const { return tracker_.load(); }
  bool done() const { return total() >= o_.faults; }

 private:
  const SoakOptions& o_;
  SoakResult& res_;
  std::mutex m_;
  std::mt19937_64 rng_;
  std::uniform_int_distribution<int> gap_;
  std::uniform_real_distribution<double> u_{0.0, 1.0};
  std::atomic<int> can_{0}, tracker_{0};
};

/// On simulated time: an event of the simulation, one cycle apart, that counts streamed cycles
/// and injects when the gap is over (through its own endpoint on the bus, as cansend would; a
/// tracker fault also goes straight to the in-process tracker emulator).
class SimInjector final : public vcan::SimSource {
 public:
  SimInjector(EmbeddedArm& arm, Injector& inj, const std::atomic<bool>& streaming, std::chrono::nanoseconds cycle)
      : arm_(arm), inj_(inj), streaming_(streaming), cycle_(cycle), bus_(arm.sim_hub()->endpoint("injector")) {
    countdown_ = inj_.next_gap();
    next_ = arm_.sim_clock()->now() + cycle_;
    arm_.sim_clock()->add(*this);
  }
  ~SimInjector() override { arm_.sim_clock()->remove(*this); }
  std::chrono::nanoseconds next_due() const override { return next_; }
  void run_due(std::chrono::nanoseconds now) override {
    next_ = inj_.done() ? std::chrono::nanoseconds::max() : now + cycle_;
    if (inj_.done() || !streaming_) return;
    if (--countdown_ > 0) return;
    const Kind* k = nullptr;
    const fw::Frame f = inj_.next(k);
    bus_->send(f);
    if (k->tracker) arm_.tracker()->inject(static_cast<vcan::TrackerFault>(k->code), k->count, k->param);
    inj_.count(*k);
    countdown_ = inj_.next_gap();
  }

 private:
  EmbeddedArm& arm_;
  Injector& inj_;
  const std::atomic<bool>& streaming_;
  std::chrono::nanoseconds cycle_, next_{0};
  std::unique_ptr<drivers::CanBus> bus_;
  int countdown_ = 0;
};

/// candump -L lines of every frame on the simulated bus.
class SimCapture {
 public:
  SimCapture(vcan::SimCanHub& hub, const std::string& path) : f_(std::fopen(path.c_str(), "w")) {
    if (!f_) throw FileError(path, 0, "", "cannot open for writing");
    bus_ = hub.endpoint("capture", [this](const drivers::Received& r) {
      const double t = static_cast<double>(r.timestamp.count()) * 1e-9;
      if (fw::is_extended(r.frame.id)) {  // candump: 8 hex digits for a 29-bit identifier
        std::fprintf(f_, "(%.6f) vcan0 %08X#", t, r.frame.id & fw::kExtendedMask);
      } else {
        std::fprintf(f_, "(%.6f) vcan0 %03X#", t, r.frame.id);
      }
      for (int i = 0; i < r.frame.dlc; ++i) std::fprintf(f_, "%02X", r.frame.data[static_cast<std::size_t>(i)]);
      std::fputc('\n', f_);
    });
  }
  ~SimCapture() {
    bus_.reset();
    std::fclose(f_);
  }

 private:
  std::FILE* f_;
  std::unique_ptr<drivers::CanBus> bus_;
};
}  // namespace

SoakResult run_soak(const RobotDescription& robot, const std::vector<runtime::CampaignPoint>& points, const std::string& out_csv,
                    const SoakOptions& o, const std::atomic<bool>& stop) {
  if (points.empty()) throw Error("soak: no points");
  const bool sim = o.campaign.run.can == "loopback";
  if (sim && o.embedded.wall_clock) throw Error("soak: --can loopback runs on simulated time (--clock sim)");
  if (!sim && o.campaign.run.tracker.empty()) throw Error("soak: give --tracker tcp://HOST:PORT of the tracker emulator process");
  if (!o.capture_path.empty() && !sim) throw Error("soak: --capture is for --can loopback (over SocketCAN record with candump)");
  const auto t0 = std::chrono::steady_clock::now();
  SoakResult res;
  std::atomic<bool> streaming{false}, done{false};
  Injector inj(o, res);
  runtime::CampaignOptions co = o.campaign;
  co.streaming = &streaming;
  co.run.quiet = true;
  // The rig: the embedded arm on simulated time (one for the whole soak: the controller lives on
  // across runs, as a real one does), or the emulator processes over SocketCAN.
  std::unique_ptr<EmbeddedArm> arm;
  std::unique_ptr<SimCapture> capture;
  std::unique_ptr<SimInjector> sim_injector;
  std::thread injector;
  if (sim) {
    EmbeddedOptions eo = o.embedded;
    eo.sim_pace = 0;  // as fast as it computes
    arm = std::make_unique<EmbeddedArm>(robot, co.run, eo, true);
    if (!o.capture_path.empty()) capture = std::make_unique<SimCapture>(*arm->sim_hub(), o.capture_path);
    sim_injector = std::make_unique<SimInjector>(*arm, inj, streaming, arm->link().driver.cycle_period);
  } else {
    // Its own socket on the bus; counts the streamed cycles by the driver's SYNC frames while the
    // arm is enabled (not by the clock: a guest kernel that is slow or stalls then streams fewer
    // cycles than the wall clock says, and the gaps would shrink in the driver's own cycles).
    injector = std::thread([&] {
      auto bus = drivers::open_socketcan(o.campaign.run.can);
      bus->set_filters({fw::kIdSync});
      const auto cycle = std::chrono::microseconds(o.campaign.run.cycle_us);
      while (!done && !inj.done()) {
        const int g = inj.next_gap();
        for (int k = 0; k < g && !done;) {
          std::optional<drivers::Received> r;
          try {
            r = bus->receive(4 * cycle);
          } catch (const drivers::CanError&) {  // (a bus-off injected by the soak itself): wait a cycle
            std::this_thread::sleep_for(cycle);
          }
          if (r && !r->error_frame && r->frame.id == fw::kIdSync && streaming) ++k;
        }
        if (done || !streaming) continue;
        const Kind* kd = nullptr;
        const fw::Frame f = inj.next(kd);
        bus->send(f);
        inj.count(*kd);
      }
    });
  }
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
          throw Error("soak: gave up after " + std::to_string(o.max_seconds) + " s (" + std::to_string(inj.total()) + " faults injected)");
        }
        ++res.runs;
        const int can0 = inj.can(), trk0 = inj.tracker();
        std::string cause;
        bool tracker_cause = false;
        try {
          runtime::CampaignResult r;
          if (sim) {
            r = runtime::run_campaign(pts, out_csv, true, arm->link(), co, stop);
          } else {
            const auto link = runtime::open_socketcan_link(robot, co.run);
            r = runtime::run_campaign(pts, out_csv, true, link.link, co, stop);
          }
          if (r.interrupted) break;
          if (r.failed == 0) break;
          cause = "points not measured (tracker faults beyond the retries)";
          tracker_cause = true;
        } catch (const drivers::TrackerError& e) {
          cause = std::string("tracker: ") + e.what();
          tracker_cause = true;
        } catch (const drivers::CanError& e) {
          cause = std::string("CAN error: ") + e.what();
        } catch (const runtime::ArmFaulted& e) {
          cause = std::string(drivers::to_string(e.fault()));
        } catch (const Error& e) {
          cause = e.what();
        }
        // Bring-up failures carry the text of the fault: count them by the fault's name.
        if (cause.rfind("CAN error: PA10 bring-up", 0) == 0) {
          const auto c = cause.find(": ", 22);
          cause = "bring-up: " + cause.substr(c == std::string::npos ? 0 : c + 2, cause.find(':', c + 2) - (c + 2));
        }
        ++res.stops_by_cause[cause];
        const bool injected_during = tracker_cause ? inj.tracker() > trk0 : inj.can() > can0;
        if (injected_during) {
          ++res.attributed;
        } else {
          ++res.spontaneous;
          ++res.spontaneous_by_cause[cause];
        }
        // A run that stops before streaming again and again is a broken set-up, not a fault.
        consecutive_same = cause == last_cause ? consecutive_same + 1 : 1;
        last_cause = cause;
        if (consecutive_same >= 20) throw Error("soak: 20 runs in a row ended with: " + cause);
        if (!sim) std::this_thread::sleep_for(std::chrono::milliseconds(50));
        if (!o.quiet) {
          const std::string detail = "pass " + std::to_string(pass + 1) + ", " + std::to_string(res.runs) + " runs";
          log::progress({"soak", static_cast<double>(inj.total()), static_cast<double>(o.faults), "faults injected", detail});
        }
      }
      res.passes = pass + 1;
      if (inj.done()) break;
    }
  } catch (const std::exception& e) {
    error = e.what();
  }
  done = true;
  if (injector.joinable()) injector.join();
  sim_injector.reset();
  capture.reset();
  if (!o.quiet) log::progress({"soak", static_cast<double>(inj.total()), static_cast<double>(o.faults), "faults injected", "", -1, true});
  if (!error.empty()) throw Error(error);
  res.injected_can = inj.can();
  res.injected_tracker = inj.tracker();
  res.injected = inj.total();
  // Every point of every pass exactly once.
  res.points_expected = res.passes * P;
  std::map<int, int> seen;
  if (std::filesystem::exists(out_csv)) {
    const auto t = io::read_csv(out_csv);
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
  char b[160];
  std::snprintf(b, sizeof b, "soak: stops attributed to an injected fault %d, spontaneous %d (%.1f %% of %d runs)\n", r.attributed,
                r.spontaneous, r.runs ? 100.0 * r.spontaneous / r.runs : 0.0, r.runs);
  s << b;
  for (const auto& [k, n] : r.spontaneous_by_cause) s << "  spontaneous " << k << ": " << n << "\n";
  s << "soak: " << r.passes << " passes, " << r.points_expected << " points expected, " << r.points_in_file << " rows in the file, "
    << r.lost << " lost, " << r.duplicated << " measured twice\n";
  return s.str();
}

}  // namespace pa10::experiments
