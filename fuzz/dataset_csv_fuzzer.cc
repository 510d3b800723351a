// libFuzzer target: the CSV dataset reader (phri::LoadDataset on a .csv file).
#include <cstddef>
#include <cstdint>

#include "dataset_fuzz_body.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static phri::fuzz::InputFile file(".csv");
  phri::fuzz::LoadUnderAllOptions(file.Write(data, size));
  return 0;
}
