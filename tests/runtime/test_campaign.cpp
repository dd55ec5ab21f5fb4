// Campaign over the in-process bus with the embedded emulators: interrupted and resumed, the file
// holds every point exactly once and agrees with an uninterrupted run within tracker noise.
#include "pa10/experiments/embedded.hpp"
#include "pa10/runtime/campaign.hpp"
#include "pa10/vcan/sim.hpp"
#include "pa10/io/robot_io.hpp"
#include "pa10/io/tool_io.hpp"
#include "pa10/calib/identification.hpp"
#include "pa10/calib/pipeline.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/ik.hpp"
#include "pa10/compensator/log.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <set>
#include <map>
#include <thread>

#include <unistd.h>

using namespace pa10;

namespace {
experiments::EmbeddedOptions embedded() {
  experiments::EmbeddedOptions e;
  e.twin_path = std::string(PA10_SOURCE_DIR) + "/twins/default.yaml";
  e.sim_pace = 0;  // simulated time as fast as it computes
  return e;
}
std::vector<runtime::CampaignPoint> points(const RobotDescription& r, int n) {
  const KinematicModel m = r.nominal_model();
  const JointLimits lim{r.lower_limits(), r.upper_limits()};
  const auto T = calib::tracker_from_base(r.nominal_parameters());
  const auto grid = calib::paper_grid_base();
  std::vector<runtime::CampaignPoint> p;
  for (int i = 0; i < n; ++i) {
    p.push_back({i, solve_position_ik(m, lim, T * grid[static_cast<std::size_t>(i * 7 % 100)], r.reference_posture_rad,
                                      r.reference_posture_rad).q_rad});
  }
  return p;
}
/// A quick campaign of every reading of `tool`, the beam aimed by the nominal model (as pa10cal campaign --tool).
runtime::CampaignOptions tool_campaign(const RobotDescription& robot, const io::Tool& tool) {
  runtime::CampaignOptions o;
  o.run.quiet = true;
  o.run.max_velocity_rad_s = 2.0;
  o.run.max_acceleration_rad_s2 = 10.0;
  o.targets = runtime::campaign_targets(tool);
  o.aim = [nominal = robot.nominal_model(), tool](int smr, const JointVector& q) { return calib::predicted_position(nominal, tool, smr, q); };
  return o;
}
std::map<int, Vector3d> read_rows(const std::string& path) {
  const auto t = io::read_csv(path);
  const auto pos = io::positions_from(t);
  std::map<int, Vector3d> out;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const int id = static_cast<int>(t.number(i, t.column("point_id")));
    REQUIRE(out.count(id) == 0);  // never measured twice
    out[id] = pos[i];
  }
  return out;
}
}  // namespace

TEST_CASE("campaign interrupted and resumed: every point exactly once, equal within noise", "[campaign]") {
  const auto robot = io::load_robot_yaml(std::string(PA10_SOURCE_DIR) + "/robots/pa10-7c.yaml");
  const auto pts = points(robot, 8);
  const std::string dir = "/tmp/pa10_campaign_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  runtime::CampaignOptions o;
  o.run.quiet = true;
  o.run.max_velocity_rad_s = 2.0;
  o.run.max_acceleration_rad_s2 = 10.0;
  auto run = [&](const std::string& file, bool resume, const std::atomic<bool>& stop) {
    experiments::EmbeddedArm arm(robot, o.run, embedded(), true);
    auto r = runtime::run_campaign(pts, file, resume, arm.link(), o, stop);
    const auto e = arm.controller().snapshot();
    CHECK(e.state == fw::State::kSwitchOnDisabled);  // every run ends servo-off
    CHECK(e.brake_engaged);
    return r;
  };
  // Uninterrupted reference.
  std::atomic<bool> never{false};
  const auto full = run(dir + "/full.csv", false, never);
  REQUIRE(full.measured == 8);
  // Interrupted after 3 points, then resumed. The stop comes from the campaign's own progress
  // report of its third written row (same thread, no wall clock: a poller thread racing the
  // campaign lost under load and the campaign finished first).
  std::atomic<bool> stop{false};
  struct StopAfter : log::Handler {
    std::atomic<bool>* stop;
    double after;
    void message(log::Level, std::string_view, std::string_view) override {}
    void progress(const log::Progress& p) override {
      if (p.source == "campaign" && p.done >= after) *stop = true;
    }
  };
  auto handler = std::make_unique<StopAfter>();
  handler->stop = &stop;
  handler->after = 3;
  log::set_handler(std::move(handler));
  o.run.quiet = false;  // the progress reports are what stops it
  const auto first = run(dir + "/part.csv", false, stop);
  o.run.quiet = true;
  log::set_handler(nullptr);
  CHECK(io::read_csv(dir + "/part.csv").size() == 3);
  CHECK(first.interrupted);
  CHECK(first.measured >= 3);
  CHECK(first.measured < 8);
  CHECK_THROWS_WITH(run(dir + "/part.csv", false, never), Catch::Contains("--resume"));  // no silent overwrite
  const auto second = run(dir + "/part.csv", true, never);
  CHECK(second.skipped == first.measured);
  CHECK(first.measured + second.measured == 8);
  const auto a = read_rows(dir + "/full.csv"), b = read_rows(dir + "/part.csv");
  REQUIRE(b.size() == 8);
  for (const auto& [id, p] : a) CHECK((b.at(id) - p).norm() < 1e-4);  // tracker noise is ~10 um
  std::filesystem::remove_all(dir);
}

