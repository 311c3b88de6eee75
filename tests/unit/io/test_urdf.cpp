// The URDF + joint positions must draw our skeleton, checked as robot_state_publisher would do
// it but with independent code: tinyxml2 (and, when installed, Debian's liburdfdom, the parser
// robot_state_publisher uses) parses the XML, orocos-kdl builds the tree from the parsed joints
// (as kdl_parser does) and computes every link's pose relative to the pelvis, which must equal
// our forward kinematics' segment poses relative to the pelvis.
#include <gtest/gtest.h>

#include <tinyxml2.h>

#include <cmath>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>

#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/tree.hpp>
#include <kdl/treefksolverpos_recursive.hpp>

#include "support/urdf_kdl.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/kinematics/forward_kinematics.hpp"
#include "twistmocap/core/pipeline/offline_pipeline.hpp"
#include "twistmocap/core/sim/protocols.hpp"
#include "twistmocap/io/urdf.hpp"

using namespace twistmocap;

namespace {

using test::ParsedJoint;
using test::ParsedUrdf;

KDL::Vector triple(const char* s) {
  std::istringstream in(s ? s : "0 0 0");
  double a = 0, b = 0, c = 0;
  in >> a >> b >> c;
  return {a, b, c};
}

ParsedUrdf parse(const std::string& xml) {
  tinyxml2::XMLDocument doc;
  EXPECT_EQ(doc.Parse(xml.c_str()), tinyxml2::XML_SUCCESS) << doc.ErrorStr();
  ParsedUrdf u;
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) {
    ADD_FAILURE() << "no <robot>";
    return u;
  }
  u.robot = robot->Attribute("name") ? robot->Attribute("name") : "";
  for (auto* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) u.links.emplace_back(l->Attribute("name"));
  for (auto* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    ParsedJoint p;
    p.name = j->Attribute("name");
    p.type = j->Attribute("type");
    p.parent = j->FirstChildElement("parent")->Attribute("link");
    p.child = j->FirstChildElement("child")->Attribute("link");
    const auto* o = j->FirstChildElement("origin");
    const KDL::Vector rpy = triple(o ? o->Attribute("rpy") : nullptr);
    p.origin = KDL::Frame(KDL::Rotation::RPY(rpy.x(), rpy.y(), rpy.z()), triple(o ? o->Attribute("xyz") : nullptr));
    const auto* a = j->FirstChildElement("axis");
    p.axis = a ? triple(a->Attribute("xyz")) : KDL::Vector(1, 0, 0);  // URDF default axis
    u.joints.push_back(p);
  }
  std::set<std::string> children;
  for (const auto& j : u.joints) children.insert(j.child);
  for (const auto& l : u.links)
    if (!children.count(l)) u.root += (u.root.empty() ? "" : " ") + l;  // several roots: all named, and the test fails
  return u;
}

enum class Parser { Tinyxml2, Urdfdom };

std::vector<Parser> parsers() {
#ifdef TWISTMOCAP_HAVE_URDFDOM
  return {Parser::Tinyxml2, Parser::Urdfdom};
#else
  return {Parser::Tinyxml2};
#endif
}
const char* name(Parser p) { return p == Parser::Urdfdom ? "urdfdom" : "tinyxml2"; }

/// Largest rotation-matrix entry and position differences over all segments.
struct Error {
  double rotation = 0.0, position = 0.0;
};

class UrdfFk {
 public:
  UrdfFk(const BodyModel& m, const std::string& prefix, Parser parser = Parser::Tinyxml2) : prefix_(prefix) {
    io::UrdfOptions o;
    o.prefix = prefix;
    const std::string xml = io::body_model_urdf(m, o);
#ifdef TWISTMOCAP_HAVE_URDFDOM
    parsed_ = parser == Parser::Urdfdom ? test::parse_urdfdom(xml) : parse(xml);
#else
    if (parser == Parser::Urdfdom) ADD_FAILURE() << "built without liburdfdom";
    parsed_ = parse(xml);
#endif
    EXPECT_EQ(parsed_.root, prefix + "pelvis");
    tree_ = test::kdl_tree(parsed_, prefix + "pelvis");
    q_index_ = test::kdl_joint_indices(tree_);
  }
  const ParsedUrdf& parsed() const { return parsed_; }
  const KDL::Tree& tree() const { return tree_; }

  /// Compares every segment pose relative to the pelvis with KDL's for these joint positions.
  Error compare(const SkeletonFrame& f) const {
    const auto q_ours = io::urdf_joint_positions(f);
    const auto& names = io::urdf_joint_names();
    KDL::JntArray q(tree_.getNrOfJoints());
    for (std::size_t i = 0; i < names.size(); ++i) q(q_index_.at(names[i])) = q_ours[i];
    KDL::TreeFkSolverPos_recursive fk(tree_);
    const SE3 pelvis_inv = f.segments[0].world_T_segment.inverse();
    Error e;
    for (std::size_t s = 0; s < kSegmentCount; ++s) {
      KDL::Frame k;
      EXPECT_GE(fk.JntToCart(q, k, prefix_ + std::string(kSegmentNames[s])), 0);
      const SE3 g = pelvis_inv * f.segments[s].world_T_segment;
      for (int r = 0; r < 3; ++r) {
        e.position = std::max(e.position, std::abs(k.p(r) - g.translation()(r)));
        for (int c = 0; c < 3; ++c) e.rotation = std::max(e.rotation, std::abs(k.M(r, c) - g.rotation()(r, c)));
      }
    }
    return e;
  }

