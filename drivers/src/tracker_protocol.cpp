#include "pa10/drivers/tracker_protocol.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>

namespace pa10::tracker {
namespace {

void put_i32(std::vector<std::uint8_t>& b, std::int32_t v) {
  const auto u = static_cast<std::uint32_t>(v);
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(u >> (8 * i)));
}
void put_f64(std::vector<std::uint8_t>& b, double v) {
  std::uint64_t u;
  std::memcpy(&u, &v, 8);
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<std::uint8_t>(u >> (8 * i)));
}
std::int32_t get_i32(const std::uint8_t* p) {
  std::uint32_t u = 0;
  for (int i = 3; i >= 0; --i) u = (u << 8) | p[i];
  return static_cast<std::int32_t>(u);
}
double get_f64(const std::uint8_t* p) {
  std::uint64_t u = 0;
  for (int i = 7; i >= 0; --i) u = (u << 8) | p[i];
  double v;
  std::memcpy(&v, &u, 8);
  return v;
}
void finish(std::vector<std::uint8_t>& b) {
  const auto n = static_cast<std::int32_t>(b.size());
  for (int i = 0; i < 4; ++i) b[i] = static_cast<std::uint8_t>(static_cast<std::uint32_t>(n) >> (8 * i));
}
std::vector<std::uint8_t> header(std::int32_t type) {
  std::vector<std::uint8_t> b;
  put_i32(b, 0);
  put_i32(b, type);
  return b;
}

/// Request size per command (bytes), 0 = not in the subset.
std::int32_t request_size(std::int32_t c) {
  switch (c) {
    case kCmdGetSystemStatus:
    case kCmdGetUnits:
    case kCmdInitialize:
    case kCmdGetReflector:
    case kCmdGetReflectors:
    case kCmdStartMeasurement:
    case kCmdStopMeasurement:
    case kCmdGoBirdBath: return kBasicCommandSize;
    case kCmdSetUnits: return kBasicCommandSize + 20;
    case kCmdSetEnvironmentParams: return kBasicCommandSize + 24;
    case kCmdSetMeasurementMode:
    case kCmdSetReflector: return kBasicCommandSize + 4;
    case kCmdSetStationaryModeParams:
    case kCmdFindReflector: return kBasicCommandSize + 8;
    case kCmdPointLaser: return kBasicCommandSize + 24;
    default: return 0;
  }
}
/// Reply size per command (kDtCommand packets).
std::int32_t reply_size(std::int32_t c) {
  switch (c) {
    case kCmdGetSystemStatus: return kBasicReplySize + 40;
    case kCmdGetUnits: return kBasicReplySize + 20;
    case kCmdGetReflector: return kBasicReplySize + 4;
    case kCmdGetReflectors: return kBasicReplySize + 84;
    default: return request_size(c) ? kBasicReplySize : 0;
  }
}
std::string num(std::int64_t v) { return std::to_string(v); }

/// The rotation angles of ProbeStationaryResultT, as the emulator fills them: R = Rz(z) Ry(y) Rx(x)
/// of the unit quaternion (q0 scalar). The client reads the quaternion only.
struct Euler {
  double x, y, z;
};
Euler euler_xyz(double w, double x, double y, double z) {
  const double sy = std::clamp(2 * (w * y - z * x), -1.0, 1.0);
  return {std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)), std::asin(sy), std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))};
}
/// A transmitted quaternion is a rotation when its norm is 1 within this (doubles, normalised by the sender).
constexpr double kQuaternionNormTolerance = 1e-6;
std::optional<ProtocolError> check_probe(ProbeResult& q, const std::string& where) {
  for (double v : {q.x, q.y, q.z, q.std_x, q.std_y, q.std_z, q.std_total, q.q0, q.q1, q.q2, q.q3, q.std_rx, q.std_ry, q.std_rz, q.std_rtotal}) {
    if (!std::isfinite(v)) return ProtocolError{"6-DoF result with a non-finite value" + where};
  }
  if (q.status != kRsAllOk) return std::nullopt;  // a failed measurement carries no orientation
  const double n = std::sqrt(q.q0 * q.q0 + q.q1 * q.q1 + q.q2 * q.q2 + q.q3 * q.q3);
  if (!(std::abs(n - 1.0) <= kQuaternionNormTolerance)) {
    char b[96];
    std::snprintf(b, sizeof b, "6-DoF result whose quaternion has norm %.9g, not 1", n);
    return ProtocolError{b + where};
  }
  q.q0 /= n;
  q.q1 /= n;
  q.q2 /= n;
  q.q3 /= n;
  return std::nullopt;
}

}  // namespace

