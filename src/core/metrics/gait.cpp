// Heel strikes from the sagittal shank angular velocity and cycle-normalised knee and hip
// flexion (gait.hpp).
#include "twistmocap/core/metrics/gait.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "twistmocap/core/angles/joint_angles.hpp"
#include "twistmocap/core/lie/units.hpp"

namespace twistmocap {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Time where the line through (ta, wa), (tb, wb) crosses zero (wa, wb of opposite sign or zero).
double zero_crossing(double ta, double wa, double tb, double wb) {
  const double d = wa - wb;
  return d == 0.0 ? tb : ta + (tb - ta) * wa / d;
}

}  // namespace

// --- HeelStrikeDetector ---------------------------------------------------------------------

HeelStrikeDetector::HeelStrikeDetector(const GaitParams& params) : p_(params) {}

void HeelStrikeDetector::restart() {
  if (have_prev_) ++restarts_;
  raw_n_ = 0;
  have_prev_ = false;
  have_w_ = false;
  have_wm1_ = false;
  in_swing_ = false;
  searching_ = false;
  last_w_ = kNaN;
}

void HeelStrikeDetector::reset() {
  restart();
  last_strike_.reset();
  peaks_n_ = 0;
  have_origin_ = false;
}

std::optional<std::int64_t> HeelStrikeDetector::add(std::int64_t stamp_ns, const Eigen::Matrix3d& world_R_shank,
                                                    bool valid) {
  std::optional<std::int64_t> out;
  // An unknown orientation is skipped: the next known one spans the gap (if ≤ max_frame_gap_s).
  if (!valid || !world_R_shank.allFinite()) return out;
  if (!have_origin_) {
    origin_ns_ = stamp_ns;
    have_origin_ = true;
  }
  if (have_prev_) {
    const double dt = static_cast<double>(stamp_ns - prev_stamp_) * 1e-9;
    if (!(dt > 0.0) || dt > p_.max_frame_gap_s) {
      restart();
    } else {
      // Body-frame increment prev_R⁻¹·R = exp(φ^): ω = φ / dt, φ_y about the medio-lateral axis
      // (y, to the left on both sides); minus: the foot swinging forward is a turn about −y.
      const Eigen::AngleAxisd inc(Eigen::Matrix3d(prev_R_.transpose() * world_R_shank));
      const double w = -inc.angle() * inc.axis().y() / dt * kDegPerRad;
      const double t = static_cast<double>(prev_stamp_ - origin_ns_) * 1e-9 + 0.5 * dt;
      if (std::isfinite(w)) {
        if (raw_n_ == raw_w_.size()) {
          std::copy(raw_w_.begin() + 1, raw_w_.end(), raw_w_.begin());
          std::copy(raw_t_.begin() + 1, raw_t_.end(), raw_t_.begin());
          --raw_n_;
        }
        raw_t_[raw_n_] = t;
        raw_w_[raw_n_] = w;
        ++raw_n_;
        if (raw_n_ == raw_w_.size()) {
          // Centred binomial (1 4 6 4 1)/16: gain cos⁴(πf/f_s), −3 dB at 0.13 f_s (5 Hz at 40 Hz).
          const double s = (raw_w_[0] + 4.0 * raw_w_[1] + 6.0 * raw_w_[2] + 4.0 * raw_w_[3] + raw_w_[4]) / 16.0;
          sample(raw_t_[2], s, out);
        }
      } else {
        restart();
      }
    }
  }
  prev_R_ = world_R_shank;
  prev_stamp_ = stamp_ns;
  have_prev_ = true;
  return out;
}

double HeelStrikeDetector::peak_reference() const {
  if (peaks_n_ == 0) return 0.0;
  std::array<double, 5> p{};
  const std::size_t n = std::min(peaks_n_, p.size());
  std::copy_n(peaks_.begin(), n, p.begin());
  std::nth_element(p.begin(), p.begin() + static_cast<long>(n / 2), p.begin() + static_cast<long>(n));
  return p[n / 2];
}

bool HeelStrikeDetector::is_swing(double duration_s) const {
  return swing_peak_ >= p_.min_swing_peak_dps && swing_integral_ >= p_.min_swing_deg && duration_s >= p_.min_swing_s &&
         duration_s <= p_.max_swing_s;
}

void HeelStrikeDetector::strike(double t, std::optional<std::int64_t>& out) {
  if (last_strike_ && t >= *last_strike_ && t - *last_strike_ < p_.refractory_s) return;  // double detection
  last_strike_ = t;
  out = origin_ns_ + static_cast<std::int64_t>(std::llround(t * 1e9));
}

