// ControllerConfig: validation, the paper preset, YAML/JSON round trips, strict loading, overlays,
// atomic saving, and docs/config.md kept in step with the declaration.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "common/temp_files.h"
#include "phri/config/config_io.h"
#include "phri/config/controller_config.h"
#include "phri/config/presets.h"
#include "phri/model/abg_filter.h"
#include "phri/util/number_format.h"

namespace phri {

// Failures print the configuration as its YAML text.
void PrintTo(const ControllerConfig& config, std::ostream* os) {
  *os << "\n" << ConfigToYaml(config);
}

namespace {

using TempDir = test::ScopedTempDir;

namespace fs = std::filesystem;

const fs::path kBadDir = fs::path(PHRI_SOURCE_DIR) / "tests" / "data" / "bad" / "config";

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// A valid configuration in which every field differs from its default, with values whose
// shortest decimal form needs many digits (a round trip needs full precision).
ControllerConfig EveryFieldChanged() {
  ControllerConfig c;
  VisitConfigFields(c, [](const char*, auto& field, const auto& def, auto min, auto max,
                          const char*, const char*) {
    using Field = std::decay_t<decltype(field)>;
    auto move = [](double d, double lo, double hi) {
      return d < hi ? d + (hi - d) / 3.0 : d - (d - lo) / 3.0;
    };
    if constexpr (std::is_same_v<Field, bool>) {
      field = !def;
    } else if constexpr (std::is_same_v<Field, int>) {
      field = static_cast<int>(move(def, min, max));
    } else if constexpr (std::is_same_v<Field, double>) {
      field = move(def, min, max);
    } else {
      for (std::size_t i = 0; i < field.size(); ++i) field[i] = move(def[i], min, max);
    }
  });
  // Keep the filters inside their stability region: γ at 30 % of its upper limit.
  for (AbgGains* g : {&c.filters.force, &c.filters.bar_angle}) {
    g->gamma = 0.3 * g->alpha * g->beta / (2.0 - g->alpha);
  }
  return c;
}

std::vector<std::string> DoubleKeys() {
  std::vector<std::string> keys;
  const ControllerConfig c;
  VisitConfigFields(c, [&](const char* key, const auto& field, const auto&, auto, auto, const char*,
                           const char*) {
    if constexpr (std::is_same_v<std::decay_t<decltype(field)>, double>) keys.push_back(key);
  });
  return keys;
}

// ---------------------------------------------------------------------------------------------

TEST(ControllerConfig, DefaultsAndPaperPresetAreValidAndEqual) {
  std::string errors;
  EXPECT_TRUE(ValidateConfig(ControllerConfig{}, &errors)) << errors;
  EXPECT_TRUE(ValidateConfig(PaperPreset(), &errors)) << errors;
  EXPECT_EQ(PaperPreset(), ControllerConfig{});
  EXPECT_EQ(PresetByName("paper"), PaperPreset());
}

TEST(ControllerConfig, PaperPresetHoldsTheValuesOfSection5) {
  const ControllerConfig p = PaperPreset();
  EXPECT_EQ(p.robot.phi, (std::array<double, 6>{0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865}));
  EXPECT_EQ(p.human.mass, 0.1);
  EXPECT_EQ(p.human.damping, 1.0);
  EXPECT_EQ(p.human.force_scale, 100.0);  // the force sensor range
  EXPECT_EQ(p.kinematic.k_rho, 0.5);
  EXPECT_EQ(p.kinematic.q_rho, 0.4);
  EXPECT_EQ(p.kinematic.k_omega, 0.6);
  EXPECT_EQ(p.kinematic.q_omega, 1.5);
  EXPECT_EQ(p.dynamic.q_d, (std::array<double, 2>{0.8, 0.8}));
  EXPECT_EQ(p.dynamic.k_d, (std::array<double, 2>{2.8, 1.8}));
  EXPECT_EQ(p.obstacle.m_m, 0.01);
  EXPECT_EQ(p.obstacle.d_m, 0.1);
  EXPECT_EQ(p.obstacle.k_m, 1.0);
  EXPECT_EQ(p.limits.max_linear_speed, 0.7);
  EXPECT_NEAR(p.limits.max_angular_speed, 140.0 * M_PI / 180.0, 1e-4);
}

TEST(ControllerConfig, UnknownPresetListsTheKnownNames) {
  try {
    PresetByName("papr");
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(Contains(e.what(), "papr")) << e.what();
    EXPECT_TRUE(Contains(e.what(), "paper")) << e.what();
  }
}

TEST(ControllerConfig, OutOfBoundsMessageNamesKeyValueBoundAndUnit) {
  ControllerConfig c;
  c.human.damping = -1.5;
  std::string errors;
  EXPECT_FALSE(ValidateConfig(c, &errors));
  EXPECT_EQ(errors, "human.damping = -1.5 is out of bounds [0.01, 100] (1)");

  c = ControllerConfig{};
  c.human.mass = std::nan("");
  c.dynamic.k_d[1] = 60.0;
  c.laser.num_beams = 1;
  const auto problems = FindConfigProblems(c);
  ASSERT_EQ(problems.size(), 3u);
  EXPECT_EQ(problems[0].key, "human.mass");
  EXPECT_TRUE(Contains(problems[0].message, "not a finite number")) << problems[0].message;
  EXPECT_EQ(problems[1].key, "dynamic.k_d");
  EXPECT_EQ(problems[1].message, "dynamic.k_d[1] = 60 is out of bounds [0.001, 50] (1/s)");
  EXPECT_EQ(problems[2].message, "laser.num_beams = 1 is out of bounds [2, 4096]");
}

TEST(ControllerConfig, CrossFieldRules) {
  struct Case {
    const char* name;
    void (*change)(ControllerConfig&);
    const char* key;
  };
  const Case cases[] = {
      {"min_range",
       [](ControllerConfig& c) {
         c.laser.min_range = 0.5, c.laser.max_range = 0.5, c.obstacle.d_l = 0.3;
       },
       "laser.min_range"},
      {"d_l", [](ControllerConfig& c) { c.obstacle.d_l = 5.0, c.laser.max_range = 4.0; },
       "obstacle.d_l"},
      {"stale", [](ControllerConfig& c) { c.sample_time = 0.3; }, "sample_time"},
      {"speed", [](ControllerConfig& c) { c.limits.max_linear_speed = 2.5; },
       "limits.max_linear_speed"},
      {"rate", [](ControllerConfig& c) { c.limits.max_angular_speed = 7.0; },
       "limits.max_angular_speed"},
      {"alpha", [](ControllerConfig& c) { c.filters.bar_angle.beta = 0.0; }, "filters.bar_angle"},
      {"gamma", [](ControllerConfig& c) { c.filters.force.gamma = 0.06; }, "filters.force"},
      {"gamma0", [](ControllerConfig& c) { c.filters.force.gamma = 0.0; }, "filters.force"},
  };
  for (const Case& test : cases) {
    ControllerConfig c;
    test.change(c);
    const auto problems = FindConfigProblems(c);
    ASSERT_EQ(problems.size(), 1u) << test.name;
    EXPECT_TRUE(Contains(problems[0].message, test.key))
        << test.name << ": " << problems[0].message;
  }
  // A rule is not reported again when one of its fields is already out of bounds.
  ControllerConfig c;
  c.laser.min_range = 50.0;  // bound [0, 1], and above max_range
  EXPECT_EQ(FindConfigProblems(c).size(), 1u);
}

// The stability rule must match the actual filter (abg_filter.h): an impulse decays inside the
// region and grows outside. Gains sampled over the declared bounds; outcomes too slow to classify
// (spectral radius within ~0.3 % of 1) are skipped.
TEST(ControllerConfig, AbgStabilityRuleMatchesTheFilter) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> alpha(1e-3, 1.0), beta(0.0, 2.0), gamma(0.0, 0.3);
  int stable = 0, unstable = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    ControllerConfig c;
    c.filters.force = {alpha(rng), beta(rng), gamma(rng)};
    AbgFilter filter(c.filters.force, c.sample_time);
    filter.Update(0.0);
    filter.Update(1.0);
    double size = 1.0;
    for (int k = 0; k < 3000 && size < 1e6; ++k) {
      filter.Update(0.0);
      size = std::abs(filter.position()) + std::abs(filter.rate() * c.sample_time) +
             std::abs(filter.acceleration() * c.sample_time * c.sample_time);
    }
    if (size > 1e-4 && size < 1e4) continue;  // too close to the boundary to tell
    const bool rule_says_stable = FindConfigProblems(c).empty();
    EXPECT_EQ(rule_says_stable, size <= 1e-4)
        << "alpha " << c.filters.force.alpha << " beta " << c.filters.force.beta << " gamma "
        << c.filters.force.gamma << " size " << size;
    (size <= 1e-4 ? stable : unstable)++;
  }
  EXPECT_GT(stable, 300);
  EXPECT_GT(unstable, 300);
}