std::vector<std::uint8_t> encode_request(const Request& r) {
  auto b = header(kDtCommand);
  put_i32(b, r.command);
  switch (r.command) {
    case kCmdSetUnits:
      for (auto v : {r.units.length, r.units.angle, r.units.temperature, r.units.pressure, r.units.humidity}) put_i32(b, v);
      break;
    case kCmdSetEnvironmentParams:
      put_f64(b, r.env.temperature_c);
      put_f64(b, r.env.pressure_mbar);
      put_f64(b, r.env.humidity_rh);
      break;
    case kCmdSetMeasurementMode: put_i32(b, r.meas_mode); break;
    case kCmdPointLaser:
      for (double v : r.point) put_f64(b, v);
      break;
    case kCmdSetStationaryModeParams:
      put_i32(b, r.stationary.meas_time_ms);
      put_i32(b, r.stationary.use_adm ? 1 : 0);
      break;
    case kCmdSetReflector: put_i32(b, r.reflector_id); break;
    case kCmdFindReflector: put_f64(b, r.approx_distance_m); break;
    default: break;
  }
  finish(b);
  return b;
}

std::vector<std::uint8_t> encode_reply(const Reply& r) {
  std::vector<std::uint8_t> b;
  if (const auto* c = std::get_if<CommandReply>(&r)) {
    b = header(kDtCommand);
    put_i32(b, c->command);
    put_i32(b, c->status);
    const std::int32_t want = reply_size(c->command);
    for (std::size_t i = 0; static_cast<std::int32_t>(b.size()) < want; ++i) put_i32(b, i < c->ints.size() ? c->ints[i] : 0);
  } else if (const auto* m = std::get_if<MeasResult>(&r)) {
    b = header(kDtSingleMeasResult);
    put_i32(b, m->status);
    put_i32(b, 0);  // ES_MM_Stationary
    put_i32(b, 0);  // bIsTryMode
    for (double v : {m->x, m->y, m->z, m->std_x, m->std_y, m->std_z, m->std_total, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                     m->temperature, m->pressure, m->humidity}) {
      put_f64(b, v);
    }
  } else if (const auto* q = std::get_if<ProbeResult>(&r)) {
    b = header(kDtStationaryProbeMeasResult);
    put_i32(b, q->status);
    // measMode, bIsTryMode, triggerStatus, lRotationStatus, iInternalProbeId, iFieldNumber,
    // tipStatus, iInternalTipAdapterId, iTipAdapterInterface
    for (std::int32_t v : {static_cast<std::int32_t>(kMm6DStationary), 0, 0, 0, q->probe_id, 0, 0, 0, 0}) put_i32(b, v);
    const Euler e = euler_xyz(q->q0, q->q1, q->q2, q->q3);
    for (double v : {q->x, q->y, q->z, q->std_x, q->std_y, q->std_z, q->std_total, 0.0, 0.0, 0.0,  // position, its covariance
                     0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,                                           // a-priori position
                     q->q0, q->q1, q->q2, q->q3, e.x, e.y, e.z,                                   // orientation
                     q->std_rx, q->std_ry, q->std_rz, q->std_rtotal, 0.0, 0.0, 0.0,               // its covariance
                     0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,                                           // a-priori orientation
                     q->temperature, q->pressure, q->humidity}) {
      put_f64(b, v);
    }
  } else if (const auto* e = std::get_if<ErrorReply>(&r)) {
    b = header(kDtError);
    put_i32(b, e->command);
    put_i32(b, e->status);
  } else if (const auto* s = std::get_if<StatusChangeEvent>(&r)) {
    b = header(kDtSystemStatusChange);
    put_i32(b, s->code);
  } else {
    const auto& u = std::get<UnknownPacket>(r);
    b = header(u.type);
    while (static_cast<std::int32_t>(b.size()) < u.size) b.push_back(0);
  }
  finish(b);
  return b;
}

