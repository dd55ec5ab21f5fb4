// SMART310 protocols, client and emulator over real loopback TCP and a real pty.
#include "pa10/drivers/tracker_client.hpp"
#include "pa10/vcan/tracker_emulator.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include <atomic>
#include <cstring>

using namespace pa10;
namespace tk = pa10::tracker;

TEST_CASE("emScon packets: sizes of the 4-byte-packed layout and round trips", "[tracker][protocol]") {
  tk::Request r;
  for (auto c : {tk::kCmdGetSystemStatus, tk::kCmdSetUnits, tk::kCmdGetUnits, tk::kCmdInitialize, tk::kCmdSetEnvironmentParams,
                 tk::kCmdSetMeasurementMode, tk::kCmdSetStationaryModeParams, tk::kCmdSetReflector, tk::kCmdGetReflector,
                 tk::kCmdGetReflectors, tk::kCmdStartMeasurement, tk::kCmdStopMeasurement, tk::kCmdGoBirdBath, tk::kCmdFindReflector}) {
    r.command = c;
    r.env = {21.5, 990.0, 40.0};
    r.stationary = {750, true};
    r.reflector_id = 3;
    r.approx_distance_m = 2.5;
    const auto b = tk::encode_request(r);
    auto d = tk::decode_request(b.data(), b.size());
    REQUIRE(std::holds_alternative<tk::Request>(d));
    const auto& q = std::get<tk::Request>(d);
    CHECK(q.command == c);
    if (c == tk::kCmdSetEnvironmentParams) CHECK(q.env.pressure_mbar == 990.0);
    if (c == tk::kCmdSetStationaryModeParams) CHECK((q.stationary.meas_time_ms == 750 && q.stationary.use_adm));
    if (c == tk::kCmdFindReflector) CHECK(q.approx_distance_m == 2.5);
    // Same over the serial line protocol.
    const auto line = tk::encode_request_line(r);
    auto dl = tk::decode_request_line(line.substr(0, line.size() - 2));
    REQUIRE(std::holds_alternative<tk::Request>(dl));
    CHECK(std::get<tk::Request>(dl).command == c);
  }
  CHECK(tk::encode_request({tk::kCmdStartMeasurement}).size() == 12);
  tk::MeasResult m{tk::kRsAllOk, 1.5, -2.25, 3.125, 0.01, 0.02, 0.03, 0.04, 20.5, 1000, 45};
  const auto b = tk::encode_reply(m);
  CHECK(b.size() == 156);
  auto d = tk::decode_reply(b.data(), b.size());
  REQUIRE(std::holds_alternative<tk::Reply>(d));
  const auto& mr = std::get<tk::MeasResult>(std::get<tk::Reply>(d));
  CHECK(mr.x == 1.5);
  CHECK(mr.z == 3.125);
  CHECK(mr.std_total == 0.04);
  CHECK(mr.pressure == 1000);
  CHECK(tk::encode_reply(tk::ErrorReply{tk::kCmdStartMeasurement, tk::kRsMeasurementStatusNotReady}).size() == 16);
  CHECK(tk::encode_reply(tk::StatusChangeEvent{tk::kSscMeasStatusReady}).size() == 12);
  CHECK(tk::encode_reply(tk::CommandReply{tk::kCmdGetSystemStatus, tk::kRsAllOk, {}}).size() == 56);
  const auto line = tk::encode_reply_line(m);
  auto dl = tk::decode_reply_line(line.substr(0, line.size() - 2));
  REQUIRE(std::holds_alternative<tk::Reply>(dl));
  CHECK(std::get<tk::MeasResult>(std::get<tk::Reply>(dl)).y == -2.25);
}