// ---------------------------------------------------------------------------------------------

TEST(NumberFormat, ForPeopleAsPrintfWithTheCallersTextWhenNotFinite) {
  EXPECT_EQ(FormatFixed(2.5, 3), "2.500");
  EXPECT_EQ(FormatFixed(0.7812, 2), "0.78");
  EXPECT_EQ(FormatFixed(-1e300, 0).size(), 302u);
  EXPECT_EQ(FormatFixed(NAN, 2), "nan");
  EXPECT_EQ(FormatFixed(-INFINITY, 2), "-inf");
  EXPECT_EQ(FormatFixed(NAN, 2, "n/a"), "n/a");
  EXPECT_EQ(FormatFixed(INFINITY, 2, "n/a"), "inf");
  EXPECT_EQ(FormatFixed(-INFINITY, 2, "-", "-"), "-");
  EXPECT_EQ(FormatSignificant(INFINITY, 4, "–", "–"), "–");
  EXPECT_EQ(FormatSignificant(NAN, 4, "n/a"), "n/a");
  EXPECT_EQ(FormatSignificant(-INFINITY, 4, "n/a"), "-inf");
  char buffer[64];
  for (double v : {0.0, 1.0, 123456.789, 1e-7, 2.5e21, -0.000123456}) {
    for (int digits : {1, 3, 6}) {
      std::snprintf(buffer, sizeof buffer, "%.*g", digits, v);
      EXPECT_EQ(FormatSignificant(v, digits), buffer);
      std::snprintf(buffer, sizeof buffer, "%.*f", digits, v);
      EXPECT_EQ(FormatFixed(v, digits), buffer);
    }
  }
}