std::variant<Reply, ProtocolError> decode_reply(const std::uint8_t* p, std::size_t n) {
  if (n < static_cast<std::size_t>(kHeaderSize)) return ProtocolError{"packet of " + num(n) + " bytes is shorter than its header"};
  const std::int32_t size = get_i32(p), type = get_i32(p + 4);
  if (size != static_cast<std::int32_t>(n)) return ProtocolError{"packet header says " + num(size) + " bytes, got " + num(n)};
  auto expect = [&](std::int32_t want, const char* what) -> std::optional<ProtocolError> {
    if (size != want) return ProtocolError{std::string(what) + " packet (type " + num(type) + ") of " + num(size) + " bytes, expected " + num(want)};
    return std::nullopt;
  };
  switch (type) {
    case kDtCommand: {
      if (size < kBasicReplySize) return ProtocolError{"command reply of " + num(size) + " bytes, expected >= 16"};
      const std::int32_t cmd = get_i32(p + 8);
      const std::int32_t want = reply_size(cmd);
      if (want == 0) return ProtocolError{"reply to unknown command " + num(cmd)};
      if (auto e = expect(want, "command reply")) return *e;
      CommandReply r{static_cast<Command>(cmd), static_cast<Status>(get_i32(p + 12)), {}};
      for (std::int32_t off = kBasicReplySize; off + 4 <= size; off += 4) r.ints.push_back(get_i32(p + off));
      return Reply{r};
    }
    case kDtSingleMeasResult: {
      if (auto e = expect(kSingleMeasSize, "single measurement")) return *e;
      MeasResult m;
      m.status = static_cast<Status>(get_i32(p + 8));
      const std::uint8_t* d = p + 20;
      m.x = get_f64(d);
      m.y = get_f64(d + 8);
      m.z = get_f64(d + 16);
      m.std_x = get_f64(d + 24);
      m.std_y = get_f64(d + 32);
      m.std_z = get_f64(d + 40);
      m.std_total = get_f64(d + 48);
      m.temperature = get_f64(d + 112);
      m.pressure = get_f64(d + 120);
      m.humidity = get_f64(d + 128);
      for (double v : {m.x, m.y, m.z, m.std_x, m.std_y, m.std_z, m.std_total}) {
        if (!std::isfinite(v)) return ProtocolError{"single measurement with a non-finite value"};
      }
      return Reply{m};
    }
    case kDtStationaryProbeMeasResult: {
      if (auto e = expect(kProbeStationarySize, "6-DoF stationary result")) return *e;
      ProbeResult q;
      q.status = static_cast<Status>(get_i32(p + 8));
      q.probe_id = get_i32(p + 28);
      const std::uint8_t* d = p + 48;
      auto at = [&](int i) { return get_f64(d + 8 * i); };
      q.x = at(0), q.y = at(1), q.z = at(2);
      q.std_x = at(3), q.std_y = at(4), q.std_z = at(5), q.std_total = at(6);
      q.q0 = at(17), q.q1 = at(18), q.q2 = at(19), q.q3 = at(20);
      q.std_rx = at(24), q.std_ry = at(25), q.std_rz = at(26), q.std_rtotal = at(27);
      q.temperature = at(38), q.pressure = at(39), q.humidity = at(40);
      if (auto e = check_probe(q, "")) return *e;
      return Reply{q};
    }
    case kDtError: {
      if (auto e = expect(kErrorSize, "error")) return *e;
      return Reply{ErrorReply{static_cast<Command>(get_i32(p + 8)), static_cast<Status>(get_i32(p + 12))}};
    }
    case kDtSystemStatusChange: {
      if (auto e = expect(kStatusChangeSize, "system status change")) return *e;
      return Reply{StatusChangeEvent{static_cast<SystemStatusChange>(get_i32(p + 8))}};
    }
    default: return Reply{UnknownPacket{type, size}};
  }
}

