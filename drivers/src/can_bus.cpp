#include "pa10/drivers/can_bus.hpp"

#include <boost/asio/io_context.hpp>
#include <boost/asio/posix/stream_descriptor.hpp>

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <mutex>

namespace pa10::drivers {
namespace {
/// A fixed-capacity FIFO: receive queues allocate nothing once created (the real-time loop sends
/// and receives through them every cycle). Full: the newest frame is dropped and counted, as a
/// CAN controller's receive FIFO overruns.
template <class T, std::size_t N>
class FixedRing {
 public:
  bool empty() const { return count_ == 0; }
  bool push(const T& v) {
    if (count_ == N) {
      ++overruns_;
      return false;
    }
    buf_[(head_ + count_) % N] = v;
    ++count_;
    return true;
  }
  T pop() {
    T v = buf_[head_];
    head_ = (head_ + 1) % N;
    --count_;
    return v;
  }
  std::size_t overruns() const { return overruns_; }

 private:
  std::array<T, N> buf_{};
  std::size_t head_ = 0, count_ = 0, overruns_ = 0;
};
}  // namespace
}  // namespace pa10::drivers

namespace pa10::drivers {

int CanBus::try_send_batch(const fw::Frame* frames, std::size_t n) noexcept {
  try {
    send_batch(frames, n);
    return 0;
  } catch (...) {
    return EIO;
  }
}

int CanBus::try_receive(std::chrono::microseconds timeout, Received& out) noexcept {
  try {
    auto r = receive(timeout);
    if (!r) return 0;
    out = *r;
    return 1;
  } catch (...) {
    return -EIO;
  }
}

namespace {

std::chrono::nanoseconds steady_now() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch());
}

