// Our skeleton in Rajagopal 2015 coordinates (opensim_coordinates.hpp; table: docs/file-formats.md).
#include "twistmocap/io/opensim_coordinates.hpp"

#include "twistmocap/core/angles/cardan.hpp"
#include "twistmocap/core/angles/isb.hpp"
#include "twistmocap/core/lie/units.hpp"

namespace twistmocap::io {

Eigen::Matrix3d opensim_R_world() {
  // OpenSim's axes are ISB's: columns of ours_R_isb are X, Y, Z in ours; its transpose maps back.
  return ours_R_isb().transpose();
}

namespace {

using J = JointId;
constexpr CoordinateUnit D = CoordinateUnit::Degrees;
constexpr CoordinateUnit M = CoordinateUnit::Metres;

constexpr std::array<RajagopalCoordinate, kRajagopalCoordinateCount> kCoordinates = {{
    {"pelvis_tilt", D, J::Waist, true},
    {"pelvis_list", D, J::Waist, true},
    {"pelvis_rotation", D, J::Waist, true},
    {"pelvis_tx", M, J::Waist, true},
    {"pelvis_ty", M, J::Waist, true},
    {"pelvis_tz", M, J::Waist, true},
    {"hip_flexion_r", D, J::RightHip, false},
    {"hip_adduction_r", D, J::RightHip, false},
    {"hip_rotation_r", D, J::RightHip, false},
    {"knee_angle_r", D, J::RightKnee, false},
    {"ankle_angle_r", D, J::RightAnkle, false},
    {"subtalar_angle_r", D, J::RightAnkle, false},
    {"hip_flexion_l", D, J::LeftHip, false},
    {"hip_adduction_l", D, J::LeftHip, false},
    {"hip_rotation_l", D, J::LeftHip, false},
    {"knee_angle_l", D, J::LeftKnee, false},
    {"ankle_angle_l", D, J::LeftAnkle, false},
    {"subtalar_angle_l", D, J::LeftAnkle, false},
    {"lumbar_extension", D, J::Waist, false},
    {"lumbar_bending", D, J::Waist, false},
    {"lumbar_rotation", D, J::Waist, false},
    {"arm_flex_r", D, J::RightShoulder, false},
    {"arm_add_r", D, J::RightShoulder, false},
    {"arm_rot_r", D, J::RightShoulder, false},
    {"elbow_flex_r", D, J::RightElbow, false},
    {"pro_sup_r", D, J::RightElbow, false},
    {"wrist_flex_r", D, J::RightWrist, false},
    {"wrist_dev_r", D, J::RightWrist, false},
    {"arm_flex_l", D, J::LeftShoulder, false},
    {"arm_add_l", D, J::LeftShoulder, false},
    {"arm_rot_l", D, J::LeftShoulder, false},
    {"elbow_flex_l", D, J::LeftElbow, false},
    {"pro_sup_l", D, J::LeftElbow, false},
    {"wrist_flex_l", D, J::LeftWrist, false},
    {"wrist_dev_l", D, J::LeftWrist, false},
}};

// The model's intrinsic Z-X-Y angles [deg] of a rotation already in OpenSim axes (left side
// mirrored, which is what negating the left X and Y axes does).
std::array<double, 3> zxy_deg(const Eigen::Matrix3d& R_opensim) {
  const CardanAngles g = decompose(CardanSequence::ZXY, R_opensim);
  return {g.first * kDegPerRad, g.second * kDegPerRad, g.third * kDegPerRad};
}

}  // namespace

const std::array<RajagopalCoordinate, kRajagopalCoordinateCount>& rajagopal_coordinates() { return kCoordinates; }

RajagopalPose rajagopal_pose(const SkeletonFrame& f, const RajagopalParams& params) {
  RajagopalPose p;
  std::size_t k = 0;
  const auto put = [&p, &k](double v, Validity valid) {
    p.value[k] = v;
    p.validity[k] = valid;
    ++k;
  };
  const Eigen::Matrix3d G = opensim_R_world();
  const SegmentState& pelvis = f.segments[index(SegmentId::Pelvis)];
  const Eigen::Matrix3d world_R_pelvis = pelvis.world_T_segment.rotation();
  // ground_pelvis: Z tilt, X list, Y rotation of the pelvis in ground.
  for (double a : zxy_deg(G * world_R_pelvis * G.transpose())) put(a, pelvis.validity);
  const Eigen::Vector3d origin = G * (pelvis.world_T_segment.translation() +
                                      world_R_pelvis * G.transpose() * params.mid_hip_to_pelvis_origin_m);
  const Validity at = worst(pelvis.position_validity, pelvis.validity);
  for (int i = 0; i < 3; ++i) put(origin[i], at);

  const auto valid = [&f](JointId j) { return f.angle_validity[index(j)]; };
  // Hip, knee, ankle: the model's sequences are ISB's (hip Z-X-Y = Wu 2002; knee_angle positive in
  // flexion; ankle_angle ≈ dorsiflexion and subtalar_angle ≈ inversion about the model's oblique
  // talocrural and subtalar axes, which we approximate by ISB's).
  const auto leg = [&](const HipAngles& h, const KneeAngles& kn, const AnkleAngles& an, JointId hip, JointId knee,
                       JointId ankle) {
    put(h.flexion_deg, valid(hip));
    put(h.adduction_deg, valid(hip));
    put(h.internal_rotation_deg, valid(hip));
    put(kn.flexion_deg, valid(knee));
    put(an.dorsiflexion_deg, valid(ankle));
    put(an.inversion_deg, valid(ankle));
  };
  leg(f.isb.right_hip, f.isb.right_knee, f.isb.right_ankle, J::RightHip, J::RightKnee, J::RightAnkle);
  leg(f.isb.left_hip, f.isb.left_knee, f.isb.left_ankle, J::LeftHip, J::LeftKnee, J::LeftAnkle);
  // back: Z extension (ISB's flexion is −Z), X bending to the right, Y rotation to the left.
  put(-f.isb.waist.flexion_deg, valid(J::Waist));
  put(f.isb.waist.lateral_bending_deg, valid(J::Waist));
  put(f.isb.waist.axial_rotation_deg, valid(J::Waist));
  // acromial: Z-X-Y of torso → humerus (not ISB's Y-X-Y), so decomposed here.
  const auto arm = [&](JointId shoulder, JointId elbow, JointId wrist, Side s, const ElbowAngles& e,
                       const WristAngles& w) {
    const Eigen::Matrix3d R = isb_relative_rotation(f.parent_R_child[index(shoulder)].normalized().toRotationMatrix(), s);
    for (double a : zxy_deg(R)) put(a, valid(shoulder));
    put(e.flexion_deg, valid(elbow));
    put(e.pronation_deg, valid(elbow));
    put(w.flexion_deg, valid(wrist));
    put(w.ulnar_deviation_deg, valid(wrist));
  };
  arm(J::RightShoulder, J::RightElbow, J::RightWrist, Side::Right, f.isb.right_elbow, f.isb.right_wrist);
  arm(J::LeftShoulder, J::LeftElbow, J::LeftWrist, Side::Left, f.isb.left_elbow, f.isb.left_wrist);
  return p;
}

}  // namespace twistmocap::io