void HeelStrikeDetector::sample(double t, double w, std::optional<std::int64_t>& out) {
  last_w_ = w;
  if (!have_w_) {
    have_w_ = true;
    t0_ = t;
    w0_ = w;
    return;
  }
  if (searching_) {
    if (have_wm1_ && w0_ <= wm1_ && w0_ < w && t0_ > search_start_) {
      // Local minimum at t0: vertex of the parabola through the three samples (uniform spacing).
      const double den = wm1_ - 2.0 * w0_ + w;
      const double h = 0.5 * (t - wm1_t_);
      const double off = den > 0.0 ? std::clamp(0.5 * h * (wm1_ - w) / den, -h, h) : 0.0;
      searching_ = false;
      strike(t0_ + off, out);
    } else if (t > search_end_) {
      searching_ = false;
      strike(search_best_t_, out);  // no minimum in the window: its lowest sample
    } else if (w < search_best_w_) {
      search_best_t_ = t;
      search_best_w_ = w;
    }
  }
  if (!in_swing_) {
    if (w0_ <= 0.0 && w > 0.0) {
      in_swing_ = true;
      swing_start_ = zero_crossing(t0_, w0_, t, w);
      swing_peak_ = w;
      swing_integral_ = 0.5 * w * (t - swing_start_);
    }
  } else if (w > 0.0) {
    swing_integral_ += 0.5 * (w0_ + w) * (t - t0_);
    swing_peak_ = std::max(swing_peak_, w);
  } else {
    const double end = zero_crossing(t0_, w0_, t, w);
    swing_integral_ += 0.5 * w0_ * (end - t0_);
    in_swing_ = false;
    // After a pause (no heel strike for longer than a stride) the walk may go at another speed.
    if (last_strike_ && end - *last_strike_ > p_.max_stride_s) peaks_n_ = 0;
    const double reference = peak_reference();
    if (is_swing(end - swing_start_)) {
      // Every swing joins the reference, accepted or not: after a change to a much slower walk
      // the reference follows within 3 swings.
      peaks_[peaks_n_ % peaks_.size()] = swing_peak_;
      ++peaks_n_;
    }
    if (is_swing(end - swing_start_) && swing_peak_ >= p_.relative_swing_peak * reference) {
      if (p_.event == HeelStrikeEvent::SwingEnd) {
        strike(end, out);
      } else {
        searching_ = true;
        search_start_ = end;
        search_end_ = end + p_.contact_search_s;
        search_best_t_ = t;
        search_best_w_ = w;
      }
    }
  }
  wm1_t_ = t0_;
  wm1_ = w0_;
  have_wm1_ = true;
  t0_ = t;
  w0_ = w;
}

// --- GaitAnalyzer ---------------------------------------------------------------------------

GaitAnalyzer::GaitAnalyzer(const GaitParams& params) : p_(params) {
  p_.max_cycle_frames = std::max<std::size_t>(p_.max_cycle_frames, 2);
  p_.max_cycles = std::max<std::size_t>(p_.max_cycles, 1);
  for (Leg& leg : legs_) {
    leg.detector = HeelStrikeDetector(p_);
    leg.buffer.resize(p_.max_cycle_frames);
    leg.cycles.resize(p_.max_cycles);
  }
  reset();
}

void GaitAnalyzer::restart() {
  for (Leg& leg : legs_) {
    leg.detector.restart();
    leg.head = leg.size = 0;
    leg.previous_strike.reset();
  }
}

void GaitAnalyzer::reset() {
  restart();
  for (std::size_t k = 0; k < legs_.size(); ++k) {
    Leg& leg = legs_[k];
    leg.detector.reset();
    leg.cycles_head = leg.cycles_size = 0;
    leg.strides_n = 0;
    leg.stats = GaitSide{};
    leg.stats.side = k == 0 ? Side::Left : Side::Right;
  }
  have_stamp_ = false;
  last_stamp_ = 0;
  frames_ = ignored_ = 0;
}

GaitLegSample gait_leg_sample(const SkeletonFrame& f, Side side) {
  const bool left = side == Side::Left;
  const SegmentState& s = f.segment(left ? SegmentId::LeftShank : SegmentId::RightShank);
  const JointId knee = left ? JointId::LeftKnee : JointId::RightKnee;
  const JointId hip = left ? JointId::LeftHip : JointId::RightHip;
  const KneeAngles& k = left ? f.isb.left_knee : f.isb.right_knee;
  const HipAngles& h = left ? f.isb.left_hip : f.isb.right_hip;
  GaitLegSample x;
  x.world_R_shank = s.world_T_segment.rotation();
  x.shank_measured = s.validity == Validity::Measured;
  x.knee_flexion_deg = k.flexion_deg;
  x.hip_flexion_deg = h.flexion_deg;
  x.angles_measured = f.angles_validity(knee) == Validity::Measured && f.angles_validity(hip) == Validity::Measured &&
                      !k.gimbal_lock && !h.gimbal_lock;
  return x;
}

