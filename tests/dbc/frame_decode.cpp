// The C++ side of the DBC cross-check (tests/dbc/crosscheck.py):
//   pa10_frame_decode generate FILE SEED N   candump -L lines: every frame at its field
//                                             boundaries, then N random frames of every id
//   pa10_frame_decode decode FILE            one JSON object per frame: {"id", "signals"},
//                                             decoded by protocol.hpp, named as in pa10.dbc
#include "candump.hpp"
#include "pa10/firmware_iface/protocol.hpp"

#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

using namespace pa10;

namespace {
void put(std::FILE* out, double t, const fw::Frame& f) {
  std::fprintf(out, "(%.6f) vcan0 %s#", t, test::candump_id(f.id).c_str());
  for (int i = 0; i < f.dlc; ++i) std::fprintf(out, "%02X", f.data[static_cast<std::size_t>(i)]);
  std::fprintf(out, "\n");
}

int generate(const char* path, unsigned seed, int n) {
  std::FILE* out = std::fopen(path, "w");
  if (!out) return 2;
  double t = 1.0;
  auto emit = [&](const fw::Frame& f) {
    put(out, t, f);
    t += 1e-4;
  };
  const std::int32_t cb[] = {fw::kCountMin, fw::kCountMin + 1, -1, 0, 1, fw::kCountMax - 1, fw::kCountMax};
  for (auto id : {fw::kIdRpdo1, fw::kIdRpdo2, fw::kIdTpdo1, fw::kIdTpdo2}) {
    for (auto a : cb) emit(fw::encode_positions(id, {{a, -a - 1, a == 0 ? fw::kCountMax : a / 2}}));
  }
  for (auto j : cb) {
    for (std::uint16_t w : {std::uint16_t{0}, std::uint16_t{0x000F}, std::uint16_t{0xFFFF}}) {
      for (std::uint8_t s : {std::uint8_t{0}, std::uint8_t{1}, std::uint8_t{240}, std::uint8_t{255}}) {
        emit(fw::encode_command({j, w, s, s % 2 == 1}));
        emit(fw::encode_status({j, w, s, static_cast<std::uint8_t>(255 - s)}));
      }
    }
  }
  emit(fw::encode_sync(1));
  emit(fw::encode_sync(240));
  emit(fw::encode_nmt(fw::NmtCommand::kStart));
  emit(fw::encode_nmt(fw::NmtCommand::kResetComm, 0));
  emit(fw::encode_heartbeat(fw::NmtState::kOperational));
  emit(fw::encode_heartbeat(fw::NmtState::kPreOperational));
  emit(fw::encode_emcy({fw::ErrorCode::kCommandTimeout, 0x81, 7, 0xFFFFFFFFu}));
  emit(fw::encode_emcy({fw::ErrorCode::kEmergencyStop, 0, 0, 0}));
  for (std::uint8_t kind : {std::uint8_t{1}, std::uint8_t{7}, fw::kInjectTrackerBase}) {  // the test hook (29-bit)
    fw::Frame f{fw::kIdFaultInject, 8, {}};
    f.data = {kind, 0x34, 0x12, 0xFF, 0xFF, 0, 0, 0};
    emit(f);
  }
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::int32_t> c(fw::kCountMin, fw::kCountMax);
  std::uniform_int_distribution<int> u16(0, 0xFFFF), u8(0, 255), sc(1, 240);
  for (int k = 0; k < n; ++k) {
    emit(fw::encode_sync(static_cast<std::uint8_t>(sc(rng))));
    for (auto id : {fw::kIdRpdo1, fw::kIdRpdo2, fw::kIdTpdo1, fw::kIdTpdo2}) emit(fw::encode_positions(id, {{c(rng), c(rng), c(rng)}}));
    emit(fw::encode_command({c(rng), static_cast<std::uint16_t>(u16(rng)), static_cast<std::uint8_t>(u8(rng)), u8(rng) % 2 == 1}));
    emit(fw::encode_status({c(rng), static_cast<std::uint16_t>(u16(rng)), static_cast<std::uint8_t>(u8(rng)), static_cast<std::uint8_t>(u8(rng))}));
    emit(fw::encode_emcy({static_cast<fw::ErrorCode>(u16(rng)), static_cast<std::uint8_t>(u8(rng)), static_cast<std::uint8_t>(u8(rng) % 8),
                          static_cast<std::uint32_t>(rng())}));
  }
  std::fclose(out);
  return 0;
}

void positions(const char* prefix, const char* suffix, int first, const fw::Frame& f, std::string& s) {
  const auto p = fw::decode_positions(f);
  char b[96];
  for (int i = 0; i < 3; ++i) {
    std::snprintf(b, sizeof b, "%s\"%s%d%s\": %.17g", s.empty() ? "" : ", ", prefix, first + i, suffix, fw::to_rad(p.counts[static_cast<std::size_t>(i)]));
    s += b;
  }
}

int decode(const char* path) {
  for (const auto& r : test::load_candump(path)) {
    const auto& f = r.f;
    if (fw::expected_dlc(f.id) != 0 && f.dlc != fw::expected_dlc(f.id)) {  // the driver rejects it (wrong-dlc)
      std::printf("{\"id\": %u, \"rejected\": \"dlc\"}\n", f.id & fw::kExtendedMask);
      continue;
    }
    std::string s;
    char b[256];
    switch (f.id) {
      case fw::kIdNmt: std::snprintf(b, sizeof b, "\"nmt_command\": %d, \"nmt_node\": %d", f.data[0], f.data[1]); s = b; break;
      case fw::kIdSync: std::snprintf(b, sizeof b, "\"sync_counter\": %d", f.data[0]); s = b; break;
      case fw::kIdEmcy: {
        const auto e = fw::decode_emcy(f);
        std::snprintf(b, sizeof b, "\"emcy_error_code\": %u, \"emcy_error_register\": %u, \"emcy_joint\": %u, \"emcy_detail\": %u",
                      static_cast<unsigned>(e.code), e.error_register, e.joint, e.detail);
        s = b;
        break;
      }
      case fw::kIdTpdo1: positions("q", "_rad", 1, f, s); break;
      case fw::kIdTpdo2: positions("q", "_rad", 4, f, s); break;
      case fw::kIdRpdo1: positions("q", "_target_rad", 1, f, s); break;
      case fw::kIdRpdo2: positions("q", "_target_rad", 4, f, s); break;
      case fw::kIdTpdo3: {
        const auto st = fw::decode_status(f);
        std::snprintf(b, sizeof b, "\"q7_rad\": %.17g, \"statusword\": %u, \"status_sequence\": %u, \"error_low\": %u", fw::to_rad(st.joint7_counts),
                      st.statusword, st.sequence, st.error_low);
        s = b;
        break;
      }
      case fw::kIdRpdo3: {
        const auto c = fw::decode_command(f);
        std::snprintf(b, sizeof b, "\"q7_target_rad\": %.17g, \"controlword\": %u, \"command_sequence\": %u, \"brake_release\": %d",
                      fw::to_rad(c.joint7_counts), c.controlword, c.sequence, c.brake_release ? 1 : 0);
        s = b;
        break;
      }
      case fw::kIdFaultInject:
        std::snprintf(b, sizeof b, "\"inject_kind\": %d, \"inject_count\": %d, \"inject_param\": %d", f.data[0], f.data[1] | (f.data[2] << 8),
                      f.data[3] | (f.data[4] << 8));
        s = b;
        break;
      case fw::kIdHeartbeat: std::snprintf(b, sizeof b, "\"nmt_state\": %d", f.data[0]); s = b; break;
      default: break;
    }
    std::printf("{\"id\": %u, \"signals\": {%s}}\n", f.id & fw::kExtendedMask, s.c_str());
  }
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "generate" && argc == 5) return generate(argv[2], static_cast<unsigned>(std::atoi(argv[3])), std::atoi(argv[4]));
  if (mode == "decode" && argc == 3) return decode(argv[2]);
  std::fprintf(stderr, "usage: %s generate FILE SEED N | decode FILE\n", argv[0]);
  return 2;
}
