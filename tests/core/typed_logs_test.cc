// The typed views identification reads (io/typed_logs.h) and the steps every format shares
// (io/assemble_dataset.h), the latter through a reader that is not a file format.
#include "phri/io/typed_logs.h"

#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "phri/io/assemble_dataset.h"
#include "phri/io/log_reader.h"

namespace phri {
namespace {

Dataset RobotDataset(size_t rows) {
  Dataset d;
  d.source = "run.csv";
  for (size_t k = 0; k < rows; ++k) {
    d.t.push_back(0.1 * static_cast<double>(k));
    d.signals["u_ref"].push_back(0.1);
    d.signals["omega_ref"].push_back(0.2);
    d.signals["u"].push_back(0.05 * static_cast<double>(k));
    d.signals["omega"].push_back(0.01);
  }
  return d;
}

TEST(RobotLog, TakesNamedSignalsAndDropsThePaddedCommand) {
  Dataset d = RobotDataset(5);
  d.num_commands = 4;
  ASSERT_TRUE(d.IsValid());
  const RobotLog log = RobotLogFromDataset(d);
  EXPECT_EQ(log.source, "run.csv");
  EXPECT_EQ(log.t, d.t);
  EXPECT_EQ(log.u, d.signals.at("u"));
  EXPECT_EQ(log.omega, d.signals.at("omega"));
  EXPECT_EQ(log.u_ref.size(), 4u);
  EXPECT_EQ(log.omega_ref.size(), 4u);
  EXPECT_EQ(log.size(), 5u);
}

TEST(RobotLog, MissingSignalNamesTheSourceAndTheSignal) {
  Dataset d = RobotDataset(5);
  d.signals.erase("omega");
  try {
    RobotLogFromDataset(d);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "run.csv: no signal 'omega' in the dataset (robot identification needs u_ref, "
              "omega_ref, u, omega)");
  }
}

Dataset InteractionDataset(size_t rows) {
  Dataset d = RobotDataset(rows);
  d.source = "walk.csv";
  for (const char* name : {"x", "y", "psi", "bar_angle", "f_push", "f_pull"}) {
    d.signals[name].assign(rows, 0.0);
  }
  d.signals["f_push"].assign(rows, 12.0);
  d.signals["f_pull"].assign(rows, 2.0);
  return d;
}

TEST(InteractionLog, ForceIsTheNamedColumnElseFHumanElseFhElsePushMinusPull) {
  Dataset d = InteractionDataset(20);
  InteractionLog log = InteractionLogFromDataset(d);
  EXPECT_EQ(log.force, std::vector<double>(20, 10.0));  // f_H = f_push − f_pull
  EXPECT_TRUE(log.u_vifh.empty());
  d.signals["f_h"].assign(20, 7.0);
  EXPECT_EQ(InteractionLogFromDataset(d).force, std::vector<double>(20, 7.0));
  d.signals["f_human"].assign(20, 8.0);
  EXPECT_EQ(InteractionLogFromDataset(d).force, std::vector<double>(20, 8.0));
  EXPECT_EQ(InteractionLogFromDataset(d, "f_push").force, std::vector<double>(20, 12.0));
  d.signals["u_vifh"].assign(20, 0.3);
  d.signals["theta_err"].assign(20, 0.1);
  log = InteractionLogFromDataset(d);
  EXPECT_EQ(log.u_vifh, d.signals.at("u_vifh"));
  EXPECT_EQ(log.admittance_angle, d.signals.at("theta_err"));
  EXPECT_EQ(log.admittance_force, d.signals.at("f_h"));
}

TEST(InteractionLog, MissingSignalAndShortLogAreRefusedNamingTheSource) {
  Dataset d = InteractionDataset(20);
  d.signals.erase("psi");
  try {
    InteractionLogFromDataset(d);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("walk.csv: signal 'psi' missing", 0), 0u) << e.what();
  }
  try {
    InteractionLogFromDataset(InteractionDataset(19));
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "walk.csv: 19 samples; the person fit needs at least 20");
  }
}

