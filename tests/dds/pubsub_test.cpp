// Real participants on loopback: values survive the round trip, late joiners get the
// transient-local calibration, dispose and deadline events carry the right key, exclusive
// ownership fails over to the weaker writer. Built twice: same vendor (FF, CC) and
// cross vendor (FC, CF) — TWISTMOCAP_CROSS_VENDOR selects.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "dds_test_support.hpp"
#include "twistmocap/bus/error.hpp"

namespace twistmocap::bus::test {
namespace {

// Every field distinct and non-default, so a swapped or dropped field shows.
ImuSample make_imu(std::uint32_t subject, std::uint32_t sensor, int i) {
  ImuSample s;
  s.subject_id = subject;
  s.sensor_id = sensor;
  s.sequence_number = 1000 + static_cast<std::uint64_t>(i);
  s.sensor_stamp_ns = 123456789012345 + i * 25'000'000LL;
  s.publish_stamp_ns = -987654321 - i;
  const double a = 0.1 * i;
  s.earth_R_sensor = {std::cos(a), std::sin(a) * 0.6, -std::sin(a) * 0.8, 0.0};
  s.filter_flags = filter_flag::bias_converged | filter_flag::mag_used;
  s.has_gyro = true;
  s.has_acc = true;
  s.has_mag = false;
  s.gyro_rad_s = {0.01 * i, -0.02, 0.03};
  s.acc_m_s2 = {0.1, 9.81, -0.3 * i};
  s.mag_uT = {21.5, -4.25, 40.125};
  return s;
}

Skeleton make_skeleton(std::uint32_t subject, std::uint32_t source, int i) {
  Skeleton k;
  k.subject_id = subject;
  k.source_id = source;
  k.frame_sequence = 77 + static_cast<std::uint64_t>(i);
  k.frame_stamp_ns = 5'000'000'000LL + i;
  k.oldest_sensor_stamp_ns = 4'999'000'000LL;
  k.newest_sensor_stamp_ns = 5'000'000'001LL;
  k.first_sample_publish_stamp_ns = 6'000'000'000LL;
  k.fusion_publish_stamp_ns = 6'000'500'000LL + i;
  k.fusion_state = FusionState::Degraded;
  k.calibrated = true;
  for (std::size_t s = 0; s < kSegments; ++s) {
    const double d = static_cast<double>(s);
    k.segments[s].world_p_segment = {d, -d * 0.5, 1.0 + d};
    k.segments[s].world_R_segment = {0.5, 0.5, -0.5, 0.5 + 0.001 * d};
    k.segments[s].valid = (s % 2) == 0;
    k.segments[s].stale = (s % 3) == 0;
  }
  for (std::size_t j = 0; j < kJoints; ++j) {
    const double d = static_cast<double>(j);
    auto& js = k.joints[j];
    js.world_p_joint = {d * 0.1, d * 0.2, d * 0.3};
    js.position_valid = true;
    js.isb_first_deg = 10 + d;
    js.isb_second_deg = -20 - d;
    js.isb_third_deg = 30.5 + d;
    js.isb_gimbal_lock = j == 2;
    js.isb_valid = j != 5;
    js.inter_segment_deg = 45 + d;
    js.inter_segment_valid = j % 4 == 0;
    js.twist_angle_deg = 90 - d;
    js.twist_axis = {0, 0.6, 0.8};
    js.twist_valid = j != 13;
  }
  return k;
}

Calibration make_calibration(std::uint32_t subject, std::uint64_t seq) {
  Calibration c;
  c.subject_id = subject;
  c.source_id = 5;
  c.sequence_number = seq;
  c.stamp_ns = 42'000'000'000LL + static_cast<std::int64_t>(seq);
  c.pose = CalibrationPose::NPose;
  for (std::size_t s = 0; s < kSegments; ++s) {
    c.segments[s].sensor_id = 100 + static_cast<std::uint32_t>(s);
    c.segments[s].status = s == 3 ? SegmentCalibrationStatus::Failed : SegmentCalibrationStatus::Calibrated;
    c.segments[s].sensor_R_segment = {0.0, 1.0, 0.0, 0.0};
    c.segments[s].world_R_earth = {std::cos(0.1 * s), 0.0, 0.0, std::sin(0.1 * s)};
  }
  return c;
}

/// A writer and a collecting reader on a fresh topic, each on its own participant
/// (destroyed writer first, participants last).
template <class T>
struct Link {
  std::unique_ptr<Participant> writer_side, reader_side;
  Collector<T> got;
  std::unique_ptr<Reader<T>> reader;
  std::unique_ptr<Writer<T>> writer;
};

class PubSub : public testing::TestWithParam<VendorPair> {
 protected:
  std::unique_ptr<Participant> writer_side() { return make_participant(loopback(GetParam().writer, "test_writer")); }
  std::unique_ptr<Participant> reader_side() { return make_participant(loopback(GetParam().reader, "test_reader")); }

