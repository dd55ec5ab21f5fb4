#include "pa10/vcan/sim.hpp"

#include <algorithm>
#include <cerrno>
#include <limits>

namespace pa10::vcan {

using std::chrono::nanoseconds;
constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();

void SimClock::sleep_until(nanoseconds t) {
  advance_to(t);
  if (pace_ <= 0) return;
  drivers::Clock& wall = drivers::monotonic_clock();
  if (sim0_ < 0) {
    sim0_ = now_.load();
    wall0_ = wall.now().count();
    return;
  }
  const auto due = nanoseconds(wall0_ + static_cast<std::int64_t>(pace_ * static_cast<double>(now_.load() - sim0_)));
  if (wall.now() < due) {
    wall.sleep_until(due);
  } else if (wall.now() - due > std::chrono::milliseconds(100)) {  // far behind (a stall): re-anchor, no burst
    sim0_ = now_.load();
    wall0_ = wall.now().count();
  }
}

void SimClock::remove(SimSource& s) { sources_.erase(std::remove(sources_.begin(), sources_.end(), &s), sources_.end()); }

nanoseconds SimClock::next_due() const {
  std::int64_t d = kNever;
  for (const auto* s : sources_) d = std::min<std::int64_t>(d, s->next_due().count());
  return nanoseconds(d);
}

void SimClock::advance_to(nanoseconds t) {
  for (;;) {
    SimSource* first = nullptr;
    std::int64_t d = kNever;
    for (auto* s : sources_) {
      const std::int64_t sd = s->next_due().count();
      if (sd < d) d = sd, first = s;
    }
    if (!first || d > t.count()) break;
    if (d > now_.load()) now_.store(d);
    first->run_due(nanoseconds(now_.load()));
  }
  if (t.count() > now_.load()) now_.store(t.count());
}

// ---------------------------------------------------------------------------------------------

namespace {
/// Fixed-capacity FIFO (a receive queue allocates nothing once created).
struct Ring {
  std::array<drivers::Received, 1024> buf{};
  std::size_t head = 0, count = 0;
  bool push(const drivers::Received& r) {
    if (count == buf.size()) return false;
    buf[(head + count) % buf.size()] = r;
    ++count;
    return true;
  }
  drivers::Received pop() {
    const auto r = buf[head];
    head = (head + 1) % buf.size();
    --count;
    return r;
  }
};
}  // namespace

struct SimCanHub::Endpoint final : drivers::CanBus {
  SimCanHub* hub;
  std::string label;
  Handler handler;
  Ring q;
  std::vector<std::uint32_t> filters;
  Endpoint(SimCanHub* h, std::string n, Handler fn) : hub(h), label(std::move(n)), handler(std::move(fn)) {}
  ~Endpoint() override {
    if (!hub) return;
    auto& e = hub->endpoints_;
    e.erase(std::remove(e.begin(), e.end(), this), e.end());
    for (std::size_t i = 0; i < hub->n_flight_; ++i) {
      if (hub->flight_[i].from == this) hub->flight_[i].from = nullptr;
    }
  }
  void send(const fw::Frame& f) override {
    if (hub) hub->send_from(*this, f);
  }
  std::optional<drivers::Received> receive(std::chrono::microseconds timeout) override {
    if (!hub) return std::nullopt;
    SimClock& c = hub->clock_;
    const nanoseconds deadline = c.now() + timeout;
    for (;;) {
      if (q.count > 0) return q.pop();
      const nanoseconds d = c.next_due();
      if (d > deadline) {
        c.advance_to(deadline);
        return q.count > 0 ? std::optional<drivers::Received>(q.pop()) : std::nullopt;
      }
      c.advance_to(d);
    }
  }
  void set_filters(const std::vector<std::uint32_t>& ids) override { filters = ids; }
  std::string name() const override { return label; }
  bool accepts(std::uint32_t id) const { return filters.empty() || std::find(filters.begin(), filters.end(), id) != filters.end(); }
};

SimCanHub::SimCanHub(SimClock& clock, nanoseconds latency) : clock_(clock), latency_(latency) { clock_.add(*this); }

SimCanHub::~SimCanHub() {
  clock_.remove(*this);
  for (auto* e : endpoints_) e->hub = nullptr;
}

std::unique_ptr<drivers::CanBus> SimCanHub::endpoint(const std::string& name, Handler handler) {
  auto e = std::make_unique<Endpoint>(this, name, std::move(handler));
  endpoints_.push_back(e.get());
  return e;
}

void SimCanHub::send_from(Endpoint& from, const fw::Frame& f) {
  if (n_flight_ == kInFlight) {
    ++overruns_;
    return;
  }
  const std::int64_t due = (clock_.now() + latency_).count();
  // Insert after every frame due at or before `due` (sends keep their order).
  std::size_t i = n_flight_;
  while (i > 0 && flight_[i - 1].due > due) {
    flight_[i] = flight_[i - 1];
    --i;
  }
  flight_[i] = {due, seq_++, &from, f};
  ++n_flight_;
}

nanoseconds SimCanHub::next_due() const { return nanoseconds(n_flight_ ? flight_[0].due : kNever); }

void SimCanHub::run_due(nanoseconds now) {
  // Deliver the first frame in flight (the clock calls again for the next).
  if (n_flight_ == 0) return;
  const InFlight f = flight_[0];
  for (std::size_t i = 1; i < n_flight_; ++i) flight_[i - 1] = flight_[i];
  --n_flight_;
  drivers::Received r;
  r.frame = f.frame;
  r.timestamp = now;
  for (std::size_t k = 0; k < endpoints_.size(); ++k) {
    Endpoint* e = endpoints_[k];
    if (e == f.from || !e->accepts(f.frame.id)) continue;
    if (e->handler) {
      e->handler(r);
    } else if (!e->q.push(r)) {
      ++overruns_;
    }
  }
}

// ---------------------------------------------------------------------------------------------

SimulatedController::SimulatedController(SimCanHub& hub, const EmulatorOptions& cfg) : hub_(hub) {
  bus_ = hub_.endpoint("controller", [this](const drivers::Received& r) { emu_->deliver(r); });
  emu_ = std::make_unique<ControllerEmulator>(*bus_, cfg, hub_.clock());
  hub_.clock().add(*this);
}

SimulatedController::~SimulatedController() { hub_.clock().remove(*this); }

// ---------------------------------------------------------------------------------------------

void FaultyBus::send(const fw::Frame& f) {
  if (const int e = try_send_batch(&f, 1); e != 0) throw drivers::CanError(name() + ": injected send failure");
}
void FaultyBus::send_batch(const fw::Frame* frames, std::size_t n) {
  if (const int e = try_send_batch(frames, n); e != 0) throw drivers::CanError(name() + ": injected send failure");
}
std::optional<drivers::Received> FaultyBus::receive(std::chrono::microseconds timeout) {
  drivers::Received r;
  const int rc = try_receive(timeout, r);
  if (rc < 0) throw drivers::CanError(name() + ": injected receive failure");
  if (rc == 0) return std::nullopt;
  return r;
}
int FaultyBus::try_send_batch(const fw::Frame* frames, std::size_t n) noexcept {
  ++sends_;
  if (sends_ == send_fail_at_ || (send_fail_from_ > 0 && sends_ >= send_fail_from_)) return send_error_;
  if (fire(Kind::kSend)) return trigger_error_;
  return inner_.try_send_batch(frames, n);
}
int FaultyBus::try_receive(std::chrono::microseconds timeout, drivers::Received& out) noexcept {
  ++receives_;
  if (receives_ == recv_fail_at_ || fire(Kind::kReceive)) return -(receives_ == recv_fail_at_ ? recv_error_ : trigger_error_);
  if (receives_ == bus_off_at_ || fire(Kind::kBusOff)) {
    out = {};
    out.error_frame = true;
    out.bus_off = true;
    return 1;
  }
  return inner_.try_receive(timeout, out);
}

}  // namespace pa10::vcan