TEST_CASE("packet reassembly: byte by byte, several per read, bad sizes rejected", "[tracker][protocol]") {
  std::vector<std::uint8_t> stream;
  for (int i = 0; i < 3; ++i) {
    const auto b = tk::encode_reply(tk::MeasResult{tk::kRsAllOk, double(i), 0, 0, 0, 0, 0, 0, 0, 0, 0});
    stream.insert(stream.end(), b.begin(), b.end());
  }
  const auto u = tk::encode_reply(tk::Reply{tk::UnknownPacket{55, 20}});
  stream.insert(stream.end(), u.begin(), u.end());
  tk::PacketAssembler a;
  int got = 0, unknown = 0;
  for (auto byte : stream) {
    a.feed(&byte, 1);
    while (auto r = a.next()) {
      REQUIRE(std::holds_alternative<tk::Reply>(*r));
      const auto& rep = std::get<tk::Reply>(*r);
      if (const auto* m = std::get_if<tk::MeasResult>(&rep)) CHECK(m->x == got++);
      unknown += std::holds_alternative<tk::UnknownPacket>(rep);
    }
  }
  CHECK(got == 3);
  CHECK(unknown == 1);
  tk::PacketAssembler big;
  const std::uint8_t over[8] = {0x00, 0x10, 0x00, 0x00, 2, 0, 0, 0};  // 4096 bytes
  big.feed(over, 8);
  auto e = big.next();
  REQUIRE(e);
  REQUIRE(std::holds_alternative<tk::ProtocolError>(*e));
  CHECK(std::get<tk::ProtocolError>(*e).message.find("oversize") != std::string::npos);
  tk::PacketAssembler small;
  const std::uint8_t under[8] = {4, 0, 0, 0, 2, 0, 0, 0};
  small.feed(under, 8);
  CHECK(std::get<tk::ProtocolError>(*small.next()).message.find("undersize") != std::string::npos);
  // A measurement packet of the wrong size.
  auto b = tk::encode_reply(tk::MeasResult{});
  b.resize(100);
  b[0] = 100;
  CHECK(std::get<tk::ProtocolError>(tk::decode_reply(b.data(), b.size())).message.find("expected 156") != std::string::npos);
  // Lines.
  CHECK(std::holds_alternative<tk::ProtocolError>(tk::decode_reply_line("$MEAS,0,1,2,3,4,5,6,7,8,9,10*00")));
  CHECK(std::holds_alternative<tk::ProtocolError>(tk::decode_reply_line("MEAS,0*00")));
  CHECK(std::holds_alternative<tk::ProtocolError>(tk::decode_reply_line(std::string(300, 'A'))));
}

namespace {
struct Bench {
  std::atomic<int> idx{0};
  static Vector3d truth(int i) { return Vector3d(1.5 + 1e-4 * (i % 1000), 0.2, -0.3); }
  vcan::TrackerEmulator emu{vcan::TrackerEmulatorOptions{[this] { return truth(idx.load()); },
                                                        [](const Vector3d& p, std::mt19937_64& rng) {
                                                          std::normal_distribution<double> n(0, 5e-6 * p.norm());
                                                          return Vector3d(p.x() + n(rng), p.y() + n(rng), p.z() + n(rng));
                                                        },
                                                        3, 5.0}};
};

void exercise_faults(Bench& b, drivers::TrackerClient& c) {
  auto ok = [&](const drivers::TrackerMeasurement& m) { return (m.p_tracker_m - Bench::truth(b.idx)).norm() < 1e-4; };
  c.connect();
  CHECK(ok(c.measure(5, 1e-4, 3)));
  b.emu.inject(vcan::TrackerFault::kBeamBreak, 1);
  CHECK_THROWS_AS(c.measure_once(), drivers::TrackerBeamBroken);
  b.emu.inject(vcan::TrackerFault::kBeamBreak, 2);
  auto m = c.measure(3, 1e-4, 5);
  CHECK(ok(m));
  CHECK(m.retries >= 1);
  b.emu.inject(vcan::TrackerFault::kNoReflector, 1);
  CHECK_THROWS_AS(c.measure(3, 1e-4, 5), drivers::TrackerNoReflector);
  b.emu.inject(vcan::TrackerFault::kSlowReply, 1, 300);
  CHECK_THROWS_AS(c.measure_once(), drivers::TrackerTimeout);
  std::this_thread::sleep_for(std::chrono::milliseconds(350));
  c.disconnect();
  c.connect();
  b.emu.inject(vcan::TrackerFault::kUnknownPacket, 1);
  const long before = c.stats().unknown_packets;
  CHECK(ok(c.measure(1, 1e-4, 0)));
  CHECK(c.stats().unknown_packets == before + 1);
  b.emu.inject(vcan::TrackerFault::kGarbage, 1, 40);
  CHECK(ok(c.measure(2, 1e-4, 5)));  // protocol error -> reconnect -> measured again
  CHECK(c.stats().protocol_errors >= 1);
}
}  // namespace

