#include "pa10/compensator/log.hpp"

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <string>

namespace pa10::log {
namespace {

class StderrHandler final : public Handler {
 public:
  StderrHandler() : tty_(isatty(STDERR_FILENO) == 1) {}
  void message(Level level, std::string_view source, std::string_view text) override {
    std::lock_guard<std::mutex> lock(m_);
    end_bar();
    if (level == Level::kInfo) {
      std::fprintf(stderr, "%.*s: %.*s\n", static_cast<int>(source.size()), source.data(), static_cast<int>(text.size()),
                   text.data());
    } else {
      const auto ln = level_name(level);
      std::fprintf(stderr, "%.*s: %.*s: %.*s\n", static_cast<int>(source.size()), source.data(), static_cast<int>(ln.size()),
                   ln.data(), static_cast<int>(text.size()), text.data());
    }
  }
  void progress(const Progress& p) override {
    std::lock_guard<std::mutex> lock(m_);
    const std::string what = describe(p);
    if (tty_) {
      std::string bar;
      if (p.total > 0) {
        const int w = 30;
        const int d = static_cast<int>(std::lround(w * std::min(1.0, p.done / p.total)));
        bar.reserve(w + 3);
        bar += '[';
        bar.append(static_cast<std::size_t>(d), '#');
        bar.append(static_cast<std::size_t>(w - d), '.');
        bar += "] ";
      }
      std::fprintf(stderr, "\r%.*s: %s%s   ", static_cast<int>(p.source.size()), p.source.data(), bar.c_str(), what.c_str());
      bar_open_ = true;
      if (p.finished) end_bar();
      return;
    }
    // Not a terminal (a log file, CI): a line at every 10 % and at the end.
    const int decile = p.total > 0 ? static_cast<int>(10.0 * p.done / p.total) : static_cast<int>(p.done);
    if (!p.finished && decile == last_decile_ && std::string(p.source) == last_source_) return;
    last_decile_ = p.finished ? -1 : decile;
    last_source_ = p.source;
    std::fprintf(stderr, "%.*s: %s\n", static_cast<int>(p.source.size()), p.source.data(), what.c_str());
  }

 private:
  static std::string describe(const Progress& p) {
    char buf[96];
    std::string s;
    if (p.total > 0) {
      std::snprintf(buf, sizeof buf, "%.0f/%.0f", p.done, p.total);
    } else {
      std::snprintf(buf, sizeof buf, "%.0f", p.done);
    }
    s = buf;
    // (appended piece by piece: GCC 12's -Wrestrict misfires on operator+ chains at -O2/-O3)
    if (!p.unit.empty()) {
      s += ' ';
      s += p.unit;
    }
    if (!p.detail.empty()) {
      s += ", ";
      s += p.detail;
    }
    if (p.eta_s >= 0 && !p.finished) {
      std::snprintf(buf, sizeof buf, ", ETA %.0f s", p.eta_s);
      s += buf;
    }
    return s;
  }
  void end_bar() {
    if (bar_open_) std::fprintf(stderr, "\n");
    bar_open_ = false;
  }
  std::mutex m_;
  bool tty_;
  bool bar_open_ = false;
  int last_decile_ = -1;
  std::string last_source_;
};

std::unique_ptr<Handler>& current() {
  static std::unique_ptr<Handler> h = make_stderr_handler();
  return h;
}
std::atomic<int> g_level{static_cast<int>(Level::kInfo)};

}  // namespace

std::string_view level_name(Level l) {
  switch (l) {
    case Level::kDebug: return "debug";
    case Level::kInfo: return "info";
    case Level::kWarning: return "warning";
    case Level::kError: return "error";
  }
  return "?";
}

std::unique_ptr<Handler> make_stderr_handler() { return std::make_unique<StderrHandler>(); }

void set_handler(std::unique_ptr<Handler> h) { current() = h ? std::move(h) : make_stderr_handler(); }
void set_level(Level l) { g_level = static_cast<int>(l); }
Level level() { return static_cast<Level>(g_level.load()); }

void message(Level l, std::string_view source, std::string_view text) {
  if (static_cast<int>(l) < g_level.load()) return;
  current()->message(l, source, text);
}

void progress(const Progress& p) {
  if (g_level.load() > static_cast<int>(Level::kInfo)) return;
  current()->progress(p);
}

}  // namespace pa10::log
