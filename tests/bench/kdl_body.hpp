#pragma once
// The body model as an orocos-kdl tree, for the forward-kinematics benchmark and for the test
// that KDL and our product of exponentials agree. Each joint becomes a fixed segment that
// translates to the joint centre followed by one RotX/RotY/RotZ segment per DoF (scale −1 for a
// negative axis; RotAxis only for an axis off the coordinate axes), the same structure as the
// per-DoF rotation chain. The tree is cut at its branch points (pelvis, torso) into six chains,
// each solved once per frame by ChainFkSolverPos_recursive (all frames along the chain in one
// pass); chains hanging from the torso are then premultiplied by its frame. So no segment is
// computed twice, which is what a TreeFkSolverPos_recursive query per segment would do.

#include <array>
#include <memory>
#include <vector>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/tree.hpp>

#include "twistmocap/core/body/body_model.hpp"
#include "twistmocap/core/kinematics/rotation_chain.hpp"

namespace twistmocap::bench {

class KdlBody {
 public:
  explicit KdlBody(const BodyModel& model);
  KdlBody(const KdlBody&) = delete;
  KdlBody& operator=(const KdlBody&) = delete;

  /// Every segment frame (origin at its proximal joint centre; pelvis: root) for the per-DoF
  /// angles. No allocation: all buffers are sized on construction.
  void forward(const DofAngles& alpha, std::array<KDL::Frame, kSegmentCount>& root_T_segment);
  /// Segment tips (model.segments[s].tip in the segment frame) from the frames of forward().
  void tips(const std::array<KDL::Frame, kSegmentCount>& root_T_segment,
            std::array<KDL::Vector, kSegmentCount>& tip) const;

  const KDL::Tree& tree() const { return tree_; }
  std::size_t chain_count() const { return runs_.size(); }

 private:
  struct Run {
    SegmentId base;
    KDL::Chain chain;  // the solver keeps a reference to it: Runs are heap-held and never move
    std::unique_ptr<KDL::ChainFkSolverPos_recursive> solver;
    KDL::JntArray q;
    std::vector<KDL::Frame> frames;
    std::vector<std::pair<JointId, std::size_t>> q_source;  // (joint, dof) per KDL joint
    std::vector<std::pair<SegmentId, std::size_t>> outputs; // (segment, index into frames)
  };
  KDL::Tree tree_;
  std::vector<std::unique_ptr<Run>> runs_;
  std::array<KDL::Vector, kSegmentCount> tip_{};
};

}  // namespace twistmocap::bench
