#include "twistmocap/nodes/skeleton_messages.hpp"

#include "twistmocap/bus/eigen.hpp"
#include "twistmocap/core/angles/inter_segment_angles.hpp"
#include "twistmocap/nodes/echo_node.hpp"  // to_string(bus::FusionState)

namespace twistmocap::nodes {

io::SkeletonCsvRow skeleton_row(const bus::Skeleton& k, std::int64_t receive_ns) {
  const auto validity = [](bool valid) { return valid ? Validity::Measured : Validity::Invalid; };
  io::SkeletonCsvRow r;
  r.t_ns = k.frame_stamp_ns;
  r.calibration_phase = !k.calibrated;
  r.stream = {k.subject_id, k.source_id, k.frame_sequence, k.first_sample_publish_stamp_ns,
              k.fusion_publish_stamp_ns, receive_ns, to_string(k.fusion_state)};
  for (std::size_t s = 0; s < kSegmentCount; ++s) {
    const bus::SegmentPose& p = k.segments[s];
    r.segments[s] = {bus::to_eigen(p.world_R_segment), bus::to_eigen(p.world_p_segment), validity(p.valid), p.stale};
  }
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const bus::JointState& js = k.joints[j];
    r.joint_position[j] = bus::to_eigen(js.world_p_joint);
    r.joints[j] = {{js.isb_first_deg, js.isb_second_deg, js.isb_third_deg}, js.isb_gimbal_lock,
                   validity(js.isb_valid), js.twist_angle_deg};
  }
  for (std::size_t i = 0; i < kInterSegmentJoints.size(); ++i)
    r.inter_segment_deg[i] = k.joints[index(kInterSegmentJoints[i])].inter_segment_deg;
  return r;
}

}  // namespace twistmocap::nodes
