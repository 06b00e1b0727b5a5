// libFuzzer target: maps.json as `horizon inspect`, `horizon relight` and
// horizond's relight route read it, on any text (no images: the folder's
// images are read only after the manifest was accepted). Its documented
// refusal is a FormatError listing at least one problem.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "horizon/pipeline/io/maps.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace horizon::pipeline;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    parse_maps_manifest(text);
  } catch (const FormatError& error) {
    if (error.problems().empty() || error.problems().front().message.empty())
      std::abort();
  }
  return 0;
}
