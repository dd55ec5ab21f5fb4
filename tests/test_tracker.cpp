// SMART310 protocols, client and emulator over real loopback TCP and a real pty.
#include "pa10/drivers/tracker_client.hpp"
#include "pa10/vcan/tracker_emulator.hpp"

#include <catch2/catch.hpp>

#include <atomic>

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
