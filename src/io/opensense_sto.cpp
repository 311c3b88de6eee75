// OpenSense .sto orientation-table writer (opensense_sto.hpp).
#include "twistmocap/io/opensense_sto.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "twistmocap/io/csv.hpp"
#include "twistmocap/io/opensim_coordinates.hpp"

namespace twistmocap::io {

std::optional<std::string_view> rajagopal_body(SegmentId s) {
  switch (s) {
    case SegmentId::Pelvis: return "pelvis";
    case SegmentId::Torso: return "torso";
    case SegmentId::Head: return std::nullopt;
    case SegmentId::LeftUpperArm: return "humerus_l";
    case SegmentId::LeftForearm: return "radius_l";
    case SegmentId::LeftHand: return "hand_l";
    case SegmentId::RightUpperArm: return "humerus_r";
    case SegmentId::RightForearm: return "radius_r";
    case SegmentId::RightHand: return "hand_r";
    case SegmentId::LeftThigh: return "femur_l";
    case SegmentId::LeftShank: return "tibia_l";
    case SegmentId::LeftFoot: return "calcn_l";
    case SegmentId::RightThigh: return "femur_r";
    case SegmentId::RightShank: return "tibia_r";
    case SegmentId::RightFoot: return "calcn_r";
  }
  return std::nullopt;
}

std::string format_opensense_sto(std::span<const SkeletonFrame> frames) {
  std::array<bool, kSegmentCount> used{};
  for (const auto& f : frames)
    for (std::size_t s = 0; s < kSegmentCount; ++s)
      used[s] = used[s] || (f.segments[s].validity == Validity::Measured && rajagopal_body(static_cast<SegmentId>(s)));
  std::vector<std::int64_t> dt;
  for (std::size_t i = 1; i < frames.size(); ++i) dt.push_back(frames[i].stamp_ns - frames[i - 1].stamp_ns);
  double rate_hz = 0.0;
  if (!dt.empty()) {
    std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
    const std::int64_t median = dt[dt.size() / 2];
    if (median > 0) rate_hz = 1e9 / static_cast<double>(median);
  }
  char rate[64];
  std::snprintf(rate, sizeof rate, "DataRate=%f\n", rate_hz);
  std::string out = rate;
  out += "DataType=Quaternion\nversion=3\nOpenSimVersion=4.1\nendheader\ntime";
  for (std::size_t s = 0; s < kSegmentCount; ++s)
    if (used[s]) (out += '\t').append(*rajagopal_body(static_cast<SegmentId>(s))).append("_imu");
  out += '\n';
  const Eigen::Matrix3d G = opensim_R_world();
  for (const auto& f : frames) {
    append_number(out, static_cast<double>(f.stamp_ns) * 1e-9);  // seconds, as in the .mot
    for (std::size_t s = 0; s < kSegmentCount; ++s) {
      if (!used[s]) continue;
      out += '\t';
      const SegmentState& seg = f.segments[s];
      if (seg.validity != Validity::Measured) {
        out += "nan,nan,nan,nan";
        continue;
      }
      Eigen::Quaterniond q(Eigen::Matrix3d(G * seg.world_T_segment.rotation() * G.transpose()));
      q.normalize();
      if (q.w() < 0) q.coeffs() = -q.coeffs();  // one of the two signs, for readable files
      append_number(out, q.w());
      for (double v : {q.x(), q.y(), q.z()}) (out += ',', append_number(out, v));
    }
    out += '\n';
  }
  return out;
}

}  // namespace twistmocap::io
