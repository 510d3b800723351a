// libFuzzer target: the MAT dataset reader (phri::LoadDataset on a .mat file, through libmatio).
// The mapping variants cover the "VAR:COL" and "ts" paths as well as plain vector variables.
#include <cstddef>
#include <cstdint>

#include "dataset_fuzz_body.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static phri::fuzz::InputFile file(".mat");
  const std::string& path = file.Write(data, size);
  // Reading the file is the same for every LogKind (only the required-signal check after it
  // differs, and the CSV target covers that), so one plain load and one mapped load suffice.
  phri::DatasetLoadOptions plain;
  plain.kind = phri::LogKind::kInteraction;
  plain.check_plausibility = false;
  phri::fuzz::LoadOne(path, plain);
  // The Wall3 layout: commands and velocities as columns of a matrix, a scalar sample time.
  phri::DatasetLoadOptions mapped;
  mapped.mapping = {{"u_ref", "uref_c"},
                    {"omega_ref", "wref_c"},
                    {"u", "DatosConv:3"},
                    {"omega", "DatosConv:4"},
                    {"ts", "ts"}};
  phri::fuzz::LoadOne(path, mapped);
  return 0;
}
