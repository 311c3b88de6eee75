#pragma once
// Gait cycles from skeleton frames, frame by frame (the dashboard's gait view, issue 11).
//
// Heel strike: the shank gyroscope method (Aminian et al. 2002, J Biomech 35:689; Salarian et al.
// 2004, IEEE TBME 51:1434). The sagittal angular velocity of the shank ω (positive when the foot
// swings forward) has one large positive peak per stride, at mid-swing; initial contact follows,
// where the forward swing is stopped. Here ω comes from the fused shank orientation of
// consecutive frames (the body-frame rotation increment about the segment's medio-lateral y
// axis), smoothed by a centred 5-tap binomial filter (2 frames of delay, no phase shift).
// A run of ω > 0 is a swing when
//   - its peak ≥ GaitParams::min_swing_peak_dps and ≥ relative_swing_peak × the median peak of
//     the side's last 5 swings (the peak scales with the walking speed; forgotten after a pause
//     longer than max_stride_s),
//   - the forward rotation ∫ω dt over the run ≥ min_swing_deg (79° in the simulated gait at every
//     speed; standing, the calibration poses and the standing leg lifts turn the shank forward
//     far less),
//   - and it lasts between min_swing_s and max_swing_s;
// its heel strike must come ≥ refractory_s after the side's previous one (double detections).
// The instant taken as the heel strike (HeelStrikeEvent):
//   - SwingEnd (default): the end of the run, the zero crossing of ω after the mid-swing peak
//     (interpolated between frames), where the shank is most inclined forward. Our input is
//     fused orientation at the frame rate (40 Hz live), which smooths away the short impact
//     transient the gyroscope methods look for; the zero crossing does not need it. In real gait
//     the forward swing ends shortly before contact, so this event may lead it by a few per cent
//     of the cycle: validated here only against the simulator, whose heel strike is this instant.
//   - ContactMinimum: the first local minimum of ω after the zero crossing within
//     contact_search_s (parabolic refinement), the Aminian/Salarian event, for data that resolve
//     the impact. The simulator has no impact: there this minimum is the loading response,
//     0.10 cycle after the heel strike.
//
// Cycles: between consecutive heel strikes of one side (a stride), knee and hip flexion (ISB
// angle 0 of the knee and hip, joint_angles.hpp), resampled by linear interpolation in time at
// 101 points, 0…100 % of the stride. A stride is rejected when
//   - it lasts less than min_stride_s or more than max_stride_s,
//   - a frame in it (or bracketing its ends) has a knee or hip angle not Measured, not finite or
//     at gimbal lock, or frames in it are more than max_frame_gap_s apart,
//   - the shank signal was lost in it (a heel strike may be missing),
//   - or it is more than max_stride_ratio longer or shorter than the median of the side's recent
//     strides (a missed or a spurious heel strike).
// The result: per side the mean ± SD (sample SD) of both curves over the last max_cycles kept
// strides, their stride time mean ± SD, and the cadence (2 steps per stride).
//
// No normative band: we have no reference curves whose licence lets us ship them.
//
// Accuracy on the simulated walk (tests/unit/metrics/test_gait.cpp prints the figures): every
// full-amplitude cycle found at strides of 0.55–2.2 s; heel strikes within 6.2 ms of the true ones
// on truth frames and within 2.8 ms on frames of the offline pipeline from noisy IMUs (within 36
// ms, 2 % of the stride, with 0.5° of white orientation noise per frame); mean knee and hip
// curves within 1.3° RMS of the truth normalised at the true heel strikes.
//
// Cost: memory fixed at construction (max_cycles strides of 2 × 101 doubles and
// max_cycle_frames buffered frames per side, ~100 KB per side by default); add() does not
// allocate and is O(1) except at a heel strike (O(frames of the stride)); result() is
// O(max_cycles × 101) and does not allocate either.

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "twistmocap/core/body/segment.hpp"
#include "twistmocap/core/frame/skeleton_frame.hpp"

