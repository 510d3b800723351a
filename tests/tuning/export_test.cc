// Tests of the tuning spec files, the Pareto front and the export (ROS 2 parameter file +
// manifest, round trip into the runtime controller).
#include "phri/tuning/export.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "common/temp_files.h"
#include "phri/config/config_io.h"
#include "phri/control/controller.h"
#include "phri/tuning/hash.h"
#include "phri/tuning/pareto.h"
#include "phri/tuning/tuner.h"
#include "phri/tuning/tuning_spec.h"
#include "tuning/synthetic_evaluator.h"

namespace phri::tuning {
namespace {

std::string SpecError(const std::string& yaml) {
  TuningSpec spec = DefaultTuningSpec();
  try {
    ApplyTuningSpecYaml(&spec, yaml, "spec.yaml");
  } catch (const tuning::SpecError& e) {
    return e.what();
  }
  return "";
}

TEST(TuningSpec, DefaultsAreValidAndFilesLayer) {
  TuningSpec spec = DefaultTuningSpec();
  std::string error;
  EXPECT_TRUE(spec.IsValid(&error)) << error;
  ApplyTuningSpecYaml(&spec, R"(
name: test
variables:
  human.mass: {lower: 0.03, upper: 0.3}
  obstacle.k_psi: free
  kinematic.k_omega: {fixed: true, value: 0.7}
cost:
  comfort_share: 0.8
  weights: {jerk: 0.25}
  aggregation: mean_plus_kappa_std
  kappa: 2
constraints: {max_speed: 0.5}
bank: {scenarios: [a, b], operators: [elderly], operator_samples: 3, seed: 9}
optimizer:
  seed: 4
  stages:
    - {algorithm: GN_CRS2_LM, max_evaluations: 30}
    - {algorithm: LN_SBPLX, max_evaluations: 10}
pareto: {comfort_shares: [0.2, 0.9], evaluations: 5}
)",
                      "over.yaml");
  EXPECT_EQ(spec.name, "test");
  const DecisionSpace space(spec.variables, PaperPreset());
  EXPECT_EQ(space.num_free(), 10);  // k_omega fixed, k_psi freed
  for (const DecisionVariable& v : spec.variables) {
    if (v.key == "human.mass") {
      EXPECT_EQ(v.lower, 0.03);
      EXPECT_EQ(v.upper, 0.3);
    }
    if (v.key == "kinematic.k_omega") {
      EXPECT_TRUE(v.fixed);
      EXPECT_EQ(*v.value, 0.7);
    }
    if (v.key == "obstacle.k_psi") {
      EXPECT_FALSE(v.fixed);
    }
  }
  EXPECT_EQ(spec.cost.weights.comfort_share, 0.8);
  EXPECT_EQ(spec.cost.weights.term[static_cast<int>(Term::kJerk)], 0.25);
  EXPECT_EQ(spec.cost.weights.term[static_cast<int>(Term::kIseU)], 1.0);
  EXPECT_EQ(spec.cost.aggregation.mode, Aggregation::kMeanPlusKappaStd);
  EXPECT_EQ(spec.cost.constraints.max_speed, 0.5);
  EXPECT_EQ(spec.cost.constraints.min_clearance_m, 0.03);  // default kept
  EXPECT_EQ(spec.bank.scenarios.size(), 2u);
  EXPECT_EQ(spec.bank.seed, 9u);
  EXPECT_EQ(spec.seed, 4u);
  ASSERT_EQ(spec.AllStages().size(), 4u);
  EXPECT_EQ(*spec.AllStages()[3].comfort_share, 0.9);
  spec.SetTotalBudget(100);  // 2 Pareto shares × 10, then 80 split 30:10
  EXPECT_EQ(spec.pareto.evaluations, 10);
  EXPECT_EQ(spec.stages[0].max_evaluations, 60);
  EXPECT_EQ(spec.stages[1].max_evaluations, 20);
  int total = 0;
  for (const StageOptions& s : spec.AllStages()) total += s.max_evaluations;
  EXPECT_EQ(total, 100);
  spec.SetTotalBudget(3);
  total = 0;
  for (const StageOptions& s : spec.AllStages()) {
    EXPECT_GE(s.max_evaluations, 1);
    total += s.max_evaluations;
  }
  EXPECT_EQ(total, 4);  // every stage needs ≥ 1
  // The spec's JSON is valid JSON with the variables.
  const auto j = nlohmann::json::parse(TuningSpecToJson(spec));
  EXPECT_EQ(j["variables"].size(), spec.variables.size());
}

TEST(TuningSpec, ErrorsNameFileLineAndKey) {
  EXPECT_NE(SpecError("cost: {comfort_shar: 0.5}").find("spec.yaml:1: cost.comfort_shar"),
            std::string::npos);
  EXPECT_NE(SpecError("\nvariables:\n  human.mas: free\n").find("spec.yaml:3"), std::string::npos);
  EXPECT_NE(SpecError("cost:\n  weights: {comfort: 1}\n").find("a term name"), std::string::npos);
  EXPECT_NE(SpecError("variables: {human.mass: {lower: 0, upper: 1}}").find("0 < lower"),
            std::string::npos);
  EXPECT_NE(SpecError("optimizer: {stages: [{algorithm: LD_MMA}]}").find("LD_MMA"),
            std::string::npos);
  EXPECT_NE(SpecError("constraints: {no_collision: yes}").find("true or false"), std::string::npos);
  EXPECT_NE(SpecError("bank: {operator_samples: 0}").find("operator_samples"), std::string::npos);
  EXPECT_NE(SpecError("cost: [1").find("not valid YAML"), std::string::npos);
}

TEST(TuningSpec, ShippedFilesLoad) {
  const std::filesystem::path dir = std::filesystem::path(PHRI_SOURCE_DIR) / "share" / "tuning";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "share/tuning not present";
  int n = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    if (entry.path().extension() != ".yaml") continue;
    TuningSpec spec = DefaultTuningSpec();
    EXPECT_NO_THROW(ApplyTuningSpecFile(&spec, entry.path().string())) << entry.path();
    ++n;
  }
  EXPECT_GE(n, 5);  // default + four profiles
}

