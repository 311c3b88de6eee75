// XCDR1 (plain CDR) of the bus messages, field by field in the IDL order. One visit() per type
// serves both directions: the encoder and the decoder are "archives" with the same calls.
#include "twistmocap/bus/cdr.hpp"

#include <bit>
#include <concepts>
#include <cstring>
#include <type_traits>

#include "twistmocap/bus/error.hpp"

namespace twistmocap::bus::cdr {

namespace {

constexpr std::byte kCdrBe{0x00}, kCdrLe{0x01};  // second byte of the encapsulation id

template <class M, class T>
concept Is = std::same_as<std::remove_const_t<M>, T>;

// Largest valid value of each enum carried as an octet.
constexpr std::uint8_t enum_max(FusionState) { return 4; }
constexpr std::uint8_t enum_max(CalibrationPose) { return 3; }
constexpr std::uint8_t enum_max(SegmentCalibrationStatus) { return 3; }
constexpr std::uint8_t enum_max(CommandKind) { return 5; }

template <class T>
constexpr bool is_primitive = std::is_arithmetic_v<T>;

[[noreturn]] void throw_beyond_bound(std::size_t n, std::size_t max) {
  throw BusError("CDR: a sequence of " + std::to_string(n) + " elements, beyond its bound " + std::to_string(max));
}

class Encoder {
 public:
  explicit Encoder(std::vector<std::byte>& out) : out_(out), base_(out.size() + 4) {
    const std::byte header[4] = {std::byte{0}, kCdrLe, std::byte{0}, std::byte{0}};
    out_.insert(out_.end(), header, header + 4);
  }
  template <class T>
    requires is_primitive<T>
  void operator()(const T& v) {
    align(sizeof(T));
    static_assert(std::endian::native == std::endian::little, "the encoder writes the host's order");
    const auto* p = reinterpret_cast<const std::byte*>(&v);
    out_.insert(out_.end(), p, p + sizeof(T));
  }
  template <class E>
    requires std::is_enum_v<E>
  void operator()(const E& v) {
    (*this)(static_cast<std::uint8_t>(v));
  }
  void operator()(const std::string& s) {
    (*this)(static_cast<std::uint32_t>(s.size() + 1));  // the length counts the NUL
    const auto* p = reinterpret_cast<const std::byte*>(s.data());
    out_.insert(out_.end(), p, p + s.size());
    out_.push_back(std::byte{0});
  }
  template <class T>
  void operator()(const std::vector<T>& v) {
    (*this)(static_cast<std::uint32_t>(v.size()));
    for (const T& e : v) visit(*this, e);
  }
  template <class T, std::size_t N>
  void operator()(const std::array<T, N>& a) {
    for (const T& e : a) visit(*this, e);
  }
  /// sequence<T, max>: a longer one has no wire form.
  template <class T>
  void bounded(const std::vector<T>& v, std::size_t max) {
    if (v.size() > max) throw_beyond_bound(v.size(), max);
    (*this)(v);
  }

