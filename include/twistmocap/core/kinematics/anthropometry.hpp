#pragma once
// Building a subject's BodyModel from body height (scaled with published segment-length
// ratios) and any measured lengths, plus the checks every BodyModel must pass.
//
// Ratios (fractions of body height H) from D. A. Winter, "Biomechanics and Motor Control of
// Human Movement", 4th ed., Wiley 2009, Fig. 4.1 (segment lengths after Drillis & Contini 1966):
//   upper arm 0.186H, forearm 0.146H, hand 0.108H, thigh 0.245H, shank 0.246H,
//   foot length 0.152H, ankle height 0.039H, shoulder width 0.259H, hip width 0.191H,
//   shoulder height 0.818H, hip (joint) height 0.530H.
// One ratio Winter's figure lacks, the pelvis (hip-joint-centre midpoint → omphalion, our
// waist joint), is from P. de Leva, "Adjustments to Zatsiorsky–Seluyanov's segment inertia
// parameters", J. Biomech. 29(9):1223–1230, 1996, Table 1 (males: 145.7 mm of 1741 mm stature).
// docs/kinematics.md lists how each model dimension follows from these.

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "twistmocap/core/body/body_model.hpp"
#include "twistmocap/core/body/segment.hpp"

namespace twistmocap {

/// Published ratios, fractions of body height.
namespace winter2009 {
inline constexpr double kUpperArm = 0.186;       ///< shoulder → elbow
inline constexpr double kForearm = 0.146;        ///< elbow → wrist
inline constexpr double kHand = 0.108;           ///< wrist → finger tip
inline constexpr double kThigh = 0.245;          ///< hip → knee
inline constexpr double kShank = 0.246;          ///< knee → ankle
inline constexpr double kFootLength = 0.152;     ///< heel → toe tip
inline constexpr double kAnkleHeight = 0.039;    ///< floor → ankle
inline constexpr double kShoulderWidth = 0.259;  ///< between the shoulder joints
inline constexpr double kHipWidth = 0.191;       ///< between the hip joints
inline constexpr double kShoulderHeight = 0.818; ///< floor → shoulder joints
inline constexpr double kHipHeight = 0.530;      ///< floor → hip joints
}  // namespace winter2009
namespace deleva1996 {
inline constexpr double kLowerTrunk = 145.7 / 1741.0;  ///< hip-joint-centre midpoint → omphalion
}  // namespace deleva1996

/// Our assumption (no table gives it): the ankle joint centre lies above the point a quarter of
/// the foot length in front of the heel, so the toe tip is 0.75 foot lengths ahead of it.
inline constexpr double kAnkleToToeFraction = 0.75;

/// Default ratios of the model's segment lengths (SegmentModel::length_m), derived from the
/// tables above (docs/kinematics.md shows the arithmetic).
std::array<double, kSegmentCount> default_length_ratios();

/// Measured dimensions of a subject [m]; each one given replaces its scaled value.
struct SegmentLengths {
  /// SegmentModel::length_m per segment: proximal joint centre → distal end. Pelvis: root →
  /// waist joint; torso: waist → neck; head: neck → vertex; hand: wrist → finger tip;
  /// foot: ankle → toe tip (direction kept from the scaled model).
  std::array<std::optional<double>, kSegmentCount> length_m{};
  std::optional<double> shoulder_width_m;  ///< between the shoulder joint centres
  std::optional<double> hip_width_m;       ///< between the hip joint centres
};

/// A complete, validated BodyModel in the reference N-pose (standing, arms at the sides,
/// palms forward): root at the midpoint of the hip joint centres, x forward, y left, z up;
/// DoF of paper §II with the axes of default_dofs(); order from compute_order.
/// Throws std::invalid_argument when height or a measured value is not finite and > 0.
BodyModel make_body_model(double height_m, const SegmentLengths& measured = {}, std::string subject = {});

/// The DoF of paper §II for a joint, in chain order, with unit axes in the root frame chosen so
/// that a positive angle is the motion the name says (ISB: flexion positive; right side
/// adduction / internal rotation / pronation / ulnar deviation positive, left side mirrored).
/// Waist and neck 3, shoulder 3, elbow 2, wrist 2, hip 3, knee 1, ankle 1 (table in docs).
std::vector<Dof> default_dofs(JointId j);

/// Greatest number of DoF a joint may have (a 3-DoF ball joint).
inline constexpr std::size_t kMaxJointDofs = 3;

/// Topological order of the joints for the given parent segment of each joint (joint j moves
/// segment j+1): every joint comes after the joint that moves its parent. Ties go to the lower
/// joint index, so the standard tree gives 0, 1, …, 13. Returns the reason when a parent is not
/// a known segment, a joint is its own parent, or the parents form a cycle (order is then unspecified).
std::optional<std::string> compute_order(const std::array<SegmentId, kJointCount>& parents,
                                         std::array<JointId, kJointCount>& order);

/// Why a BodyModel is unusable, or nullopt when it is fine: a non-finite number; height,
/// a segment length or |tip| not > 0; |tip| ≠ length_m; a joint with no or more than
/// kMaxJointDofs DoF; a DoF axis that is not unit; a parent that is unknown, the joint's own
/// child, or part of a cycle (tree not rooted at the pelvis); `order` not a permutation or
/// listing a joint before the joint that moves its parent.
std::optional<std::string> validate(const BodyModel& model);

}  // namespace twistmocap
