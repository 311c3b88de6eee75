#pragma once
// Frame assembly for one subject (DESIGN §1): per-sensor buffers of timestamped orientation
// samples, each sensor interpolated (slerp) to the frame time; a frame is released as soon as
// every live sensor has reported at or after its time, or after a bounded wait. Sensors that
// stopped reporting are flagged stale, never silently held forever.
//
// Input is checked here, once, for every sample: non-finite or non-unit quaternions, unknown
// sensors, duplicate or out-of-order sequence numbers and stamps from the future are rejected,
// never fused; the verdict goes back to the caller, who keeps the health counts
// (SubjectFusion's SensorHealth). A restarted sender (its sequence numbers start again, its
// stamps go on, beyond the stale threshold) is taken up again, not rejected for ever.
//
// Clocks (docs/time-sync.md): each sensor's clock offset is estimated from its publish stamps
// and the caller's `now` (clock_offset.hpp); a sender off by more than the tolerance has its
// stamps mapped onto the caller's clock before assembly, so frames are assembled on one clock.
// Time comes in as arguments (sensor stamps and the caller's `now`); the class reads no clock,
// starts no thread and allocates nothing per sample.

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "twistmocap/core/assembly/clock_offset.hpp"
#include "twistmocap/core/body/sensor_map.hpp"
#include "twistmocap/core/lie/unit_quaternion.hpp"

namespace twistmocap {

struct FrameAssemblerParams {
  double frame_rate_hz = 40.0;                ///< output rate of skeleton frames [Hz]
  std::int64_t max_wait_ns = 20'000'000;      ///< release an incomplete frame this long after its time [ns]
  std::int64_t stale_after_ns = 50'000'000;   ///< a sensor whose newest sample is older than this at
                                              ///< frame time is stale (2 periods = the IMU topic's deadline) [ns]
  std::int64_t future_tolerance_ns = 200'000'000;  ///< samples stamped further ahead of `now` are rejected [ns]
  double unit_norm_tolerance = kUnitNormTolerance;  ///< |‖q‖ − 1| above this is rejected as non-unit
  ClockOffsetParams clock_offset{};           ///< per-sensor clock offset estimation (enabled: false = stamps as sent)
};

enum class SampleVerdict : std::uint8_t {
  Accepted,
  NonFinite,
  NonUnit,
  UnknownSensor,
  Duplicate,    ///< same sequence number as the last accepted one
  OutOfOrder,   ///< older stamp than the last accepted one, or an older sequence number with a
                ///< stamp within stale_after_ns of it (a restarted sender's stamps are further on),
                ///< or a sensor/publish stamp ≤ −2^62 ns (≥ 2^62: FutureStamp)
  FutureStamp,
};
inline constexpr std::size_t kSampleVerdictCount = 7;
const char* to_string(SampleVerdict v);

/// How a sensor's value in a frame was obtained.
enum class ReadingQuality : std::uint8_t {
  Interpolated,  ///< slerp between samples bracketing the frame time (or an exact hit)
  Held,          ///< newest sample is before the frame time but not stale (released by timeout)
  Stale,         ///< newest sample older than stale_after_ns: value present but must not be fused
  Missing,       ///< no sample ever received
};

struct AssembledReading {
  SensorId sensor = 0;
  ReadingQuality quality = ReadingQuality::Missing;
  Eigen::Quaterniond earth_R_sensor = Eigen::Quaterniond::Identity();
  std::int64_t sample_stamp_ns = 0;    ///< stamp of the newest sample used (on the frame's clock)
  std::int64_t sample_publish_ns = 0;  ///< its publish stamp as the sender stamped it (latency accounting)
};

struct AssembledFrame {
  std::uint64_t sequence = 0;
  std::int64_t stamp_ns = 0;              ///< frame time on the sensors' clock (the caller's for a
                                          ///< sensor whose offset is being corrected)
  bool complete = false;                  ///< every non-stale sensor had a sample at or after stamp_ns
  std::int64_t newest_sample_publish_ns = 0;  ///< publish stamp of the sample that completed the frame
  std::vector<AssembledReading> readings; ///< one per expected sensor, in the order given at construction
};

/// One sensor's clock as the assembler sees it.
struct SensorClock {
  std::optional<std::int64_t> offset_ns;  ///< estimated offset + smallest transport delay (nullopt: no sample yet)
  bool correcting = false;                ///< its stamps are mapped onto the caller's clock
  std::int64_t correction_ns = 0;         ///< added to its stamps
  std::uint64_t steps = 0;                ///< jumps of its clock adopted (violations)
  std::uint64_t restarts = 0;             ///< times its sequence numbers started again
};

/// Samples offered for one sensor, by verdict.
struct SensorCounters {
  std::array<std::uint64_t, kSampleVerdictCount> by_verdict{};  ///< indexed by SampleVerdict
  std::uint64_t received() const;
  std::uint64_t rejected() const { return received() - by_verdict[0]; }
  void count(SampleVerdict v) { ++by_verdict[static_cast<std::size_t>(v)]; }
  std::uint64_t operator[](SampleVerdict v) const { return by_verdict[static_cast<std::size_t>(v)]; }
};

class FrameAssembler {
 public:
  FrameAssembler(std::vector<SensorId> expected, FrameAssemblerParams params = {});

