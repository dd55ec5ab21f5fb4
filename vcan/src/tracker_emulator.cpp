#include "pa10/vcan/tracker_emulator.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <Eigen/Geometry>

#include <cstring>
#include <stdexcept>

namespace pa10::vcan {

namespace tk = pa10::tracker;

TrackerEmulatorOptions twin_tracker_options(const DigitalTwin& twin, VisitScatter& scatter, std::function<JointVector()> joints,
                                            unsigned seed) {
  TrackerEmulatorOptions tc;
  const DigitalTwin* t = &twin;
  VisitScatter* sc = &scatter;
  // The stop's scatter moves the whole tool alike (a small displacement of the flange).
  tc.position_m = [t, sc, joints] {
    const JointVector q = joints();
    return Vector3d(t->true_position(q) + sc->at(q));
  };
  tc.reading = [t, sc, joints](const Vector3d& p, std::mt19937_64& rng) { return t->tracker_reading(p, rng, sc->factor(joints())); };
  tc.sigma = [t, sc, joints](const Vector3d& p) { return t->tracker_sigma(p, sc->factor(joints())); };
  tc.nest_ids = twin.true_tool().smr;
  tc.nest_position_m = [t, sc, joints](int id) {
    const JointVector q = joints();
    return Vector3d(t->true_position(q, id) + sc->at(q));
  };
  if (twin.true_tool().probe) {
    tc.orientation = [t, joints] { return t->true_orientation(joints()); };
    tc.orientation_reading = [t, sc, joints](const Matrix3d& R, std::mt19937_64& rng) {
      return t->orientation_reading(R, rng, sc->factor(joints()));
    };
    tc.orientation_sigma_rad = [t, sc, joints] { return t->orientation_sigma(sc->factor(joints())); };
  }
  tc.seed = seed;
  return tc;
}

TrackerEmulator::TrackerEmulator(TrackerEmulatorOptions cfg) : cfg_(std::move(cfg)), rng_(cfg_.seed) {}
TrackerEmulator::~TrackerEmulator() { stop(); }

void TrackerEmulator::inject(TrackerFault f, int count, int param) {
  std::lock_guard<std::mutex> l(m_);
  fault_ = f;
  fault_count_ = count;
  fault_param_ = param;
}

std::vector<tk::Reply> TrackerEmulator::handle(const tk::Request& r, bool& disconnect, int& delay_ms, int& garbage, bool& unknown) {
  std::lock_guard<std::mutex> l(m_);
  disconnect = false;
  delay_ms = garbage = 0;
  unknown = false;
  if (fault_count_ > 0) {
    switch (fault_) {
      case TrackerFault::kDisconnect: disconnect = true; --fault_count_; return {};
      case TrackerFault::kSlowReply: delay_ms = fault_param_; --fault_count_; break;
      case TrackerFault::kGarbage: garbage = fault_param_; --fault_count_; break;
      case TrackerFault::kUnknownPacket: unknown = true; --fault_count_; break;
      default: break;
    }
  }
  std::vector<tk::Reply> out;
  tk::CommandReply ok{r.command, tk::kRsAllOk, {}};
  switch (r.command) {
    case tk::kCmdInitialize: initialized_ = true; break;
    case tk::kCmdGetSystemStatus: ok.ints = {0, 5, 3, 2, 3, 6, 0, 0, 0, 310}; break;
    case tk::kCmdGetUnits: ok.ints = {tk::kLuMillimeter, 0, 0, 0, 0}; break;
    case tk::kCmdSetUnits:
      if (r.units.length != tk::kLuMillimeter) return {tk::ErrorReply{r.command, tk::kRsWrongParameter}};
      break;
    case tk::kCmdGetReflector: ok.ints = {1}; break;
    case tk::kCmdSetMeasurementMode:
      if (r.meas_mode == tk::kMm6DStationary && !cfg_.orientation) return {tk::ErrorReply{r.command, tk::kRsNoMeasurementProbe}};
      if (r.meas_mode != tk::kMmStationary && r.meas_mode != tk::kMm6DStationary) return {tk::ErrorReply{r.command, tk::kRsWrongParameter}};
      mode_ = r.meas_mode;
      break;
    case tk::kCmdPointLaser: {
      // The beam goes to the pointed place (mm, the only unit the emulator accepts) and locks on
      // the nearest reflector within the capture radius.
      const Vector3d at = Vector3d(r.point[0], r.point[1], r.point[2]) * 1e-3;
      double best = cfg_.capture_radius_m;
      locked_ = -1;
      if (cfg_.position_m) {
        const double d = (cfg_.position_m() - at).norm();
        if (d <= best) best = d, locked_ = 0;
      }
      for (int id : cfg_.nest_ids) {
        const double d = (cfg_.nest_position_m(id) - at).norm();
        if (d <= best) best = d, locked_ = id;
      }
      break;
    }
    case tk::kCmdGetReflectors: ok.ints = {1, 1, 1}; break;
    case tk::kCmdStartMeasurement: {
      if (!initialized_) return {tk::ErrorReply{r.command, tk::kRsTrackerNotInitialized}};
      if (fault_count_ > 0 && (fault_ == TrackerFault::kBeamBreak || fault_ == TrackerFault::kNoReflector)) {
        const auto st = fault_ == TrackerFault::kBeamBreak ? tk::kRsMeasurementStatusNotReady : tk::kRsWrongCurrentReflector;
        --fault_count_;
        return {tk::StatusChangeEvent{tk::kSscMeasStatusNotReady}, tk::ErrorReply{r.command, st}};
      }
      if (locked_ < 0 || (mode_ == tk::kMm6DStationary && locked_ != 0)) {
        // No reflector in the beam (pointed where there is none), or a plain reflector in 6-DoF mode.
        return {tk::StatusChangeEvent{tk::kSscMeasStatusNotReady}, tk::ErrorReply{r.command, tk::kRsWrongCurrentReflector}};
      }
      out.push_back(ok);
      const Vector3d truth = locked_ == 0 ? cfg_.position_m() : cfg_.nest_position_m(locked_);
      const Vector3d p = cfg_.reading ? cfg_.reading(truth, rng_) : truth;
      const Vector3d sig = cfg_.sigma ? cfg_.sigma(truth) : Vector3d::Constant(cfg_.repeatability_ppm * 1e-6 * truth.norm());
      // The fields a 3D and a 6-DoF result share: the position, its sigmas, the weather (mm, set at SetUnits).
      auto fill = [&](auto& m) {
        m.x = p.x() * 1e3;
        m.y = p.y() * 1e3;
        m.z = p.z() * 1e3;
        m.std_x = sig.x() * 1e3;
        m.std_y = sig.y() * 1e3;
        m.std_z = sig.z() * 1e3;
        m.std_total = sig.norm() * 1e3;
        m.temperature = 20.0;
        m.pressure = 1013.25;
        m.humidity = 45.0;
      };
      if (mode_ == tk::kMm6DStationary) {
        const Matrix3d R = cfg_.orientation_reading ? cfg_.orientation_reading(cfg_.orientation(), rng_) : cfg_.orientation();
        const Eigen::Quaterniond q(R);
        const double srot = cfg_.orientation_sigma_rad ? cfg_.orientation_sigma_rad() : 0.0;
        tk::ProbeResult m;
        fill(m);
        m.q0 = q.w(), m.q1 = q.x(), m.q2 = q.y(), m.q3 = q.z();
        m.std_rx = m.std_ry = m.std_rz = srot;
        m.std_rtotal = std::sqrt(3.0) * srot;
        out.push_back(m);
      } else {
        tk::MeasResult m;
        fill(m);
        out.push_back(m);
      }
      ++measurements_;
      return out;
    }
    default: break;
  }
  out.push_back(ok);
  return out;
}

int TrackerEmulator::locked() const {
  std::lock_guard<std::mutex> l(m_);
  return locked_;
}

int TrackerEmulator::start_tcp(int port) {
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
  const int one = 1;
  ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(listen_fd_, 4) != 0) {
    throw std::runtime_error("tracker emulator: cannot listen on 127.0.0.1:" + std::to_string(port) + ": " + std::strerror(errno));
  }
  socklen_t len = sizeof a;
  ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len);
  tcp_thread_ = std::thread([this] { serve_tcp(); });
  return ntohs(a.sin_port);
}

