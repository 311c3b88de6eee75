#pragma once
// The IMU node: publishes the orientation samples of one subject's sensors on twistmocap/imu,
// in real time at 40 Hz, from a source (imu_sources.hpp): the simulator (DESIGN §1) or a
// recording. Simulated:
//   Source::Raw        gyro/acc/mag simulated at raw_rate_hz (a multiple of 40 Hz) with a noise
//                      profile → the onboard orientation filter per sensor → its quaternion and
//                      health flags every 25 ms (optionally with the newest raw reading);
//   Source::Quaternion the true earth_R_sensor of each sensor every 25 ms.
// Sensor stamps are frame-aligned, k·25 ms on CLOCK_REALTIME, so a fusion participant can
// complete each frame as soon as the samples arrive. Several IMU nodes (processes) may share
// one subject, each publishing a subset of the sensors (only_sensors); give them the same
// motion_epoch_ns so that their halves of the body move together.
//
// Hub mode (params.hub): the node plays a body-worn hub or a phone app that delivers all of
// its sensors at once — one ImuHubSample per tick on twistmocap/imu_hub with every sensor it
// publishes, instead of one ImuSample write per sensor. Element fields are as in per-sensor
// mode; the elements' publish stamp is the hub's.
//
// Threading: run() publishes on the caller's thread until the motion (or duration) ends or
// stop() is called; start() runs it on an owned thread. stop() is thread-safe.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "twistmocap/bus/participant.hpp"
#include "twistmocap/core/body/body_model.hpp"
#include "twistmocap/core/body/sensor_map.hpp"
#include "twistmocap/core/filters/filter_kind.hpp"
#include "twistmocap/core/sim/motion.hpp"
#include "twistmocap/core/sim/noise_model.hpp"
#include "twistmocap/core/sim/sensor_placement.hpp"
#include "twistmocap/nodes/clock.hpp"
#include "twistmocap/nodes/imu_sources.hpp"

