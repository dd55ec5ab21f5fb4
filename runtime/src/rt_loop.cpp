#include "pa10/runtime/rt_loop.hpp"
#include "pa10/compensator/log.hpp"

#include "pa10/runtime/realtime.hpp"
#include "pa10/runtime/trajectory.hpp"
#include "pa10/io/csv.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/drivers/pa10_driver.hpp"
#include "pa10/drivers/tracker_client.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <sstream>
#include <thread>

namespace pa10::runtime {

// ---------------------------------------------------------------------------------------------
// The loop

namespace {


void prefault_stack() {
  // Touch the stack the loop will use, so that no page fault happens inside it (libfranka and
  // the RT-preempt guides do the same).
  volatile unsigned char buf[256 * 1024];
  for (std::size_t i = 0; i < sizeof buf; i += 4096) buf[i] = 0;
}



void write_log(const std::string& path, const std::vector<CycleRecord>& ring, std::size_t n, int joints) {
  io::CsvWriter w(path, [joints] {
    std::vector<std::string> c{"t_s", "period_us", "compensator_us", "compensator_status", "driver_status", "program_t_s", "x_mm", "y_mm", "z_mm"};
    for (int j = 1; j <= joints; ++j) c.push_back("q" + std::to_string(j) + "_cmd_rad");
    for (int j = 1; j <= joints; ++j) c.push_back("q" + std::to_string(j) + "_fb_rad");
    return c;
  }());
  w.comment("pa10cal real-time loop log: one row per bus cycle (the last " + std::to_string(ring.size()) + " cycles at most)");
  const std::size_t cap = ring.size();
  const std::size_t first = n > cap ? n - cap : 0;
  std::vector<double> row;
  for (std::size_t k = first; k < n; ++k) {
    const auto& r = ring[k % cap];
    row = {static_cast<double>(r.t_ns) * 1e-9, r.period_ns * 1e-3, r.compensator_ns * 1e-3, static_cast<double>(r.compensator_status),
           static_cast<double>(r.driver_status), static_cast<double>(r.program_t_s)};
    for (float x : r.target_m) row.push_back(static_cast<double>(x) * 1e3);
    for (int j = 0; j < joints; ++j) row.push_back(static_cast<double>(r.q_cmd_rad[j]));
    for (int j = 0; j < joints; ++j) row.push_back(static_cast<double>(r.q_fb_rad[j]));
    w.row(row);
  }
  w.sync();
}

/// The waypoints that are measurement stops.
std::vector<std::size_t> stop_indices(const CartesianProgram& program) {
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < program.waypoints.size(); ++i) {
    if (program.waypoints[i].measure) idx.push_back(i);
  }
  return idx;
}

/// Without real-time scheduling: refused (enforce) or said (ignore).
void apply_policy(const RealtimeScope& realtime, const RtOptions& o) {
  if (o.policy == RtPolicy::kEnforce) {
    throw Error("rt: real-time policy enforce: " + realtime.why_not() +
                ". Run as root or grant rtprio and memlock (/etc/security/limits.conf), or use --rt-policy ignore.");
  }
  if (!o.run.quiet) log::warn("rt", realtime.why_not() + "; running anyway (--rt-policy ignore)");
}

/// A program with measurement stops: the measurement file (continued) and the tracker worker.
void open_stops(const ArmLink& link, const RtOptions& o, std::unique_ptr<MeasurementLog>& mlog, std::unique_ptr<TrackerWorker>& tracker) {
  if (!o.measurements_csv.empty()) {
    io::MeasurementColumns cols;
    cols.uncertainty = true;
    mlog = std::make_unique<MeasurementLog>(o.measurements_csv, true, link.joints, cols);
  }
  if (link.tracker.empty()) throw Error("rt: the program has measurement stops: give --tracker (tcp://HOST:PORT or serial:/dev/…)");
  tracker = std::make_unique<TrackerWorker>(link.tracker, o.run, mlog.get());
}

/// The approach: the compensated command of the first waypoint, reached by a joint-space quintic
/// from where the arm is. Returns why it stopped (nullptr: arrived).
const char* approach(ArmSession& session, const JointVector& q_first, const RtOptions& o, const std::atomic<bool>& stop, bool& fault) {
  const JointVector q0 = session.arm().position();
  const double T = quintic_duration(q0, q_first, o.run.max_velocity_rad_s, o.run.max_acceleration_rad_s2);
  const int steps = static_cast<int>(std::ceil(T / session.cycle_s()));
  for (int k = 1; k <= steps; ++k) {
    if (stop) return "interrupted";
    const double s = quintic(static_cast<double>(k) / steps);
    if (session.step(q0 + s * (q_first - q0)) == drivers::CycleStatus::kFaulted) {
      fault = true;
      return "driver fault during the approach";
    }
  }
  return nullptr;
}

/// One cycle into its (preallocated) ring record: no allocation.
inline void record_cycle(CycleRecord& r, std::int64_t t_ns, std::int64_t period_ns, std::int64_t compensator_ns, CorrectionStatus cs,
                         drivers::CycleStatus ds, double t_prog, const Vector3d& target, const JointVector& q_cmd, const JointVector& fb) {
  r.t_ns = t_ns;
  r.period_ns = static_cast<std::int32_t>(std::min<std::int64_t>(period_ns, INT32_MAX));
  r.compensator_ns = static_cast<std::int32_t>(compensator_ns);
  r.compensator_status = static_cast<std::int16_t>(cs);
  r.driver_status = static_cast<std::int16_t>(ds);
  r.program_t_s = static_cast<float>(t_prog);
  for (int k = 0; k < 3; ++k) r.target_m[k] = static_cast<float>(target[k]);
  for (Eigen::Index j = 0; j < q_cmd.size(); ++j) {
    r.q_cmd_rad[j] = static_cast<float>(q_cmd[j]);
    r.q_fb_rad[j] = static_cast<float>(fb[j]);
  }
}

/// Why each stop was not measured: the tracker's error, or the run's end before it.
void stop_errors(const TrackerWorker* tracker, std::vector<MeasuredStop>& stops) {
  if (tracker) {
    const auto h = tracker->history();
    for (std::size_t i = 0; i < h.size() && i < stops.size(); ++i) {
      if (!h[i].ok) stops[i].error = h[i].error;
    }
  }
  for (auto& st : stops) {
    if (!st.ok && st.error.empty()) st.error = "not measured (the run ended before this stop)";
  }
}

/// The run's statistics from the ring's `n` cycles (the last ring.size() of them kept).
void cycle_statistics(const std::vector<CycleRecord>& ring, std::size_t n, std::int64_t period_ns, RtResult& res) {
  res.logged = std::min(n, ring.size());
  res.log_overwritten = n - res.logged;
  std::vector<double> per, jit, comp;
  const std::size_t first = n - res.logged;
  for (std::size_t k = first; k < n; ++k) {
    const auto& r = ring[k % ring.size()];
    comp.push_back(r.compensator_ns * 1e-3);
    if (k == 0) continue;  // the first cycle has no predecessor
    per.push_back(r.period_ns * 1e-3);
    jit.push_back(static_cast<double>(std::abs(r.period_ns - period_ns)) * 1e-3);
  }
  res.period_us = summarize(per);
  res.jitter_us = summarize(jit);
  res.compensator_us = summarize(comp);
}

/// The abort reason: what stopped the loop, the compensator's status, the driver's fault, when.
std::string abort_text(const char* what, CorrectionStatus status, const drivers::Arm& arm, bool in_approach, double t_prog) {
  std::string abort = what;
  if (status != CorrectionStatus::kOk) abort += std::string(": ") + std::string(to_string(status));
  if (arm.fault() != drivers::DriverFault::kNone) abort += ": " + arm.fault_message();
  char b[96];
  std::snprintf(b, sizeof b, in_approach ? " (before the program started)" : " (program time %.3f s)", t_prog);
  return abort + b;
}

}  // namespace

