// What one instant of a 15-sensor subject costs the publisher: one ImuHubSample write on
// twistmocap/imu_hub vs 15 ImuSample writes on twistmocap/imu, per vendor, with a matched reader
// of the same vendor in a second participant on loopback (so the writes really go out), and the
// reader's receive side counted (counter received/s). Also the bus::cdr encode of each.
// Not a test: run build/bin/bench_hub_write (DDS domain 162, loopback only).

#include <benchmark/benchmark.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "twistmocap/bus/cdr.hpp"
#include "twistmocap/bus/participant.hpp"

namespace twistmocap {
namespace {

constexpr int kDomain = 162;
constexpr std::size_t kSensors = 15;

bus::BusOptions loopback(bus::Vendor v, const char* name) {
  bus::BusOptions o;
  o.vendor = v;
  o.domain_id = kDomain;
  o.discovery = bus::Discovery::Localhost;
  o.name = name;
  return o;
}

bus::ImuSample sample(std::uint32_t sensor, std::uint64_t seq) {
  bus::ImuSample s;
  s.subject_id = 1;
  s.sensor_id = sensor;
  s.sequence_number = seq;
  s.sensor_stamp_ns = static_cast<std::int64_t>(seq) * 25'000'000;
  s.earth_R_sensor = {0.5, 0.5, 0.5, 0.5};
  s.filter_flags = bus::filter_flag::initialized;
  return s;
}

template <class T>
struct Pair {
  std::unique_ptr<bus::Participant> writer_side, reader_side;
  std::unique_ptr<bus::Reader<T>> reader;
  std::unique_ptr<bus::Writer<T>> writer;
  std::atomic<std::uint64_t> received{0};
  explicit Pair(bus::Vendor v) {
    writer_side = bus::make_participant(loopback(v, "bench_hub_writer"));
    reader_side = bus::make_participant(loopback(v, "bench_hub_reader"));
    bus::ReaderOptions<T> ro;
    ro.topic_name = std::string("bench/") + (std::is_same_v<T, bus::ImuSample> ? "imu" : "imu_hub");
    ro.on_sample = [this](const T&) { received.fetch_add(1, std::memory_order_relaxed); };
    reader = reader_side->make_reader<T>(ro);
    bus::WriterOptions wo;
    wo.topic_name = ro.topic_name;
    writer = writer_side->make_writer<T>(wo);
    writer->wait_for_matched(1, std::chrono::seconds(5));
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // reader side matched too
  }
};

void per_sensor(benchmark::State& state, bus::Vendor v) {
  Pair<bus::ImuSample> p(v);
  std::uint64_t seq = 0;
  for (auto _ : state) {
    for (std::uint32_t s = 1; s <= kSensors; ++s) benchmark::DoNotOptimize(p.writer->write(sample(s, seq)));
    ++seq;
  }
  state.counters["writes/instant"] = static_cast<double>(kSensors);
  state.counters["received/instant"] =
      static_cast<double>(p.received.load()) / static_cast<double>(std::max<std::uint64_t>(seq, 1)) / kSensors;
}

void hub(benchmark::State& state, bus::Vendor v) {
  Pair<bus::ImuHubSample> p(v);
  bus::ImuHubSample h;
  h.subject_id = 1;
  h.hub_id = 1;
  std::uint64_t seq = 0;
  for (auto _ : state) {
    h.samples.clear();
    for (std::uint32_t s = 1; s <= kSensors; ++s) h.samples.push_back(sample(s, seq));
    h.sequence_number = seq++;
    benchmark::DoNotOptimize(p.writer->write(h));
  }
  state.counters["writes/instant"] = 1;
  state.counters["received/instant"] =
      static_cast<double>(p.received.load()) / static_cast<double>(std::max<std::uint64_t>(seq, 1));
}

void cdr_per_sensor(benchmark::State& state) {
  std::vector<std::byte> out;
  for (auto _ : state) {
    for (std::uint32_t s = 1; s <= kSensors; ++s) {
      out.clear();
      bus::cdr::encode_into(sample(s, 1), out);
    }
    benchmark::DoNotOptimize(out.data());
  }
}

void cdr_hub(benchmark::State& state) {
  bus::ImuHubSample h;
  for (std::uint32_t s = 1; s <= kSensors; ++s) h.samples.push_back(sample(s, 1));
  std::vector<std::byte> out;
  for (auto _ : state) {
    out.clear();
    bus::cdr::encode_into(h, out);
    benchmark::DoNotOptimize(out.data());
  }
}

BENCHMARK_CAPTURE(per_sensor, fastdds_15_writes, bus::Vendor::FastDds)->UseRealTime();
BENCHMARK_CAPTURE(hub, fastdds_1_hub_write, bus::Vendor::FastDds)->UseRealTime();
BENCHMARK_CAPTURE(per_sensor, cyclone_15_writes, bus::Vendor::Cyclone)->UseRealTime();
BENCHMARK_CAPTURE(hub, cyclone_1_hub_write, bus::Vendor::Cyclone)->UseRealTime();
BENCHMARK(cdr_per_sensor);
BENCHMARK(cdr_hub);

}  // namespace
}  // namespace twistmocap

BENCHMARK_MAIN();
