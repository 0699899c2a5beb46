// libFuzzer entry point for parse_pin_list: any bytes are either a list of
// valid vertex numbers or an InputError, never a crash, a hang or another
// exception.
//
// Input: two bytes of vertex count (little-endian), then the pin file's text.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "errors.h"
#include "pins.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  const int vertex_count = data[0] | (data[1] << 8);
  const std::string text(reinterpret_cast<const char*>(data) + 2, size - 2);
  std::vector<int> pins;
  try {
    pins = shellmorph::parse_pin_list(text, "fuzz.txt", vertex_count);
  } catch (const shellmorph::InputError&) {
    return 0;
  }
  // The promises of pins.h: at least one, sorted, unique, in range.
  if (pins.empty()) std::abort();
  for (std::size_t i = 0; i < pins.size(); ++i) {
    if (pins[i] < 0 || pins[i] >= vertex_count) std::abort();
    if (i > 0 && pins[i] <= pins[i - 1]) std::abort();
  }
  return 0;
}
