// libFuzzer target: the JSON configuration reader (ParseConfigJson, ApplyConfigOverlayJson).
#include <cstddef>
#include <cstdint>

#include "config_fuzz_body.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  phri::fuzz::FuzzConfigText(text, "fuzz.json", &phri::ParseConfigJson,
                             &phri::ApplyConfigOverlayJson);
  return 0;
}
