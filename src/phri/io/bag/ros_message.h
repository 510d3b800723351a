// Decoding of the ROS 2 messages phri reads from bags, serialised as CDR (XCDR1, the encoding
// of ROS 2's DDS middlewares), with eProsima Fast CDR, the library ROS 2 itself uses. Each type
// is declared once, as the fields of its .msg definition; a message is decoded into numbers by
// field path ("twist.twist.linear.x"), strings and sequences. Bounded and strict: a length that
// does not fit in the message, bytes left over after the last field (a wrong type), or an
// encoding other than plain CDR is an error that says which.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace phri {

struct RosMessage {
  /// header.stamp in ns since the epoch, for types with a std_msgs/Header.
  std::optional<int64_t> stamp_ns;
  std::vector<double> numbers;  // numeric leaves, in RosMessageType::NumberPaths() order
  std::vector<std::string> strings;
  std::vector<std::vector<double>> sequences;  // fixed arrays and sequences
};

/// Where a field path points in a RosMessage.
struct FieldRef {
  enum class Kind { kNumber, kElement, kString } kind = Kind::kNumber;
  size_t index = 0;    // into numbers, sequences or strings
  size_t element = 0;  // kElement: the element of the sequence
};

class RosMessageType {
 public:
  const std::string& name() const { return name_; }
  bool has_header() const { return has_header_; }

  /// Every numeric path a mapping may name, e.g. "linear.x", "header.stamp.sec",
  /// "pose.pose.orientation.yaw" (derived: the yaw of the quaternion) and, for arrays and
  /// sequences, "ranges[i]".
  std::vector<std::string> NumberPaths() const;

  /// Resolves "twist.linear.x", "ranges[3]" or a string field such as "data". Throws
  /// std::invalid_argument naming the type and listing the valid paths.
  FieldRef Resolve(const std::string& path) const;

  /// Decodes one CDR payload (with its 4-byte encapsulation header). Throws
  /// std::runtime_error saying what is wrong (no offset: the caller adds the topic and record).
  void Decode(std::string_view cdr, RosMessage* out) const;

  /// The numeric value at `ref` (a string field is not a number: nullopt, as is an element
  /// beyond the sequence's length).
  static std::optional<double> Number(const RosMessage& message, const FieldRef& ref);

  enum class Wire {
    kFloat64,
    kFloat32,
    kInt32,
    kUint32,
    kString,
    kStruct,
    kFloat64Array,
    kFloat32Sequence
  };

 private:
  friend const RosMessageType* FindRosMessageType(std::string_view name);
  struct Op {  // one read, in wire order
    Wire kind;
    size_t index;  // into numbers / strings / sequences
    size_t count;  // kFloat64Array: its fixed length
  };
  struct Derived {  // the yaw of the quaternion (x, y, z, w) into numbers[out]
    size_t x, y, z, w, out;
  };
  std::string name_;
  bool has_header_ = false;
  std::vector<Op> ops_;
  std::vector<std::string> number_paths_;
  std::vector<std::string> string_paths_;
  std::vector<std::string> sequence_paths_;
  std::vector<Derived> derived_;
  size_t stamp_sec_ = 0, stamp_nanosec_ = 0;  // indices in numbers when has_header_
};

/// The type named `name` ("nav_msgs/msg/Odometry"), or nullptr when phri cannot decode it.
const RosMessageType* FindRosMessageType(std::string_view name);

/// The names of every type FindRosMessageType knows, for messages.
std::vector<std::string> KnownRosMessageTypes();

}  // namespace phri
