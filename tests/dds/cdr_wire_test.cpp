// bus::cdr against the real wire: each type written through our bus by Fast DDS and by Cyclone
// (loopback, this executable's own domain) is taken raw (dds_takecdr: the serialized bytes as
// they arrived) by a plain Cyclone reader built from the generated descriptor, and compared
// byte for byte with cdr::encode of the same value. A writer may pad the payload to a multiple
// of 4 (Cyclone counts them in the encapsulation options): those at most 3 trailing bytes, the
// options and the content of alignment gaps (Fast DDS leaves them unwritten) are the only
// differences allowed; cdr::decode must read the wire bytes back to the value written.

#include <gtest/gtest.h>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <iostream>
#include <optional>

#include "Calibration.h"
#include "Command.h"
#include "ImuSample.h"
#include "Skeleton.h"
#include "Status.h"
#include "cdr_test_values.hpp"
#include "dds_test_support.hpp"
#include "sensor_msgs/msg/Imu.h"
#include "sensor_msgs/msg/JointState.h"
#include "std_msgs/msg/String.h"
#include "tf2_msgs/msg/TFMessage.h"
#include "twistmocap/bus/cdr.hpp"
#include "twistmocap/bus/error.hpp"

namespace twistmocap::bus::test {
namespace {

template <class T> const dds_topic_descriptor_t& descriptor();
template <> const dds_topic_descriptor_t& descriptor<ImuSample>() { return twistmocap_msg_ImuSample_desc; }
template <> const dds_topic_descriptor_t& descriptor<Skeleton>() { return twistmocap_msg_Skeleton_desc; }
template <> const dds_topic_descriptor_t& descriptor<Calibration>() { return twistmocap_msg_Calibration_desc; }
template <> const dds_topic_descriptor_t& descriptor<Command>() { return twistmocap_msg_Command_desc; }
template <> const dds_topic_descriptor_t& descriptor<Status>() { return twistmocap_msg_Status_desc; }
template <> const dds_topic_descriptor_t& descriptor<ros2::TFMessage>() { return tf2_msgs_msg_dds__TFMessage__desc; }
template <> const dds_topic_descriptor_t& descriptor<ros2::JointState>() { return sensor_msgs_msg_dds__JointState__desc; }
template <> const dds_topic_descriptor_t& descriptor<ros2::String>() { return std_msgs_msg_dds__String__desc; }
template <> const dds_topic_descriptor_t& descriptor<ros2::Imu>() { return sensor_msgs_msg_dds__Imu__desc; }

/// A Cyclone reader that hands out serialized samples. Joins the domain our Cyclone
/// participant created (same process), so it has the loopback configuration.
class RawReader {
 public:
  RawReader(const dds_topic_descriptor_t& desc, const std::string& topic) {
    participant_ = dds_create_participant(kDomain, nullptr, nullptr);
    EXPECT_GT(participant_, 0) << dds_strretcode(participant_);
    const dds_entity_t t = dds_create_topic(participant_, &desc, topic.c_str(), nullptr, nullptr);
    EXPECT_GT(t, 0) << dds_strretcode(t);
    dds_qos_t* q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
    dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
    reader_ = dds_create_reader(participant_, t, q, nullptr);
    dds_delete_qos(q);
    EXPECT_GT(reader_, 0) << dds_strretcode(reader_);
    waitset_ = dds_create_waitset(participant_);
    dds_waitset_attach(waitset_, dds_create_readcondition(reader_, DDS_ANY_STATE), 0);
  }
  RawReader(const RawReader&) = delete;
  RawReader& operator=(const RawReader&) = delete;
  ~RawReader() { dds_delete(participant_); }

  /// The next sample's bytes (encapsulation header included), waiting up to `timeout`.
  std::optional<std::vector<std::byte>> take(dds_duration_t timeout) {
    dds_waitset_wait(waitset_, nullptr, 0, timeout);
    struct ddsi_serdata* sd = nullptr;
    dds_sample_info_t info;
    if (dds_takecdr(reader_, &sd, 1, &info, DDS_ANY_STATE) != 1) return std::nullopt;
    std::optional<std::vector<std::byte>> bytes;
    if (info.valid_data) {
      bytes.emplace(ddsi_serdata_size(sd));
      ddsi_serdata_to_ser(sd, 0, bytes->size(), bytes->data());
    }
    ddsi_serdata_unref(sd);
    return bytes;
  }

