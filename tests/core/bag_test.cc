// ROS 2 bag import: CDR decoding, the MCAP and SQLite readers, the mapping of topics to
// signals and the resampling onto one time base, each with known answers from bags the test
// writes itself (tests/common/bag_writer.h); bad bags refused with the file and the record;
// and the real bags in the shared data folder (rosbag2's own test bags, robot bags written by
// third-party libraries) when it is present.
#include <gtest/gtest.h>
#include <unistd.h>
#include <zstd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "common/bag_writer.h"
#include "common/temp_files.h"
#include "common/test_data.h"
#include "phri/io/bag/mcap_reader.h"
#include "phri/io/bag/ros_message.h"
#include "phri/io/bag/rosbag.h"
#include "phri/io/dataset_loader.h"

namespace phri {
namespace {

using TempDir = test::ScopedTempDir;
using test::ReadFileBytes;
using test::WriteFileBytes;

namespace fs = std::filesystem;
using test::BagMsg;

// A robot log with known values: commands at 10 Hz from t0, odometry stamped at the same
// times but received `odom_delay` later, every `odom_every`-th sample. Values are functions
// of k so that a test can recompute them.
constexpr int64_t kT0 = 1'718'000'000'000'000'000;
constexpr int64_t kStep = 100'000'000;
double URef(int k) { return 0.1 + 0.01 * (k % 7); }
double WRef(int k) { return -0.2 + 0.05 * (k % 5); }
double U(int k) { return 0.002 * k; }  // linear in time: interpolation is exact
double W(int k) { return 0.5 - 0.003 * k; }

struct RobotBag {
  std::map<std::string, std::string> types = {{"/cmd_vel", "geometry_msgs/msg/Twist"},
                                              {"/odom", "nav_msgs/msg/Odometry"}};
  std::vector<BagMsg> messages;
};

RobotBag MakeRobotBag(int n, int odom_every = 1, int64_t odom_delay = 20'000'000) {
  RobotBag bag;
  for (int k = 0; k < n; ++k) {
    const int64_t t = kT0 + k * kStep;
    bag.messages.push_back({"/cmd_vel", t, test::CdrTwist(URef(k), WRef(k))});
    if (k % odom_every == 0) {
      bag.messages.push_back({"/odom", t + odom_delay,
                              test::CdrOdometry(t, 0.01 * k, -0.02 * k, 0.001 * k, U(k), W(k))});
    }
  }
  return bag;
}

DatasetLoadOptions Plain() {
  DatasetLoadOptions options;
  options.check_plausibility = false;
  return options;
}

void ExpectRobotValues(const Dataset& d, int n) {
  ASSERT_EQ(d.size(), static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    EXPECT_NEAR(d.t[k], 0.1 * k, 1e-12) << k;
    EXPECT_EQ(d.Get("u_ref")[k], URef(k)) << k;
    EXPECT_EQ(d.Get("omega_ref")[k], WRef(k)) << k;
    EXPECT_NEAR(d.Get("u")[k], U(k), 1e-12) << k;
    EXPECT_NEAR(d.Get("omega")[k], W(k), 1e-12) << k;
    EXPECT_NEAR(d.Get("x")[k], 0.01 * k, 1e-12) << k;
    EXPECT_NEAR(d.Get("psi")[k], 0.001 * k, 1e-12) << k;
  }
}

// ---------------------------------------------------------------------------------------------
// CDR

TEST(RosMessage, DecodesOdometryAndDerivesYaw) {
  const RosMessageType* type = FindRosMessageType("nav_msgs/msg/Odometry");
  ASSERT_NE(type, nullptr);
  RosMessage m;
  type->Decode(test::CdrOdometry(kT0 + 123, 1.5, -2.5, 0.7, 0.3, -0.4), &m);
  ASSERT_TRUE(m.stamp_ns.has_value());
  EXPECT_EQ(*m.stamp_ns, kT0 + 123);
  auto number = [&](const std::string& path) {
    return *RosMessageType::Number(m, type->Resolve(path));
  };
  EXPECT_EQ(number("pose.pose.position.x"), 1.5);
  EXPECT_EQ(number("pose.pose.position.y"), -2.5);
  EXPECT_NEAR(number("pose.pose.orientation.yaw"), 0.7, 1e-12);
  EXPECT_EQ(number("twist.twist.linear.x"), 0.3);
  EXPECT_EQ(number("twist.twist.angular.z"), -0.4);
  EXPECT_EQ(m.strings.at(type->Resolve("child_frame_id").index), "base_link");
}

TEST(RosMessage, DecodesStringsFloatsAndScans) {
  RosMessage m;
  FindRosMessageType("std_msgs/msg/String")->Decode(test::CdrString("Hello, world! 3"), &m);
  EXPECT_EQ(m.strings.at(0), "Hello, world! 3");
  FindRosMessageType("std_msgs/msg/Float64")->Decode(test::CdrFloat64(-7.25), &m);
  EXPECT_EQ(m.numbers.at(0), -7.25);
  test::CdrWriter scan;
  scan.Stamp(kT0).Str("laser");
  for (float v : {-1.5f, 1.5f, 0.01f, 0.1f, 0.2f, 0.05f, 30.0f}) scan.F32(v);
  scan.U32(3).F32(1.0f).F32(2.5f).F32(4.0f).U32(0);
  const RosMessageType* laser = FindRosMessageType("sensor_msgs/msg/LaserScan");
  laser->Decode(scan.Bytes(), &m);
  EXPECT_EQ(*RosMessageType::Number(m, laser->Resolve("ranges[1]")), 2.5);
  EXPECT_FALSE(RosMessageType::Number(m, laser->Resolve("ranges[3]")).has_value());
  EXPECT_EQ(*RosMessageType::Number(m, laser->Resolve("range_max")), 30.0);
}

TEST(RosMessage, RefusesBadCdrSayingWhat) {
  const RosMessageType* twist = FindRosMessageType("geometry_msgs/msg/Twist");
  RosMessage m;
  const std::string good = test::CdrTwist(1, 2);
  auto error = [&](const RosMessageType* type, const std::string& bytes) {
    try {
      type->Decode(bytes, &m);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error(twist, good.substr(0, good.size() - 4)).find("angular.z"), std::string::npos);
  EXPECT_NE(error(twist, good + std::string(8, '\0')).find("left after the last field"),
            std::string::npos);
  EXPECT_NE(error(twist, std::string("\x00\x03\x00\x00", 4) + good.substr(4)).find("not plain CDR"),
            std::string::npos);
  EXPECT_NE(error(twist, "ab").find("too short"), std::string::npos);
  // A string that claims 4 GB: refused before anything is allocated.
  std::string huge = test::CdrString("x");
  huge[4] = huge[5] = huge[6] = huge[7] = '\xff';
  EXPECT_NE(error(FindRosMessageType("std_msgs/msg/String"), huge).find("only"), std::string::npos);
  EXPECT_EQ(FindRosMessageType("rcl_interfaces/msg/Log"), nullptr);
}

// ---------------------------------------------------------------------------------------------
// Storage readers and the mapping, with known answers

class McapVariants : public testing::TestWithParam<test::McapOptions> {};

TEST_P(McapVariants, RecoversTheRobotLog) {
  TempDir dir("mcap");
  const RobotBag robot = MakeRobotBag(40);
  const std::string path = dir / "robot.mcap";
  WriteFileBytes(path, test::WriteMcap(robot.types, robot.messages, GetParam()));
  const Dataset d = LoadDataset(path, Plain());
  ExpectRobotValues(d, 40);
  EXPECT_EQ(d.CommandCount(), 40u);
}

INSTANTIATE_TEST_SUITE_P(
    Layouts, McapVariants,
    testing::Values(test::McapOptions{true, "", true, true},
                    test::McapOptions{true, "zstd", true, true},
                    test::McapOptions{true, "lz4", true, true},
                    test::McapOptions{true, "zstd", false, true},  // no summary: linear scan
                    test::McapOptions{false, "", true, true},      // unchunked, with summary
                    test::McapOptions{false, "", false, false}));  // unchunked, no CRCs

TEST(BagImport, SqliteBagRecoversTheRobotLog) {
  TempDir dir("sqlite");
  const RobotBag robot = MakeRobotBag(30);
  const std::string path = dir / "robot.db3";
  test::WriteSqliteBag(path, robot.types, robot.messages);
  ExpectRobotValues(LoadDataset(path, Plain()), 30);
}

TEST(BagImport, BagDirectoryWithPerMessageZstd) {
  TempDir dir("zstdmsg");
  RobotBag robot = MakeRobotBag(20);
  for (auto& m : robot.messages) {
    std::string z(ZSTD_compressBound(m.data.size()), '\0');
    z.resize(ZSTD_compress(z.data(), z.size(), m.data.data(), m.data.size(), 3));
    m.data = z;
  }
  fs::create_directories(dir / "bag");
  test::WriteSqliteBag(dir / "bag/bag_0.db3", robot.types, robot.messages);
  WriteFileBytes(dir / "bag/metadata.yaml",
                 "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n"
                 "  compression_format: zstd\n  compression_mode: MESSAGE\n"
                 "  relative_file_paths:\n    - bag_0.db3\n");
  ExpectRobotValues(LoadDataset(dir / "bag", Plain()), 20);
}

// metadata.yaml is read through the one strict tree of every phri file: what it refuses there
// (aliases) it refuses here, and a field of the wrong type is named with its line.
TEST(BagImport, MetadataIsReadStrictly) {
  TempDir dir("metadata");
  RobotBag robot = MakeRobotBag(20);
  fs::create_directories(dir / "bag");
  test::WriteSqliteBag(dir / "bag/bag_0.db3", robot.types, robot.messages);
  auto error = [&](const std::string& metadata) {
    WriteFileBytes(dir / "bag/metadata.yaml", metadata);
    try {
      LoadDataset(dir / "bag", Plain());
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string files = "  relative_file_paths:\n    - bag_0.db3\n";
  EXPECT_EQ(
      error("rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n" + files),
      "");
  const std::string with_alias = error(
      "rosbag2_bagfile_information:\n  version: &v 5\n  storage_identifier: sqlite3\n"
      "  other: *v\n" +
      files);
  EXPECT_NE(with_alias.find("metadata.yaml:4: YAML aliases (*name) are not accepted"),
            std::string::npos)
      << with_alias;
  const std::string bad_version = error(
      "rosbag2_bagfile_information:\n  version: five\n  storage_identifier: sqlite3\n" + files);
  EXPECT_NE(bad_version.find("metadata.yaml:2: version: expected a count"), std::string::npos)
      << bad_version;
}

TEST(BagImport, HeaderStampOrReceiveTime) {
  TempDir dir("time");
  const RobotBag robot = MakeRobotBag(20, 1, 50'000'000);  // odometry received 50 ms late
  const std::string path = dir / "robot.mcap";
  WriteFileBytes(path, test::WriteMcap(robot.types, robot.messages));
  ExpectRobotValues(LoadDataset(path, Plain()), 20);  // header stamps: aligned
  DatasetLoadOptions receive = Plain();
  receive.bag_time = DatasetLoadOptions::BagTime::kReceiveTime;
  const Dataset d = LoadDataset(path, receive);
  // Receive time: the odometry of t_k arrives at t_k + 0.05, so at row k (t_k) u is halfway
  // between samples k-1 and k; the first row has no odometry yet and is left out.
  ASSERT_EQ(d.size(), 19u);
  for (size_t r = 0; r < d.size(); ++r) {
    const int k = static_cast<int>(r) + 1;
    EXPECT_NEAR(d.Get("u")[r], 0.5 * (U(k - 1) + U(k)), 1e-12);
    EXPECT_EQ(d.Get("u_ref")[r], URef(k));
  }
}

TEST(BagImport, SlowerMeasurementsAreInterpolatedCommandsHeld) {
  TempDir dir("rate");
  const RobotBag robot = MakeRobotBag(41, 2);  // odometry at 5 Hz, commands at 10 Hz
  const std::string path = dir / "robot.mcap";
  WriteFileBytes(path, test::WriteMcap(robot.types, robot.messages));
  const Dataset d = LoadDataset(path, Plain());
  ExpectRobotValues(d, 41);  // U, W linear in time: interpolation recovers them
  bool noted = false;
  for (const auto& note : d.notes)
    noted |= note.find("interpolated linearly at 20 of 41") != std::string::npos;
  EXPECT_TRUE(noted);
  // On a uniform 0.2 s grid instead: 21 rows, commands held from the message at each row.
  DatasetLoadOptions grid = Plain();
  grid.sample_time = 0.2;
  const Dataset g = LoadDataset(path, grid);
  ASSERT_EQ(g.size(), 21u);
  EXPECT_EQ(g.Get("u_ref")[3], URef(6));
}

TEST(BagImport, GapsAreRefusedNotFilled) {
  TempDir dir("gap");
  RobotBag robot = MakeRobotBag(40);
  std::erase_if(robot.messages, [](const BagMsg& m) {
    return m.topic == "/odom" && m.log_time > kT0 + 15 * kStep && m.log_time < kT0 + 25 * kStep;
  });
  const std::string path = dir / "robot.mcap";
  WriteFileBytes(path, test::WriteMcap(robot.types, robot.messages));
  try {
    LoadDataset(path, Plain());
    FAIL() << "a 1.1 s gap in /odom was filled";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/odom has a gap of 1.1 s"), std::string::npos)
        << e.what();
  }
  DatasetLoadOptions before = Plain();
  before.SetSegment(":1.4");  // the part before the gap
  EXPECT_EQ(LoadDataset(path, before).size(), 15u);
  DatasetLoadOptions allowed = Plain();
  allowed.bag_max_gap = 2.0;
  EXPECT_EQ(LoadDataset(path, allowed).size(), 40u);
}

TEST(BagImport, MappingNamesTopicsAndFields) {
  TempDir dir("map");
  RobotBag robot = MakeRobotBag(10);
  robot.types["/force"] = "std_msgs/msg/Float64";
  robot.types["/chatter"] = "std_msgs/msg/String";
  robot.types["/rosout"] = "rcl_interfaces/msg/Log";
  for (int k = 0; k < 10; ++k) {
    robot.messages.push_back({"/force", kT0 + k * kStep, test::CdrFloat64(2.0 * k)});
  }
  const std::string path = dir / "robot.mcap";
  WriteFileBytes(path, test::WriteMcap(robot.types, robot.messages));
  DatasetLoadOptions options = Plain();
  options.mapping = DatasetLoadOptions::ParseMap("f_h=/force,u=/odom:pose.pose.position.x");
  const Dataset d = LoadDataset(path, options);
  EXPECT_EQ(d.Get("f_h")[4], 8.0);
  EXPECT_EQ(d.Get("u")[4], 0.04);
  auto error = [&](const std::string& map) {
    DatasetLoadOptions o = Plain();
    o.mapping = DatasetLoadOptions::ParseMap(map);
    try {
      LoadDataset(path, o);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("f_h=/rosout:x").find("rcl_interfaces/msg/Log, which phri cannot decode"),
            std::string::npos);
  EXPECT_NE(error("f_h=/nope:data").find("no topic /nope"), std::string::npos);
  EXPECT_NE(error("u=/odom:twist.linear.x").find("not a numeric field of nav_msgs/msg/Odometry"),
            std::string::npos);
  EXPECT_NE(error("f_h=/chatter").find("is a string"), std::string::npos);
  EXPECT_NE(error("u=odom_v").find("/topic:field"), std::string::npos);
  EXPECT_THROW(DatasetLoadOptions::ParseMap("u=/odom:"), std::invalid_argument);
}

TEST(BagImport, MissingRequiredTopicListsTheBag) {
  TempDir dir("missing");
  RobotBag robot = MakeRobotBag(10);
  std::erase_if(robot.messages, [](const BagMsg& m) { return m.topic == "/odom"; });
  robot.types.erase("/odom");
  const std::string path = dir / "robot.db3";
  test::WriteSqliteBag(path, robot.types, robot.messages);
  try {
    LoadDataset(path, Plain());
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no topic for u, omega"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("/cmd_vel (geometry_msgs/msg/Twist)"), std::string::npos);
  }
}

// ---------------------------------------------------------------------------------------------
// Bad bags: every cut and every flipped byte of a small MCAP file is an error that names the
// file, or (a flip in a payload value) a dataset; never a crash.

std::string LoadError(const std::string& path) {
  try {
    LoadDataset(path, Plain());
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(BagBadInput, TruncatedMcapNamesFileAndOffset) {
  TempDir dir("trunc");
  const RobotBag robot = MakeRobotBag(12);
  for (const auto& options :
       {test::McapOptions{true, "zstd", true, true}, test::McapOptions{false, "", false, true}}) {
    const std::string full = test::WriteMcap(robot.types, robot.messages, options);
    const std::string path = dir / "cut.mcap";
    for (size_t cut = 0; cut < full.size(); cut += 7) {
      WriteFileBytes(path, full.substr(0, cut));
      const std::string error = LoadError(path);
      ASSERT_FALSE(error.empty()) << "cut at " << cut;
      EXPECT_NE(error.find(path), std::string::npos) << error;
    }
  }
  const std::string full = test::WriteMcap(robot.types, robot.messages, {false, "", false, true});
  WriteFileBytes(dir / "cut.mcap", full.substr(0, full.size() - 40));
  EXPECT_NE(LoadError(dir / "cut.mcap").find("no MCAP magic at the end"), std::string::npos);
}

TEST(BagBadInput, CorruptMcapIsDetectedByCrcAndLengths) {
  TempDir dir("crc");
  const RobotBag robot = MakeRobotBag(12);
  std::string bytes = test::WriteMcap(robot.types, robot.messages, {true, "", false, true});
  const std::string path = dir / "bad.mcap";
  // A flipped byte inside the chunk's records: the chunk CRC says so.
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x40;
  WriteFileBytes(path, flipped);
  EXPECT_NE(LoadError(path).find("CRC"), std::string::npos) << LoadError(path);
  // A record length of 2^62: refused by what holds it, nothing allocated.
  std::string forged = bytes;
  const size_t first_record = 8 + 9 + 4 + 4 + 4 + 10;  // after the Header record
  forged[first_record + 8] = 0x40;
  WriteFileBytes(path, forged);
  EXPECT_NE(LoadError(path).find("claims"), std::string::npos) << LoadError(path);
  // Every single-byte flip: an error or a dataset, never a crash.
  for (size_t i = 0; i < bytes.size(); i += 3) {
    std::string b = bytes;
    b[i] ^= 0xA5;
    WriteFileBytes(path, b);
    LoadError(path);
  }
}

TEST(BagBadInput, WrongTypeAndCorruptSqlite) {
  TempDir dir("wrongtype");
  RobotBag robot = MakeRobotBag(10);
  robot.types["/odom"] = "geometry_msgs/msg/Twist";  // odometry payloads under a Twist type
  const std::string path = dir / "wrong.db3";
  test::WriteSqliteBag(path, robot.types, robot.messages);
  DatasetLoadOptions options = Plain();
  options.mapping = DatasetLoadOptions::ParseMap("u=/odom:linear.x,omega=/odom:angular.z");
  try {
    LoadDataset(path, options);
    FAIL();
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("messages row id"), std::string::npos) << what;
    EXPECT_NE(what.find("/odom"), std::string::npos) << what;
  }
  const std::string good = ReadFileBytes(path);
  WriteFileBytes(path, good.substr(0, good.size() / 2));
  const std::string error = LoadError(path);
  EXPECT_NE(error.find(path), std::string::npos) << error;
  WriteFileBytes(path, "SQLite format 3" + std::string(1, '\0') + std::string(200, 'x'));
  EXPECT_NE(LoadError(path).find(path), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// The real bags (shared data): rosbag2's own test bags and the robot bags.

fs::path Rosbag2Dir() { return test::DataFile("datasets/rosbag2"); }

TEST(RealBags, TalkerBagsHoldTenHelloWorlds) {
  for (const char* name : {"talker_sqlite3", "talker_mcap"}) {
    const fs::path dir = Rosbag2Dir() / "upstream" / name;
    PHRI_SKIP_WITHOUT_DATA(dir / "metadata.yaml");
    Bag bag = Bag::Open(dir.string());
    ASSERT_NE(bag.FindTopic("/topic"), nullptr) << name;
    EXPECT_EQ(bag.FindTopic("/topic")->type, "std_msgs/msg/String");
    ASSERT_NE(bag.FindTopic("/rosout"), nullptr);
    const RosMessageType* string_type = FindRosMessageType("std_msgs/msg/String");
    std::vector<std::string> texts;
    bag.ReadMessages({"/topic"}, [&](const BagMessage& m) {
      RosMessage decoded;
      string_type->Decode(m.data, &decoded);
      texts.push_back(decoded.strings.at(0));
    });
    ASSERT_EQ(texts.size(), 10u) << name;
    for (int i = 0; i < 10; ++i) EXPECT_EQ(texts[i], "Hello, world! " + std::to_string(i));
    size_t counted = 0;
    for (const auto& s : bag.Summary()) {
      if (s.topic.name == "/topic" || s.topic.name == "/rosout") {
        EXPECT_EQ(s.count, 10u) << name << " " << s.topic.name;
        ++counted;
      }
    }
    EXPECT_EQ(counted, 2u);
  }
}

TEST(RealBags, CdrTestBagsTopicsAndCounts) {
  for (const char* name : {"cdr_test_sqlite3", "cdr_test_mcap"}) {
    const fs::path dir = Rosbag2Dir() / "upstream" / name;
    PHRI_SKIP_WITHOUT_DATA(dir / "metadata.yaml");
    Bag bag = Bag::Open(dir.string());
    std::map<std::string, uint64_t> counts;
    for (const auto& s : bag.Summary()) counts[s.topic.name] = s.count;
    EXPECT_EQ(counts["/test_topic"], 3u) << name;
    EXPECT_EQ(counts["/array_topic"], 4u) << name;
    EXPECT_EQ(bag.FindTopic("/test_topic")->type, "test_msgs/msg/BasicTypes");
    EXPECT_TRUE(bag.notes().empty()) << bag.notes().front();
  }
}

TEST(RealBags, RobotBagsGiveTheCsvTheyWereMadeFrom) {
  const fs::path csv = Rosbag2Dir() / "robot/robot.csv";
  PHRI_SKIP_WITHOUT_DATA(csv);
  const Dataset reference = LoadDataset(csv.string());
  for (const char* name :
       {"robot_mcap", "robot_sqlite3", "robot_humble_sqlite3", "robot_humble_mcap"}) {
    const fs::path dir = Rosbag2Dir() / "robot" / name;
    PHRI_SKIP_WITHOUT_DATA(dir);
    const Dataset d = LoadDataset(dir.string());
    ASSERT_EQ(d.size(), reference.size()) << name;
    const bool every_second = std::string(name) == "robot_humble_mcap";  // /odom at 5 Hz
    for (size_t k = 0; k < d.size(); ++k) {
      ASSERT_NEAR(d.t[k], reference.t[k], 1e-9) << name << " row " << k;
      EXPECT_EQ(d.Get("u_ref")[k], reference.Get("u_ref")[k]) << name << " row " << k;
      EXPECT_EQ(d.Get("omega_ref")[k], reference.Get("omega_ref")[k]) << name << " row " << k;
      if (every_second && k % 2 == 1) continue;
      for (const char* signal : {"u", "omega", "x", "y", "psi"}) {
        EXPECT_NEAR(d.Get(signal)[k], reference.Get(signal)[k], 1e-6)
            << name << " " << signal << " row " << k;
      }
    }
  }
}

}  // namespace
}  // namespace phri
