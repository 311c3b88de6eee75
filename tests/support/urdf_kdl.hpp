#pragma once
// A URDF as robot_state_publisher sees it, with independent code: Debian's liburdfdom (the
// parser robot_state_publisher uses) when built with it, and an orocos-kdl tree built from the
// parsed joints as kdl_parser does (kdl_parser itself is not packaged here). For tests that
// check our URDF + joint positions against our own kinematics (tests/unit/io/test_urdf.cpp,
// tests/nodes/ros2_bridge_test.cpp).

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>
#include <vector>

#include <kdl/frames.hpp>
#include <kdl/tree.hpp>
#ifdef TWISTMOCAP_HAVE_URDFDOM
#include <urdf_parser/urdf_parser.h>
#endif

namespace twistmocap::test {

struct ParsedJoint {
  std::string name, type, parent, child;
  KDL::Frame origin;
  KDL::Vector axis;
};

struct ParsedUrdf {
  std::string robot, root;
  std::vector<std::string> links;
  std::vector<ParsedJoint> joints;
};

#ifdef TWISTMOCAP_HAVE_URDFDOM
inline ParsedUrdf parse_urdfdom(const std::string& xml) {
  ParsedUrdf u;
  const urdf::ModelInterfaceSharedPtr m = urdf::parseURDF(xml);
  if (!m) {
    ADD_FAILURE() << "urdfdom rejected the URDF";
    return u;
  }
  u.robot = m->getName();
  for (const auto& [name, l] : m->links_) u.links.push_back(name);
  for (const auto& [name, j] : m->joints_) {
    ParsedJoint p;
    p.name = name;
    p.type = j->type == urdf::Joint::CONTINUOUS ? "continuous" : "other";
    p.parent = j->parent_link_name;
    p.child = j->child_link_name;
    const urdf::Pose& o = j->parent_to_joint_origin_transform;
    p.origin = KDL::Frame(KDL::Rotation::Quaternion(o.rotation.x, o.rotation.y, o.rotation.z, o.rotation.w),
                          KDL::Vector(o.position.x, o.position.y, o.position.z));
    p.axis = KDL::Vector(j->axis.x, j->axis.y, j->axis.z);
    u.joints.push_back(p);
  }
  u.root = m->getRoot()->name;
  return u;
}
#endif

/// The KDL tree from the parsed joints, built as kdl_parser does: depth first from the root
/// (each link's children added right after it), joint at the origin frame, axis in it. Depth
/// first matters: KDL numbers the joints in the order segments are added, and with Debian's
/// orocos-kdl 1.5.1 a tree added breadth first gave poses that ignored the joint positions
/// (a copy, which re-adds depth first, was right) — build it the way robot_state_publisher does.
inline KDL::Tree kdl_tree(const ParsedUrdf& u, const std::string& root) {
  KDL::Tree tree(root);
  std::set<std::string> added{root};
  const auto add_children = [&](const auto& self, const std::string& parent) -> void {
    for (const ParsedJoint& j : u.joints) {
      if (j.parent != parent || added.count(j.child)) continue;
      const KDL::Joint kj(j.name, j.origin.p, j.origin.M * j.axis, KDL::Joint::RotAxis);
      EXPECT_TRUE(tree.addSegment(KDL::Segment(j.child, kj, j.origin), j.parent));
      added.insert(j.child);
      self(self, j.child);
    }
  };
  add_children(add_children, root);
  return tree;
}

/// Joint name → its index in the tree's joint array (KDL::JntArray).
inline std::map<std::string, unsigned> kdl_joint_indices(const KDL::Tree& tree) {
  std::map<std::string, unsigned> q_index;
  for (const auto& [name, el] : tree.getSegments()) {
    const KDL::Joint& j = GetTreeElementSegment(el).getJoint();
    if (j.getType() != KDL::Joint::None) q_index[j.getName()] = GetTreeElementQNr(el);
  }
  return q_index;
}

}  // namespace twistmocap::test
