#pragma once
// Ground truth for the export tests: a motion defined by known Rajagopal 2015 coordinate values,
// turned into our joint rotations with the model's own joint definitions as Rajagopal2015.osim
// states them (CustomJoints with intrinsic rotation axes in OpenSim axes X anterior, Y up,
// Z right; the left side's X and Y axes negated; knee_angle positive in flexion, the shank turning
// backwards about the femur's −Z; elbow_flex then pro_sup; ankle_angle then subtalar_angle) —
// written here independently of io/opensim_coordinates.cpp, which uses our ISB angles instead.
// Then core/sim (SampledMotion through the frames) and truth_frame give the skeleton frames.

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "twistmocap/core/body/body_model.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/pipeline/offline_pipeline.hpp"
#include "twistmocap/core/sim/motion.hpp"

namespace twistmocap::test {

/// OpenSim ground axes from ours, written out: X = x (forward), Y = z (up), Z = −y (right).
inline Eigen::Matrix3d osim_R_ours() {
  Eigen::Matrix3d G;
  G << 1, 0, 0,  //
      0, 0, 1,   //
      0, -1, 0;
  return G;
}

inline Eigen::Matrix3d rot(const Eigen::Vector3d& axis, double deg) {
  return Eigen::AngleAxisd(deg * M_PI / 180.0, axis.normalized()).toRotationMatrix();
}

using Coordinates = std::map<std::string, double>;  // name → value (deg; pelvis_t* in m)

/// Known coordinate values at frame k of n: a different sinusoid for each, inside anatomical ranges
/// and away from the Z-X-Y singularities (middle angles well inside ±90°).
inline Coordinates known_coordinates(int k, int n) {
  const double u = 2.0 * M_PI * k / n;
  Coordinates c;
  int i = 0;
  const auto s = [&](const char* name, double mid, double amp) {
    c[name] = mid + amp * std::sin(u * (1 + i % 3) + 0.7 * i);
    ++i;
  };
  s("pelvis_tilt", -5, 10); s("pelvis_list", 2, 8); s("pelvis_rotation", 20, 40);
  s("pelvis_tx", 0.3, 0.5); s("pelvis_ty", 0.95, 0.05); s("pelvis_tz", -0.1, 0.2);
  s("hip_flexion_r", 20, 40); s("hip_adduction_r", -5, 15); s("hip_rotation_r", 5, 20);
  s("knee_angle_r", 50, 45); s("ankle_angle_r", 0, 20); s("subtalar_angle_r", 0, 15);
  s("hip_flexion_l", 10, 35); s("hip_adduction_l", 3, 12); s("hip_rotation_l", -5, 25);
  s("knee_angle_l", 40, 35); s("ankle_angle_l", -5, 18); s("subtalar_angle_l", 2, 12);
  s("lumbar_extension", -10, 20); s("lumbar_bending", 0, 15); s("lumbar_rotation", 5, 20);
  s("arm_flex_r", 30, 60); s("arm_add_r", -30, 40); s("arm_rot_r", 10, 40);
  s("elbow_flex_r", 70, 60); s("pro_sup_r", 20, 60); s("wrist_flex_r", 0, 40); s("wrist_dev_r", 5, 20);
  s("arm_flex_l", 20, 50); s("arm_add_l", -25, 35); s("arm_rot_l", -10, 45);
  s("elbow_flex_l", 60, 55); s("pro_sup_l", -10, 50); s("wrist_flex_l", 10, 35); s("wrist_dev_l", 0, 18);
  return c;
}

/// ground_R_body of every model body (OpenSim axes) for the coordinates, by the model's chain.
struct ModelPose {
  std::map<std::string, Eigen::Matrix3d> ground_R;  ///< by body name (pelvis, femur_r, …)
  std::map<std::string, Eigen::Matrix3d> joint_R;   ///< parent_R_child by our joint name, OpenSim axes
  Eigen::Vector3d pelvis_origin;                    ///< ground, m
};

inline ModelPose model_pose(const Coordinates& c) {
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  ModelPose m;
  const Eigen::Matrix3d pelvis = rot(Z, c.at("pelvis_tilt")) * rot(X, c.at("pelvis_list")) * rot(Y, c.at("pelvis_rotation"));
  m.pelvis_origin = {c.at("pelvis_tx"), c.at("pelvis_ty"), c.at("pelvis_tz")};
  m.ground_R["pelvis"] = pelvis;
  m.joint_R["waist"] = rot(Z, c.at("lumbar_extension")) * rot(X, c.at("lumbar_bending")) * rot(Y, c.at("lumbar_rotation"));
  m.ground_R["torso"] = pelvis * m.joint_R["waist"];
  m.joint_R["neck"] = Eigen::Matrix3d::Identity();
  for (const char* sd : {"r", "l"}) {
    const std::string s = sd;
    const double m1 = s == "r" ? 1.0 : -1.0;  // the left side's X and Y axes are negated
    const std::string side = s == "r" ? "right_" : "left_";
    const auto q = [&](const char* name) { return c.at(std::string(name) + "_" + s); };
    m.joint_R[side + "hip"] = rot(Z, q("hip_flexion")) * rot(m1 * X, q("hip_adduction")) * rot(m1 * Y, q("hip_rotation"));
    m.joint_R[side + "knee"] = rot(-Z, q("knee_angle"));
    m.joint_R[side + "ankle"] = rot(Z, q("ankle_angle")) * rot(m1 * X, q("subtalar_angle"));
    m.joint_R[side + "shoulder"] = rot(Z, q("arm_flex")) * rot(m1 * X, q("arm_add")) * rot(m1 * Y, q("arm_rot"));
    m.joint_R[side + "elbow"] = rot(Z, q("elbow_flex")) * rot(m1 * Y, q("pro_sup"));
    m.joint_R[side + "wrist"] = rot(Z, q("wrist_flex")) * rot(m1 * X, q("wrist_dev"));
    m.ground_R["femur_" + s] = pelvis * m.joint_R[side + "hip"];
    m.ground_R["tibia_" + s] = m.ground_R["femur_" + s] * m.joint_R[side + "knee"];
    m.ground_R["calcn_" + s] = m.ground_R["tibia_" + s] * m.joint_R[side + "ankle"];
    m.ground_R["humerus_" + s] = m.ground_R["torso"] * m.joint_R[side + "shoulder"];
    m.ground_R["radius_" + s] = m.ground_R["humerus_" + s] * m.joint_R[side + "elbow"];
    m.ground_R["hand_" + s] = m.ground_R["radius_" + s] * m.joint_R[side + "wrist"];
  }
  return m;
}

/// Our body state for the coordinates (the model's pelvis origin 5.63 cm forward and 7.85 cm up
/// from mid-hip in the pelvis frame, as the hip joint locations of Rajagopal2015.osim put it).
inline BodyState body_state(const Coordinates& c) {
  const ModelPose m = model_pose(c);
  const Eigen::Matrix3d G = osim_R_ours();
  BodyState st = BodyState::reference();
  const Eigen::Matrix3d pelvis = m.ground_R.at("pelvis");
  const Eigen::Vector3d mid_hip = m.pelvis_origin - pelvis * Eigen::Vector3d(0.0563, 0.0785, 0.0);
  st.world_T_root = SE3(G.transpose() * pelvis * G, G.transpose() * mid_hip);
  for (std::size_t j = 0; j < kJointCount; ++j)
    st.parent_R_child[j] = Eigen::Quaterniond(G.transpose() * m.joint_R.at(std::string(kJointNames[j])) * G);
  return st;
}

/// n frames at 40 Hz of the known motion, through core/sim and truth_frame.
inline std::vector<SkeletonFrame> known_frames(const BodyModel& model, int n) {
  std::vector<BodyState> states;
  for (int k = 0; k < n; ++k) states.push_back(body_state(known_coordinates(k, n)));
  const SampledMotion motion(0.025, states);
  std::vector<SkeletonFrame> frames;
  for (int k = 0; k < n; ++k) frames.push_back(truth_frame(model, motion.state(0.025 * k), 25'000'000LL * (k + 1)));
  return frames;
}

}  // namespace twistmocap::test