TEST(Pareto, FrontHasOnlyFeasibleNonDominatedPoints) {
  std::vector<EvaluationRecord> h(6);
  const double c[] = {1.0, 0.8, 0.9, 0.5, 0.4, 0.7};
  const double e[] = {1.0, 1.1, 0.9, 1.5, 0.1, 1.2};
  for (int i = 0; i < 6; ++i) {
    h[i].id = i;
    h[i].cost.ok = true;
    h[i].cost.feasible = i != 4;  // the best-looking point is infeasible
    h[i].cost.comfort = c[i];
    h[i].cost.error = e[i];
    h[i].x = {0.0};
  }
  const std::vector<int> front = ParetoFront(h);
  EXPECT_EQ(front, (std::vector<int>{3, 5, 1, 2}));
  const DecisionSpace space({{"human.mass", 0.05, 0.5, false, std::nullopt}}, PaperPreset());
  const std::string csv = ParetoCsv(h, space, 2);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "id,stage,comfort,error,total,feasible,on_front,chosen,human.mass");
  EXPECT_NE(csv.find("\n2,0,0.9,0.9,0,1,1,1,0.5\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\n4,0,0.4,0.1,0,0,0,0,0.5\n"), std::string::npos) << csv;
}

TEST(Export, RoundTripIntoTheRuntimeControllerWithAValidManifest) {
  const test::ScopedTempDir temp("tuning_export_test");
  const std::string dir = temp.path().string();
  // A robot file (identified φ) and its sidecar report.
  ControllerConfig robot = PaperPreset();
  robot.robot.phi = {0.30, 0.25, -0.01, 0.99, 0.002, 1.05};
  const std::string robot_file = dir + "/robot.yaml";
  SaveConfigFile(robot_file, robot);
  {
    std::ofstream report(dir + "/robot.report.json");
    report << R"({"phi": [0.3,0.25,-0.01,0.99,0.002,1.05],
      "phi_std": [0.01,0.01,0.001,0.01,null,0.02],
      "correlation": [[1,0,0,0.5,null,0],[0,1,0,0,null,0],[0,0,1,0,null,0],
                      [0.5,0,0,1,null,0],[null,null,null,null,null,null],[0,0,0,0,null,1]],
      "fit_percent": {"u": 93.5, "omega": 88.25},
      "validation_fit_percent": {"u": 91.0, "omega": null}})";
  }
  const IdentificationInfo id = ReadIdentification(robot_file);
  EXPECT_EQ(id.report_file, dir + "/robot.report.json");
  EXPECT_EQ(*id.fit_percent_u, 93.5);
  EXPECT_EQ(*id.fit_percent_omega, 88.25);
  EXPECT_FALSE(id.validation_fit_percent_omega.has_value());
  ASSERT_TRUE(id.covariance.has_value());
  EXPECT_NEAR((*id.covariance)(0, 3), 0.5 * 0.01 * 0.01, 1e-15);
  EXPECT_EQ((*id.covariance)(4, 4), 0.0);
  EXPECT_EQ(id.robot_sha256, Sha256Hex(test::ReadFileBytes(robot_file)));

  TuningSpec spec = DefaultTuningSpec();
  spec.variables = test::SyntheticVariables();
  spec.stages[0].max_evaluations = 20;
  spec.stages[1].max_evaluations = 10;
  ControllerConfig baseline = robot;  // the robot with the paper's gains
  auto bank = std::make_shared<BankEvaluator>(test::SyntheticRuns(3), test::SyntheticFactory(), 2);
  const TuningProblem problem(DecisionSpace(spec.variables, baseline), robot, baseline, bank,
                              spec.cost);
  TunerOptions options;
  options.stages = spec.AllStages();
  const TuningSummary summary = Tune(problem, options);
  ASSERT_TRUE(summary.usable());

  ExportInput in;
  in.profile = "elderly";
  in.spec = &spec;
  in.problem = &problem;
  in.summary = &summary;
  in.identification = id;
  in.held_out = CompareOnBank(*bank, baseline, summary.best_config, spec.cost);
  in.held_out_labels = {"synthetic"};
  const std::string out = dir + "/controller.yaml";
  const std::string manifest = dir + "/manifest.json";
  std::filesystem::remove(out);
  ExportTuningResult(in, out, manifest);

  // The runtime loads the exported file, and it holds the tuned values.
  const ControllerConfig loaded = LoadConfigFile(out);
  EXPECT_TRUE(test::SameConfig(loaded, summary.best_config));
  EXPECT_NO_THROW(Controller controller(loaded));
  EXPECT_EQ(loaded.robot.phi, robot.robot.phi);
  const std::string text = test::ReadFileBytes(out);
  EXPECT_EQ(text.find("phri_controller:\n  ros__parameters:"), text.find("phri_controller:"));
  EXPECT_NE(text.find("# Tuned by phri tune"), std::string::npos);

  const std::string m = test::ReadFileBytes(manifest);
  EXPECT_TRUE(ValidateManifestJson(m).empty());
  const auto j = nlohmann::json::parse(m);
  EXPECT_EQ(j["schema"], kManifestSchema);
  EXPECT_EQ(j["controller_sha256"], Sha256Hex(text));
  EXPECT_EQ(j["identification"]["fit_percent"]["u"], 93.5);
  EXPECT_EQ(j["identification"]["robot_sha256"], id.robot_sha256);
  EXPECT_EQ(j["cost"]["terms"].size(), static_cast<std::size_t>(kNumTerms));
  EXPECT_EQ(j["cost"]["baseline"]["comfort"], 1.0);
  EXPECT_LT(j["cost"]["tuned"]["total"].get<double>(), 1.0);
  EXPECT_EQ(j["variables"].size(), 3u);
  EXPECT_EQ(j["bank"].size(), 3u);
  EXPECT_EQ(j["chosen_id"], summary.best_id);
  EXPECT_FALSE(j["held_out"].is_null());
  EXPECT_FALSE(j["git_commit"].get<std::string>().empty());

  // Another point of the history can be exported instead; an infeasible or failed one cannot.
  in.chosen_id = 0;
  EXPECT_NO_THROW(ExportTuningResult(in, dir + "/other.yaml", dir + "/other.json"));
  EXPECT_EQ(nlohmann::json::parse(test::ReadFileBytes(dir + "/other.json"))["chosen_id"], 0);
  in.chosen_id = 100000;
  EXPECT_THROW(ExportTuningResult(in, dir + "/x.yaml", dir + "/x.json"), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(dir + "/x.yaml"));

  // A broken manifest is reported.
  EXPECT_FALSE(ValidateManifestJson("{\"schema\": \"phri.tuning.manifest/1\"}").empty());
}