std::string TrackerEmulator::start_serial() {
  pty_master_ = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (pty_master_ < 0 || ::grantpt(pty_master_) != 0 || ::unlockpt(pty_master_) != 0) {
    throw std::runtime_error(std::string("tracker emulator: no pty: ") + std::strerror(errno));
  }
  termios t{};
  ::tcgetattr(pty_master_, &t);
  ::cfmakeraw(&t);
  ::tcsetattr(pty_master_, TCSANOW, &t);
  const std::string path = ::ptsname(pty_master_);
  // Raw mode on the slave too, so that the client's bytes arrive unchanged.
  const int s = ::open(path.c_str(), O_RDWR | O_NOCTTY);
  if (s >= 0) {
    ::tcgetattr(s, &t);
    ::cfmakeraw(&t);
    ::tcsetattr(s, TCSANOW, &t);
    ::close(s);
  }
  serial_thread_ = std::thread([this] { serve_serial(); });
  return path;
}

void TrackerEmulator::stop() {
  stop_ = true;
  if (tcp_thread_.joinable()) tcp_thread_.join();
  if (serial_thread_.joinable()) serial_thread_.join();
  if (listen_fd_ >= 0) ::close(listen_fd_);
  if (pty_master_ >= 0) ::close(pty_master_);
  listen_fd_ = pty_master_ = -1;
}