void GaitAnalyzer::add(const SkeletonFrame& f) {
  add(f.stamp_ns, gait_leg_sample(f, Side::Left), gait_leg_sample(f, Side::Right));
}

void GaitAnalyzer::add(std::int64_t stamp_ns, const GaitLegSample& left, const GaitLegSample& right) {
  ++frames_;
  if (have_stamp_ && stamp_ns <= last_stamp_) {
    // A replay or a new source starts over; a late or repeated frame is dropped.
    if (static_cast<double>(last_stamp_ - stamp_ns) * 1e-9 <= p_.restart_back_s) {
      ++ignored_;
      return;
    }
    restart();
  }
  have_stamp_ = true;
  last_stamp_ = stamp_ns;
  add_leg(legs_[0], stamp_ns, left);
  add_leg(legs_[1], stamp_ns, right);
}

void GaitAnalyzer::add_leg(Leg& leg, std::int64_t stamp_ns, const GaitLegSample& x) {
  const std::size_t restarts = leg.detector.restarts();
  const std::optional<std::int64_t> strike = leg.detector.add(stamp_ns, x.world_R_shank, x.shank_measured);
  if (leg.detector.restarts() != restarts) leg.previous_strike.reset();  // a strike may be lost in the gap
  Sample smp;
  smp.t = stamp_ns;
  smp.knee = x.knee_flexion_deg;
  smp.hip = x.hip_flexion_deg;
  smp.valid = x.angles_measured && std::isfinite(smp.knee) && std::isfinite(smp.hip);
  const std::size_t cap = leg.buffer.size();
  if (leg.size == cap) {
    leg.head = (leg.head + 1) % cap;
    --leg.size;
  }
  leg.buffer[(leg.head + leg.size) % cap] = smp;
  ++leg.size;
  if (strike) heel_strike(leg, *strike);
}

void GaitAnalyzer::heel_strike(Leg& leg, std::int64_t t) {
  GaitSide& st = leg.stats;
  ++st.heel_strikes;
  if (st.recent_count == GaitSide::kRecentStrikes) {
    std::copy(st.recent_heel_strikes_ns.begin() + 1, st.recent_heel_strikes_ns.end(), st.recent_heel_strikes_ns.begin());
    --st.recent_count;
  }
  st.recent_heel_strikes_ns[st.recent_count++] = t;
  if (leg.previous_strike) {
    // Against the recent strides (before this one joins them): a missed or spurious strike.
    const double stride = static_cast<double>(t - *leg.previous_strike) * 1e-9;
    bool consistent = true;
    if (leg.strides_n >= 3) {
      std::array<double, 5> d{};
      const std::size_t n = std::min(leg.strides_n, d.size());
      std::copy_n(leg.strides.begin(), n, d.begin());
      std::nth_element(d.begin(), d.begin() + static_cast<long>(n / 2), d.begin() + static_cast<long>(n));
      const double median = d[n / 2];
      consistent = stride <= p_.max_stride_ratio * median && stride * p_.max_stride_ratio >= median;
    }
    if (stride > p_.max_stride_s) leg.strides_n = 0;  // a pause: the walk may go on at another speed
    if (stride >= p_.min_stride_s && stride <= p_.max_stride_s) leg.strides[leg.strides_n++ % leg.strides.size()] = stride;
    Cycle c;
    if (consistent && normalise(leg, *leg.previous_strike, t, c)) {
      const std::size_t cap = leg.cycles.size();
      if (leg.cycles_size == cap) {
        leg.cycles[leg.cycles_head] = c;  // the oldest makes room
        leg.cycles_head = (leg.cycles_head + 1) % cap;
      } else {
        leg.cycles[(leg.cycles_head + leg.cycles_size) % cap] = c;
        ++leg.cycles_size;
      }
      ++st.cycles_total;
    } else {
      ++st.rejected_cycles;
    }
  }
  leg.previous_strike = t;
  // Keep the last frame at or before the heel strike: it brackets the next stride's start.
  while (leg.size >= 2 && at(leg, 1).t <= t) {
    leg.head = (leg.head + 1) % leg.buffer.size();
    --leg.size;
  }
}

