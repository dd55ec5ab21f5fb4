// libFuzzer harness: the calibration file loader (JSON) and the compensator set-up from it.
// Bad input must be a pa10::Error naming the file and the JSON path, nothing else.
#include "pa10/calib/calibration_file.hpp"
#include "pa10/compensator/errors.hpp"

#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pa10;
  const auto j = nlohmann::json::parse(data, data + size, nullptr, false);
  if (j.is_discarded()) return 0;  // not JSON: load_calibration reports the parser's error
  try {
    const auto c = calib::from_json(j, "fuzz.json");
    try {
      (void)calib::make_compensator_params(c);
    } catch (const Error&) {
    }
    (void)calib::to_json(c);
  } catch (const Error&) {
  }
  return 0;
}
