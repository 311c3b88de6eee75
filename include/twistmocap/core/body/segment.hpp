#pragma once
// The 15 body segments and 14 joints of the paper's articulated model (§II), and the tree
// that connects them. Joint j always moves segment j+1 relative to its parent: the joint
// and its child share an index offset, so tables indexed by either stay in step.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace twistmocap {

enum class SegmentId : std::uint8_t {
  Pelvis = 0,  ///< root (the paper's waist / root frame)
  Torso,
  Head,
  LeftUpperArm,
  LeftForearm,
  LeftHand,
  RightUpperArm,
  RightForearm,
  RightHand,
  LeftThigh,
  LeftShank,
  LeftFoot,
  RightThigh,
  RightShank,
  RightFoot,
};
inline constexpr std::size_t kSegmentCount = 15;

enum class JointId : std::uint8_t {
  Waist = 0,  ///< pelvis → torso
  Neck,       ///< torso → head
  LeftShoulder,
  LeftElbow,
  LeftWrist,
  RightShoulder,
  RightElbow,
  RightWrist,
  LeftHip,
  LeftKnee,
  LeftAnkle,
  RightHip,
  RightKnee,
  RightAnkle,
};
inline constexpr std::size_t kJointCount = 14;

constexpr std::size_t index(SegmentId s) { return static_cast<std::size_t>(s); }
constexpr std::size_t index(JointId j) { return static_cast<std::size_t>(j); }

/// The segment a joint moves.
constexpr SegmentId child(JointId j) { return static_cast<SegmentId>(index(j) + 1); }
/// The joint that moves a segment; none for the root.
constexpr std::optional<JointId> proximal_joint(SegmentId s) {
  if (s == SegmentId::Pelvis) return std::nullopt;
  return static_cast<JointId>(index(s) - 1);
}

/// Parent segment of each joint (the tree of paper Fig. 1/2). Listed so that every parent
/// comes before its children: one pass in joint order is a valid forward-kinematics sweep.
inline constexpr std::array<SegmentId, kJointCount> kJointParent = {
    SegmentId::Pelvis,        // Waist
    SegmentId::Torso,         // Neck
    SegmentId::Torso,         // LeftShoulder
    SegmentId::LeftUpperArm,  // LeftElbow
    SegmentId::LeftForearm,   // LeftWrist
    SegmentId::Torso,         // RightShoulder
    SegmentId::RightUpperArm, // RightElbow
    SegmentId::RightForearm,  // RightWrist
    SegmentId::Pelvis,        // LeftHip
    SegmentId::LeftThigh,     // LeftKnee
    SegmentId::LeftShank,     // LeftAnkle
    SegmentId::Pelvis,        // RightHip
    SegmentId::RightThigh,    // RightKnee
    SegmentId::RightShank,    // RightAnkle
};
constexpr SegmentId parent(JointId j) { return kJointParent[index(j)]; }

/// Names as they appear in config files, CSV headers and on the wire (snake_case).
inline constexpr std::array<std::string_view, kSegmentCount> kSegmentNames = {
    "pelvis",      "torso",      "head",       "left_upper_arm", "left_forearm",
    "left_hand",   "right_upper_arm", "right_forearm", "right_hand", "left_thigh",
    "left_shank",  "left_foot",  "right_thigh", "right_shank",   "right_foot"};
inline constexpr std::array<std::string_view, kJointCount> kJointNames = {
    "waist",     "neck",       "left_shoulder", "left_elbow",  "left_wrist",
    "right_shoulder", "right_elbow", "right_wrist", "left_hip", "left_knee",
    "left_ankle", "right_hip", "right_knee",   "right_ankle"};

constexpr std::string_view name(SegmentId s) { return kSegmentNames[index(s)]; }
constexpr std::string_view name(JointId j) { return kJointNames[index(j)]; }

std::optional<SegmentId> segment_from_name(std::string_view n);
std::optional<JointId> joint_from_name(std::string_view n);

/// Left or right side of the body; the midline segments (pelvis, torso, head) have none.
enum class Side : std::uint8_t { None, Left, Right };
constexpr Side side(SegmentId s) {
  switch (s) {
    case SegmentId::LeftUpperArm: case SegmentId::LeftForearm: case SegmentId::LeftHand:
    case SegmentId::LeftThigh: case SegmentId::LeftShank: case SegmentId::LeftFoot:
      return Side::Left;
    case SegmentId::RightUpperArm: case SegmentId::RightForearm: case SegmentId::RightHand:
    case SegmentId::RightThigh: case SegmentId::RightShank: case SegmentId::RightFoot:
      return Side::Right;
    default:
      return Side::None;
  }
}

}  // namespace twistmocap
