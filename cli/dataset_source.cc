#include "dataset_source.h"

#include <filesystem>
#include <stdexcept>

namespace phri::cli {

DatasetLoadOptions DatasetSource::Options(LogKind kind) const {
  DatasetLoadOptions options;
  options.kind = kind;
  if (!maps.empty()) options.mapping = DatasetLoadOptions::ParseMap(maps);
  if (sample_time != 0.0) options.sample_time = sample_time;
  if (!segment.empty()) options.SetSegment(segment);
  if (bag_time == "receive") {
    options.bag_time = DatasetLoadOptions::BagTime::kReceiveTime;
  } else if (bag_time != "header") {
    throw std::invalid_argument("--bag-time '" + bag_time + "': expected header or receive");
  }
  options.bag_time_base = time_base;
  if (max_gap != 0.0) options.bag_max_gap = max_gap;
  if (std::string error; !options.IsValid(&error)) throw std::invalid_argument(error);
  return options;
}

CLI::Validator ExistingLog() {
  return CLI::Validator(
      [](std::string& path) -> std::string {
        std::error_code ec;
        if (std::filesystem::is_directory(path, ec)) {
          return std::filesystem::exists(std::filesystem::path(path) / "metadata.yaml", ec)
                     ? std::string()
                     : "Directory is not a ROS 2 bag (no metadata.yaml): " + path;
        }
        return CLI::ExistingFile(path);
      },
      "FILE|BAG");
}

void AddDatasetSourceOptions(CLI::App* command, DatasetSource* source) {
  command
      ->add_option("--map", source->maps,
                   "Where our signals are in the log: NAME=SOURCE, comma separated, repeatable. "
                   "CSV: SOURCE is a column header (a rename). MAT: a vector variable, or "
                   "VAR:COL for column COL (1-based) of a matrix. Special names: t (a time "
                   "vector), ts (MAT: a scalar sample-time variable). "
                   "Example (the Wall3 log): --map u_ref=uref_c,omega_ref=wref_c,u=u,omega=w,ts=ts. "
                   "ROS 2 bag: SOURCE is /topic:field, e.g. u=/odom:twist.twist.linear.x; "
                   "defaults: u_ref, omega_ref from /cmd_vel, u, omega, x, y, psi from /odom")
      ->type_name("NAME=SOURCE,...");
  command
      ->add_option("--sample-time", source->sample_time,
                   "Sample time [s] for logs without a time column/variable: t_k = k * S from 0; "
                   "for a ROS 2 bag, rows on a uniform grid every S seconds")
      ->check(CLI::PositiveNumber)
      ->type_name("S");
  command
      ->add_option("--segment,--trim", source->segment,
                   "Keep only rows with t in [BEGIN, END] seconds (10:40, 10: or :40); t keeps "
                   "its original values")
      ->type_name("BEGIN:END");
  command
      ->add_option("--bag-time", source->bag_time,
                   "ROS 2 bag: a message's time is its header stamp where its type has a header "
                   "(header, the default) or always its receive time (receive)")
      ->check(CLI::IsMember({"header", "receive"}))
      ->type_name("header|receive");
  command
      ->add_option("--time-base", source->time_base,
                   "ROS 2 bag: the topic whose message times are the rows (default: the topic of "
                   "u_ref); commands are held and measurements interpolated onto them")
      ->type_name("TOPIC");
  command
      ->add_option("--max-gap", source->max_gap,
                   "ROS 2 bag: the largest gap [s] in a measured topic that is interpolated "
                   "across (default: 3 median periods of that topic); a larger one is refused")
      ->check(CLI::PositiveNumber)
      ->type_name("S");
}

}  // namespace phri::cli