TEST(NumberFormat, DoublesAlwaysHaveADecimalPointAndRoundTrip) {
  EXPECT_EQ(FormatDoubleWithPoint(1.0), "1.0");
  EXPECT_EQ(FormatDoubleWithPoint(100.0), "100.0");
  EXPECT_EQ(FormatDoubleWithPoint(0.1), "0.1");
  EXPECT_EQ(FormatDoubleWithPoint(-0.0004), "-0.0004");
  EXPECT_EQ(FormatDoubleWithPoint(1e-5), "1.0e-05");
  EXPECT_EQ(FormatDoubleWithPoint(1e20), "1.0e+20");
  EXPECT_EQ(FormatDoubleWithPoint(0.0), "0.0");
  EXPECT_EQ(FormatDoubleWithPoint(INFINITY), ".inf");
  EXPECT_EQ(FormatShortest(100.0), "100");
  EXPECT_EQ(FormatSignificant(2275.2319066906066, 4), "2275");
  EXPECT_EQ(FormatSignificant(0.7812648577235584, 4), "0.7813");
  EXPECT_EQ(FormatSignificant(1.0, 4), "1");
  EXPECT_EQ(FormatSignificant(1.05e-5, 3), "1.05e-05");
  std::mt19937_64 rng(3);
  for (int i = 0; i < 20000; ++i) {
    const std::uint64_t bits = rng();
    double value;
    std::memcpy(&value, &bits, sizeof(value));
    if (!std::isfinite(value)) continue;
    const std::string text = FormatDoubleWithPoint(value);
    ASSERT_TRUE(Contains(text, ".")) << text;
    EXPECT_EQ(std::strtod(text.c_str(), nullptr), value) << text;
  }
}

TEST(ConfigIo, YamlAndJsonRoundTripExactly) {
  for (const ControllerConfig& config : {PaperPreset(), EveryFieldChanged()}) {
    std::string errors;
    ASSERT_TRUE(ValidateConfig(config, &errors)) << errors;
    EXPECT_EQ(ParseConfigYaml(ConfigToYaml(config, "a header\n\nsecond line"), "mem.yaml"), config);
    EXPECT_EQ(ParseConfigJson(ConfigToJson(config), "mem.json"), config);
  }
  // Every field of EveryFieldChanged really differs from the default.
  const ControllerConfig changed = EveryFieldChanged();
  const ControllerConfig defaults;
  int same = 0;
  VisitConfigFields(changed, [&](const char* key, const auto& field, const auto& def, auto, auto,
                                 const char*, const char*) {
    if constexpr (std::is_same_v<std::decay_t<decltype(field)>, std::array<double, 2>>) {
      if (field[0] == def[0] || field[1] == def[1]) ++same, ADD_FAILURE() << key;
    } else {
      if (field == def) ++same, ADD_FAILURE() << key;
    }
  });
  EXPECT_EQ(same, 0);
}

