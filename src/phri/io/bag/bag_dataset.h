// From a ROS 2 bag to dataset columns: which topic and field gives each signal (the mapping,
// else defaults for the usual topics), the time of each message, and the resampling of every
// topic onto one time base (commands held, measurements interpolated, gaps refused): the bag's
// format reader (OpenBagLog). The Dataset itself, its required signals and plausibility checks,
// are AssembleDataset's, as for CSV and MAT. Rules: docs/datasets.md, "ROS 2 bags".
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "phri/io/bag/rosbag.h"
#include "phri/io/dataset_loader.h"
#include "phri/io/log_reader.h"

namespace phri {

struct BagSignalSource {
  std::string name;   // our signal, "u"
  std::string topic;  // "/odom"
  std::string field;  // "twist.twist.linear.x"
  bool by_default = false;
  std::string Describe() const { return topic + ":" + field; }
};

/// The mapping's topic sources (NAME=/topic:field; /topic alone means its field "data"), then
/// the defaults for signals not mapped: u_ref, omega_ref from /cmd_vel (Twist or TwistStamped),
/// u, omega, x, y, psi from /odom (Odometry), when the bag has those topics with those types.
/// Checks every topic exists, its type is decodable and the field is one of its numbers.
/// Throws std::runtime_error naming the bag, the signal and the topic.
std::vector<BagSignalSource> PlanBagSignals(const Bag& bag, const DatasetLoadOptions& options);

struct BagTable {
  std::vector<double> t;  // [s] from the first row
  std::map<std::string, std::vector<double>> signals;
  std::map<std::string, std::string> origin;  // signal → "/odom:twist.twist.linear.x"
  std::vector<std::string> notes;
};

/// Reads and decodes the planned topics and puts them on one time base (docs/datasets.md).
BagTable ReadBagSignals(Bag& bag, const std::vector<BagSignalSource>& plan,
                        const DatasetLoadOptions& options);

/// The bag as a format reader: opens it and plans its signals (PlanBagSignals); Read() decodes
/// and resamples them (ReadBagSignals). Errors name the bag and the topic.
std::unique_ptr<LogReader> OpenBagLog(const std::string& path, const DatasetLoadOptions& options);

}  // namespace phri
