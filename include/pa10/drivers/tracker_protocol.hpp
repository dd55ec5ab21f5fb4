#pragma once
/// @file tracker_protocol.hpp
/// Leica SMART310 / emScon protocols, the subset a calibration campaign needs
/// (docs/tracker-protocol.md). Pure codecs, no I/O; shared by the client and the emulator.
///
/// TCP: the binary layout of Leica's emScon C API (ES_C_API_Def.h): little-endian, 4-byte
/// packing, `long`/enums/ES_BOOL 32-bit. Every packet starts with PacketHeaderT
/// {int32 lPacketSize (whole packet, bytes); int32 type (ES_DataType)}.
/// Serial: our own ASCII line protocol (the SMART310's is not public):
///   $<WORD>[,<field>...]*<HH>\r\n   HH = XOR of the bytes between '$' and '*', two hex digits.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace pa10::tracker {

// ---- emScon enums (values from the public ES_C_API_Def.h) -------------------------------------
enum DataType : std::int32_t {
  kDtCommand = 0,
  kDtError = 1,
  kDtSingleMeasResult = 2,
  kDtStationaryProbeMeasResult = 4,  ///< ProbeStationaryResultT: a 6-DoF probe's stationary result
  kDtSystemStatusChange = 8,
};
enum Command : std::int32_t {
  kCmdGetSystemStatus = 1,
  kCmdSetUnits = 5,
  kCmdGetUnits = 6,
  kCmdInitialize = 7,
  kCmdSetEnvironmentParams = 20,
  kCmdSetMeasurementMode = 24,
  kCmdSetStationaryModeParams = 28,
  kCmdSetReflector = 40,
  kCmdGetReflector = 41,
  kCmdGetReflectors = 42,
  kCmdStartMeasurement = 49,
  kCmdStopMeasurement = 52,
  kCmdGoBirdBath = 54,
  kCmdPointLaser = 58,  ///< point the beam at (x, y, z); the tracker locks on a reflector there
  kCmdFindReflector = 63,
};
enum Status : std::int32_t {
  kRsAllOk = 0,
  kRsServerBusy = 1,
  kRsNotImplemented = 2,
  kRsWrongParameter = 3,
  kRsWrongCurrentReflector = 23,     ///< used for "no reflector"
  kRsNoMeasurementProbe = 75,        ///< 6-DoF mode asked of a tracker without a probe
  kRsTrackerNotInitialized = 39,
  kRsMeasurementStatusNotReady = 10004,  ///< used for "beam broken"
};
enum SystemStatusChange : std::int32_t {
  kSscMeasStatusNotReady = 25,
  kSscMeasStatusReady = 27,
  kSscServerClosing = 998,
};
enum LengthUnit : std::int32_t { kLuMeter = 0, kLuMillimeter = 1, kLuMicron = 2 };
/// ES_MeasMode: the two of the subset.
enum MeasMode : std::int32_t { kMmStationary = 0, kMm6DStationary = 6 };

// ---- packet sizes (4-byte packing) ------------------------------------------------------------
inline constexpr std::int32_t kHeaderSize = 8;
inline constexpr std::int32_t kBasicCommandSize = 12;   ///< header + command
inline constexpr std::int32_t kBasicReplySize = 16;     ///< header + command + status
inline constexpr std::int32_t kErrorSize = 16;          ///< header + command + status
inline constexpr std::int32_t kStatusChangeSize = 12;   ///< header + code
inline constexpr std::int32_t kSingleMeasSize = 156;    ///< ReturnDataT 12 + mode 4 + bool 4 + 17 doubles
/// ProbeStationaryResultT: ReturnDataT 12 + 9 ints (mode, try mode, trigger, rotation status,
/// probe id, field, tip status, tip adapter id and interface) + 41 doubles.
inline constexpr std::int32_t kProbeStationarySize = 376;
inline constexpr std::int32_t kMaxPacketSize = 1024;    ///< anything larger is rejected