namespace twistmocap::nodes {

enum class ImuSource : std::uint8_t { Raw, Quaternion };

struct ImuNodeParams {
  std::uint32_t subject_id = 1;
  ImuSource source = ImuSource::Raw;
  double publish_rate_hz = 40.0;        ///< sample rate on the bus [Hz]
  double raw_rate_hz = 200.0;           ///< Raw: simulated raw rate, an integer multiple of publish_rate_hz [Hz]
  FilterKind filter = kDefaultFilterKind;  ///< Raw: the onboard orientation filter
  bool use_magnetometer = true;         ///< Raw: 9D filter (false: 6D, heading drifts freely)
  bool publish_raw = false;             ///< Raw: also send the newest gyro/acc/mag reading
  NoiseProfile noise = NoiseProfile{"none", "", {}, {}, {}};  ///< Raw only
  std::uint64_t seed = 1;               ///< noise seed
  /// Only these sensor ids are published (empty: every mounted sensor).
  std::vector<SensorId> only_sensors;
  /// This sensor stops publishing `stop_at_s` seconds after the node started (a dead sensor:
  /// its instance stays registered, so readers see missed deadlines, not a disposal).
  std::optional<SensorId> stop_sensor;
  double stop_at_s = 0.0;
  /// Publishing ends after this many seconds (nullopt: at the motion's end, or never with loop).
  std::optional<double> duration_s;
  bool loop = false;                    ///< restart the motion at its end
  /// CLOCK_REALTIME stamp at which motion time is 0 (nullopt: the node's first tick). A node
  /// starting later joins the motion where it is by then.
  std::optional<std::int64_t> motion_epoch_ns;
  /// On a normal end, unregister every instance (readers see "no writers" at once). Off by
  /// default: Fast DDS 2.9 logs "Could not set the next deadline" per instance then.
  bool unregister_at_end = false;
  /// Before the first tick, wait until this many readers (a fusion participant) are matched,
  /// at most wait_for_readers_timeout_s; then start anyway. 0: start at once.
  std::size_t wait_for_readers = 0;
  double wait_for_readers_timeout_s = 10.0;
  std::string topic_name;  ///< empty: twistmocap/imu (tests use unique names)
  /// Publish one ImuHubSample per tick (all this node's sensors, key (subject_id, hub_id)) on
  /// hub_topic instead of one ImuSample per sensor on topic_name. A stopped sensor
  /// (stop_sensor) is left out of the hub's samples; the hub keeps publishing.
  bool hub = false;
  std::uint32_t hub_id = 1;
  std::string hub_topic;   ///< empty: twistmocap/imu_hub
  /// DDS partition of the ImuSample (or hub) writer (empty: the default one). Scale-out: only a fusion
  /// reading this partition (FusionNodeParams::imu_partition) gets the samples (docs/scale-out.md).
  std::string partition;
  /// Test aid (docs/time-sync.md): stamp the samples as if this host's clock were off by
  /// clock_offset_ns and ran clock_drift_ppm fast (negative: slow) from the first tick on. The
  /// motion and the ticks stay on the true clock (the subject moves in real time); only the
  /// sensor and publish stamps on the wire are the skewed host's.
  std::int64_t clock_offset_ns = 0;
  double clock_drift_ppm = 0.0;
};

/// Per sensor: what was published so far.
struct ImuNodeCounters {
  std::uint64_t ticks = 0;             ///< 40 Hz periods processed
  std::uint64_t samples_published = 0; ///< sensor samples written (all sensors; in hub mode those the hub samples carried)
  std::uint64_t hub_samples_published = 0; ///< hub mode: ImuHubSample writes
  std::uint64_t write_failures = 0;    ///< failed writes (hub mode: of hub samples)
  std::uint64_t late_ticks = 0;        ///< ticks that started more than one period late
};

class ImuNode {
 public:
  /// Publishes what `source` reports. Of params, the source's own fields (source, rates,
  /// filter, noise, seed) are not used. Throws std::invalid_argument for bad params (unknown
  /// only_sensors / stop_sensor id, duration ≤ 0, a hub of more than bus::kMaxHubSamples sensors) and BusError when the writer cannot be made.
  ImuNode(bus::Participant& participant, std::unique_ptr<ImuSampleSource> source, ImuNodeParams params,
          Clock clock = realtime_ns);
  /// A SimulatedImuSource from params. model and motion are shared (the motion must be
  /// const-thread-safe: MotionSource is). mounts: where each sensor sits (make_mounts).
  ImuNode(bus::Participant& participant, std::shared_ptr<const BodyModel> model,
          std::shared_ptr<const MotionSource> motion, std::vector<SensorMount> mounts, ImuNodeParams params,
          Clock clock = realtime_ns);
  /// A ReplayImuSource: recorded streams (io/sensor_streams_csv.hpp: quaternions.csv or raw.csv;
  /// give one of the two). Stamps are shifted so the recording starts at the first tick; each
  /// tick publishes, per sensor, the recorded quaternion slerped to the tick time, or the
  /// onboard filter's output after every raw sample up to it. loop and duration apply.
  ImuNode(bus::Participant& participant, std::vector<QuaternionStream> quaternions, std::vector<RawStream> raw,
          ImuNodeParams params, Clock clock = realtime_ns);
  ~ImuNode();
  ImuNode(const ImuNode&) = delete;
  ImuNode& operator=(const ImuNode&) = delete;

  /// Publishes until done or stopped. Returns normally; errors from the writer are counted.
  void run();
  /// Runs run() on an owned thread.
  void start();
  /// Thread-safe; wakes run() at once.
  void stop();
  /// Joins the owned thread (after stop() or the natural end).
  void join();
  bool finished() const { return finished_.load(); }

  /// CLOCK_REALTIME stamp of motion time 0 (valid once the first tick was published).
  std::int64_t motion_epoch_ns() const { return epoch_ns_.load(); }
  /// The sensor stamps' period [ns] (25 ms at 40 Hz).
  std::int64_t period_ns() const { return period_ns_; }
  ImuNodeCounters counters() const;
  const std::vector<SensorMount>& mounts() const { return source_->mounts(); }
  const ImuNodeParams& params() const { return params_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::unique_ptr<ImuSampleSource> source_;
  ImuNodeParams params_;
  Clock clock_;
  std::int64_t period_ns_;
  std::atomic<std::int64_t> epoch_ns_{0};
  std::atomic<bool> stop_{false}, finished_{false};
  std::mutex mutex_;
  std::condition_variable cv_;
  std::thread thread_;
};

}  // namespace twistmocap::nodes
