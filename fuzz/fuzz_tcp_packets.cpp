// libFuzzer harness: the emScon TCP packet reassembly and decoders (client and server side).
#include "pa10/drivers/tracker_protocol.hpp"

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
  (void)tk::decode_reply(data, size);
  (void)tk::decode_request(data, size);
  return 0;
}
