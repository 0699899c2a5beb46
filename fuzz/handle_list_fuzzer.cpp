// libFuzzer entry point for parse_handle_list: any bytes are either valid
// handles or an InputError, never a crash, a hang or another exception.
//
// Input: two bytes of vertex count (little-endian), then the handle file's text.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "errors.h"
#include "handles.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  const int vertex_count = data[0] | (data[1] << 8);
  const std::string text(reinterpret_cast<const char*>(data) + 2, size - 2);
  std::vector<shellmorph::Handle> handles;
  try {
    handles = shellmorph::parse_handle_list(text, "fuzz.txt", vertex_count);
  } catch (const shellmorph::InputError&) {
    return 0;
  }
  // The promises of handles.h: at least one, sorted by vertex, unique, in
  // range, finite positions.
  if (handles.empty()) std::abort();
  for (std::size_t i = 0; i < handles.size(); ++i) {
    if (handles[i].vertex < 0 || handles[i].vertex >= vertex_count) std::abort();
    if (i > 0 && handles[i].vertex <= handles[i - 1].vertex) std::abort();
    if (!handles[i].position.allFinite()) std::abort();
  }
  return 0;
}
