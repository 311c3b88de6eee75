// BVH export (io/bvh_writer.hpp) read back by our BVH reader (io/bvh.hpp, written before the
// writer and untouched by it): the joint angles come back to 1e-6°, the joint centres to 1e-9 m,
// and the rest pose is the body model's N-pose.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "twistmocap/core/angles/joint_angles.hpp"
#include "twistmocap/io/bvh.hpp"
#include "twistmocap/io/bvh_writer.hpp"
#include "unit/io/rajagopal_motion.hpp"

namespace twistmocap::io {
namespace {

double wrap_deg(double d) { return d - 360.0 * std::floor((d + 180.0) / 360.0); }

// Random poses away from the Z-X-Y singularities, the neck and the wrists' axial rotation included
// (the Rajagopal motion has neither).
std::vector<SkeletonFrame> random_frames(const BodyModel& model, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<SkeletonFrame> frames;
  for (int k = 0; k < n; ++k) {
    BodyState st = BodyState::reference();
    for (auto& q : st.parent_R_child)
      q = Eigen::Quaterniond(Eigen::AngleAxisd(1.2 * std::abs(u(rng)), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()));
    st.world_T_root = SE3(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI * u(rng), Eigen::Vector3d(0.1 * u(rng), 0.1 * u(rng), 1).normalized()))
                              .toRotationMatrix(),
                          Eigen::Vector3d(u(rng), u(rng), 0.9 + 0.1 * u(rng)));
    frames.push_back(truth_frame(model, st, 10'000'000LL * k));
  }
  return frames;
}

void expect_round_trip(const BodyModel& model, const std::vector<SkeletonFrame>& frames, const BvhExportParams& p) {
  const BvhClip clip = parse_bvh(format_bvh(model, frames, p), "export.bvh");
  ASSERT_EQ(clip.frame_count, frames.size());
  EXPECT_EQ(clip.joint_count(), kSegmentCount);
  const BvhMapping mapping = twistmocap_bvh_mapping(p);
  check_mapping(clip, mapping);
  double worst_deg = 0.0;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const BodyState st = bvh_body_state(clip, mapping, k);
    const IsbAngles back = isb_angles(st.parent_R_child);
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const auto jid = static_cast<JointId>(j);
      const IsbJointView a = isb_joint(frames[k].isb, jid), b = isb_joint(back, jid);
      for (std::size_t c = 0; c < 3; ++c) {
        const double d = std::abs(wrap_deg(a.deg[c] - b.deg[c]));
        worst_deg = std::max(worst_deg, d);
        ASSERT_LE(d, 1e-6) << name(jid) << " " << a.names[c] << " frame " << k;
      }
      // The twist-angle check is independent of any Euler sequence.
      EXPECT_LT(frames[k].parent_R_child[j].angularDistance(st.parent_R_child[j]), 1e-10);
    }
    EXPECT_LT((st.world_T_root.translation() - frames[k].segments[0].world_T_segment.translation()).norm(), 1e-12);
    EXPECT_LT((st.world_T_root.rotation() - frames[k].segments[0].world_T_segment.rotation()).norm(), 1e-12);
    // The hierarchy's offsets: the reader's joint positions are our joint centres.
    const BvhPose pose = clip.pose(k);
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const auto seg = std::string(name(child(static_cast<JointId>(j))));
      const Eigen::Vector3d p_world = mapping.world_R_bvh * pose.position[*clip.find(seg)] * mapping.length_scale_m;
      EXPECT_LT((p_world - frames[k].joint_position[j]).norm(), 1e-9) << seg;
    }
  }
  ::testing::Test::RecordProperty("worst_deg", std::to_string(worst_deg));
}

TEST(BvhWriter, ReadBackReproducesTheJointAnglesInMetres) {
  const BodyModel model = make_body_model(1.75);
  expect_round_trip(model, random_frames(model, 60, 3), {});
}

TEST(BvhWriter, ReadBackReproducesTheJointAnglesInCentimetres) {
  const BodyModel model = make_body_model(1.62);
  expect_round_trip(model, test::known_frames(model, 80), {.units_per_metre = 100.0});
}

TEST(BvhWriter, GimbalLockOfTheChannelOrderStillReproducesTheRotation) {
  // ±90° about the vertical (BVH Y), the singularity of Z-Y-X, at several joints.
  const BodyModel model = make_body_model(1.75);
  BodyState st = BodyState::reference();
  st.parent_R_child[index(JointId::RightHip)] = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  st.parent_R_child[index(JointId::Neck)] = Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitZ())) *
                                            Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()));
  expect_round_trip(model, {truth_frame(model, st, 0), truth_frame(model, BodyState::reference(), 25'000'000)}, {});
}

TEST(BvhWriter, RestPoseIsTheNPoseWithYUp) {
  const BodyModel model = make_body_model(1.75);
  const auto frames = random_frames(model, 2, 9);
  const BvhClip clip = parse_bvh(format_bvh(model, frames), "export.bvh");
  EXPECT_NEAR(clip.frame_time_s, 0.01, 1e-15);
  const BvhPose rest = clip.rest_pose();
  // Head tip above the pelvis: +Y is up; the left hip at +X (left), the toes towards +Z (forward).
  const auto at = [&](std::string_view n) { return rest.position[*clip.find(n)]; };
  const Eigen::Vector3d head_tip = at("head_End");
  EXPECT_NEAR(head_tip.y(), model.joint(JointId::Neck).centre.z() + model.segment(SegmentId::Head).tip.z(), 1e-12);
  EXPECT_GT(at("left_thigh").x(), 0.0);
  EXPECT_GT(at("left_foot_End").z(), at("left_foot").z());
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const Eigen::Vector3d r = model.joint(static_cast<JointId>(j)).centre;
    const Eigen::Vector3d p = at(name(child(static_cast<JointId>(j))));
    EXPECT_LT((p - Eigen::Vector3d(r.y(), r.z(), r.x())).norm(), 1e-12) << name(static_cast<JointId>(j));
  }
  // Channels: 6 on the root, 3 rotations elsewhere, no End Site channels.
  EXPECT_EQ(clip.channel_count, 6u + 3u * (kSegmentCount - 1));
}

}  // namespace
}  // namespace twistmocap::io