  template <class T>
  std::unique_ptr<Link<T>> link(const std::string& base, std::optional<QosProfile> reader_qos = std::nullopt,
                                std::int32_t strength = 0) {
    const auto topic = unique_topic(base);
    auto l = std::make_unique<Link<T>>();
    l->writer_side = writer_side();
    l->reader_side = reader_side();
    l->reader = l->reader_side->template make_reader<T>(l->got.options(topic, reader_qos));
    l->writer = l->writer_side->template make_writer<T>(writer_options(topic, strength));
    return l;
  }
};

TEST_P(PubSub, ImuSamplesArriveWithEqualValues) {
  auto l = link<ImuSample>("imu");
  ASSERT_TRUE(publish_until<ImuSample>(*l->writer, l->got, [](int i) { return make_imu(7, 300, i); }, at_least(5)));
  // Best effort may drop some; every sample that arrived must equal the one written.
  for (const auto& s : l->got.samples()) {
    const int i = static_cast<int>(s.sequence_number - 1000);
    EXPECT_EQ(s, make_imu(7, 300, i)) << "sequence " << s.sequence_number;
  }
}

TEST_P(PubSub, SkeletonRoundTripIsExact) {
  auto l = link<Skeleton>("skeleton", QosProfile::SkeletonReliable, 1);
  ASSERT_TRUE(publish_until<Skeleton>(*l->writer, l->got, [](int i) { return make_skeleton(11, 1, i); }, at_least(3)));
  for (const auto& k : l->got.samples()) {
    const int i = static_cast<int>(k.frame_sequence - 77);
    EXPECT_EQ(k, make_skeleton(11, 1, i)) << "frame " << k.frame_sequence;
  }
}

TEST_P(PubSub, LateJoinerReceivesLatestCalibration) {
  const auto topic = unique_topic("calibration");
  auto pw = writer_side();
  auto writer = pw->make_writer<Calibration>(writer_options(topic));
  ASSERT_TRUE(writer->write(make_calibration(1, 1)));
  ASSERT_TRUE(writer->write(make_calibration(1, 2)));  // keep last 1: only this one for subject 1
  ASSERT_TRUE(writer->write(make_calibration(2, 9)));
  // The reader's participant does not even exist before the writes.
  auto pr = reader_side();
  Collector<Calibration> got;
  auto reader = pr->make_reader<Calibration>(got.options(topic));
  ASSERT_TRUE(got.wait_samples(2, kTimeout));
  auto samples = got.samples();
  std::sort(samples.begin(), samples.end(), [](auto& a, auto& b) { return a.subject_id < b.subject_id; });
  ASSERT_EQ(samples.size(), 2u);
  EXPECT_EQ(samples[0], make_calibration(1, 2));
  EXPECT_EQ(samples[1], make_calibration(2, 9));
}

// Exclusive-ownership topic. Measured limitation: Fast DDS 2.9 files a dispose from a
// Cyclone writer under a different instance handle (the serialized key instead of the key
// hash), and on an exclusive-ownership topic that "instance" has no owner, so the dispose is
// dropped before any listener. Consumers of the skeleton also get InstanceNoWriters /
// liveliness when a fusion leaves (docs/dds.md, "Interop rules").
TEST_P(PubSub, SkeletonDisposeReachesReaderWithKey) {
  if (GetParam().writer == Vendor::Cyclone && GetParam().reader == Vendor::FastDds)
    GTEST_SKIP() << "Cyclone -> Fast DDS dispose on an exclusive-ownership topic is lost (docs/dds.md)";
  auto l = link<Skeleton>("dispose", QosProfile::SkeletonReliable);
  ASSERT_TRUE(publish_until<Skeleton>(*l->writer, l->got, [](int i) { return make_skeleton(0x01020304, 1, i); },
                                      at_least(1)));
  ASSERT_TRUE(l->writer->dispose({0x01020304, 0}));
  EXPECT_TRUE(l->got.wait_event(ReaderEventKind::InstanceDisposed, kTimeout,
                             [](const ReaderEvent& e) { return e.key.subject_id == 0x01020304u; }));
}

// Shared-ownership topics: dispose arrives both ways with the right key, also the two-part
// ImuSample key (subject, sensor) — for Cyclone -> Fast DDS through the serialized-key form.
TEST_P(PubSub, StatusDisposeReachesReaderWithKey) {
  auto l = link<Status>("dispose_status");
  Status st;
  st.subject_id = 0x01020304;
  ASSERT_TRUE(publish_until<Status>(*l->writer, l->got, [&](int) { return st; }, at_least(1)));
  ASSERT_TRUE(l->writer->dispose({0x01020304, 0}));
  EXPECT_TRUE(l->got.wait_event(ReaderEventKind::InstanceDisposed, kTimeout,
                             [](const ReaderEvent& e) { return e.key.subject_id == 0x01020304u; }));
}

TEST_P(PubSub, ImuDisposeNamesSubjectAndSensor) {
  auto l = link<ImuSample>("dispose_imu");
  ASSERT_TRUE(publish_until<ImuSample>(*l->writer, l->got, [](int i) { return make_imu(0x11223344, 0x55667788, i); },
                                       at_least(1)));
  auto disposed = [](const std::vector<ImuSample>&, const std::vector<ReaderEvent>& events) {
    for (const auto& e : events)
      if (e.kind == ReaderEventKind::InstanceDisposed && e.key.subject_id == 0x11223344u &&
          e.key.sensor_id == 0x55667788u)
        return true;
    return false;
  };
  // Best effort: repeat the dispose until it is seen.
  bool seen = false;
  for (int i = 0; i < 50 && !seen; ++i) {
    l->writer->dispose({0x11223344, 0x55667788});
    seen = l->got.wait_until(disposed, 100ms);
  }
  EXPECT_TRUE(seen);
}

TEST_P(PubSub, DeadlineMissedNamesTheSilentSensor) {
  // A reader that requests the writers' 50 ms (our readers do not: QosProfile::ImuStreamReader).
  auto l = link<ImuSample>("deadline", QosProfile::ImuStream);
  ASSERT_TRUE(publish_until<ImuSample>(*l->writer, l->got, [](int i) { return make_imu(3, 0x0A0B0C0D, i); },
                                       at_least(3)));
  // The writer now stays alive but silent: the reader's 50 ms deadline must fire.
  EXPECT_TRUE(l->got.wait_event(ReaderEventKind::DeadlineMissed, kTimeout, [](const ReaderEvent& e) {
    return e.key.subject_id == 3u && e.key.sensor_id == 0x0A0B0C0Du;
  }));
  EXPECT_TRUE(l->got.wait_event(ReaderEventKind::LivelinessChanged, kTimeout,
                                [](const ReaderEvent& e) { return e.alive_count >= 1; }));
  l->writer.reset();
  // Writer gone: liveliness drops to zero alive writers.
  EXPECT_TRUE(l->got.wait_event(ReaderEventKind::LivelinessChanged, kTimeout, [](const ReaderEvent& e) {
    return e.alive_count == 0;
  }));
}

// Strong writer from the writer vendor, weak writer from the reader vendor: while the strong
// one lives only its samples are delivered; when it leaves, the weak one's are.
TEST_P(PubSub, OwnershipFailsOverToWeakerWriter) {
  const auto topic = unique_topic("ownership");
  auto p_strong = writer_side();
  auto p_weak = reader_side();
  auto pr = reader_side();
  Collector<Skeleton> got;
  auto reader = pr->make_reader<Skeleton>(got.options(topic, QosProfile::SkeletonReliable));
  auto weak = p_weak->make_writer<Skeleton>(writer_options(topic, 1));
  auto strong = p_strong->make_writer<Skeleton>(writer_options(topic, 10));
  auto from = [](std::uint32_t source) {
    return [source](const std::vector<Skeleton>& s, const std::vector<ReaderEvent>&) {
      return std::count_if(s.begin(), s.end(), [&](auto& k) { return k.source_id == source; }) >= 3;
    };
  };
  // Both publish; wait for strong-owned samples.
  ASSERT_TRUE(publish_until<Skeleton>(*strong, got, [&](int i) {
    weak->write(make_skeleton(9, 2, 2 * i + 1));
    return make_skeleton(9, 1, 2 * i);
  }, from(1)));
  // Once the strong writer's samples arrive, the weak writer's are suppressed: check the
  // tail of the sequence (after the 3rd strong sample) holds no weak sample.
  const auto before = got.samples();
  std::size_t strong_seen = 0, weak_after = 0;
  for (const auto& k : before) {
    if (k.source_id == 1) ++strong_seen;
    else if (strong_seen >= 1) ++weak_after;
  }
  EXPECT_EQ(weak_after, 0u) << "weak writer delivered while the strong one owned the instance";
  strong.reset();  // the strong fusion leaves
  const std::size_t n_before = before.size();
  ASSERT_TRUE(publish_until<Skeleton>(*weak, got, [](int i) { return make_skeleton(9, 2, 1000 + i); },
                                      [n_before](const auto& s, const auto&) {
                                        return std::count_if(s.begin() + static_cast<long>(n_before), s.end(),
                                                             [](auto& k) { return k.source_id == 2; }) >= 3;
                                      }));
}

// 100 subjects x 15 sensors: every instance must get through (Fast DDS's default resource
// limits would cap a topic at 10 instances).
TEST_P(PubSub, FifteenHundredImuInstancesAllDelivered) {
  const auto topic = unique_topic("instances");
  auto pw = writer_side();
  auto pr = reader_side();
  std::mutex m;
  std::set<std::pair<std::uint32_t, std::uint32_t>> keys;
  std::condition_variable cv;
  ReaderOptions<ImuSample> ro;
  ro.topic_name = topic;
  ro.on_sample = [&](const ImuSample& s) {
    {
      std::lock_guard lock(m);
      keys.emplace(s.subject_id, s.sensor_id);
    }
    cv.notify_all();
  };
  auto reader = pr->make_reader<ImuSample>(ro);
  auto writer = pw->make_writer<ImuSample>(writer_options(topic));
  ASSERT_TRUE(writer->wait_for_matched(1, kTimeout));
  const auto end = std::chrono::steady_clock::now() + kTimeout;
  bool all = false;
  while (!all && std::chrono::steady_clock::now() < end) {
    for (std::uint32_t subject = 0; subject < 100; ++subject)
      for (std::uint32_t sensor = 0; sensor < 15; ++sensor) writer->write(make_imu(subject, sensor, 1));
    std::unique_lock lock(m);
    all = cv.wait_for(lock, 200ms, [&] { return keys.size() == 1500; });
  }
  std::lock_guard lock(m);
  EXPECT_EQ(keys.size(), 1500u);
}

TEST_P(PubSub, CommandAndStatusThroughTakeAndWait) {
  const auto cmd_topic = unique_topic("command");
  const auto status_topic = unique_topic("status");
  auto pw = writer_side();
  auto pr = reader_side();
  auto cmd_reader = pr->make_reader<Command>(reader_options<Command>(cmd_topic));
  auto status_reader = pr->make_reader<Status>(reader_options<Status>(status_topic));
  auto cmd_writer = pw->make_writer<Command>(writer_options(cmd_topic));
  auto status_writer = pw->make_writer<Status>(writer_options(status_topic));
  ASSERT_TRUE(cmd_writer->wait_for_matched(1, kTimeout));
  ASSERT_TRUE(cmd_reader->wait_for_matched(1, kTimeout));
  ASSERT_TRUE(status_reader->wait_for_matched(1, kTimeout));

  Command c;
  c.subject_id = 4;
  c.source_id = 8;
  c.sequence_number = 15;
  c.stamp_ns = 99;
  c.kind = CommandKind::StartTPoseCalibration;
  c.hold_s = 2.5;
  Status st;
  st.subject_id = 4;
  st.fusion_state = FusionState::Tracking;
  st.frames_published = 1234;
  st.rejected_unknown_sensor = 2;
  st.sensors[5] = {.sensor_id = 55, .present = true, .received = 10, .accepted = 7, .rejected_nan = 1,
                   .rejected_non_unit = 1, .rejected_sequence = 1, .rejected_future_stamp = 0,
                   .deadline_missed = 3, .stale = true, .alive = true,
                   .filter_flags = filter_flag::still, .last_sensor_stamp_ns = -5};
  // Reliable: written once after matching, it must arrive. Retry once in case the remote
  // side matched before its reader was ready (DDS-NOTES: a match proves little).
  std::vector<Command> cmds;
  std::vector<Status> statuses;
  const auto end = std::chrono::steady_clock::now() + kTimeout;
  while ((cmds.empty() || statuses.empty()) && std::chrono::steady_clock::now() < end) {
    if (cmds.empty()) cmd_writer->write(c);
    if (statuses.empty()) status_writer->write(st);
    if (cmd_reader->wait(200ms)) cmd_reader->take(cmds);
    if (status_reader->wait(200ms)) status_reader->take(statuses);
  }
  ASSERT_FALSE(cmds.empty());
  ASSERT_FALSE(statuses.empty());
  EXPECT_EQ(cmds.front(), c);
  EXPECT_EQ(statuses.front(), st);
  EXPECT_EQ(cmd_reader->dropped(), 0u);
}

// wait_for_acknowledgments: once it returns true, the reliable reader holds every sample
// written before — judged on the reader's count right after the return, with no other wait.
// (Across vendors the samples cross loopback UDP; within one vendor and process they are
// delivered internally, and the test checks that the wait still answers true.)
TEST_P(PubSub, AcknowledgedCommandsHaveAllArrived) {
  auto l = link<Command>("acks");
  constexpr std::uint32_t kProbe = 1000;
  constexpr std::uint32_t kCount = 60;
  auto command = [](std::uint32_t subject) {
    Command c;
    c.subject_id = subject;
    c.source_id = 9;
    c.sequence_number = 500 + subject;
    c.kind = CommandKind::RequestStatus;
    return c;
  };
  // A match does not prove data flows, and a volatile reader may skip what was written before
  // it was in step with the writer — and acknowledge it all the same. So: data flows first.
  ASSERT_TRUE(publish_until<Command>(*l->writer, l->got, [&](int) { return command(kProbe); }, at_least(1)));
  ASSERT_TRUE(l->writer->wait_for_acknowledgments(kTimeout));
  const std::size_t probes = l->got.samples().size();
  // One instance (subject) per command: keep-last 8 per instance never replaces one.
  for (std::uint32_t i = 0; i < kCount; ++i) ASSERT_TRUE(l->writer->write(command(i)));
  ASSERT_TRUE(l->writer->wait_for_acknowledgments(kTimeout));
  auto received = l->got.samples();
  ASSERT_EQ(received.size(), probes + kCount);
  received.erase(received.begin(), received.begin() + static_cast<std::ptrdiff_t>(probes));
  std::sort(received.begin(), received.end(),
            [](const Command& a, const Command& b) { return a.subject_id < b.subject_id; });
  for (std::uint32_t i = 0; i < kCount; ++i) EXPECT_EQ(received[i], command(i));
  // Nothing new written: acknowledged at once.
  EXPECT_TRUE(l->writer->wait_for_acknowledgments(0ms));
}

// The explicit-peers option, kept on loopback here (interface 127.0.0.1, peer by host name);
// the network-namespace tests prove it across "machines".
TEST_P(PubSub, PeersDiscoveryDeliversSamples) {
  const auto topic = unique_topic("peers");
  auto peers = [](Vendor v, const char* n) {
    BusOptions o = loopback(v, n);
    o.discovery = Discovery::Peers;
    o.interface_address = "127.0.0.1";
    o.peers = {"localhost"};
    return o;
  };
  auto pw = make_participant(peers(GetParam().writer, "peers_writer"));
  auto pr = make_participant(peers(GetParam().reader, "peers_reader"));
  Collector<ImuSample> got;
  auto reader = pr->make_reader<ImuSample>(got.options(topic));
  auto writer = pw->make_writer<ImuSample>(writer_options(topic));
  ASSERT_TRUE(publish_until<ImuSample>(*writer, got, [](int i) { return make_imu(1, 2, i); },
                                       at_least(1)));
  EXPECT_EQ(got.samples().front(), make_imu(1, 2, static_cast<int>(got.samples().front().sequence_number - 1000)));
}

TEST(BadOptions, UnresolvablePeerIsOneLineError) {
  BusOptions o = loopback(Vendor::FastDds, "bad");
  o.discovery = Discovery::Peers;
  o.peers = {"no-such-host.invalid"};
  try {
    make_participant(o);
    FAIL() << "no error";
  } catch (const BusError& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-host.invalid"), std::string::npos);
  }
}

#if TWISTMOCAP_CROSS_VENDOR
INSTANTIATE_TEST_SUITE_P(CrossVendor, PubSub,
                         testing::Values(VendorPair{Vendor::FastDds, Vendor::Cyclone},
                                         VendorPair{Vendor::Cyclone, Vendor::FastDds}),
                         vendor_pair_name);
#else
INSTANTIATE_TEST_SUITE_P(SameVendor, PubSub,
                         testing::Values(VendorPair{Vendor::FastDds, Vendor::FastDds},
                                         VendorPair{Vendor::Cyclone, Vendor::Cyclone}),
                         vendor_pair_name);
#endif

}  // namespace
}  // namespace twistmocap::bus::test