TEST(ConfigIo, SaveThenLoadEveryExtension) {
  TempDir dir("save");
  const ControllerConfig config = EveryFieldChanged();
  for (const char* name : {"c.yaml", "c.yml", "c.json", "C.JSON", "no_extension"}) {
    const fs::path path = dir.path() / name;
    SaveConfigFile(path.string(), config, "written by config_test");
    EXPECT_EQ(LoadConfigFile(path.string()), config) << name;
  }
  EXPECT_TRUE(test::ReadFileBytes(dir.path() / "c.json").front() == '{');
  EXPECT_TRUE(Contains(test::ReadFileBytes(dir.path() / "c.yaml"), "# written by config_test\n"));
  EXPECT_EQ(dir.Entries().size(), 5u);  // no temporaries left
}

TEST(ConfigIo, TextHasTheRos2Layout) {
  const std::string yaml = ConfigToYaml(PaperPreset());
  EXPECT_EQ(yaml.rfind("phri_controller:\n  ros__parameters:\n    sample_time: 0.1\n", 0), 0u)
      << yaml;
  EXPECT_TRUE(Contains(yaml, "\n    human:\n      mass: 0.1\n      damping: 1.0\n"));
  EXPECT_TRUE(Contains(yaml, "\n      k_d: [2.8, 1.8]\n"));
  EXPECT_TRUE(Contains(yaml, "\n      enabled: true\n"));
  EXPECT_TRUE(Contains(yaml, "\n      num_beams: 181\n"));
  EXPECT_TRUE(Contains(yaml, "\n    filters:\n      force:\n        alpha: 0.5\n"));
  const std::string json = ConfigToJson(PaperPreset());
  EXPECT_TRUE(Contains(json, "\"damping\": 1.0")) << json;
  EXPECT_TRUE(Contains(json, "\"force_scale\": 100.0")) << json;
  EXPECT_TRUE(Contains(json, "\"k_d\": [\n")) << json;
}

// Every double of a file is written with a decimal point, even integral values.
TEST(ConfigIo, EveryDoubleIsWrittenWithADecimalPoint) {
  ControllerConfig c = PaperPreset();
  c.obstacle.sigma_deg = 45.0;
  c.obstacle.f_n_max = 10000.0;
  c.dynamic.k_d = {3.0, 2.0};
  const std::vector<std::string> doubles = DoubleKeys();
  std::istringstream lines(ConfigToYaml(c));
  int checked = 0;
  std::vector<std::string> path;
  for (std::string line; std::getline(lines, line);) {
    const auto indent = line.find_first_not_of(' ');
    const auto colon = line.find(':');
    if (indent < 4 || colon == std::string::npos) continue;
    const std::size_t depth = (indent - 4) / 2;
    path.resize(depth);
    const std::string name = line.substr(indent, colon - indent);
    const std::string value = colon + 2 <= line.size() ? line.substr(colon + 2) : "";
    if (value.empty()) {
      path.push_back(name);
      continue;
    }
    std::string key;
    for (const std::string& p : path) key += p + ".";
    key += name;
    const bool is_double = std::find(doubles.begin(), doubles.end(), key) != doubles.end();
    if (is_double || value.front() == '[') {
      EXPECT_TRUE(Contains(value, ".")) << line;
      ++checked;
    }
    if (value.front() == '[') {
      EXPECT_TRUE(Contains(value.substr(value.find(',')), ".")) << line;
    }
  }
  EXPECT_EQ(checked, static_cast<int>(doubles.size()) + 2);  // + q_d, k_d
  EXPECT_TRUE(Contains(ConfigToYaml(c), "f_n_max: 10000.0\n"));
  EXPECT_TRUE(Contains(ConfigToYaml(c), "k_d: [3.0, 2.0]\n"));
  EXPECT_TRUE(Contains(ConfigToJson(c), "\"f_n_max\": 10000.0"));
}

