// The vendor-neutral half of the bus: option parsing and validation, the QoS table.
#include <gtest/gtest.h>

#include <cstdlib>

#include "twistmocap/bus/error.hpp"
#include "twistmocap/bus/options.hpp"
#include "twistmocap/bus/qos.hpp"
#include "twistmocap/bus/topics.hpp"

namespace twistmocap::bus {
namespace {

using namespace std::chrono_literals;

TEST(BusOptions, ParsesVendorNamesAndRejectsOthers) {
  EXPECT_EQ(parse_vendor("fastdds"), Vendor::FastDds);
  EXPECT_EQ(parse_vendor("FastRTPS"), Vendor::FastDds);
  EXPECT_EQ(parse_vendor("cyclone"), Vendor::Cyclone);
  EXPECT_EQ(parse_vendor("CycloneDDS"), Vendor::Cyclone);
  try {
    parse_vendor("opendds");
    FAIL() << "no error";
  } catch (const BusError& e) {
    EXPECT_NE(std::string(e.what()).find("expected fastdds or cyclone"), std::string::npos);
  }
  EXPECT_EQ(parse_vendor(name(Vendor::Cyclone)), Vendor::Cyclone);
}

TEST(BusOptions, DefaultVendorFollowsEnvironment) {
  ::setenv("TWISTMOCAP_DDS", "cyclone", 1);
  EXPECT_EQ(default_vendor(), Vendor::Cyclone);
  ::setenv("TWISTMOCAP_DDS", "bogus", 1);
  EXPECT_THROW(default_vendor(), BusError);
  ::unsetenv("TWISTMOCAP_DDS");
  EXPECT_EQ(default_vendor(), Vendor::FastDds);
}

TEST(BusOptions, ParsesDiscovery) {
  EXPECT_EQ(parse_discovery("localhost"), Discovery::Localhost);
  EXPECT_EQ(parse_discovery("Subnet"), Discovery::Subnet);
  EXPECT_EQ(parse_discovery("peers"), Discovery::Peers);
  EXPECT_THROW(parse_discovery("multicast"), BusError);
}

TEST(BusOptions, ValidateRejectsInconsistentCombinations) {
  BusOptions o;
  EXPECT_NO_THROW(validate(o));
  o.domain_id = 233;
  EXPECT_THROW(validate(o), BusError);
  o.domain_id = -1;
  EXPECT_THROW(validate(o), BusError);
  o = {};
  o.discovery = Discovery::Subnet;
  EXPECT_THROW(validate(o), BusError);  // needs an interface
  o.interface_address = "10.0.0.1";
  EXPECT_NO_THROW(validate(o));
  o.interface_address = "10.0.0";
  EXPECT_THROW(validate(o), BusError);
  o = {};
  o.discovery = Discovery::Peers;
  EXPECT_THROW(validate(o), BusError);  // needs a peer
  o.peers = {"10.0.0.2", "imu-node-3.local"};
  EXPECT_NO_THROW(validate(o));
  o.peers = {"10.0.0.2\"/><Evil"};
  EXPECT_THROW(validate(o), BusError);  // would break the XML fragment
  o = {};
  o.name = "a b";
  EXPECT_THROW(validate(o), BusError);
}

TEST(QosTable, MatchesDesignSection3) {
  const QosSpec imu = qos_spec(QosProfile::ImuStream);
  EXPECT_EQ(imu.reliability, Reliability::BestEffort);
  EXPECT_EQ(imu.history_depth, 4);
  EXPECT_EQ(imu.deadline, std::optional<std::chrono::nanoseconds>(50ms));
  EXPECT_EQ(imu.liveliness_lease, std::optional<std::chrono::nanoseconds>(1s));
  EXPECT_EQ(imu.durability, Durability::Volatile);
  // Our readers request no deadline (Fast DDS's per-sample cost); all else as the writers'.
  QosSpec imu_reader = qos_spec(QosProfile::ImuStreamReader);
  EXPECT_EQ(imu_reader.deadline, std::nullopt);
  imu_reader.deadline = imu.deadline;
  EXPECT_EQ(imu_reader, imu);
  EXPECT_EQ(TopicTraits<ImuSample>::reader_qos, QosProfile::ImuStreamReader);

  const QosSpec sk = qos_spec(QosProfile::SkeletonWriter);
  EXPECT_EQ(sk.reliability, Reliability::Reliable);
  EXPECT_EQ(sk.history_depth, 40);
  EXPECT_EQ(sk.ownership, Ownership::Exclusive);
  // Readers must request exclusive ownership too, or they never match the writer.
  EXPECT_EQ(qos_spec(QosProfile::SkeletonBestEffort).ownership, Ownership::Exclusive);
  EXPECT_EQ(qos_spec(QosProfile::SkeletonBestEffort).reliability, Reliability::BestEffort);
  EXPECT_EQ(qos_spec(QosProfile::SkeletonReliable).ownership, Ownership::Exclusive);

  const QosSpec cal = qos_spec(QosProfile::CalibrationLatched);
  EXPECT_EQ(cal.reliability, Reliability::Reliable);
  EXPECT_EQ(cal.durability, Durability::TransientLocal);
  EXPECT_EQ(cal.history_depth, 1);
  EXPECT_EQ(qos_spec(QosProfile::CommandQueue).reliability, Reliability::Reliable);
  EXPECT_EQ(qos_spec(QosProfile::StatusLatched).durability, Durability::TransientLocal);
}

TEST(QosTable, NamesRoundTrip) {
  for (auto p : {QosProfile::ImuStream, QosProfile::ImuStreamReader, QosProfile::SkeletonWriter, QosProfile::SkeletonBestEffort,
                 QosProfile::SkeletonReliable, QosProfile::CalibrationLatched, QosProfile::CommandQueue,
                 QosProfile::StatusLatched}) {
    EXPECT_EQ(qos_profile_from_name(name(p)), p) << name(p);
  }
  EXPECT_EQ(qos_profile_from_name("nope"), std::nullopt);
}

TEST(Topics, NamesAndTypeNames) {
  EXPECT_EQ(topic_name(Topic::Imu), "twistmocap/imu");
  EXPECT_EQ(topic_name(Topic::Skeleton), "twistmocap/skeleton");
  EXPECT_EQ(type_name(Topic::Calibration), "twistmocap::msg::Calibration");
  EXPECT_EQ(TopicTraits<Skeleton>::topic, Topic::Skeleton);
  EXPECT_EQ(TopicTraits<Skeleton>::writer_qos, QosProfile::SkeletonWriter);
}

}  // namespace
}  // namespace twistmocap::bus
