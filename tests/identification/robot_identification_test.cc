// Robot identification: recovery from synthetic logs with known answers,
// delay estimation, rank deficiency, fixed parameters and bounds, and the real Wall3 log.
#include "phri/identification/robot_identification.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/test_data.h"
#include "phri/config/config_io.h"
#include "phri/identification/equation_error.h"
#include "phri/io/dataset_loader.h"
#include "phri/io/typed_logs.h"
#include "phri/synthetic/robot_log_generator.h"

namespace phri::identification {
namespace {

RobotExperiment Synthetic(ExcitationType type, std::uint64_t seed, double noise_u,
                          double noise_omega, double delay = 0.0, double duration = 60.0,
                          RobotParams phi = RobotParams::Pioneer3AT()) {
  RobotLogOptions options;
  options.excitation.type = type;
  options.excitation.rate_hz = 10.0;
  options.excitation.duration_s = duration;
  options.excitation.u_mean = 0.35;  // 0 … 0.7 m/s, the P3AT's range
  options.excitation.u_amplitude = 0.35;
  options.phi = phi;
  options.delay_s = delay;
  options.noise_u = noise_u;
  options.noise_omega = noise_omega;
  options.seed = seed;
  return ExperimentFromLog(RobotLogFromDataset(GenerateRobotLog(options)));
}

double RelativeError(double estimate, double truth) {
  return std::abs(estimate - truth) / std::abs(truth);
}

TEST(RobotIdentificationTest, NoiseFreeRecoversAllSixParameters) {
  const RobotParams truth = RobotParams::Pioneer3AT();
  const std::vector<RobotExperiment> data = {Synthetic(ExcitationType::kSteps, 1, 0.0, 0.0)};
  RobotIdentificationOptions options;
  options.fallback = RobotParams{{1.0, 1.0, 0.0, 1.0, 0.0, 1.0}};  // not the answer
  const RobotIdentificationSummary s = IdentifyRobot(data, options);
  ASSERT_TRUE(s.success) << s.FullReport();
  for (int i = 0; i < 6; ++i) {
    EXPECT_LT(RelativeError(s.phi.phi[i], truth.phi[i]), 0.005)
        << RobotParams::kNames[i] << " = " << s.phi.phi[i];
  }
  EXPECT_GT(s.estimation.fit_percent.u, 99.9);
  EXPECT_GT(s.estimation.fit_percent.omega, 99.9);
  // The equation-error start is biased at 10 Hz (model-notes.md); the output error is not.
  EXPECT_GT(s.estimation.fit_percent.u, s.equation_error_fit.fit_percent.u);
  std::cout << s.FullReport();
}

// A host stops a fit from outside (the Python module on Ctrl-C): the hook runs after every
// solver iteration, and once the flag is set the identification throws instead of returning a
// result; left unset, the same options give the normal result.
TEST(RobotIdentificationTest, AStopRequestEndsTheFitAtTheNextIteration) {
  const std::vector<RobotExperiment> data = {
      Synthetic(ExcitationType::kSteps, 5, 0.005, 0.01, 0.0, 30.0)};
  RobotIdentificationOptions options;
  options.fallback = RobotParams{{1.0, 1.0, 0.0, 1.0, 0.0, 1.0}};
  std::atomic<bool> stop{false};
  int iterations_seen = 0;
  options.interruption.stop_requested = &stop;
  options.interruption.on_iteration = [&] {
    if (++iterations_seen == 3) stop = true;
  };
  EXPECT_THROW(IdentifyRobot(data, options), FitInterrupted);
  EXPECT_EQ(iterations_seen, 3);  // no iteration after the stop
  stop = false;
  iterations_seen = -1000;  // never reaches 3 again
  const RobotIdentificationSummary s = IdentifyRobot(data, options);
  EXPECT_TRUE(s.success) << s.FullReport();
  EXPECT_GT(iterations_seen, -1000 + 3);
}

TEST(RobotIdentificationTest, NoisyTenHertzLogRecoversMainParameters) {
  const RobotParams truth = RobotParams::Pioneer3AT();
  const std::vector<RobotExperiment> data = {Synthetic(ExcitationType::kSteps, 7, 0.005, 0.01)};
  const std::vector<RobotExperiment> validation = {
      Synthetic(ExcitationType::kChirp, 8, 0.005, 0.01, 0.0, 40.0)};
  RobotIdentificationOptions options;
  const RobotIdentificationSummary s = IdentifyRobot(data, options, validation);
  ASSERT_TRUE(s.success) << s.FullReport();
  for (int i : {0, 1, 3, 5}) {
    EXPECT_LT(RelativeError(s.phi.phi[i], truth.phi[i]), 0.02)
        << RobotParams::kNames[i] << " = " << s.phi.phi[i];
    // The 95 % interval is honest: the truth is inside 3σ.
    EXPECT_LT(std::abs(s.phi.phi[i] - truth.phi[i]), 3.0 * s.uncertainty.stddev[i])
        << RobotParams::kNames[i];
  }
  ASSERT_TRUE(s.validation.has_value());
  EXPECT_GT(s.validation->fit_percent.u, 95.0);
  EXPECT_GT(s.validation->fit_percent.omega, 95.0);
  // Weights from the residuals match the noise that was added.
  EXPECT_NEAR(s.output_sigma[0], 0.005, 0.001);
  EXPECT_NEAR(s.output_sigma[1], 0.01, 0.002);
  EXPECT_TRUE(s.uncertainty.available);
  EXPECT_TRUE(s.uncertainty.not_identifiable.empty());
  EXPECT_NEAR(s.uncertainty.correlation(0, 0), 1.0, 1e-12);
  std::cout << s.FullReport();
}

TEST(RobotIdentificationTest, KnownDelayIsRecovered) {
  const RobotParams truth = RobotParams::Pioneer3AT();
  const std::vector<RobotExperiment> data = {
      Synthetic(ExcitationType::kSteps, 3, 0.005, 0.01, 0.2, 40.0)};
  RobotIdentificationOptions options;
  options.estimate_delay = true;
  const RobotIdentificationSummary s = IdentifyRobot(data, options);
  ASSERT_TRUE(s.success) << s.FullReport();
  EXPECT_TRUE(s.delay_estimated);
  EXPECT_NEAR(s.delay_s, 0.2, 0.02);  // a fifth of a sample
  for (int i : {0, 1, 3, 5}) {
    EXPECT_LT(RelativeError(s.phi.phi[i], truth.phi[i]), 0.03) << RobotParams::kNames[i];
  }
  std::cout << s.BriefReport() << "\n";
}

// Determinism: the same data and options give bit-identical estimates,
// uncertainty and statistics, also from a fresh process state (new simulators) and with the
// delay search; identification runs on one thread, so there is no thread count to vary.
TEST(RobotIdentificationTest, SameInputsGiveBitIdenticalResults) {
  const std::vector<RobotExperiment> data = {
      Synthetic(ExcitationType::kMultisine, 5, 0.005, 0.01, 0.1, 20.0)};
  RobotIdentificationOptions options;
  options.estimate_delay = true;
  const RobotIdentificationSummary a = IdentifyRobot(data, options);
  const RobotIdentificationSummary b = IdentifyRobot(data, options);
  ASSERT_TRUE(a.success) << a.FullReport();
  EXPECT_EQ(a.phi.phi, b.phi.phi);
  EXPECT_EQ(a.delay_s, b.delay_s);
  EXPECT_EQ(a.uncertainty.stddev, b.uncertainty.stddev);
  EXPECT_EQ(a.uncertainty.covariance, b.uncertainty.covariance);
  EXPECT_EQ(a.estimation.fit_percent.u, b.estimation.fit_percent.u);
  EXPECT_EQ(a.estimation.fit_percent.omega, b.estimation.fit_percent.omega);
  EXPECT_EQ(a.num_iterations, b.num_iterations);
  ASSERT_EQ(a.delay_scan.size(), b.delay_scan.size());
  for (size_t i = 0; i < a.delay_scan.size(); ++i) {
    EXPECT_EQ(a.delay_scan[i].cost, b.delay_scan[i].cost) << i;
  }
}

TEST(RobotIdentificationTest, OmegaNeverExcitedIsReportedNotIdentifiable) {
  RobotLogOptions gen;
  gen.excitation.omega_mean = 0.0;
  gen.excitation.omega_amplitude = 0.0;
  gen.excitation.duration_s = 30.0;
  gen.noise_u = 0.005;
  const std::vector<RobotExperiment> data = {
      ExperimentFromLog(RobotLogFromDataset(GenerateRobotLog(gen)))};
  const RobotIdentificationSummary s = IdentifyRobot(data, RobotIdentificationOptions{});
  ASSERT_TRUE(s.success) << s.FullReport();
  const auto& ni = s.uncertainty.not_identifiable;
  for (const char* name : {"phi2", "phi3", "phi5", "phi6"}) {
    EXPECT_NE(std::find(ni.begin(), ni.end(), name), ni.end()) << name;
  }
  EXPECT_EQ(std::find(ni.begin(), ni.end(), "phi1"), ni.end());
  EXPECT_TRUE(std::isnan(s.uncertainty.stddev[1]));
  EXPECT_TRUE(std::isfinite(s.uncertainty.stddev[0]));
  EXPECT_TRUE(std::isinf(s.uncertainty.condition_number));
  EXPECT_LT(RelativeError(s.phi.phi[0], 0.4072), 0.02);
  EXPECT_LT(RelativeError(s.phi.phi[3], 0.9979), 0.02);
  // The report says so and the JSON holds nulls, not NaN.
  EXPECT_NE(s.FullReport().find("NOT IDENTIFIABLE"), std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(s.ToJson());
  EXPECT_TRUE(j["phi_std"][1].is_null());
  EXPECT_TRUE(j["fit_percent"]["omega"].is_null());  // ω is constant: fit % undefined
}

TEST(RobotIdentificationTest, FixedParametersStayFixedAndBoundsHold) {
  const std::vector<RobotExperiment> data = {
      Synthetic(ExcitationType::kSteps, 5, 0.005, 0.01, 0.0, 30.0)};
  RobotIdentificationOptions options;
  std::string error;
  ASSERT_TRUE(RobotIdentificationOptions::ParseFixed("phi3, phi5", &options.fixed, &error));
  options.initial_params = RobotParams{{0.3, 0.3, 0.01, 1.0, 0.02, 1.0}};
  options.lower_bounds[0] = 0.45;  // above the truth 0.4072: the fit must stop at the bound
  const RobotIdentificationSummary s = IdentifyRobot(data, options);
  ASSERT_TRUE(s.success) << s.FullReport();
  EXPECT_EQ(s.phi.phi[2], 0.01);
  EXPECT_EQ(s.phi.phi[4], 0.02);
  EXPECT_GE(s.phi.phi[0], 0.45);
  EXPECT_NEAR(s.phi.phi[0], 0.45, 1e-9);
  EXPECT_TRUE(s.uncertainty.at_bound[0]);
  EXPECT_TRUE(std::isnan(s.uncertainty.stddev[2]));
  EXPECT_FALSE(RobotIdentificationOptions::ParseFixed("phi7", &options.fixed, &error));
  EXPECT_NE(error.find("phi7"), std::string::npos);
}

// The default bounds are the model's range of φ, the one a controller configuration accepts:
// a log that pulls φ beyond it (commands 500 times what moved the robot) gives a φ at the bound
// that the export takes, never one it refuses.
TEST(RobotIdentificationTest, IdentifiedPhiIsAlwaysOneTheExportAccepts) {
  const RobotIdentificationOptions defaults;
  ControllerConfig bounds;
  VisitConfigFields(bounds, [&](const char* key, auto&, const auto&, auto min, auto max,
                                const char*, const char*) {
    for (int i = 0; i < RobotParams::kSize; ++i) {
      if (std::string(key) != "robot." + std::string(RobotParams::kNames[i])) continue;
      EXPECT_EQ(defaults.lower_bounds[i], static_cast<double>(min)) << key;
      EXPECT_EQ(defaults.upper_bounds[i], static_cast<double>(max)) << key;
    }
  });
  RobotExperiment data = Synthetic(ExcitationType::kSteps, 5, 0.005, 0.01, 0.0, 30.0);
  for (double& c : data.u_ref) c *= 500.0;
  for (double& c : data.omega_ref) c *= 500.0;
  const std::vector<RobotExperiment> experiments = {data};
  const RobotIdentificationSummary s = IdentifyRobot(experiments, defaults);
  EXPECT_TRUE(s.phi.IsValid()) << s.FullReport();
  EXPECT_TRUE(std::any_of(s.uncertainty.at_bound.begin(), s.uncertainty.at_bound.end(), [](bool b) {
    return b;
  })) << s.FullReport();
  ControllerConfig config = PaperPreset();
  config.robot = s.phi;
  EXPECT_TRUE(FindConfigProblems(config).empty()) << s.FullReport();
  EXPECT_NO_THROW(ConfigFileText("robot.yaml", config));
}

TEST(RobotIdentificationTest, SeveralExperimentsWithEstimatedInitialStates) {
  const RobotParams truth = RobotParams::Pioneer3AT();
  RobotLogOptions gen;
  gen.excitation.duration_s = 20.0;
  gen.noise_u = 0.005;
  gen.noise_omega = 0.01;
  std::vector<RobotExperiment> data;
  for (int i = 0; i < 2; ++i) {
    gen.seed = 20 + i;
    gen.initial_velocity = Vector2(0.2 * i, -0.3 * i);  // not at rest
    gen.excitation.type = i == 0 ? ExcitationType::kSteps : ExcitationType::kChirp;
    data.push_back(ExperimentFromLog(RobotLogFromDataset(GenerateRobotLog(gen))));
  }
  RobotIdentificationOptions options;
  options.initial_state = InitialStateMode::kEstimated;
  const RobotIdentificationSummary s = IdentifyRobot(data, options);
  ASSERT_TRUE(s.success) << s.FullReport();
  ASSERT_EQ(s.experiments.size(), 2u);
  EXPECT_NEAR(s.experiments[1].initial_velocity[0], 0.2, 0.01);
  EXPECT_NEAR(s.experiments[1].initial_velocity[1], -0.3, 0.02);
  for (int i : {0, 1, 3, 5}) {
    EXPECT_LT(RelativeError(s.phi.phi[i], truth.phi[i]), 0.03) << RobotParams::kNames[i];
  }
}

// The real Wall3 log (datasets/wall3 of the data folder, tests/common/data_dir.h): phri's
// output-error fit reproduces the measured velocities at least as well as the recording author's
// parameters and the plain least-squares parameters quoted in the dataset's README, all simulated
// by phri on the same data.
TEST(RobotIdentificationTest, Wall3BeatsPublishedParameters) {
  PHRI_DATA_FILE_OR_SKIP(wall3, test::kWall3Log);
  const std::string path = wall3.string();
  DatasetLoadOptions load;
  load.mapping = DatasetLoadOptions::ParseMap(std::string(test::kWall3Map));
  const std::vector<RobotExperiment> data = {
      ExperimentFromLog(RobotLogFromDataset(LoadDataset(path, load)))};
  ASSERT_EQ(data[0].size(), 502u);
  RobotIdentificationOptions options;
  options.baselines = {{"author", RobotParams{{0.2048, 0.1495, 0.00056, 0.9991, 0.4137, 0.9704}}},
                       {"readme_ls", RobotParams{{0.189, 0.160, -0.0003, 1.033, 0.406, 1.089}}}};
  const RobotIdentificationSummary s = IdentifyRobot(data, options);
  ASSERT_TRUE(s.success) << s.FullReport();
  std::cout << s.FullReport();
  for (const auto& b : s.baselines) {
    ASSERT_TRUE(b.statistics.ok) << b.name;
    EXPECT_GE(s.estimation.fit_percent.u, b.statistics.fit_percent.u) << b.name;
    EXPECT_GE(s.estimation.fit_percent.omega, b.statistics.fit_percent.omega) << b.name;
  }
  EXPECT_GE(s.estimation.fit_percent.u, s.equation_error_fit.fit_percent.u);
  EXPECT_GE(s.estimation.fit_percent.omega, s.equation_error_fit.fit_percent.omega);
  const nlohmann::json j = nlohmann::json::parse(s.ToJson());
  for (const char* key : {"phi", "phi_std", "ci95", "correlation", "fit_percent",
                          "validation_fit_percent", "delay_s", "termination", "baselines"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_TRUE(j["baselines"].contains("equation_error"));
}

// The default integrator (Dormand–Prince) and CVODES (Adams, fixed point) reach the same optimum
// on Wall3: the same fit % to two decimals and φ within a small fraction of its σ.
TEST(RobotIdentificationTest, Wall3IntegratorsAgree) {
  PHRI_DATA_FILE_OR_SKIP(wall3, test::kWall3Log);
  DatasetLoadOptions load;
  load.mapping = DatasetLoadOptions::ParseMap("u_ref=uref_c,omega_ref=wref_c,u=u,omega=w,ts=ts");
  const std::vector<RobotExperiment> data = {
      ExperimentFromLog(RobotLogFromDataset(LoadDataset(wall3.string(), load)))};
  RobotIdentificationOptions cvodes;
  cvodes.integrator = RobotSimulationOptions::Integrator::kCvodes;
  ASSERT_EQ(RobotIdentificationOptions{}.integrator,
            RobotSimulationOptions::Integrator::kDormandPrince);
  const RobotIdentificationSummary a = IdentifyRobot(data, RobotIdentificationOptions{});
  const RobotIdentificationSummary b = IdentifyRobot(data, cvodes);
  ASSERT_TRUE(a.success && b.success) << a.message << b.message;
  EXPECT_EQ(std::round(100 * a.estimation.fit_percent.u),
            std::round(100 * b.estimation.fit_percent.u));
  EXPECT_EQ(std::round(100 * a.estimation.fit_percent.omega),
            std::round(100 * b.estimation.fit_percent.omega));
  for (int i = 0; i < RobotParams::kSize; ++i) {
    ASSERT_TRUE(std::isfinite(b.uncertainty.stddev[i])) << i;
    EXPECT_LT(std::abs(a.phi.phi[i] - b.phi.phi[i]), 0.01 * b.uncertainty.stddev[i])
        << "phi" << i + 1 << ": " << a.phi.phi[i] << " vs " << b.phi.phi[i];
    EXPECT_NEAR(a.uncertainty.stddev[i], b.uncertainty.stddev[i], 1e-3 * b.uncertainty.stddev[i])
        << i;
  }
}

TEST(RobotIdentificationTest, BadInputIsRefusedWithAMessage) {
  RobotExperiment e;
  e.name = "empty";
  const std::vector<RobotExperiment> data = {e};
  const RobotIdentificationSummary s = IdentifyRobot(data, RobotIdentificationOptions{});
  EXPECT_FALSE(s.success);
  EXPECT_EQ(s.termination, "INVALID_INPUT");
  EXPECT_NE(s.message.find("empty"), std::string::npos);
  RobotIdentificationOptions bad;
  bad.lower_bounds[1] = 0.0;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("phi2"), std::string::npos);
}

}  // namespace
}  // namespace phri::identification

namespace phri::identification {
namespace {

// The robot bags (../shared/datasets/rosbag2/robot): the same recording as the CSV beside
// them, written as MCAP and SQLite by third-party libraries. Identification on a bag gives the
// CSV's phi when the bag holds every sample (header stamps align /odom with /cmd_vel); with
// /odom at half the rate (robot_humble_mcap), the interpolated rows move phi by a few 1e-3.
TEST(RobotIdentificationTest, BagsGiveTheCsvPhi) {
  PHRI_DATA_FILE_OR_SKIP(csv_file, "datasets/rosbag2/robot/robot.csv");
  const std::filesystem::path dir = csv_file.parent_path();
  const std::vector<RobotExperiment> csv_data = {
      ExperimentFromLog(RobotLogFromDataset(LoadDataset((dir / "robot.csv").string())))};
  const RobotIdentificationSummary csv = IdentifyRobot(csv_data, {});
  ASSERT_TRUE(csv.success) << csv.message;
  for (const char* name :
       {"robot_mcap", "robot_sqlite3", "robot_humble_sqlite3", "robot_humble_mcap"}) {
    const std::vector<RobotExperiment> bag_data = {
        ExperimentFromLog(RobotLogFromDataset(LoadDataset((dir / name).string())))};
    const RobotIdentificationSummary bag = IdentifyRobot(bag_data, {});
    ASSERT_TRUE(bag.success) << name << ": " << bag.message;
    const double tolerance = std::string(name) == "robot_humble_mcap" ? 0.015 : 1e-9;
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(bag.phi.phi[i], csv.phi.phi[i], tolerance) << name << " phi" << i + 1;
    }
  }
}

}  // namespace
}  // namespace phri::identification