 private:
  void align(std::size_t n) {
    const std::size_t at = out_.size() - base_;
    out_.resize(out_.size() + ((n - at % n) % n), std::byte{0});
  }
  std::vector<std::byte>& out_;
  std::size_t base_;  // alignment is relative to the byte after the encapsulation header
};

class Decoder {
 public:
  explicit Decoder(std::span<const std::byte> b) : b_(b) {
    if (b.size() < 4) throw BusError("CDR: " + std::to_string(b.size()) + " bytes, shorter than the encapsulation header");
    if (b[0] != std::byte{0} || (b[1] != kCdrLe && b[1] != kCdrBe))
      throw BusError("CDR: unknown encapsulation " + std::to_string(std::to_integer<int>(b[0])) + "," +
                     std::to_string(std::to_integer<int>(b[1])) + " (only plain CDR, big or little endian)");
    swap_ = (b[1] == kCdrBe) != (std::endian::native == std::endian::big);
    pos_ = 4;
  }
  template <class T>
    requires is_primitive<T>
  void operator()(T& v) {
    align(sizeof(T));
    need(sizeof(T), "a field");
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    if constexpr (sizeof(T) > 1) {
      if (swap_) v = byteswap(v);
    }
  }
  void operator()(bool& v) {
    std::uint8_t o = 0;
    (*this)(o);
    v = o != 0;
  }
  template <class E>
    requires std::is_enum_v<E>
  void operator()(E& v) {
    std::uint8_t o = 0;
    (*this)(o);
    if (o > enum_max(E{})) throw BusError("CDR: enum value " + std::to_string(o) + " out of range");
    v = static_cast<E>(o);
  }
  void operator()(std::string& s) {
    std::uint32_t n = 0;
    (*this)(n);
    need(n, "a string");
    const auto* p = reinterpret_cast<const char*>(b_.data() + pos_);
    s.assign(p, n > 0 && p[n - 1] == '\0' ? n - 1 : n);
    pos_ += n;
  }
  template <class T>
  void operator()(std::vector<T>& v) {
    std::uint32_t n = 0;
    (*this)(n);
    need(n, "a sequence");  // every element takes at least one byte: no huge allocation
    v.clear();
    v.resize(n);
    for (T& e : v) visit(*this, e);
  }
  template <class T, std::size_t N>
  void operator()(std::array<T, N>& a) {
    for (T& e : a) visit(*this, e);
  }
  /// sequence<T, max>: the length is checked before any element is read.
  template <class T>
  void bounded(std::vector<T>& v, std::size_t max) {
    const std::size_t at = pos_;
    std::uint32_t n = 0;
    (*this)(n);
    if (n > max) throw_beyond_bound(n, max);
    pos_ = at;
    (*this)(v);
  }
  /// A writer may pad the payload to a multiple of 4 (Fast DDS does): up to 3 bytes left over.
  void finish() const {
    if (b_.size() - pos_ > 3)
      throw BusError("CDR: " + std::to_string(b_.size() - pos_) + " bytes left after the message (a layout mismatch)");
  }

