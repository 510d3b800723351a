// How the parameter-file reader types what a file says, against ROS 2's own parameter parser
// (rcl_yaml_param_parser, the rules in ros2-params.md of the shared reference): every form is
// either read as ROS 2 reads it or refused with a message naming the file, line, key and rule.
// One row per form; the forms come from each rule of that reference.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>

#include "phri/config/config_io.h"
#include "phri/config/controller_config.h"
#include "phri/config/presets.h"

namespace phri {
namespace {

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The fields the forms are written into, one of each type (bounds wide enough for the values).
constexpr const char* kDouble = "robot.phi3";    // double in [-10, 10]
constexpr const char* kInt = "laser.num_beams";  // int in [2, 4096]
constexpr const char* kBool = "obstacle.brake_only";
constexpr const char* kPair = "dynamic.k_d";  // two doubles in [0.001, 50]

double ValueOf(const ControllerConfig& c, const std::string& key) {
  if (key == kDouble) return c.robot.phi[2];
  if (key == kInt) return c.laser.num_beams;
  if (key == kBool) return c.obstacle.brake_only ? 1.0 : 0.0;
  ADD_FAILURE() << "no accessor for " << key;
  return NAN;
}

// `value` (the whole text after "key: ") as an overlay setting `key`; the value is on line 5.
std::string Overlay(const std::string& key, const std::string& value) {
  const auto dot = key.find('.');
  return "# a hand-edited file\nphri_controller:\n  ros__parameters:\n    " + key.substr(0, dot) +
         ":\n      " + key.substr(dot + 1) + ": " + value + "\n";
}

struct Form {
  const char* written;          // the scalar as written in the file
  const char* key;              // the field it is written into
  std::optional<double> value;  // accepted: the value phri reads (as ROS 2 does)
  const char* refusal = "";     // refused: the message holds this, after "mem.yaml:5: "
};

void PrintTo(const Form& form, std::ostream* os) { *os << form.key << ": " << form.written; }

class RosScalarTyping : public ::testing::TestWithParam<Form> {};

TEST_P(RosScalarTyping, ReadAsRos2ReadsItOrRefusedWithTheRule) {
  const Form& form = GetParam();
  ControllerConfig config = PaperPreset();
  const std::string text = Overlay(form.key, form.written);
  if (form.value) {
    ASSERT_NO_THROW(ApplyConfigOverlayYaml(config, text, "mem.yaml")) << text;
    if (std::isnan(*form.value)) {
      EXPECT_TRUE(std::isnan(ValueOf(config, form.key)));
    } else {
      EXPECT_EQ(ValueOf(config, form.key), *form.value);
      EXPECT_EQ(std::signbit(ValueOf(config, form.key)), std::signbit(*form.value));
    }
    return;
  }
  try {
    ApplyConfigOverlayYaml(config, text, "mem.yaml");
    ADD_FAILURE() << form.written << " was accepted for " << form.key;
  } catch (const ConfigError& e) {
    ASSERT_EQ(e.problems().size(), 1u) << e.what();
    EXPECT_EQ(e.problems()[0].rfind("mem.yaml:5: ", 0), 0u) << e.what();
    EXPECT_TRUE(Contains(e.problems()[0], form.refusal))
        << "expected: " << form.refusal << "\nfound:    " << e.what();
  }
  EXPECT_EQ(config, PaperPreset()) << "a refused overlay changed the configuration";
}

// Rule 1 (bool): exactly true True TRUE yes Yes YES y Y on On ON and their false forms.
INSTANTIATE_TEST_SUITE_P(
    Bool, RosScalarTyping,
    ::testing::Values(
        Form{"true", kBool, 1.0}, Form{"True", kBool, 1.0}, Form{"TRUE", kBool, 1.0},
        Form{"false", kBool, 0.0}, Form{"False", kBool, 0.0}, Form{"FALSE", kBool, 0.0},
        Form{"yes",
             kBool,
             {},
             "obstacle.brake_only: a bool field written yes: ROS 2 reads this as the bool "
             "true, YAML 1.2 readers as the string \"yes\"; write true"},
        Form{"Yes", kBool, {}, "a bool field written Yes: ROS 2 reads this as the bool true"},
        Form{"YES", kBool, {}, "a bool field written YES: ROS 2 reads this as the bool true"},
        Form{"y", kBool, {}, "a bool field written y: ROS 2 reads this as the bool true"},
        Form{"Y", kBool, {}, "a bool field written Y: ROS 2 reads this as the bool true"},
        Form{"on", kBool, {}, "a bool field written on: ROS 2 reads this as the bool true"},
        Form{"On", kBool, {}, "a bool field written On: ROS 2 reads this as the bool true"},
        Form{"ON", kBool, {}, "a bool field written ON: ROS 2 reads this as the bool true"},
        Form{"no", kBool, {}, "a bool field written no: ROS 2 reads this as the bool false"},
        Form{"No", kBool, {}, "a bool field written No: ROS 2 reads this as the bool false"},
        Form{"NO", kBool, {}, "a bool field written NO: ROS 2 reads this as the bool false"},
        Form{"n", kBool, {}, "a bool field written n: ROS 2 reads this as the bool false"},
        Form{"N",
             kBool,
             {},
             "a bool field written N: ROS 2 reads this as the bool false, YAML "
             "1.2 readers as the string \"N\"; write false"},
        Form{"off", kBool, {}, "a bool field written off: ROS 2 reads this as the bool false"},
        Form{"Off", kBool, {}, "a bool field written Off: ROS 2 reads this as the bool false"},
        Form{"OFF", kBool, {}, "a bool field written OFF: ROS 2 reads this as the bool false"},
        // Not a bool word: a string to ROS 2.
        Form{"tRUE",
             kBool,
             {},
             "obstacle.brake_only: expected true or false, found the string "
             "\"tRUE\""},
        // A bool word in a field of another type: the bool ROS 2 sees is named.
        Form{"on",
             kDouble,
             {},
             "robot.phi3: expected a double written with a decimal point, "
             "e.g. 1.0, found the bool on (true to ROS 2)"},
        Form{"1", kBool, {}, "obstacle.brake_only: expected true or false, found the integer 1"}));

// Rule 2 (int64): strtoll with base 0 over the whole text, without overflow.
INSTANTIATE_TEST_SUITE_P(
    Int, RosScalarTyping,
    ::testing::Values(
        Form{"181", kInt, 181.0}, Form{"+3", kInt, 3.0},
        Form{"-2", kInt, {}, "laser.num_beams = -2 is out of bounds [2, 4096]"},
        Form{"0x10", kInt, 16.0}, Form{"0X1f", kInt, 31.0},
        Form{"-0x10", kInt, {}, "laser.num_beams = -16 is out of bounds"},
        Form{"010",
             kInt,
             {},
             "laser.num_beams: an int field written 010: ROS 2 reads a leading 0 as octal, the "
             "integer 8; write 10, or 8 if octal was meant"},
        Form{"0181",
             kInt,
             {},
             "laser.num_beams: an int field written 0181: ROS 2 reads this as the double 181.0 "
             "(a leading 0 starts an octal integer, and this is not one); write 181"},
        Form{"08", kInt, {}, "an int field written 08: ROS 2 reads this as the double 8.0"},
        Form{"-010",
             kInt,
             {},
             "an int field written -010: ROS 2 reads a leading 0 as octal, "
             "the integer -8; write -10"},
        Form{"00",
             kInt,
             {},
             "an int field written 00: ROS 2 reads a leading 0 as octal, the "
             "integer 0; write 0"},
        Form{"9223372036854775807",
             kInt,
             {},
             "laser.num_beams = 9223372036854775807 does not "
             "fit an int"},
        Form{"9223372036854775808",
             kInt,
             {},
             "laser.num_beams: an int field written 9223372036854775808: ROS 2 reads this as "
             "the double 9.223372036854776e+18 (an integer beyond the 64-bit range"},
        Form{"-9223372036854775808", kInt, {}, "= -9223372036854775808 does not fit an int"},
        // An integer in a double field: rclcpp rejects it for a double parameter.
        Form{"1",
             kDouble,
             {},
             "robot.phi3: expected a double written with a decimal point, "
             "e.g. 1.0, found the integer 1"},
        Form{"0x10", kDouble, {}, "found the integer 0x10 (16)"},
        Form{"010",
             kDouble,
             {},
             "robot.phi3: a double field written 010: ROS 2 reads a leading 0 as octal, the "
             "integer 8; write 10.0, or 8.0 if octal was meant"},
        Form{"0181",
             kDouble,
             {},
             "robot.phi3: a double field written 0181: ROS 2 reads this as "
             "the double 181.0 (a leading 0 starts an octal integer"}));

// Rule 3 (double): strtod over the whole text, and YAML's .inf/.nan forms.
INSTANTIATE_TEST_SUITE_P(
    Double, RosScalarTyping,
    ::testing::Values(Form{"1.0", kDouble, 1.0}, Form{"1.", kDouble, 1.0}, Form{".5", kDouble, 0.5},
                      Form{"-.5", kDouble, -0.5}, Form{"+2.5", kDouble, 2.5},
                      Form{"1e-3", kDouble, 1e-3}, Form{"1.0e-3", kDouble, 1e-3},
                      Form{"1E-3", kDouble, 1e-3}, Form{"-0.0", kDouble, -0.0},
                      Form{"0x1p3", kDouble, 8.0}, Form{"0x1.8p1", kDouble, 3.0},
                      Form{"01.5", kDouble, 1.5},
                      Form{"1e3", kDouble, {}, "robot.phi3 = 1000 is out of bounds [-10, 10]"},
                      Form{"inf", kDouble, {}, "robot.phi3 = inf is not a finite number"},
                      Form{"Infinity", kDouble, {}, "robot.phi3 = inf is not a finite number"},
                      Form{"-inf", kDouble, {}, "robot.phi3 = -inf is not a finite number"},
                      Form{"nan", kDouble, {}, "robot.phi3 = nan is not a finite number"},
                      Form{".inf", kDouble, {}, "robot.phi3 = inf is not a finite number"},
                      Form{"+.inf", kDouble, {}, "robot.phi3 = inf is not a finite number"},
                      Form{"-.inf", kDouble, {}, "robot.phi3 = -inf is not a finite number"},
                      Form{".Inf", kDouble, {}, "robot.phi3 = inf is not a finite number"},
                      Form{".INF", kDouble, {}, "robot.phi3 = inf is not a finite number"},
                      Form{".nan", kDouble, {}, "robot.phi3 = nan is not a finite number"},
                      Form{".NaN", kDouble, {}, "robot.phi3 = nan is not a finite number"},
                      Form{".NAN", kDouble, {}, "robot.phi3 = nan is not a finite number"},
                      Form{"-.nan",
                           kDouble,
                           {},
                           "robot.phi3: expected a double written with a decimal point, "
                           "e.g. 1.0, found the string \"-.nan\""},
                      Form{"1e999",
                           kDouble,
                           {},
                           "robot.phi3: a double field written 1e999: beyond the range "
                           "of a double, so ROS 2 reads it as a string"},
                      // A double in an int field: rclcpp rejects it for an integer parameter.
                      Form{"181.0",
                           kInt,
                           {},
                           "laser.num_beams: expected an integer, e.g. 181, found the "
                           "double 181.0"},
                      Form{"1e3",
                           kInt,
                           {},
                           "laser.num_beams: expected an integer, e.g. 181, found the "
                           "double 1e3"}));

// Rule 4 (string), quoted scalars and tags.
INSTANTIATE_TEST_SUITE_P(
    String, RosScalarTyping,
    ::testing::Values(Form{"1_000",
                           kInt,
                           {},
                           "laser.num_beams: expected an integer, e.g. 181, found the "
                           "string \"1_000\""},
                      Form{"null",
                           kDouble,
                           {},
                           "robot.phi3: expected a double written with a decimal point, "
                           "e.g. 1.0, found the string \"null\""},
                      Form{"~", kDouble, {}, "found the string \"~\""},
                      Form{"0b101", kInt, {}, "found the string \"0b101\""},
                      Form{"\"1.0\"", kDouble, {}, "found the string \"1.0\""},
                      Form{"'181'", kInt, {}, "found the string \"181\""},
                      Form{"\"true\"", kBool, {}, "found the string \"true\""},
                      Form{"!!float 1",
                           kDouble,
                           {},
                           "robot.phi3: a double field written !!float 1: ROS 2 "
                           "ignores the tag and reads the integer 1; remove the tag"},
                      Form{"!!str 1",
                           kInt,
                           {},
                           "laser.num_beams: an int field written !!str 1: ROS 2 Jazzy "
                           "reads a !!str value as a string, Humble ignores the tag and "
                           "reads the integer 1; remove the tag"},
                      Form{"!!int 0.5", kDouble, {}, "ignores the tag and reads the double 0.5"}));

// Layout rules: values that are not scalars, and constructs ROS 2 rejects.
INSTANTIATE_TEST_SUITE_P(
    Layout, RosScalarTyping,
    ::testing::Values(Form{"",
                           kDouble,
                           {},
                           "robot.phi3: expected a double written with a decimal point, "
                           "e.g. 1.0, found an empty value"},
                      Form{"[]",
                           kPair,
                           {},
                           "dynamic.k_d: expected a sequence of 2 doubles, e.g. [2.8, 1.8], "
                           "found a sequence of 0 elements"},
                      Form{"[1, 2.5]",
                           kPair,
                           {},
                           "dynamic.k_d[0]: expected a double written with a decimal "
                           "point, e.g. 1.0, found the integer 1"},
                      Form{"[[1.0], 2.5]",
                           kPair,
                           {},
                           "dynamic.k_d[0]: expected a double written with a "
                           "decimal point, e.g. 1.0, found a sequence of 1"},
                      Form{"[{a: 1.0}, 2.5]",
                           kPair,
                           {},
                           "dynamic.k_d[0]: expected a double written with a "
                           "decimal point, e.g. 1.0, found a map"},
                      Form{"{}",
                           kDouble,
                           {},
                           "robot.phi3: an empty map: ROS 2's parameter parser rejects "
                           "the file"},
                      Form{"&a 1.0",
                           kDouble,
                           {},
                           "YAML anchors (&name) are not accepted: ROS 2's parameter "
                           "parser rejects the file"}));

// Whole files for the layout rules that a single value cannot show.
struct FileCase {
  const char* name;
  const char* text;
  const char* refusal;  // the first problem contains it
};

void PrintTo(const FileCase& c, std::ostream* os) { *os << c.name; }

class RosFileLayout : public ::testing::TestWithParam<FileCase> {};

TEST_P(RosFileLayout, RefusedWithTheRule) {
  const FileCase& c = GetParam();
  ControllerConfig config = PaperPreset();
  try {
    ApplyConfigOverlayYaml(config, c.text, "mem.yaml");
    ADD_FAILURE() << c.name << " was accepted";
  } catch (const ConfigError& e) {
    EXPECT_TRUE(Contains(e.problems()[0], c.refusal))
        << "expected: " << c.refusal << "\nfound:    " << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Files, RosFileLayout,
    ::testing::Values(
        FileCase{"value_before_ros__parameters",
                 "phri_controller:\n  sample_time: 0.1\n  ros__parameters:\n    robot:\n"
                 "      phi3: 0.5\n",
                 "mem.yaml:2: phri_controller/sample_time: expected a map holding "
                 "ros__parameters, found the double 0.1 (ROS 2's parameter parser rejects a "
                 "value that is not under ros__parameters)"},
        FileCase{"empty_ros__parameters", "phri_controller:\n  ros__parameters: {}\n",
                 "mem.yaml:2: phri_controller: ros__parameters is an empty map"},
        FileCase{"alias",
                 "phri_controller:\n  ros__parameters:\n    robot:\n      phi3: &a 0.5\n"
                 "      phi5: *a\n",
                 "mem.yaml:5: YAML aliases (*name) are not accepted"},
        FileCase{"tab_indentation",
                 "phri_controller:\n  ros__parameters:\n    robot:\n\tphi3: 0.5\n",
                 "not valid YAML"},
        FileCase{"non_utf8_comment",
                 "# caf\xe9\nphri_controller:\n  ros__parameters:\n    robot:\n      phi3: 0.5\n",
                 "mem.yaml:1: byte 0xE9 is not valid UTF-8: ROS 2's parameter parser rejects "
                 "the whole file for it (also inside a comment)"},
        FileCase{"control_character",
                 "phri_controller:\n  ros__parameters:\n    robot:\n      phi3: 0.5 # \x1b\n",
                 "mem.yaml:4: U+001B is a character YAML does not allow"},
        FileCase{"repeated_key",
                 "phri_controller:\n  ros__parameters:\n    robot:\n      phi3: 0.5\n"
                 "      phi3: 0.25\n",
                 "mem.yaml:5: duplicate key robot.phi3"}));

// Node keys: which keys ROS 2 applies to a node, and so which ones the reader takes.
struct NodeCase {
  const char* key;   // the key written in the file
  const char* node;  // the node read for
  bool applies;
};

void PrintTo(const NodeCase& c, std::ostream* os) { *os << c.key << " for " << c.node; }

class NodeKeys : public ::testing::TestWithParam<NodeCase> {};

TEST_P(NodeKeys, ReaderTakesTheKeysRos2AppliesToTheNode) {
  const NodeCase& c = GetParam();
  const std::string text =
      std::string(c.key) + ":\n  ros__parameters:\n    robot:\n      phi3: 0.5\n";
  ControllerConfig config = PaperPreset();
  if (c.applies) {
    ASSERT_NO_THROW(ApplyConfigOverlayYaml(config, text, "mem.yaml", c.node));
    EXPECT_EQ(config.robot.phi[2], 0.5);
  } else {
    try {
      ApplyConfigOverlayYaml(config, text, "mem.yaml", c.node);
      ADD_FAILURE() << c.key << " was taken for " << c.node;
    } catch (const ConfigError& e) {
      EXPECT_TRUE(Contains(e.what(), "mem.yaml: no node key applies to the node")) << e.what();
      EXPECT_TRUE(Contains(e.what(), std::string("the file holds ") + c.key + " (line 1)"))
          << e.what();
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Keys, NodeKeys,
    ::testing::Values(NodeCase{"phri_controller", "phri_controller", true},
                      NodeCase{"/phri_controller", "phri_controller", true},
                      NodeCase{"phri_controller", "/phri_controller", true},
                      NodeCase{"/**", "phri_controller", true},
                      NodeCase{"/**", "/robot1/phri_controller", true},
                      NodeCase{"/*", "phri_controller", true},
                      NodeCase{"/*", "/robot1/phri_controller", false},
                      NodeCase{"/*/phri_controller", "/robot1/phri_controller", true},
                      NodeCase{"/*/phri_controller", "phri_controller", false},
                      NodeCase{"/**/phri_controller", "phri_controller", true},
                      NodeCase{"/**/phri_controller", "/a/b/phri_controller", true},
                      NodeCase{"/robot1/*", "/robot1/phri_controller", true},
                      NodeCase{"/robot1/phri_controller", "/robot1/phri_controller", true},
                      NodeCase{"robot1/phri_controller", "/robot1/phri_controller", true},
                      NodeCase{"/robot1/phri_controller", "phri_controller", false},
                      NodeCase{"phri_controller", "/robot1/phri_controller", false},
                      NodeCase{"/robot2/phri_controller", "/robot1/phri_controller", false},
                      // A requested name with a wildcard selects the key written that way.
                      NodeCase{"/**", "/**", true}, NodeCase{"phri_controller", "/**", false}));

TEST(NodeKeys, NestedNamespaceMapsAreTheNamespacedKey) {
  const std::string text =
      "robot1:\n  phri_controller:\n    ros__parameters:\n      robot:\n        phi3: 0.5\n";
  ControllerConfig config = PaperPreset();
  ApplyConfigOverlayYaml(config, text, "mem.yaml", "/robot1/phri_controller");
  EXPECT_EQ(config.robot.phi[2], 0.5);
  EXPECT_THROW(ApplyConfigOverlayYaml(config, text, "mem.yaml"), ConfigError);
}

TEST(NodeKeys, EveryKeyThatAppliesIsMergedAndOthersAreSkipped) {
  const std::string text =
      "/**:\n  ros__parameters:\n    robot:\n      phi3: 0.5\n"
      "/robot2/phri_controller:\n  ros__parameters:\n    robot:\n      phi5: 0.75\n"
      "/robot1/phri_controller:\n  ros__parameters:\n    robot:\n      phi5: 0.25\n";
  ControllerConfig config = PaperPreset();
  ApplyConfigOverlayYaml(config, text, "mem.yaml", "/robot1/phri_controller");
  EXPECT_EQ(config.robot.phi[2], 0.5);
  EXPECT_EQ(config.robot.phi[4], 0.25);
}

TEST(NodeKeys, WrittenUnderTheKeyGivenAndReadBack) {
  for (const char* node : {"phri_controller", "/robot1/phri_controller", "/**",
                           "/*/phri_controller", "robot1/phri_controller"}) {
    const std::string yaml = ConfigToYaml(PaperPreset(), "", node);
    EXPECT_EQ(yaml.rfind(std::string(node) + ":\n  ros__parameters:\n", 0), 0u) << yaml;
    EXPECT_EQ(ParseConfigYaml(yaml, "mem.yaml", node), PaperPreset()) << node;
    const std::string json = ConfigToJson(PaperPreset(), node);
    EXPECT_EQ(ParseConfigJson(json, "mem.json", node), PaperPreset()) << node;
  }
}

TEST(NodeKeys, InvalidNamesAreRefusedBeforeAnythingIsWritten) {
  for (const char* node :
       {"", "/", "robot 1/phri", "/robot1//phri", "/robot1/", "1robot", "**", "/a-b", "/robot*"}) {
    EXPECT_FALSE(NodeNameProblem(node).empty()) << node;
    EXPECT_THROW(ConfigToYaml(PaperPreset(), "", node), std::invalid_argument) << node;
    EXPECT_THROW(ParseConfigYaml("x: 1", "mem.yaml", node), std::invalid_argument) << node;
  }
  EXPECT_EQ(NodeNameProblem("**"), "a key that starts with * must start with / (/**)");
}

}  // namespace
}  // namespace phri
