// The vendor-free CDR codec (bus/cdr.hpp): round trips of every type, bytes laid out by hand
// from the IDL, big-endian input, malformed input, and the ros2msg schema texts checked for
// completeness by a small parser of the test's own. That the bytes equal what Fast DDS and
// Cyclone serialize is cdr_wire_test.cpp.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <set>
#include <sstream>

#include "cdr_test_values.hpp"
#include "twistmocap/bus/cdr.hpp"
#include "twistmocap/bus/error.hpp"

namespace twistmocap::bus {
namespace {

using test::sample_values;

template <class T>
class CdrRoundTrip : public ::testing::Test {};
using CdrTypes = ::testing::Types<ImuSample, ImuHubSample, Skeleton, Calibration, Command, Status, ros2::TFMessage,
                                  ros2::JointState, ros2::String, ros2::Imu>;
TYPED_TEST_SUITE(CdrRoundTrip, CdrTypes);

TYPED_TEST(CdrRoundTrip, DecodeOfEncodeIsIdentity) {
  for (const TypeParam& m : sample_values<TypeParam>()) {
    const auto bytes = cdr::encode(m);
    ASSERT_GE(bytes.size(), 4u);
    EXPECT_EQ(std::to_integer<int>(bytes[0]), 0);  // CDR_LE, options 0
    EXPECT_EQ(std::to_integer<int>(bytes[1]), 1);
    EXPECT_EQ(std::to_integer<int>(bytes[2]), 0);
    EXPECT_EQ(std::to_integer<int>(bytes[3]), 0);
    EXPECT_EQ(cdr::decode<TypeParam>(bytes), m);
  }
}

TYPED_TEST(CdrRoundTrip, EncodeIntoAppends) {
  const TypeParam m = sample_values<TypeParam>().back();
  std::vector<std::byte> out{std::byte{0xAB}, std::byte{0xCD}, std::byte{0xEF}};
  cdr::encode_into(m, out);
  const auto alone = cdr::encode(m);
  ASSERT_EQ(out.size(), alone.size() + 3);
  EXPECT_TRUE(std::equal(alone.begin(), alone.end(), out.begin() + 3));  // alignment from the header, not the buffer
}

TYPED_TEST(CdrRoundTrip, EveryShorterBufferIsRefused) {
  const auto bytes = cdr::encode(sample_values<TypeParam>().back());
  for (std::size_t n = 0; n < bytes.size(); ++n)
    EXPECT_THROW(cdr::decode<TypeParam>(std::span(bytes).first(n)), BusError) << n << " of " << bytes.size();
}

TYPED_TEST(CdrRoundTrip, PaddingToFourIsAcceptedMoreIsALayoutMismatch) {
  const TypeParam m = sample_values<TypeParam>().back();
  auto bytes = cdr::encode(m);
  while (bytes.size() % 4 != 0) bytes.push_back(std::byte{0});
  EXPECT_EQ(cdr::decode<TypeParam>(bytes), m);
  bytes.resize(bytes.size() + 4, std::byte{0});
  EXPECT_THROW(cdr::decode<TypeParam>(bytes), BusError);
}

// ---- bytes by hand, from idl/*.idl ----------------------------------------------------------

struct Bytes {
  std::vector<std::byte> b{std::byte{0}, std::byte{1}, std::byte{0}, std::byte{0}};
  template <class T>
  void put(T v, std::size_t at) {  // at: payload offset (after the 4-byte header)
    if (b.size() < 4 + at + sizeof(T)) b.resize(4 + at + sizeof(T), std::byte{0});
    std::memcpy(b.data() + 4 + at, &v, sizeof v);
  }
};

TEST(Cdr, CommandLaidOutAsTheIdlSays) {
  Command c;
  c.subject_id = 7;
  c.source_id = 0x01020304;
  c.sequence_number = 99;
  c.stamp_ns = -5;
  c.kind = CommandKind::ReZeroHeading;
  c.hold_s = 2.5;
  Bytes e;
  e.put<std::uint32_t>(7, 0);
  e.put<std::uint32_t>(0x01020304, 4);
  e.put<std::uint64_t>(99, 8);
  e.put<std::int64_t>(-5, 16);
  e.put<std::uint8_t>(3, 24);
  e.put<double>(2.5, 32);  // octet at 24, then padding to the double's 8-byte alignment
  EXPECT_EQ(cdr::encode(c), e.b);
}

TEST(Cdr, ImuSampleLaidOutAsTheIdlSays) {
  const ImuSample s = sample_values<ImuSample>().back();
  Bytes e;
  e.put(s.subject_id, 0);
  e.put(s.sensor_id, 4);
  e.put(s.sequence_number, 8);
  e.put(s.sensor_stamp_ns, 16);
  e.put(s.publish_stamp_ns, 24);
  e.put(s.earth_R_sensor.w, 32);
  e.put(s.earth_R_sensor.x, 40);
  e.put(s.earth_R_sensor.y, 48);
  e.put(s.earth_R_sensor.z, 56);
  e.put(s.filter_flags, 64);
  e.put<std::uint8_t>(s.has_gyro, 68);
  e.put<std::uint8_t>(s.has_acc, 69);
  e.put<std::uint8_t>(s.has_mag, 70);
  const Vector3* v[] = {&s.gyro_rad_s, &s.acc_m_s2, &s.mag_uT};
  for (std::size_t i = 0; i < 3; ++i) {
    e.put(v[i]->x, 72 + 24 * i);
    e.put(v[i]->y, 80 + 24 * i);
    e.put(v[i]->z, 88 + 24 * i);
  }
  EXPECT_EQ(cdr::encode(s), e.b);
  EXPECT_EQ(e.b.size(), 148u);
}

// The hub's elements are ImuSamples aligned from where they fall: the first starts at 28 (after
// the sequence length) and pads 4 bytes before its uint64, every later one starts 8-aligned.
TEST(Cdr, ImuHubSampleLaidOutAsTheIdlSays) {
  const ImuHubSample h = test::make_imu_hub_sample(3, 2);
  Bytes e;
  e.put(h.subject_id, 0);
  e.put(h.hub_id, 4);
  e.put(h.sequence_number, 8);
  e.put(h.publish_stamp_ns, 16);
  e.put<std::uint32_t>(2, 24);
  const std::size_t starts[] = {28, 176};
  for (std::size_t k = 0; k < 2; ++k) {
    const ImuSample& s = h.samples[k];
    const std::size_t a = starts[k];
    const std::size_t b = k == 0 ? 40 : 184;  // the element's first 8-aligned field
    e.put(s.subject_id, a);
    e.put(s.sensor_id, a + 4);
    e.put(s.sequence_number, b);
    e.put(s.sensor_stamp_ns, b + 8);
    e.put(s.publish_stamp_ns, b + 16);
    e.put(s.earth_R_sensor.w, b + 24);
    e.put(s.earth_R_sensor.x, b + 32);
    e.put(s.earth_R_sensor.y, b + 40);
    e.put(s.earth_R_sensor.z, b + 48);
    e.put(s.filter_flags, b + 56);
    e.put<std::uint8_t>(s.has_gyro, b + 60);
    e.put<std::uint8_t>(s.has_acc, b + 61);
    e.put<std::uint8_t>(s.has_mag, b + 62);
    const Vector3* v[] = {&s.gyro_rad_s, &s.acc_m_s2, &s.mag_uT};
    for (std::size_t i = 0; i < 3; ++i) {
      e.put(v[i]->x, b + 64 + 24 * i);
      e.put(v[i]->y, b + 72 + 24 * i);
      e.put(v[i]->z, b + 80 + 24 * i);
    }
  }
  EXPECT_EQ(cdr::encode(h), e.b);
  EXPECT_EQ(e.b.size(), 4u + 176 + 144);
}

// sequence<ImuSample, 32>: 32 elements are fine, 33 have no wire form and are not decoded either.
TEST(Cdr, ImuHubSampleBeyondItsBoundIsABusError) {
  ImuHubSample h = test::make_imu_hub_sample(1, kMaxHubSamples);
  EXPECT_EQ(cdr::decode<ImuHubSample>(cdr::encode(h)), h);
  const auto at_bound = cdr::encode(h);
  h.samples.push_back(h.samples.back());
  EXPECT_THROW(cdr::encode(h), BusError);
  // The same bytes with one element more and the count raised: refused at the count.
  auto over = at_bound;
  const auto one = cdr::encode(test::make_imu_hub_sample(1, 1));
  const std::size_t element_bytes = 144;
  over.insert(over.end(), one.end() - static_cast<std::ptrdiff_t>(element_bytes), one.end());
  const std::uint32_t n = kMaxHubSamples + 1;
  std::memcpy(over.data() + 4 + 24, &n, 4);
  try {
    cdr::decode<ImuHubSample>(over);
    ADD_FAILURE() << "33 elements decoded";
  } catch (const BusError& e) {
    EXPECT_NE(std::string(e.what()).find("beyond its bound 32"), std::string::npos) << e.what();
  }
}

TEST(Cdr, RosTransformQuaternionIsXyzwAndStringsCountTheirNul) {
  ros2::TFMessage m;
  ros2::TransformStamped t;
  t.header.stamp = {12, 34};
  t.header.frame_id = "ab";
  t.child_frame_id = "c";
  t.transform.translation = {1, 2, 3};
  t.transform.rotation = {0.5, 0.1, 0.2, 0.3};  // w x y z
  m.transforms = {t};
  Bytes e;
  e.put<std::uint32_t>(1, 0);  // sequence length
  e.put<std::int32_t>(12, 4);
  e.put<std::uint32_t>(34, 8);
  e.put<std::uint32_t>(3, 12);  // "ab\0"
  e.put<char>('a', 16);
  e.put<char>('b', 17);
  e.put<char>(0, 18);
  e.put<std::uint32_t>(2, 20);  // "c\0" (aligned from 19 to 20)
  e.put<char>('c', 24);
  e.put<char>(0, 25);
  const double d[] = {1, 2, 3, 0.1, 0.2, 0.3, 0.5};  // translation, then x y z w
  for (std::size_t i = 0; i < 7; ++i) e.put(d[i], 32 + 8 * i);
  EXPECT_EQ(cdr::encode(m), e.b);
}

TEST(Cdr, BigEndianInputIsDecoded) {
  const Command expected = sample_values<Command>().back();
  auto le = cdr::encode(expected);
  // Swap every field by hand: u32 u32 u64 i64 u8 (pad) f64.
  std::vector<std::byte> be(le.size());
  be[1] = std::byte{0};  // CDR_BE
  auto swap = [&](std::size_t at, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) be[4 + at + i] = le[4 + at + n - 1 - i];
  };
  swap(0, 4);
  swap(4, 4);
  swap(8, 8);
  swap(16, 8);
  swap(24, 1);
  swap(32, 8);
  EXPECT_EQ(cdr::decode<Command>(be), expected);
}

TEST(Cdr, MalformedInputIsABusError) {
  auto error_of = [](auto f) -> std::string {
    try {
      f();
    } catch (const BusError& e) {
      return e.what();
    }
    return "";
  };
  // Unknown encapsulations: parameter-list CDR, XCDR2.
  for (const int id : {2, 3, 6, 7, 0x10}) {
    auto b = cdr::encode(sample_values<Command>().back());
    b[1] = std::byte{static_cast<unsigned char>(id)};
    EXPECT_NE(error_of([&] { cdr::decode<Command>(b); }).find("unknown encapsulation"), std::string::npos) << id;
  }
  // Enum out of range.
  auto cmd = cdr::encode(sample_values<Command>().back());
  cmd[4 + 24] = std::byte{6};
  EXPECT_NE(error_of([&] { cdr::decode<Command>(cmd); }).find("enum value 6"), std::string::npos);
  // A string length beyond the buffer.
  ros2::String s{"hello"};
  auto str = cdr::encode(s);
  const std::uint32_t huge = 1000;
  std::memcpy(str.data() + 4, &huge, 4);
  EXPECT_NE(error_of([&] { cdr::decode<ros2::String>(str); }).find("inside a string"), std::string::npos);
  // A sequence count of 4 billion: refused before any allocation.
  auto tf = cdr::encode(ros2::TFMessage{});
  const std::uint32_t many = 0xFFFFFFFFu;
  std::memcpy(tf.data() + 4, &many, 4);
  EXPECT_NE(error_of([&] { cdr::decode<ros2::TFMessage>(tf); }).find("inside a sequence"), std::string::npos);
}

// ---- ros2msg schemas -------------------------------------------------------------------------

const std::set<std::string> kPrimitives{"bool", "byte", "char", "int8", "uint8", "int16", "uint16", "int32",
                                        "uint32", "int64", "uint64", "float32", "float64", "string", "wstring"};

struct Parsed {
  std::map<std::string, std::vector<std::pair<std::string, std::string>>> types;  // name → (type, field)
  std::string top;
};

// Splits a rosbag2-style text at its "===…\nMSG: pkg/msg/T" delimiters; fields as (type, name).
Parsed parse(const std::string& text, const std::string& top) {
  Parsed p;
  p.top = top;
  std::istringstream in(text);
  std::string line, current = top;
  p.types[current];
  while (std::getline(in, line)) {
    if (line == std::string(80, '=')) {
      std::getline(in, line);
      EXPECT_EQ(line.rfind("MSG: ", 0), 0u) << line;
      current = line.substr(5);
      EXPECT_EQ(p.types.count(current), 0u) << "defined twice: " << current;
      p.types[current];
      continue;
    }
    if (line.empty() || line[0] == '#') continue;
    std::istringstream f(line);
    std::string type, name;
    f >> type >> name;
    EXPECT_FALSE(name.empty()) << line;
    p.types[current].emplace_back(type, name);
  }
  return p;
}

// "pkg/Type", "Type" (same package as `context`) → "pkg/Type"; arrays stripped.
std::string resolve(std::string type, const std::string& context) {
  type = type.substr(0, type.find('['));
  if (kPrimitives.count(type) || type.find('/') != std::string::npos) return type;
  return context.substr(0, context.find('/')) + "/" + type;
}

// ROS 2 field names (rosidl, and the readers that check them): [a-z], then [a-z0-9] with single _.
bool ros2_field_name(const std::string& n) {
  if (n.empty() || n[0] < 'a' || n[0] > 'z' || n.back() == '_' || n.find("__") != std::string::npos) return false;
  return std::all_of(n.begin(), n.end(), [](char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_'; });
}

template <class T>
void expect_complete(const std::vector<std::string>& fields) {
  std::string name(cdr::schema_name<T>());
  name.erase(name.find("/msg/"), 4);  // the "pkg/Type" the fields and MSG: lines use
  const Parsed p = parse(cdr::schema_text<T>(), name);
  std::set<std::string> used{name};
  for (const auto& [type_name, list] : p.types)
    for (const auto& [type, field] : list) {
      EXPECT_TRUE(ros2_field_name(field)) << name << ": field name " << field;
      const std::string r = resolve(type, type_name);
      if (kPrimitives.count(r)) continue;
      EXPECT_EQ(p.types.count(r), 1u) << name << ": " << type << " (" << r << ") is not defined";
      used.insert(r);
    }
  EXPECT_EQ(used.size(), p.types.size()) << name << ": a dependency nothing uses";
  std::vector<std::string> top_fields;
  for (const auto& [type, field] : p.types.at(name)) top_fields.push_back(field);
  EXPECT_EQ(top_fields, fields) << name;
}

TEST(CdrSchema, EveryTypeIsDefinedAndTheFieldsAreTheIdls) {
  expect_complete<ImuSample>({"subject_id", "sensor_id", "sequence_number", "sensor_stamp_ns", "publish_stamp_ns",
                              "earth_r_sensor", "filter_flags", "has_gyro", "has_acc", "has_mag", "gyro_rad_s",
                              "acc_m_s2", "mag_ut"});
  expect_complete<ImuHubSample>({"subject_id", "hub_id", "sequence_number", "publish_stamp_ns", "samples"});
  expect_complete<Skeleton>({"subject_id", "source_id", "frame_sequence", "frame_stamp_ns", "oldest_sensor_stamp_ns",
                             "newest_sensor_stamp_ns", "first_sample_publish_stamp_ns", "completing_sample_publish_stamp_ns",
                             "fusion_publish_stamp_ns",
                             "fusion_state", "calibrated", "segments", "joints"});
  expect_complete<Calibration>({"subject_id", "source_id", "sequence_number", "stamp_ns", "pose", "segments"});
  expect_complete<Command>({"subject_id", "source_id", "sequence_number", "stamp_ns", "kind", "hold_s"});
  expect_complete<Status>({"subject_id", "source_id", "stamp_ns", "fusion_state", "frames_published",
                           "frames_incomplete", "rejected_unknown_sensor", "sensors"});
  expect_complete<ros2::TFMessage>({"transforms"});
  expect_complete<ros2::JointState>({"header", "name", "position", "velocity", "effort"});
  expect_complete<ros2::String>({"data"});
  expect_complete<ros2::Imu>({"header", "orientation", "orientation_covariance", "angular_velocity",
                              "angular_velocity_covariance", "linear_acceleration",
                              "linear_acceleration_covariance"});
}

TEST(CdrSchema, NamesAndFixedArrays) {
  EXPECT_EQ(cdr::schema_name<ImuSample>(), "twistmocap_msgs/msg/ImuSample");
  EXPECT_EQ(cdr::schema_name<Status>(), "twistmocap_msgs/msg/Status");
  EXPECT_EQ(cdr::schema_name<ImuHubSample>(), "twistmocap_msgs/msg/ImuHubSample");
  EXPECT_NE(cdr::schema_text<ImuHubSample>().find("twistmocap_msgs/ImuSample[<=32] samples\n"), std::string::npos);
  EXPECT_NE(cdr::schema_text<ImuHubSample>().find("\nMSG: twistmocap_msgs/ImuSample\n"), std::string::npos);
  EXPECT_EQ(cdr::schema_name<ros2::TFMessage>(), "tf2_msgs/msg/TFMessage");
  EXPECT_EQ(cdr::schema_name<ros2::JointState>(), "sensor_msgs/msg/JointState");
  EXPECT_EQ(cdr::schema_name<ros2::String>(), "std_msgs/msg/String");
  EXPECT_EQ(cdr::schema_name<ros2::Imu>(), "sensor_msgs/msg/Imu");
  const std::string& sk = cdr::schema_text<Skeleton>();
  EXPECT_NE(sk.find("twistmocap_msgs/SegmentPose[15] segments\n"), std::string::npos);
  EXPECT_NE(sk.find("twistmocap_msgs/JointAngles[14] joints\n"), std::string::npos);
  EXPECT_NE(sk.find("\nMSG: twistmocap_msgs/JointAngles\n"), std::string::npos);
  EXPECT_NE(sk.find("uint8 fusion_state\n"), std::string::npos);
  EXPECT_NE(cdr::schema_text<Status>().find("twistmocap_msgs/SensorHealth[15] sensors\n"), std::string::npos);
  EXPECT_NE(cdr::schema_text<ros2::Imu>().find("float64[9] orientation_covariance\n"), std::string::npos);
}

}  // namespace
}  // namespace twistmocap::bus