// docs/tuning-spec.md is generated; this fails when it differs from the declarations.
// Regenerate with: phri config docs --tuning-spec -o docs/tuning-spec.md
TEST(TuningSpecDocs, CommittedDocsMatchTheGeneratedText) {
  const std::filesystem::path doc = std::filesystem::path(PHRI_SOURCE_DIR) / "docs/tuning-spec.md";
  ASSERT_TRUE(std::filesystem::exists(doc)) << doc;
  std::ifstream in(doc, std::ios::binary);
  const std::string committed{std::istreambuf_iterator<char>(in), {}};
  EXPECT_TRUE(committed == TuningSpecDocsMarkdown())
      << "docs/tuning-spec.md is out of date: run `phri config docs --tuning-spec -o "
         "docs/tuning-spec.md`";
  // Every key the reader accepts has its row: a key outside the page is refused as unknown.
  for (const char* key : {"name",
                          "description",
                          "variables",
                          "only_listed_variables",
                          "comfort_share",
                          "weights",
                          "aggregation",
                          "kappa",
                          "no_collision",
                          "max_monitor_excess",
                          "operator_samples",
                          "generated_runs",
                          "runs",
                          "phi_samples",
                          "covariance_scale",
                          "checkpoint_every",
                          "stages",
                          "differential_weight",
                          "starts",
                          "comfort_shares",
                          "evaluations"}) {
    EXPECT_NE(committed.find(std::string("| `") + key + "` |"), std::string::npos) << key;
  }
}

}  // namespace
}  // namespace phri::tuning