struct Units {
  std::int32_t length = kLuMillimeter, angle = 0, temperature = 0, pressure = 0, humidity = 0;
};
struct Environment {
  double temperature_c = 20, pressure_mbar = 1013.25, humidity_rh = 50;
};
struct StationaryParams {
  std::int32_t meas_time_ms = 500;
  bool use_adm = false;
};

/// A request (client -> tracker), with the parameters of the commands that have them.
struct Request {
  Command command = kCmdGetSystemStatus;
  Units units{};
  Environment env{};
  StationaryParams stationary{};
  std::int32_t reflector_id = 0;
  double approx_distance_m = 0;
  MeasMode meas_mode = kMmStationary;  ///< SetMeasurementMode
  double point[3] = {0, 0, 0};         ///< PointLaser: x, y, z in the current length unit
};

/// Replies and events (tracker -> client).
struct CommandReply {
  Command command;
  Status status;
  std::vector<std::int32_t> ints;  ///< command-specific payload (units, reflector id, status words)
};
struct MeasResult {
  Status status = kRsAllOk;
  double x = 0, y = 0, z = 0;        ///< in the current length unit
  double std_x = 0, std_y = 0, std_z = 0, std_total = 0;
  double temperature = 0, pressure = 0, humidity = 0;
};
/// A 6-DoF probe's stationary result (ProbeStationaryResultT): the probe's position, its
/// orientation as a unit quaternion (q0 the scalar part) rotating probe axes into tracker axes,
/// and their standard deviations (length unit; angle unit, radians in the subset).
struct ProbeResult {
  Status status = kRsAllOk;
  std::int32_t probe_id = 1;
  double x = 0, y = 0, z = 0;
  double std_x = 0, std_y = 0, std_z = 0, std_total = 0;
  double q0 = 1, q1 = 0, q2 = 0, q3 = 0;
  double std_rx = 0, std_ry = 0, std_rz = 0, std_rtotal = 0;
  double temperature = 0, pressure = 0, humidity = 0;
};
struct ErrorReply {
  Command command;
  Status status;
};
struct StatusChangeEvent {
  SystemStatusChange code;
};
struct UnknownPacket {
  std::int32_t type;
  std::int32_t size;
};
using Reply = std::variant<CommandReply, MeasResult, ProbeResult, ErrorReply, StatusChangeEvent, UnknownPacket>;

/// A malformed packet or line: the message names the packet type, size or line.
struct ProtocolError {
  std::string message;
};

// ---- TCP (binary) -----------------------------------------------------------------------------
std::vector<std::uint8_t> encode_request(const Request& r);
std::vector<std::uint8_t> encode_reply(const Reply& r);

/// Reassembles packets from a byte stream (partial reads, several packets per read).
class PacketAssembler {
 public:
  void feed(const std::uint8_t* data, std::size_t n);
  /// Next complete packet decoded, a ProtocolError (the stream is then unusable: reconnect),
  /// or nullopt if more bytes are needed.
  std::optional<std::variant<Reply, Request, ProtocolError>> next(bool server_side = false);
  std::size_t buffered() const { return buf_.size(); }

 private:
  std::vector<std::uint8_t> buf_;
};

/// Decode one whole packet (size already checked). Exposed for tests and the fuzzer.
std::variant<Reply, ProtocolError> decode_reply(const std::uint8_t* p, std::size_t n);
std::variant<Request, ProtocolError> decode_request(const std::uint8_t* p, std::size_t n);

// ---- serial (ASCII lines) ----------------------------------------------------------------------
std::string encode_request_line(const Request& r);
std::string encode_reply_line(const Reply& r);
std::uint8_t line_checksum(const std::string& body);
/// Decode one line without its "\r\n" (e.g. "$MEAS,...*5A").
std::variant<Reply, ProtocolError> decode_reply_line(const std::string& line);
std::variant<Request, ProtocolError> decode_request_line(const std::string& line);
inline constexpr std::size_t kMaxLineLength = 512;  ///< a 6-DoF result of 19 numbers in %.17g takes ~300

}  // namespace pa10::tracker
