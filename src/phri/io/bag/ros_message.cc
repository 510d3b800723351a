#include "phri/io/bag/ros_message.h"

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>

#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>

namespace phri {
namespace {

using Kind = RosMessageType::Wire;

struct FieldSpec {
  const char* name;
  Kind kind;
  const char* type = nullptr;  // kStruct: the struct's type
  size_t count = 0;            // kFloat64Array: its fixed length
};

// The .msg definitions (ROS 2 Humble … Jazzy; unchanged since Foxy), field by field.
const std::map<std::string, std::vector<FieldSpec>, std::less<>>& Definitions() {
  static const auto* table = new std::map<std::string, std::vector<FieldSpec>, std::less<>>{
      {"builtin_interfaces/msg/Time", {{"sec", Kind::kInt32}, {"nanosec", Kind::kUint32}}},
      {"std_msgs/msg/Header",
       {{"stamp", Kind::kStruct, "builtin_interfaces/msg/Time"}, {"frame_id", Kind::kString}}},
      {"geometry_msgs/msg/Vector3",
       {{"x", Kind::kFloat64}, {"y", Kind::kFloat64}, {"z", Kind::kFloat64}}},
      {"geometry_msgs/msg/Point",
       {{"x", Kind::kFloat64}, {"y", Kind::kFloat64}, {"z", Kind::kFloat64}}},
      {"geometry_msgs/msg/Quaternion",
       {{"x", Kind::kFloat64},
        {"y", Kind::kFloat64},
        {"z", Kind::kFloat64},
        {"w", Kind::kFloat64}}},
      {"geometry_msgs/msg/Pose",
       {{"position", Kind::kStruct, "geometry_msgs/msg/Point"},
        {"orientation", Kind::kStruct, "geometry_msgs/msg/Quaternion"}}},
      {"geometry_msgs/msg/PoseWithCovariance",
       {{"pose", Kind::kStruct, "geometry_msgs/msg/Pose"},
        {"covariance", Kind::kFloat64Array, nullptr, 36}}},
      {"geometry_msgs/msg/Twist",
       {{"linear", Kind::kStruct, "geometry_msgs/msg/Vector3"},
        {"angular", Kind::kStruct, "geometry_msgs/msg/Vector3"}}},
      {"geometry_msgs/msg/TwistWithCovariance",
       {{"twist", Kind::kStruct, "geometry_msgs/msg/Twist"},
        {"covariance", Kind::kFloat64Array, nullptr, 36}}},
      {"geometry_msgs/msg/Wrench",
       {{"force", Kind::kStruct, "geometry_msgs/msg/Vector3"},
        {"torque", Kind::kStruct, "geometry_msgs/msg/Vector3"}}},
      {"geometry_msgs/msg/TwistStamped",
       {{"header", Kind::kStruct, "std_msgs/msg/Header"},
        {"twist", Kind::kStruct, "geometry_msgs/msg/Twist"}}},
      {"geometry_msgs/msg/WrenchStamped",
       {{"header", Kind::kStruct, "std_msgs/msg/Header"},
        {"wrench", Kind::kStruct, "geometry_msgs/msg/Wrench"}}},
      {"nav_msgs/msg/Odometry",
       {{"header", Kind::kStruct, "std_msgs/msg/Header"},
        {"child_frame_id", Kind::kString},
        {"pose", Kind::kStruct, "geometry_msgs/msg/PoseWithCovariance"},
        {"twist", Kind::kStruct, "geometry_msgs/msg/TwistWithCovariance"}}},
      {"sensor_msgs/msg/LaserScan",
       {{"header", Kind::kStruct, "std_msgs/msg/Header"},
        {"angle_min", Kind::kFloat32},
        {"angle_max", Kind::kFloat32},
        {"angle_increment", Kind::kFloat32},
        {"time_increment", Kind::kFloat32},
        {"scan_time", Kind::kFloat32},
        {"range_min", Kind::kFloat32},
        {"range_max", Kind::kFloat32},
        {"ranges", Kind::kFloat32Sequence},
        {"intensities", Kind::kFloat32Sequence}}},
      {"std_msgs/msg/Float64", {{"data", Kind::kFloat64}}},
      {"std_msgs/msg/Float32", {{"data", Kind::kFloat32}}},
      {"std_msgs/msg/String", {{"data", Kind::kString}}},
  };
  return *table;
}

// The message types a bag topic may have (the structs above are their parts).
constexpr const char* kMessageTypes[] = {"geometry_msgs/msg/Twist",
                                         "geometry_msgs/msg/TwistStamped",
                                         "geometry_msgs/msg/WrenchStamped",
                                         "nav_msgs/msg/Odometry",
                                         "sensor_msgs/msg/LaserScan",
                                         "std_msgs/msg/Float64",
                                         "std_msgs/msg/Float32",
                                         "std_msgs/msg/String"};

}  // namespace

const RosMessageType* FindRosMessageType(std::string_view name) {
  static const auto* types = [] {
    auto* built = new std::map<std::string, RosMessageType, std::less<>>;
    for (const char* type_name : kMessageTypes) {
      RosMessageType type;
      type.name_ = type_name;
      std::vector<std::pair<size_t, std::string>> quaternions;  // index of x, path
      // Flattens `struct_name` at `prefix` into ops and paths, in wire order.
      auto flatten = [&](auto&& self, const std::string& struct_name,
                         const std::string& prefix) -> void {
        for (const FieldSpec& field : Definitions().find(struct_name)->second) {
          const std::string path = prefix + field.name;
          switch (field.kind) {
            case Kind::kStruct:
              if (std::string_view(field.type) == "geometry_msgs/msg/Quaternion") {
                quaternions.emplace_back(type.number_paths_.size(), path);
              }
              self(self, field.type, path + ".");
              break;
            case Kind::kString:
              type.ops_.push_back({field.kind, type.string_paths_.size(), 0});
              type.string_paths_.push_back(path);
              break;
            case Kind::kFloat64Array:
            case Kind::kFloat32Sequence:
              type.ops_.push_back({field.kind, type.sequence_paths_.size(), field.count});
              type.sequence_paths_.push_back(path);
              break;
            default:
              if (path == "header.stamp.sec") type.stamp_sec_ = type.number_paths_.size();
              if (path == "header.stamp.nanosec") type.stamp_nanosec_ = type.number_paths_.size();
              type.ops_.push_back({field.kind, type.number_paths_.size(), 0});
              type.number_paths_.push_back(path);
          }
        }
      };
      flatten(flatten, type_name, "");
      type.has_header_ = !type.number_paths_.empty() && type.number_paths_[0] == "header.stamp.sec";
      for (const auto& [x, path] : quaternions) {
        type.derived_.push_back({x, x + 1, x + 2, x + 3, type.number_paths_.size()});
        type.number_paths_.push_back(path + ".yaw");
      }
      built->emplace(type_name, std::move(type));
    }
    return built;
  }();
  const auto it = types->find(name);
  return it == types->end() ? nullptr : &it->second;
}

std::vector<std::string> KnownRosMessageTypes() {
  return {std::begin(kMessageTypes), std::end(kMessageTypes)};
}

std::vector<std::string> RosMessageType::NumberPaths() const {
  std::vector<std::string> paths = number_paths_;
  for (size_t i = 0; i < sequence_paths_.size(); ++i) paths.push_back(sequence_paths_[i] + "[i]");
  return paths;
}

FieldRef RosMessageType::Resolve(const std::string& path) const {
  for (size_t i = 0; i < number_paths_.size(); ++i) {
    if (number_paths_[i] == path) return {FieldRef::Kind::kNumber, i, 0};
  }
  for (size_t i = 0; i < string_paths_.size(); ++i) {
    if (string_paths_[i] == path) return {FieldRef::Kind::kString, i, 0};
  }
  const auto bracket = path.find('[');
  if (bracket != std::string::npos && path.back() == ']') {
    const std::string base = path.substr(0, bracket);
    const std::string digits = path.substr(bracket + 1, path.size() - bracket - 2);
    for (size_t i = 0; i < sequence_paths_.size(); ++i) {
      if (sequence_paths_[i] != base) continue;
      if (digits.empty() || digits.size() > 9 ||
          digits.find_first_not_of("0123456789") != std::string::npos) {
        break;
      }
      return {FieldRef::Kind::kElement, i, static_cast<size_t>(std::stoul(digits))};
    }
  }
  std::string list;
  for (const auto& p : NumberPaths()) list += (list.empty() ? "" : ", ") + p;
  throw std::invalid_argument("'" + path + "' is not a numeric field of " + name_ +
                              " (its fields: " + list + ")");
}

std::optional<double> RosMessageType::Number(const RosMessage& message, const FieldRef& ref) {
  switch (ref.kind) {
    case FieldRef::Kind::kNumber:
      return message.numbers.at(ref.index);
    case FieldRef::Kind::kElement: {
      const auto& sequence = message.sequences.at(ref.index);
      if (ref.element >= sequence.size()) return std::nullopt;
      return sequence[ref.element];
    }
    case FieldRef::Kind::kString:
      return std::nullopt;
  }
  return std::nullopt;
}

void RosMessageType::Decode(std::string_view cdr, RosMessage* out) const {
  if (cdr.size() < 4) {
    throw std::runtime_error(std::to_string(cdr.size()) +
                             " bytes, too short for a CDR encapsulation header (4 bytes)");
  }
  const auto b0 = static_cast<unsigned char>(cdr[0]);
  const auto b1 = static_cast<unsigned char>(cdr[1]);
  if (b0 != 0 || b1 > 1) {
    throw std::runtime_error("CDR encapsulation " + std::to_string(b0) + "," + std::to_string(b1) +
                             " is not plain CDR (expected 0,0 big-endian or 0,1 little-endian; "
                             "parameter lists and XCDR2 are not what ROS 2 writes for these "
                             "types)");
  }
  if (cdr.size() > (uint64_t{64} << 20)) throw std::runtime_error("message over 64 MiB");
  out->numbers.assign(number_paths_.size(), 0.0);
  out->strings.assign(string_paths_.size(), std::string());
  out->sequences.assign(sequence_paths_.size(), std::vector<double>());
  out->stamp_ns.reset();
  // Fast CDR reads from a mutable buffer but does not write to it when deserialising.
  eprosima::fastcdr::FastBuffer buffer(const_cast<char*>(cdr.data()), cdr.size());
  eprosima::fastcdr::Cdr reader(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                                eprosima::fastcdr::Cdr::DDS_CDR);
  const char* field = "encapsulation";
  auto remaining = [&]() { return cdr.size() - reader.getSerializedDataLength(); };
  auto read_length = [&](size_t element_size) {
    uint32_t length = 0;
    reader >> length;
    if (uint64_t{length} * element_size > remaining()) {
      throw std::runtime_error(std::string(field) + ": length " + std::to_string(length) +
                               " needs " + std::to_string(uint64_t{length} * element_size) +
                               " bytes, only " + std::to_string(remaining()) + " remain");
    }
    return length;
  };
  try {
    reader.read_encapsulation();
    for (const Op& op : ops_) {
      switch (op.kind) {
        case Kind::kFloat64: {
          field = number_paths_[op.index].c_str();
          double v;
          reader >> v;
          out->numbers[op.index] = v;
          break;
        }
        case Kind::kFloat32: {
          field = number_paths_[op.index].c_str();
          float v;
          reader >> v;
          out->numbers[op.index] = v;
          break;
        }
        case Kind::kInt32: {
          field = number_paths_[op.index].c_str();
          int32_t v;
          reader >> v;
          out->numbers[op.index] = v;
          break;
        }
        case Kind::kUint32: {
          field = number_paths_[op.index].c_str();
          uint32_t v;
          reader >> v;
          out->numbers[op.index] = v;
          break;
        }
        case Kind::kString: {
          field = string_paths_[op.index].c_str();
          const uint32_t length = read_length(1);
          if (length > 0) {
            // deserializeArray, not jump: Fast CDR 1.0 aligns the next field only after a read.
            std::string& text = out->strings[op.index];
            text.resize(length);
            reader.deserializeArray(text.data(), length);
            if (text.back() != '\0') {
              throw std::runtime_error(std::string(field) +
                                       ": a CDR string must end with a NUL byte");
            }
            text.pop_back();
          }
          break;
        }
        case Kind::kFloat64Array: {
          field = sequence_paths_[op.index].c_str();
          if (op.count * 8 > remaining()) {
            throw std::runtime_error(std::string(field) + ": " + std::to_string(op.count) +
                                     " doubles do not fit in the " + std::to_string(remaining()) +
                                     " bytes that remain");
          }
          auto& values = out->sequences[op.index];
          values.resize(op.count);
          reader.deserializeArray(values.data(), values.size());
          break;
        }
        case Kind::kFloat32Sequence: {
          field = sequence_paths_[op.index].c_str();
          const uint32_t length = read_length(4);
          std::vector<float> values(length);
          if (length > 0) reader.deserializeArray(values.data(), values.size());
          out->sequences[op.index].assign(values.begin(), values.end());
          break;
        }
        default:
          throw std::logic_error("struct op in a flattened type");
      }
    }
  } catch (const eprosima::fastcdr::exception::Exception& e) {
    throw std::runtime_error(std::string("CDR data end inside field ") + field + " of " + name_ +
                             " (" + e.what() + "; " + std::to_string(cdr.size()) +
                             " bytes: truncated, or not a " + name_ + ")");
  }
  // XCDR1 pads a payload to a multiple of 4 bytes; anything longer is not this type.
  if (remaining() > 3) {
    throw std::runtime_error(std::to_string(remaining()) + " bytes left after the last field of " +
                             name_ + " (the message is " + std::to_string(cdr.size()) +
                             " bytes: not a " + name_ + "?)");
  }
  for (const Derived& d : derived_) {
    const auto& n = out->numbers;
    out->numbers[d.out] = std::atan2(2.0 * (n[d.w] * n[d.z] + n[d.x] * n[d.y]),
                                     1.0 - 2.0 * (n[d.y] * n[d.y] + n[d.z] * n[d.z]));
  }
  if (has_header_) {
    out->stamp_ns = static_cast<int64_t>(out->numbers[stamp_sec_]) * 1'000'000'000 +
                    static_cast<int64_t>(out->numbers[stamp_nanosec_]);
  }
}

}  // namespace phri
