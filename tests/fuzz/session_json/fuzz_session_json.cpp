// libFuzzer target: session.json as `horizon inspect`, `horizon process` and
// horizond's session store read it, on any text. Its documented refusal is a
// FormatError listing at least one problem. A manifest it accepts must also
// survive what the store does with it, a rewrite: turned back into JSON and
// read again, it is the same manifest (no key lost or changed).

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "horizon/pipeline/io/session.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace horizon::pipeline;
  const std::string text(reinterpret_cast<const char*>(data), size);
  SessionManifest manifest;
  try {
    manifest = parse_session_manifest(text);
  } catch (const FormatError& error) {
    if (error.problems().empty() || error.problems().front().message.empty())
      std::abort();
    return 0;
  }
  const std::string rewritten = session_manifest_to_json(manifest).dump(2);
  if (parse_session_manifest(rewritten) != manifest)
    std::abort();
  return 0;
}
