// DDS partitions on loopback, every vendor pair (FF, CC, FC, CF): a reader gets the samples of
// writers in its own partition only — matched at discovery, so a writer of another partition
// is not even matched — a wildcard reader gets every named partition but not the default one,
// and the default partition (empty name) behaves as before. Bad names are a BusError.
// The scale-out design (docs/scale-out.md) rests on this.

#include <gtest/gtest.h>

#include <set>

#include "dds_test_support.hpp"
#include "twistmocap/bus/error.hpp"

namespace twistmocap::bus::test {
namespace {

ImuSample sample_of(std::uint32_t subject, int i) {
  ImuSample s;
  s.subject_id = subject;
  s.sensor_id = 1;
  s.sequence_number = static_cast<std::uint64_t>(i);
  s.earth_R_sensor = {1.0, 0.0, 0.0, 0.0};
  return s;
}

std::set<std::uint32_t> subjects_in(const std::vector<ImuSample>& samples) {
  std::set<std::uint32_t> out;
  for (const auto& s : samples) out.insert(s.subject_id);
  return out;
}

class PartitionTest : public testing::TestWithParam<VendorPair> {};

TEST_P(PartitionTest, AReaderGetsItsOwnPartitionOnlyAndTheDefaultOneIsUnchanged) {
  const std::string topic = unique_topic("partition");
  auto wp = make_participant(loopback(GetParam().writer, "partition_writers"));
  auto rp = make_participant(loopback(GetParam().reader, "partition_readers"));

  // Subject ids tell the writers apart: 1 in ward-a, 2 in ward-b, 3 in the default partition.
  WriterOptions wa = writer_options(topic), wb = writer_options(topic), wd = writer_options(topic);
  wa.partition = "ward-a";
  wb.partition = "ward-b";
  auto writer_a = wp->make_writer<ImuSample>(wa);
  auto writer_b = wp->make_writer<ImuSample>(wb);
  auto writer_d = wp->make_writer<ImuSample>(wd);

  Collector<ImuSample> in_a, in_default, in_wildcard;
  auto oa = in_a.options(topic);
  oa.partition = "ward-a";
  auto ow = in_wildcard.options(topic);
  ow.partition = "ward-*";
  auto reader_a = rp->make_reader<ImuSample>(oa);
  auto reader_d = rp->make_reader<ImuSample>(in_default.options(topic));
  auto reader_w = rp->make_reader<ImuSample>(ow);

  // Matching is decided at discovery: ward-a's writer has the ward-a and the wildcard reader,
  // ward-b's only the wildcard one, the default writer only the default reader.
  ASSERT_TRUE(writer_a->wait_for_matched(2, kTimeout));
  ASSERT_TRUE(writer_b->wait_for_matched(1, kTimeout));
  ASSERT_TRUE(writer_d->wait_for_matched(1, kTimeout));
  ASSERT_TRUE(reader_a->wait_for_matched(1, kTimeout));
  ASSERT_TRUE(reader_w->wait_for_matched(2, kTimeout));

  // Write all three until each reader has 20 samples of every subject it should have (a
  // reader that got a foreign sample by then still shows it below).
  auto enough = [](const std::set<std::uint32_t>& wanted) {
    return [wanted](const std::vector<ImuSample>& samples, const std::vector<ReaderEvent>&) {
      for (std::uint32_t subject : wanted) {
        std::size_t n = 0;
        for (const auto& s : samples) n += s.subject_id == subject ? 1 : 0;
        if (n < 20) return false;
      }
      return true;
    };
  };
  bool done = false;
  const auto end = std::chrono::steady_clock::now() + kTimeout;
  for (int i = 0; !done && std::chrono::steady_clock::now() < end; ++i) {
    writer_a->write(sample_of(1, i));
    writer_b->write(sample_of(2, i));
    writer_d->write(sample_of(3, i));
    done = in_a.wait_until(enough({1}), 5ms) && in_default.wait_until(enough({3}), 0ms) &&
           in_wildcard.wait_until(enough({1, 2}), 0ms);
  }
  ASSERT_TRUE(done) << "ward-a " << in_a.samples().size() << ", default " << in_default.samples().size()
                    << ", ward-* " << in_wildcard.samples().size() << " samples";

  EXPECT_EQ(subjects_in(in_a.samples()), (std::set<std::uint32_t>{1}));
  EXPECT_EQ(subjects_in(in_default.samples()), (std::set<std::uint32_t>{3}));
  EXPECT_EQ(subjects_in(in_wildcard.samples()), (std::set<std::uint32_t>{1, 2}));
  EXPECT_EQ(reader_a->matched_count(), 1u);
  EXPECT_EQ(reader_d->matched_count(), 1u);
  EXPECT_EQ(writer_b->matched_count(), 1u);  // the wildcard reader only
}

TEST_P(PartitionTest, EndpointsOfOnePartitionShareItAcrossTopicsAndParticipants) {
  // Two topics in one partition (one publisher / subscriber per partition, shared) and a second
  // reader participant in it: all get their samples.
  const std::string t1 = unique_topic("partition_shared"), t2 = unique_topic("partition_shared");
  auto wp = make_participant(loopback(GetParam().writer, "partition_shared_w"));
  auto rp = make_participant(loopback(GetParam().reader, "partition_shared_r"));
  WriterOptions w1 = writer_options(t1), w2 = writer_options(t2);
  w1.partition = w2.partition = "ward-c";
  auto writer1 = wp->make_writer<ImuSample>(w1);
  auto writer2 = wp->make_writer<ImuSample>(w2);
  Collector<ImuSample> c1, c2;
  auto o1 = c1.options(t1), o2 = c2.options(t2);
  o1.partition = o2.partition = "ward-c";
  auto r1 = rp->make_reader<ImuSample>(o1);
  auto r2 = rp->make_reader<ImuSample>(o2);
  EXPECT_TRUE(publish_until<ImuSample>(*writer1, c1, [](int i) { return sample_of(5, i); }, at_least(5)));
  EXPECT_TRUE(publish_until<ImuSample>(*writer2, c2, [](int i) { return sample_of(6, i); }, at_least(5)));
  EXPECT_EQ(subjects_in(c1.samples()), (std::set<std::uint32_t>{5}));
  EXPECT_EQ(subjects_in(c2.samples()), (std::set<std::uint32_t>{6}));
}

INSTANTIATE_TEST_SUITE_P(Vendors, PartitionTest,
                         testing::Values(VendorPair{Vendor::FastDds, Vendor::FastDds},
                                         VendorPair{Vendor::Cyclone, Vendor::Cyclone},
                                         VendorPair{Vendor::FastDds, Vendor::Cyclone},
                                         VendorPair{Vendor::Cyclone, Vendor::FastDds}),
                         vendor_pair_name);

class PartitionNames : public testing::TestWithParam<Vendor> {};

TEST_P(PartitionNames, AWritersPartitionIsOneNameAndNamesAreChecked) {
  auto p = make_participant(loopback(GetParam(), "partition_names"));
  const std::string topic = unique_topic("partition_names");
  for (const char* bad : {"ward-*", "ward?", "ward[ab]"}) {
    WriterOptions w = writer_options(topic);
    w.partition = bad;
    EXPECT_THROW(p->make_writer<ImuSample>(w), BusError) << bad;
  }
  for (const std::string& bad : std::vector<std::string>{"ward a", "ward,b", "w\"x", std::string(201, 'a')}) {
    WriterOptions w = writer_options(topic);
    w.partition = bad;
    EXPECT_THROW(p->make_writer<ImuSample>(w), BusError) << bad;
    ReaderOptions<ImuSample> r = reader_options<ImuSample>(topic);
    r.partition = bad;
    EXPECT_THROW(p->make_reader<ImuSample>(r), BusError) << bad;
  }
  // A reader may use a pattern; the error names the rule.
  ReaderOptions<ImuSample> r = reader_options<ImuSample>(topic);
  r.partition = "ward-[ab]";
  EXPECT_NO_THROW(p->make_reader<ImuSample>(r));
  WriterOptions w = writer_options(topic);
  w.partition = "ward-*";
  try {
    p->make_writer<ImuSample>(w);
    ADD_FAILURE() << "no BusError";
  } catch (const BusError& e) {
    EXPECT_NE(std::string(e.what()).find("not a pattern"), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(Vendors, PartitionNames, testing::Values(Vendor::FastDds, Vendor::Cyclone),
                         [](const testing::TestParamInfo<Vendor>& info) { return std::string(name(info.param)); });

}  // namespace
}  // namespace twistmocap::bus::test
