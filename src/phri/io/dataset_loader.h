// Dataset import: CSV with a header, MATLAB .mat through libmatio, ROS 2 bags.
//
// Every command that reads a log goes through LoadDataset, which either returns a Dataset that
// satisfies Dataset::IsValid (SI units checked for plausibility, strictly increasing time,
// required signals present) or throws std::runtime_error with a message that names the file
// and the line (CSV), variable (MAT) or topic (bag) at fault. LoadDataset reads the file with
// its format's reader (csv_reader.h, mat_reader.h, bag/bag_dataset.h), then applies the steps
// every format shares (assemble_dataset.h). Export: csv_writer.h. Typed views for
// identification: typed_logs.h. Formats, alignment and mapping rules: docs/datasets.md.
#pragma once

#include <map>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "phri/io/dataset.h"

namespace phri {

/// Physically implausible magnitudes, the usual sign of a unit mistake (deg/s for rad/s, cm/s
/// for m/s, raw sensor counts). One place, so docs/datasets.md and the messages agree.
struct PlausibilityLimits {
  static constexpr double kMaxLinearSpeed = 10.0;               // |u|, |u_ref| [m/s]
  static constexpr double kMaxAngularSpeed = 20.0;              // |omega|, |omega_ref| [rad/s]
  static constexpr double kMaxForce = 10'000.0;                 // |f_push|, |f_pull|, |f_h| [N]
  static constexpr double kMaxBarAngle = 2 * std::numbers::pi;  // |bar_angle| [rad]
};

/// Which signals a command needs from a log (besides t, which every log has).
enum class LogKind {
  kAny,          // only t
  kRobot,        // u_ref, omega_ref, u, omega
  kInteraction,  // robot + (f_h, or f_push and f_pull) + bar_angle
};

/// The canonical signal names, in the column order WriteDatasetCsv uses.
inline constexpr std::string_view kCanonicalSignals[] = {
    "u_ref", "omega_ref", "u", "omega", "x", "y", "psi", "f_push", "f_pull", "f_h", "bar_angle"};

/// Commands (applied from t_k to t_{k+1}) are u_ref and omega_ref; every other signal is a
/// measurement taken at t_k.
inline bool IsCommandSignal(std::string_view name) {
  return name == "u_ref" || name == "omega_ref";
}

struct DatasetLoadOptions {
  /// Our signal name → where it is in the file. CSV: the header name of a column (a rename).
  /// MAT: a variable holding a vector (1×N or N×1), or "VAR:COL" for column COL (1-based, as
  /// in MATLAB) of a matrix variable. Two special keys: "t" (a time vector) and, MAT only,
  /// "ts" (a scalar sample-time variable, t_k = k·ts from 0). Names not mapped are looked up
  /// under their own name.
  std::map<std::string, std::string> mapping;

  /// Uniform time t_k = k·sample_time [s] from 0, for files without a time column/variable.
  std::optional<double> sample_time;

  /// Name of the time column/variable used when mapping has neither "t" nor "ts".
  std::string time_variable = "t";

  /// Keep only rows with t in [t_begin, t_end] (either bound optional). t is NOT re-based:
  /// the kept rows keep their original timestamps, so a segment lines up with the full log.
  std::optional<double> t_begin;
  std::optional<double> t_end;

  /// Required signals; a missing one is refused naming it and listing what the file has.
  LogKind kind = LogKind::kRobot;

  /// Refuse values beyond PlausibilityLimits (a unit mistake). Off only for synthetic tests.
  bool check_plausibility = true;

  /// Bags (rosbag2): mapping sources are "/topic:field.path" (docs/datasets.md, "ROS 2 bags").
  /// Which time a message has: its header.stamp when its type has a header (else its receive
  /// time), or always the time the recorder received it.
  enum class BagTime { kHeaderStamp, kReceiveTime };
  BagTime bag_time = BagTime::kHeaderStamp;
  /// The topic whose message times are the dataset's rows; empty: the topic of u_ref (else of
  /// the first mapped signal). With sample_time, the rows are a uniform grid instead.
  std::string bag_time_base;
  /// Largest gap [s] between two messages of a measured topic that is interpolated across;
  /// a larger one inside the kept segment is refused. Unset: 3 × the topic's median period.
  std::optional<double> bag_max_gap;

  /// Mapping keys are identifiers, sources non-empty, COL ≥ 1, sample_time > 0, at most one
  /// explicit time source (mapping t, mapping ts, sample_time), t_begin < t_end.
  bool IsValid(std::string* error = nullptr) const;

  /// Parses the CLI syntax "u_ref=uref_c,omega_ref=wref_c,u=DatosConv:3" (spaces around
  /// names allowed). Throws std::invalid_argument naming the offending item.
  static std::map<std::string, std::string> ParseMap(const std::string& spec);
  /// Several --map flags merged; a name mapped twice is an error.
  static std::map<std::string, std::string> ParseMap(const std::vector<std::string>& specs);

  struct Segment {
    std::optional<double> begin;
    std::optional<double> end;
  };
  /// Parses "10:40", "10:" or ":40" (seconds). Throws std::invalid_argument otherwise.
  static Segment ParseSegment(const std::string& spec);
  /// ParseSegment and store into t_begin / t_end.
  void SetSegment(const std::string& spec);
};

/// True when `source` names a bag topic ("/topic" or "/topic:field.path").
inline bool IsTopicSource(std::string_view source) { return !source.empty() && source[0] == '/'; }

/// Loads a CSV, MAT or bag log (chosen by content: a bag directory, or an SQLite or MCAP file,
/// is a ROS 2 bag; a "MATLAB" header or a .mat extension means MAT; anything else must be text
/// CSV). Throws std::invalid_argument for invalid options and std::runtime_error for unreadable
/// or bad data, naming the file and line/variable/topic.
Dataset LoadDataset(const std::string& path, const DatasetLoadOptions& options = {});

}  // namespace phri