  /// Offers one sample; returns whether it was accepted. `publish_ns` is the sender's
  /// publish stamp (latency accounting, and with `now_ns` the sender's clock offset), `now_ns`
  /// the receiver's clock at the sample's arrival.
  SampleVerdict add(SensorId sensor, std::uint64_t seq, std::int64_t stamp_ns, std::int64_t publish_ns,
                    const Eigen::Quaterniond& earth_R_sensor, std::int64_t now_ns);

  /// The next frame if it is due at `now_ns`: complete, or its wait has run out. Call
  /// repeatedly: several frames may be due after a pause. Frames with no sample at all
  /// (every sensor missing or stale) are skipped, not emitted.
  std::optional<AssembledFrame> poll(std::int64_t now_ns);

  /// Frame time of the next frame to be released (nullopt until the first sample).
  std::optional<std::int64_t> next_frame_time() const { return next_frame_ns_; }
  const std::vector<SensorId>& expected() const { return expected_; }
  std::uint64_t frames_released() const { return sequence_; }
  std::uint64_t frames_incomplete() const { return incomplete_; }
  std::int64_t period_ns() const { return period_ns_; }
  /// The sensor's clock offset and restarts (nullopt for a sensor not expected).
  std::optional<SensorClock> sensor_clock(SensorId sensor) const;
  void reset();

 private:
  struct Sample {
    std::int64_t stamp_ns;
    std::int64_t publish_ns;
    Eigen::Quaterniond q;
  };
  static constexpr std::size_t kDepth = 8;  // > (max_wait + period) / sample period at 40–100 Hz
  struct Buffer {
    std::array<Sample, kDepth> ring{};
    std::size_t count = 0;  // samples held (≤ kDepth)
    std::size_t head = 0;   // index of the newest
    std::optional<std::uint64_t> last_seq;
    ClockOffsetEstimator clock{ClockOffsetParams{}};
    std::uint64_t restarts = 0;
    const Sample& newest() const { return ring[head]; }
    const Sample& at_age(std::size_t k) const { return ring[(head + kDepth - k) % kDepth]; }  // k = 0 newest
  };
  std::optional<std::size_t> slot(SensorId s) const;
  AssembledReading read(std::size_t i, std::int64_t t_ns) const;

  std::vector<SensorId> expected_;
  FrameAssemblerParams params_;
  std::int64_t period_ns_;
  std::vector<Buffer> buffers_;
  std::optional<std::int64_t> next_frame_ns_;
  std::uint64_t sequence_ = 0;
  std::uint64_t incomplete_ = 0;
};

}  // namespace twistmocap