TEST_CASE("campaign: a bus failure holds the arm, switches it off, keeps every row, and resume completes", "[campaign][exit-paths]") {
  const auto robot = io::load_robot_yaml(std::string(PA10_SOURCE_DIR) + "/robots/pa10-7c.yaml");
  const auto pts = points(robot, 6);
  const std::string dir = "/tmp/pa10_campaign_fail_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  const std::string file = dir + "/m.csv";
  runtime::CampaignOptions o;
  o.run.quiet = true;
  o.run.max_velocity_rad_s = 2.0;
  o.run.max_acceleration_rad_s2 = 10.0;
  std::atomic<bool> never{false};
  for (const auto kind : {vcan::FaultyBus::Kind::kSend, vcan::FaultyBus::Kind::kReceive, vcan::FaultyBus::Kind::kBusOff}) {
    std::filesystem::remove(file);
    int runs = 0;
    for (bool resume = false;; resume = true) {
      REQUIRE(++runs <= 10);
      experiments::EmbeddedArm arm(robot, o.run, embedded(), true);
      vcan::FaultyBus bus(*arm.link().bus);
      auto link = arm.link();
      link.bus = &bus;
      // Fail once, in the middle of the move to the next point, in every run but the last.
      if (runs < 3) bus.fail_when([&, n0 = -1L]() mutable {
          if (n0 < 0) n0 = bus.sends();
          return bus.sends() >= n0 + 150 + 40 * runs;
        }, kind, kind == vcan::FaultyBus::Kind::kSend ? ENOBUFS : EIO);
      const auto rows_before = std::filesystem::exists(file) ? io::read_csv(file).size() : 0;
      bool faulted = false;
      try {
        const auto r = runtime::run_campaign(pts, file, resume, link, o, never);
        CHECK(r.failed == 0);
      } catch (const runtime::ArmFaulted& e) {
        faulted = true;
        INFO(e.what());
        CHECK((e.fault() == drivers::DriverFault::kSendFailed || e.fault() == drivers::DriverFault::kReceiveFailed ||
               e.fault() == drivers::DriverFault::kBusOff));
      }
      const auto e = arm.controller().snapshot();
      CHECK(e.state == fw::State::kSwitchOnDisabled);
      CHECK(e.brake_engaged);
      CHECK(e.v_rad_s.norm() == 0.0);
      CHECK(io::read_csv(file).size() >= rows_before);  // nothing measured is lost
      CHECK(faulted == bus.triggered());
      if (!faulted) break;
    }
    CHECK(runs == 3);
    const auto rows = read_rows(file);  // never measured twice (REQUIREd inside)
    CHECK(rows.size() == pts.size());
  }
  std::filesystem::remove_all(dir);
}

