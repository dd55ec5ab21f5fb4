#include "campaign.hpp"

#include "embedded.hpp"
#include "realtime.hpp"
#include "trajectory.hpp"

#include "pa10/calib/robot_io.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/drivers/pa10_driver.hpp"
#include "pa10/drivers/tracker_client.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <future>
#include <filesystem>
#include <set>
#include <thread>

namespace pa10::tools {


CampaignResult run_campaign(const RobotDescription& robot, const std::vector<CampaignPoint>& points,
                            const std::string& out_csv, bool resume, const CampaignOptions& o,
                            const std::atomic<bool>& stop) {
  const auto t0 = std::chrono::steady_clock::now();
  CampaignResult res;
  // Resume: which points are already in the file.
  std::set<int> done;
  const bool exists = std::filesystem::exists(out_csv);
  if (exists && !resume) throw Error(out_csv + ": exists; use --resume to continue it or choose another --out");
  if (exists) {
    const auto t = calib::read_csv(out_csv);
    const int c = t.column("point_id");
    for (std::size_t r = 0; r < t.size(); ++r) done.insert(static_cast<int>(t.number(r, c)));
  }
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(out_csv.c_str(), exists ? "a" : "w"), &std::fclose);
  if (!file) throw FileError(out_csv, 0, "", "cannot open for writing");
  std::FILE* f = file.get();  // closed on every path out, an exception during set-up included
  if (!exists) {
    std::fprintf(f, "point_id,q1_rad,q2_rad,q3_rad,q4_rad,q5_rad,q6_rad,q7_rad,x_mm,y_mm,z_mm\n");
    std::fflush(f);
    ::fsync(::fileno(f));
  }
  // Buses, emulators, tracker.
  auto conn = connect_run(robot, o.can, o.tracker, o.twin_path, o.seed, o.max_velocity_rad_s, o.max_acceleration_rad_s2,
                          o.embedded_timing_cycles, true);
  const std::string& tracker_addr = conn.tracker;
  if (tracker_addr.empty()) throw Error("campaign: give --tracker (tcp://HOST:PORT or serial:/dev/…)");
  drivers::TrackerClientConfig tcfg;
  tcfg.address = tracker_addr;
  drivers::TrackerClient tracker(tcfg);
  // A tracker that drops the connection while it is being set up (power, network, a fault) is
  // asked again, with the client's back-off, before the campaign gives up.
  tracker.reconnect();
  const drivers::DriverConfig dcfg = run_driver_config(robot, o.can, o.cycle_us, o.embedded_timing_cycles);
  const auto cycle = dcfg.cycle_period;
  const double dt = static_cast<double>(cycle.count()) * 1e-6;
  drivers::Pa10Driver drv(*conn.bus, dcfg);
  // Real-time policy (ignore mode): SCHED_FIFO and locked memory when the system allows them;
  // the caller's scheduling comes back when the campaign returns.
  const RealtimeScope realtime(20);
  if (!realtime.realtime() && !o.quiet) {
    std::fprintf(stderr, "campaign: warning: %s; running anyway (real-time policy: ignore)\n", realtime.why_not().c_str());
  }
  drv.bring_up();
  struct StreamingFlag {
    std::atomic<bool>* f;
    explicit StreamingFlag(std::atomic<bool>* p) : f(p) {
      if (f) *f = true;
    }
    ~StreamingFlag() {
      if (f) *f = false;
    }
  } streaming_flag(o.streaming);
  using clock = std::chrono::steady_clock;
  auto next = clock::now();
  double worst_cycle_ms = 0, worst_gap_ms = 0;
  auto last_tick = clock::now();
  auto tick = [&](const Vector7d& q) {
    const auto c0 = clock::now();
    worst_gap_ms = std::max(worst_gap_ms, std::chrono::duration<double, std::milli>(c0 - last_tick).count());
    const auto s = drv.cycle(q);
    last_tick = clock::now();
    worst_cycle_ms = std::max(worst_cycle_ms, std::chrono::duration<double, std::milli>(last_tick - c0).count());
    next += cycle;
    std::this_thread::sleep_until(next);
    if (s == drivers::CycleStatus::kFaulted) {
      throw ArmFaulted(drv.fault(), "campaign: the arm faulted: " + drv.fault_message() + " (cycles " + std::to_string(drv.stats().cycles) +
                  ", missed " + std::to_string(drv.stats().missed) + ", late " + std::to_string(drv.stats().late) + "; worst cycle call " +
                  std::to_string(worst_cycle_ms) + " ms, worst gap between cycles " + std::to_string(worst_gap_ms) + " ms)");
    }
  };
  // Run `work` on another thread while this one keeps commanding `q` every cycle.
  auto while_cycling = [&](const Vector7d& q, const std::function<void()>& work) {
    auto fut = std::async(std::launch::async, work);
    while (fut.wait_for(std::chrono::seconds(0)) != std::future_status::ready) tick(q);
    fut.get();
  };
  const bool tty = ::isatty(2) && !o.quiet;
  int index = 0;
  try {
    for (const auto& pt : points) {
      ++index;
      if (done.count(pt.id)) {
        ++res.skipped;
        continue;
      }
      if (stop) {
        res.interrupted = true;
        break;
      }
      // Trajectory from the last target to this point, streamed at 2 ms.
      const Vector7d q0 = drv.last_target();
      const double T = quintic_duration(q0, pt.q_rad, o.max_velocity_rad_s, o.max_acceleration_rad_s2);
      const int n = static_cast<int>(std::ceil(T / dt));
      for (int k = 1; k <= n && !stop; ++k) {
        tick(q0 + quintic(static_cast<double>(k) / n) * (pt.q_rad - q0));
      }
      if (stop) {
        res.interrupted = true;
        break;
      }
      // Settle: feedback within settle_rad of the target for settle_cycles cycles.
      int still = 0;
      for (int k = 0; k < static_cast<int>(4.0 / dt) && still < o.settle_cycles; ++k) {  // at most 4 s
        tick(pt.q_rad);
        still = (drv.feedback().q_rad - pt.q_rad).cwiseAbs().maxCoeff() < o.settle_rad ? still + 1 : 0;
      }
      if (still < o.settle_cycles) {
        ++res.failed;
        continue;
      }
      // Measure while the arm keeps being commanded (the controller allows 3 cycles without a
      // command; a measurement with retries and reconnects takes longer than that).
      drivers::TrackerMeasurement m;
      bool ok = true;
      std::string why;
      while_cycling(pt.q_rad, [&] {
        try {
          m = tracker.measure(o.readings, o.max_spread_m, o.retries);
        } catch (const drivers::TrackerError& e) {
          ok = false;
          why = e.what();
        }
      });
      if (!ok && !o.quiet) std::fprintf(stderr, "\ncampaign: point %d not measured: %s\n", pt.id, why.c_str());
      if (!ok) {
        ++res.failed;
        continue;
      }
      const Vector7d qf = drv.feedback().q_rad;
      std::fprintf(f, "%d", pt.id);
      for (int j = 0; j < kNumJoints; ++j) std::fprintf(f, ",%.17g", qf[j]);
      for (int k = 0; k < 3; ++k) std::fprintf(f, ",%.17g", m.p_tracker_m[k] * 1e3);
      std::fprintf(f, "\n");
      // Durable before the arm moves on; fsync can take milliseconds, so the loop keeps cycling.
      while_cycling(pt.q_rad, [&] {
        std::fflush(f);
        ::fsync(::fileno(f));
      });
      res.rows.push_back({qf, m.p_tracker_m, 0});
      ++res.measured;
      if (!o.quiet) {
        const double el = std::chrono::duration<double>(clock::now() - t0).count();
        const double eta = el / index * static_cast<double>(points.size() - static_cast<std::size_t>(index));
        if (tty) {
          const int w = 30, d = static_cast<int>(30.0 * index / static_cast<double>(points.size()));
          std::fprintf(stderr, "\r[%s%s] %d/%zu  ETA %4.0f s", std::string(d, '#').c_str(), std::string(w - d, '.').c_str(), index,
                       points.size(), eta);
        } else if (index % 10 == 0 || index == static_cast<int>(points.size())) {
          std::fprintf(stderr, "campaign: %d/%zu points, ETA %.0f s\n", index, points.size(), eta);
        }
      }
    }
  } catch (...) {
    if (tty) std::fprintf(stderr, "\n");
    if (o.streaming) *o.streaming = false;
    drv.hold_and_shutdown();
    throw;
  }
  if (tty) std::fprintf(stderr, "\n");
  if (o.streaming) *o.streaming = false;
  drv.hold_and_shutdown();
  file.reset();
  res.seconds = std::chrono::duration<double>(clock::now() - t0).count();
  return res;
}

}  // namespace pa10::tools