TEST(ConfigIo, FlatDottedKeysAreAccepted) {
  ControllerConfig base = PaperPreset();
  ApplyConfigOverlayYaml(base,
                         "phri_controller:\n  ros__parameters:\n    human.mass: 0.2\n"
                         "    filters.force.alpha: 0.4\n",
                         "flat.yaml");
  EXPECT_EQ(base.human.mass, 0.2);
  EXPECT_EQ(base.filters.force.alpha, 0.4);
}

// One bad file per kind of problem, applied as an overlay over the paper preset.
struct BadCase {
  const char* file;
  std::vector<std::string> expected;  // substrings of the message (besides the file name)
  std::size_t problems;               // number of lines reported
};

std::vector<BadCase> BadCases() {
  return {
      {"unknown_key.yaml", {":5: unknown key human.masss", "did you mean human.mass?"}, 1},
      {"unknown_key.json", {"unknown key human.masss"}, 1},
      {"wrong_type_string.yaml", {":5: human.damping: expected a double", "the string \"1.0\""}, 1},
      {"int_for_double.yaml",
       {":5: human.damping: expected a double written with a decimal point, e.g. 1.0",
        "the integer 1"},
       1},
      {"int_for_double.json", {"human.damping: expected a double written with a decimal point"}, 1},
      {"out_of_bounds.yaml", {":5: human.damping = -1.5 is out of bounds [0.01, 100] (1)"}, 1},
      {"out_of_bounds.json", {"human.damping = -1.5 is out of bounds [0.01, 100] (1)"}, 1},
      {"map_for_scalar.yaml", {"human.mass: expected a double", "found a map"}, 1},
      {"group_as_scalar.yaml", {"human: expected a group", "mass, damping, force_scale"}, 1},
      {"bool_not_true_false.yaml",
       {":5: dynamic.enabled: a bool field written yes: ROS 2 reads this as the bool true, YAML "
        "1.2 readers as the string \"yes\"; write true"},
       1},
      {"double_for_int.yaml", {"laser.num_beams: expected an integer", "181.0"}, 1},
      {"wrong_array_length.yaml",
       {"dynamic.k_d: expected a sequence of 2 doubles", "a sequence of 3 elements"},
       1},
      {"array_element_type.yaml", {"dynamic.q_d[1]: expected a double", "the integer 1"}, 1},
      {"missing_node.yaml",
       {"missing_node.yaml: no node key applies to the node /phri_controller (ROS 2 would give "
        "it none of these values); the file holds controller (line 2), /robot1/phri_controller "
        "(line 6)"},
       1},
      {"two_keys_same_parameter.yaml",
       {":9: human.mass is set under both /** (line 2) and phri_controller (line 6), which both "
        "apply to the node: ROS 2 takes one of them in no fixed order"},
       1},
      {"extra_key_under_node.yaml",
       {":8: phri_controller/parameters/human/mass: expected a map holding ros__parameters, "
        "found the double 0.1 (ROS 2's parameter parser rejects a value that is not under "
        "ros__parameters)"},
       1},
      {"missing_ros_parameters.yaml",
       {":4: phri_controller/human/mass: expected a map holding ros__parameters",
        "no node key with ros__parameters"},
       2},
      {"duplicate_key.yaml", {":6: duplicate key human.mass"}, 1},
      {"duplicate_key.json", {"duplicate key phri_controller.ros__parameters.human.mass"}, 1},
      {"cross_field_stale.yaml",
       {":4: sample_time = 0.5 must be below sensors.stale_timeout = 0.3 (s)"},
       1},
      {"cross_field_laser.yaml",
       {":5: laser.min_range = 0.6 must be below laser.max_range = 0.5 (m)"},
       1},
      {"unstable_filter.yaml",
       {"filters.force", "stability region", "gamma < alpha beta / (2 - alpha)"},
       1},
      {"not_yaml.yaml", {"not valid YAML", "end of sequence flow not found"}, 1},
      {"not_json.json", {"not valid JSON", "line 1, column 64"}, 1},
      {"not_a_map.yaml", {"expected a map with the node phri_controller", "a sequence"}, 1},
      {"two_documents.yaml", {"2 YAML documents"}, 1},
      {"empty.yaml", {"the file is empty"}, 1},
      {"binary_garbage.yaml", {"not a text file (NUL byte at offset 17)"}, 1},
      // Complete controller files with one bad value (also used by tests/cli/bad_input_test).
      {"num_beams_negative.yaml", {":40: laser.num_beams = -181 is out of bounds [2, 4096]"}, 1},
      {"num_beams_overflow.yaml",
       {":40: laser.num_beams: an int field written 99999999999999999999: ROS 2 reads this as "
        "the double 1.0e+20 (an integer beyond the 64-bit range is not an integer to it)"},
       1},
      {"inf_value.yaml", {":29: obstacle.d_l = inf is not a finite number"}, 1},
      {"nan_value.yaml", {":4: sample_time = nan is not a finite number"}, 1},
      {"human_mass_negative.yaml", {":13: human.mass = -0.1 is out of bounds [0.001, 10]"}, 1},
      {"gain_negative.yaml", {":17: kinematic.k_rho = -0.5 is out of bounds"}, 1},
      {"huge_value.yaml", {":25: dynamic.k_d[0] = 1e+300 is out of bounds [0.001, 50]"}, 1},
      {"max_speed_above_sensor.yaml",
       {":51: limits.max_linear_speed = 3 must be below sensors.max_speed_reading = 2"},
       1},
      {"omega_limit_deg_per_s.yaml",
       {":52: limits.max_angular_speed = 140 is out of bounds [0.01, 20] (rad/s)"},
       1},
      {"truncated.json", {"not valid JSON", "line 20, column 11"}, 1},
      {"truncated.yaml", {":39: laser: expected a group", "\"num_b\""}, 1},
      // Forms ROS 2's parameter parser reads otherwise than they seem to say, or rejects.
      {"leading_zero_int.yaml",
       {":5: laser.num_beams: an int field written 0181: ROS 2 reads this as the double 181.0 "
        "(a leading 0 starts an octal integer, and this is not one); write 181"},
       1},
      {"octal_int.yaml",
       {":5: laser.num_beams: an int field written 010: ROS 2 reads a leading 0 as octal, the "
        "integer 8; write 10, or 8 if octal was meant"},
       1},
      {"tagged_value.yaml",
       {":5: human.mass: a double field written !!float 1: ROS 2 ignores the tag and reads the "
        "integer 1; remove the tag"},
       1},
      {"anchor.yaml", {":5: YAML anchors (&name) are not accepted"}, 1},
      {"empty_map.yaml", {":4: human: an empty map: ROS 2's parameter parser rejects the file"}, 1},
      {"non_utf8_comment.yaml",
       {":1: byte 0xE9 is not valid UTF-8: ROS 2's parameter parser rejects the whole file"},
       1},
      {"tilde_value.yaml",
       {":5: human.mass: expected a double written with a decimal point, e.g. 1.0, found the "
        "string \"~\""},
       1},
  };
}