namespace {
/// A program's own log handler: keeps what the libraries report.
struct Captured final : log::Handler {
  std::vector<std::pair<log::Level, std::string>> messages;
  std::vector<log::Progress> progress_reports;
  std::vector<std::string> progress_sources;
  void message(log::Level l, std::string_view source, std::string_view text) override {
    messages.emplace_back(l, std::string(source) + ": " + std::string(text));
  }
  void progress(const log::Progress& p) override {
    progress_reports.push_back(p);
    progress_sources.emplace_back(p.source);
  }
};
}  // namespace

TEST_CASE("log: a program routes the libraries' messages and the campaign's progress through its own handler", "[campaign][log]") {
  auto owned = std::make_unique<Captured>();
  Captured* cap = owned.get();
  log::set_handler(std::move(owned));
  struct Restore {
    ~Restore() {
      log::set_handler(nullptr);
      log::set_level(log::Level::kInfo);
    }
  } restore;
  // Levels: below the threshold nothing reaches the handler.
  log::set_level(log::Level::kWarning);
  log::info("test", "dropped");
  log::warn("test", "kept");
  REQUIRE(cap->messages.size() == 1);
  CHECK(cap->messages[0].first == log::Level::kWarning);
  CHECK(cap->messages[0].second == "test: kept");
  log::progress({"test", 1, 2});
  CHECK(cap->progress_reports.empty());  // progress is info-level
  log::set_level(log::Level::kInfo);

  // The campaign reports one progress per measured point, the last one finished.
  const auto robot = io::load_robot_yaml(std::string(PA10_SOURCE_DIR) + "/robots/pa10-7c.yaml");
  const auto pts = points(robot, 3);
  const std::string dir = "/tmp/pa10_campaign_log_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  runtime::CampaignOptions o;
  o.run.max_velocity_rad_s = 2.0;
  o.run.max_acceleration_rad_s2 = 10.0;
  std::atomic<bool> never{false};
  {
    experiments::EmbeddedArm arm(robot, o.run, embedded(), true);
    const auto r = runtime::run_campaign(pts, dir + "/m.csv", false, arm.link(), o, never);
    REQUIRE(r.measured == 3);
  }
  std::vector<log::Progress> campaign;
  for (std::size_t i = 0; i < cap->progress_reports.size(); ++i) {
    if (cap->progress_sources[i] == "campaign") campaign.push_back(cap->progress_reports[i]);
  }
  REQUIRE(campaign.size() == 3);
  CHECK(campaign.back().done == 3);
  CHECK(campaign.back().total == 3);
  CHECK(campaign.back().finished);
  CHECK_FALSE(campaign.front().finished);
  std::filesystem::remove_all(dir);
}

