#include "twistmocap/nodes/dashboard_analysis.hpp"

#include <cmath>

#include <nlohmann/json.hpp>

#include "twistmocap/bus/eigen.hpp"

namespace twistmocap::nodes {
namespace {
using nlohmann::json;
json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
json curve(const GaitCurve& c) {
  json a = json::array();
  for (double v : c) a.push_back(num(v));
  return a;
}
std::string dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

// The message's validity flags: valid → Measured (as the echo node's CSV reads them).
GaitLegSample leg(const bus::Skeleton& k, SegmentId shank, JointId knee, JointId hip) {
  const bus::JointState& kj = k.joints[index(knee)];
  const bus::JointState& hj = k.joints[index(hip)];
  GaitLegSample x;
  x.world_R_shank = bus::to_eigen(k.segments[index(shank)].world_R_segment).normalized().toRotationMatrix();
  x.shank_measured = k.segments[index(shank)].valid;
  x.knee_flexion_deg = kj.isb_first_deg;
  x.hip_flexion_deg = hj.isb_first_deg;
  x.angles_measured = kj.isb_valid && hj.isb_valid && !kj.isb_gimbal_lock && !hj.isb_gimbal_lock;
  return x;
}
}  // namespace

void SubjectAnalysis::add(const bus::Skeleton& k, bool trial) {
  JointAngleSamples joints;
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const bus::JointState& js = k.joints[j];
    joints[j] = {{js.isb_first_deg, js.isb_second_deg, js.isb_third_deg}, js.isb_gimbal_lock, js.isb_valid};
  }
  rom_.add(joints, trial);
  // The gait analyser sees trial frames only; it treats the gap a calibration leaves as a break.
  if (trial)
    gait_.add(k.frame_stamp_ns, leg(k, SegmentId::LeftShank, JointId::LeftKnee, JointId::LeftHip),
              leg(k, SegmentId::RightShank, JointId::RightKnee, JointId::RightHip));
}

void SubjectAnalysis::reset_rom(std::int64_t now_ns) {
  rom_.reset();
  rom_since_ns_ = now_ns;
}

void SubjectAnalysis::reset_gait() { gait_.reset(); }

std::string rom_json(const SubjectAnalyses& subjects) {
  json list = json::array();
  for (const auto& [id, a] : subjects) {
    const RangeOfMotion r = a->rom();
    json angles = json::array();
    for (const AngleRangeOfMotion& x : r.angles) {
      if (x.frames == 0) continue;
      angles.push_back({{"joint", name(x.joint)}, {"component", x.component}, {"angle", x.angle},
                        {"plane", x.plane == AnglePlane::None ? std::string("none") : std::string(to_string(x.plane))},
                        {"frames", x.frames}, {"min_deg", num(x.min_deg)}, {"max_deg", num(x.max_deg)},
                        {"range_deg", num(x.range_deg)}, {"asymmetry_pct", num(x.asymmetry_pct)}});
    }
    list.push_back({{"subject_id", id}, {"frames", r.frames}, {"trial_frames", r.trial_frames},
                    {"since_ns", std::to_string(a->rom_since_ns())}, {"angles", std::move(angles)}});
  }
  return dump({{"subjects", std::move(list)}});
}

std::string gait_json(const SubjectAnalyses& subjects) {
  json list = json::array();
  for (const auto& [id, a] : subjects) {
    const GaitResult g = a->gait();
    json sides = json::array();
    for (const GaitSide* s : {&g.left, &g.right}) {
      json strikes = json::array();
      for (std::size_t i = 0; i < s->recent_count; ++i) strikes.push_back(std::to_string(s->recent_heel_strikes_ns[i]));
      sides.push_back({{"side", s->side == Side::Left ? "left" : "right"},
                       {"cycles", s->cycles},
                       {"cycles_total", s->cycles_total},
                       {"rejected_cycles", s->rejected_cycles},
                       {"heel_strikes", s->heel_strikes},
                       {"recent_heel_strikes_ns", std::move(strikes)},
                       {"last_heel_strike_ns", s->recent_count ? json(std::to_string(s->recent_heel_strikes_ns[s->recent_count - 1])) : json(nullptr)},
                       {"stride_s_mean", num(s->stride_s_mean)},
                       {"stride_s_sd", num(s->stride_s_sd)},
                       {"cadence_steps_per_min", num(s->cadence_steps_per_min)},
                       {"curves",
                        {{{"angle", "knee_flexion"}, {"mean_deg", curve(s->knee_flexion_mean_deg)}, {"sd_deg", curve(s->knee_flexion_sd_deg)}},
                         {{"angle", "hip_flexion"}, {"mean_deg", curve(s->hip_flexion_mean_deg)}, {"sd_deg", curve(s->hip_flexion_sd_deg)}}}}});
    }
    list.push_back({{"subject_id", id}, {"frames", g.frames}, {"cadence_steps_per_min", num(g.cadence_steps_per_min)},
                    {"sides", std::move(sides)}});
  }
  // No normative band: no reference data set at hand whose licence allows shipping it.
  return dump({{"subjects", std::move(list)}, {"normative", nullptr}});
}

}  // namespace twistmocap::nodes
