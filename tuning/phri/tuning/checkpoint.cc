#include "phri/tuning/checkpoint.h"

#include <bit>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "phri/tuning/hash.h"
#include "phri/util/atomic_file.h"

namespace phri::tuning {
namespace {

using nlohmann::json;

// JSON has no NaN or infinity: those are written as the strings "nan", "inf", "-inf".
json Number(double v) {
  if (std::isfinite(v)) return v;
  if (std::isnan(v)) return "nan";
  return v > 0 ? "inf" : "-inf";
}

double NumberFrom(const json& j, const std::string& what) {
  if (j.is_number()) return j.get<double>();
  if (j.is_string()) {
    const std::string s = j.get<std::string>();
    if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
    if (s == "inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
  }
  throw std::runtime_error(what + ": expected a number, got " + j.dump());
}

double BitsToDouble(const std::string& hex, const std::string& what) {
  if (hex.size() != 16) throw std::runtime_error(what + ": expected 16 hex digits, got " + hex);
  std::uint64_t bits = 0;
  for (char c : hex) {
    int d = 0;
    if (c >= '0' && c <= '9') {
      d = c - '0';
    } else if (c >= 'a' && c <= 'f') {
      d = c - 'a' + 10;
    } else {
      throw std::runtime_error(what + ": bad hex digit in " + hex);
    }
    bits = (bits << 4) | static_cast<std::uint64_t>(d);
  }
  return std::bit_cast<double>(bits);
}

const json& Require(const json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) {
    throw std::runtime_error(where + ": missing key '" + key + "'");
  }
  return j.at(key);
}

json TermsToJson(const TermArray& a) {
  json out = json::array();
  for (double v : a) out.push_back(Number(v));
  return out;
}

TermArray TermsFromJson(const json& j, const std::string& where) {
  if (!j.is_array() || j.size() != kNumTerms) {
    throw std::runtime_error(where + ": expected an array of " + std::to_string(kNumTerms) +
                             " numbers");
  }
  TermArray a{};
  for (int i = 0; i < kNumTerms; ++i) a[static_cast<std::size_t>(i)] = NumberFrom(j[i], where);
  return a;
}

json RecordToJson(const EvaluationRecord& r) {
  json x = json::array(), bits = json::array();
  for (double v : r.x) {
    x.push_back(Number(v));
    bits.push_back(DoubleBitsHex(v));
  }
  const CostBreakdown& c = r.cost;
  json j{{"id", r.id},
         {"stage", r.stage},
         {"x", x},
         {"x_bits", bits},
         {"objective", Number(r.objective)},
         {"objective_bits", DoubleBitsHex(r.objective)},
         {"ok", c.ok},
         {"feasible", c.feasible},
         {"message", c.message},
         {"total", Number(c.total)},
         {"comfort", Number(c.comfort)},
         {"error", Number(c.error)},
         {"penalty", Number(c.penalty)},
         {"raw", TermsToJson(c.raw)},
         {"normalised", TermsToJson(c.normalised)},
         {"min_clearance_m", Number(c.min_clearance_m)},
         {"max_speed", Number(c.max_speed)},
         {"monitor_limited_fraction", Number(c.monitor_limited_fraction)},
         {"tracking_error_u", Number(c.tracking_error_u)},
         {"design_margin", Number(c.design_margin)},
         {"num_runs", c.num_runs},
         {"failed_runs", c.failed_runs},
         {"collision_runs", c.collision_runs},
         {"goal_missed_runs", c.goal_missed_runs}};
  if (r.start != 0) j["start"] = r.start;  // a stage with starts > 1
  return j;
}

EvaluationRecord RecordFromJson(const json& j, const std::string& where) {
  EvaluationRecord r;
  r.id = Require(j, "id", where).get<int>();
  r.stage = Require(j, "stage", where).get<int>();
  if (j.contains("start")) r.start = j["start"].get<int>();
  for (const json& b : Require(j, "x_bits", where)) {
    r.x.push_back(BitsToDouble(b.get<std::string>(), where + ".x_bits"));
  }
  r.objective = BitsToDouble(Require(j, "objective_bits", where).get<std::string>(),
                             where + ".objective_bits");
  CostBreakdown& c = r.cost;
  c.ok = Require(j, "ok", where).get<bool>();
  c.feasible = Require(j, "feasible", where).get<bool>();
  c.message = Require(j, "message", where).get<std::string>();
  c.total = NumberFrom(Require(j, "total", where), where + ".total");
  c.comfort = NumberFrom(Require(j, "comfort", where), where + ".comfort");
  c.error = NumberFrom(Require(j, "error", where), where + ".error");
  c.penalty = NumberFrom(Require(j, "penalty", where), where + ".penalty");
  c.raw = TermsFromJson(Require(j, "raw", where), where + ".raw");
  c.normalised = TermsFromJson(Require(j, "normalised", where), where + ".normalised");
  c.min_clearance_m = NumberFrom(Require(j, "min_clearance_m", where), where);
  c.max_speed = NumberFrom(Require(j, "max_speed", where), where);
  if (j.contains("monitor_limited_fraction")) {  // absent in checkpoints of earlier versions
    c.monitor_limited_fraction = NumberFrom(j["monitor_limited_fraction"], where);
  }
  c.tracking_error_u = NumberFrom(Require(j, "tracking_error_u", where), where);
  c.design_margin = NumberFrom(Require(j, "design_margin", where), where);
  c.num_runs = Require(j, "num_runs", where).get<int>();
  c.failed_runs = Require(j, "failed_runs", where).get<int>();
  c.collision_runs = Require(j, "collision_runs", where).get<int>();
  c.goal_missed_runs = Require(j, "goal_missed_runs", where).get<int>();
  r.replayed = false;
  return r;
}

json StageToJson(const StageOptions& s) {
  json j{{"label", s.label},
         {"algorithm", s.algorithm},
         {"max_evaluations", s.max_evaluations},
         {"max_time_s", s.max_time_s},
         {"xtol_rel", s.xtol_rel},
         {"ftol_rel", s.ftol_rel},
         {"initial_step", s.initial_step},
         {"population", s.population}};
  j["comfort_share"] = s.comfort_share ? json(*s.comfort_share) : json(nullptr);
  if (s.starts != 1) j["starts"] = s.starts;
  if (s.algorithm == "DE") {  // only there, so the other stages' checkpoints stay as they were
    j["differential_weight"] = s.differential_weight;
    j["crossover"] = s.crossover;
  }
  return j;
}

StageOptions StageFromJson(const json& j, const std::string& where) {
  StageOptions s;
  s.label = Require(j, "label", where).get<std::string>();
  s.algorithm = Require(j, "algorithm", where).get<std::string>();
  s.max_evaluations = Require(j, "max_evaluations", where).get<int>();
  s.max_time_s = Require(j, "max_time_s", where).get<double>();
  s.xtol_rel = Require(j, "xtol_rel", where).get<double>();
  s.ftol_rel = Require(j, "ftol_rel", where).get<double>();
  s.initial_step = Require(j, "initial_step", where).get<double>();
  s.population = Require(j, "population", where).get<int>();
  const json& share = Require(j, "comfort_share", where);
  if (!share.is_null()) s.comfort_share = share.get<double>();
  if (j.contains("starts")) s.starts = j["starts"].get<int>();
  if (j.contains("differential_weight")) {
    s.differential_weight = j["differential_weight"].get<double>();
  }
  if (j.contains("crossover")) s.crossover = j["crossover"].get<double>();
  return s;
}

}  // namespace

std::string CheckpointToJson(const Checkpoint& c) {
  json stages = json::array();
  for (const StageOptions& s : c.stages) stages.push_back(StageToJson(s));
  json evaluations = json::array();
  for (const EvaluationRecord& r : c.evaluations) evaluations.push_back(RecordToJson(r));
  json extra = json::parse(c.extra_json.empty() ? "{}" : c.extra_json);
  const json j{{"schema", kCheckpointSchema},
               {"fingerprint", c.fingerprint},
               {"seed", c.seed},
               {"stages", stages},
               {"finished", c.finished},
               {"termination", c.termination},
               {"best_id", c.best_id},
               {"evaluations", evaluations},
               {"extra", extra}};
  return j.dump(1) + "\n";
}

Checkpoint ParseCheckpointJson(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw std::runtime_error(source + ": not a JSON checkpoint (" + e.what() + ")");
  }
  try {
    const std::string schema = Require(j, "schema", source).get<std::string>();
    if (schema != kCheckpointSchema) {
      throw std::runtime_error(source + ": schema '" + schema + "', expected '" +
                               kCheckpointSchema + "'");
    }
    Checkpoint c;
    c.fingerprint = Require(j, "fingerprint", source).get<std::string>();
    c.seed = Require(j, "seed", source).get<std::uint64_t>();
    int i = 0;
    for (const json& s : Require(j, "stages", source)) {
      c.stages.push_back(StageFromJson(s, source + ": stages[" + std::to_string(i++) + "]"));
    }
    c.finished = Require(j, "finished", source).get<bool>();
    c.termination = Require(j, "termination", source).get<std::string>();
    c.best_id = Require(j, "best_id", source).get<int>();
    i = 0;
    for (const json& r : Require(j, "evaluations", source)) {
      c.evaluations.push_back(
          RecordFromJson(r, source + ": evaluations[" + std::to_string(i) + "]"));
      if (c.evaluations.back().id != i) {
        throw std::runtime_error(source + ": evaluations[" + std::to_string(i) + "] has id " +
                                 std::to_string(c.evaluations.back().id));
      }
      ++i;
    }
    c.extra_json = j.contains("extra") ? j.at("extra").dump() : "{}";
    return c;
  } catch (const json::exception& e) {
    throw std::runtime_error(source + ": malformed checkpoint (" + e.what() + ")");
  }
}

void SaveCheckpoint(const std::string& path, const Checkpoint& checkpoint) {
  WriteFileAtomically(path, CheckpointToJson(checkpoint));
}

Checkpoint LoadCheckpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot read the checkpoint");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return ParseCheckpointJson(buffer.str(), path);
}

}  // namespace phri::tuning
