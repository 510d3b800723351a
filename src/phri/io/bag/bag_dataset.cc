#include "phri/io/bag/bag_dataset.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "phri/io/bag/ros_message.h"
#include "phri/io/load_util.h"
#include "phri/util/number_format.h"

namespace phri {
namespace {

std::string TopicList(const Bag& bag) {
  std::string list;
  for (const auto& topic : bag.topics()) {
    list += (list.empty() ? "" : ", ") + topic.name + " (" + topic.type + ")";
  }
  return list.empty() ? "none" : list;
}

struct DefaultSource {
  const char* signal;
  const char* topic;
  const char* type;
  const char* field;
};

// The usual topics of a ROS 2 mobile base: velocity commands on /cmd_vel, odometry on /odom.
constexpr DefaultSource kDefaults[] = {
    {"u_ref", "/cmd_vel", "geometry_msgs/msg/Twist", "linear.x"},
    {"omega_ref", "/cmd_vel", "geometry_msgs/msg/Twist", "angular.z"},
    {"u_ref", "/cmd_vel", "geometry_msgs/msg/TwistStamped", "twist.linear.x"},
    {"omega_ref", "/cmd_vel", "geometry_msgs/msg/TwistStamped", "twist.angular.z"},
    {"u", "/odom", "nav_msgs/msg/Odometry", "twist.twist.linear.x"},
    {"omega", "/odom", "nav_msgs/msg/Odometry", "twist.twist.angular.z"},
    {"x", "/odom", "nav_msgs/msg/Odometry", "pose.pose.position.x"},
    {"y", "/odom", "nav_msgs/msg/Odometry", "pose.pose.position.y"},
    {"psi", "/odom", "nav_msgs/msg/Odometry", "pose.pose.orientation.yaw"},
};

const RosMessageType& TypeOf(const Bag& bag, const std::string& topic_name,
                             const std::string& signal) {
  const TopicInfo* topic = bag.FindTopic(topic_name);
  if (topic == nullptr) {
    throw std::runtime_error(bag.path() + ": no topic " + topic_name + " (for '" + signal +
                             "'); the bag has " + TopicList(bag));
  }
  if (topic->serialization_format != "cdr") {
    throw std::runtime_error(bag.path() + ": topic " + topic_name + " is serialised as '" +
                             topic->serialization_format + "', phri reads CDR");
  }
  const RosMessageType* type = FindRosMessageType(topic->type);
  if (type == nullptr) {
    std::string known;
    for (const auto& name : KnownRosMessageTypes()) known += (known.empty() ? "" : ", ") + name;
    throw std::runtime_error(bag.path() + ": topic " + topic_name + " (for '" + signal +
                             "') has type " + (topic->type.empty() ? "(none)" : topic->type) +
                             ", which phri cannot decode (it decodes " + known + ")");
  }
  return *type;
}

// Median of the positive differences of sorted times [ns]; 0 with fewer than two.
int64_t MedianPeriod(const std::vector<int64_t>& times) {
  if (times.size() < 2) return 0;
  std::vector<int64_t> d(times.size() - 1);
  for (size_t i = 1; i < times.size(); ++i) d[i - 1] = times[i] - times[i - 1];
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

double Hz(int64_t period_ns) { return period_ns > 0 ? 1e9 / static_cast<double>(period_ns) : 0; }

}  // namespace

std::vector<BagSignalSource> PlanBagSignals(const Bag& bag, const DatasetLoadOptions& options) {
  std::vector<BagSignalSource> plan;
  for (const auto& [name, source] : options.mapping) {
    if (name == "t" || name == "ts") {
      throw std::runtime_error(bag.path() + ": --map " + name + "=" + source +
                               ": a bag's time comes from its messages (header stamp or receive "
                               "time, --bag-time); use --sample-time S for a uniform grid");
    }
    if (!IsTopicSource(source)) {
      throw std::runtime_error(bag.path() + ": --map " + name + "=" + source +
                               ": in a bag, a source is /topic:field (e.g. "
                               "u=/odom:twist.twist.linear.x); the bag has " +
                               TopicList(bag));
    }
    const auto colon = source.find(':');
    BagSignalSource s{name, source.substr(0, colon),
                      colon == std::string::npos ? "data" : source.substr(colon + 1), false};
    const RosMessageType& type = TypeOf(bag, s.topic, name);
    try {
      if (type.Resolve(s.field).kind == FieldRef::Kind::kString) {
        throw std::invalid_argument("'" + s.field + "' of " + type.name() +
                                    " is a string, not a number");
      }
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(bag.path() + ": --map " + name + "=" + source + ": " + e.what());
    }
    plan.push_back(std::move(s));
  }
  for (const DefaultSource& d : kDefaults) {
    if (options.mapping.count(d.signal)) continue;
    const TopicInfo* topic = bag.FindTopic(d.topic);
    if (topic == nullptr || topic->type != d.type) continue;
    plan.push_back({d.signal, d.topic, d.field, true});
  }
  return plan;
}

BagTable ReadBagSignals(Bag& bag, const std::vector<BagSignalSource>& plan,
                        const DatasetLoadOptions& options) {
  // Per topic: its fields, and its samples (time, one value per field) once read.
  struct Topic {
    const RosMessageType* type = nullptr;
    std::vector<std::pair<std::string, FieldRef>> fields;  // signal, where
    std::vector<bool> yaw;  // the field is a quaternion's yaw (unwrapped)
    bool command = false, measurement = false;
    bool header_time = false;
    std::vector<int64_t> times;
    std::vector<std::vector<double>> values;  // [field][sample]
  };
  std::map<std::string, Topic> topics;
  for (const auto& s : plan) {
    Topic& topic = topics[s.topic];
    topic.type = &TypeOf(bag, s.topic, s.name);
    topic.fields.emplace_back(s.name, topic.type->Resolve(s.field));
    topic.yaw.push_back(s.field.size() > 4 && s.field.ends_with(".yaw"));
    (IsCommandSignal(s.name) ? topic.command : topic.measurement) = true;
    topic.header_time =
        topic.type->has_header() && options.bag_time == DatasetLoadOptions::BagTime::kHeaderStamp;
  }
  if (topics.empty()) {
    throw std::runtime_error(bag.path() +
                             ": no signal to read (map them with --map "
                             "NAME=/topic:field); the bag has " +
                             TopicList(bag));
  }
  for (const auto& [name, topic] : topics) {
    if (topic.command && topic.measurement) {
      throw std::runtime_error(bag.path() + ": topic " + name +
                               " gives both commands and "
                               "measurements; they are held and interpolated differently");
    }
  }

  std::set<std::string> wanted;
  for (auto& [name, topic] : topics) {
    wanted.insert(name);
    topic.values.resize(topic.fields.size());
  }
  RosMessage message;
  bag.ReadMessages(wanted, [&](const BagMessage& m) {
    Topic& topic = topics.at(m.topic->name);
    try {
      topic.type->Decode(m.data, &message);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(m.where() + ": topic " + m.topic->name + " (" + topic.type->name() +
                               "): " + e.what());
    }
    topic.times.push_back(topic.header_time ? *message.stamp_ns : m.receive_time_ns);
    for (size_t f = 0; f < topic.fields.size(); ++f) {
      const auto value = RosMessageType::Number(message, topic.fields[f].second);
      if (!value || !std::isfinite(*value)) {
        throw std::runtime_error(
            m.where() + ": topic " + m.topic->name + ": the field for '" + topic.fields[f].first +
            "' is " +
            (value ? FormatSignificant(*value, 6) : std::string("missing (shorter sequence)")) +
            ", expected a finite number");
      }
      topic.values[f].push_back(*value);
    }
  });

  BagTable table;
  for (auto& entry : topics) {
    const std::string& name = entry.first;  // (named, not bound: lambdas below capture it)
    Topic& topic = entry.second;
    if (topic.times.size() < 2) {
      throw std::runtime_error(bag.path() + ": topic " + name + " has " +
                               std::to_string(topic.times.size()) +
                               " message(s), a log needs at least 2");
    }
    // Header stamps may come out of receive order: sort by time; equal times are ambiguous.
    std::vector<size_t> order(topic.times.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    // Stable by the index as the tie-break (std::sort, not std::stable_sort: libstdc++ 12's
    // temporary buffer trips AddressSanitizer's alloc-dealloc check).
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return topic.times[a] < topic.times[b] || (topic.times[a] == topic.times[b] && a < b);
    });
    bool reordered = false;
    for (size_t i = 0; i < order.size(); ++i) reordered |= order[i] != i;
    for (size_t i = 1; i < order.size(); ++i) {
      if (topic.times[order[i]] == topic.times[order[i - 1]]) {
        throw std::runtime_error(bag.path() + ": topic " + name + ": messages " +
                                 std::to_string(order[i - 1] + 1) + " and " +
                                 std::to_string(order[i] + 1) + " (in bag order) have the same " +
                                 (topic.header_time ? "header stamp " : "receive time ") +
                                 std::to_string(topic.times[order[i]]) + " ns" +
                                 (topic.header_time ? "; try --bag-time receive" : ""));
      }
    }
    if (reordered) {
      auto permute = [&](auto* v) {
        auto copy = *v;
        for (size_t i = 0; i < order.size(); ++i) (*v)[i] = copy[order[i]];
      };
      permute(&topic.times);
      for (auto& v : topic.values) permute(&v);
      table.notes.push_back("topic " + name +
                            ": messages sorted by header stamp (they were "
                            "recorded out of order)");
    }
    // A yaw from a quaternion is in (-pi, pi]; psi is continuous: unwrap it along time.
    for (size_t f = 0; f < topic.fields.size(); ++f) {
      if (!topic.yaw[f]) continue;
      auto& v = topic.values[f];
      double offset = 0;
      for (size_t i = 1; i < v.size(); ++i) {
        const double raw = v[i] + offset;
        const double turns = std::round((raw - v[i - 1]) / (2 * M_PI));
        offset -= turns * 2 * M_PI;
        v[i] = raw - turns * 2 * M_PI;
      }
    }
  }