TEST_CASE("client and emulator over loopback TCP: each injected fault", "[tracker][tcp]") {
  Bench b;
  const int port = b.emu.start_tcp(0);
  REQUIRE(port > 0);
  drivers::TrackerClientOptions cfg;
  cfg.address = "tcp://127.0.0.1:" + std::to_string(port);
  cfg.request_timeout = std::chrono::milliseconds(150);
  drivers::TrackerClient c(cfg);
  exercise_faults(b, c);
  b.emu.inject(vcan::TrackerFault::kDisconnect, 1);
  const long rc = c.stats().reconnects;
  CHECK((c.measure(2, 1e-4, 5).p_tracker_m - Bench::truth(b.idx)).norm() < 1e-4);
  CHECK(c.stats().reconnects > rc);
}

TEST_CASE("client and emulator over a real pty (serial protocol): each injected fault", "[tracker][serial]") {
  Bench b;
  const std::string pty = b.emu.start_serial();
  drivers::TrackerClientOptions cfg;
  cfg.address = "serial:" + pty;
  cfg.request_timeout = std::chrono::milliseconds(150);
  drivers::TrackerClient c(cfg);
  exercise_faults(b, c);
}

TEST_CASE("10 000 measurements with random faults: each correct or reported failed, none wrong", "[tracker][soak]") {
  Bench b;
  const int port = b.emu.start_tcp(0);
  drivers::TrackerClientOptions cfg;
  cfg.address = "tcp://127.0.0.1:" + std::to_string(port);
  cfg.request_timeout = std::chrono::milliseconds(40);
  cfg.backoff_initial = std::chrono::milliseconds(1);
  drivers::TrackerClient c(cfg);
  c.connect();
  std::mt19937 rng(5);
  int ok = 0, failed = 0, wrong = 0, faults = 0;
  for (int i = 0; i < 10000; ++i) {
    b.idx = i;
    if (rng() % 20 == 0) {
      ++faults;
      const auto f = static_cast<vcan::TrackerFault>(1 + rng() % 6);
      b.emu.inject(f, 1, f == vcan::TrackerFault::kSlowReply ? 60 : 30);
    }
    try {
      const auto m = c.measure(1, 1e-4, 3);
      if ((m.p_tracker_m - Bench::truth(i)).norm() < 1e-4) {
        ++ok;
      } else {
        ++wrong;
      }
    } catch (const drivers::TrackerError&) {
      ++failed;
      b.emu.inject(vcan::TrackerFault::kNone, 0);
    }
  }
  INFO("ok " << ok << ", failed " << failed << ", wrong " << wrong << ", faults " << faults << ", reconnects " << c.stats().reconnects);
  CHECK(wrong == 0);
  CHECK(ok + failed == 10000);
  CHECK(ok > 9500);
  CHECK(faults > 300);
}

// ---- 6-DoF probe and several reflectors -----------------------------------------------------