 private:
  template <class T>
  static T byteswap(T v) {
    using U = std::conditional_t<sizeof(T) == 2, std::uint16_t, std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>;
    U u;
    std::memcpy(&u, &v, sizeof u);
    U r = 0;
    for (std::size_t i = 0; i < sizeof(U); ++i) r = static_cast<U>((r << 8) | ((u >> (8 * i)) & 0xFFu));
    std::memcpy(&v, &r, sizeof v);
    return v;
  }
  void align(std::size_t n) {
    const std::size_t at = pos_ - 4;
    const std::size_t pad = (n - at % n) % n;
    need(pad, "alignment");
    pos_ += pad;
  }
  void need(std::size_t n, const char* what) const {
    if (n > b_.size() - pos_)
      throw BusError("CDR: buffer ends at byte " + std::to_string(b_.size()) + " inside " + what + " (" +
                     std::to_string(n) + " bytes needed at byte " + std::to_string(pos_) + ")");
  }
  std::span<const std::byte> b_;
  std::size_t pos_ = 0;
  bool swap_ = false;
};

// ---- field order: idl/*.idl and idl/ros2/**/*.idl ----------------------------------------

template <class Ar, class T>
  requires(is_primitive<std::remove_const_t<T>> || std::is_enum_v<std::remove_const_t<T>> ||
           Is<T, std::string>)
void visit(Ar& ar, T& v) {
  ar(v);
}

template <class Ar> void visit(Ar& ar, Is<Quaternion> auto& q) { ar(q.w); ar(q.x); ar(q.y); ar(q.z); }
template <class Ar> void visit(Ar& ar, Is<Vector3> auto& v) { ar(v.x); ar(v.y); ar(v.z); }

template <class Ar>
void visit(Ar& ar, Is<ImuSample> auto& m) {
  ar(m.subject_id); ar(m.sensor_id); ar(m.sequence_number); ar(m.sensor_stamp_ns); ar(m.publish_stamp_ns);
  visit(ar, m.earth_R_sensor);
  ar(m.filter_flags); ar(m.has_gyro); ar(m.has_acc); ar(m.has_mag);
  visit(ar, m.gyro_rad_s); visit(ar, m.acc_m_s2); visit(ar, m.mag_uT);
}

// sequence<ImuSample, 32>: the bound is part of the type; neither side goes past it.
template <class Ar>
void visit(Ar& ar, Is<ImuHubSample> auto& m) {
  ar(m.subject_id); ar(m.hub_id); ar(m.sequence_number); ar(m.publish_stamp_ns);
  ar.bounded(m.samples, kMaxHubSamples);
}

template <class Ar>
void visit(Ar& ar, Is<SegmentPose> auto& s) {
  visit(ar, s.world_p_segment); visit(ar, s.world_R_segment); ar(s.valid); ar(s.stale);
}

template <class Ar>
void visit(Ar& ar, Is<JointState> auto& j) {
  visit(ar, j.world_p_joint); ar(j.position_valid);
  ar(j.isb_first_deg); ar(j.isb_second_deg); ar(j.isb_third_deg); ar(j.isb_gimbal_lock); ar(j.isb_valid);
  ar(j.inter_segment_deg); ar(j.inter_segment_valid);
  ar(j.twist_angle_deg); visit(ar, j.twist_axis); ar(j.twist_valid);
}

template <class Ar>
void visit(Ar& ar, Is<Skeleton> auto& m) {
  ar(m.subject_id); ar(m.source_id); ar(m.frame_sequence); ar(m.frame_stamp_ns);
  ar(m.oldest_sensor_stamp_ns); ar(m.newest_sensor_stamp_ns); ar(m.first_sample_publish_stamp_ns);
  ar(m.completing_sample_publish_stamp_ns);
  ar(m.fusion_publish_stamp_ns); ar(m.fusion_state); ar(m.calibrated);
  ar(m.segments); ar(m.joints);
}

template <class Ar>
void visit(Ar& ar, Is<SegmentCalibration> auto& s) {
  ar(s.sensor_id); ar(s.status); visit(ar, s.sensor_R_segment); visit(ar, s.world_R_earth);
}

template <class Ar>
void visit(Ar& ar, Is<Calibration> auto& m) {
  ar(m.subject_id); ar(m.source_id); ar(m.sequence_number); ar(m.stamp_ns); ar(m.pose); ar(m.segments);
}

template <class Ar>
void visit(Ar& ar, Is<Command> auto& m) {
  ar(m.subject_id); ar(m.source_id); ar(m.sequence_number); ar(m.stamp_ns); ar(m.kind); ar(m.hold_s);
}

template <class Ar>
void visit(Ar& ar, Is<SensorHealth> auto& s) {
  ar(s.sensor_id); ar(s.present); ar(s.received); ar(s.accepted); ar(s.rejected_nan); ar(s.rejected_non_unit);
  ar(s.rejected_sequence); ar(s.rejected_future_stamp); ar(s.deadline_missed); ar(s.stale); ar(s.alive);
  ar(s.filter_flags); ar(s.last_sensor_stamp_ns);
}

template <class Ar>
void visit(Ar& ar, Is<Status> auto& m) {
  ar(m.subject_id); ar(m.source_id); ar(m.stamp_ns); ar(m.fusion_state); ar(m.frames_published);
  ar(m.frames_incomplete); ar(m.rejected_unknown_sensor); ar(m.sensors);
}

// ROS quaternions are x, y, z, w on the wire (geometry_msgs/Quaternion).
template <class Ar> void visit_ros(Ar& ar, Is<Quaternion> auto& q) { ar(q.x); ar(q.y); ar(q.z); ar(q.w); }

template <class Ar> void visit(Ar& ar, Is<ros2::Time> auto& t) { ar(t.sec); ar(t.nanosec); }
template <class Ar> void visit(Ar& ar, Is<ros2::Header> auto& h) { visit(ar, h.stamp); ar(h.frame_id); }

template <class Ar>
void visit(Ar& ar, Is<ros2::TransformStamped> auto& t) {
  visit(ar, t.header); ar(t.child_frame_id); visit(ar, t.transform.translation); visit_ros(ar, t.transform.rotation);
}

template <class Ar> void visit(Ar& ar, Is<ros2::TFMessage> auto& m) { ar(m.transforms); }

template <class Ar>
void visit(Ar& ar, Is<ros2::JointState> auto& m) {
  visit(ar, m.header); ar(m.name); ar(m.position); ar(m.velocity); ar(m.effort);
}

template <class Ar>
void visit(Ar& ar, Is<ros2::Imu> auto& m) {
  visit(ar, m.header);
  visit_ros(ar, m.orientation); ar(m.orientation_covariance);
  visit(ar, m.angular_velocity); ar(m.angular_velocity_covariance);
  visit(ar, m.linear_acceleration); ar(m.linear_acceleration_covariance);
}

template <class Ar> void visit(Ar& ar, Is<ros2::String> auto& m) { ar(m.data); }

// ---- ros2msg schemas ---------------------------------------------------------------------

struct Definition {
  std::string_view name;  // "pkg/msg/Type"
  std::string_view text;
};

constexpr Definition kTime{"builtin_interfaces/msg/Time", "int32 sec\nuint32 nanosec\n"};
constexpr Definition kHeader{"std_msgs/msg/Header", "builtin_interfaces/Time stamp\nstring frame_id\n"};
constexpr Definition kRosVector3{"geometry_msgs/msg/Vector3", "float64 x\nfloat64 y\nfloat64 z\n"};
constexpr Definition kRosQuaternion{"geometry_msgs/msg/Quaternion",
                                    "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n"};
constexpr Definition kTransform{"geometry_msgs/msg/Transform", "Vector3 translation\nQuaternion rotation\n"};
constexpr Definition kTransformStamped{"geometry_msgs/msg/TransformStamped",
                                       "std_msgs/Header header\nstring child_frame_id\nTransform transform\n"};
constexpr Definition kTFMessage{"tf2_msgs/msg/TFMessage", "geometry_msgs/TransformStamped[] transforms\n"};
constexpr Definition kRosJointState{"sensor_msgs/msg/JointState",
                                    "std_msgs/Header header\n\nstring[] name\nfloat64[] position\n"
                                    "float64[] velocity\nfloat64[] effort\n"};
constexpr Definition kImu{"sensor_msgs/msg/Imu",
                          "std_msgs/Header header\n\n"
                          "geometry_msgs/Quaternion orientation\nfloat64[9] orientation_covariance\n\n"
                          "geometry_msgs/Vector3 angular_velocity\nfloat64[9] angular_velocity_covariance\n\n"
                          "geometry_msgs/Vector3 linear_acceleration\nfloat64[9] linear_acceleration_covariance\n"};
constexpr Definition kString{"std_msgs/msg/String", "string data\n"};

// Ours: package twistmocap_msgs, field names of idl/ in lower case (ROS 2 field names are
// [a-z][a-z0-9_]*: earth_R_sensor → earth_r_sensor, mag_uT → mag_ut), enums as uint8, types
// fully qualified. The names do not change a byte of the CDR.
constexpr Definition kQuaternion{"twistmocap_msgs/msg/Quaternion", "float64 w\nfloat64 x\nfloat64 y\nfloat64 z\n"};
constexpr Definition kVector3{"twistmocap_msgs/msg/Vector3", "float64 x\nfloat64 y\nfloat64 z\n"};
constexpr Definition kImuSample{
    "twistmocap_msgs/msg/ImuSample",
    "# twistmocap/imu: one orientation sample of one sensor (idl/ImuSample.idl)\n"
    "uint32 subject_id\nuint32 sensor_id\nuint64 sequence_number\n"
    "int64 sensor_stamp_ns\nint64 publish_stamp_ns\n"
    "twistmocap_msgs/Quaternion earth_r_sensor\n"
    "uint32 filter_flags\nbool has_gyro\nbool has_acc\nbool has_mag\n"
    "twistmocap_msgs/Vector3 gyro_rad_s\ntwistmocap_msgs/Vector3 acc_m_s2\ntwistmocap_msgs/Vector3 mag_ut\n"};
constexpr Definition kImuHubSample{
    "twistmocap_msgs/msg/ImuHubSample",
    "# twistmocap/imu_hub: every sensor of one hub at one instant (idl/ImuHubSample.idl)\n"
    "uint32 subject_id\nuint32 hub_id\nuint64 sequence_number\nint64 publish_stamp_ns\n"
    "twistmocap_msgs/ImuSample[<=32] samples\n"};
// IDL SegmentPose / JointState; JointAngles so that it is never taken for sensor_msgs/JointState.
constexpr Definition kSegmentPose{"twistmocap_msgs/msg/SegmentPose",
                                  "twistmocap_msgs/Vector3 world_p_segment\ntwistmocap_msgs/Quaternion world_r_segment\n"
                                  "bool valid\nbool stale\n"};
constexpr Definition kJointAngles{"twistmocap_msgs/msg/JointAngles",
                                  "twistmocap_msgs/Vector3 world_p_joint\nbool position_valid\n"
                                  "float64 isb_first_deg\nfloat64 isb_second_deg\nfloat64 isb_third_deg\n"
                                  "bool isb_gimbal_lock\nbool isb_valid\n"
                                  "float64 inter_segment_deg\nbool inter_segment_valid\n"
                                  "float64 twist_angle_deg\ntwistmocap_msgs/Vector3 twist_axis\nbool twist_valid\n"};
constexpr Definition kSkeleton{"twistmocap_msgs/msg/Skeleton",
                               "# twistmocap/skeleton: one fused full-body frame (idl/Skeleton.idl)\n"
                               "uint32 subject_id\nuint32 source_id\nuint64 frame_sequence\nint64 frame_stamp_ns\n"
                               "int64 oldest_sensor_stamp_ns\nint64 newest_sensor_stamp_ns\n"
                               "int64 first_sample_publish_stamp_ns\nint64 completing_sample_publish_stamp_ns\n"
                               "int64 fusion_publish_stamp_ns\n"
                               "uint8 fusion_state\nbool calibrated\n"
                               "twistmocap_msgs/SegmentPose[15] segments\ntwistmocap_msgs/JointAngles[14] joints\n"};
constexpr Definition kSegmentCalibration{"twistmocap_msgs/msg/SegmentCalibration",
                                         "uint32 sensor_id\nuint8 status\n"
                                         "twistmocap_msgs/Quaternion sensor_r_segment\n"
                                         "twistmocap_msgs/Quaternion world_r_earth\n"};
constexpr Definition kCalibration{"twistmocap_msgs/msg/Calibration",
                                  "# twistmocap/calibration (idl/Calibration.idl)\n"
                                  "uint32 subject_id\nuint32 source_id\nuint64 sequence_number\nint64 stamp_ns\n"
                                  "uint8 pose\ntwistmocap_msgs/SegmentCalibration[15] segments\n"};
constexpr Definition kCommand{"twistmocap_msgs/msg/Command",
                              "# twistmocap/command (idl/Command.idl)\n"
                              "uint32 subject_id\nuint32 source_id\nuint64 sequence_number\nint64 stamp_ns\n"
                              "uint8 kind\nfloat64 hold_s\n"};
constexpr Definition kSensorHealth{"twistmocap_msgs/msg/SensorHealth",
                                   "uint32 sensor_id\nbool present\nuint64 received\nuint64 accepted\n"
                                   "uint64 rejected_nan\nuint64 rejected_non_unit\nuint64 rejected_sequence\n"
                                   "uint64 rejected_future_stamp\nuint32 deadline_missed\nbool stale\nbool alive\n"
                                   "uint32 filter_flags\nint64 last_sensor_stamp_ns\n"};
constexpr Definition kStatus{"twistmocap_msgs/msg/Status",
                             "# twistmocap/status (idl/Status.idl)\n"
                             "uint32 subject_id\nuint32 source_id\nint64 stamp_ns\nuint8 fusion_state\n"
                             "uint64 frames_published\nuint64 frames_incomplete\nuint64 rejected_unknown_sensor\n"
                             "twistmocap_msgs/SensorHealth[15] sensors\n"};

/// The top definition, then each dependency after rosbag2's two-line delimiter, named as the
/// fields refer to it ("MSG: geometry_msgs/Transform": readers match the name exactly).
std::string full_text(const Definition& top, std::initializer_list<Definition> deps) {
  std::string s(top.text);
  for (const Definition& d : deps) {
    const std::size_t msg = d.name.find("/msg/");
    s += std::string(80, '=');
    s += "\nMSG: ";
    s += d.name.substr(0, msg);
    s += '/';
    s += d.name.substr(msg + 5);
    s += '\n';
    s += d.text;
  }
  return s;
}

template <class T>
struct Type;
template <> struct Type<ImuSample> { static constexpr const Definition& top = kImuSample; static std::string text() { return full_text(top, {kQuaternion, kVector3}); } };
template <> struct Type<ImuHubSample> { static constexpr const Definition& top = kImuHubSample; static std::string text() { return full_text(top, {kImuSample, kQuaternion, kVector3}); } };
template <> struct Type<Skeleton> { static constexpr const Definition& top = kSkeleton; static std::string text() { return full_text(top, {kSegmentPose, kJointAngles, kQuaternion, kVector3}); } };
template <> struct Type<Calibration> { static constexpr const Definition& top = kCalibration; static std::string text() { return full_text(top, {kSegmentCalibration, kQuaternion}); } };
template <> struct Type<Command> { static constexpr const Definition& top = kCommand; static std::string text() { return full_text(top, {}); } };
template <> struct Type<Status> { static constexpr const Definition& top = kStatus; static std::string text() { return full_text(top, {kSensorHealth}); } };
template <> struct Type<ros2::TFMessage> { static constexpr const Definition& top = kTFMessage; static std::string text() { return full_text(top, {kTransformStamped, kHeader, kTime, kTransform, kRosVector3, kRosQuaternion}); } };
template <> struct Type<ros2::JointState> { static constexpr const Definition& top = kRosJointState; static std::string text() { return full_text(top, {kHeader, kTime}); } };
template <> struct Type<ros2::String> { static constexpr const Definition& top = kString; static std::string text() { return full_text(top, {}); } };
template <> struct Type<ros2::Imu> { static constexpr const Definition& top = kImu; static std::string text() { return full_text(top, {kHeader, kTime, kRosQuaternion, kRosVector3}); } };

}  // namespace

template <class T>
void encode_into(const T& message, std::vector<std::byte>& out) {
  Encoder e(out);
  visit(e, message);
}

template <class T>
std::vector<std::byte> encode(const T& message) {
  std::vector<std::byte> out;
  encode_into(message, out);
  return out;
}

template <class T>
T decode(std::span<const std::byte> bytes) {
  Decoder d(bytes);
  T m{};
  visit(d, m);
  d.finish();
  return m;
}

template <class T>
std::string_view schema_name() {
  return Type<T>::top.name;
}

template <class T>
const std::string& schema_text() {
  static const std::string text = Type<T>::text();
  return text;
}

#define TWISTMOCAP_CDR_TYPE(T)                                                     \
  template std::vector<std::byte> encode<T>(const T&);                            \
  template void encode_into<T>(const T&, std::vector<std::byte>&);                \
  template T decode<T>(std::span<const std::byte>);                               \
  template std::string_view schema_name<T>();                                     \
  template const std::string& schema_text<T>();
TWISTMOCAP_CDR_TYPE(ImuSample)
TWISTMOCAP_CDR_TYPE(ImuHubSample)
TWISTMOCAP_CDR_TYPE(Skeleton)
TWISTMOCAP_CDR_TYPE(Calibration)
TWISTMOCAP_CDR_TYPE(Command)
TWISTMOCAP_CDR_TYPE(Status)
TWISTMOCAP_CDR_TYPE(ros2::TFMessage)
TWISTMOCAP_CDR_TYPE(ros2::JointState)
TWISTMOCAP_CDR_TYPE(ros2::String)
TWISTMOCAP_CDR_TYPE(ros2::Imu)
#undef TWISTMOCAP_CDR_TYPE

}  // namespace twistmocap::bus::cdr