TEST(ConfigIo, EachBadFileIsRejectedWithFileKeyAndReason) {
  std::vector<std::string> covered;
  for (const BadCase& bad : BadCases()) {
    covered.push_back(bad.file);
    const std::string path = (kBadDir / bad.file).string();
    ControllerConfig base = PaperPreset();
    try {
      ApplyConfigOverlay(base, path);
      ADD_FAILURE() << bad.file << " was accepted";
    } catch (const ConfigError& e) {
      const std::string message = e.what();
      EXPECT_EQ(e.problems().size(), bad.problems) << message;
      for (const std::string& line : e.problems()) {
        EXPECT_EQ(line.rfind(path + ":", 0), 0u) << "line does not start with the file: " << line;
      }
      for (const std::string& part : bad.expected) {
        EXPECT_TRUE(Contains(message, part)) << bad.file << ": missing '" << part << "' in\n"
                                             << message;
      }
    }
    EXPECT_EQ(base, PaperPreset()) << bad.file << ": a failed overlay changed the base";
    // A complete load rejects it too, with the same reason among the missing keys.
    try {
      LoadConfigFile(path);
      ADD_FAILURE() << bad.file << " was accepted as a complete file";
    } catch (const ConfigError& e) {
      EXPECT_TRUE(Contains(e.what(), bad.expected.front())) << e.what();
    }
  }
  // Every file in the directory has its case (incomplete.yaml is tested separately).
  for (const auto& entry : fs::directory_iterator(kBadDir)) {
    const std::string name = entry.path().filename().string();
    if (name == "incomplete.yaml") continue;
    EXPECT_NE(std::find(covered.begin(), covered.end(), name), covered.end())
        << name << " has no expectation in BadCases()";
  }
}

