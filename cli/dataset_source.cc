#include "dataset_source.h"

#include <stdexcept>

namespace phri::cli {

DatasetLoadOptions DatasetSource::Options(LogKind kind) const {
  DatasetLoadOptions options;
  options.kind = kind;
  if (!maps.empty()) options.mapping = DatasetLoadOptions::ParseMap(maps);
  if (sample_time != 0.0) options.sample_time = sample_time;
  if (!segment.empty()) options.SetSegment(segment);
  if (std::string error; !options.IsValid(&error)) throw std::invalid_argument(error);
  return options;
}

void AddDatasetSourceOptions(CLI::App* command, DatasetSource* source) {
  command
      ->add_option("--map", source->maps,
                   "Where our signals are in the log: NAME=SOURCE, comma separated, repeatable. "
                   "CSV: SOURCE is a column header (a rename). MAT: a vector variable, or "
                   "VAR:COL for column COL (1-based) of a matrix. Special names: t (a time "
                   "vector), ts (MAT: a scalar sample-time variable). "
                   "Example (the Wall3 log): --map u_ref=uref_c,omega_ref=wref_c,u=u,omega=w,ts=ts")
      ->type_name("NAME=SOURCE,...");
  command
      ->add_option("--sample-time", source->sample_time,
                   "Sample time [s] for logs without a time column/variable: t_k = k * S from 0")
      ->check(CLI::PositiveNumber)
      ->type_name("S");
  command
      ->add_option("--segment,--trim", source->segment,
                   "Keep only rows with t in [BEGIN, END] seconds (10:40, 10: or :40); t keeps "
                   "its original values")
      ->type_name("BEGIN:END");
}

}  // namespace phri::cli
