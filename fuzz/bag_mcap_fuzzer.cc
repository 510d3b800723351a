// libFuzzer target: the ROS 2 bag readers on an MCAP file (phri::McapReader through
// phri::Bag, chunks with zstd and lz4) and the CDR decoding of every message type phri
// knows (Fast CDR), on the messages of the file and on the raw input itself.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "fuzz_common.h"
#include "phri/io/bag/ros_message.h"
#include "phri/io/bag/rosbag.h"

namespace {

void DecodeAll(std::string_view bytes) {
  phri::RosMessage message;
  for (const auto& name : phri::KnownRosMessageTypes()) {
    try {
      phri::FindRosMessageType(name)->Decode(bytes, &message);
    } catch (const std::runtime_error&) {
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  DecodeAll(bytes);
  try {
    phri::Bag bag = phri::Bag::FromMemory("input.mcap", bytes);
    std::set<std::string> all;
    for (const auto& topic : bag.topics()) all.insert(topic.name);
    bag.ReadMessages(all, [](const phri::BagMessage& m) { DecodeAll(m.data); });
    bag.Summary();
  } catch (const std::runtime_error&) {
    // the documented refusal
  } catch (const std::invalid_argument&) {
  } catch (const std::exception& e) {
    phri::fuzz::Fail("unexpected exception type", e.what());
  }
  return 0;
}