TEST_CASE("campaign with a tool: every reflector of every point once or the 6-DoF probe, cut anywhere and resumed",
          "[campaign][tool]") {
  const auto robot = io::load_robot_yaml(std::string(PA10_SOURCE_DIR) + "/robots/pa10-7c.yaml");
  const auto pts = points(robot, 5);
  const std::string dir = "/tmp/pa10_campaign_tool_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  for (const std::string name : {"pa10-three-smr", "pa10-tmac"}) {
    INFO(name);
    const io::Tool tool = io::load_tool_yaml(std::string(PA10_SOURCE_DIR) + "/robots/tools/" + name + ".yaml");
    runtime::CampaignOptions o = tool_campaign(robot, tool);
    const int per_point = static_cast<int>(o.targets.size());
    auto e = embedded();
    e.tool = tool;
    auto run = [&](const std::string& file, bool resume, const std::atomic<bool>& stop) {
      experiments::EmbeddedArm arm(robot, o.run, e, true);
      return runtime::run_campaign(pts, file, resume, arm.link(), o, stop);
    };
    std::atomic<bool> never{false};
    const std::string full = dir + "/" + name + "-full.csv";
    const auto r = run(full, false, never);
    CHECK(r.failed == 0);
    REQUIRE(r.measured == 5 * per_point);
    // The file: one row per (point, reflector), the reflectors where the twin has them.
    const auto m = io::measurements_from(io::read_csv(full), robot);
    REQUIRE(m.size() == r.rows.size());
    std::map<std::pair<int, int>, io::Measurement> want;
    const auto t = io::read_csv(full);
    for (std::size_t i = 0; i < m.size(); ++i) {
      const int id = static_cast<int>(t.number(i, t.column("point_id")));
      CHECK(want.count({id, m[i].smr}) == 0);
      want[{id, m[i].smr}] = m[i];
      CHECK(m[i].has_uncertainty());
      CHECK(m[i].has_orientation == tool.probe);
      // When: one pose id per stop (here the point's), the time only moving forward.
      CHECK(m[i].pose_id == id);
      if (i > 0) CHECK(m[i].t_s > m[i - 1].t_s);
      if (tool.probe) CHECK(m[i].sigma_rot_rad > 0);
    }
    CHECK(want.size() == static_cast<std::size_t>(5 * per_point));
    if (!tool.probe) {
      // Nests 87 mm apart: the rows of one point are different reflectors, not one read thrice.
      CHECK((want.at({0, 1}).p_tracker_m - want.at({0, 0}).p_tracker_m).norm() > 0.08);
      CHECK((want.at({0, 2}).p_tracker_m - want.at({0, 1}).p_tracker_m).norm() > 0.08);
    }
    // Cut between two readings of one point (as a kill leaves it): the first point whole and the
    // second's first reading, then resumed.
    const std::string cut = dir + "/" + name + "-cut.csv";
    {
      std::ifstream in(full);
      std::ofstream out(cut);
      std::string line;
      for (int k = 0; k < 1 + per_point + 1 && std::getline(in, line); ++k) out << line << "\n";
    }
    CHECK_THROWS_WITH(run(cut, false, never), Catch::Contains("--resume"));
    const auto second = run(cut, true, never);
    CHECK(second.skipped == per_point + 1);
    CHECK(second.measured == 5 * per_point - per_point - 1);
    // Interrupted by the stop flag after the second point, then resumed.
    const std::string part = dir + "/" + name + "-part.csv";
    std::atomic<bool> stop{false};
    struct StopAfter : log::Handler {
      std::atomic<bool>* stop;
      void message(log::Level, std::string_view, std::string_view) override {}
      void progress(const log::Progress& p) override {
        if (p.source == "campaign" && p.done >= 2) *stop = true;
      }
    };
    auto handler = std::make_unique<StopAfter>();
    handler->stop = &stop;
    log::set_handler(std::move(handler));
    o.run.quiet = false;
    const auto first = run(part, false, stop);
    o.run.quiet = true;
    log::set_handler(nullptr);
    CHECK(first.interrupted);
    CHECK(first.measured == 2 * per_point);
    const auto rest = run(part, true, never);
    CHECK(rest.measured == 3 * per_point);
    for (const std::string& f : {cut, part}) {
      const auto tf = io::read_csv(f);
      const auto mf = io::measurements_from(tf, robot);
      REQUIRE(mf.size() == want.size());
      std::set<std::pair<int, int>> seen;
      for (std::size_t i = 0; i < mf.size(); ++i) {
        const std::pair<int, int> key{static_cast<int>(tf.number(i, tf.column("point_id"))), mf[i].smr};
        CHECK(seen.insert(key).second);  // none taken twice
        if (i > 0) {
          CHECK(mf[i].t_s > mf[i - 1].t_s);  // a resumed run's time continues the file's
          CHECK(mf[i].pose_id >= mf[i - 1].pose_id);
        }
        const auto& w = want.at(key);
        CHECK((mf[i].p_tracker_m - w.p_tracker_m).norm() < 1e-4);  // tracker noise is ~10 um
        if (tool.probe) CHECK(mf[i].orientation.angularDistance(w.orientation) < 1e-3);
      }
    }
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("a tool campaign on the twin calibrates the tool: the nests relative to the chain's reflector, the probe's orientation",
          "[campaign][tool][calib]") {
  // Before: the tool file on the registered nominal model; after: the calibration. Compared
  // where the gauge does not reach: the vector from the chain's reflector to each nest,
  // and the probe's orientation, both in the tracker frame over held-out postures (the nests'
  // flange coordinates trade with the last link's orientation, which this grid does not identify).
  const auto robot = io::load_robot_yaml(std::string(PA10_SOURCE_DIR) + "/robots/pa10-7c.yaml");
  const auto all = points(robot, 60);
  const std::vector<runtime::CampaignPoint> pts(all.begin(), all.begin() + 40);
  const std::string dir = "/tmp/pa10_campaign_toolcal_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  for (const std::string name : {"pa10-three-smr", "pa10-tmac"}) {
    INFO(name);
    const io::Tool tool = io::load_tool_yaml(std::string(PA10_SOURCE_DIR) + "/robots/tools/" + name + ".yaml");
    runtime::CampaignOptions o = tool_campaign(robot, tool);
    auto e = embedded();
    e.tool = tool;
    experiments::EmbeddedArm arm(robot, o.run, e, true);
    std::atomic<bool> never{false};
    const auto r = runtime::run_campaign(pts, dir + "/" + name + ".csv", false, arm.link(), o, never);
    REQUIRE(r.failed == 0);
    // The file, as calibrate reads it (its uncertainty columns too).
    const auto m = io::measurements_from(io::read_csv(dir + "/" + name + ".csv"), robot);
    const vcan::DigitalTwin& twin = arm.twin();
    const KinematicModel registered(robot.structure(), calib::nominal_calibration(robot, m).nominal_registered);
    // Before: the tool file's nominal tool on the registered nominal model.
    const calib::Tool& start = tool;
    std::map<std::string, double> error;
    for (const std::string method : {"geometric", "method1"}) {
      calib::CalibrateOptions co;
      co.method = method;
      const auto c = calib::calibrate(robot, m, co);
      double before = 0, after = 0;
      const std::size_t held = all.size() - pts.size();
      for (std::size_t i = pts.size(); i < all.size(); ++i) {
        const JointVector& q = all[i].q_rad;
        if (!tool.probe) {
          for (int id : tool.smr) {
            const Vector3d truth = twin.true_position(q, id) - twin.true_position(q, 0);
            before += (calib::predicted_position(registered, start, id, q) - calib::predicted_position(registered, start, 0, q) - truth).norm();
            after += (calib::predicted_position(c.model(), c.tool, id, q) - calib::predicted_position(c.model(), c.tool, 0, q) - truth).norm();
          }
        } else {
          const Matrix3d Rt = twin.true_orientation(q);
          before += Eigen::AngleAxisd(Matrix3d(calib::predicted_orientation(registered, start, q).transpose() * Rt)).angle();
          after += Eigen::AngleAxisd(Matrix3d(calib::predicted_orientation(c.model(), c.tool, q).transpose() * Rt)).angle();
        }
      }
      const double n = static_cast<double>(held * (tool.probe ? 1 : tool.smr.size()));
      before /= n;
      after /= n;
      std::printf("campaign %s, %s, %zu held-out postures: %s %.4f %s before, %.4f after\n", name.c_str(), method.c_str(), held,
                  tool.probe ? "the probe's orientation" : "the nests from the chain's reflector", before * 1e3, tool.probe ? "mrad" : "mm",
                  after * 1e3);
      CHECK(after < 0.1 * before);
      error[method] = after;
    }
    // The twin's gear transmission error turns the tool; Method I models it, the geometric model cannot.
    if (tool.probe) CHECK(error["method1"] < error["geometric"]);
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("campaign with drift checks: the reference posture every N points, marked, resumed without a loss, a bound that stops it",
          "[campaign][drift]") {
  const auto robot = io::load_robot_yaml(std::string(PA10_SOURCE_DIR) + "/robots/pa10-7c.yaml");
  const auto pts = points(robot, 5);
  const std::string dir = "/tmp/pa10_campaign_drift_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  runtime::CampaignOptions o;
  o.run.quiet = true;
  o.run.max_velocity_rad_s = 2.0;
  o.run.max_acceleration_rad_s2 = 10.0;
  o.drift_check_every = 2;
  o.drift_reference = robot.reference_posture_rad;
  auto run = [&](const std::string& file, bool resume, const std::atomic<bool>& stop) {
    experiments::EmbeddedArm arm(robot, o.run, embedded(), true);
    auto r = runtime::run_campaign(pts, file, resume, arm.link(), o, stop);
    const auto e = arm.controller().snapshot();
    CHECK(e.state == fw::State::kSwitchOnDisabled);  // every run ends servo-off, the bound's too
    return r;
  };
  std::atomic<bool> never{false};
  const std::string full = dir + "/full.csv";
  const auto r = run(full, false, never);
  CHECK(r.measured == 5);
  CHECK(r.drift_checks == 4);  // at the start, after points 2 and 4, and at the end
  CHECK(r.max_drift_m > 0);
  CHECK(r.max_drift_m < 1e-4);  // the twin does not drift: tracker noise and the stop's scatter
  const auto t = io::read_csv(full);
  const auto m = io::measurements_from(t, robot);
  REQUIRE(m.size() == 9);
  std::vector<int> ids;
  for (std::size_t i = 0; i < m.size(); ++i) ids.push_back(static_cast<int>(t.number(i, t.column("point_id"))));
  CHECK(ids == std::vector<int>{-1, 0, 1, -2, 2, 3, -3, 4, -4});
  for (std::size_t i = 0; i < m.size(); ++i) {
    CHECK(m[i].drift_check == (ids[i] < 0));
    if (m[i].drift_check) CHECK((m[i].q_rad - robot.reference_posture_rad).cwiseAbs().maxCoeff() < 1e-3);
    if (i > 0) CHECK(m[i].t_s > m[i - 1].t_s);
  }
  // Cut after the second check and resumed: the checks continue (-3, ...), no row lost or doubled.
  const std::string cut = dir + "/cut.csv";
  {
    std::ifstream in(full);
    std::ofstream out(cut);
    std::string line;
    for (int k = 0; k < 1 + 4 && std::getline(in, line); ++k) out << line << "\n";
  }
  const auto second = run(cut, true, never);
  CHECK(second.measured == 3);
  const auto tc = io::read_csv(cut);
  std::set<int> seen;
  for (std::size_t i = 0; i < tc.size(); ++i) CHECK(seen.insert(static_cast<int>(tc.number(i, tc.column("point_id")))).second);
  for (int id = 0; id < 5; ++id) CHECK(seen.count(id) == 1);
  CHECK(*seen.begin() <= -4);  // the resumed run's checks got new ids
  // A bound below the noise: the second check ends the campaign, the arm held and switched off.
  o.max_drift_m = 1e-9;
  const auto bounded = run(dir + "/bounded.csv", false, never);
  CHECK(bounded.drift_exceeded);
  CHECK(bounded.interrupted);
  CHECK(bounded.measured == 2);
  std::filesystem::remove_all(dir);
}

TEST_CASE("measurement log: a row cut by a crash is removed on resume and measured again, the others read back unchanged",
          "[campaign][measurements]") {
  const std::string path = "/tmp/pa10_log_torn_" + std::to_string(::getpid()) + ".csv";
  std::filesystem::remove(path);
  io::MeasurementColumns cols;
  cols.uncertainty = cols.smr = cols.orientation = cols.rot_uncertainty = true;
  cols.pose_id = cols.t_s = cols.drift_check = true;
  auto reading = [](int i) {
    drivers::TrackerMeasurement m;
    m.p_tracker_m = Vector3d(0.1 * i + 1.0 / 3.0, -0.2, 1.0 / (i + 7));
    m.std_m = Vector3d(1e-6, 2e-6 / 3.0, 3e-6);
    m.has_orientation = true;
    m.q_tracker_probe = Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * i, Vector3d::UnitZ()));
    m.rot_std_rad = 5e-5;
    return m;
  };
  auto joints = [](int i) { return JointVector::Constant(6, 0.01 * i + 1.0 / 7.0); };
  {
    runtime::MeasurementLog log(path, false, 6, cols);
    for (int i = 0; i < 3; ++i) log.append(i, i % 2, joints(i), reading(i), 100 + i, 5.0 + i / 3.0, i == 1);
  }
  const auto whole = io::measurements_from(io::read_csv(path), 6);
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 9);  // row 3 cut 9 bytes before its end
  runtime::MeasurementLog log(path, true, 6, cols);
  CHECK_FALSE(log.dropped_torn_row().empty());
  REQUIRE(log.rows().size() == 2);
  CHECK(log.contains(1, 1));
  CHECK_FALSE(log.contains(2, 0));  // measured again
  log.append(2, 0, joints(2), reading(2), 102, 5.0 + 2 / 3.0, false);
  const auto back = io::measurements_from(io::read_csv(path), 6);
  REQUIRE(back.size() == whole.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    INFO("row " << i);
    CHECK(back[i].point_id == whole[i].point_id);
    CHECK(back[i].q_rad == whole[i].q_rad);
    CHECK(back[i].p_tracker_m == whole[i].p_tracker_m);
    CHECK(back[i].smr == whole[i].smr);
    CHECK(back[i].orientation.coeffs() == whole[i].orientation.coeffs());
    CHECK(back[i].sigma_m == whole[i].sigma_m);
    CHECK(back[i].sigma_rot_rad == whole[i].sigma_rot_rad);
    CHECK(back[i].pose_id == whole[i].pose_id);
    CHECK(back[i].t_s == whole[i].t_s);
    CHECK(back[i].drift_check == whole[i].drift_check);
  }
  std::filesystem::remove(path);
  // A file in another column order (or with columns the writer does not know) is not continued:
  // its rows would be misaligned.
  {
    std::ofstream f(path);
    f << "point_id,q1_rad,q2_rad,q3_rad,q4_rad,q5_rad,q6_rad,y_mm,x_mm,z_mm\n0,0,0,0,0,0,0,1,2,3\n";
  }
  io::MeasurementColumns plain;
  plain.uncertainty = true;
  CHECK_THROWS_WITH(runtime::MeasurementLog(path, true, 6, plain), Catch::Contains(path) && Catch::Contains("cannot be continued"));
  std::filesystem::remove(path);
}