namespace {
bool wait_readable(int fd, int ms) {
  pollfd p{fd, POLLIN, 0};
  return ::poll(&p, 1, ms) > 0;
}
void write_all(int fd, const void* d, std::size_t n) {
  const auto* p = static_cast<const std::uint8_t*>(d);
  while (n > 0) {
    const ssize_t k = ::write(fd, p, n);
    if (k <= 0) return;
    p += k;
    n -= static_cast<std::size_t>(k);
  }
}
}  // namespace

void TrackerEmulator::serve_tcp() {
  while (!stop_) {
    if (!wait_readable(listen_fd_, 50)) continue;
    const int c = ::accept(listen_fd_, nullptr, nullptr);
    if (c < 0) continue;
    const int one = 1;
    ::setsockopt(c, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    tk::PacketAssembler as;
    bool open = true;
    while (open && !stop_) {
      if (!wait_readable(c, 50)) continue;
      std::uint8_t buf[2048];
      const ssize_t n = ::read(c, buf, sizeof buf);
      if (n <= 0) break;
      as.feed(buf, static_cast<std::size_t>(n));
      while (auto pkt = as.next(true)) {
        if (std::holds_alternative<tk::ProtocolError>(*pkt)) {
          open = false;  // a real server drops a client that sends garbage
          break;
        }
        bool disc = false, unknown = false;
        int delay = 0, garbage = 0;
        const auto replies = handle(std::get<tk::Request>(*pkt), disc, delay, garbage, unknown);
        if (disc) {
          open = false;
          break;
        }
        if (delay) std::this_thread::sleep_for(std::chrono::milliseconds(delay));
        if (garbage) {
          std::vector<std::uint8_t> g(static_cast<std::size_t>(garbage));
          for (auto& x : g) x = static_cast<std::uint8_t>(rng_());
          write_all(c, g.data(), g.size());
        }
        if (unknown) {
          const auto u = tk::encode_reply(tk::Reply{tk::UnknownPacket{77, 24}});
          write_all(c, u.data(), u.size());
        }
        std::vector<std::uint8_t> out;
        for (const auto& r : replies) {
          const auto b = tk::encode_reply(r);
          out.insert(out.end(), b.begin(), b.end());
        }
        write_all(c, out.data(), out.size());
      }
    }
    ::close(c);
  }
}

void TrackerEmulator::serve_serial() {
  std::string buf;
  while (!stop_) {
    if (!wait_readable(pty_master_, 50)) continue;
    char b[1024];
    const ssize_t n = ::read(pty_master_, b, sizeof b);
    if (n <= 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));  // no client has the slave open
      continue;
    }
    buf.append(b, static_cast<std::size_t>(n));
    for (;;) {
      const auto nl = buf.find('\n');
      if (nl == std::string::npos) {
        if (buf.size() > tk::kMaxLineLength) buf.clear();
        break;
      }
      std::string line = buf.substr(0, nl);
      buf.erase(0, nl + 1);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.empty()) continue;
      const auto req = tk::decode_request_line(line);
      if (std::holds_alternative<tk::ProtocolError>(req)) {
        const std::string e = tk::encode_reply_line(tk::ErrorReply{tk::kCmdGetSystemStatus, tk::kRsWrongParameter});
        write_all(pty_master_, e.data(), e.size());
        continue;
      }
      bool disc = false, unknown = false;
      int delay = 0, garbage = 0;
      const auto replies = handle(std::get<tk::Request>(req), disc, delay, garbage, unknown);
      if (disc) continue;  // a serial line cannot disconnect: the reply is simply lost
      if (delay) std::this_thread::sleep_for(std::chrono::milliseconds(delay));
      if (garbage) {
        std::string g = "$";
        for (int i = 0; i < garbage; ++i) g.push_back(static_cast<char>('A' + rng_() % 26));
        g += "*00\r\n";  // bad checksum
        write_all(pty_master_, g.data(), g.size());
      }
      if (unknown) {
        const std::string u = tk::encode_reply_line(tk::Reply{tk::UnknownPacket{77, 0}});
        write_all(pty_master_, u.data(), u.size());
      }
      std::string out;
      for (const auto& r : replies) out += tk::encode_reply_line(r);
      write_all(pty_master_, out.data(), out.size());
    }
  }
}

}  // namespace pa10::vcan