class SocketCanBus final : public CanBus {
 public:
  explicit SocketCanBus(const std::string& ifname) : ifname_(ifname), desc_(ctx_) {
    const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (fd < 0) throw CanError("SocketCAN: socket(PF_CAN) failed (" + std::string(std::strerror(errno)) + "): this kernel has no CAN support");
    ifreq ifr{};
    std::strncpy(ifr.ifr_name, ifname.c_str(), IFNAMSIZ - 1);
    if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
      ::close(fd);
      throw CanError("SocketCAN: no interface '" + ifname + "' (" + std::strerror(errno) + ")");
    }
    const can_err_mask_t err_mask = CAN_ERR_MASK;
    ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask);
    const int one = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof one);
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifr.ifr_ifindex;
    if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
      ::close(fd);
      throw CanError("SocketCAN: bind to '" + ifname + "' failed (" + std::strerror(errno) + ")");
    }
    desc_.assign(fd);
  }

  void send(const fw::Frame& f) override {
    int e = try_send_batch(&f, 1);
    if (e == ENOBUFS) {  // transmit queue full: wait (at most 1 ms) until the socket can take it
      pollfd p{desc_.native_handle(), POLLOUT, 0};
      const timespec ts{0, 1000000};
      ::ppoll(&p, 1, &ts, nullptr);
      e = try_send_batch(&f, 1);
    }
    if (e != 0) throw CanError("SocketCAN " + ifname_ + ": write of frame 0x" + hex(f.id) + " failed (" + std::strerror(e) + ")");
  }

  int try_send_batch(const fw::Frame* frames, std::size_t n) noexcept override {
    std::array<can_frame, 8> cf{};
    std::array<iovec, 8> iov{};
    std::array<mmsghdr, 8> msgs{};
    std::size_t done = 0;
    while (done < n) {
      const std::size_t k = std::min<std::size_t>(8, n - done);
      for (std::size_t i = 0; i < k; ++i) {
        cf[i] = {};
        const std::uint32_t id = frames[done + i].id;
        cf[i].can_id = fw::is_extended(id) ? (id & CAN_EFF_MASK) | CAN_EFF_FLAG : id & CAN_SFF_MASK;
        cf[i].can_dlc = frames[done + i].dlc;
        std::memcpy(cf[i].data, frames[done + i].data.data(), 8);
        iov[i] = {&cf[i], sizeof(can_frame)};
        msgs[i] = {};
        msgs[i].msg_hdr.msg_iov = &iov[i];
        msgs[i].msg_hdr.msg_iovlen = 1;
      }
      const int sent = ::sendmmsg(desc_.native_handle(), msgs.data(), static_cast<unsigned>(k), MSG_DONTWAIT);
      if (sent < 0) return errno == EAGAIN ? ENOBUFS : errno;
      if (sent == 0) return ENOBUFS;
      done += static_cast<std::size_t>(sent);
    }
    return 0;
  }

  int try_receive(std::chrono::microseconds timeout, Received& out) noexcept override {
    int r = read_now(out);
    if (r != 0) return r;
    // Bounded wait for readability. poll(2) on the Asio descriptor's handle: a single system
    // call (Asio's reactor needs several per wait, which costs milliseconds under user-mode Linux).
    pollfd p{desc_.native_handle(), POLLIN, 0};
    const timespec ts{static_cast<time_t>(timeout.count() / 1000000), static_cast<long>((timeout.count() % 1000000) * 1000)};
    const int rc = ::ppoll(&p, 1, &ts, nullptr);
    if (rc < 0) return errno == EINTR ? 0 : -errno;
    if (rc == 0) return 0;
    return read_now(out);
  }

  std::optional<Received> receive(std::chrono::microseconds timeout) override {
    Received r;
    const int rc = try_receive(timeout, r);
    if (rc < 0) throw CanError("SocketCAN " + ifname_ + ": read failed (" + std::strerror(-rc) + ")");
    if (rc == 0) return std::nullopt;
    return r;
  }

  void set_filters(const std::vector<std::uint32_t>& ids) override {
    std::vector<can_filter> f;
    for (auto id : ids) f.push_back({id, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG});
    if (ids.empty()) f.push_back({0, 0});
    ::setsockopt(desc_.native_handle(), SOL_CAN_RAW, CAN_RAW_FILTER, f.data(), static_cast<socklen_t>(f.size() * sizeof(can_filter)));
  }
  std::string name() const override { return ifname_; }

 private:
  static std::string hex(std::uint32_t v) {
    char b[16];
    std::snprintf(b, sizeof b, "%03X", v);
    return b;
  }
  /// Everything queued in the socket, in one recvmmsg call (fewer system calls matter under
  /// user-mode Linux, where each costs tens of microseconds); returns the oldest.
  int read_now(Received& out) noexcept {
    if (!buf_.empty()) {
      out = buf_.pop();
      return 1;
    }
    std::array<can_frame, kMax> cf{};
    std::array<iovec, kMax> iov{};
    std::array<mmsghdr, kMax> msgs{};
    alignas(cmsghdr) static thread_local char ctrl[kMax][CMSG_SPACE(sizeof(timespec)) + 64];
    for (int i = 0; i < kMax; ++i) {
      iov[i] = {&cf[i], sizeof(can_frame)};
      msgs[i] = {};
      msgs[i].msg_hdr.msg_iov = &iov[i];
      msgs[i].msg_hdr.msg_iovlen = 1;
      msgs[i].msg_hdr.msg_control = ctrl[i];
      msgs[i].msg_hdr.msg_controllen = sizeof ctrl[i];
    }
    const int n = ::recvmmsg(desc_.native_handle(), msgs.data(), kMax, MSG_DONTWAIT, nullptr);
    if (n < 0) return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR ? 0 : -errno;
    const auto fallback = steady_now();
    for (int i = 0; i < n; ++i) {
      Received r;
      r.timestamp = fallback;
      for (cmsghdr* c = CMSG_FIRSTHDR(&msgs[i].msg_hdr); c; c = CMSG_NXTHDR(&msgs[i].msg_hdr, c)) {
        if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMPNS) {
          timespec ts;
          std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
          r.timestamp = std::chrono::seconds(ts.tv_sec) + std::chrono::nanoseconds(ts.tv_nsec);
        }
      }
      if (cf[i].can_id & CAN_ERR_FLAG) {
        r.error_frame = true;
        r.bus_off = (cf[i].can_id & CAN_ERR_BUSOFF) != 0;
        r.frame.id = cf[i].can_id & CAN_ERR_MASK;
      } else if (cf[i].can_id & CAN_EFF_FLAG) {
        r.frame.id = (cf[i].can_id & CAN_EFF_MASK) | fw::kExtendedFlag;
      } else {
        r.frame.id = cf[i].can_id & CAN_SFF_MASK;
      }
      r.frame.dlc = cf[i].can_dlc;
      std::memcpy(r.frame.data.data(), cf[i].data, 8);
      buf_.push(r);
    }
    if (buf_.empty()) return 0;
    out = buf_.pop();
    return 1;
  }
  static constexpr int kMax = 16;  // frames per recvmmsg; read only when buf_ is empty
  FixedRing<Received, kMax> buf_;
  std::string ifname_;
  boost::asio::io_context ctx_;
  boost::asio::posix::stream_descriptor desc_;
};

}  // namespace

