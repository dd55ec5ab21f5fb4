#pragma once
/// @file log.hpp
/// One log handler for every library (as URCL's setLogHandler): messages with a level and a
/// source, and one progress type for long work. The libraries never write to a stream; they
/// call pa10::log, and the handler decides. The default handler writes to stderr: messages as
/// "source: warning: text", progress as a bar redrawn in place on a terminal and as a line every
/// 10 % otherwise. A program that embeds the libraries routes them with set_handler().
///
/// Not for the real-time cycle: a message allocates. The loop keeps its own ring buffer
/// (runtime/rt_loop.hpp) and reports after the run.
#include <memory>
#include <string>
#include <string_view>

namespace pa10::log {

enum class Level { kDebug = 0, kInfo = 1, kWarning = 2, kError = 3 };
std::string_view level_name(Level l);

/// Where long work is: `done` of `total` units (total 0: unknown), with an optional detail
/// ("best O1 1.62") and the estimated seconds left (< 0: unknown).
struct Progress {
  std::string_view source;  ///< "campaign", "soak", "select-points", ...
  double done = 0, total = 0;
  std::string_view unit;    ///< "points", "generations", "folds", ...
  std::string_view detail;
  double eta_s = -1;
  bool finished = false;    ///< the last report of this work
};

class Handler {
 public:
  virtual ~Handler() = default;
  virtual void message(Level level, std::string_view source, std::string_view text) = 0;
  virtual void progress(const Progress& p) = 0;
};

/// Installs `h` (nullptr: the default stderr handler). Not thread-safe against concurrent
/// logging: set it once at start-up.
void set_handler(std::unique_ptr<Handler> h);
/// Messages below `l` are dropped before they reach the handler (default kInfo).
void set_level(Level l);
Level level();

void message(Level level, std::string_view source, std::string_view text);
inline void debug(std::string_view source, std::string_view text) { message(Level::kDebug, source, text); }
inline void info(std::string_view source, std::string_view text) { message(Level::kInfo, source, text); }
inline void warn(std::string_view source, std::string_view text) { message(Level::kWarning, source, text); }
inline void error(std::string_view source, std::string_view text) { message(Level::kError, source, text); }
/// Progress goes to the handler whatever the level, unless the level is above kInfo.
void progress(const Progress& p);

/// The default handler (stderr), for a program that wraps it.
std::unique_ptr<Handler> make_stderr_handler();

}  // namespace pa10::log