namespace twistmocap {

enum class HeelStrikeEvent : std::uint8_t { SwingEnd, ContactMinimum };

struct GaitParams {
  HeelStrikeEvent event = HeelStrikeEvent::SwingEnd;
  double min_swing_peak_dps = 50.0;   ///< absolute floor of the mid-swing peak of ω [deg/s]
  double relative_swing_peak = 0.3;   ///< of the median of the last 5 swings' peaks
  double min_swing_deg = 20.0;        ///< forward shank rotation ∫ω dt over the swing [deg]
  double min_swing_s = 0.08;          ///< duration of the ω > 0 run [s]
  double max_swing_s = 1.5;
  double refractory_s = 0.4;          ///< a heel strike sooner after the side's previous one is a double detection [s]
  double contact_search_s = 0.3;      ///< ContactMinimum: window after the swing end [s]
  double max_frame_gap_s = 0.1;       ///< a longer gap between valid shank orientations restarts detection [s]
  double restart_back_s = 1.0;        ///< a stamp this much before the last restarts the stream; less: the frame is ignored [s]
  double min_stride_s = 0.4;          ///< plausible stride times [s]
  double max_stride_s = 2.5;
  /// A stride longer than this × the median of the side's last 5 plausible strides, or shorter
  /// than it ÷ this, is rejected: a missed or a spurious heel strike (needs 3 earlier strides;
  /// they are forgotten after a pause longer than max_stride_s).
  double max_stride_ratio = 1.6;
  std::size_t max_cycles = 50;        ///< strides kept per side (the most recent)
  std::size_t max_cycle_frames = 512; ///< frames buffered per side (≥ max_stride_s × frame rate)
};

/// One leg's heel-strike detector on the sagittal shank angular velocity (see the file comment).
class HeelStrikeDetector {
 public:
  explicit HeelStrikeDetector(const GaitParams& params = {});
  /// One frame's shank orientation (world_R_shank) at stamp_ns, `valid` when it is known
  /// (Measured). Returns the stamp of a heel strike detected with this frame (it lies a few frames
  /// back), if any. Stamps must increase. A frame without a valid orientation is skipped; when the
  /// next valid one is more than max_frame_gap_s after the last, detection restarts.
  std::optional<std::int64_t> add(std::int64_t stamp_ns, const Eigen::Matrix3d& world_R_shank, bool valid);
  void restart();  ///< forget the signal (not the speed adaptation)
  /// How often a running signal was lost (a gap, a stamp not after the last): a heel strike may
  /// have been missed.
  std::size_t restarts() const { return restarts_; }
  void reset();    ///< restart() and forget the accepted peaks
  /// The last smoothed ω sample [deg/s] (NaN before the filter is full), for plots and tests.
  double last_angular_velocity_dps() const { return last_w_; }

 private:
  void sample(double t, double w, std::optional<std::int64_t>& out);
  void strike(double t, std::optional<std::int64_t>& out);
  bool is_swing(double duration_s) const;  // the absolute criteria
  double peak_reference() const;