 private:
  std::string prefix_;
  ParsedUrdf parsed_;
  KDL::Tree tree_;
  std::map<std::string, unsigned> q_index_;
};

Eigen::Quaterniond random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n;
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
}

}  // namespace

TEST(Urdf, WellFormedOneLinkPerSegmentAndTheIsbJointNames) {
  const BodyModel m = make_body_model(1.75);
  const UrdfFk u(m, "subject1/");
  EXPECT_EQ(u.parsed().robot, "human");
  std::set<std::string> links(u.parsed().links.begin(), u.parsed().links.end());
  EXPECT_EQ(links.size(), u.parsed().links.size()) << "duplicate link";
  EXPECT_EQ(links.size(), kSegmentCount + 2 * kJointCount);  // segments + two between each joint's three
  for (auto s : kSegmentNames) EXPECT_TRUE(links.count("subject1/" + std::string(s))) << s;
  ASSERT_EQ(u.parsed().joints.size(), io::kUrdfJointCount);
  for (std::size_t i = 0; i < io::kUrdfJointCount; ++i) {
    EXPECT_EQ(u.parsed().joints[i].name, io::urdf_joint_names()[i]);  // body joints in tree order = JointId order
    EXPECT_EQ(u.parsed().joints[i].type, "continuous");
  }
  const std::vector<std::string> expected = {"left_knee_flexion", "left_knee_varus", "left_knee_internal_rotation",
                                             "left_shoulder_plane_of_elevation", "left_shoulder_elevation",
                                             "left_shoulder_internal_rotation", "waist_lateral_bending",
                                             "right_wrist_ulnar_deviation", "right_ankle_dorsiflexion"};
  for (const auto& n : expected)
    EXPECT_NE(std::find(io::urdf_joint_names().begin(), io::urdf_joint_names().end(), n), io::urdf_joint_names().end()) << n;
  EXPECT_EQ(io::urdf_joint_names().front(), "waist_flexion");
  EXPECT_EQ(u.tree().getNrOfSegments(), kSegmentCount - 1 + 2 * kJointCount);  // all reachable from the pelvis
  EXPECT_EQ(u.tree().getNrOfJoints(), io::kUrdfJointCount);
  for (const Parser parser : parsers()) {  // every parser sees the same links and joints
    const UrdfFk v(m, "subject1/", parser);
    EXPECT_EQ(std::set<std::string>(v.parsed().links.begin(), v.parsed().links.end()), links) << name(parser);
    EXPECT_EQ(v.parsed().joints.size(), io::kUrdfJointCount) << name(parser);
  }
}

TEST(Urdf, KdlOnTheUrdfDrawsOurSkeletonThroughTheFullBodyMotion) {
  SegmentLengths meas;
  meas.length_m[index(SegmentId::RightThigh)] = 0.47;
  for (const Parser parser : parsers()) {
    for (const BodyModel& m : {make_body_model(1.75), make_body_model(1.58, meas)}) {
      const UrdfFk u(m, "", parser);
      BuiltinMotionParams mp;
      mp.facing_rad = 0.7;
      const auto motion = make_builtin_motion("full_body", mp);
      ASSERT_TRUE(motion);
      Error worst;
      int frames = 0;
      for (double t = 0.0; t <= motion->duration_s(); t += 0.05, ++frames) {
        const Error e = u.compare(truth_frame(m, motion->state(t), 0));
        worst.rotation = std::max(worst.rotation, e.rotation);
        worst.position = std::max(worst.position, e.position);
      }
      EXPECT_GT(frames, 200);
      EXPECT_LT(worst.rotation, 1e-9);
      EXPECT_LT(worst.position, 1e-9);
      std::printf("%s, full_body: %d frames, max |ΔR| %.3g, max |Δp| %.3g m\n", name(parser), frames, worst.rotation, worst.position);
    }
  }
}

