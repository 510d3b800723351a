// The one number grammar (phri/config/number_grammar.h) over every kind of file phri reads: the
// same written scalar is the same number, or refused, in a controller configuration, a scenario,
// an operator profile and a tuning spec. (A controller file adds ROS 2's own rule on top: a
// double parameter must be written as a double, so `6` is refused there and read elsewhere.)
#include "phri/config/number_grammar.h"

#include <gtest/gtest.h>

#include <cmath>
#include <exception>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include "phri/config/config_io.h"
#include "phri/sim/operator_profile.h"
#include "phri/sim/scenario.h"
#include "phri/sim/yaml_reader.h"
#include "phri/tuning/tuning_spec.h"

namespace phri {
namespace {

// Whether `parse` reads its text without an error.
template <class F>
bool Reads(F&& parse) {
  try {
    parse();
  } catch (const std::exception&) {
    return false;
  }
  return true;
}

struct Form {
  const char* written;
  std::optional<double> value;  // the number every file reads; nullopt: refused everywhere
  bool is_integer = false;      // written as an integer (a controller file's double refuses it)
};

void PrintTo(const Form& form, std::ostream* os) { *os << form.written; }

// One value, 6, written in every form: the files read it as 6 or refuse it.
const Form kForms[] = {
    {"6", 6.0, true},
    {"+6", 6.0, true},
    {"0x6", 6.0, true},
    {"6.0", 6.0},
    {"+6.0", 6.0},
    {"6.", 6.0},
    {".6e1", 6.0},
    {"6e0", 6.0},
    {"6E0", 6.0},
    {"600e-2", 6.0},
    {"06.0", 6.0},
    {"0x1.8p2", 6.0},
    {"06", std::nullopt},
    {"0o6", std::nullopt},
    {"6_0", std::nullopt},
    {"6,0", std::nullopt},
    {"'6.0'", std::nullopt},
    {"\"6.0\"", std::nullopt},
    {"!!float 6.0", std::nullopt},
    {"six", std::nullopt},
    {"6 m", std::nullopt},
    {"inf", std::nullopt},
    {".inf", std::nullopt},
    {"-.inf", std::nullopt},
    {"nan", std::nullopt},
    {".nan", std::nullopt},
    {"1e999", std::nullopt},
    {"yes", std::nullopt},
    {"99999999999999999999", std::nullopt},
};

// Odd texts of other values (inside every field's bounds), read the same way by every reader.
// "  1": the blanks after the key are not the scalar's, so it is the text 1.
const Form kOddForms[] = {
    {"1e0", 1.0},
    {"0.002e3", 2.0},
    {".5", 0.5},
    {"1.", 1.0},
    {"0x10", 16.0, true},
    {"+1", 1.0, true},
    {"  1", 1.0, true},
    {"1_000", std::nullopt},
    {"1 000", std::nullopt},
    {"0b10", std::nullopt},
    {"1e", std::nullopt},
    {"e3", std::nullopt},
    {"--1", std::nullopt},
    {"0x", std::nullopt},
    {"inf", std::nullopt},
    {"+inf", std::nullopt},
    {"Infinity", std::nullopt},
    {".NaN", std::nullopt},
    {".nan", std::nullopt},
    {"~", std::nullopt},
    {"null", std::nullopt},
    {"true", std::nullopt},
    {"010", std::nullopt},
};

class NumberGrammar : public ::testing::TestWithParam<Form> {};

TEST_P(NumberGrammar, TheFunctionDecides) {
  const Form& f = GetParam();
  const std::string text = f.written;
  const bool plain = text[0] != '\'' && text[0] != '"' && text[0] != '!' && text[0] != ' ';
  if (!plain) return;  // quoted, tagged or after blanks: the readers see the form, not the function
  const std::optional<double> n = ParseNumber(text);
  if (f.value) {
    ASSERT_TRUE(n.has_value()) << text;
    EXPECT_EQ(*n, *f.value);
    EXPECT_EQ(ParseInteger(text).has_value(), f.is_integer);
  } else {
    EXPECT_TRUE(!n || !std::isfinite(*n)) << text << " → " << *n;
  }
}

TEST_P(NumberGrammar, ControllerConfiguration) {
  const Form& f = GetParam();
  ControllerConfig config = PaperPreset();
  const std::string text = std::string("phri_controller:\n  ros__parameters:\n    robot:\n") +
                           "      phi3: " + f.written + "\n";
  if (f.value && !f.is_integer) {
    ASSERT_NO_THROW(ApplyConfigOverlayYaml(config, text, "c.yaml")) << text;
    EXPECT_EQ(config.robot.phi[2], *f.value);
  } else {
    EXPECT_THROW(ApplyConfigOverlayYaml(config, text, "c.yaml"), ConfigError) << text;
  }
}

TEST_P(NumberGrammar, OperatorProfile) {
  const Form& f = GetParam();
  const std::string text = std::string("name: p\npush_strength: ") + f.written + "\n";
  if (f.value) {
    OperatorProfile p;
    ASSERT_NO_THROW(p = ParseOperatorProfileYaml(text, "p.yaml")) << text;
    EXPECT_EQ(p.push_strength, *f.value);
  } else {
    EXPECT_THROW(ParseOperatorProfileYaml(text, "p.yaml"), ScenarioLoadError) << text;
  }
}

TEST_P(NumberGrammar, Scenario) {
  const Form& f = GetParam();
  const std::string text = std::string("name: s\nduration: ") + f.written +
                           "\nstart: {x: 0, y: 0}\nroute: [[1.0, 0.0]]\n";
  if (f.value) {
    Scenario s;
    ASSERT_NO_THROW(s = ParseScenarioYaml(text, "s.yaml")) << text;
    EXPECT_EQ(s.duration, *f.value);
  } else {
    EXPECT_THROW(ParseScenarioYaml(text, "s.yaml"), ScenarioLoadError) << text;
  }
}

TEST_P(NumberGrammar, TuningSpec) {
  const Form& f = GetParam();
  tuning::TuningSpec spec = tuning::DefaultTuningSpec();
  const std::string kappa = std::string("cost: {kappa: ") + f.written + "}\n";
  const std::string runs = std::string("validation: {runs: ") + f.written + "}\n";
  if (f.value) {
    ASSERT_NO_THROW(tuning::ApplyTuningSpecYaml(&spec, kappa, "t.yaml")) << kappa;
    EXPECT_EQ(spec.cost.aggregation.kappa, *f.value);
  } else {
    EXPECT_THROW(tuning::ApplyTuningSpecYaml(&spec, kappa, "t.yaml"), tuning::SpecError) << kappa;
  }
  // An integer field takes the integer forms only.
  if (f.value && f.is_integer) {
    ASSERT_NO_THROW(tuning::ApplyTuningSpecYaml(&spec, runs, "t.yaml")) << runs;
    EXPECT_EQ(spec.validation.runs, static_cast<int>(*f.value));
  } else {
    EXPECT_THROW(tuning::ApplyTuningSpecYaml(&spec, runs, "t.yaml"), tuning::SpecError) << runs;
  }
}

INSTANTIATE_TEST_SUITE_P(EveryFileKind, NumberGrammar, ::testing::ValuesIn(kForms));
INSTANTIATE_TEST_SUITE_P(OddForms, NumberGrammar, ::testing::ValuesIn(kOddForms));

// Beyond the value: whether a form is a number is decided once, so the four readers accept and
// refuse exactly the same texts (also where a reader takes integers only).
TEST(NumberGrammarAgreement, EveryReaderAcceptsTheSameTexts) {
  std::vector<Form> forms(std::begin(kForms), std::end(kForms));
  forms.insert(forms.end(), std::begin(kOddForms), std::end(kOddForms));
  for (const Form& f : forms) {
    SCOPED_TRACE(f.written);
    const std::string w = f.written;
    ControllerConfig config = PaperPreset();
    const bool config_ok = Reads([&] {
      ApplyConfigOverlayYaml(
          config, "phri_controller:\n  ros__parameters:\n    robot:\n      phi3: " + w + "\n",
          "c.yaml");
    });
    const bool profile_ok = Reads(
        [&] { ParseOperatorProfileYaml("name: p\npush_strength: " + w + "\n", "p.yaml"); });
    const bool scenario_ok = Reads([&] {
      ParseScenarioYaml(
          "name: s\nduration: " + w + "\nstart: {x: 0, y: 0}\nroute: [[1.0, 0.0]]\n", "s.yaml");
    });
    tuning::TuningSpec spec = tuning::DefaultTuningSpec();
    const bool spec_ok =
        Reads([&] { tuning::ApplyTuningSpecYaml(&spec, "cost: {kappa: " + w + "}\n", "t.yaml"); });
    const bool spec_int_ok = Reads(
        [&] { tuning::ApplyTuningSpecYaml(&spec, "validation: {runs: " + w + "}\n", "t.yaml"); });
    EXPECT_EQ(profile_ok, f.value.has_value());
    EXPECT_EQ(scenario_ok, profile_ok);
    EXPECT_EQ(spec_ok, profile_ok);
    // The integer-only readers: a tuning spec's int field, a controller file's double field
    // (ROS 2 types `6` as an integer and refuses it for a double parameter).
    EXPECT_EQ(spec_int_ok, profile_ok && f.is_integer);
    EXPECT_EQ(config_ok, profile_ok && !f.is_integer);
  }
}

// A misspelt key gets the same suggestion in every file kind.
template <class F>
std::string ErrorOf(F&& parse) {
  try {
    parse();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(UnknownKeys, EveryReaderSuggestsTheNearMiss) {
  ControllerConfig config = PaperPreset();
  EXPECT_NE(ErrorOf([&] {
              ApplyConfigOverlayYaml(config,
                                     "phri_controller:\n  ros__parameters:\n    human:\n"
                                     "      dampin: 1.0\n",
                                     "c.yaml");
            }).find("(did you mean human.damping?)"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] {
              ParseOperatorProfileYaml("name: p\npatiense: 3\n", "p.yaml");
            }).find("(did you mean patience?)"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] {
              ParseScenarioYaml("name: s\nduraton: 6\nstart: {x: 0, y: 0}\n", "s.yaml");
            }).find("(did you mean duration?)"),
            std::string::npos);
  tuning::TuningSpec spec = tuning::DefaultTuningSpec();
  EXPECT_NE(ErrorOf([&] {
              tuning::ApplyTuningSpecYaml(&spec, "bank: {sed: 3}\n", "t.yaml");
            }).find("(did you mean seed?)"),
            std::string::npos);
}

}  // namespace
}  // namespace phri
