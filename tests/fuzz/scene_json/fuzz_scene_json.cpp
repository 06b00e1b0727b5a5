// libFuzzer target: a scene file as `horizon synth --scene FILE`, a sim rig's
// camera.sim.scene and POST /sim/scene read it, on any text. Its documented
// refusal is std::invalid_argument naming the file or the JSON path. A height
// image is looked up in a folder that does not exist (an absolute path still
// reaches a regular file, which imread then refuses unless it is an image).

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "horizon/sim/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    horizon::sim::parse_scene(text, "fuzz.json", "/nonexistent/horizon-fuzz");
  } catch (const std::invalid_argument& error) {
    if (std::string(error.what()).empty())
      std::abort();
  }
  return 0;
}