  GaitParams p_;
  // Times are seconds after origin_ns_ (the first stamp since reset): doubles keep sub-µs there.
  bool have_origin_ = false;
  std::int64_t origin_ns_ = 0;
  // Raw ω samples (between consecutive frames) for the centred smoothing.
  std::array<double, 5> raw_t_{}, raw_w_{};
  std::size_t raw_n_ = 0;
  bool have_prev_ = false;
  std::int64_t prev_stamp_ = 0;
  Eigen::Matrix3d prev_R_ = Eigen::Matrix3d::Identity();
  // Smoothed signal and the swing in progress.
  bool have_w_ = false;
  double t0_ = 0.0, w0_ = 0.0;
  double last_w_ = std::numeric_limits<double>::quiet_NaN();
  bool in_swing_ = false;
  double swing_start_ = 0.0, swing_peak_ = 0.0, swing_integral_ = 0.0;
  // ContactMinimum: searching after an accepted swing end.
  bool searching_ = false;
  double search_start_ = 0.0, search_end_ = 0.0, search_best_t_ = 0.0, search_best_w_ = 0.0;
  double wm1_t_ = 0.0, wm1_ = 0.0;  // the sample before t0_ (parabolic refinement)
  bool have_wm1_ = false;
  std::optional<double> last_strike_;
  std::array<double, 5> peaks_{};  // last swings' peaks (ring)
  std::size_t peaks_n_ = 0;
  std::size_t restarts_ = 0;
};

inline constexpr std::size_t kGaitCyclePoints = 101;  ///< 0, 1, …, 100 % of the stride
using GaitCurve = std::array<double, kGaitCyclePoints>;

struct GaitSide {
  Side side = Side::Left;
  std::size_t cycles = 0;            ///< strides in the statistics (≤ GaitParams::max_cycles)
  std::size_t cycles_total = 0;      ///< strides accepted since reset (kept or dropped)
  std::size_t rejected_cycles = 0;   ///< implausible stride time, invalid angles or gap inside
  std::size_t heel_strikes = 0;      ///< heel strikes since reset
  static constexpr std::size_t kRecentStrikes = 8;
  std::array<std::int64_t, kRecentStrikes> recent_heel_strikes_ns{};  ///< oldest first
  std::size_t recent_count = 0;      ///< entries in recent_heel_strikes_ns
  double stride_s_mean = std::numeric_limits<double>::quiet_NaN();  ///< NaN without cycles
  double stride_s_sd = std::numeric_limits<double>::quiet_NaN();    ///< NaN with < 2 cycles
  double cadence_steps_per_min = std::numeric_limits<double>::quiet_NaN();  ///< 120 / stride_s_mean
  GaitCurve knee_flexion_mean_deg{}, knee_flexion_sd_deg{};  ///< NaN without cycles (sd: < 2)
  GaitCurve hip_flexion_mean_deg{}, hip_flexion_sd_deg{};
};

struct GaitResult {
  std::size_t frames = 0;           ///< frames given since reset
  std::size_t ignored_frames = 0;   ///< stamps not after the previous one
  GaitSide left, right;
  /// 120 / (mean stride time over both sides' kept strides) [steps/min]; NaN without cycles.
  double cadence_steps_per_min = std::numeric_limits<double>::quiet_NaN();
};

/// What the analyzer takes of one leg in one frame (from a SkeletonFrame, or from the Skeleton
/// topic: the shank's world_R_segment and valid, the knee's and hip's isb_first_deg, isb_valid
/// and isb_gimbal_lock).
struct GaitLegSample {
  Eigen::Matrix3d world_R_shank = Eigen::Matrix3d::Identity();
  bool shank_measured = false;  ///< the shank orientation is known
  double knee_flexion_deg = std::numeric_limits<double>::quiet_NaN();  ///< ISB knee angle 0
  double hip_flexion_deg = std::numeric_limits<double>::quiet_NaN();   ///< ISB hip angle 0
  bool angles_measured = false;  ///< both joints' angles Measured and neither at gimbal lock
};
/// The leg's sample of a frame (Measured orientation and angles).
GaitLegSample gait_leg_sample(const SkeletonFrame& frame, Side side);

/// Heel strikes and cycle-normalised knee and hip flexion of one subject, frame by frame.
class GaitAnalyzer {
 public:
  /// Allocates all its memory here.
  explicit GaitAnalyzer(const GaitParams& params = {});
  void add(const SkeletonFrame& frame);
  /// The same from the two legs' samples.
  void add(std::int64_t stamp_ns, const GaitLegSample& left, const GaitLegSample& right);
  GaitResult result() const;
  void reset();
  const GaitParams& params() const { return p_; }

 private:
  struct Sample {
    std::int64_t t = 0;
    double knee = 0.0, hip = 0.0;
    bool valid = false;
  };
  struct Cycle {
    std::int64_t start_ns = 0, end_ns = 0;
    GaitCurve knee{}, hip{};
  };
  struct Leg {
    HeelStrikeDetector detector;
    std::vector<Sample> buffer;  // ring, capacity max_cycle_frames
    std::size_t head = 0, size = 0;
    std::optional<std::int64_t> previous_strike;
    std::array<double, 5> strides{};  // last plausible stride times [s] (ring)
    std::size_t strides_n = 0;
    std::vector<Cycle> cycles;   // ring, capacity max_cycles
    std::size_t cycles_head = 0, cycles_size = 0;
    GaitSide stats;              // counts and recent strikes; the rest filled by result()
  };
  void restart();
  void add_leg(Leg& leg, std::int64_t stamp_ns, const GaitLegSample& x);
  void heel_strike(Leg& leg, std::int64_t t);
  bool normalise(const Leg& leg, std::int64_t t0, std::int64_t t1, Cycle& out) const;
  void summarise(const Leg& leg, GaitSide& out) const;
  const Sample& at(const Leg& leg, std::size_t i) const { return leg.buffer[(leg.head + i) % leg.buffer.size()]; }

  GaitParams p_;
  std::array<Leg, 2> legs_;
  bool have_stamp_ = false;
  std::int64_t last_stamp_ = 0;
  std::size_t frames_ = 0, ignored_ = 0;
};

}  // namespace twistmocap