TEST(InteractionLog, BadInputIsReportedNotCrashed) {
  Dataset d;
  d.source = "robot_only.csv";
  d.t = {0.0, 0.1};
  d.signals = {{"u", {0.0, 0.0}}, {"omega", {0.0, 0.0}}};
  try {
    InteractionLogFromDataset(d);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("robot_only.csv"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'x'"), std::string::npos) << e.what();
  }
}

// A reader of columns in memory: what AssembleDataset asks of every format.
class MemoryReader final : public LogReader {
 public:
  explicit MemoryReader(RawLog raw) : raw_(std::move(raw)) {}
  std::set<std::string> Signals() const override {
    std::set<std::string> names;
    for (const auto& column : raw_.columns) names.insert(column.name);
    return names;
  }
  std::string MissingSignalsError(const std::vector<std::string>& missing) const override {
    return "memory: missing " + std::to_string(missing.size());
  }
  RawLog Read() override {
    ++reads;
    return raw_;
  }
  std::string Element(const RawColumn& column, size_t k,
                      const std::vector<double>& /*t*/) const override {
    return "memory: " + column.name + "[" + std::to_string(k) + "]";
  }
  std::string TimeNotIncreasing(const RawColumn& /*time*/, size_t k) const override {
    return "memory: t[" + std::to_string(k) + "]";
  }
  int reads = 0;

 private:
  RawLog raw_;
};

RawLog Columns(std::vector<double> u_ref, std::vector<double> u) {
  RawLog raw;
  raw.path = "memory";
  const std::vector<double> omega_ref(u_ref.size(), 0.0);
  raw.columns = {{"u_ref", "a", std::move(u_ref)},
                 {"omega_ref", "b", omega_ref},
                 {"u", "c", u},
                 {"omega", "d", std::vector<double>(u.size(), 0.0)}};
  raw.sample_time = 0.5;
  raw.sample_time_note = "t from 0.5 s";
  return raw;
}

TEST(AssembleDataset, RequiredSignalsAreCheckedBeforeReading) {
  RawLog raw = Columns({0.1, 0.2}, {0.0, 0.1});
  raw.columns.pop_back();
  MemoryReader reader(raw);
  try {
    AssembleDataset(reader, DatasetLoadOptions{});
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "memory: missing 1");
  }
  EXPECT_EQ(reader.reads, 0);
}

TEST(AssembleDataset, PadsShortCommandsMakesTimeAndChecksPlausibility) {
  MemoryReader reader(Columns({0.1, 0.2}, {0.0, 0.1, 0.2}));
  const Dataset d = AssembleDataset(reader, DatasetLoadOptions{});
  EXPECT_EQ(d.t, (std::vector<double>{0.0, 0.5, 1.0}));
  EXPECT_EQ(d.signals.at("u_ref"), (std::vector<double>{0.1, 0.2, 0.2}));
  EXPECT_EQ(d.CommandCount(), 2u);
  ASSERT_EQ(d.notes.size(), 2u);
  EXPECT_EQ(d.notes.back(), "t from 0.5 s");

  MemoryReader fast(Columns({0.1, 0.2}, {0.0, 0.1, 25.0}));
  try {
    AssembleDataset(fast, DatasetLoadOptions{});
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("memory: u[2]: |u| = 25 exceeds 10 m/s", 0), 0u)
        << e.what();
  }

  RawLog backwards = Columns({0.1, 0.2, 0.3}, {0.0, 0.1, 0.2});
  backwards.time = RawColumn{"t", "t", {0.0, 2.0, 1.0}};
  backwards.sample_time.reset();
  MemoryReader back(backwards);
  EXPECT_THROW(
      {
        try {
          AssembleDataset(back, DatasetLoadOptions{});
        } catch (const std::runtime_error& e) {
          EXPECT_EQ(std::string(e.what()), "memory: t[2]");
          throw;
        }
      },
      std::runtime_error);
}

}  // namespace
}  // namespace phri
