// `phri bag info BAG`: the topics of a ROS 2 bag (directory or storage file), with their types,
// message counts, rates and time spans, to choose the --map of identify / identify-person.
#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "phri/io/bag/rosbag.h"

namespace phri::cli {

void RegisterBagCommand(CLI::App& app) {
  CLI::App* bag = app.add_subcommand("bag", "Inspect ROS 2 bags (rosbag2: SQLite .db3 or MCAP)");
  bag->require_subcommand(1);
  auto path = std::make_shared<std::string>();  // owned by the callback, which CLI11 keeps
  CLI::App* info = bag->add_subcommand(
      "info", "List the topics of a bag: type, message count, rate and time span (receive time)");
  info->add_option("BAG", *path, "A bag directory (with metadata.yaml) or a .db3 / .mcap file")
      ->required();
  info->callback([path] {
    phri::Bag opened = phri::Bag::Open(*path);
    std::cout << phri::DescribeBag(opened);
  });
}

}  // namespace phri::cli
