#include "twistmocap/core/assembly/frame_assembler.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace twistmocap {

const char* to_string(SampleVerdict v) {
  switch (v) {
    case SampleVerdict::Accepted: return "accepted";
    case SampleVerdict::NonFinite: return "non-finite quaternion";
    case SampleVerdict::NonUnit: return "non-unit quaternion";
    case SampleVerdict::UnknownSensor: return "unknown sensor";
    case SampleVerdict::Duplicate: return "duplicate sequence number";
    case SampleVerdict::OutOfOrder: return "out-of-order sample";
    case SampleVerdict::FutureStamp: return "stamp in the future";
  }
  return "?";
}

std::uint64_t SensorCounters::received() const {
  std::uint64_t n = 0;
  for (auto c : by_verdict) n += c;
  return n;
}

namespace {
constexpr std::int64_t kOldestStamp_ns = -(std::int64_t{1} << 62);

// First grid point k·period ≥ t (floor division that is correct for negative t too).
std::int64_t ceil_to_grid(std::int64_t t, std::int64_t period) {
  std::int64_t k = t / period;
  if (k * period < t) ++k;
  return k * period;
}
}  // namespace

FrameAssembler::FrameAssembler(std::vector<SensorId> expected, FrameAssemblerParams params)
    : expected_(std::move(expected)),
      params_(params),
      period_ns_(static_cast<std::int64_t>(std::llround(1e9 / params.frame_rate_hz))),
      buffers_(expected_.size()) {
  for (Buffer& b : buffers_) b.clock = ClockOffsetEstimator(params_.clock_offset);
}

void FrameAssembler::reset() {
  buffers_.assign(expected_.size(), Buffer{});
  for (Buffer& b : buffers_) b.clock = ClockOffsetEstimator(params_.clock_offset);
  next_frame_ns_.reset();
  sequence_ = 0;
  incomplete_ = 0;
}

std::optional<std::size_t> FrameAssembler::slot(SensorId s) const {
  for (std::size_t i = 0; i < expected_.size(); ++i)
    if (expected_[i] == s) return i;
  return std::nullopt;
}

SampleVerdict FrameAssembler::add(SensorId sensor, std::uint64_t seq, std::int64_t sensor_stamp_ns,
                                  std::int64_t publish_ns, const Eigen::Quaterniond& q,
                                  std::int64_t now_ns) {
  const auto i = slot(sensor);
  if (!i) return SampleVerdict::UnknownSensor;
  switch (check_unit_quaternion(q, params_.unit_norm_tolerance)) {
    case QuaternionCheck::NonFinite: return SampleVerdict::NonFinite;
    case QuaternionCheck::NonUnit: return SampleVerdict::NonUnit;
    case QuaternionCheck::Unit: break;
  }
  // Stamps come off the wire (any int64). One beyond ±2^62 ns is no clock's; refusing it keeps
  // every difference of two stamps, a stamp minus a window and the clock estimate within int64.
  if (sensor_stamp_ns <= kOldestStamp_ns || publish_ns <= kOldestStamp_ns) return SampleVerdict::OutOfOrder;
  if (sensor_stamp_ns >= -kOldestStamp_ns || publish_ns >= -kOldestStamp_ns) return SampleVerdict::FutureStamp;
  Buffer& b = buffers_[*i];
  // A re-delivered sample says nothing about the sender's clock now.
  if (b.last_seq && seq == *b.last_seq) return SampleVerdict::Duplicate;
  b.clock.observe(publish_ns, now_ns);
  const std::int64_t stamp_ns = b.clock.to_receiver(sensor_stamp_ns);
  if (stamp_ns > now_ns + params_.future_tolerance_ns) return SampleVerdict::FutureStamp;
  if (b.last_seq) {
    if (stamp_ns <= b.newest().stamp_ns) return SampleVerdict::OutOfOrder;
    if (seq < *b.last_seq) {
      // Sequence back, stamp on: a restarted sender (numbering from 0 again) — or a sample that
      // overtook others. Only the first is further on than the stale threshold: a process
      // restart takes far longer, and a stale sensor's buffer is not interpolated across.
      if (stamp_ns - b.newest().stamp_ns <= params_.stale_after_ns) return SampleVerdict::OutOfOrder;
      ++b.restarts;
    }
  }
  b.head = b.count == 0 ? 0 : (b.head + 1) % kDepth;
  b.ring[b.head] = Sample{stamp_ns, publish_ns, q.normalized()};
  if (b.count < kDepth) ++b.count;
  b.last_seq = seq;
  if (!next_frame_ns_) next_frame_ns_ = ceil_to_grid(stamp_ns, period_ns_);
  return SampleVerdict::Accepted;
}

