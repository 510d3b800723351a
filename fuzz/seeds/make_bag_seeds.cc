// Writes the bag fuzz seeds (fuzz/seeds/bag_mcap/) and the bad bags of the bad-input corpus
// (tests/data/bad/dataset/bag_*), with the tests' own bag writer. Run from the repository root:
//   g++ -std=c++20 -I tests fuzz/seeds/make_bag_seeds.cc -lfastcdr -lzstd -llz4 -lsqlite3 -lz \
//       -o /tmp/make_bag_seeds && /tmp/make_bag_seeds
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "common/bag_writer.h"

namespace {

using phri::test::BagMsg;
using phri::test::McapOptions;

void Write(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

}  // namespace

int main() {
  constexpr int64_t kT0 = 1'718'000'000'000'000'000;
  const std::map<std::string, std::string> types = {{"/cmd_vel", "geometry_msgs/msg/Twist"},
                                                    {"/odom", "nav_msgs/msg/Odometry"}};
  std::vector<BagMsg> messages;
  for (int k = 0; k < 6; ++k) {
    const int64_t t = kT0 + k * 100'000'000;
    messages.push_back({"/cmd_vel", t, phri::test::CdrTwist(0.2, 0.1 * k)});
    messages.push_back({"/odom", t + 20'000'000,
                        phri::test::CdrOdometry(t, 0.02 * k, 0, 0.01 * k, 0.02 * k, 0.01 * k)});
  }
  const std::string seeds = "fuzz/seeds/bag_mcap/";
  Write(seeds + "robot_chunked.mcap",
        phri::test::WriteMcap(types, messages, {true, "", true, true}));
  Write(seeds + "robot_zstd.mcap",
        phri::test::WriteMcap(types, messages, {true, "zstd", true, true}));
  Write(seeds + "robot_lz4.mcap",
        phri::test::WriteMcap(types, messages, {true, "lz4", true, true}));
  Write(seeds + "robot_unchunked.mcap",
        phri::test::WriteMcap(types, messages, {false, "", false, true}));
  Write(seeds + "robot_no_summary.mcap",
        phri::test::WriteMcap(types, messages, {true, "", false, false}));
  std::vector<BagMsg> strings;
  for (int k = 0; k < 3; ++k) {
    strings.push_back(
        {"/topic", kT0 + k, phri::test::CdrString("Hello, world! " + std::to_string(k))});
  }
  Write(seeds + "talker.mcap", phri::test::WriteMcap({{"/topic", "std_msgs/msg/String"}}, strings,
                                                     {false, "", true, true}));

  const std::string bad = "tests/data/bad/dataset/";
  const std::string good = phri::test::WriteMcap(types, messages, {true, "", false, true});
  Write(bad + "bag_truncated.mcap", good.substr(0, good.size() / 2));
  std::string crc = good;
  crc[good.size() / 2] ^= 0x40;  // inside the chunk's records
  Write(bad + "bag_chunk_crc.mcap", crc);
  std::string huge = good;
  huge[8 + 9 + 4 + 4 + 4 + 10 + 8] = 0x40;  // the Chunk record's length: 2^62 bytes
  Write(bad + "bag_record_length_2e62.mcap", huge);
  // /odom declared as Odometry, carrying Twist payloads.
  std::vector<BagMsg> wrong = messages;
  for (auto& m : wrong) {
    if (m.topic == "/odom") m.data = phri::test::CdrTwist(0.1, 0.2);
  }
  Write(bad + "bag_wrong_type.mcap",
        phri::test::WriteMcap(types, wrong, {true, "zstd", true, true}));
  // /odom of a type phri does not decode.
  Write(bad + "bag_unknown_type.mcap",
        phri::test::WriteMcap(
            {{"/cmd_vel", "geometry_msgs/msg/Twist"}, {"/odom", "nav_msgs/msg/OdometryWithExtras"}},
            messages, {true, "", true, true}));
  phri::test::WriteSqliteBag("/tmp/phri_bag_seed.db3", types, messages);
  std::ifstream in("/tmp/phri_bag_seed.db3", std::ios::binary);
  const std::string db((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Write(bad + "bag_truncated.db3", db.substr(0, db.size() / 2));
  return 0;
}