 private:
  dds_entity_t participant_ = 0, reader_ = 0, waitset_ = 0;
};

class CdrWire : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    cyclone_ = make_participant(loopback(Vendor::Cyclone, "cdr_wire_cyclone")).release();
    fastdds_ = make_participant(loopback(Vendor::FastDds, "cdr_wire_fastdds")).release();
  }
  static void TearDownTestSuite() {
    delete fastdds_;
    delete cyclone_;
  }
  static Participant& participant(Vendor v) { return v == Vendor::Cyclone ? *cyclone_ : *fastdds_; }

  template <class T>
  void expect_wire_equals_codec(Vendor vendor) {
    SCOPED_TRACE(std::string(name(vendor)) + " " + std::string(cdr::schema_name<T>()));
    const std::string topic = unique_topic("cdr_wire");
    RawReader raw(descriptor<T>(), topic);
    WriterOptions wo;
    wo.topic_name = topic;
    wo.qos = QosProfile::Ros2Reliable;  // reliable, volatile, shared: one reader QoS matches every type
    auto writer = participant(vendor).make_writer<T>(wo);
    for (const T& value : {make<T>(1), make<T>(2)}) {
      const auto ours = cdr::encode(value);
      std::optional<std::vector<std::byte>> wire;
      // Written again until it arrives: the writer may not have matched the reader yet.
      const auto deadline = std::chrono::steady_clock::now() + kTimeout;
      while (!wire && std::chrono::steady_clock::now() < deadline) {
        ASSERT_TRUE(writer->write(value));
        for (auto got = raw.take(DDS_MSECS(200)); got; got = raw.take(0)) {
          try {
            if (cdr::decode<T>(*got) == value) wire = std::move(got);
          } catch (const BusError& e) {
            ADD_FAILURE() << "the wire bytes do not decode: " << e.what();
            return;
          }
          if (wire) break;  // earlier repeats of the previous value are skipped above
        }
      }
      ASSERT_TRUE(wire) << "no sample within " << kTimeout.count() << " s";
      const std::size_t pad = wire->size() - ours.size();
      ASSERT_GE(wire->size(), ours.size());
      EXPECT_LE(pad, 3u);
      EXPECT_EQ((*wire)[0], ours[0]);
      EXPECT_EQ((*wire)[1], ours[1]);  // CDR little endian
      // Fast CDR skips alignment gaps without writing them (whatever the buffer held stays);
      // we write zeros. A differing byte is allowed only where ours is such a zero: every field
      // byte is checked by the decode above, which reads the fields where the encoder wrote them.
      std::size_t unset_gaps = 0;
      for (std::size_t i = 4; i < ours.size(); ++i) {
        if ((*wire)[i] == ours[i]) continue;
        EXPECT_EQ(ours[i], std::byte{0}) << "payload byte " << i << " differs";
        EXPECT_EQ(vendor, Vendor::FastDds) << "Cyclone zeroes its alignment gaps; byte " << i << " differs";
        ++unset_gaps;
      }
      for (std::size_t i = ours.size(); i < wire->size(); ++i) {
        if (vendor == Vendor::Cyclone) {
          EXPECT_EQ((*wire)[i], std::byte{0}) << "padding";
        }
      }
      std::cout << name(vendor) << " " << cdr::schema_name<T>() << ": " << ours.size() << " bytes, wire pads "
                << pad << ", options " << std::to_integer<int>((*wire)[2]) << "," << std::to_integer<int>((*wire)[3])
                << ", gap bytes not zeroed " << unset_gaps << "\n";
    }
  }

  template <class T>
  void both_vendors() {
    expect_wire_equals_codec<T>(Vendor::FastDds);
    expect_wire_equals_codec<T>(Vendor::Cyclone);
  }

 private:
  static inline Participant* cyclone_ = nullptr;
  static inline Participant* fastdds_ = nullptr;
};

TEST_F(CdrWire, ImuSample) { both_vendors<ImuSample>(); }
TEST_F(CdrWire, Skeleton) { both_vendors<Skeleton>(); }
TEST_F(CdrWire, Calibration) { both_vendors<Calibration>(); }
TEST_F(CdrWire, Command) { both_vendors<Command>(); }
TEST_F(CdrWire, Status) { both_vendors<Status>(); }
TEST_F(CdrWire, TFMessage) { both_vendors<ros2::TFMessage>(); }
TEST_F(CdrWire, JointState) { both_vendors<ros2::JointState>(); }
TEST_F(CdrWire, String) { both_vendors<ros2::String>(); }
TEST_F(CdrWire, Imu) { both_vendors<ros2::Imu>(); }

}  // namespace
}  // namespace twistmocap::bus::test
