// twistmocap/imu_hub (ImuHubSample: a bounded sequence of ImuSample structs) between real
// participants on loopback, every vendor pair (Fast DDS and Cyclone, both directions): exact
// values of 15-, 1- and 32-element hub samples, the (subject, hub) key in deadline and dispose
// events, the bound refused by both writers, and the bytes each vendor's writer puts on the wire
// equal to bus::cdr::encode (taken raw by a plain Cyclone reader, as cdr_wire_test.cpp does for
// the other types).

#include <gtest/gtest.h>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <iostream>
#include <optional>

#include "ImuHubSample.h"
#include "cdr_test_values.hpp"
#include "dds_test_support.hpp"
#include "twistmocap/bus/cdr.hpp"
#include "twistmocap/bus/error.hpp"

namespace twistmocap::bus::test {
namespace {

/// Hub sample i of a run: `sensors` elements, every field distinct per i and element.
ImuHubSample hub_sample(std::uint32_t subject, std::uint32_t hub, int i, std::size_t sensors) {
  ImuHubSample h = make_imu_hub_sample(1 + i % 7, sensors);
  h.subject_id = subject;
  h.hub_id = hub;
  h.sequence_number = 5000 + static_cast<std::uint64_t>(i);
  for (auto& s : h.samples) {
    s.subject_id = subject;
    s.sequence_number += static_cast<std::uint64_t>(i);
  }
  return h;
}

TEST(HubTopic, NamesAndQosAreTheIdlsAndTheImuStreams) {
  EXPECT_EQ(topic_name(Topic::ImuHub), "twistmocap/imu_hub");
  EXPECT_EQ(type_name(Topic::ImuHub), twistmocap_msg_ImuHubSample_desc.m_typename);  // what idlc derives
  EXPECT_EQ(type_name(Topic::ImuHub), "twistmocap::msg::ImuHubSample");
  EXPECT_FALSE(is_ros2(Topic::ImuHub));
  EXPECT_EQ(TopicTraits<ImuHubSample>::writer_qos, TopicTraits<ImuSample>::writer_qos);
  EXPECT_EQ(TopicTraits<ImuHubSample>::reader_qos, TopicTraits<ImuSample>::reader_qos);
}

class Hub : public testing::TestWithParam<VendorPair> {
 protected:
  struct Link {
    std::unique_ptr<Participant> writer_side, reader_side;
    Collector<ImuHubSample> got;
    std::unique_ptr<Reader<ImuHubSample>> reader;
    std::unique_ptr<Writer<ImuHubSample>> writer;
  };
  std::unique_ptr<Link> link(const std::string& base, std::optional<QosProfile> reader_qos = std::nullopt) {
    const auto topic = unique_topic(base);
    auto l = std::make_unique<Link>();
    l->writer_side = make_participant(loopback(GetParam().writer, "hub_writer"));
    l->reader_side = make_participant(loopback(GetParam().reader, "hub_reader"));
    l->reader = l->reader_side->make_reader<ImuHubSample>(l->got.options(topic, reader_qos));
    l->writer = l->writer_side->make_writer<ImuHubSample>(writer_options(topic));
    return l;
  }
};

TEST_P(Hub, FifteenSensorHubSamplesArriveWithEqualValues) {
  auto l = link("hub15");
  ASSERT_TRUE(publish_until<ImuHubSample>(*l->writer, l->got, [](int i) { return hub_sample(9, 4, i, 15); },
                                          at_least(5)));
  // Best effort may drop some; every one that arrived equals the one written, element by element.
  const auto got = l->got.samples();
  for (const auto& h : got) {
    const int i = static_cast<int>(h.sequence_number - 5000);
    ASSERT_EQ(h.samples.size(), 15u);
    EXPECT_EQ(h, hub_sample(9, 4, i, 15)) << "hub sequence " << h.sequence_number;
  }
}

// The bound itself and the smallest hub: the sequence length is honoured both ways.
TEST_P(Hub, OneAndThirtyTwoElementsArriveWithEqualValues) {
  for (std::size_t n : {std::size_t{1}, kMaxHubSamples}) {
    SCOPED_TRACE(n);
    auto l = link("hub_n");
    ASSERT_TRUE(publish_until<ImuHubSample>(*l->writer, l->got, [n](int i) { return hub_sample(2, 1, i, n); },
                                            at_least(2)));
    for (const auto& h : l->got.samples())
      EXPECT_EQ(h, hub_sample(2, 1, static_cast<int>(h.sequence_number - 5000), n));
  }
}

TEST_P(Hub, WriterRefusesMoreThanTheBound) {
  auto l = link("hub_bound");
  EXPECT_FALSE(l->writer->write(hub_sample(2, 1, 0, kMaxHubSamples + 1)));
  // And the writer still works after the refusal.
  ASSERT_TRUE(publish_until<ImuHubSample>(*l->writer, l->got, [](int i) { return hub_sample(2, 1, i, 3); },
                                          at_least(1)));
  for (const auto& h : l->got.samples()) EXPECT_EQ(h.samples.size(), 3u);
}

TEST_P(Hub, DeadlineAndDisposeNameSubjectAndHub) {
  // A reader that requests the writers' 50 ms deadline (ours do not: QosProfile::ImuStreamReader).
  auto l = link("hub_events", QosProfile::ImuStream);
  ASSERT_TRUE(publish_until<ImuHubSample>(*l->writer, l->got,
                                          [](int i) { return hub_sample(0x11223344, 0x55667788, i, 15); },
                                          at_least(2)));
  // Silent but alive: the reader's 50 ms deadline fires for the hub instance.
  EXPECT_TRUE(l->got.wait_event(ReaderEventKind::DeadlineMissed, kTimeout, [](const ReaderEvent& e) {
    return e.key.subject_id == 0x11223344u && e.key.sensor_id == 0x55667788u;
  }));
  auto disposed = [](const std::vector<ImuHubSample>&, const std::vector<ReaderEvent>& events) {
    for (const auto& e : events)
      if (e.kind == ReaderEventKind::InstanceDisposed && e.key.subject_id == 0x11223344u &&
          e.key.sensor_id == 0x55667788u)
        return true;
    return false;
  };
  bool seen = false;
  for (int i = 0; i < 50 && !seen; ++i) {  // best effort: repeat until seen
    l->writer->dispose({0x11223344, 0x55667788});
    seen = l->got.wait_until(disposed, 100ms);
  }
  EXPECT_TRUE(seen);
}

INSTANTIATE_TEST_SUITE_P(SameVendor, Hub,
                         testing::Values(VendorPair{Vendor::FastDds, Vendor::FastDds},
                                         VendorPair{Vendor::Cyclone, Vendor::Cyclone}),
                         vendor_pair_name);
INSTANTIATE_TEST_SUITE_P(CrossVendor, Hub,
                         testing::Values(VendorPair{Vendor::FastDds, Vendor::Cyclone},
                                         VendorPair{Vendor::Cyclone, Vendor::FastDds}),
                         vendor_pair_name);

// ---- the bytes on the wire -----------------------------------------------------------------

/// A plain Cyclone reader (generated descriptor, no bus) that hands out serialized samples.
/// Joins the Cyclone domain of a bus participant of this process (its loopback configuration).
class RawHubReader {
 public:
  explicit RawHubReader(const std::string& topic) {
    participant_ = dds_create_participant(kDomain, nullptr, nullptr);
    EXPECT_GT(participant_, 0) << dds_strretcode(participant_);
    const dds_entity_t t =
        dds_create_topic(participant_, &twistmocap_msg_ImuHubSample_desc, topic.c_str(), nullptr, nullptr);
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
  RawHubReader(const RawHubReader&) = delete;
  RawHubReader& operator=(const RawHubReader&) = delete;
  ~RawHubReader() { dds_delete(participant_); }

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

class HubWire : public testing::TestWithParam<Vendor> {};

// Both vendors' writers put exactly cdr::encode's bytes on the wire (the recorder's MCAP holds
// those), except: up to 3 trailing pad bytes, and alignment gaps Fast CDR leaves unwritten (we
// write zeros there; every field byte is then checked by decoding the wire bytes back).
TEST_P(HubWire, BytesEqualTheCodec) {
  const Vendor vendor = GetParam();
  // The raw reader joins the Cyclone domain a bus participant made (loopback configuration);
  // without one it would make its own, with Cyclone's default (network) configuration.
  auto cyclone = make_participant(loopback(Vendor::Cyclone, "hub_wire_domain"));
  auto participant = vendor == Vendor::Cyclone ? std::move(cyclone) : make_participant(loopback(vendor, "hub_wire"));
  const std::string topic = unique_topic("hub_wire");
  RawHubReader raw(topic);
  WriterOptions wo;
  wo.topic_name = topic;
  wo.qos = QosProfile::Ros2Reliable;  // reliable: the raw reader's QoS
  auto writer = participant->make_writer<ImuHubSample>(wo);
  for (const ImuHubSample& value : {make_imu_hub_sample(1, 15), make_imu_hub_sample(2, 15)}) {
    const auto ours = cdr::encode(value);
    std::optional<std::vector<std::byte>> wire;
    const auto deadline = std::chrono::steady_clock::now() + kTimeout;
    while (!wire && std::chrono::steady_clock::now() < deadline) {
      ASSERT_TRUE(writer->write(value));
      for (auto got = raw.take(DDS_MSECS(200)); got; got = raw.take(0)) {
        ImuHubSample decoded;
        try {
          decoded = cdr::decode<ImuHubSample>(*got);
        } catch (const BusError& e) {
          FAIL() << "the wire bytes do not decode: " << e.what();
        }
        if (decoded == value) {
          wire = std::move(got);
          break;
        }
      }
    }
    ASSERT_TRUE(wire) << "no sample within " << kTimeout.count() << " s";
    ASSERT_GE(wire->size(), ours.size());
    EXPECT_LE(wire->size() - ours.size(), 3u);
    EXPECT_EQ((*wire)[1], ours[1]);  // CDR little endian
    std::size_t unset_gaps = 0;
    for (std::size_t i = 4; i < ours.size(); ++i) {
      if ((*wire)[i] == ours[i]) continue;
      EXPECT_EQ(ours[i], std::byte{0}) << "payload byte " << i << " differs";
      EXPECT_EQ(vendor, Vendor::FastDds) << "Cyclone zeroes its alignment gaps; byte " << i << " differs";
      ++unset_gaps;
    }
    std::cout << name(vendor) << " ImuHubSample (15): " << ours.size() << " bytes, wire " << wire->size()
              << ", gap bytes not zeroed " << unset_gaps << "\n";
  }
}

INSTANTIATE_TEST_SUITE_P(Writers, HubWire, testing::Values(Vendor::FastDds, Vendor::Cyclone),
                         [](const testing::TestParamInfo<Vendor>& i) { return std::string(name(i.param)); });

}  // namespace
}  // namespace twistmocap::bus::test
