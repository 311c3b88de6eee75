// MCAP recording throughput (io::McapWriter + bus::cdr, what `twistmocap record` does per
// sample): a realistic stream — one subject walking, 15 sensors at 100 Hz with MPU-9250 noise
// from the simulator, as the IMU node publishes them (orientation + raw gyro/acc/mag) — written
// with zstd, lz4 and no compression, flushed once per recorded second like a recorder.
// Counters: items_per_second (messages/s), bytes_per_second (CDR payload MB/s), x_realtime
// (recorded seconds per wall-clock second), ratio (payload bytes / file bytes).
// Not a test: run build/bin/bench_mcap. docs/file-formats.md lists the figures.

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>

#include "twistmocap/bus/cdr.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/sim/imu_synthesis.hpp"
#include "twistmocap/core/sim/protocols.hpp"
#include "twistmocap/core/sim/noise_model.hpp"
#include "twistmocap/core/sim/sensor_placement.hpp"
#include "twistmocap/io/mcap_writer.hpp"

namespace twistmocap {
namespace {

constexpr double kRateHz = 100.0;
constexpr double kSeconds = 30.0;

bus::Vector3 v3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// 30 s of walking, as the samples arrive: time-major, one per sensor per tick, CDR-encoded.
struct Stream {
  std::vector<std::vector<std::byte>> messages;
  std::vector<std::int64_t> stamps;
  std::size_t payload_bytes = 0;
  std::size_t sensors = 0;

  Stream() {
    const BodyModel model = make_body_model(1.75);
    BuiltinMotionParams mp;
    mp.start_position_m.z() = standing_root_height(model);
    mp.gait_cycles = 30;
    auto motion = make_builtin_motion("walking", mp);
    PlacementParams pp;
    pp.kind = Placement::Random;
    pp.first_sensor_id = 1;
    const auto mounts = make_placement(model, pp);
    ImuSimParams ip;
    ip.rate_hz = kRateHz;
    ip.end_s = std::min(kSeconds, motion->duration_s());
    ip.noise = *noise_profile("mpu9250");
    const ImuRecording rec = simulate_imus(model, *motion, mounts, ip);
    sensors = rec.sensors.size();
    const std::int64_t wall0 = 1'765'000'000'000'000'000;
    for (std::size_t k = 0; k < rec.sensors.front().t_ns.size(); ++k)
      for (const SensorRecording& r : rec.sensors) {
        bus::ImuSample s;
        s.subject_id = 1;
        s.sensor_id = r.mount.sensor;
        s.sequence_number = k;
        s.sensor_stamp_ns = r.t_ns[k];
        s.publish_stamp_ns = wall0 + r.t_ns[k] + 180'000;
        const auto& q = r.earth_R_sensor[k];
        s.earth_R_sensor = {q.w(), q.x(), q.y(), q.z()};
        s.filter_flags = bus::filter_flag::initialized | bus::filter_flag::bias_converged | bus::filter_flag::mag_used;
        s.has_gyro = s.has_acc = s.has_mag = true;
        s.gyro_rad_s = v3(r.gyro_rad_s[k]);
        s.acc_m_s2 = v3(r.acc_m_s2[k]);
        s.mag_uT = v3(r.mag_uT[k]);
        messages.push_back(bus::cdr::encode(s));
        stamps.push_back(s.publish_stamp_ns + 250'000);  // the recorder's receive time
        payload_bytes += messages.back().size();
      }
  }
};

const Stream& stream() {
  static const Stream s;
  return s;
}

void BM_McapRecord(benchmark::State& state) {
  const auto compression = static_cast<io::McapCompression>(state.range(0));
  const Stream& s = stream();
  const std::string path =
      (std::filesystem::temp_directory_path() / ("bench_mcap_" + std::to_string(::getpid()) + ".mcap")).string();
  const std::size_t per_second = s.sensors * static_cast<std::size_t>(kRateHz);
  std::uint64_t file_bytes = 0;
  for (auto _ : state) {
    io::McapWriterOptions opt;
    opt.compression = compression;
    io::McapWriter w(path, opt);
    const auto schema = w.add_schema({std::string(bus::cdr::schema_name<bus::ImuSample>()), "ros2msg",
                                      bus::cdr::schema_text<bus::ImuSample>()});
    const auto channel = w.add_channel({schema, "twistmocap/imu", "cdr", {}});
    for (std::size_t i = 0; i < s.messages.size(); ++i) {
      const auto t = static_cast<std::uint64_t>(s.stamps[i]);
      w.write_message(channel, static_cast<std::uint32_t>(i), t, t, s.messages[i]);
      if ((i + 1) % per_second == 0) w.flush();
    }
    w.close();
    file_bytes = w.bytes_written();
  }
  std::filesystem::remove(path);
  const auto iterations = static_cast<double>(state.iterations());
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * s.messages.size()));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * s.payload_bytes));
  state.counters["x_realtime"] =
      benchmark::Counter(iterations * static_cast<double>(s.messages.size()) / static_cast<double>(per_second),
                         benchmark::Counter::kIsRate);
  state.counters["ratio"] = static_cast<double>(s.payload_bytes) / static_cast<double>(file_bytes);
  state.counters["file_MB"] = static_cast<double>(file_bytes) / 1e6;
  state.SetLabel(compression == io::McapCompression::Zstd ? "zstd" : compression == io::McapCompression::Lz4 ? "lz4" : "none");
}
BENCHMARK(BM_McapRecord)
    ->Arg(static_cast<int>(io::McapCompression::Zstd))
    ->Arg(static_cast<int>(io::McapCompression::Lz4))
    ->Arg(static_cast<int>(io::McapCompression::None))
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace twistmocap

BENCHMARK_MAIN();