std::variant<Request, ProtocolError> decode_request(const std::uint8_t* p, std::size_t n) {
  if (n < static_cast<std::size_t>(kBasicCommandSize)) return ProtocolError{"request of " + num(n) + " bytes, expected >= 12"};
  const std::int32_t size = get_i32(p), type = get_i32(p + 4), cmd = get_i32(p + 8);
  if (size != static_cast<std::int32_t>(n)) return ProtocolError{"request header says " + num(size) + " bytes, got " + num(n)};
  if (type != kDtCommand) return ProtocolError{"request of type " + num(type) + ", expected ES_DT_Command (0)"};
  const std::int32_t want = request_size(cmd);
  if (want == 0) return ProtocolError{"command " + num(cmd) + " is not in the supported subset"};
  if (size != want) return ProtocolError{"command " + num(cmd) + " of " + num(size) + " bytes, expected " + num(want)};
  Request r;
  r.command = static_cast<Command>(cmd);
  const std::uint8_t* d = p + 12;
  switch (cmd) {
    case kCmdSetUnits: r.units = {get_i32(d), get_i32(d + 4), get_i32(d + 8), get_i32(d + 12), get_i32(d + 16)}; break;
    case kCmdSetEnvironmentParams: r.env = {get_f64(d), get_f64(d + 8), get_f64(d + 16)}; break;
    case kCmdSetStationaryModeParams: r.stationary = {get_i32(d), get_i32(d + 4) != 0}; break;
    case kCmdSetReflector: r.reflector_id = get_i32(d); break;
    case kCmdFindReflector: r.approx_distance_m = get_f64(d); break;
    case kCmdSetMeasurementMode: r.meas_mode = static_cast<MeasMode>(get_i32(d)); break;
    case kCmdPointLaser:
      for (int i = 0; i < 3; ++i) r.point[i] = get_f64(d + 8 * i);
      for (double v : r.point) {
        if (!std::isfinite(v)) return ProtocolError{"PointLaser with a non-finite coordinate"};
      }
      break;
    default: break;
  }
  return r;
}

void PacketAssembler::feed(const std::uint8_t* data, std::size_t n) { buf_.insert(buf_.end(), data, data + n); }

std::optional<std::variant<Reply, Request, ProtocolError>> PacketAssembler::next(bool server_side) {
  if (buf_.size() < 4) return std::nullopt;
  const std::int32_t size = get_i32(buf_.data());
  if (size < kHeaderSize || size > kMaxPacketSize) {
    buf_.clear();
    return std::variant<Reply, Request, ProtocolError>{ProtocolError{
        std::string(size < kHeaderSize ? "undersize" : "oversize") + " packet: header says " + num(size) + " bytes (limits " +
        num(kHeaderSize) + ".." + num(kMaxPacketSize) + ")"}};
  }
  if (buf_.size() < static_cast<std::size_t>(size)) return std::nullopt;
  std::vector<std::uint8_t> pkt(buf_.begin(), buf_.begin() + size);
  buf_.erase(buf_.begin(), buf_.begin() + size);
  if (server_side) {
    auto r = decode_request(pkt.data(), pkt.size());
    if (auto* e = std::get_if<ProtocolError>(&r)) return std::variant<Reply, Request, ProtocolError>{*e};
    return std::variant<Reply, Request, ProtocolError>{std::get<Request>(r)};
  }
  auto r = decode_reply(pkt.data(), pkt.size());
  if (auto* e = std::get_if<ProtocolError>(&r)) return std::variant<Reply, Request, ProtocolError>{*e};
  return std::variant<Reply, Request, ProtocolError>{std::get<Reply>(r)};
}

