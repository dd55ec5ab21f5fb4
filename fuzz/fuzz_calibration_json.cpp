// libFuzzer harness: the calibration file loader (JSON) and the compensator set-up from it.
// Bad input must be a pa10::Error naming the file and the JSON path, nothing else.
#include <nlohmann/json.hpp>
#include "pa10/io/calibration_file.hpp"
#include "pa10/compensator/errors.hpp"

#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pa10;
  const auto j = nlohmann::json::parse(data, data + size, nullptr, false);
  if (j.is_discarded()) return 0;  // not JSON: load_calibration reports the parser's error
  try {
    const auto c = io::from_json(j, "fuzz.json");
    try {
      (void)io::make_compensator_params(c);
    } catch (const Error&) {
    }
    (void)io::to_json(c);
  } catch (const Error&) {
  }
  return 0;
}