TEST_CASE("emScon 6-DoF: ProbeStationaryResultT of 376 bytes, PointLaser, the 6-DoF mode, over both protocols", "[tracker][protocol][6dof]") {
  tk::ProbeResult p;
  p.x = 1500.25, p.y = -200.5, p.z = 300.125;
  p.std_x = 0.011, p.std_y = 0.012, p.std_z = 0.013, p.std_total = 0.021;
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Vector3d(1, -2, 0.5).normalized()));
  p.q0 = q.w(), p.q1 = q.x(), p.q2 = q.y(), p.q3 = q.z();
  p.std_rx = p.std_ry = p.std_rz = 1.7e-4;
  p.std_rtotal = 3e-4;
  p.temperature = 20.5;
  const auto b = tk::encode_reply(p);
  CHECK(b.size() == 376);
  CHECK(b[4] == tk::kDtStationaryProbeMeasResult);
  // The quaternion sits after the 48 bytes of ints and the 17 doubles of the position block.
  double q0 = 0;
  std::memcpy(&q0, b.data() + 48 + 17 * 8, 8);
  CHECK(q0 == p.q0);
  auto check = [&](const std::variant<tk::Reply, tk::ProtocolError>& d) {
    REQUIRE(std::holds_alternative<tk::Reply>(d));
    const auto* r = std::get_if<tk::ProbeResult>(&std::get<tk::Reply>(d));
    REQUIRE(r);
    CHECK(r->x == Approx(p.x));
    CHECK(r->z == Approx(p.z));
    CHECK(r->std_y == Approx(p.std_y));
    CHECK(Eigen::Quaterniond(r->q0, r->q1, r->q2, r->q3).angularDistance(q) < 1e-12);
    CHECK(r->std_rx == Approx(1.7e-4));
    CHECK(r->temperature == Approx(20.5));
  };
  check(tk::decode_reply(b.data(), b.size()));
  const auto line = tk::encode_reply_line(p);
  CHECK(line.rfind("$MEAS6,", 0) == 0);
  check(tk::decode_reply_line(line.substr(0, line.size() - 2)));
  // Refused: the wrong size, a quaternion that is not a rotation, a non-finite value.
  auto bad = b;
  bad.resize(300);
  bad[0] = 44, bad[1] = 1;  // 300
  CHECK(std::get<tk::ProtocolError>(tk::decode_reply(bad.data(), bad.size())).message.find("expected 376") != std::string::npos);
  tk::ProbeResult skew = p;
  skew.q0 *= 1.01;
  const auto s = tk::encode_reply(skew);
  CHECK(std::get<tk::ProtocolError>(tk::decode_reply(s.data(), s.size())).message.find("quaternion has norm") != std::string::npos);
  const auto sl = tk::encode_reply_line(skew);
  CHECK(std::holds_alternative<tk::ProtocolError>(tk::decode_reply_line(sl.substr(0, sl.size() - 2))));
  tk::ProbeResult nan = p;
  nan.y = std::nan("");
  const auto n = tk::encode_reply(nan);
  CHECK(std::get<tk::ProtocolError>(tk::decode_reply(n.data(), n.size())).message.find("non-finite") != std::string::npos);
  // Requests: the measurement mode and PointLaser (36 bytes: 12 + three doubles).
  tk::Request r;
  r.command = tk::kCmdSetMeasurementMode;
  r.meas_mode = tk::kMm6DStationary;
  auto e = tk::encode_request(r);
  CHECK(e.size() == 16);
  CHECK(std::get<tk::Request>(tk::decode_request(e.data(), e.size())).meas_mode == tk::kMm6DStationary);
  const auto ml = tk::encode_request_line(r);
  CHECK(std::get<tk::Request>(tk::decode_request_line(ml.substr(0, ml.size() - 2))).meas_mode == tk::kMm6DStationary);
  r.command = tk::kCmdPointLaser;
  r.point[0] = 1234.5, r.point[1] = -0.25, r.point[2] = 99;
  e = tk::encode_request(r);
  CHECK(e.size() == 36);
  const auto pr = std::get<tk::Request>(tk::decode_request(e.data(), e.size()));
  CHECK((pr.point[0] == 1234.5 && pr.point[1] == -0.25 && pr.point[2] == 99));
  const auto pl = tk::encode_request_line(r);
  CHECK(std::get<tk::Request>(tk::decode_request_line(pl.substr(0, pl.size() - 2))).point[0] == 1234.5);
  CHECK(std::holds_alternative<tk::ProtocolError>(tk::decode_request_line("$POINT,1,2*" + std::string("00"))));
}