std::string format_rt_stats(const RtResult& r) {
  std::ostringstream s;
  char b[512];
  std::snprintf(b, sizeof b,
                "rt: %s; %ld cycles, %.1f s%s\n"
                "rt: period  median %.1f us, p99 %.1f us, max %.1f us; jitter |T - cycle| median %.1f us, p99 %.1f us, max %.1f us\n"
                "rt: overruns %ld, skipped cycles %ld, missed feedback %ld, late feedback %ld, refused targets %ld\n"
                "rt: compensator median %.2f us, p99 %.2f us, max %.2f us\n"
                "rt: log %zu cycles kept (%zu overwritten); %zu stops measured of %zu\n",
                r.completed ? "program completed" : ("ABORTED: " + r.abort_reason).c_str(), r.cycles, r.seconds,
                r.simulated ? " (simulated time: periods exact by construction)"
                : r.realtime ? " (SCHED_FIFO, memory locked)" : " (not real-time: policy ignore)", r.period_us.median, r.period_us.p99,
                r.period_us.max, r.jitter_us.median, r.jitter_us.p99, r.jitter_us.max, r.overruns, r.skipped_cycles, r.missed_feedback,
                r.late_feedback, r.refused, r.compensator_us.median, r.compensator_us.p99, r.compensator_us.max, r.logged,
                r.log_overwritten, static_cast<std::size_t>(std::count_if(r.stops.begin(), r.stops.end(), [](const MeasuredStop& m) { return m.ok; })),
                r.stops.size());
  s << b;
  return s.str();
}