TEST(ConfigIo, CompleteFileMustNameEveryKey) {
  const std::string path = (kBadDir / "incomplete.yaml").string();
  try {
    LoadConfigFile(path);
    FAIL() << "incomplete file accepted";
  } catch (const ConfigError& e) {
    std::size_t fields = 0;
    const ControllerConfig paper = PaperPreset();
    VisitConfigFields(paper, [&](const char* key, const auto&, const auto&, auto, auto, const char*,
                                 const char*) {
      ++fields;
      if (std::string(key) == "sample_time") return;
      EXPECT_TRUE(Contains(e.what(), path + ": missing key " + key + " (")) << key;
    });
    EXPECT_EQ(e.problems().size(), fields - 1);
  }
  // As an overlay it is fine.
  ControllerConfig base = PaperPreset();
  ApplyConfigOverlay(base, path);
  EXPECT_EQ(base, PaperPreset());

  // One key removed from a complete file: exactly that key is reported, with type and bound.
  std::string yaml = ConfigToYaml(PaperPreset());
  const auto at = yaml.find("      damping: 1.0\n");
  ASSERT_NE(at, std::string::npos);
  yaml.erase(at, std::string("      damping: 1.0\n").size());
  try {
    ParseConfigYaml(yaml, "gains.yaml");
    FAIL() << "missing key accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "gains.yaml: missing key human.damping (double, bounds [0.01, 100] 1)");
  }
}

TEST(ConfigIo, AllProblemsOfAFileAreReportedAtOnce) {
  std::string yaml = ConfigToYaml(PaperPreset());
  auto replace = [&](const std::string& from, const std::string& to) {
    const auto at = yaml.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    yaml.replace(at, from.size(), to);
  };
  replace("mass: 0.1", "mass: 1");
  replace("damping: 1.0", "damping: -1.5");
  replace("k_rho: 0.5", "k_rhoo: 0.5");
  try {
    ParseConfigYaml(yaml, "gains.yaml");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_EQ(e.problems().size(), 4u) << m;  // int, bound, unknown, missing k_rho
    EXPECT_TRUE(Contains(m, "gains.yaml:12: human.mass: expected a double")) << m;
    EXPECT_TRUE(Contains(m, "gains.yaml:13: human.damping = -1.5 is out of bounds")) << m;
    EXPECT_TRUE(Contains(m, "gains.yaml:16: unknown key kinematic.k_rhoo")) << m;
    EXPECT_TRUE(Contains(m, "gains.yaml: missing key kinematic.k_rho (")) << m;
  }
}

TEST(ConfigIo, OverlayKeepsOtherValuesAndValidatesTheResult) {
  TempDir dir("overlay");
  const fs::path robot = dir.path() / "robot.yaml";
  std::ofstream(robot) << "phri_controller:\n  ros__parameters:\n    robot:\n      phi1: 0.2604\n"
                          "      phi6: 1.0768\n";
  ControllerConfig config = PaperPreset();
  ApplyConfigOverlay(config, robot.string());
  ControllerConfig expected = PaperPreset();
  expected.robot.phi[0] = 0.2604;
  expected.robot.phi[5] = 1.0768;
  EXPECT_EQ(config, expected);

  // A cross-field rule may fail against a value of the base.
  const fs::path slow = dir.path() / "slow.json";
  std::ofstream(slow)
      << R"({"phri_controller": {"ros__parameters": {"sensors": {"stale_timeout": 0.05}}}})";
  config = PaperPreset();
  try {
    ApplyConfigOverlay(config, slow.string());
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_TRUE(Contains(e.what(), "sample_time = 0.1 must be below sensors.stale_timeout = 0.05"))
        << e.what();
  }
  EXPECT_EQ(config, PaperPreset());
}

TEST(ConfigIo, UnreadableFileNamesThePath) {
  try {
    LoadConfigFile("/nonexistent/gains.yaml");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_TRUE(Contains(e.what(), "/nonexistent/gains.yaml: cannot read the file")) << e.what();
  }
}

TEST(ConfigIo, SavingAnInvalidConfigWritesNothing) {
  TempDir dir("invalid");
  ControllerConfig c = PaperPreset();
  c.human.damping = -1.5;
  const fs::path path = dir.path() / "gains.yaml";
  try {
    SaveConfigFile(path.string(), c);
    FAIL() << "saved an invalid config";
  } catch (const ConfigError& e) {
    EXPECT_TRUE(Contains(e.what(), path.string())) << e.what();
    EXPECT_TRUE(Contains(e.what(), "human.damping = -1.5 is out of bounds [0.01, 100]"))
        << e.what();
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_TRUE(dir.Entries().empty());

  // An existing file is left untouched.
  SaveConfigFile(path.string(), PaperPreset());
  const std::string before = test::ReadFileBytes(path);
  EXPECT_THROW(SaveConfigFile(path.string(), c), ConfigError);
  EXPECT_EQ(test::ReadFileBytes(path), before);
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"gains.yaml"});
}