TEST(Urdf, KdlOnTheUrdfDrawsOurSkeletonForArbitraryAndSingularRotations) {
  const BodyModel m = make_body_model(1.81);
  for (const Parser parser : parsers()) {
    const UrdfFk u(m, "a/b_2/", parser);
    std::mt19937 rng(11);
    Error worst;
    auto check = [&](const JointRotations& r) {
      BodyState st;
      st.parent_R_child = r;
      st.world_T_root = SE3(random_rotation(rng).toRotationMatrix(), Eigen::Vector3d(0.3, -1.2, 0.9));
      const Error e = u.compare(truth_frame(m, st, 0));
      worst.rotation = std::max(worst.rotation, e.rotation);
      worst.position = std::max(worst.position, e.position);
    };
    for (int i = 0; i < 500; ++i) {  // any rotation: angles up to ±180°
      JointRotations r;
      for (auto& q : r) q = random_rotation(rng);
      check(r);
    }
    check(n_pose_rotations());  // shoulder elevation 0: exact gimbal lock
    check(t_pose_rotations());
    for (double tiny : {1e-13, 1e-10, 1e-7, 1e-4, 0.9}) {  // near the locks of both sequences
      JointRotations r;
      for (std::size_t j = 0; j < kJointCount; ++j) {
        using AA = Eigen::AngleAxisd;
        const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(), z = Eigen::Vector3d::UnitZ();
        const bool shoulder = j == index(JointId::LeftShoulder) || j == index(JointId::RightShoulder);
        // Shoulder Y-X-Y (ISB Y = our z): elevation `tiny` (lock at 0). Z-X-Y (ISB Z = our −y):
        // middle angle 90° − tiny (lock at ±90°: the long axis turned onto the y axis).
        r[j] = shoulder ? Eigen::Quaterniond(AA(0.5, z) * AA(tiny, x) * AA(0.8, z))
                        : Eigen::Quaterniond(AA(0.3, y) * AA(std::acos(0.0) - tiny, x) * AA(0.8, z));
      }
      const IsbAngles a = isb_angles(r, IsbParams{0.0});  // the poses are as near the locks as meant
      const double deg = 180.0 / std::acos(-1.0);
      EXPECT_NEAR(a.left_shoulder.elevation_deg, tiny * deg, 1e-6);
      EXPECT_NEAR(std::abs(a.right_knee.varus_deg), 90.0 - tiny * deg, 1e-6);
      check(r);
    }
    EXPECT_LT(worst.rotation, 1e-9);
    EXPECT_LT(worst.position, 1e-9);
    std::printf("%s, arbitrary/singular: max |ΔR| %.3g, max |Δp| %.3g m\n", name(parser), worst.rotation, worst.position);
  }
}

TEST(Urdf, PositionsAreTheIsbAnglesInRadians) {
  IsbAngles a;
  a.left_knee.flexion_deg = 60.0;
  a.right_hip.adduction_deg = -15.0;
  a.right_shoulder = {30.0, 70.0, -20.0, false};
  const auto q = io::urdf_joint_positions(isb_pose(a));
  const auto& n = io::urdf_joint_names();
  auto at = [&](const std::string& name) { return q[static_cast<std::size_t>(std::find(n.begin(), n.end(), name) - n.begin())]; };
  const double r = std::acos(-1.0) / 180.0;
  EXPECT_NEAR(at("left_knee_flexion"), 60.0 * r, 1e-12);
  EXPECT_NEAR(at("right_hip_adduction"), -15.0 * r, 1e-12);
  EXPECT_NEAR(at("right_shoulder_plane_of_elevation"), 30.0 * r, 1e-12);
  EXPECT_NEAR(at("right_shoulder_elevation"), 70.0 * r, 1e-12);
  EXPECT_NEAR(at("right_shoulder_internal_rotation"), -20.0 * r, 1e-12);
  EXPECT_NEAR(at("left_elbow_flexion"), 0.0, 1e-12);

  // Any pose away from gimbal lock: every position is the frame's ISB angle (degrees → radians).
  std::mt19937 rng(5);
  int compared = 0;
  for (int i = 0; i < 200; ++i) {
    JointRotations rot;
    for (auto& x : rot) x = random_rotation(rng);
    const IsbAngles isb = isb_angles(rot);  // default margin: lock flagged within 1°
    const auto p = io::urdf_joint_positions(rot);
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const IsbJointView v = isb_joint(isb, static_cast<JointId>(j));
      if (v.gimbal_lock) continue;
      for (std::size_t k = 0; k < 3; ++k) EXPECT_NEAR(p[3 * j + k], v.deg[k] * r, 1e-9) << n[3 * j + k];
      ++compared;
    }
  }
  EXPECT_GT(compared, 2500);
}

TEST(Urdf, BadPrefixOrRobotNameIsAClearError) {
  const BodyModel m = make_body_model(1.75);
  for (const std::string bad : {"sub ject/", "1subject", "/subject", "a//b", "s<x>", "s\"", "ä"}) {
    io::UrdfOptions o;
    o.prefix = bad;
    try {
      (void)io::body_model_urdf(m, o);
      ADD_FAILURE() << "accepted prefix \"" << bad << "\"";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("prefix"), std::string::npos) << e.what();
    }
  }
  io::UrdfOptions o;
  o.robot_name = "";
  EXPECT_THROW((void)io::body_model_urdf(m, o), std::invalid_argument);
  o.robot_name = "my robot";
  EXPECT_THROW((void)io::body_model_urdf(m, o), std::invalid_argument);
}