  // The time base.
  std::string base_topic;
  std::vector<int64_t> base;
  int64_t first = INT64_MIN, last = INT64_MAX;  // rows every topic covers
  for (const auto& [name, topic] : topics) {
    first = std::max(first, topic.times.front());
    if (topic.measurement) last = std::min(last, topic.times.back());
  }
  if (options.sample_time) {
    const auto step = static_cast<int64_t>(std::llround(*options.sample_time * 1e9));
    if (step <= 0) throw std::runtime_error(bag.path() + ": --sample-time below 1 ns");
    if (last != INT64_MAX && last > first && (last - first) / step > 100'000'000) {
      throw std::runtime_error(bag.path() + ": --sample-time " +
                               FormatSignificant(*options.sample_time, 6) +
                               " s gives over 10^8 rows");
    }
    const int64_t end = last == INT64_MAX ? first : last;
    for (int64_t t = first; t <= end; t += step) base.push_back(t);
    table.notes.push_back("rows on a uniform grid every " +
                          FormatSignificant(*options.sample_time, 6) + " s");
  } else {
    if (!options.bag_time_base.empty()) {
      base_topic = options.bag_time_base;
      if (!topics.count(base_topic)) {
        throw std::runtime_error(bag.path() + ": --time-base " + base_topic +
                                 " is not one of the mapped topics");
      }
    } else {
      for (const auto& s : plan) {
        if (s.name == "u_ref") base_topic = s.topic;
      }
      if (base_topic.empty()) base_topic = plan.front().topic;
    }
    const Topic& b = topics.at(base_topic);
    for (const int64_t t : b.times) {
      if (t >= first && t <= last) base.push_back(t);
    }
    const size_t dropped = b.times.size() - base.size();
    if (dropped > 0) {
      table.notes.push_back(std::to_string(dropped) + " message(s) of " + base_topic +
                            " before or after what every other topic covers were left out");
    }
  }
  if (base.size() < 2) {
    throw std::runtime_error(bag.path() + ": the topics overlap in " + std::to_string(base.size()) +
                             " row(s), a log needs at least 2");
  }
  const int64_t t0 = base.front();
  table.t.resize(base.size());
  for (size_t k = 0; k < base.size(); ++k) {
    table.t[k] = static_cast<double>(base[k] - t0) / 1e9;  // correctly rounded
  }
  table.notes.push_back("t = 0 at " + std::to_string(t0) + " ns since the epoch (the first row" +
                        (base_topic.empty() ? "" : ", a message of " + base_topic) + ")");
  auto in_segment = [&](double t) {
    return (!options.t_begin || t >= *options.t_begin) && (!options.t_end || t <= *options.t_end);
  };