namespace {
/// A tool of three reflectors 87 mm apart and a probe, moving with `idx` (tracker frame, m).
struct ToolBench {
  std::atomic<int> idx{0};
  static Vector3d centre(int i) { return Vector3d(1.8 + 1e-3 * i, -0.3, 0.4); }
  static Vector3d nest(int id, int i) {
    const double a = 2.0944 * id;  // 120 degrees apart on a 50 mm circle
    return centre(i) + 0.05 * Vector3d(std::cos(a), std::sin(a), 0);
  }
  static Matrix3d rot(int i) { return Eigen::AngleAxisd(0.3 + 0.01 * i, Vector3d(0.2, 1, -0.4).normalized()).toRotationMatrix(); }
  vcan::TrackerEmulatorOptions opts() {
    vcan::TrackerEmulatorOptions o;
    o.position_m = [this] { return nest(0, idx.load()); };
    o.reading = [](const Vector3d& p, std::mt19937_64& rng) {
      std::normal_distribution<double> n(0, 5e-6);
      return Vector3d(p.x() + n(rng), p.y() + n(rng), p.z() + n(rng));
    };
    o.sigma = [](const Vector3d&) { return Vector3d(5e-6, 6e-6, 7e-6); };
    o.nest_ids = {1, 2};
    o.nest_position_m = [this](int id) { return nest(id, idx.load()); };
    o.orientation = [this] { return rot(idx.load()); };
    o.orientation_reading = [](const Matrix3d& R, std::mt19937_64& rng) {
      std::normal_distribution<double> n(0, 1e-4);
      return Matrix3d(Eigen::AngleAxisd(1e-4, Vector3d(n(rng), n(rng), n(rng)).normalized()).toRotationMatrix() * R);
    };
    o.orientation_sigma_rad = [] { return 1e-4; };
    o.seed = 4;
    return o;
  }
  vcan::TrackerEmulator emu{opts()};
};

void exercise_tool(ToolBench& b, drivers::TrackerClient& c) {
  c.connect();
  for (int i = 0; i < 3; ++i) {
    b.idx = i;
    // Each reflector in turn, the beam pointed within a few mm of it (a nominal model's error).
    for (int id : {1, 0, 2}) {
      drivers::MeasureRequest r;
      r.aim_m = ToolBench::nest(id, i) + Vector3d(0.004, -0.003, 0.002);
      const auto m = c.measure(r);
      CHECK((m.p_tracker_m - ToolBench::nest(id, i)).norm() < 3e-5);
      CHECK(!m.has_orientation);
      // Three readings' reported sigmas, as the uncertainty of their mean.
      CHECK(m.std_m.x() == Approx(5e-6 / std::sqrt(3.0)));
      CHECK(m.std_m.z() == Approx(7e-6 / std::sqrt(3.0)));
    }
    CHECK(b.emu.locked() == 2);
    // The probe in 6-DoF mode, after the beam is back on it.
    drivers::MeasureRequest r;
    r.six_dof = true;
    r.aim_m = ToolBench::nest(0, i);
    const auto m = c.measure(r);
    REQUIRE(m.has_orientation);
    CHECK((m.p_tracker_m - ToolBench::nest(0, i)).norm() < 3e-5);
    CHECK(m.q_tracker_probe.angularDistance(Eigen::Quaterniond(ToolBench::rot(i))) < 5e-4);
    CHECK(m.rot_std_rad == Approx(1e-4 / std::sqrt(3.0)));
    CHECK(m.rot_spread_rad > 0);
  }
  // Pointed where no reflector is: no reflector, and not retried.
  drivers::MeasureRequest off;
  off.aim_m = ToolBench::centre(2);  // 50 mm from each nest, the capture radius is 25 mm
  CHECK_THROWS_AS(c.measure(off), drivers::TrackerNoReflector);
  CHECK(b.emu.locked() == -1);
  // 6-DoF with the beam on a plain reflector: refused as no reflector.
  drivers::MeasureRequest wrong;
  wrong.six_dof = true;
  wrong.aim_m = ToolBench::nest(1, 2);
  CHECK_THROWS_AS(c.measure(wrong), drivers::TrackerNoReflector);
  // After a reconnect the client asks for its mode again (the emulator's stays 6-DoF, but the
  // client's connect sets stationary), and the aim.
  b.emu.inject(vcan::TrackerFault::kDisconnect, 1);
  drivers::MeasureRequest again;
  again.six_dof = true;
  again.aim_m = ToolBench::nest(0, 2);
  const auto m = c.measure(again);
  CHECK(m.has_orientation);
  CHECK(m.retries >= 1);
}
}  // namespace

TEST_CASE("a tool of three reflectors and a 6-DoF probe, client and emulator over loopback TCP and a pty", "[tracker][6dof]") {
  for (bool serial : {false, true}) {
    INFO((serial ? "serial" : "tcp"));
    ToolBench b;
    drivers::TrackerClientOptions o;
    o.address = serial ? "serial:" + b.emu.start_serial() : "tcp://127.0.0.1:" + std::to_string(b.emu.start_tcp(0));
    o.request_timeout = std::chrono::milliseconds(1000);
    drivers::TrackerClient c(o);
    exercise_tool(b, c);
  }
  // A tracker without a probe refuses the 6-DoF mode by name.
  vcan::TrackerEmulator plain{vcan::TrackerEmulatorOptions{[] { return Vector3d(2, 0, 0); }, {}, 1, 5.0}};
  drivers::TrackerClientOptions o;
  o.address = "tcp://127.0.0.1:" + std::to_string(plain.start_tcp(0));
  drivers::TrackerClient c(o);
  c.connect();
  drivers::MeasureRequest r;
  r.six_dof = true;
  r.max_retries = 0;
  CHECK_THROWS_WITH(c.measure(r), Catch::Contains("status 75"));
}