// ---- serial ------------------------------------------------------------------------------------
namespace {
const std::map<std::string, Command> kWords = {
    {"STATUS", kCmdGetSystemStatus}, {"UNITS", kCmdSetUnits},       {"GETUNITS", kCmdGetUnits},
    {"INIT", kCmdInitialize},        {"ENV", kCmdSetEnvironmentParams}, {"MODE", kCmdSetMeasurementMode},
    {"STAT", kCmdSetStationaryModeParams}, {"REFL", kCmdSetReflector}, {"GETREFL", kCmdGetReflector},
    {"GETREFLS", kCmdGetReflectors}, {"MEAS", kCmdStartMeasurement}, {"STOP", kCmdStopMeasurement},
    {"BIRD", kCmdGoBirdBath},        {"FIND", kCmdFindReflector}, {"POINT", kCmdPointLaser}};
std::string word_of(Command c) {
  for (const auto& [w, cmd] : kWords) {
    if (cmd == c) return w;
  }
  return "CMD" + std::to_string(static_cast<int>(c));
}
std::string fmt(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
std::string frame_line(const std::string& body) {
  char cs[4];
  std::snprintf(cs, sizeof cs, "%02X", line_checksum(body));
  return "$" + body + "*" + cs + "\r\n";
}
struct Fields {
  std::vector<std::string> f;
};
std::variant<Fields, ProtocolError> split_line(const std::string& line) {
  if (line.size() > kMaxLineLength) return ProtocolError{"line of " + num(line.size()) + " characters (limit " + num(kMaxLineLength) + ")"};
  if (line.empty() || line[0] != '$') return ProtocolError{"line does not start with '$': '" + line.substr(0, 40) + "'"};
  const auto star = line.rfind('*');
  if (star == std::string::npos || star + 3 != line.size()) return ProtocolError{"line without '*HH' checksum: '" + line.substr(0, 40) + "'"};
  const std::string body = line.substr(1, star - 1);
  unsigned cs = 0;
  const auto [ptr, ec] = std::from_chars(line.data() + star + 1, line.data() + line.size(), cs, 16);
  if (ec != std::errc() || ptr != line.data() + line.size()) return ProtocolError{"bad checksum digits in '" + line.substr(0, 40) + "'"};
  if (cs != line_checksum(body)) {
    char b[64];
    std::snprintf(b, sizeof b, "checksum mismatch: line says %02X, computed %02X", cs, line_checksum(body));
    return ProtocolError{b};
  }
  Fields out;
  std::size_t start = 0;
  for (;;) {
    const auto c = body.find(',', start);
    out.f.push_back(body.substr(start, c == std::string::npos ? std::string::npos : c - start));
    if (c == std::string::npos) break;
    start = c + 1;
  }
  return out;
}
template <class T>
bool parse_num(const std::string& s, T& v) {
  if (s.empty()) return false;
  if constexpr (std::is_floating_point_v<T>) {
    char* end = nullptr;
    v = std::strtod(s.c_str(), &end);
    return end == s.c_str() + s.size() && std::isfinite(v);
  } else {
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    return ec == std::errc() && p == s.data() + s.size();
  }
}
}  // namespace

std::uint8_t line_checksum(const std::string& body) {
  std::uint8_t c = 0;
  for (char ch : body) c ^= static_cast<std::uint8_t>(ch);
  return c;
}

std::string encode_request_line(const Request& r) {
  std::string b = word_of(r.command);
  switch (r.command) {
    case kCmdSetUnits:
      for (auto v : {r.units.length, r.units.angle, r.units.temperature, r.units.pressure, r.units.humidity}) b += "," + num(v);
      break;
    case kCmdSetEnvironmentParams: b += "," + fmt(r.env.temperature_c) + "," + fmt(r.env.pressure_mbar) + "," + fmt(r.env.humidity_rh); break;
    case kCmdSetMeasurementMode: b += "," + num(r.meas_mode); break;
    case kCmdPointLaser: b += "," + fmt(r.point[0]) + "," + fmt(r.point[1]) + "," + fmt(r.point[2]); break;
    case kCmdSetStationaryModeParams: b += "," + num(r.stationary.meas_time_ms) + "," + (r.stationary.use_adm ? "1" : "0"); break;
    case kCmdSetReflector: b += "," + num(r.reflector_id); break;
    case kCmdFindReflector: b += "," + fmt(r.approx_distance_m); break;
    default: break;
  }
  return frame_line(b);
}

std::string encode_reply_line(const Reply& r) {
  std::string b;
  if (const auto* c = std::get_if<CommandReply>(&r)) {
    b = "OK," + num(c->command) + "," + num(c->status);
    for (auto v : c->ints) b += "," + num(v);
  } else if (const auto* m = std::get_if<MeasResult>(&r)) {
    b = "MEAS," + num(m->status);
    for (double v : {m->x, m->y, m->z, m->std_x, m->std_y, m->std_z, m->std_total, m->temperature, m->pressure, m->humidity}) b += "," + fmt(v);
  } else if (const auto* q = std::get_if<ProbeResult>(&r)) {
    b = "MEAS6," + num(q->status);
    for (double v : {q->x, q->y, q->z, q->std_x, q->std_y, q->std_z, q->std_total, q->q0, q->q1, q->q2, q->q3, q->std_rx, q->std_ry,
                     q->std_rz, q->std_rtotal, q->temperature, q->pressure, q->humidity}) {
      b += "," + fmt(v);
    }
  } else if (const auto* e = std::get_if<ErrorReply>(&r)) {
    b = "ERR," + num(e->command) + "," + num(e->status);
  } else if (const auto* s = std::get_if<StatusChangeEvent>(&r)) {
    b = "EVT," + num(s->code);
  } else {
    b = "X" + num(std::get<UnknownPacket>(r).type);
  }
  return frame_line(b);
}

std::variant<Reply, ProtocolError> decode_reply_line(const std::string& line) {
  auto sp = split_line(line);
  if (auto* e = std::get_if<ProtocolError>(&sp)) return *e;
  const auto& f = std::get<Fields>(sp).f;
  auto bad = [&](const std::string& what) { return ProtocolError{what + " in '" + line.substr(0, 60) + "'"}; };
  if (f[0] == "OK") {
    if (f.size() < 3) return bad("OK needs command and status");
    std::int32_t c = 0, s = 0;
    if (!parse_num(f[1], c) || !parse_num(f[2], s)) return bad("bad number");
    CommandReply r{static_cast<Command>(c), static_cast<Status>(s), {}};
    for (std::size_t i = 3; i < f.size(); ++i) {
      std::int32_t v = 0;
      if (!parse_num(f[i], v)) return bad("bad number in field " + num(i));
      r.ints.push_back(v);
    }
    return Reply{r};
  }
  if (f[0] == "MEAS") {
    if (f.size() != 12) return bad("MEAS needs 11 fields, got " + num(f.size() - 1));
    MeasResult m;
    std::int32_t s = 0;
    if (!parse_num(f[1], s)) return bad("bad status");
    m.status = static_cast<Status>(s);
    double* dst[] = {&m.x, &m.y, &m.z, &m.std_x, &m.std_y, &m.std_z, &m.std_total, &m.temperature, &m.pressure, &m.humidity};
    for (int i = 0; i < 10; ++i) {
      if (!parse_num(f[2 + i], *dst[i])) return bad("bad number in field " + num(2 + i));
    }
    return Reply{m};
  }
  if (f[0] == "MEAS6") {
    if (f.size() != 20) return bad("MEAS6 needs 19 fields, got " + num(f.size() - 1));
    ProbeResult q;
    std::int32_t s = 0;
    if (!parse_num(f[1], s)) return bad("bad status");
    q.status = static_cast<Status>(s);
    double* dst[] = {&q.x,  &q.y,  &q.z,  &q.std_x,  &q.std_y,  &q.std_z,  &q.std_total,  &q.q0,          &q.q1,      &q.q2,
                     &q.q3, &q.std_rx, &q.std_ry, &q.std_rz, &q.std_rtotal, &q.temperature, &q.pressure, &q.humidity};
    for (int i = 0; i < 18; ++i) {
      if (!parse_num(f[2 + i], *dst[i])) return bad("bad number in field " + num(2 + i));
    }
    if (auto e = check_probe(q, " in '" + line.substr(0, 60) + "'")) return *e;
    return Reply{q};
  }
  if (f[0] == "ERR") {
    std::int32_t c = 0, s = 0;
    if (f.size() != 3 || !parse_num(f[1], c) || !parse_num(f[2], s)) return bad("ERR needs command and status");
    return Reply{ErrorReply{static_cast<Command>(c), static_cast<Status>(s)}};
  }
  if (f[0] == "EVT") {
    std::int32_t c = 0;
    if (f.size() != 2 || !parse_num(f[1], c)) return bad("EVT needs a code");
    return Reply{StatusChangeEvent{static_cast<SystemStatusChange>(c)}};
  }
  return Reply{UnknownPacket{-1, static_cast<std::int32_t>(line.size())}};
}

std::variant<Request, ProtocolError> decode_request_line(const std::string& line) {
  auto sp = split_line(line);
  if (auto* e = std::get_if<ProtocolError>(&sp)) return *e;
  const auto& f = std::get<Fields>(sp).f;
  auto bad = [&](const std::string& what) { return ProtocolError{what + " in '" + line.substr(0, 60) + "'"}; };
  const auto it = kWords.find(f[0]);
  if (it == kWords.end()) return bad("unknown command word '" + f[0] + "'");
  Request r;
  r.command = it->second;
  auto need = [&](std::size_t k) { return f.size() == k + 1; };
  switch (r.command) {
    case kCmdSetUnits:
      if (!need(5) || !parse_num(f[1], r.units.length) || !parse_num(f[2], r.units.angle) || !parse_num(f[3], r.units.temperature) ||
          !parse_num(f[4], r.units.pressure) || !parse_num(f[5], r.units.humidity)) {
        return bad("UNITS needs 5 integers");
      }
      break;
    case kCmdSetEnvironmentParams:
      if (!need(3) || !parse_num(f[1], r.env.temperature_c) || !parse_num(f[2], r.env.pressure_mbar) || !parse_num(f[3], r.env.humidity_rh)) {
        return bad("ENV needs 3 numbers");
      }
      break;
    case kCmdSetMeasurementMode: {
      std::int32_t m = 0;
      if (!need(1) || !parse_num(f[1], m)) return bad("MODE needs a measurement mode");
      r.meas_mode = static_cast<MeasMode>(m);
      break;
    }
    case kCmdPointLaser:
      if (!need(3) || !parse_num(f[1], r.point[0]) || !parse_num(f[2], r.point[1]) || !parse_num(f[3], r.point[2])) {
        return bad("POINT needs x, y and z");
      }
      break;
    case kCmdSetStationaryModeParams: {
      int adm = 0;
      if (!need(2) || !parse_num(f[1], r.stationary.meas_time_ms) || !parse_num(f[2], adm)) return bad("STAT needs time and ADM flag");
      r.stationary.use_adm = adm != 0;
      break;
    }
    case kCmdSetReflector:
      if (!need(1) || !parse_num(f[1], r.reflector_id)) return bad("REFL needs an id");
      break;
    case kCmdFindReflector:
      if (!need(1) || !parse_num(f[1], r.approx_distance_m)) return bad("FIND needs a distance");
      break;
    default:
      if (!need(0)) return bad(f[0] + " takes no fields");
  }
  return r;
}

}  // namespace pa10::tracker