TEST_CASE("the description picks the driver: a 7-joint arm without `driver: pa10-can` is never given the PA10 driver",
          "[campaign][driver]") {
  const RobotDescription pa10 = io::load_robot_yaml(std::string(PA10_SOURCE_DIR) + "/robots/pa10-7c.yaml");
  REQUIRE(pa10.driver == "pa10-can");
  // The same 7 joints, described without a driver (an iiwa or a Panda is such a description).
  RobotDescription other = pa10;
  other.name = "seven-joint arm";
  other.driver.clear();
  REQUIRE(other.joint_count() == 7);
  CHECK_THROWS_WITH(runtime::driver_config(other, 2000), Catch::Contains("seven-joint arm") && Catch::Contains("driver: pa10-can"));
  CHECK_NOTHROW(runtime::driver_config(pa10, 2000));
  // Read from YAML: `driver: none` and no key are the same; an unknown driver is named.
  const std::string yaml = io::robot_to_yaml(pa10);
  REQUIRE(yaml.find("driver: pa10-can") != std::string::npos);
  std::string none = yaml;
  none.replace(none.find("driver: pa10-can"), 16, "driver: none");
  CHECK(io::parse_robot_yaml(none, "none.yaml").driver.empty());
  std::string bad = yaml;
  bad.replace(bad.find("driver: pa10-can"), 16, "driver: kuka-rsi");
  CHECK_THROWS_WITH(io::parse_robot_yaml(bad, "bad.yaml"), Catch::Contains("bad.yaml") && Catch::Contains("driver") && Catch::Contains("kuka-rsi"));
  // The embedded default: the PA10 controller emulator for the PA10, the simulated arm for the other.
  runtime::RunOptions run;
  run.quiet = true;
  auto e = embedded();
  e.twin_of_robot = true;
  {
    experiments::EmbeddedArm arm(other, run, e, false);
    CHECK(arm.plant() != nullptr);
    CHECK_THROWS(arm.controller());
    CHECK(arm.link().make_arm);
  }
  {
    experiments::EmbeddedArm arm(pa10, run, e, false);
    CHECK(arm.plant() == nullptr);
    CHECK_NOTHROW(arm.controller());
  }
}