std::optional<SensorClock> FrameAssembler::sensor_clock(SensorId sensor) const {
  const auto i = slot(sensor);
  if (!i) return std::nullopt;
  const Buffer& b = buffers_[*i];
  return SensorClock{b.clock.offset_ns(), b.clock.correcting(), b.clock.correction_ns(), b.clock.steps(), b.restarts};
}

AssembledReading FrameAssembler::read(std::size_t i, std::int64_t t) const {
  const Buffer& b = buffers_[i];
  AssembledReading r;
  r.sensor = expected_[i];
  if (b.count == 0) return r;  // Missing
  const Sample* before = nullptr;  // newest with stamp ≤ t
  const Sample* after = nullptr;   // oldest with stamp ≥ t
  for (std::size_t k = 0; k < b.count; ++k) {
    const Sample& s = b.at_age(k);
    if (s.stamp_ns >= t) after = &s;
    if (s.stamp_ns <= t) { before = &s; break; }
  }
  const std::int64_t stale = params_.stale_after_ns;
  if (before && after) {
    if (after->stamp_ns - before->stamp_ns <= stale) {
      const double span = static_cast<double>(after->stamp_ns - before->stamp_ns);
      const double u = span > 0 ? static_cast<double>(t - before->stamp_ns) / span : 0.0;
      r.quality = ReadingQuality::Interpolated;
      r.earth_R_sensor = before->q.slerp(u, after->q);
      r.sample_stamp_ns = after->stamp_ns;
      r.sample_publish_ns = after->publish_ns;
      return r;
    }
  }
  if (before && t - before->stamp_ns <= stale) {
    r.quality = ReadingQuality::Held;
    r.earth_R_sensor = before->q;
    r.sample_stamp_ns = before->stamp_ns;
    r.sample_publish_ns = before->publish_ns;
    return r;
  }
  if (after && after->stamp_ns - t <= period_ns_) {
    // Data resumed just after t (no sample shortly before): nearest sample, within one period.
    r.quality = ReadingQuality::Held;
    r.earth_R_sensor = after->q;
    r.sample_stamp_ns = after->stamp_ns;
    r.sample_publish_ns = after->publish_ns;
    return r;
  }
  const Sample& n = before ? *before : *after;
  r.quality = ReadingQuality::Stale;
  r.earth_R_sensor = n.q;
  r.sample_stamp_ns = n.stamp_ns;
  r.sample_publish_ns = n.publish_ns;
  return r;
}

std::optional<AssembledFrame> FrameAssembler::poll(std::int64_t now_ns) {
  while (next_frame_ns_) {
    const std::int64_t t = *next_frame_ns_;
    bool waiting = false;
    for (const Buffer& b : buffers_) {
      if (b.count == 0) {
        // Never seen: waited for (up to max_wait) only for the first frame, so that a
        // sensor that is absent for good does not delay every frame.
        waiting |= sequence_ == 0;
        continue;
      }
      if (b.newest().stamp_ns >= t) continue;
      if (t - b.newest().stamp_ns > params_.stale_after_ns) continue;  // stale: does not hold back
      waiting = true;
    }
    if (waiting && now_ns < t + params_.max_wait_ns) return std::nullopt;
    if (!waiting && now_ns + params_.future_tolerance_ns < t) return std::nullopt;

    AssembledFrame f;
    f.stamp_ns = t;
    f.complete = !waiting;
    f.readings.reserve(expected_.size());
    bool usable = false;
    for (std::size_t i = 0; i < expected_.size(); ++i) {
      f.readings.push_back(read(i, t));
      const auto q = f.readings.back().quality;
      usable |= q == ReadingQuality::Interpolated || q == ReadingQuality::Held;
    }
    if (!usable) {
      // Nothing to report at t: jump to where data resumes, or wait for it.
      std::int64_t resume = std::numeric_limits<std::int64_t>::max();
      for (const Buffer& b : buffers_)
        for (std::size_t k = 0; k < b.count; ++k)
          if (b.at_age(k).stamp_ns > t && b.at_age(k).stamp_ns < resume) resume = b.at_age(k).stamp_ns;
      if (resume == std::numeric_limits<std::int64_t>::max()) return std::nullopt;
      next_frame_ns_ = ceil_to_grid(resume, period_ns_);
      continue;
    }
    std::int64_t newest_pub = 0;
    for (const auto& r : f.readings)
      if (r.quality != ReadingQuality::Missing) newest_pub = std::max(newest_pub, r.sample_publish_ns);
    f.newest_sample_publish_ns = newest_pub;
    f.sequence = sequence_++;
    if (!f.complete) ++incomplete_;
    next_frame_ns_ = t + period_ns_;
    return f;
  }
  return std::nullopt;
}

}  // namespace twistmocap
