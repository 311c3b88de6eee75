// The fusion's scale-out rule (FusionNodeParams::imu_partition, docs/scale-out.md), on a fake
// bus (no DDS, manual clock): every fusion sees every Command (the Command topic stays in the
// default partition), so a partitioned fusion adopts a subject from its samples or its
// `subjects` list only — never from a Command alone, which would make two fusions answer it.
// Without a partition the behaviour is as before (a Command creates the subject). The reader
// options the fusion asks for are checked too: IMU in its partition, everything else default.

#include <gtest/gtest.h>

#include "support/fake_participant.hpp"
#include "twistmocap/core/body/sensor_map.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/nodes/fusion_node.hpp"

namespace twistmocap::nodes {
namespace {

/// Records the partition of every endpoint made (the fake bus itself ignores partitions).
class RecordingParticipant final : public bus::Participant {
 public:
  bus::Vendor vendor() const override { return inner.vendor(); }
  int domain_id() const override { return 0; }
  const std::string& name() const override { return inner.name(); }

  test::FakeParticipant inner;
  std::map<std::string, std::string> writer_partitions, reader_partitions;  // type name → partition

 protected:
#define TWISTMOCAP_RECORD(T)                                                                              \
  std::unique_ptr<bus::Writer<bus::T>> create_writer(const bus::WriterOptions& o, bus::TypeTag<bus::T>) \
      override {                                                                                         \
    writer_partitions[#T] = o.partition;                                                                 \
    return static_cast<bus::Participant&>(inner).make_writer<bus::T>(o);                                 \
  }                                                                                                      \
  std::unique_ptr<bus::Reader<bus::T>> create_reader(const bus::ReaderOptions<bus::T>& o,               \
                                                     bus::TypeTag<bus::T>) override {                    \
    reader_partitions[#T] = o.partition;                                                                 \
    return static_cast<bus::Participant&>(inner).make_reader<bus::T>(o);                                 \
  }
  TWISTMOCAP_RECORD(ImuSample)
  TWISTMOCAP_RECORD(ImuHubSample)
  TWISTMOCAP_RECORD(Skeleton)
  TWISTMOCAP_RECORD(Calibration)
  TWISTMOCAP_RECORD(Command)
  TWISTMOCAP_RECORD(Status)
  TWISTMOCAP_RECORD(ros2::TFMessage)
  TWISTMOCAP_RECORD(ros2::JointState)
  TWISTMOCAP_RECORD(ros2::String)
  TWISTMOCAP_RECORD(ros2::Imu)
#undef TWISTMOCAP_RECORD
};

struct Rig {
  RecordingParticipant bus;
  std::int64_t now = 10'000'000'000;
  FusionNode node;
  std::uint64_t seq = 0;

  explicit Rig(FusionNodeParams p)
      : node(bus, make_body_model(1.75), default_sensor_map(), std::move(p), [this] { return now; }) {}

  void command(std::uint32_t subject) {
    bus::Command c;
    c.subject_id = subject;
    c.source_id = 9;
    c.sequence_number = ++seq;
    c.kind = bus::CommandKind::StartNPoseCalibration;
    bus.inner.deliver(c);
    node.spin_once();
  }
  void sample(std::uint32_t subject) {
    bus::ImuSample s;
    s.subject_id = subject;
    s.sensor_id = 1;  // mapped in the default sensor map
    s.sequence_number = ++seq;
    s.sensor_stamp_ns = s.publish_stamp_ns = now;
    s.earth_R_sensor = {1.0, 0.0, 0.0, 0.0};
    s.filter_flags = bus::filter_flag::initialized;
    bus.inner.deliver(s);
    node.spin_once();
  }
  bool has_subject(std::uint32_t subject) { return node.counters().subjects.contains(subject); }
  std::size_t status_for(std::uint32_t subject) {
    std::size_t n = 0;
    for (const auto& s : bus.inner.written<bus::Status>()) n += s.subject_id == subject ? 1 : 0;
    return n;
  }
};

FusionNodeParams partitioned(std::vector<std::uint32_t> subjects = {}) {
  FusionNodeParams p;
  p.source_id = 2;
  p.imu_partition = "ward-b";
  p.subjects = std::move(subjects);
  return p;
}

TEST(FusionPartitionRule, OnlyTheImuReaderIsInThePartition) {
  ASSERT_TRUE(default_sensor_map().segment_of(1).has_value());
  Rig rig(partitioned());
  EXPECT_EQ(rig.bus.reader_partitions.at("ImuSample"), "ward-b");
  EXPECT_EQ(rig.bus.reader_partitions.at("Command"), "");
  for (const char* out : {"Skeleton", "Calibration", "Status"}) EXPECT_EQ(rig.bus.writer_partitions.at(out), "") << out;
}

TEST(FusionPartitionRule, ACommandAloneDoesNotAdoptASubject) {
  Rig rig(partitioned());
  rig.command(7);
  rig.now += 1'000'000'000;
  rig.node.spin_once();
  EXPECT_FALSE(rig.has_subject(7));
  EXPECT_EQ(rig.status_for(7), 0u);  // no answer to another fusion's subject
  EXPECT_TRUE(rig.bus.inner.written<bus::Calibration>().empty());
}

TEST(FusionPartitionRule, ASubjectFromItsSamplesTakesCommands) {
  Rig rig(partitioned());
  rig.sample(8);
  ASSERT_TRUE(rig.has_subject(8));
  rig.command(8);
  rig.command(7);
  EXPECT_TRUE(rig.has_subject(8));
  EXPECT_FALSE(rig.has_subject(7));
  EXPECT_EQ(rig.status_for(7), 0u);
}

TEST(FusionPartitionRule, AListedSubjectIsAdoptedFromACommand) {
  Rig rig(partitioned({7}));
  rig.command(7);
  EXPECT_TRUE(rig.has_subject(7));
  rig.command(6);  // not listed: not served at all
  EXPECT_FALSE(rig.has_subject(6));
}

TEST(FusionPartitionRule, WithoutAPartitionACommandStillCreatesTheSubject) {
  FusionNodeParams p;
  p.source_id = 1;
  Rig rig(p);
  EXPECT_EQ(rig.bus.reader_partitions.at("ImuSample"), "");
  rig.command(7);
  EXPECT_TRUE(rig.has_subject(7));
}

}  // namespace
}  // namespace twistmocap::nodes