RtResult run_program(const CompensatorParams& params, const CartesianProgram& program, const ArmLink& link, const RtOptions& o,
                     const std::atomic<bool>& stop) {
  if (program.waypoints.empty()) throw Error("rt: empty program");
  RtResult res;
  res.simulated = link.simulated;
  const auto wall0 = std::chrono::steady_clock::now();
  // --- Real-time policy, before anything touches the arm; the caller's policy comes back at the
  // end. (On simulated time there is no deadline to keep: the policy does not apply.)
  const RealtimeScope realtime(o.priority);
  res.realtime = realtime.realtime();
  if (!res.realtime && !link.simulated) apply_policy(realtime, o);
  // --- Everything the loop touches, allocated now.
  std::vector<CycleRecord> ring(std::max<std::size_t>(o.log_capacity, 16));
  const std::vector<std::size_t> stop_index = stop_indices(program);  // waypoint index of each measurement stop
  res.stops.resize(stop_index.size());
  prefault_stack();

  // --- The measurement file and the tracker worker (measurement stops only), then the session:
  // declared in this order, the session's guard (hold, servo off) runs first on every way out,
  // then the worker is joined, then the file is closed.
  std::unique_ptr<MeasurementLog> mlog;
  std::unique_ptr<TrackerWorker> tracker;
  if (!stop_index.empty()) open_stops(link, o, mlog, tracker);
  ArmSession session(link);
  const std::int64_t kPeriodNs = std::chrono::duration_cast<std::chrono::nanoseconds>(link.driver.cycle_period).count();
  drivers::Arm& arm = session.arm();
  drivers::Clock& clock = session.clock();
  drivers::Clock& wall = drivers::monotonic_clock();
  session.bring_up();

  // --- Approach: the compensated command of the first waypoint, reached by a joint-space
  // quintic from where the arm is (cold IK from the reference posture).
  CompensatorWorkspace ws;
  const int nj = arm.joints();
  if (params.model.joints() != nj) {
    throw Error("the real-time loop moves " + arm.name() + " (" + std::to_string(nj) + " joints); this calibration's arm has " +
                std::to_string(params.model.joints()));
  }
  JointVector q_corr(nj);
  const auto s_first = correct(params, ws, program.waypoints.front().p_m, q_corr);
  const JointVector q_first = q_corr;
  const double dt = session.cycle_s();
  const char* abort_what = nullptr;  // set inside the loops without allocating
  bool fault_in_approach = false;
  std::string abort;
  if (s_first != CorrectionStatus::kOk) {
    abort = "the first waypoint cannot be corrected: " + std::string(to_string(s_first));
  } else {
    abort_what = approach(session, q_first, o, stop, fault_in_approach);
  }

  // --- The program: one correction and one bus cycle per cycle, nothing else.
  if (o.loop_probe) o.loop_probe(true);
  const std::int64_t t_start = clock.now().count();
  std::int64_t prev_start = t_start;
  double t_prog = 0;
  std::size_t next_stop = 0;  // index into stop_index
  bool paused = false, requested = false;
  int still = 0, measuring = 0;
  JointVector q_cmd = q_first;
  CorrectionStatus abort_status = CorrectionStatus::kOk;
  const long overruns0 = session.pacer().overruns(), skipped0 = session.pacer().skipped();
  std::size_t n = 0;  // cycles logged
  while (abort.empty() && abort_what == nullptr) {
    const std::int64_t c0 = clock.now().count();
    if (stop) {
      abort_what = "interrupted";
      break;
    }
    const Vector3d target = program.at(t_prog);
    const std::int64_t k0 = wall.now().count();  // the compensator's own time is always measured on the real clock
    const CorrectionStatus cs = correct(params, ws, target, q_corr);
    q_cmd = q_corr;  // fixed storage: no allocation
    const std::int64_t k1 = wall.now().count();
    if (cs != CorrectionStatus::kOk) {
      ++res.refused;  // q_cmd is the compensator's hold (the last accepted command)
      abort_what = "the compensator refused a target";
      abort_status = cs;
    }
    const drivers::CycleStatus ds = arm.cycle(q_cmd);
    if (ds == drivers::CycleStatus::kFaulted) abort_what = "driver fault";
    // Log (preallocated ring).
    const JointVector& fb = arm.position();
    record_cycle(ring[n % ring.size()], c0 - t_start, c0 - prev_start, k1 - k0, cs, ds, t_prog, target, q_cmd, fb);
    ++n;
    prev_start = c0;
    if (abort_what) break;
    // Program clock and measurement stops.
    if (paused) {
      still = (fb - q_cmd).cwiseAbs().maxCoeff() < o.run.settle_rad ? still + 1 : 0;
      if (!requested && still >= o.run.settle_cycles) {
        auto& st = res.stops[next_stop];
        const auto& w = program.waypoints[stop_index[next_stop]];
        st.point_id = w.point_id;
        st.target_m = w.p_m;
        st.q_cmd_rad = q_cmd;
        st.q_fb_rad = fb;
        tracker->start(w.point_id, fb);
        requested = true;
        measuring = 0;
        // Simulated time stands still while the tracker thread measures; the measurement's
        // duration then passes with the arm held (RunOptions::sim_measure_cycles).
        if (link.simulated) {
          tracker->wait();
        }
      }
      if (requested && tracker->done() && (!link.simulated || ++measuring >= o.run.sim_measure_cycles)) {
        auto& st = res.stops[next_stop];
        st.ok = tracker->result().ok;
        st.measured_m = tracker->result().m.p_tracker_m;
        paused = requested = false;
        ++next_stop;
      }
    } else if (next_stop < stop_index.size() && t_prog >= program.waypoints[stop_index[next_stop]].t_s) {
      t_prog = program.waypoints[stop_index[next_stop]].t_s;
      paused = true;
      still = 0;
    } else if (t_prog >= program.duration_s()) {
      break;  // done
    } else {
      t_prog = std::min(t_prog + dt, program.duration_s());
    }
    session.pacer().wait();
  }
  if (o.loop_probe) o.loop_probe(false);
  res.overruns = session.pacer().overruns() - overruns0;
  res.skipped_cycles = session.pacer().skipped() - skipped0;
  // --- Safe end: hold, servo off (the guard would do it on any other way out too); then the
  // measurement thread, the log, the statistics.
  session.shutdown();
  if (requested) {  // a stop being measured when the run ended: its measurement finishes (row written)
    tracker->wait();
    auto& st = res.stops[next_stop];
    st.ok = tracker->result().ok;
    st.measured_m = tracker->result().m.p_tracker_m;
  }
  stop_errors(tracker.get(), res.stops);
  tracker.reset();
  if (abort.empty() && abort_what) abort = abort_text(abort_what, abort_status, arm, fault_in_approach, t_prog);
  res.completed = abort.empty() && next_stop == stop_index.size();
  res.abort_reason = abort;
  res.cycles = static_cast<long>(n);
  res.missed_feedback = arm.stats().missed;
  res.late_feedback = arm.stats().late;
  cycle_statistics(ring, n, kPeriodNs, res);
  if (!o.log_csv.empty()) write_log(o.log_csv, ring, n, nj);
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace pa10::runtime