  for (auto& [name, topic] : topics) {
    const int64_t median = MedianPeriod(topic.times);
    const int64_t max_gap = options.bag_max_gap
                                ? static_cast<int64_t>(std::llround(*options.bag_max_gap * 1e9))
                                : 3 * median;
    // Rate changes, for the notes.
    int64_t shortest = INT64_MAX, longest = 0;
    for (size_t i = 1; i < topic.times.size(); ++i) {
      shortest = std::min(shortest, topic.times[i] - topic.times[i - 1]);
      longest = std::max(longest, topic.times[i] - topic.times[i - 1]);
    }
    std::string names;
    for (const auto& field : topic.fields) names += (names.empty() ? "" : ", ") + field.first;
    std::string note = names + " from " + name + " (" + std::to_string(topic.times.size()) +
                       " messages, " + FormatSignificant(Hz(median), 6) + " Hz, " +
                       (topic.header_time ? "header stamps" : "receive times") + ")";
    if (2 * shortest < median || 2 * longest > 3 * median) {
      note += "; rate changes: periods from " +
              FormatSignificant(static_cast<double>(shortest) * 1e-9, 6) + " to " +
              FormatSignificant(static_cast<double>(longest) * 1e-9, 6) + " s";
    }
    size_t exact = 0;
    int64_t held_longest = 0;
    double held_at = 0;
    std::vector<std::vector<double>> columns(topic.fields.size(), std::vector<double>(base.size()));
    size_t j = 0;  // last sample with time <= base[k]
    for (size_t k = 0; k < base.size(); ++k) {
      while (j + 1 < topic.times.size() && topic.times[j + 1] <= base[k]) ++j;
      const int64_t tj = topic.times[j];
      if (tj == base[k]) ++exact;
      if (topic.command) {
        // Zero-order hold: the last command received at or before the row.
        for (size_t f = 0; f < columns.size(); ++f) columns[f][k] = topic.values[f][j];
        if (base[k] - tj > held_longest && in_segment(table.t[k])) {
          held_longest = base[k] - tj;
          held_at = table.t[k];
        }
        continue;
      }
      if (tj == base[k] || j + 1 == topic.times.size()) {
        for (size_t f = 0; f < columns.size(); ++f) columns[f][k] = topic.values[f][j];
        continue;
      }
      const int64_t gap = topic.times[j + 1] - tj;
      if (gap > max_gap && in_segment(table.t[k])) {
        throw std::runtime_error(
            bag.path() + ": topic " + name + " has a gap of " +
            FormatSignificant(static_cast<double>(gap) * 1e-9, 6) + " s (no message between t = " +
            FormatSignificant(static_cast<double>(tj - t0) * 1e-9, 6) + " and " +
            FormatSignificant(static_cast<double>(topic.times[j + 1] - t0) * 1e-9, 6) +
            " s), more than the " + FormatSignificant(static_cast<double>(max_gap) * 1e-9, 6) +
            " s " + (options.bag_max_gap ? "--max-gap" : "(3 median periods)") +
            " phri interpolates across; leave it out with --segment, or allow it with "
            "--max-gap S");
      }
      const double w = static_cast<double>(base[k] - tj) / static_cast<double>(gap);
      for (size_t f = 0; f < columns.size(); ++f) {
        columns[f][k] = (1 - w) * topic.values[f][j] + w * topic.values[f][j + 1];
      }
    }
    if (topic.command) {
      note += "; held";
      if (held_longest > 3 * median && median > 0) {
        note += " (up to " + FormatSignificant(static_cast<double>(held_longest) * 1e-9, 6) +
                " s at t = " + FormatSignificant(held_at, 6) + " s without a new command)";
      }
    } else if (exact == base.size()) {
      note += "; on the rows' own times";
    } else {
      note += "; interpolated linearly at " + std::to_string(base.size() - exact) + " of " +
              std::to_string(base.size()) + " rows";
    }
    table.notes.push_back(note);
    for (size_t f = 0; f < columns.size(); ++f) {
      table.signals[topic.fields[f].first] = std::move(columns[f]);
    }
  }
  for (const auto& s : plan) table.origin[s.name] = s.Describe();
  return table;
}

namespace {

class BagLogReader final : public LogReader {
 public:
  BagLogReader(const std::string& path, const DatasetLoadOptions& options)
      : path_(path),
        options_(options),
        bag_(Bag::Open(path)),
        plan_(PlanBagSignals(*bag_, options)) {}

