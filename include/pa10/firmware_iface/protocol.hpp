#pragma once
/// @file protocol.hpp
/// The PA10 servo controller's CAN protocol (docs/can-protocol.md). Header-only, no I/O.
/// Shared by the PA10 driver (drivers/) and the controller emulator (vcan/).
///
/// Classic CAN 2.0A at 1 Mbit/s, one node (the arm controller, node id 1), CANopen conventions
/// (CiA 301 NMT / SYNC / EMCY / PDO / heartbeat, CiA 402 state machine and cyclic synchronous
/// position mode) with the departures documented in docs/can-protocol.md.
///
/// Per 2 ms cycle: SYNC (driver) -> 3 RPDOs of targets + controlword (driver) and 3 TPDOs of
/// actual positions + statusword (controller). Positions are signed 21-bit encoder counts of
/// 0.439453125e-3 deg (the PA10's encoder unit, orca-robotics mhipa10arcnet), three per frame.
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>
#include <string_view>

namespace pa10::fw {

inline constexpr int kJoints = 7;
inline constexpr std::uint8_t kNodeId = 1;
inline constexpr int kCycleUs = 2000;  ///< the PA10's bus cycle
inline constexpr double kCyclePeriodS = kCycleUs * 1e-6;
inline constexpr int kWatchdogCycles = 3;  ///< the controller brakes after this many cycles without a command

// ---- identifiers (11-bit) -------------------------------------------------------------------
inline constexpr std::uint32_t kIdNmt = 0x000;
inline constexpr std::uint32_t kIdSync = 0x080;
inline constexpr std::uint32_t kIdEmcy = 0x080 + kNodeId;       ///< 0x081
inline constexpr std::uint32_t kIdTpdo1 = 0x180 + kNodeId;      ///< feedback joints 1-3
inline constexpr std::uint32_t kIdTpdo2 = 0x280 + kNodeId;      ///< feedback joints 4-6
inline constexpr std::uint32_t kIdTpdo3 = 0x380 + kNodeId;      ///< feedback joint 7 + statusword
inline constexpr std::uint32_t kIdRpdo1 = 0x200 + kNodeId;      ///< targets joints 1-3
inline constexpr std::uint32_t kIdRpdo2 = 0x300 + kNodeId;      ///< targets joints 4-6
inline constexpr std::uint32_t kIdRpdo3 = 0x400 + kNodeId;      ///< target joint 7 + controlword
/// Frame::id of a 29-bit (extended) frame carries this flag, as SocketCAN's CAN_EFF_FLAG does.
/// The protocol itself is 11-bit only (CANopen's predefined connection set).
inline constexpr std::uint32_t kExtendedFlag = 0x80000000u;
inline constexpr std::uint32_t kExtendedMask = 0x1FFFFFFFu;
constexpr bool is_extended(std::uint32_t id) { return (id & kExtendedFlag) != 0; }
/// The emulators' test hook (fault injection): a 29-bit frame, so that it lies outside every
/// 11-bit CANopen identifier (0x601 would be the SDO request to node 1); no real controller
/// acts on it, and the driver, which speaks 11-bit frames only, ignores every 29-bit frame.
inline constexpr std::uint32_t kIdFaultInject = kExtendedFlag | 0x1F0A1001u;
/// Fault-injection kinds from this value up are for the tracker emulator (kind - 0x80 =
/// vcan::TrackerFault), which listens on the same bus; the controller emulator ignores them.
inline constexpr std::uint8_t kInjectTrackerBase = 0x80;
inline constexpr std::uint32_t kIdHeartbeat = 0x700 + kNodeId;

struct Frame {
  std::uint32_t id = 0;
  std::uint8_t dlc = 0;
  std::array<std::uint8_t, 8> data{};
};

// ---- scaling ----------------------------------------------------------------------------------
inline constexpr double kCountDeg = 0.439453125e-3;
inline constexpr double kCountRad = kCountDeg * std::numbers::pi / 180.0;  ///< 7.6699e-6 rad
inline constexpr std::int32_t kCountMin = -(1 << 20);                   ///< 21-bit signed
inline constexpr std::int32_t kCountMax = (1 << 20) - 1;                 ///< +-460.8 deg
inline constexpr double kPositionMaxRad = kCountMax * kCountRad;

/// rad -> counts, rounded; nullopt if not finite or outside the 21-bit range.
constexpr std::optional<std::int32_t> to_counts(double rad) {
  if (!(rad == rad) || rad > kPositionMaxRad || rad < kCountMin * kCountRad) return std::nullopt;
  const double c = rad / kCountRad;
  return static_cast<std::int32_t>(c >= 0 ? c + 0.5 : c - 0.5);
}
constexpr double to_rad(std::int32_t counts) { return counts * kCountRad; }

// ---- bit packing (little-endian bit order, as CANopen PDO mapping / DBC "@1") ------------------
constexpr std::uint64_t load_le(const Frame& f) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | f.data[i];
  return v;
}
constexpr void store_le(Frame& f, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
constexpr std::uint64_t field(std::uint64_t v, int start, int bits) {
  return (v >> start) & ((bits == 64) ? ~0ull : ((1ull << bits) - 1));
}
constexpr std::int32_t sign_extend(std::uint64_t raw, int bits) {
  const std::uint64_t m = 1ull << (bits - 1);
  return static_cast<std::int32_t>(static_cast<std::int64_t>((raw ^ m)) - static_cast<std::int64_t>(m));
}

// ---- CiA 402 state machine -------------------------------------------------------------------
enum class State : std::uint8_t {
  kNotReadyToSwitchOn = 0,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,  ///< servo on, brakes released, tracking targets
  kQuickStopActive,   ///< decelerating to standstill, then brakes
  kFaultReactionActive,
  kFault,             ///< brakes on, servo off; leaves only by fault reset
};
std::string_view constexpr to_string(State s) {
  switch (s) {
    case State::kNotReadyToSwitchOn: return "not-ready-to-switch-on";
    case State::kSwitchOnDisabled: return "switch-on-disabled";
    case State::kReadyToSwitchOn: return "ready-to-switch-on";
    case State::kSwitchedOn: return "switched-on";
    case State::kOperationEnabled: return "operation-enabled";
    case State::kQuickStopActive: return "quick-stop-active";
    case State::kFaultReactionActive: return "fault-reaction-active";
    case State::kFault: return "fault";
  }
  return "?";
}

/// Controlword commands (CiA 402 bit patterns).
namespace cw {
inline constexpr std::uint16_t kShutdown = 0x0006;
inline constexpr std::uint16_t kSwitchOn = 0x0007;
inline constexpr std::uint16_t kDisableVoltage = 0x0000;
inline constexpr std::uint16_t kQuickStop = 0x0002;
inline constexpr std::uint16_t kEnableOperation = 0x000F;
inline constexpr std::uint16_t kFaultReset = 0x0080;
inline constexpr std::uint16_t kEmergencyStop = 0x4000;  ///< manufacturer bit 14: e-stop (latches a fault)
}  // namespace cw

enum class Command : std::uint8_t { kNone, kShutdown, kSwitchOn, kDisableVoltage, kQuickStop, kEnableOperation, kFaultReset, kEmergencyStop };

constexpr Command decode_controlword(std::uint16_t c) {
  if (c & cw::kEmergencyStop) return Command::kEmergencyStop;
  if (c & cw::kFaultReset) return Command::kFaultReset;
  if ((c & 0x0002) == 0) return Command::kDisableVoltage;   // xxxx xx0x
  if ((c & 0x0006) == 0x0002) return Command::kQuickStop;    // xxxx x01x
  if ((c & 0x000F) == 0x000F) return Command::kEnableOperation;
  if ((c & 0x0007) == 0x0007) return Command::kSwitchOn;
  if ((c & 0x0007) == 0x0006) return Command::kShutdown;
  return Command::kNone;
}

/// The transition of the controller's state machine for a command (CiA 402 Fig. "drive state
/// machine"); faults enter through `fault()`.
constexpr State transition(State s, Command c) {
  if (c == Command::kEmergencyStop) return State::kFault;
  switch (s) {
    case State::kNotReadyToSwitchOn: return State::kSwitchOnDisabled;
    case State::kSwitchOnDisabled: return c == Command::kShutdown ? State::kReadyToSwitchOn : s;
    case State::kReadyToSwitchOn:
      if (c == Command::kSwitchOn || c == Command::kEnableOperation) return State::kSwitchedOn;
      if (c == Command::kDisableVoltage || c == Command::kQuickStop) return State::kSwitchOnDisabled;
      return s;
    case State::kSwitchedOn:
      if (c == Command::kEnableOperation) return State::kOperationEnabled;
      if (c == Command::kShutdown) return State::kReadyToSwitchOn;
      if (c == Command::kDisableVoltage || c == Command::kQuickStop) return State::kSwitchOnDisabled;
      return s;
    case State::kOperationEnabled:
      if (c == Command::kQuickStop) return State::kQuickStopActive;
      if (c == Command::kShutdown) return State::kReadyToSwitchOn;
      if (c == Command::kSwitchOn) return State::kSwitchedOn;
      if (c == Command::kDisableVoltage) return State::kSwitchOnDisabled;
      return s;
    case State::kQuickStopActive: return c == Command::kDisableVoltage ? State::kSwitchOnDisabled : s;
    case State::kFaultReactionActive: return s;
    case State::kFault: return c == Command::kFaultReset ? State::kSwitchOnDisabled : s;
  }
  return s;
}

/// Statusword bits (CiA 402 plus manufacturer bits 8, 14, 15).
namespace sw {
inline constexpr std::uint16_t kReadyToSwitchOn = 1u << 0;
inline constexpr std::uint16_t kSwitchedOn = 1u << 1;
inline constexpr std::uint16_t kOperationEnabled = 1u << 2;
inline constexpr std::uint16_t kFault = 1u << 3;
inline constexpr std::uint16_t kVoltageEnabled = 1u << 4;
inline constexpr std::uint16_t kQuickStop = 1u << 5;  ///< active low, as in CiA 402
inline constexpr std::uint16_t kSwitchOnDisabled = 1u << 6;
inline constexpr std::uint16_t kWarning = 1u << 7;
inline constexpr std::uint16_t kBrakeReleased = 1u << 8;   ///< manufacturer
inline constexpr std::uint16_t kRemote = 1u << 9;
inline constexpr std::uint16_t kTargetReached = 1u << 10;
inline constexpr std::uint16_t kInternalLimit = 1u << 11;
inline constexpr std::uint16_t kTargetFollowed = 1u << 12;  ///< CSP: drive follows the target
inline constexpr std::uint16_t kFollowingError = 1u << 13;
inline constexpr std::uint16_t kWatchdog = 1u << 14;       ///< manufacturer: commands stopped
inline constexpr std::uint16_t kEmergencyStop = 1u << 15;  ///< manufacturer: e-stop latched
}  // namespace sw

constexpr std::uint16_t state_bits(State s) {
  switch (s) {
    case State::kNotReadyToSwitchOn: return 0;
    case State::kSwitchOnDisabled: return sw::kSwitchOnDisabled | sw::kQuickStop;
    case State::kReadyToSwitchOn: return sw::kReadyToSwitchOn | sw::kQuickStop;
    case State::kSwitchedOn: return sw::kReadyToSwitchOn | sw::kSwitchedOn | sw::kVoltageEnabled | sw::kQuickStop;
    case State::kOperationEnabled:
      return sw::kReadyToSwitchOn | sw::kSwitchedOn | sw::kOperationEnabled | sw::kVoltageEnabled | sw::kQuickStop;
    case State::kQuickStopActive: return sw::kReadyToSwitchOn | sw::kSwitchedOn | sw::kOperationEnabled | sw::kVoltageEnabled;
    case State::kFaultReactionActive: return sw::kReadyToSwitchOn | sw::kSwitchedOn | sw::kOperationEnabled | sw::kFault;
    case State::kFault: return sw::kFault;
  }
  return 0;
}
/// The state a statusword reports (CiA 402 Table "state coding"), nullopt if inconsistent.
constexpr std::optional<State> state_from_statusword(std::uint16_t w) {
  const std::uint16_t m = w & 0x006F;
  if ((w & 0x004F) == 0x0000) return State::kNotReadyToSwitchOn;
  if ((w & 0x004F) == 0x0040) return State::kSwitchOnDisabled;
  if (m == 0x0021) return State::kReadyToSwitchOn;
  if (m == 0x0023) return State::kSwitchedOn;
  if (m == 0x0027) return State::kOperationEnabled;
  if (m == 0x0007) return State::kQuickStopActive;
  if ((w & 0x004F) == 0x000F) return State::kFaultReactionActive;
  if ((w & 0x004F) == 0x0008) return State::kFault;
  return std::nullopt;
}

// ---- error codes (EMCY, CiA 301 classes; 0xFFxx manufacturer) ----------------------------------
enum class ErrorCode : std::uint16_t {
  kNone = 0x0000,
  kCanOverrun = 0x8110,
  kCommandTimeout = 0x8130,   ///< watchdog: kWatchdogCycles without a complete command
  kBusOffRecovered = 0x8140,
  kPdoLength = 0x8210,        ///< RPDO with a wrong DLC
  kFollowingError = 0x8611,
  kJointLimit = 0x8612,       ///< target outside a joint limit
  kStepLimit = 0x8613,        ///< target jumps beyond the per-cycle step
  kSequenceGap = 0xFF01,      ///< RPDO sequence number not the SYNC's
  kEmergencyStop = 0xFF02,
};
constexpr std::string_view to_string(ErrorCode e) {
  switch (e) {
    case ErrorCode::kNone: return "none";
    case ErrorCode::kCanOverrun: return "can-overrun";
    case ErrorCode::kCommandTimeout: return "command-timeout";
    case ErrorCode::kBusOffRecovered: return "bus-off-recovered";
    case ErrorCode::kPdoLength: return "pdo-length";
    case ErrorCode::kFollowingError: return "following-error";
    case ErrorCode::kJointLimit: return "joint-limit";
    case ErrorCode::kStepLimit: return "step-limit";
    case ErrorCode::kSequenceGap: return "sequence-gap";
    case ErrorCode::kEmergencyStop: return "emergency-stop";
  }
  return "unknown";
}

// ---- NMT, heartbeat --------------------------------------------------------------------------
enum class NmtCommand : std::uint8_t { kStart = 0x01, kStop = 0x02, kPreOperational = 0x80, kResetNode = 0x81, kResetComm = 0x82 };
enum class NmtState : std::uint8_t { kBootUp = 0x00, kStopped = 0x04, kOperational = 0x05, kPreOperational = 0x7F };

constexpr Frame encode_nmt(NmtCommand c, std::uint8_t node = kNodeId) {
  Frame f{kIdNmt, 2, {}};
  f.data[0] = static_cast<std::uint8_t>(c);
  f.data[1] = node;
  return f;
}
constexpr Frame encode_heartbeat(NmtState s) {
  Frame f{kIdHeartbeat, 1, {}};
  f.data[0] = static_cast<std::uint8_t>(s);
  return f;
}

// ---- SYNC --------------------------------------------------------------------------------------
/// SYNC with the CiA 301 counter: 1..240, wrapping to 1.
inline constexpr std::uint8_t kSyncCounterMax = 240;
constexpr std::uint8_t next_sync_counter(std::uint8_t c) { return c >= kSyncCounterMax ? 1 : static_cast<std::uint8_t>(c + 1); }
constexpr Frame encode_sync(std::uint8_t counter) {
  Frame f{kIdSync, 1, {}};
  f.data[0] = counter;
  return f;
}

// ---- PDOs: 3 positions of 21 bits (bits 0-20, 21-41, 42-62), bit 63 reserved (0) -------------
// RPDO3 / TPDO3: position of joint 7 (bits 0-20), then
//   RPDO3: controlword u16 (bits 21-36), sequence u8 (bits 37-44) = the SYNC counter answered,
//          flags (bit 45: brake release request), bits 46-63 reserved
//   TPDO3: statusword u16 (bits 21-36), sequence u8 (37-44) = SYNC counter answered,
//          error code low byte (45-52), bits 53-63 reserved
struct PositionsFrame {
  std::array<std::int32_t, 3> counts{};
};

constexpr bool in_range(std::int32_t c) { return c >= kCountMin && c <= kCountMax; }

constexpr Frame encode_positions(std::uint32_t id, const PositionsFrame& p) {
  Frame f{id, 8, {}};
  std::uint64_t v = 0;
  for (int i = 0; i < 3; ++i) v |= (static_cast<std::uint64_t>(p.counts[i]) & 0x1FFFFFull) << (21 * i);
  store_le(f, v);
  return f;
}
constexpr PositionsFrame decode_positions(const Frame& f) {
  const std::uint64_t v = load_le(f);
  PositionsFrame p;
  for (int i = 0; i < 3; ++i) p.counts[i] = sign_extend(field(v, 21 * i, 21), 21);
  return p;
}

struct CommandFrame {  ///< RPDO3
  std::int32_t joint7_counts = 0;
  std::uint16_t controlword = 0;
  std::uint8_t sequence = 0;
  bool brake_release = false;
};
constexpr Frame encode_command(const CommandFrame& c) {
  Frame f{kIdRpdo3, 8, {}};
  const std::uint64_t v = (static_cast<std::uint64_t>(c.joint7_counts) & 0x1FFFFFull) |
                          (static_cast<std::uint64_t>(c.controlword) << 21) |
                          (static_cast<std::uint64_t>(c.sequence) << 37) |
                          (static_cast<std::uint64_t>(c.brake_release ? 1 : 0) << 45);
  store_le(f, v);
  return f;
}
constexpr CommandFrame decode_command(const Frame& f) {
  const std::uint64_t v = load_le(f);
  return {sign_extend(field(v, 0, 21), 21), static_cast<std::uint16_t>(field(v, 21, 16)),
          static_cast<std::uint8_t>(field(v, 37, 8)), field(v, 45, 1) != 0};
}

struct StatusFrame {  ///< TPDO3
  std::int32_t joint7_counts = 0;
  std::uint16_t statusword = 0;
  std::uint8_t sequence = 0;
  std::uint8_t error_low = 0;
};
constexpr Frame encode_status(const StatusFrame& s) {
  Frame f{kIdTpdo3, 8, {}};
  const std::uint64_t v = (static_cast<std::uint64_t>(s.joint7_counts) & 0x1FFFFFull) |
                          (static_cast<std::uint64_t>(s.statusword) << 21) |
                          (static_cast<std::uint64_t>(s.sequence) << 37) |
                          (static_cast<std::uint64_t>(s.error_low) << 45);
  store_le(f, v);
  return f;
}
constexpr StatusFrame decode_status(const Frame& f) {
  const std::uint64_t v = load_le(f);
  return {sign_extend(field(v, 0, 21), 21), static_cast<std::uint16_t>(field(v, 21, 16)),
          static_cast<std::uint8_t>(field(v, 37, 8)), static_cast<std::uint8_t>(field(v, 45, 8))};
}

// ---- EMCY: error code u16, error register u8, joint u8 (0 = arm), detail u32 ----------------
struct Emergency {
  ErrorCode code = ErrorCode::kNone;
  std::uint8_t error_register = 0;
  std::uint8_t joint = 0;
  std::uint32_t detail = 0;
};
constexpr Frame encode_emcy(const Emergency& e) {
  Frame f{kIdEmcy, 8, {}};
  const auto c = static_cast<std::uint16_t>(e.code);
  f.data[0] = static_cast<std::uint8_t>(c);
  f.data[1] = static_cast<std::uint8_t>(c >> 8);
  f.data[2] = e.error_register;
  f.data[3] = e.joint;
  for (int i = 0; i < 4; ++i) f.data[4 + i] = static_cast<std::uint8_t>(e.detail >> (8 * i));
  return f;
}
constexpr Emergency decode_emcy(const Frame& f) {
  Emergency e;
  e.code = static_cast<ErrorCode>(f.data[0] | (f.data[1] << 8));
  e.error_register = f.data[2];
  e.joint = f.data[3];
  e.detail = static_cast<std::uint32_t>(f.data[4] | (f.data[5] << 8) | (f.data[6] << 16)) | (static_cast<std::uint32_t>(f.data[7]) << 24);
  return e;
}

/// Expected DLC per identifier (0 = unknown id).
constexpr std::uint8_t expected_dlc(std::uint32_t id) {
  switch (id) {
    case kIdNmt: return 2;
    case kIdSync: return 1;
    case kIdHeartbeat: return 1;
    case kIdEmcy:
    case kIdTpdo1:
    case kIdTpdo2:
    case kIdTpdo3:
    case kIdRpdo1:
    case kIdRpdo2:
    case kIdRpdo3:
    case kIdFaultInject: return 8;
    default: return 0;
  }
}

// ---- bus load ----------------------------------------------------------------------------------
/// Worst-case bits on the wire of a classic base-format frame with `dlc` bytes, bit stuffing
/// counted (Davis et al. 2007: 47 + 8n + floor((34 + 8n - 1) / 4)), plus 3 bits interframe space
/// included in the 47.
constexpr int worst_case_frame_bits(int dlc) { return 47 + 8 * dlc + (34 + 8 * dlc - 1) / 4; }
/// Cyclic traffic per 2 ms cycle: SYNC (1 byte), 3 RPDOs (8), 3 TPDOs (8).
constexpr int cyclic_bits_per_cycle() { return worst_case_frame_bits(1) + 6 * worst_case_frame_bits(8); }
constexpr double cyclic_bus_load(double bitrate = 1e6) { return cyclic_bits_per_cycle() / (bitrate * kCyclePeriodS); }
static_assert(cyclic_bus_load() <= 0.5, "cyclic traffic must fit in half of a 1 Mbit/s bus");

}  // namespace pa10::fw
