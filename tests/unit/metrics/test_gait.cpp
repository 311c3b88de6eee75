// Heel strikes and cycle-normalised knee/hip flexion (core/metrics/gait.hpp) against the
// simulator's walking motion, whose heel strikes are known from its definition
// (src/core/sim/protocols.cpp, WalkingMotion): the left cycle fraction is c = (t − t_walk) / T with
// T = 1.1 s / speed and t_walk the start of the "walking" phase; left heel strike at integer c,
// right at c + ½. The test checks that this phase is what the motion does (the hip flexion of
// 10° + 20° cos 2πc peaks there), then compares: heel-strike instants, detected vs. simulated
// cycles, stride time, and the mean knee/hip flexion curves against the truth angles of the
// BodyState normalised at the true heel strikes. Inputs: truth frames, truth frames with
// orientation and angle noise, and the full pipeline on simulated noisy IMUs. Non-walking
// protocols give no cycles; invalid and out-of-order frames neither crash nor corrupt.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "twistmocap/core/angles/joint_angles.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/lie/units.hpp"
#include "twistmocap/core/metrics/gait.hpp"
#include "twistmocap/core/metrics/range_of_motion.hpp"
#include "twistmocap/core/pipeline/offline_pipeline.hpp"
#include "twistmocap/core/sim/imu_synthesis.hpp"
#include "twistmocap/core/sim/noise_model.hpp"
#include "twistmocap/core/sim/protocols.hpp"
#include "twistmocap/core/sim/sensor_placement.hpp"