  std::set<std::string> Signals() const override {
    std::set<std::string> have;
    for (const auto& source : plan_) have.insert(source.name);
    return have;
  }
  std::string MissingSignalsError(const std::vector<std::string>& missing) const override {
    std::string topics;
    for (const auto& topic : bag_->topics()) {
      topics += (topics.empty() ? "" : ", ") + topic.name + " (" + topic.type +
                (FindRosMessageType(topic.type) == nullptr ? ", which phri cannot decode" : "") +
                ")";
    }
    return path_ + ": no topic for " + internal::Join(missing) + " (the bag has " +
           (topics.empty() ? std::string("no topics") : topics) +
           "); map them with --map NAME=/topic:field, e.g. "
           "--map u=/odom:twist.twist.linear.x";
  }
  RawLog Read() override {
    BagTable table = ReadBagSignals(*bag_, plan_, options_);
    RawLog raw;
    raw.path = path_;
    raw.time = RawColumn{"t", "", std::move(table.t)};
    for (auto& [name, values] : table.signals) {
      raw.columns.push_back(RawColumn{name, table.origin.at(name), std::move(values)});
    }
    for (const auto& note : bag_->notes()) raw.notes.push_back(note);
    for (auto& note : table.notes) raw.notes.push_back(std::move(note));
    bag_.reset();  // closed once read
    return raw;
  }

  std::string Element(const RawColumn& column, size_t k,
                      const std::vector<double>& t) const override {
    return path_ + ": " + column.source + " (for '" + column.name +
           "') at t = " + internal::Num(t[k]) + " s";
  }
  std::string TimeNotIncreasing(const RawColumn& /*time*/, size_t k) const override {
    return path_ + ": the message times are not strictly increasing at row " + std::to_string(k);
  }

 private:
  std::string path_;
  const DatasetLoadOptions& options_;
  std::optional<Bag> bag_;
  std::vector<BagSignalSource> plan_;
};

}  // namespace

std::unique_ptr<LogReader> OpenBagLog(const std::string& path, const DatasetLoadOptions& options) {
  return std::make_unique<BagLogReader>(path, options);
}

}  // namespace phri
