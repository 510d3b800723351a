// Every `phri` subcommand that reads files, run as a process on every relevant file of the
// bad-input corpus (tests/data/bad/, tests/data/regression/) and with bad command-line arguments.
// Each run must end with
//   - a non-zero exit status, not a signal, within kWatchdogSeconds;
//   - a message on stderr that names the file (or the argument) and the problem, in a few lines
//     (when the reader lists several problems, every line names the file);
//   - no sanitizer report, no uncaught exception;
//   - nothing left in the output directory (no output file, no *.tmp.* file, no directory), and
//     an input file given for update (identify --into) unchanged.
// The test is a table: a command is one line in kCommands (with the kind of file it reads), a bad
// file is one line in kBadFiles, a bad argument one line in kBadArguments. Commands whose
// subcommand this phri binary does not have are skipped.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/temp_files.h"

extern char** environ;

namespace phri::cli {
namespace {

namespace fs = std::filesystem;

const fs::path kData = fs::path(PHRI_SOURCE_DIR) / "tests" / "data";
constexpr int kWatchdogSeconds = 120;
constexpr int kFewLines = 4;

// What a command reads from {file}.
enum class Kind { kConfig, kOverlay, kDataset, kScenario, kOperator };

struct Command {
  const char* name;
  Kind kind;
  // {file}: the bad file; {copy}: a copy of it the command may update in place; {out}: the
  // output directory; {good_log}: a valid robot log.
  std::vector<std::string> args;
  // The message must contain the file's fragment (false for commands that read the file as a
  // different format, e.g. plot, where only the file name is checked).
  bool check_fragment = true;
};

const Command kCommands[] = {
    {"config_validate", Kind::kConfig, {"config", "validate", "{file}"}},
    {"config_show", Kind::kConfig, {"config", "show", "--config", "{file}"}},
    {"simulate_config",
     Kind::kConfig,
     {"simulate", "--scenario", "door", "--config", "{file}", "--out", "{out}/log.csv", "--summary",
      "{out}/summary.json"}},
    {"generate_config",
     Kind::kConfig,
     {"generate", "--config", "{file}", "--out", "{out}/log.csv", "--manifest",
      "{out}/manifest.json"}},
    {"identify_into",
     Kind::kConfig,
     {"identify", "--data", "{good_log}", "--into", "{copy}", "--report", "{out}/report.json",
      "--quiet"}},
    {"tune_robot",
     Kind::kConfig,
     {"tune", "--robot", "{file}", "--max-evals", "1", "--out", "{out}/tuned.yaml", "--manifest",
      "{out}/manifest.json", "--checkpoint", "{out}/checkpoint", "--no-progress"}},
    {"certify_config",
     Kind::kConfig,
     {"certify", "--config", "{file}", "--profile", "healthy", "--runs", "1", "--report",
      "{out}/certificate.json"}},
    {"config_validate_partial", Kind::kOverlay, {"config", "validate", "--partial", "{file}"}},
    {"simulate_overlay",
     Kind::kOverlay,
     {"simulate", "--scenario", "door", "--overlay", "{file}", "--out", "{out}/log.csv"}},
    {"generate_overlay",
     Kind::kOverlay,
     {"generate", "--overlay", "{file}", "--out", "{out}/log.csv"}},
    {"identify_data",
     Kind::kDataset,
     {"identify", "--data", "{file}", "--out", "{out}/robot.yaml", "--report", "{out}/report.json",
      "--simulated", "{out}/simulated.csv"}},
    {"identify_validate",
     Kind::kDataset,
     {"identify", "--data", "{good_log}", "--validate", "{file}", "--out", "{out}/robot.yaml",
      "--report", "{out}/report.json"}},
    // An interaction log: the same reader with other required columns, so only the file name is
    // checked in the message.
    {"identify_person_data",
     Kind::kDataset,
     {"identify-person", "--data", "{file}", "--out", "{out}/operator.yaml", "--report",
      "{out}/report.json"},
     false},
    {"plot_fit",
     Kind::kDataset,
     {"plot", "fit", "--simulated", "{file}", "--out-dir", "{out}/plots"},
     false},
    {"simulate_scenario",
     Kind::kScenario,
     {"simulate", "--scenario", "{file}", "--out", "{out}/log.csv", "--summary",
      "{out}/summary.json"}},
    {"simulate_operator",
     Kind::kOperator,
     {"simulate", "--scenario", "door", "--operator", "{file}", "--out", "{out}/log.csv",
      "--summary", "{out}/summary.json"}},
};

struct BadFile {
  Kind kind;
  const char* path;      // relative to tests/data
  const char* fragment;  // must appear in the message
};

// clang-format off
const BadFile kBadFiles[] = {
    // Complete controller configurations (each also refused as an overlay unless listed below).
    {Kind::kConfig, "bad/config/array_element_type.yaml", "dynamic.q_d[1]"},
    {Kind::kConfig, "bad/config/binary_garbage.yaml", "binary"},
    {Kind::kConfig, "bad/config/bool_not_true_false.yaml", "a bool field written yes"},
    {Kind::kConfig, "bad/config/cross_field_laser.yaml", "laser.min_range"},
    {Kind::kConfig, "bad/config/double_for_int.yaml", "laser.num_beams"},
    {Kind::kConfig, "bad/config/duplicate_key.json", "human.mass"},
    {Kind::kConfig, "bad/config/duplicate_key.yaml", "human.mass"},
    {Kind::kConfig, "bad/config/empty.yaml", "empty"},
    {Kind::kConfig, "bad/config/extra_key_under_node.yaml", "ros__parameters"},
    {Kind::kConfig, "bad/config/group_as_scalar.yaml", "human"},
    {Kind::kConfig, "bad/config/incomplete.yaml", "missing key"},
    {Kind::kConfig, "bad/config/int_for_double.json", "human.damping"},
    {Kind::kConfig, "bad/config/int_for_double.yaml", "human.damping"},
    {Kind::kConfig, "bad/config/map_for_scalar.yaml", "human.mass"},
    {Kind::kConfig, "bad/config/missing_node.yaml", "the file holds controller (line 2)"},
    {Kind::kConfig, "bad/config/missing_ros_parameters.yaml", "ros__parameters"},
    {Kind::kConfig, "bad/config/not_a_map.yaml", "map"},
    {Kind::kConfig, "bad/config/not_json.json", "JSON"},
    {Kind::kConfig, "bad/config/not_yaml.yaml", "YAML"},
    {Kind::kConfig, "bad/config/out_of_bounds.json", "human.damping"},
    {Kind::kConfig, "bad/config/out_of_bounds.yaml", "human.damping"},
    {Kind::kConfig, "bad/config/two_documents.yaml", "documents"},
    {Kind::kConfig, "bad/config/two_keys_same_parameter.yaml", "set under both /** (line 2)"},
    {Kind::kConfig, "bad/config/leading_zero_int.yaml",
     "an int field written 0181: ROS 2 reads this as the double 181.0"},
    {Kind::kConfig, "bad/config/octal_int.yaml", "ROS 2 reads a leading 0 as octal, the integer 8"},
    {Kind::kConfig, "bad/config/tagged_value.yaml", "ROS 2 ignores the tag"},
    {Kind::kConfig, "bad/config/anchor.yaml", "YAML anchors (&name) are not accepted"},
    {Kind::kConfig, "bad/config/empty_map.yaml", "human: an empty map"},
    {Kind::kConfig, "bad/config/non_utf8_comment.yaml", "byte 0xE9 is not valid UTF-8"},
    {Kind::kConfig, "bad/config/tilde_value.yaml", "found the string \"~\""},
    {Kind::kConfig, "bad/config/unknown_key.json", "human.masss"},
    {Kind::kConfig, "bad/config/unknown_key.yaml", "human.masss"},
    {Kind::kConfig, "bad/config/unstable_filter.yaml", "gamma"},
    {Kind::kConfig, "bad/config/wrong_array_length.yaml", "dynamic.k_d"},
    {Kind::kConfig, "bad/config/wrong_type_string.yaml", "human.damping"},
    {Kind::kConfig, "bad/config/cross_field_stale.yaml", "sample_time"},
    {Kind::kConfig, "bad/config/human_mass_negative.yaml", "human.mass = -0.1"},
    {Kind::kConfig, "bad/config/gain_negative.yaml", "kinematic.k_rho = -0.5"},
    {Kind::kConfig, "bad/config/omega_limit_deg_per_s.yaml", "limits.max_angular_speed = 140"},
    {Kind::kConfig, "bad/config/huge_value.yaml", "dynamic.k_d[0] = 1e+300"},
    {Kind::kConfig, "bad/config/nan_value.yaml", "sample_time = nan"},
    {Kind::kConfig, "bad/config/inf_value.yaml", "obstacle.d_l = inf"},
    {Kind::kConfig, "bad/config/num_beams_negative.yaml", "laser.num_beams = -181"},
    {Kind::kConfig, "bad/config/num_beams_overflow.yaml", "laser.num_beams"},
    {Kind::kConfig, "bad/config/max_speed_above_sensor.yaml", "limits.max_linear_speed"},
    {Kind::kConfig, "bad/config/truncated.yaml", "laser"},
    {Kind::kConfig, "bad/config/truncated.json", "JSON"},
    {Kind::kConfig, "regression/config_yaml_stray_comma.yaml", "YAML"},
    {Kind::kConfig, "regression/config_json_number_overflow.json", "JSON"},
    {Kind::kConfig, "regression/config_yaml_alias_billion_laughs.yaml", "aliases"},
    // Logs (CSV and MAT).
    {Kind::kDataset, "bad/dataset/bar_angle_degrees.csv", "bar_angle"},
    {Kind::kDataset, "bad/dataset/comments_only.csv", "header"},
    {Kind::kDataset, "bad/dataset/duplicate_column.csv", "'u' appears twice"},
    {Kind::kDataset, "bad/dataset/empty.csv", "empty"},
    {Kind::kDataset, "bad/dataset/empty_cell.csv", "empty"},
    {Kind::kDataset, "bad/dataset/empty_column_name.csv", "column"},
    {Kind::kDataset, "bad/dataset/empty_line_inside.csv", "empty line"},
    {Kind::kDataset, "bad/dataset/extra_cell.csv", "cell"},
    {Kind::kDataset, "bad/dataset/force_counts.csv", "|f_h| = 25000"},
    {Kind::kDataset, "bad/dataset/garbage.bin", "garbage.bin"},
    {Kind::kDataset, "bad/dataset/garbage.mat", "MAT"},
    {Kind::kDataset, "bad/dataset/header_only.csv", "row"},
    {Kind::kDataset, "bad/dataset/header_only.mat", "MAT"},
    {Kind::kDataset, "bad/dataset/inf_cell.csv", "finite"},
    {Kind::kDataset, "bad/dataset/missing_column.csv", "omega"},
    {Kind::kDataset, "bad/dataset/nan_cell.csv", "finite"},
    {Kind::kDataset, "bad/dataset/no_time_column.csv", "t"},
    {Kind::kDataset, "bad/dataset/omega_deg_per_s.csv", "omega"},
    {Kind::kDataset, "bad/dataset/one_row.csv", "row"},
    {Kind::kDataset, "bad/dataset/out_of_range.csv", "u"},
    {Kind::kDataset, "bad/dataset/semicolon.csv", "semicolon.csv"},
    {Kind::kDataset, "bad/dataset/speed_cm_per_s.csv", "u"},
    {Kind::kDataset, "bad/dataset/text_cell.csv", "number"},
    {Kind::kDataset, "bad/dataset/time_decreasing.csv", "strictly increase"},
    {Kind::kDataset, "bad/dataset/time_repeated.csv", "strictly increase"},
    {Kind::kDataset, "bad/dataset/truncated.mat", "MAT"},
    {Kind::kDataset, "bad/dataset/wrong_cell_count.csv", "cell"},
    {Kind::kDataset, "regression/dataset_csv_padded_command_differs.csv", "u_ref"},
    {Kind::kDataset, "regression/dataset_mat_huge_rank.mat", "MAT"},
    {Kind::kDataset, "regression/dataset_mat_rank_1e9.mat", "MAT"},
    {Kind::kDataset, "regression/dataset_mat_v4_byte_order_name_1.8GB.mat", "MAT"},
    {Kind::kDataset, "regression/dataset_mat_v4_name_length_1.7GB.mat", "MAT"},
    {Kind::kDataset, "regression/dataset_mat_v5_behind_hdf5_signature.mat", "MAT"},
    {Kind::kDataset, "regression/dataset_mat_compressed_name_3GB.mat", "MAT"},
    {Kind::kDataset, "regression/dataset_csv_v4_probe_bomb.bin", "binary"},
    {Kind::kDataset, "bad/dataset/bag_truncated.mcap", "no MCAP magic at the end"},
    {Kind::kDataset, "bad/dataset/bag_chunk_crc.mcap", "Chunk record (opcode 0x06) at offset 39"},
    {Kind::kDataset, "bad/dataset/bag_record_length_2e62.mcap", "claims 4611686018427393145"},
    {Kind::kDataset, "bad/dataset/bag_wrong_type.mcap", "topic /odom (nav_msgs/msg/Odometry)"},
    {Kind::kDataset, "bad/dataset/bag_unknown_type.mcap", "which phri cannot decode"},
    {Kind::kDataset, "bad/dataset/bag_truncated.db3", "malformed"},
    // Scenarios.
    {Kind::kScenario, "regression/scenario_yaml_alias_billion_laughs.yaml", "aliases"},
    {Kind::kScenario, "bad/scenario/binary_garbage.yaml", "YAML"},
    {Kind::kScenario, "bad/scenario/box_negative_size.yaml", "map.boxes[0].size"},
    {Kind::kScenario, "bad/scenario/circle_negative_radius.yaml", "map.circles[0].radius"},
    {Kind::kScenario, "bad/scenario/duration_huge.yaml", "duration"},
    {Kind::kScenario, "bad/scenario/duration_negative.yaml", "duration"},
    {Kind::kScenario, "bad/scenario/duration_text.yaml", "duration"},
    {Kind::kScenario, "bad/scenario/empty.yaml", "empty"},
    {Kind::kScenario, "bad/scenario/empty_route.yaml", "route"},
    {Kind::kScenario, "bad/scenario/goal_radius_zero.yaml", "goal.radius"},
    {Kind::kScenario, "bad/scenario/goal_stop_yes.yaml", "goal.stop"},
    {Kind::kScenario, "bad/scenario/laser_noise_negative.yaml", "sensors.laser_noise_std"},
    {Kind::kScenario, "bad/scenario/map_wrong_type.yaml", "map"},
    {Kind::kScenario, "bad/scenario/missing_route.yaml", "route"},
    {Kind::kScenario, "bad/scenario/missing_start.yaml", "start"},
    {Kind::kScenario, "bad/scenario/not_a_map.yaml", "map"},
    {Kind::kScenario, "bad/scenario/phi_negative.yaml", "robot.phi"},
    {Kind::kScenario, "bad/scenario/phi_wrong_length.yaml", "robot.phi"},
    {Kind::kScenario, "bad/scenario/point_three_numbers.yaml", "route[0]"},
    {Kind::kScenario, "bad/scenario/start_inf.yaml", "start.y"},
    {Kind::kScenario, "bad/scenario/start_nan.yaml", "start.x"},
    {Kind::kScenario, "bad/scenario/stray_comma.yaml", "stray_comma.yaml"},
    {Kind::kScenario, "bad/scenario/truncated.yaml", "YAML"},
    {Kind::kScenario, "bad/scenario/unknown_key.yaml", "speed_limit"},
    {Kind::kScenario, "bad/scenario/unknown_nested_key.yaml", "start.heading"},
    {Kind::kScenario, "bad/scenario/wall_one_point.yaml", "map.walls[0]"},
    // Operator profiles.
    {Kind::kOperator, "bad/operator/bar_angle_radians_as_deg.yaml", "max_bar_angle_deg"},
    {Kind::kOperator, "bad/operator/binary_garbage.yaml", "YAML"},
    {Kind::kOperator, "bad/operator/empty.yaml", "empty"},
    {Kind::kOperator, "bad/operator/gains_all_zero.yaml", "feedforward"},
    {Kind::kOperator, "bad/operator/huge_patience.yaml", "patience"},
    {Kind::kOperator, "bad/operator/missing_name.yaml", "name"},
    {Kind::kOperator, "bad/operator/name_is_map.yaml", "name"},
    {Kind::kOperator, "bad/operator/noise_text.yaml", "force_noise_std"},
    {Kind::kOperator, "bad/operator/push_negative.yaml", "push_strength"},
    {Kind::kOperator, "bad/operator/reaction_time_zero.yaml", "reaction_time"},
    {Kind::kOperator, "bad/operator/speed_gain_negative.yaml", "speed_gain"},
    {Kind::kOperator, "bad/operator/unknown_key.yaml", "body_mass"},
};
// clang-format on

// Config files that are refused as complete files but are valid overlays.
const char* const kValidOverlays[] = {"bad/config/incomplete.yaml"};

struct BadArguments {
  const char* name;
  std::vector<std::string> args;
  const char* fragment;  // the message must name the argument (or its value)
};

const BadArguments kBadArguments[] = {
    {"unknown_subcommand", {"frobnicate"}, "frobnicate"},
    {"unknown_flag", {"simulate", "--scenario", "door", "--speed", "2"}, "--speed"},
    {"config_show_unknown_preset", {"config", "show", "--preset", "nonsense"}, "nonsense"},
    {"config_show_unknown_format", {"config", "show", "--format", "xml"}, "xml"},
    {"config_validate_missing_file", {"config", "validate", "{out}/missing.yaml"}, "missing.yaml"},
    {"config_docs_unwritable",
     {"config", "docs", "-o", "{out}/no/such/dir/config.md"},
     "config.md"},
    {"simulate_unknown_scenario",
     {"simulate", "--scenario", "no_such_scenario"},
     "no_such_scenario"},
    {"simulate_unknown_operator",
     {"simulate", "--scenario", "door", "--operator", "no_such_person", "--out", "{out}/log.csv"},
     "no_such_person"},
    {"simulate_scenario_is_directory",
     {"simulate", "--scenario", "{out}", "--out", "{out}/log.csv"},
     "{out}"},
    {"simulate_negative_duration",
     {"simulate", "--scenario", "door", "--duration", "-1"},
     "--duration"},
    {"simulate_text_seed", {"simulate", "--scenario", "door", "--seed", "abc"}, "--seed"},
    {"simulate_tolerance_text", {"simulate", "--scenario", "door", "--rtol", "tight"}, "--rtol"},
    {"simulate_unwritable_log",
     {"simulate", "--scenario", "door", "--duration", "1", "--out", "{out}/no/such/dir/log.csv"},
     "log.csv"},
    {"simulate_missing_config",
     {"simulate", "--scenario", "door", "--config", "{out}/none.yaml"},
     "none.yaml"},
    {"simulate_preset_and_config",
     {"simulate", "--scenario", "door", "--preset", "paper", "--config",
      "{data}/bad/config/empty.yaml"},
     "--config"},
    {"generate_zero_rate", {"generate", "--rate", "0", "--out", "{out}/log.csv"}, "--rate"},
    {"generate_jitter_above_one",
     {"generate", "--jitter", "2", "--out", "{out}/log.csv"},
     "--jitter"},
    {"generate_unknown_excitation",
     {"generate", "--excitation", "noise", "--out", "{out}/log.csv"},
     "noise"},
    {"generate_unwritable", {"generate", "--out", "{out}/no/such/dir/log.csv"}, "log.csv"},
    {"identify_missing_data", {"identify", "--data", "{out}/missing.csv"}, "missing.csv"},
    {"identify_bad_map",
     {"identify", "--data", "{good_log}", "--map", "u=", "--out", "{out}/robot.yaml"},
     "u="},
    {"identify_bad_segment",
     {"identify", "--data", "{good_log}", "--segment", "40:10", "--out", "{out}/robot.yaml"},
     "40:10"},
    {"identify_segment_text",
     {"identify", "--data", "{good_log}", "--segment", "start:end", "--out", "{out}/robot.yaml"},
     "start:end"},
    {"identify_unknown_fix",
     {"identify", "--data", "{good_log}", "--fix", "phi7", "--out", "{out}/robot.yaml"},
     "phi7"},
    {"identify_short_start",
     {"identify", "--data", "{good_log}", "--start", "1,2", "--out", "{out}/robot.yaml"},
     "--start"},
    {"identify_negative_delay",
     {"identify", "--data", "{good_log}", "--delay", "-0.1", "--out", "{out}/robot.yaml"},
     "--delay"},
    {"identify_into_missing",
     {"identify", "--data", "{good_log}", "--into", "{out}/missing.yaml"},
     "missing.yaml"},
    {"identify_unwritable",
     {"identify", "--data", "{good_log}", "--out", "{out}/no/such/dir/robot.yaml", "--quiet"},
     "robot.yaml"},
    {"tune_unknown_profile",
     {"tune", "--profile", "no_such_profile", "--out", "{out}/t.yaml", "--manifest",
      "{out}/m.json"},
     "no_such_profile"},
    {"tune_zero_evals",
     {"tune", "--max-evals", "0", "--out", "{out}/t.yaml", "--manifest", "{out}/m.json"},
     "--max-evals"},
    {"tune_missing_spec",
     {"tune", "--spec", "{out}/none.yaml", "--out", "{out}/t.yaml", "--manifest", "{out}/m.json"},
     "none.yaml"},
    {"certify_unknown_profile",
     {"certify", "--preset", "paper", "--profile", "no_such_profile", "--report", "{out}/c.json"},
     "no_such_profile"},
    {"certify_zero_runs",
     {"certify", "--preset", "paper", "--profile", "healthy", "--runs", "0", "--report",
      "{out}/c.json"},
     "--runs"},
    {"certify_unwritable_report",
     {"certify", "--preset", "paper", "--profile", "healthy", "--report",
      "{out}/no/such/dir/c.json"},
     "c.json"},
    {"plot_missing_log",
     {"plot", "sim", "--log", "{out}/none.csv", "--out-dir", "{out}/plots"},
     "none.csv"},
    {"plot_unknown_format",
     {"plot", "admittance", "--format", "bmp", "--out-dir", "{out}/plots"},
     "bmp"},
};

// ---------------------------------------------------------------------------------------------

struct Case {
  std::string name;
  std::string subcommand;         // first argument, to skip commands phri does not have
  std::vector<std::string> args;  // with placeholders
  std::string file;               // absolute path of the bad file ("" for argument cases)
  bool copy = false;              // {copy} used: the file is copied and must stay unchanged
  std::string fragment;           // must appear in stderr
};

// gtest prints the parameter in test listings and ctest names: the case name, not a byte dump.
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

std::string Identifier(std::string text) {
  for (char& c : text) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return text;
}

bool IsValidOverlay(const char* path) {
  return std::any_of(std::begin(kValidOverlays), std::end(kValidOverlays),
                     [&](const char* p) { return std::string(p) == path; });
}

std::vector<Case> AllCases() {
  std::vector<Case> cases;
  for (const Command& command : kCommands) {
    for (const BadFile& file : kBadFiles) {
      const bool applies =
          file.kind == command.kind || (command.kind == Kind::kOverlay &&
                                        file.kind == Kind::kConfig && !IsValidOverlay(file.path));
      if (!applies) continue;
      Case c;
      const fs::path path(file.path);
      c.name = std::string(command.name) + "__" + path.parent_path().filename().string() + "_" +
               path.filename().string();
      c.subcommand = command.args.front();
      c.args = command.args;
      c.file = (kData / file.path).string();
      c.copy = std::find(c.args.begin(), c.args.end(), "{copy}") != c.args.end();
      if (command.check_fragment) c.fragment = file.fragment;
      cases.push_back(std::move(c));
    }
  }
  for (const BadArguments& bad : kBadArguments) {
    Case c;
    c.name = std::string("args__") + bad.name;
    c.subcommand = bad.args.front();
    c.args = bad.args;
    c.fragment = bad.fragment;
    cases.push_back(std::move(c));
  }
  return cases;
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  for (size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) {
    text.replace(at, from.size(), to);
  }
  return text;
}

struct RunResult {
  bool started = false;
  bool hung = false;
  int status = 0;
  std::string out;
  std::string err;
};

// Runs phri with `args` in `cwd`, stdin from /dev/null, stdout/stderr into `capture_dir`.
RunResult RunPhri(const std::vector<std::string>& args, const fs::path& cwd,
                  const fs::path& capture_dir) {
  const std::string out_path = (capture_dir / "stdout.txt").string();
  const std::string err_path = (capture_dir / "stderr.txt").string();
  std::vector<std::string> argv_storage = {PHRI_BINARY};
  argv_storage.insert(argv_storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_storage) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_addchdir_np(&actions, cwd.c_str());
  RunResult run;
  pid_t pid = 0;
  run.started = posix_spawn(&pid, PHRI_BINARY, &actions, nullptr, argv.data(), environ) == 0;
  posix_spawn_file_actions_destroy(&actions);
  if (!run.started) return run;

  // A watchdog, not a timing assertion: a reader that never returns (it happened: yaml-cpp's
  // LoadAll on a stray ',') must fail this test instead of eating the machine's memory.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(kWatchdogSeconds);
  while (true) {
    const pid_t done = waitpid(pid, &run.status, WNOHANG);
    if (done == pid) break;
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &run.status, 0);
      run.hung = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  run.out = test::ReadFileBytes(out_path);
  run.err = test::ReadFileBytes(err_path);
  return run;
}

// Available subcommands of this phri binary (`phri SUB --help` exits 0).
bool HasSubcommand(const std::string& sub, const fs::path& scratch) {
  static std::map<std::string, bool> known;
  if (auto it = known.find(sub); it != known.end()) return it->second;
  const RunResult run = RunPhri({sub, "--help"}, scratch, scratch);
  const bool has =
      run.started && !run.hung && WIFEXITED(run.status) && WEXITSTATUS(run.status) == 0;
  return known[sub] = has;
}

std::vector<std::string> NonEmptyLines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.find_first_not_of(" \t\r") != std::string::npos) lines.push_back(line);
  }
  return lines;
}

