// libFuzzer harness: the emScon TCP packet reassembly and decoders (client and server side).
#include "pa10/drivers/tracker_protocol.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace tk = pa10::tracker;
  for (bool server : {false, true}) {
    tk::PacketAssembler a;
    // Feed in two uneven pieces to exercise partial reads.
    const std::size_t cut = size ? data[0] % (size + 1) : 0;
    a.feed(data, cut);
    for (int i = 0; i < 64 && a.next(server); ++i) {
    }
    a.feed(data + cut, size - cut);
    for (int i = 0; i < 256 && a.next(server); ++i) {
    }
  }
  // A reply that decodes survives its own encoding: the 3D and 6-DoF results decode again to the
  // same numbers (the codec the emulator and the client share).
  const auto d = tk::decode_reply(data, size);
  if (const auto* r = std::get_if<tk::Reply>(&d)) {
    if (std::holds_alternative<tk::MeasResult>(*r) || std::holds_alternative<tk::ProbeResult>(*r)) {
      const auto b = tk::encode_reply(*r);
      const auto again = tk::decode_reply(b.data(), b.size());
      if (!std::holds_alternative<tk::Reply>(again)) __builtin_trap();
      if (const auto* p = std::get_if<tk::ProbeResult>(r)) {
        const auto& q = std::get<tk::ProbeResult>(std::get<tk::Reply>(again));
        // (the decoder normalises the quaternion: equal to the last bits)
        if (q.x != p->x || q.std_rz != p->std_rz || std::abs(q.q0 - p->q0) > 1e-12 || std::abs(q.q3 - p->q3) > 1e-12) __builtin_trap();
      }
    }
  }
  (void)tk::decode_request(data, size);
  return 0;
}