namespace twistmocap {
namespace {

// Sensor-clock-like stamps (ns since the epoch, ~2023): the detector must keep sub-ms precision.
constexpr std::int64_t kBase = 1'700'000'000'000'000'000;
constexpr std::int64_t kFrameNs = 25'000'000;  // 40 Hz, the live skeleton rate

const BodyModel& model() {
  static const BodyModel m = make_body_model(1.75);
  return m;
}

BuiltinMotionParams motion_params(double speed, int cycles = 8) {
  BuiltinMotionParams mp;
  mp.speed = speed;
  mp.gait_cycles = cycles;
  mp.start_position_m.z() = standing_root_height(model());
  return mp;
}

double phase_start(const MotionSource& m, const std::string& label) {
  for (const auto& p : m.phases())
    if (p.label == label) return p.start_s;
  ADD_FAILURE() << "no phase " << label;
  return 0.0;
}

double seconds(std::int64_t stamp_ns) { return static_cast<double>(stamp_ns - kBase) * 1e-9; }

// Truth frames at 40 Hz; optional noise: each segment turned by a random rotation of σ per axis,
// and σ added to the knee and hip flexion angles.
std::vector<SkeletonFrame> truth_frames(const MotionSource& m, double noise_deg = 0.0, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, noise_deg * kRadPerDeg);
  std::vector<SkeletonFrame> out;
  for (std::int64_t k = 0; static_cast<double>(k * kFrameNs) * 1e-9 <= m.duration_s(); ++k) {
    SkeletonFrame f = truth_frame(model(), m.state(static_cast<double>(k * kFrameNs) * 1e-9), kBase + k * kFrameNs);
    if (noise_deg > 0.0) {
      for (auto& s : f.segments) {
        const Eigen::Vector3d v(n(rng), n(rng), n(rng));
        const Eigen::Matrix3d R = s.world_T_segment.rotation() *
                                  Eigen::AngleAxisd(v.norm(), v.norm() > 0 ? v.normalized() : Eigen::Vector3d::UnitX())
                                      .toRotationMatrix();
        s.world_T_segment = SE3(R, s.world_T_segment.translation());
      }
      for (auto* a : {&f.isb.left_knee.flexion_deg, &f.isb.right_knee.flexion_deg, &f.isb.left_hip.flexion_deg,
                      &f.isb.right_hip.flexion_deg})
        *a += n(rng) * kDegPerRad;
    }
    out.push_back(std::move(f));
  }
  return out;
}

// The heel strikes of one side by the detector alone (all of them, for timing).
std::vector<std::int64_t> detect(const std::vector<SkeletonFrame>& frames, Side side, const GaitParams& p = {}) {
  HeelStrikeDetector d(p);
  std::vector<std::int64_t> out;
  const SegmentId shank = side == Side::Left ? SegmentId::LeftShank : SegmentId::RightShank;
  for (const auto& f : frames)
    if (auto s = d.add(f.stamp_ns, f.segment(shank).world_T_segment.rotation(),
                       f.segment(shank).validity == Validity::Measured))
      out.push_back(*s);
  return out;
}

struct Truth {
  double t_walk = 0.0, period = 0.0, t_end = 0.0;
  // The true heel strike of `side` nearest to t [s].
  double nearest(double t, Side side) const {
    const double off = side == Side::Left ? 0.0 : 0.5;
    return t_walk + (std::round((t - t_walk) / period - off) + off) * period;
  }
};

Truth truth_of(const MotionSource& m, double speed) {
  Truth tr;
  tr.t_walk = phase_start(m, "walking");
  tr.period = 1.1 / speed;
  tr.t_end = phase_start(m, "still");
  return tr;
}

double knee_truth(const MotionSource& m, double t, Side s) {
  return knee_angles(m.state(t).parent_R_child[index(s == Side::Left ? JointId::LeftKnee : JointId::RightKnee)], s)
      .flexion_deg;
}
double hip_truth(const MotionSource& m, double t, Side s) {
  return hip_angles(m.state(t).parent_R_child[index(s == Side::Left ? JointId::LeftHip : JointId::RightHip)], s)
      .flexion_deg;
}

struct Accuracy {
  std::size_t strikes = 0;
  // Heel-strike error vs. the nearest true strike: signed mean and max |error| over the strikes of
  // the full-amplitude gait, and max |error| over all (the ramps into and out of the walk change
  // the amplitude within a cycle, which moves the shank's features off the phase formula's c = 0).
  double strike_mean_ms = 0.0, strike_max_ms = 0.0, strike_max_all_ms = 0.0;
  double steady_stride_error_ms = 0.0;  // |mean of the detected full-amplitude strides − T|
  std::size_t cycles = 0;
  double stride_error_ms = 0.0;    // analyzer: |mean stride − T|
  double stride_sd_ms = 0.0;
  double cadence = 0.0;
  double knee_rms_deg = 0.0, hip_rms_deg = 0.0;  // mean curve vs. the truth's mean at the true strikes
};

// Runs analyzer and detector over the frames and compares one side with the truth.
Accuracy evaluate(const MotionSource& m, const Truth& tr, const std::vector<SkeletonFrame>& frames, Side side,
                  const GaitParams& p = {}) {
  GaitAnalyzer g(p);
  for (const auto& f : frames) g.add(f);
  const GaitResult r = g.result();
  const GaitSide& gs = side == Side::Left ? r.left : r.right;
  const std::vector<std::int64_t> strikes = detect(frames, side, p);
  Accuracy a;
  a.strikes = strikes.size();
  EXPECT_EQ(gs.heel_strikes, strikes.size());
  // The analyzer's recent strikes are the detector's last ones.
  EXPECT_EQ(gs.recent_count, std::min(strikes.size(), GaitSide::kRecentStrikes));
  for (std::size_t i = 0; i < gs.recent_count; ++i)
    EXPECT_EQ(gs.recent_heel_strikes_ns[i], strikes[strikes.size() - gs.recent_count + i]);
  auto steady = [&](double t) { return t > tr.t_walk + 0.9 * tr.period && t < tr.t_walk + 9.1 * tr.period; };
  std::size_t ns = 0, nstride = 0;
  double stride_sum = 0.0;
  for (std::size_t i = 0; i < strikes.size(); ++i) {
    const double t = seconds(strikes[i]);
    const double e = t - tr.nearest(t, side);
    a.strike_max_all_ms = std::max(a.strike_max_all_ms, std::abs(e) * 1e3);
    if (!steady(t)) continue;
    a.strike_mean_ms += e * 1e3;
    ++ns;
    a.strike_max_ms = std::max(a.strike_max_ms, std::abs(e) * 1e3);
    if (i > 0 && steady(seconds(strikes[i - 1]))) {
      stride_sum += static_cast<double>(strikes[i] - strikes[i - 1]) * 1e-9;
      ++nstride;
    }
  }
  if (ns > 0) a.strike_mean_ms /= static_cast<double>(ns);
  EXPECT_GE(nstride, 7u);
  if (nstride > 0) a.steady_stride_error_ms = std::abs(stride_sum / static_cast<double>(nstride) - tr.period) * 1e3;
  // The truth curves: the same strides, between the true strikes, from the BodyState.
  GaitCurve knee{}, hip{};
  std::size_t n = 0;
  for (std::size_t i = 0; i + 1 < strikes.size(); ++i) {
    const double stride = static_cast<double>(strikes[i + 1] - strikes[i]) * 1e-9;
    if (stride < p.min_stride_s || stride > p.max_stride_s) continue;
    const double t0 = tr.nearest(seconds(strikes[i]), side), t1 = tr.nearest(seconds(strikes[i + 1]), side);
    for (std::size_t k = 0; k < kGaitCyclePoints; ++k) {
      const double t = t0 + (t1 - t0) * static_cast<double>(k) / 100.0;
      knee[k] += knee_truth(m, t, side);
      hip[k] += hip_truth(m, t, side);
    }
    ++n;
  }
  a.cycles = gs.cycles;
  EXPECT_EQ(gs.cycles, n);
  EXPECT_EQ(gs.cycles_total, n);
  if (n == 0) return a;
  a.stride_error_ms = std::abs(gs.stride_s_mean - tr.period) * 1e3;
  a.stride_sd_ms = gs.stride_s_sd * 1e3;
  a.cadence = gs.cadence_steps_per_min;
  double ek = 0.0, eh = 0.0;
  for (std::size_t k = 0; k < kGaitCyclePoints; ++k) {
    ek += std::pow(gs.knee_flexion_mean_deg[k] - knee[k] / static_cast<double>(n), 2);
    eh += std::pow(gs.hip_flexion_mean_deg[k] - hip[k] / static_cast<double>(n), 2);
  }
  a.knee_rms_deg = std::sqrt(ek / kGaitCyclePoints);
  a.hip_rms_deg = std::sqrt(eh / kGaitCyclePoints);
  return a;
}

void print(const char* what, double speed, Side side, const Accuracy& a, int simulated) {
  std::printf("%-11s speed %.1f %-5s: strikes %zu, cycles %zu (simulated %d); full-amplitude strikes: error mean %+.1f "
              "max %.1f ms, stride error %.2f ms; all strikes: max error %.1f ms; analyzer stride error %.2f ms "
              "(sd %.2f ms), cadence %.1f; mean curve RMS knee %.2f deg, hip %.2f deg\n",
              what, speed, side == Side::Left ? "left" : "right", a.strikes, a.cycles, simulated, a.strike_mean_ms,
              a.strike_max_ms, a.steady_stride_error_ms, a.strike_max_all_ms, a.stride_error_ms, a.stride_sd_ms,
              a.cadence, a.knee_rms_deg, a.hip_rms_deg);
}

// The phase formula is what the motion does: the truth hip flexion peaks at the left heel
// strikes of the full-amplitude cycles (and the right one half a period later).
TEST(GaitTruth, HipFlexionPeaksAtTheSimulatedHeelStrikes) {
  for (const double speed : {0.6, 1.0, 1.6}) {
    const auto m = make_builtin_motion("walking", motion_params(speed));
    const Truth tr = truth_of(*m, speed);
    EXPECT_NEAR(tr.t_end - tr.t_walk, 10.0 * tr.period, 1e-9);  // ramp, 8 cycles, ramp
    for (int k = 1; k <= 9; ++k)
      for (const Side s : {Side::Left, Side::Right}) {
        const double t = tr.t_walk + (k + (s == Side::Right ? 0.5 : 0.0)) * tr.period;
        if (t > tr.t_walk + 9.0 * tr.period) continue;
        const double h = hip_truth(*m, t, s);
        EXPECT_GT(h, hip_truth(*m, t - 0.01, s));
        EXPECT_GT(h, hip_truth(*m, t + 0.01, s));
        EXPECT_NEAR(h, 30.0, 0.5);
      }
  }
}

// Truth frames at four walking speeds (strides 2.2 s to 0.55 s): every detected strike is a true
// one, within a fraction of a frame.
TEST(GaitAnalyzer, TruthFramesAtFourSpeeds) {
  for (const double speed : {0.5, 0.8, 1.2, 2.0}) {
    const auto m = make_builtin_motion("walking", motion_params(speed));
    const Truth tr = truth_of(*m, speed);
    const auto frames = truth_frames(*m);
    for (const Side side : {Side::Left, Side::Right}) {
      SCOPED_TRACE(speed);
      const Accuracy a = evaluate(*m, tr, frames, side);
      print("truth", speed, side, a, 8);
      EXPECT_GE(a.cycles, 8u);  // the 8 full cycles, and at most one ramp cycle more
      EXPECT_LE(a.cycles, 9u);
      EXPECT_LT(a.strike_max_ms, 10.0);  // full-amplitude strikes; the ramps': printed
      EXPECT_LT(a.steady_stride_error_ms, 1.0);
      EXPECT_LT(a.strike_max_all_ms, 0.05 * tr.period * 1e3);
      EXPECT_LT(a.stride_error_ms, 0.01 * tr.period * 1e3);  // all kept strides, ramps included
      EXPECT_NEAR(a.cadence, 120.0 / tr.period, 0.01 * 120.0 / tr.period);
      EXPECT_LT(a.knee_rms_deg, 1.5);
      EXPECT_LT(a.hip_rms_deg, 1.0);
    }
  }
}

// Orientation noise of 0.5° per axis per frame (≈ 28°/s in a frame-to-frame angular velocity)
// and 0.5° on the angles.
TEST(GaitAnalyzer, NoisyTruthFrames) {
  for (const double speed : {0.6, 1.0, 1.6}) {
    const auto m = make_builtin_motion("walking", motion_params(speed));
    const Truth tr = truth_of(*m, speed);
    const auto frames = truth_frames(*m, 0.5, 7);
    for (const Side side : {Side::Left, Side::Right}) {
      SCOPED_TRACE(speed);
      const Accuracy a = evaluate(*m, tr, frames, side);
      print("noisy truth", speed, side, a, 8);
      EXPECT_GE(a.cycles, 8u);
      EXPECT_LE(a.cycles, 9u);
      EXPECT_LT(a.strike_max_ms, 0.03 * tr.period * 1e3);
      EXPECT_LT(a.steady_stride_error_ms, 5.0);
      EXPECT_LT(a.stride_error_ms, 0.01 * tr.period * 1e3);
      EXPECT_LT(a.knee_rms_deg, 2.0);
      EXPECT_LT(a.hip_rms_deg, 1.5);
    }
  }
}

// Frames of the whole chain: simulated IMUs with the mpu9250_cal noise profile (Tidy mounts,
// 100 Hz), the offline pipeline (VQF, calibration from the poses, frame solver at 40 Hz).
std::vector<SkeletonFrame> pipeline_frames(const MotionSource& m, std::uint64_t seed) {
  const auto mounts = make_placement(model(), {});
  ImuSimParams ip;
  ip.noise = *noise_profile("mpu9250_cal");
  ip.seed = seed;
  const ImuRecording rec = simulate_imus(model(), m, mounts, ip);
  std::vector<RawStream> raw;
  for (const auto& s : rec.sensors) {
    RawStream x{s.mount.sensor, {}, {}};
    for (std::size_t i = 0; i < s.t_ns.size(); ++i) {
      x.t_ns.push_back(kBase + s.t_ns[i]);
      x.samples.push_back({s.gyro_rad_s[i], s.acc_m_s2[i], s.mag_uT[i]});
    }
    raw.push_back(std::move(x));
  }
  OfflineResult r = run_offline_pipeline(model(), sensor_map(mounts), raw);
  EXPECT_TRUE(r.calibrated);
  return std::move(r.frames);
}

TEST(GaitAnalyzer, PipelineFramesFromNoisyImus) {
  for (const double speed : {0.8, 1.4}) {
    const auto m = make_builtin_motion("walking", motion_params(speed));
    const Truth tr = truth_of(*m, speed);
    const auto frames = pipeline_frames(*m, 3);
    for (const Side side : {Side::Left, Side::Right}) {
      SCOPED_TRACE(speed);
      const Accuracy a = evaluate(*m, tr, frames, side);
      print("imu+fusion", speed, side, a, 8);
      EXPECT_GE(a.cycles, 8u);
      EXPECT_LE(a.cycles, 9u);
      EXPECT_LT(a.strike_max_ms, 10.0);
      EXPECT_LT(a.steady_stride_error_ms, 1.0);
      EXPECT_LT(a.stride_error_ms, 0.01 * tr.period * 1e3);
      EXPECT_LT(a.knee_rms_deg, 3.0);
      EXPECT_LT(a.hip_rms_deg, 3.0);
    }
  }
}

// The Aminian/Salarian event (first minimum after the swing) on the simulated gait is the
// loading response, 0.108 cycle after the true heel strike (the simulation has no impact): the
// detector finds that instant, with the same cycles and stride time.
TEST(GaitAnalyzer, ContactMinimumEventOnTheSimulatedGait) {
  GaitParams p;
  p.event = HeelStrikeEvent::ContactMinimum;
  const double speed = 1.0;
  const auto m = make_builtin_motion("walking", motion_params(speed));
  const Truth tr = truth_of(*m, speed);
  const auto frames = truth_frames(*m);
  for (const Side side : {Side::Left, Side::Right}) {
    const Accuracy a = evaluate(*m, tr, frames, side, p);
    print("contact-min", speed, side, a, 8);
    EXPECT_GE(a.cycles, 8u);
    EXPECT_LE(a.cycles, 9u);
    EXPECT_NEAR(a.strike_mean_ms, 0.108 * tr.period * 1e3, 10.0);
    EXPECT_LT(a.steady_stride_error_ms, 1.0);
  }
}

// Standing, the calibration poses and the paper's upper-limb and full-body protocols (with
// standing leg lifts) are not walking: at most one heel strike per side, no cycle.
TEST(GaitAnalyzer, NonWalkingProtocolsGiveNoCycles) {
  for (const char* name : {"still", "upper_limb", "full_body"})
    for (const double speed : {1.0, 2.0})
      for (const double noise : {0.0, 0.5}) {
        const auto m = make_builtin_motion(name, motion_params(speed));
        GaitAnalyzer g;
        for (const auto& f : truth_frames(*m, noise, 11)) g.add(f);
        const GaitResult r = g.result();
        SCOPED_TRACE(std::string(name) + " speed " + std::to_string(speed) + " noise " + std::to_string(noise));
        EXPECT_LE(r.left.heel_strikes, 1u);
        EXPECT_LE(r.right.heel_strikes, 1u);
        EXPECT_EQ(r.left.cycles, 0u);
        EXPECT_EQ(r.right.cycles, 0u);
        EXPECT_TRUE(std::isnan(r.cadence_steps_per_min));
        EXPECT_TRUE(std::isnan(r.left.knee_flexion_mean_deg[50]));
      }
  for (const char* name : {"upper_limb", "full_body"}) {
    const auto m = make_builtin_motion(name, motion_params(1.0));
    GaitAnalyzer g;
    for (const auto& f : pipeline_frames(*m, 5)) g.add(f);
    const GaitResult r = g.result();
    SCOPED_TRACE(std::string(name) + " imu+fusion");
    std::printf("%s imu+fusion: heel strikes left %zu right %zu\n", name, r.left.heel_strikes, r.right.heel_strikes);
    EXPECT_LE(r.left.heel_strikes, 1u);
    EXPECT_LE(r.right.heel_strikes, 1u);
    EXPECT_EQ(r.left.cycles + r.right.cycles, 0u);
  }
}

// A missed heel strike (the shank sensor frozen for one stride, so that one swing is not seen)
// makes a double stride of 2.2 s, inside the plausible 0.4–2.5 s: the ratio to the recent strides
// rejects it. Without that check (ratio 100) it would enter the mean.
TEST(GaitAnalyzer, MissedHeelStrikeIsNotADoubleStride) {
  const auto m = make_builtin_motion("walking", motion_params(1.0));
  const Truth tr = truth_of(*m, 1.0);
  auto frames = truth_frames(*m);
  const auto base = truth_frames(*m);
  GaitAnalyzer reference;
  for (const auto& f : base) reference.add(f);
  const GaitSide normal = reference.result().left;
  const double from = tr.t_walk + 4.6 * tr.period, to = tr.t_walk + 5.6 * tr.period;
  const Eigen::Matrix3d* frozen = nullptr;
  for (auto& f : frames) {
    const double t = seconds(f.stamp_ns);
    auto& shank = f.segments[index(SegmentId::LeftShank)].world_T_segment;
    if (t < from || t > to) continue;
    if (!frozen) frozen = &shank.rotation();
    else shank = SE3(*frozen, shank.translation());
  }
  for (const double ratio : {1.6, 100.0}) {
    GaitParams p;
    p.max_stride_ratio = ratio;
    GaitAnalyzer g(p);
    for (const auto& f : frames) g.add(f);
    const GaitSide s = g.result().left;
    std::printf("missed strike, ratio %.1f: strikes %zu (normal %zu), cycles %zu (normal %zu), rejected %zu, "
                "stride %.4f s\n", ratio, s.heel_strikes, normal.heel_strikes, s.cycles, normal.cycles,
                s.rejected_cycles, s.stride_s_mean);
    EXPECT_EQ(s.heel_strikes + 1, normal.heel_strikes);
    if (ratio < 2.0) {
      EXPECT_EQ(s.rejected_cycles, 1u);
      EXPECT_EQ(s.cycles + 2, normal.cycles);
      EXPECT_NEAR(s.stride_s_mean, tr.period, 0.005);
    } else {
      EXPECT_EQ(s.rejected_cycles, 0u);
      EXPECT_GT(s.stride_s_mean, tr.period + 0.1);  // the 2.2 s stride is in
    }
  }
}

bool all_finite(const GaitCurve& c) {
  return std::all_of(c.begin(), c.end(), [](double v) { return std::isfinite(v); });
}

// Invalid segments, NaN orientations and angles, a gap, late, repeated and swapped frames: no
// crash, the affected strides are rejected, the others still measure the gait.
TEST(GaitAnalyzer, InvalidAndOutOfOrderFrames) {
  const double speed = 1.0;
  const auto m = make_builtin_motion("walking", motion_params(speed, 12));
  const Truth tr = truth_of(*m, speed);
  const auto clean = truth_frames(*m);
  std::vector<SkeletonFrame> frames;
  std::size_t out_of_order = 0;
  const auto walk0 = static_cast<std::size_t>(std::llround(tr.t_walk / 0.025));
  for (std::size_t k = 0; k < clean.size(); ++k) {
    SkeletonFrame f = clean[k];
    const std::size_t w = k - walk0;  // frame number in the walk (wraps before it: no effect)
    if (w == 150) f.isb.left_knee.flexion_deg = NAN;                     // inside one left stride
    if (w == 200) f.angle_validity[index(JointId::RightHip)] = Validity::Invalid;
    if (w == 250) f.isb.left_hip.gimbal_lock = true;
    if (w == 300) f.segments[index(SegmentId::RightShank)].world_T_segment =
        SE3(Eigen::Matrix3d::Constant(NAN), Eigen::Vector3d::Zero());  // Measured, but NaN
    if (w == 350) f.segments[index(SegmentId::LeftShank)].validity = Validity::Invalid;
    if (w >= 420 && w < 432) continue;                                 // a 0.3 s gap
    frames.push_back(f);
    if (w == 100 || w == 101 || w == 102) {                           // the same frame again
      frames.push_back(f);
      ++out_of_order;
    }
    if (w == 110) {                                                    // a late frame
      frames.push_back(clean[k - 3]);
      ++out_of_order;
    }
  }
  std::swap(frames[walk0 + 280], frames[walk0 + 281]);  // the second of a swapped pair is late
  ++out_of_order;
  GaitAnalyzer g;
  for (const auto& f : frames) g.add(f);
  SkeletonFrame junk;  // default: nothing valid, stamps 0 … (a big jump back: the stream restarts)
  g.add(junk);
  const GaitResult r = g.result();
  EXPECT_EQ(r.frames, frames.size() + 1);
  EXPECT_EQ(r.ignored_frames, out_of_order);
  for (const GaitSide* s : {&r.left, &r.right}) {
    SCOPED_TRACE(s->side == Side::Left ? "left" : "right");
    // Left: the NaN knee and the locked hip; right: the invalid hip (the NaN shank is skipped).
    EXPECT_GE(s->rejected_cycles, s->side == Side::Left ? 2u : 1u);
    EXPECT_GE(s->cycles, 7u);
    EXPECT_LE(s->cycles + s->rejected_cycles, 13u);
    EXPECT_NEAR(s->stride_s_mean, tr.period, 0.01 * tr.period);  // the ramp-down stride is ~4 % short
    EXPECT_LT(s->stride_s_sd, 0.03 * tr.period);
    EXPECT_TRUE(all_finite(s->knee_flexion_mean_deg));
    EXPECT_TRUE(all_finite(s->knee_flexion_sd_deg));
    EXPECT_TRUE(all_finite(s->hip_flexion_mean_deg));
    // The mean curve is still the simulated knee: swing peak ~60° near 72 % of the cycle.
    const auto peak = std::max_element(s->knee_flexion_mean_deg.begin(), s->knee_flexion_mean_deg.end());
    EXPECT_NEAR(*peak, 60.0, 3.0);
    EXPECT_NEAR(static_cast<double>(peak - s->knee_flexion_mean_deg.begin()), 72.0, 3.0);
  }
  // After the restart, the same trial again: the new strides join the kept ones, no stride
  // spans the two streams.
  for (const auto& f : clean) g.add(f);
  const GaitResult r2 = g.result();
  for (const GaitSide* s : {&r2.left, &r2.right}) {
    EXPECT_GE(s->cycles, r.left.cycles + 10);
    EXPECT_NEAR(s->stride_s_mean, tr.period, 0.01 * tr.period);
    EXPECT_LT(s->stride_s_sd, 0.03 * tr.period);
  }
}

// A fast walk, standing, then a walk at less than a third of the speed (peaks 765 → 239 °/s, strides
// 0.69 → 2.2 s): the thresholds follow; only the stride across the pause is rejected.
TEST(GaitAnalyzer, FastThenSlowWalk) {
  const auto fast = make_builtin_motion("walking", motion_params(1.6));
  const auto slow = make_builtin_motion("walking", motion_params(0.5));
  auto frames = truth_frames(*fast);
  const std::int64_t shift = frames.back().stamp_ns - kBase + kFrameNs;
  for (auto f : truth_frames(*slow)) {
    f.stamp_ns += shift;
    frames.push_back(std::move(f));
  }
  GaitAnalyzer g;
  for (const auto& f : frames) g.add(f);
  const GaitResult r = g.result();
  for (const GaitSide* s : {&r.left, &r.right}) {
    SCOPED_TRACE(s->side == Side::Left ? "left" : "right");
    std::printf("fast then slow: cycles %zu, rejected %zu, stride %.3f s\n", s->cycles, s->rejected_cycles,
                s->stride_s_mean);
    EXPECT_GE(s->cycles, 16u);
    EXPECT_LE(s->cycles, 18u);
    EXPECT_EQ(s->rejected_cycles, 1u);
    // Per-trial stride times from the heel strikes: the last ones are the slow walk's (the very last
    // stride of the right side is the ramp-down one, 4 % short).
    EXPECT_NEAR(static_cast<double>(s->recent_heel_strikes_ns[6] - s->recent_heel_strikes_ns[5]) * 1e-9, 2.2, 0.01);
  }
}

// The statistics keep the last max_cycles strides; reset() forgets everything.
TEST(GaitAnalyzer, BoundedCyclesAndReset) {
  GaitParams p;
  p.max_cycles = 5;
  const auto m = make_builtin_motion("walking", motion_params(1.0));
  const auto frames = truth_frames(*m);
  GaitAnalyzer g(p);
  for (const auto& f : frames) g.add(f);
  GaitResult r = g.result();
  EXPECT_EQ(r.left.cycles, 5u);
  EXPECT_GE(r.left.cycles_total, 8u);
  EXPECT_EQ(r.left.recent_count, GaitSide::kRecentStrikes);
  EXPECT_NEAR(r.left.stride_s_mean, 1.1, 0.003);
  EXPECT_NEAR(r.cadence_steps_per_min, 120.0 / 1.1, 1.0);
  g.reset();
  r = g.result();
  EXPECT_EQ(r.frames, 0u);
  EXPECT_EQ(r.left.cycles, 0u);
  EXPECT_EQ(r.left.heel_strikes, 0u);
  EXPECT_EQ(r.right.recent_count, 0u);
  EXPECT_TRUE(std::isnan(r.left.stride_s_mean));
  for (const auto& f : frames) g.add(f);
  EXPECT_EQ(g.result().left.cycles, 5u);
}

// Cost of one GaitAnalyzer::add() (both legs) and RangeOfMotionAccumulator::add() on the 40 Hz
// walking frames, and of result(): printed, not asserted.
TEST(GaitAnalyzer, PerFrameCost) {
  const auto m = make_builtin_motion("walking", motion_params(1.0, 60));
  const auto frames = truth_frames(*m);
  GaitAnalyzer g;
  RangeOfMotionAccumulator rom;
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  for (int rep = 0; rep < 5; ++rep)
    for (const auto& f : frames) g.add(f);
  const auto t1 = Clock::now();
  for (int rep = 0; rep < 5; ++rep)
    for (const auto& f : frames) rom.add(f, true);
  const auto t2 = Clock::now();
  GaitResult r;
  for (int rep = 0; rep < 100; ++rep) r = g.result();
  const auto t3 = Clock::now();
  RangeOfMotion rr;
  for (int rep = 0; rep < 100; ++rep) rr = rom.result();
  const auto t4 = Clock::now();
  const double n = 5.0 * static_cast<double>(frames.size());
  auto ns = [](Clock::duration d) { return std::chrono::duration<double, std::nano>(d).count(); };
  std::printf("GaitAnalyzer: add() %.0f ns per frame, result() %.1f us (%zu cycles per side); "
              "RangeOfMotionAccumulator: add() %.0f ns per frame, result() %.2f us\n",
              ns(t1 - t0) / n, ns(t3 - t2) / 100.0 * 1e-3, r.left.cycles, ns(t2 - t1) / n, ns(t4 - t3) / 100.0 * 1e-3);
  EXPECT_EQ(r.left.cycles, 50u);
  EXPECT_EQ(rr.trial_frames, 5 * frames.size());
}

}  // namespace
}  // namespace twistmocap
