#pragma once
// A sender's clock offset, estimated from its own stamps (docs/time-sync.md). Every sample
// carries the sender's publish stamp; the receiver knows when it handled it. Their difference
//     d = arrival − publish = offset(t) + delay,   delay ≥ delay_min ≥ 0,
// so the lower envelope of d is offset + delay_min: the sender's clock mapped onto ours, off by
// the smallest one-way transport delay (sub-millisecond on a LAN). The envelope is a running
// minimum that may rise at most `rise_ppm` (faster than any crystal drifts, 100 ppm), so it
// follows drift in both directions with O(1) state and no window buffer.
//
// One-way stamps cannot tell a constant delay from an offset, so a small estimate is not acted
// on: within `tolerance_ns` the sender counts as in sync and its stamps are used as they are
// (samples of NTP-synchronised hosts are not disturbed by transport jitter); beyond it they are
// mapped onto the receiver's clock, until the estimate falls back within `release_ns`
// (hysteresis). A jump of the sender's clock (a step, not drift) is adopted only once it is
// consistent for `step_confirm_ns`, so one corrupt or late sample does not move the estimate;
// adopted steps are counted (a violation operators should see).
//
// Pure: time comes in as arguments; no clock, no thread, no allocation.

#include <cstdint>
#include <optional>

namespace twistmocap {

struct ClockOffsetParams {
  bool enabled = true;                       ///< false: stamps are always used as they are
  std::int64_t tolerance_ns = 10'000'000;    ///< |offset| beyond this: correct the stamps [ns]
  std::int64_t release_ns = 5'000'000;       ///< stop correcting once |offset| is within this [ns]
  double rise_ppm = 500.0;                   ///< how fast the envelope may rise (≥ 5× a 100 ppm drift)
  std::int64_t warmup_ns = 200'000'000;      ///< first observations: plain minimum, no step logic [ns]
  std::int64_t step_ns = 50'000'000;         ///< an observation this far off the envelope is a step candidate [ns]
  std::int64_t step_agree_ns = 10'000'000;   ///< candidates of one step agree within this [ns]
  std::int64_t step_confirm_ns = 200'000'000;///< a step is adopted after consistent candidates for this long [ns]
};

enum class ClockObservation : std::uint8_t {
  InLine,     ///< follows the envelope (or lowers it a little)
  Candidate,  ///< far off the envelope: held back until it proves to be a step
  Step,       ///< a confirmed step: the envelope jumped to the new offset
};

class ClockOffsetEstimator {
 public:
  explicit ClockOffsetEstimator(ClockOffsetParams params = {}) : params_(params) {}

  /// One sample: the sender's publish stamp and the receiver's arrival time (its `now`).
  ClockObservation observe(std::int64_t publish_ns, std::int64_t arrival_ns);

  /// offset + delay_min (nullopt before the first observation) [ns].
  std::optional<std::int64_t> offset_ns() const { return offset_; }
  /// Whether stamps are being mapped (|offset| beyond the tolerance, with hysteresis).
  bool correcting() const { return correcting_; }
  /// What is added to the sender's stamps: the offset while correcting, else 0 [ns].
  std::int64_t correction_ns() const { return correcting_ ? *offset_ : 0; }
  /// A sender stamp on the receiver's clock.
  std::int64_t to_receiver(std::int64_t sender_ns) const { return sender_ns + correction_ns(); }
  std::uint64_t steps() const { return steps_; }
  std::uint64_t candidates() const { return candidates_; }
  void reset() { *this = ClockOffsetEstimator(params_); }

 private:
  void update_correcting();

  ClockOffsetParams params_;
  std::optional<std::int64_t> offset_;
  std::int64_t first_arrival_ = 0, last_arrival_ = 0;
  double rise_carry_ = 0.0;  // sub-nanosecond part of the envelope's rise
  bool correcting_ = false;
  // The run of step candidates being checked.
  std::uint32_t run_ = 0;
  std::int64_t run_min_ = 0, run_max_ = 0, run_start_ = 0;
  std::uint64_t steps_ = 0, candidates_ = 0;
};

}  // namespace twistmocap