// Files and directories under `dir` (a refused command must not create directories either).
std::vector<std::string> ListRecursive(const fs::path& dir) {
  std::vector<std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    files.push_back(fs::relative(entry.path(), dir).string() + (entry.is_directory() ? "/" : ""));
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string Join(const std::vector<std::string>& items) {
  std::string joined;
  for (const auto& item : items) joined += (joined.empty() ? "" : ", ") + item;
  return joined;
}

class BadInput : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("phri_bad_input_" + std::to_string(::getpid()) + "_" + Identifier(GetParam().name));
    fs::remove_all(root_);
    out_ = root_ / "out";
    input_ = root_ / "input";
    capture_ = root_ / "capture";
    for (const fs::path& d : {out_, input_, capture_}) fs::create_directories(d);
  }
  void TearDown() override { fs::remove_all(root_); }

  fs::path root_, out_, input_, capture_;
};

TEST_P(BadInput, RefusedCleanly) {
  const Case& c = GetParam();
  ASSERT_TRUE(fs::exists(PHRI_BINARY)) << PHRI_BINARY;
  if (!HasSubcommand(c.subcommand, capture_) && c.name.rfind("args__unknown_subcommand", 0) != 0) {
    GTEST_SKIP() << "this phri has no subcommand '" << c.subcommand << "'";
  }
  std::string file = c.file;
  if (!c.file.empty()) {
    ASSERT_TRUE(fs::exists(c.file)) << c.file;
  }
  const fs::path copy = input_ / fs::path(c.file).filename();
  if (c.copy) {
    fs::copy_file(c.file, copy);
    file = copy.string();
  }
  auto expand = [&](std::string text) {
    text = Replace(text, "{file}", c.file);
    text = Replace(text, "{copy}", copy.string());
    text = Replace(text, "{out}", out_.string());
    text = Replace(text, "{data}", kData.string());
    text = Replace(text, "{good_log}", (kData / "good" / "robot_log.csv").string());
    return text;
  };
  std::vector<std::string> args;
  std::string shown = "phri";
  for (const std::string& a : c.args) {
    args.push_back(expand(a));
    shown += " " + args.back();
  }
  SCOPED_TRACE(shown);
  const RunResult run = RunPhri(args, out_, capture_);
  ASSERT_TRUE(run.started) << "cannot start " << PHRI_BINARY;
  SCOPED_TRACE("stderr:\n" + run.err);

  ASSERT_FALSE(run.hung) << "no result after " << kWatchdogSeconds << " s (killed)";
  ASSERT_FALSE(WIFSIGNALED(run.status)) << "killed by signal " << WTERMSIG(run.status);
  ASSERT_TRUE(WIFEXITED(run.status));
  EXPECT_NE(WEXITSTATUS(run.status), 0) << "accepted; stdout:\n" << run.out;

  for (const char* crash : {"AddressSanitizer", "LeakSanitizer", "runtime error:",
                            "terminate called", "Segmentation fault", "Aborted"}) {
    EXPECT_EQ(run.err.find(crash), std::string::npos) << "'" << crash << "' on stderr";
  }
  const std::vector<std::string> lines = NonEmptyLines(run.err);
  ASSERT_FALSE(lines.empty()) << "no message on stderr";
  const std::string named = file.empty() ? expand(c.fragment) : file;
  EXPECT_NE(run.err.find(named), std::string::npos) << "the message does not name " << named;
  if (!c.fragment.empty()) {
    EXPECT_NE(run.err.find(expand(c.fragment)), std::string::npos)
        << "the message does not say '" << expand(c.fragment) << "'";
  }
  if (static_cast<int>(lines.size()) > kFewLines) {
    // Several problems of one file: acceptable when each is its own line naming the file (a
    // trailing "N of M file(s) invalid" summary aside).
    for (const std::string& line : lines) {
      if (line.find("file(s) invalid") != std::string::npos) continue;
      EXPECT_NE(line.find(named), std::string::npos)
          << lines.size() << " lines, and this one does not name " << named << ": " << line;
    }
  }

  const std::vector<std::string> left = ListRecursive(out_);
  EXPECT_TRUE(left.empty()) << "left behind in the output directory: " << Join(left);
  if (c.copy) {
    EXPECT_EQ(test::ReadFileBytes(copy), test::ReadFileBytes(c.file))
        << "the file given for update was changed";
    const std::vector<std::string> inputs = ListRecursive(input_);
    EXPECT_EQ(inputs.size(), 1u) << "left beside the input: " << Join(inputs);
  }
}

std::string CaseName(const ::testing::TestParamInfo<Case>& param) {
  return Identifier(param.param.name);
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadInput, ::testing::ValuesIn(AllCases()), CaseName);

// Every file of the corpus is used by at least one command (a new bad file must be listed).
TEST(BadInputCorpus, EveryFileIsListed) {
  std::vector<std::string> listed;
  for (const BadFile& f : kBadFiles) listed.push_back(f.path);
  for (const char* dir :
       {"bad/config", "bad/dataset", "bad/scenario", "bad/operator", "regression"}) {
    for (const auto& entry : fs::directory_iterator(kData / dir)) {
      const std::string rel = fs::relative(entry.path(), kData).string();
      EXPECT_NE(std::find(listed.begin(), listed.end(), rel), listed.end())
          << rel << " is not in kBadFiles";
    }
  }
}

}  // namespace
}  // namespace phri::cli
