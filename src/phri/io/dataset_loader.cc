#include "phri/io/dataset_loader.h"

#include <memory>
#include <stdexcept>
#include <string>

#include "phri/io/assemble_dataset.h"
#include "phri/io/bag/bag_dataset.h"
#include "phri/io/bag/rosbag.h"
#include "phri/io/csv_reader.h"
#include "phri/io/load_util.h"
#include "phri/io/log_reader.h"
#include "phri/io/mat_reader.h"

namespace phri {

// Read by format (chosen by content: bag, MAT, else CSV), then the steps every format shares.
Dataset LoadDataset(const std::string& path, const DatasetLoadOptions& options) {
  if (std::string error; !options.IsValid(&error)) {
    throw std::invalid_argument("loading " + path + ": " + error);
  }
  std::unique_ptr<LogReader> reader;
  if (LooksLikeBag(path)) {
    reader = OpenBagLog(path, options);
  } else if (IsMatFile(path, internal::ReadPrefix(path, 512))) {
    reader = OpenMatLog(path, options);
  } else {
    reader = OpenCsvLog(path, options);
  }
  return AssembleDataset(*reader, options);
}

}  // namespace phri