struct LoopbackHub::Impl {
  struct Queue {
    std::mutex m;
    std::condition_variable cv;
    FixedRing<Received, 1024> q;  // 1024 frames = 146 cycles of the cyclic traffic
    std::vector<std::uint32_t> filters;
  };
  std::mutex m;
  std::vector<std::weak_ptr<Queue>> queues;
};

namespace {
class LoopbackBus final : public CanBus {
 public:
  LoopbackBus(std::shared_ptr<LoopbackHub::Impl> hub, std::string name) : hub_(std::move(hub)), name_(std::move(name)) {
    me_ = std::make_shared<LoopbackHub::Impl::Queue>();
    std::lock_guard<std::mutex> l(hub_->m);
    hub_->queues.push_back(me_);
  }
  void send(const fw::Frame& f) override {
    Received r;
    r.frame = f;
    r.timestamp = steady_now();
    std::lock_guard<std::mutex> l(hub_->m);
    for (auto& w : hub_->queues) {
      auto q = w.lock();
      if (!q || q == me_) continue;
      std::lock_guard<std::mutex> lq(q->m);
      if (!q->filters.empty() && std::find(q->filters.begin(), q->filters.end(), f.id) == q->filters.end()) continue;
      if (q->q.push(r)) q->cv.notify_one();
    }
  }
  std::optional<Received> receive(std::chrono::microseconds timeout) override {
    std::unique_lock<std::mutex> l(me_->m);
    if (!me_->cv.wait_for(l, timeout, [&] { return !me_->q.empty(); })) return std::nullopt;
    return me_->q.pop();
  }
  void set_filters(const std::vector<std::uint32_t>& ids) override {
    std::lock_guard<std::mutex> l(me_->m);
    me_->filters = ids;
  }
  std::string name() const override { return name_; }

 private:
  std::shared_ptr<LoopbackHub::Impl> hub_;
  std::shared_ptr<LoopbackHub::Impl::Queue> me_;
  std::string name_;
};
}  // namespace

std::shared_ptr<LoopbackHub> LoopbackHub::create() {
  auto h = std::make_shared<LoopbackHub>();
  h->impl_ = std::make_shared<Impl>();
  return h;
}

std::unique_ptr<CanBus> LoopbackHub::endpoint(const std::string& name) { return std::make_unique<LoopbackBus>(impl_, name); }

std::unique_ptr<CanBus> open_socketcan(const std::string& ifname) { return std::make_unique<SocketCanBus>(ifname); }

std::unique_ptr<CanBus> open_bus(const std::string& spec, const std::shared_ptr<LoopbackHub>& hub) {
  if (spec == "loopback") {
    if (!hub) throw CanError("CAN 'loopback' needs an in-process hub (use it from pa10cal's embedded mode)");
    return hub->endpoint();
  }
  return open_socketcan(spec);
}

}  // namespace pa10::drivers
