// libFuzzer harness: the serial (ASCII line) protocol decoders.
#include "pa10/drivers/tracker_protocol.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace tk = pa10::tracker;
  const std::string s(reinterpret_cast<const char*>(data), size);
  (void)tk::decode_reply_line(s);
  (void)tk::decode_request_line(s);
  // A valid frame around the fuzzed body must also be handled.
  const std::string body = s.substr(0, 200);
  char cs[4];
  std::snprintf(cs, sizeof cs, "%02X", tk::line_checksum(body));
  (void)tk::decode_reply_line("$" + body + "*" + cs);
  (void)tk::decode_request_line("$" + body + "*" + cs);
  return 0;
}
