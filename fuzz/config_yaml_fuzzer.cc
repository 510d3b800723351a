// libFuzzer target: the ROS 2 parameter YAML reader (ParseConfigYaml, ApplyConfigOverlayYaml).
#include <cstddef>
#include <cstdint>

#include "config_fuzz_body.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  phri::fuzz::FuzzConfigText(text, "fuzz.yaml", &phri::ParseConfigYaml,
                             &phri::ApplyConfigOverlayYaml);
  return 0;
}