bool GaitAnalyzer::normalise(const Leg& leg, std::int64_t t0, std::int64_t t1, Cycle& out) const {
  const double stride_s = static_cast<double>(t1 - t0) * 1e-9;
  if (!(stride_s >= p_.min_stride_s && stride_s <= p_.max_stride_s)) return false;
  if (leg.size < 2 || at(leg, 0).t > t0 || at(leg, leg.size - 1).t < t1) return false;  // not all buffered
  // Frames from the last at or before t0 to the first at or after t1: all valid, no long gap.
  std::size_t first = 0;
  while (first + 1 < leg.size && at(leg, first + 1).t <= t0) ++first;
  const auto max_gap_ns = static_cast<std::int64_t>(p_.max_frame_gap_s * 1e9);
  std::size_t last = first;
  for (;; ++last) {
    if (!at(leg, last).valid) return false;
    if (at(leg, last).t >= t1) break;
    if (at(leg, last + 1).t - at(leg, last).t > max_gap_ns) return false;
  }
  out.start_ns = t0;
  out.end_ns = t1;
  std::size_t j = first;
  for (std::size_t k = 0; k < kGaitCyclePoints; ++k) {
    const double tk = static_cast<double>(t0) + static_cast<double>(t1 - t0) * static_cast<double>(k) /
                                                    static_cast<double>(kGaitCyclePoints - 1);
    while (j + 1 < last && static_cast<double>(at(leg, j + 1).t) <= tk) ++j;
    const Sample& a = at(leg, j);
    const Sample& b = at(leg, j + 1 <= last ? j + 1 : j);
    const double span = static_cast<double>(b.t - a.t);
    const double u = span > 0.0 ? std::clamp((tk - static_cast<double>(a.t)) / span, 0.0, 1.0) : 0.0;
    out.knee[k] = a.knee + (b.knee - a.knee) * u;
    out.hip[k] = a.hip + (b.hip - a.hip) * u;
  }
  return true;
}

void GaitAnalyzer::summarise(const Leg& leg, GaitSide& out) const {
  out = leg.stats;
  const std::size_t n = leg.cycles_size;
  out.cycles = n;
  out.knee_flexion_mean_deg.fill(kNaN);
  out.knee_flexion_sd_deg.fill(kNaN);
  out.hip_flexion_mean_deg.fill(kNaN);
  out.hip_flexion_sd_deg.fill(kNaN);
  if (n == 0) return;
  auto cycle = [&](std::size_t i) -> const Cycle& { return leg.cycles[(leg.cycles_head + i) % leg.cycles.size()]; };
  const double dn = static_cast<double>(n);
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) sum += static_cast<double>(cycle(i).end_ns - cycle(i).start_ns) * 1e-9;
  out.stride_s_mean = sum / dn;
  out.cadence_steps_per_min = 120.0 / out.stride_s_mean;
  if (n >= 2) {
    double ss = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double d = static_cast<double>(cycle(i).end_ns - cycle(i).start_ns) * 1e-9 - out.stride_s_mean;
      ss += d * d;
    }
    out.stride_s_sd = std::sqrt(ss / (dn - 1.0));
  }
  for (std::size_t k = 0; k < kGaitCyclePoints; ++k) {
    double sk = 0.0, sh = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      sk += cycle(i).knee[k];
      sh += cycle(i).hip[k];
    }
    out.knee_flexion_mean_deg[k] = sk / dn;
    out.hip_flexion_mean_deg[k] = sh / dn;
    if (n < 2) continue;
    double vk = 0.0, vh = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double dk = cycle(i).knee[k] - out.knee_flexion_mean_deg[k];
      const double dh = cycle(i).hip[k] - out.hip_flexion_mean_deg[k];
      vk += dk * dk;
      vh += dh * dh;
    }
    out.knee_flexion_sd_deg[k] = std::sqrt(vk / (dn - 1.0));
    out.hip_flexion_sd_deg[k] = std::sqrt(vh / (dn - 1.0));
  }
}

GaitResult GaitAnalyzer::result() const {
  GaitResult r;
  r.frames = frames_;
  r.ignored_frames = ignored_;
  summarise(legs_[0], r.left);
  summarise(legs_[1], r.right);
  const double n = static_cast<double>(r.left.cycles + r.right.cycles);
  if (n > 0) {
    const double total = (r.left.cycles ? r.left.stride_s_mean * static_cast<double>(r.left.cycles) : 0.0) +
                         (r.right.cycles ? r.right.stride_s_mean * static_cast<double>(r.right.cycles) : 0.0);
    r.cadence_steps_per_min = 120.0 * n / total;
  }
  return r;
}

}  // namespace twistmocap