// docs/config.md is generated; this fails when it differs from the declaration.
// Regenerate with: phri config docs -o docs/config.md
TEST(ConfigDocs, CommittedDocsMatchTheGeneratedText) {
  const fs::path doc = fs::path(PHRI_SOURCE_DIR) / "docs" / "config.md";
  ASSERT_TRUE(fs::exists(doc)) << doc;
  EXPECT_TRUE(test::ReadFileBytes(doc) == ConfigDocsMarkdown())
      << "docs/config.md is out of date: run `phri config docs -o docs/config.md`";
}

TEST(ConfigDocs, EveryKeyIsDocumented) {
  const std::string md = ConfigDocsMarkdown();
  const ControllerConfig paper = PaperPreset();
  VisitConfigFields(paper, [&](const char* key, const auto&, const auto&, auto, auto, const char*,
                               const char* desc) {
    EXPECT_TRUE(Contains(md, std::string("| `") + key + "` |")) << key;
    std::string escaped;  // table cells escape '|'
    for (const char* ch = desc; *ch; ++ch)
      escaped += *ch == '|' ? std::string("\\|") : std::string(1, *ch);
    EXPECT_TRUE(Contains(md, escaped)) << key;
  });
  EXPECT_TRUE(Contains(md, "10 kg")) << "SI mass of M_h";
  EXPECT_TRUE(Contains(md, "100 N·s/m")) << "SI damping of D_h";
}

}  // namespace
}  // namespace phri

namespace phri {
namespace {

// Valid UTF-8 with only the characters YAML allows in a comment (what libyaml, and so ROS 2's
// parameter parser, accepts); no carriage return, no YAML line break inside a line.
bool IsCleanYamlText(const std::string& text) {
  for (size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x80) {
      if ((c < 0x20 && c != '\n' && c != '\t') || c == 0x7f) return false;
      ++i;
      continue;
    }
    const size_t n = c >= 0xF0 ? 4 : c >= 0xE0 ? 3 : c >= 0xC2 ? 2 : 0;
    if (n == 0 || i + n > text.size()) return false;
    for (size_t k = 1; k < n; ++k) {
      if ((static_cast<unsigned char>(text[i + k]) & 0xC0) != 0x80) return false;
    }
    if (n == 2 && c == 0xC2 && static_cast<unsigned char>(text[i + 1]) < 0xA0) return false;
    if (text.compare(i, 3, "\xE2\x80\xA8") == 0 || text.compare(i, 3, "\xE2\x80\xA9") == 0 ||
        text.compare(i, 3, "\xEF\xBB\xBF") == 0) {
      return false;
    }
    i += n;
  }
  return true;
}

TEST(ConfigHeaderComment, AnyPathGivesValidUtf8AndOneCommentLine) {
  const std::string header =
      "data: caf\xe9/run.csv\n"                // Latin-1 folder name
      "manifest: a\rb\\c \xc3\xa9t\xc3\xa9\n"  // CR, backslash, valid UTF-8
      "odd: \xc2\x85 \xe2\x80\xa8 \xef\xbb\xbf \x01 \xed\xa0\x80 \xc0\xaf";  // breaks, BOM, ...
  const std::string yaml = ConfigToYaml(PaperPreset(), header);
  EXPECT_TRUE(IsCleanYamlText(yaml));
  EXPECT_NE(yaml.find("# data: caf\\xe9/run.csv\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("# manifest: a\\x0db\\\\c \xc3\xa9t\xc3\xa9\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("\\u{0085} \\u{2028} \\u{FEFF} \\x01 \\xed\\xa0\\x80 \\xc0\\xaf"),
            std::string::npos)
      << yaml;
  // Three header lines, then the node: nothing broke out of a comment.
  EXPECT_EQ(yaml.rfind("# ", yaml.find("phri_controller:")), yaml.find("# odd"));
  const ControllerConfig back = ParseConfigYaml(yaml, "header.yaml");
  EXPECT_EQ(ConfigToYaml(back), ConfigToYaml(PaperPreset()));
}

}  // namespace
}  // namespace phri
