#pragma once
// Replaying a session's IMU samples on the bus (`twistmocap replay`, docs/recording.md): every
// recorded ImuSample is written again on twistmocap/imu at its original timing — its recorded
// publish stamp relative to the first one, divided by `speed` (its sensor stamp when the
// recording has no publish stamps) — with a fresh publish stamp and its recorded sequence
// number, quaternion, flags and raw fields, so a live fusion re-runs on them.
//
// Sensor stamps: a live fusion releases a frame when every sensor has reported at or after its
// time OR its bounded wait (20 ms) on the fusion's own clock has run out, and rejects stamps
// more than 200 ms ahead of that clock (frame_assembler.hpp). Stamps from an hour ago would
// have every frame released incomplete at its first sample, so by default (StampMode::Shifted)
// the playback starts a whole number of seconds after the recording did and, at speed 1, every
// sensor stamp moves by exactly that: each sample keeps its phase on the 40 Hz grid and its
// delay to its publication, so the fusion sees the recorded timing. At speed ≠ 1 the stamps are
// scaled about the start (the grid phases change). StampMode::Recorded publishes them unchanged
// (for receivers that do not judge stamps, e.g. another recorder).
//
// Loop: each pass adds the recording's span (rounded up to whole seconds, + 1 s) to the stamps
// and the sensor's sequence-number span to the sequence numbers, so receivers see one stream
// that goes on, not duplicates.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "twistmocap/bus/participant.hpp"
#include "twistmocap/nodes/clock.hpp"

namespace twistmocap::nodes {

enum class StampMode : std::uint8_t { Shifted, Recorded };

struct SessionReplayParams {
  double speed = 1.0;  ///< > 0
  bool loop = false;
  StampMode stamps = StampMode::Shifted;
  /// Before the first sample, wait until this many readers are matched (at most the timeout).
  std::size_t wait_for_readers = 0;
  double wait_for_readers_timeout_s = 10.0;
  /// Lead time before the first sample [s]: discovery settles, the fusion is ready.
  double lead_s = 2.0;
  std::string topic_name;  ///< empty: twistmocap/imu
};

struct SessionReplayCounters {
  std::uint64_t published = 0;
  std::uint64_t write_failures = 0;
  std::uint64_t passes = 0;  ///< completed passes over the recording
};

class SessionReplayNode {
 public:
  /// `samples`: the samples to play, any order (sorted here by sensor stamp, then subject and
  /// sensor). Throws std::invalid_argument (no samples, speed ≤ 0) or BusError.
  SessionReplayNode(bus::Participant& participant, std::vector<bus::ImuSample> samples, SessionReplayParams params,
                    Clock clock = realtime_ns);
  ~SessionReplayNode();
  SessionReplayNode(const SessionReplayNode&) = delete;
  SessionReplayNode& operator=(const SessionReplayNode&) = delete;

  /// Publishes until the end (or, with loop, until stop()).
  void run();
  void start();
  void stop();
  void join();
  SessionReplayCounters counters() const;
  /// Span of one pass at speed 1 [s].
  double duration_s() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::thread thread_;
};

}  // namespace twistmocap::nodes
