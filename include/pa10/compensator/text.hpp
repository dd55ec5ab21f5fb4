#pragma once
// printf-style formatting into a std::string (the tables and messages the offline rooms build).
// Not for the real-time cycle: it allocates.
#include <string>

namespace pa10 {

/// The text printf would print for `fmt` and its arguments.
std::string format_text(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

}  // namespace pa10
