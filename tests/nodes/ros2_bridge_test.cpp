// The ROS 2 bridge on a fake participant (tests/support/fake_participant.hpp): what a ROS 2 user
// would receive for a simulated moving subject, checked against independent computations —
//  - robot_state_publisher's view: the published robot_description parsed by liburdfdom, an
//    orocos-kdl tree built from it, posed by the published joint_states by name, must give the
//    same link poses as the published tf composed along the chain (and tf the true poses);
//  - frame ids and parents against a literal table, stamps exact, invalid segments left out;
//  - tf_static: all subjects in one message, rewritten on change, its direction checked with the
//    sensors' world orientations as the simulator computes them;
//  - bad namespace patterns; the standalone node fed through the fake bus.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#ifdef TWISTMOCAP_HAVE_URDFDOM  // and orocos-kdl (tests/nodes/CMakeLists.txt)
#include <kdl/jntarray.hpp>
#include <kdl/treefksolverpos_recursive.hpp>

#include "support/urdf_kdl.hpp"
#endif

#include "support/fake_participant.hpp"
#include "support/posed_sensors.hpp"
#include "twistmocap/bus/eigen.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/pipeline/offline_pipeline.hpp"
#include "twistmocap/core/sim/protocols.hpp"
#include "twistmocap/core/sim/sensor_placement.hpp"
#include "twistmocap/io/urdf.hpp"
#include "twistmocap/nodes/ros2_bridge.hpp"
#include "twistmocap/nodes/fusion_node.hpp"
#include "twistmocap/nodes/ros2_bridge_node.hpp"

namespace twistmocap::nodes {
namespace {

using bus::ros2::TFMessage;
using bus::ros2::TransformStamped;

const std::string kNs = "twistmocap/subject7/";  // frame prefix of subject 7 under the default pattern

/// A frame of our own fusion as it goes on the wire: every segment valid, calibrated.
bus::Skeleton skeleton_message(const SkeletonFrame& f, std::uint32_t subject, std::int64_t stamp_ns) {
  bus::Skeleton k;
  k.subject_id = subject;
  k.frame_stamp_ns = stamp_ns;
  k.calibrated = true;
  k.fusion_state = bus::FusionState::Tracking;
  for (std::size_t s = 0; s < kSegmentCount; ++s) {
    const SE3& g = f.segments[s].world_T_segment;
    k.segments[s] = {bus::to_wire(g.translation()), bus::to_wire(Eigen::Quaterniond(g.rotation())), true, false};
  }
  return k;
}

/// A rigid transform from a TransformStamped.
struct Pose {
  Eigen::Quaterniond R = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Pose operator*(const Pose& o) const { return {R * o.R, R * o.p + p}; }
};
Pose pose(const TransformStamped& t) {
  return {bus::to_eigen(t.transform.rotation), bus::to_eigen(t.transform.translation)};
}

/// tf as a tf2 buffer would resolve it: child → (parent, transform); compose up to `root`.
class TfTree {
 public:
  explicit TfTree(const std::vector<TransformStamped>& ts) {
    for (const auto& t : ts) {
      EXPECT_TRUE(edges_.emplace(t.child_frame_id, t).second) << "two parents for " << t.child_frame_id;
    }
  }
  bool has(const std::string& frame) const { return edges_.count(frame) > 0; }
  /// root_T_frame by walking the parents; nullopt if the chain does not reach root.
  std::optional<Pose> lookup(const std::string& root, std::string frame) const {
    Pose g;
    for (int hops = 0; frame != root; ++hops) {
      const auto it = edges_.find(frame);
      if (it == edges_.end() || hops > 64) return std::nullopt;
      g = pose(it->second) * g;
      frame = it->second.header.frame_id;
    }
    return g;
  }

 private:
  std::map<std::string, TransformStamped> edges_;
};

double rotation_error(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) { return (a - b).cwiseAbs().maxCoeff(); }

struct Rig {
  test::FakeParticipant bus;
  BodyModel model = make_body_model(1.75);
  Ros2Bridge bridge;
  explicit Rig(Ros2BridgeParams p = {}) : bridge(bus, model, std::move(p)) {}
  const std::vector<TFMessage>& tf() { return bus.written<TFMessage>(); }
  const std::vector<TFMessage>& tf_static() { return bus.written<TFMessage>("rt/tf_static"); }
  const std::vector<bus::ros2::JointState>& joint_states(const std::string& ns = "/twistmocap/subject7") {
    return bus.written<bus::ros2::JointState>("rt" + ns + "/joint_states");
  }
  const std::vector<bus::ros2::String>& robot_description(const std::string& ns = "/twistmocap/subject7") {
    return bus.written<bus::ros2::String>("rt" + ns + "/robot_description");
  }
};

#ifdef TWISTMOCAP_HAVE_URDFDOM
TEST(Ros2Bridge, UrdfAndJointStatesThroughKdlDrawTheTfOverAFullBodyMotion) {
  Rig rig;
  BuiltinMotionParams mp;
  mp.facing_rad = -2.1;
  const auto motion = make_builtin_motion("full_body", mp);
  ASSERT_TRUE(motion);
  const std::int64_t t0 = 1'765'800'000'000'000'000;
  std::int64_t stamp = t0;
  std::vector<SkeletonFrame> truth;
  for (double t = 0.0; t <= motion->duration_s(); t += 0.1, stamp += 100'000'000) {
    truth.push_back(truth_frame(rig.model, motion->state(t), stamp));
  }
  std::mt19937 rng(17);  // and arbitrary joint rotations (angles up to ±180°, gimbal locks)
  std::normal_distribution<double> n;
  for (int i = 0; i < 200; ++i, stamp += 25'000'000) {
    BodyState st;
    for (auto& q : st.parent_R_child) q = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
    st.world_T_root = SE3(Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix(),
                          Eigen::Vector3d(n(rng), n(rng), 1.0));
    truth.push_back(truth_frame(rig.model, st, stamp));
  }
  truth.push_back(truth_frame(rig.model, BodyState::reference(), stamp));  // N-pose: shoulder lock exactly
  for (const SkeletonFrame& f : truth) rig.bridge.on_skeleton(skeleton_message(f, 7, f.stamp_ns));

  ASSERT_EQ(rig.robot_description().size(), 1u);  // once, when the subject appeared
  const test::ParsedUrdf urdf = test::parse_urdfdom(rig.robot_description()[0].data);
  ASSERT_EQ(urdf.root, kNs + "pelvis");
  const KDL::Tree tree = test::kdl_tree(urdf, urdf.root);
  ASSERT_EQ(tree.getNrOfJoints(), io::kUrdfJointCount);
  const auto q_index = test::kdl_joint_indices(tree);
  KDL::TreeFkSolverPos_recursive fk(tree);

  ASSERT_EQ(rig.tf().size(), truth.size());
  ASSERT_EQ(rig.joint_states().size(), truth.size());
  double worst_r = 0, worst_p = 0, worst_truth = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const auto& js = rig.joint_states()[i];
    ASSERT_EQ(js.name.size(), io::kUrdfJointCount);
    ASSERT_EQ(js.position.size(), io::kUrdfJointCount);
    KDL::JntArray q(tree.getNrOfJoints());
    std::set<std::string> named;
    for (std::size_t k = 0; k < js.name.size(); ++k) {
      ASSERT_TRUE(q_index.count(js.name[k])) << "joint_states names " << js.name[k] << ", the URDF has no such joint";
      q(q_index.at(js.name[k])) = js.position[k];
      named.insert(js.name[k]);
    }
    EXPECT_EQ(named.size(), io::kUrdfJointCount);
    const TfTree tf(rig.tf()[i].transforms);
    for (std::size_t s = 0; s < kSegmentCount; ++s) {
      const std::string link = kNs + std::string(kSegmentNames[s]);
      KDL::Frame k;
      ASSERT_GE(fk.JntToCart(q, k, link), 0) << link;
      const auto pelvis_T_s = tf.lookup(kNs + "pelvis", link);
      const auto world_T_s = tf.lookup(kNs + "world", link);
      ASSERT_TRUE(pelvis_T_s && world_T_s) << link << " not reachable in tf";
      const Eigen::Matrix3d R = pelvis_T_s->R.toRotationMatrix();
      for (int r = 0; r < 3; ++r) {
        worst_p = std::max(worst_p, std::abs(k.p(r) - pelvis_T_s->p(r)));
        for (int c = 0; c < 3; ++c) worst_r = std::max(worst_r, std::abs(k.M(r, c) - R(r, c)));
      }
      const SE3& g = truth[i].segments[s].world_T_segment;
      worst_truth = std::max({worst_truth, rotation_error(world_T_s->R.toRotationMatrix(), g.rotation()),
                              (world_T_s->p - g.translation()).cwiseAbs().maxCoeff()});
    }
  }
  EXPECT_LT(worst_r, 1e-9);
  EXPECT_LT(worst_p, 1e-9);
  EXPECT_LT(worst_truth, 1e-9);
  std::printf("%zu frames: KDL vs tf max |ΔR| %.3g, |Δp| %.3g m; tf vs truth %.3g\n", truth.size(), worst_r, worst_p,
              worst_truth);
  EXPECT_EQ(rig.bridge.counters().tf.written, truth.size());
  EXPECT_EQ(rig.bridge.counters().joint_states.written, truth.size());
  EXPECT_EQ(rig.bridge.counters().segments_skipped, 0u);
}
#endif

TEST(Ros2Bridge, FramesParentsAndStampsExact) {
  Rig rig;
  const auto frame = truth_frame(rig.model, BodyState::reference(), 0);
  const std::int64_t stamp = 1'765'800'123'987'654'321;
  rig.bridge.on_skeleton(skeleton_message(frame, 7, stamp));
  ASSERT_EQ(rig.tf().size(), 1u);
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"world", "pelvis"},
      {"pelvis", "torso"},          {"torso", "head"},
      {"torso", "left_upper_arm"},  {"left_upper_arm", "left_forearm"},   {"left_forearm", "left_hand"},
      {"torso", "right_upper_arm"}, {"right_upper_arm", "right_forearm"}, {"right_forearm", "right_hand"},
      {"pelvis", "left_thigh"},     {"left_thigh", "left_shank"},         {"left_shank", "left_foot"},
      {"pelvis", "right_thigh"},    {"right_thigh", "right_shank"},       {"right_shank", "right_foot"}};
  const auto& ts = rig.tf()[0].transforms;
  ASSERT_EQ(ts.size(), expected.size());
  for (std::size_t i = 0; i < ts.size(); ++i) {
    EXPECT_EQ(ts[i].header.frame_id, kNs + expected[i].first);
    EXPECT_EQ(ts[i].child_frame_id, kNs + expected[i].second);
    EXPECT_EQ(ts[i].header.stamp.sec, 1'765'800'123);
    EXPECT_EQ(ts[i].header.stamp.nanosec, 987'654'321u);
  }
  ASSERT_EQ(rig.joint_states().size(), 1u);
  EXPECT_EQ(rig.joint_states()[0].header.stamp, ts[0].header.stamp);
  EXPECT_EQ(rig.joint_states()[0].header.frame_id, "");
  EXPECT_TRUE(rig.joint_states()[0].velocity.empty());
  EXPECT_TRUE(rig.joint_states()[0].effort.empty());
  // the URDF of the namespace, prefixed like the frames
  ASSERT_EQ(rig.robot_description().size(), 1u);
  io::UrdfOptions o;
  o.prefix = kNs;
  EXPECT_EQ(rig.robot_description()[0].data, io::body_model_urdf(rig.model, o));
  // a second subject: its own namespace, the same tf topic, its robot_description once
  rig.bridge.on_skeleton(skeleton_message(frame, 12, stamp));
  rig.bridge.on_skeleton(skeleton_message(frame, 12, stamp + 1));
  ASSERT_EQ(rig.tf().size(), 3u);
  EXPECT_EQ(rig.tf()[1].transforms[0].header.frame_id, "twistmocap/subject12/world");
  EXPECT_EQ(rig.tf()[2].transforms[14].child_frame_id, "twistmocap/subject12/right_foot");
  EXPECT_EQ(rig.tf()[2].transforms[14].header.stamp.nanosec, 987'654'322u);
  EXPECT_EQ(rig.robot_description("/twistmocap/subject12").size(), 1u);
  EXPECT_EQ(rig.joint_states("/twistmocap/subject12").size(), 2u);
  EXPECT_EQ(rig.robot_description().size(), 1u);
  EXPECT_EQ(rig.bridge.counters().subjects, 2u);
  EXPECT_EQ(rig.bridge.counters().robot_description.written, 2u);
}

TEST(Ros2Bridge, InvalidSegmentsAreLeftOutOfTfAndJointStates) {
  Rig rig;
  const auto frame = truth_frame(rig.model, BodyState::reference(), 0);
  bus::Skeleton k = skeleton_message(frame, 7, 42);
  k.segments[index(SegmentId::LeftShank)].valid = false;
  rig.bridge.on_skeleton(k);
  const TfTree tf(rig.tf().at(0).transforms);
  EXPECT_EQ(rig.tf()[0].transforms.size(), kSegmentCount - 2);
  EXPECT_FALSE(tf.has(kNs + "left_shank"));  // its pose is unknown
  EXPECT_FALSE(tf.has(kNs + "left_foot"));   // relative to an unknown pose
  EXPECT_TRUE(tf.has(kNs + "left_thigh"));
  EXPECT_TRUE(tf.lookup(kNs + "world", kNs + "right_foot").has_value());
  const auto& names = rig.joint_states().at(0).name;
  EXPECT_EQ(names.size(), io::kUrdfJointCount - 6);  // knee and ankle: 3 angles each
  for (const auto& n : names) {
    EXPECT_EQ(n.rfind("left_knee", 0), std::string::npos) << n;
    EXPECT_EQ(n.rfind("left_ankle", 0), std::string::npos) << n;
  }
  EXPECT_EQ(rig.joint_states()[0].position.size(), names.size());
  EXPECT_EQ(rig.bridge.counters().segments_skipped, 2u);

  // pelvis unknown: no world → pelvis, none to its children; the torso's subtree still relative
  k = skeleton_message(frame, 7, 43);
  k.segments[index(SegmentId::Pelvis)].valid = false;
  rig.bridge.on_skeleton(k);
  const TfTree tf2(rig.tf().at(1).transforms);
  EXPECT_EQ(rig.tf()[1].transforms.size(), kSegmentCount - 4);
  for (const char* s : {"pelvis", "torso", "left_thigh", "right_thigh"}) EXPECT_FALSE(tf2.has(kNs + s)) << s;
  EXPECT_TRUE(tf2.lookup(kNs + "torso", kNs + "left_hand").has_value());
  EXPECT_FALSE(tf2.lookup(kNs + "world", kNs + "left_hand").has_value());

  // not calibrated: raw sensor orientations are no segment poses — nothing on tf / joint_states
  k = skeleton_message(frame, 7, 44);
  k.calibrated = false;
  k.fusion_state = bus::FusionState::Uncalibrated;
  rig.bridge.on_skeleton(k);
  EXPECT_EQ(rig.tf().size(), 2u);
  EXPECT_EQ(rig.joint_states().size(), 2u);
  EXPECT_EQ(rig.bridge.counters().skipped_uncalibrated, 1u);

  // a stamp ROS time cannot carry: dropped and counted
  k = skeleton_message(frame, 7, std::int64_t{1} << 62);
  rig.bridge.on_skeleton(k);
  EXPECT_EQ(rig.tf().size(), 2u);
  EXPECT_EQ(rig.bridge.counters().bad_stamp, 1u);
  EXPECT_EQ(rig.bridge.counters().skeletons, 4u);
}

TEST(Ros2Bridge, WorldFrameNamespaceAndOutputsConfigurable) {
  Ros2BridgeParams p;
  p.namespace_pattern = "/clinic/bed{subject}/patient";
  p.world_frame = "map";
  p.joint_states = false;
  p.tf_scope = TfScope::RootOnly;
  Rig rig(p);
  const auto frame = truth_frame(rig.model, BodyState::reference(), 0);
  rig.bridge.on_skeleton(skeleton_message(frame, 3, 1));
  ASSERT_EQ(rig.tf().size(), 1u);
  ASSERT_EQ(rig.tf()[0].transforms.size(), 1u);
  EXPECT_EQ(rig.tf()[0].transforms[0].header.frame_id, "map");
  EXPECT_EQ(rig.tf()[0].transforms[0].child_frame_id, "clinic/bed3/patient/pelvis");
  EXPECT_EQ(rig.robot_description("/clinic/bed3/patient").size(), 1u);
  EXPECT_EQ(rig.joint_states("/clinic/bed3/patient").size(), 0u);
  EXPECT_EQ(rig.bridge.subject_namespace(3), "/clinic/bed3/patient");

  // the root namespace: frames without prefix, topics at the root
  Ros2BridgeParams root;
  root.namespace_pattern = "/";
  root.tf = false;
  Rig r2(root);
  r2.bridge.on_skeleton(skeleton_message(frame, 1, 1));
  EXPECT_EQ(r2.joint_states("").size(), 1u);  // rt/joint_states
  ASSERT_EQ(r2.robot_description("").size(), 1u);
  EXPECT_NE(r2.robot_description("")[0].data.find("<link name=\"pelvis\""), std::string::npos);
  EXPECT_TRUE(r2.tf().empty());
  // a pattern without {subject} names one subject: a second one would take its frames
  r2.bridge.on_skeleton(skeleton_message(frame, 2, 2));
  EXPECT_EQ(r2.joint_states("").size(), 1u);
  EXPECT_EQ(r2.bridge.counters().ignored_subject, 1u);
}

TEST(Ros2Bridge, BadNamespacePatternsAndWorldFramesAreClearErrors) {
  test::FakeParticipant bus;
  const BodyModel model = make_body_model(1.75);
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"twistmocap/subject{subject}", "'/'"},  // not fully qualified
      {"/twistmocap/{subject}", "digit"},        // a token starting with a digit
      {"/twist mocap/s{subject}", "' '"},
      {"/a//b{subject}", "//"},
      {"/a/s{subjet}", "'{'"},                   // a typo of the placeholder
      {"/a/s{subject}/", "'/'"},                 // trailing slash
      {"", ""}};
  for (const auto& [pattern, says] : bad) {
    Ros2BridgeParams p;
    p.namespace_pattern = pattern;
    try {
      Ros2Bridge b(bus, model, p);
      ADD_FAILURE() << "accepted \"" << pattern << "\"";
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("namespace pattern \"" + pattern + "\""), std::string::npos) << what;
      EXPECT_NE(what.find("{subject}"), std::string::npos) << what;  // says what the placeholder is
      EXPECT_NE(what.find(says), std::string::npos) << what;
      std::printf("%s\n", what.c_str());
    }
  }
  for (const std::string frame : {"/map", "my map", "map\t", "m\xc3\xa4p"}) {
    Ros2BridgeParams p;
    p.world_frame = frame;
    EXPECT_THROW(Ros2Bridge(bus, model, p), std::invalid_argument) << frame;
  }
  EXPECT_EQ(bus.readers<TFMessage>(), 0u);
}

/// A calibration of `mounts` as the fusion publishes it (every mapped segment Calibrated).
bus::Calibration calibration_message(std::uint32_t subject, const std::vector<SensorMount>& mounts, std::uint64_t seq) {
  bus::Calibration c;
  c.subject_id = subject;
  c.sequence_number = seq;
  c.stamp_ns = 2'000'000'000 + static_cast<std::int64_t>(seq);
  c.pose = bus::CalibrationPose::TPose;
  for (const auto& m : mounts)
    c.segments[index(m.segment)] = {m.sensor, bus::SegmentCalibrationStatus::Calibrated,
                                    bus::to_wire(m.sensor_R_segment), bus::to_wire(m.world_R_earth)};
  return c;
}

SensorMount& mount_on(std::vector<SensorMount>& mounts, SegmentId s) {
  for (auto& m : mounts)
    if (m.segment == s) return m;
  throw std::logic_error("no mount on the segment");
}

std::size_t count_prefix(const TFMessage& m, const std::string& prefix) {
  std::size_t n = 0;
  for (const auto& t : m.transforms) n += t.header.frame_id.rfind(prefix, 0) == 0;
  return n;
}

TEST(Ros2Bridge, TfStaticHoldsEverySubjectsSensorFramesAndPointsTheRightWay) {
  Rig rig;
  const SensorMap map = default_sensor_map();
  auto mounts7 = make_mounts(rig.model, map, Placement::Random, 5, true);
  const auto mounts9 = make_mounts(rig.model, map, Placement::Random, 6, true);
  bus::Calibration c7 = calibration_message(7, mounts7, 1);
  c7.segments[index(SegmentId::Head)].status = bus::SegmentCalibrationStatus::Failed;
  rig.bridge.on_calibration(c7);
  ASSERT_EQ(rig.tf_static().size(), 1u);
  EXPECT_EQ(rig.tf_static()[0].transforms.size(), kSegmentCount - 1);  // not the failed head
  const TfTree s1(rig.tf_static()[0].transforms);
  EXPECT_FALSE(s1.has(kNs + "imu_" + std::to_string(map.sensor_on(SegmentId::Head).value())));
  ASSERT_EQ(rig.robot_description().size(), 1u);  // the subject appeared with its calibration

  rig.bridge.on_calibration(calibration_message(9, mounts9, 1));
  ASSERT_EQ(rig.tf_static().size(), 2u);  // whole: subject 7's frames again with 9's
  EXPECT_EQ(count_prefix(rig.tf_static()[1], kNs), kSegmentCount - 1);
  EXPECT_EQ(count_prefix(rig.tf_static()[1], "twistmocap/subject9/"), kSegmentCount);
  EXPECT_EQ(rig.tf_static()[1].transforms.size(), 2 * kSegmentCount - 1);

  rig.bridge.on_calibration(c7);  // the same calibration again (a latched re-delivery)
  EXPECT_EQ(rig.tf_static().size(), 2u);
  EXPECT_EQ(rig.bridge.counters().tf_static_unchanged, 1u);

  // recalibration: the left forearm's sensor re-mounted
  SensorMount& forearm = mount_on(mounts7, SegmentId::LeftForearm);
  forearm.sensor_R_segment =
      Eigen::Quaterniond(Eigen::AngleAxisd(2.0, Eigen::Vector3d(1, -2, 0.5).normalized()));
  rig.bridge.on_calibration(calibration_message(7, mounts7, 2));
  ASSERT_EQ(rig.tf_static().size(), 3u);
  const TFMessage latest = rig.tf_static()[2];
  EXPECT_EQ(count_prefix(latest, kNs), kSegmentCount);
  EXPECT_EQ(count_prefix(latest, "twistmocap/subject9/"), kSegmentCount);

  // subject 9's calibration reset (every segment pending): its sensor frames leave tf_static
  bus::Calibration reset = calibration_message(9, mounts9, 2);
  for (auto& seg : reset.segments) seg.status = bus::SegmentCalibrationStatus::Pending;
  rig.bridge.on_calibration(reset);
  ASSERT_EQ(rig.tf_static().size(), 4u);
  EXPECT_EQ(rig.tf_static()[3].transforms.size(), kSegmentCount);
  EXPECT_EQ(count_prefix(rig.tf_static()[3], "twistmocap/subject9/"), 0u);

  // Direction: world_T_segment (tf) · segment_T_sensor (tf_static) = the sensor's world
  // orientation as the simulator has it (world_R_earth · earth_R_sensor, posed_sensors.hpp).
  BuiltinMotionParams mp;
  const auto motion = make_builtin_motion("full_body", mp);
  const TfTree fixed(latest.transforms);
  double worst = 0.0;
  int checked = 0;
  for (double t = 1.0; t < motion->duration_s(); t += 1.0) {
    const SkeletonFrame f = truth_frame(rig.model, motion->state(t), 0);
    rig.bridge.on_skeleton(skeleton_message(f, 7, 1));
    test::SegmentOrientations pose;
    for (std::size_t s = 0; s < kSegmentCount; ++s) pose[s] = Eigen::Quaterniond(f.segments[s].world_T_segment.rotation());
    std::vector<TransformStamped> all = rig.tf().back().transforms;
    all.insert(all.end(), latest.transforms.begin(), latest.transforms.end());
    const TfTree tree(all);
    for (const SensorMount& m : mounts7) {
      const auto g = tree.lookup(kNs + "world", kNs + "imu_" + std::to_string(m.sensor));
      ASSERT_TRUE(g) << m.sensor;
      const Eigen::Quaterniond world_R_sensor = m.world_R_earth * test::earth_R_sensor(m, pose);
      worst = std::max(worst, g->R.angularDistance(world_R_sensor));
      // at the segment origin: we do not know where on the segment the sensor sits
      EXPECT_LT((g->p - f.segments[index(m.segment)].world_T_segment.translation()).norm(), 1e-12);
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
  EXPECT_LT(worst, 1e-9);
  const auto re_mounted = fixed.lookup(kNs + "left_forearm", kNs + "imu_" + std::to_string(forearm.sensor));
  ASSERT_TRUE(re_mounted);
  EXPECT_LT(re_mounted->R.angularDistance(forearm.sensor_R_segment.conjugate()), 1e-12);
}

// In the fusion process (FusionNodeParams observers, as `fusion --ros2` wires it): a subject
// calibrates from held poses, then flexes the left elbow.
TEST(Ros2Bridge, FedByTheFusionNodesObservers) {
  test::FakeParticipant bus;
  const BodyModel model = make_body_model(1.75);
  Ros2Bridge bridge(bus, model);
  FusionNodeParams fp;
  fp.calibrator = test::quick_calibrator();
  fp.on_skeleton = [&](const bus::Skeleton& k) { bridge.on_skeleton(k); };
  fp.on_calibration = [&](const bus::Calibration& c) { bridge.on_calibration(c); };
  std::int64_t now = 1'765'800'000'000'000'000;
  FusionNode fusion(bus, model, default_sensor_map(), fp, [&] { return now; });
  const auto mounts = make_mounts(model, default_sensor_map(), Placement::Random, 4);
  std::uint64_t seq = 0;
  auto hold = [&](const test::SegmentOrientations& pose, int ticks) {
    for (int k = 0; k < ticks; ++k, ++seq, now += 25'000'000) {
      for (const auto& m : mounts) {
        bus::ImuSample s;
        s.subject_id = 3;
        s.sensor_id = m.sensor;
        s.sequence_number = seq;
        s.sensor_stamp_ns = s.publish_stamp_ns = now;
        s.earth_R_sensor = bus::to_wire(test::earth_R_sensor(m, pose));
        s.filter_flags = bus::filter_flag::initialized;
        bus.deliver(s);
      }
      fusion.spin_once();
    }
  };
  hold(test::reference_pose(CalibrationPose::NPose, 0.4), 60);
  hold(test::reference_pose(CalibrationPose::TPose, 0.4), 60);
  const test::SegmentOrientations flexed = test::left_elbow_flexed(45.0, 0.4);
  hold(flexed, 20);

  const auto& skeletons = bus.written<bus::Skeleton>();
  ASSERT_EQ(bus.written<bus::Calibration>().size(), 1u);
  const bus::Calibration& cal = bus.written<bus::Calibration>()[0];
  std::size_t calibrated = 0;
  for (const auto& k : skeletons) calibrated += k.calibrated;
  ASSERT_GT(calibrated, 10u);
  ASSERT_LT(calibrated, skeletons.size());
  EXPECT_EQ(bridge.counters().tf.written, calibrated);  // no tf before the calibration
  EXPECT_EQ(bridge.counters().skipped_uncalibrated, skeletons.size() - calibrated);
  const std::string ns = "twistmocap/subject3/";
  const auto& js = bus.written<bus::ros2::JointState>("rt/twistmocap/subject3/joint_states");
  ASSERT_EQ(js.size(), calibrated);
  const auto& names = js.back().name;
  const auto at = std::find(names.begin(), names.end(), "left_elbow_flexion");
  ASSERT_NE(at, names.end());
  const double flexion = js.back().position[static_cast<std::size_t>(at - names.begin())];
  EXPECT_NEAR(flexion, 45.0 * std::acos(-1.0) / 180.0, 1e-6);
  EXPECT_NEAR(flexion * 180.0 / std::acos(-1.0), skeletons.back().joints[index(JointId::LeftElbow)].isb_first_deg, 1e-9);
  EXPECT_EQ(bus.written<TFMessage>().back().transforms[0].header.stamp, ros2_time(skeletons.back().frame_stamp_ns));

  // tf + tf_static put each sensor where the fusion's own model has it: world_R_earth · earth_R_sensor
  ASSERT_EQ(bus.written<TFMessage>("rt/tf_static").size(), 1u);
  std::vector<TransformStamped> all = bus.written<TFMessage>().back().transforms;
  const auto& fixed = bus.written<TFMessage>("rt/tf_static")[0].transforms;
  EXPECT_EQ(fixed.size(), kSegmentCount);
  all.insert(all.end(), fixed.begin(), fixed.end());
  const TfTree tree(all);
  for (const SensorMount& m : mounts) {
    const auto g = tree.lookup(ns + "world", ns + "imu_" + std::to_string(m.sensor));
    ASSERT_TRUE(g) << m.sensor;
    const Eigen::Quaterniond world_R_sensor =
        bus::to_eigen(cal.segments[index(m.segment)].world_R_earth) * test::earth_R_sensor(m, flexed);
    EXPECT_LT(g->R.angularDistance(world_R_sensor), 1e-6) << m.sensor;
  }
}

TEST(Ros2BridgeNode, FedThroughTheBusOnItsOwnThread) {
  test::FakeParticipant bus;
  const BodyModel model = make_body_model(1.68);
  Ros2BridgeNodeParams p;
  p.skeleton_topic = "test/skeleton";
  p.calibration_topic = "test/calibration";
  Ros2BridgeNode node(bus, model, p);
  ASSERT_EQ(bus.readers<bus::Skeleton>("test/skeleton"), 1u);
  ASSERT_EQ(bus.readers<bus::Calibration>("test/calibration"), 1u);
  const auto mounts = make_mounts(model, default_sensor_map(), Placement::Random, 9);
  const auto motion = make_builtin_motion("walking", {});
  std::vector<bus::Skeleton> sent;
  for (int i = 0; i < 60; ++i) sent.push_back(skeleton_message(truth_frame(model, motion->state(0.05 * i), 0), 7, 1000 + i));

  // on the caller's thread
  bus.deliver(calibration_message(7, mounts, 1), "test/calibration");
  bus.deliver(sent[0], "test/skeleton");
  EXPECT_TRUE(bus.written<TFMessage>().empty());  // the callbacks only queue
  node.spin_once();
  EXPECT_EQ(bus.written<TFMessage>("rt/tf_static").size(), 1u);
  EXPECT_EQ(bus.written<TFMessage>().size(), 1u);

  // on its own thread
  node.start();
  for (std::size_t i = 1; i < sent.size(); ++i) bus.deliver(sent[i], "test/skeleton");
  ASSERT_TRUE(node.wait_handled(sent.size() + 1, std::chrono::seconds(10)));
  node.stop();
  node.join();
  const auto& tf = bus.written<TFMessage>();
  ASSERT_EQ(tf.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) {  // in order, each the bridge's message for that frame
    TFMessage expected;
    skeleton_tf(sent[i], kNs, kNs + "world", TfScope::AllSegments, expected);
    EXPECT_EQ(tf[i], expected) << i;
  }
  EXPECT_EQ(bus.written<bus::ros2::JointState>("rt/twistmocap/subject7/joint_states").size(), sent.size());
  EXPECT_EQ(bus.written<bus::ros2::String>("rt/twistmocap/subject7/robot_description").size(), 1u);
  const Ros2BridgeNodeCounters c = node.counters();
  EXPECT_EQ(c.bridge.skeletons, sent.size());
  EXPECT_EQ(c.bridge.calibrations, 1u);
  EXPECT_EQ(c.bridge.tf.written, sent.size());
  EXPECT_EQ(c.bridge.tf_static.written, 1u);
  EXPECT_GE(c.queue_high_water, 2u);
}

TEST(Ros2BridgeNode, ReadsOneParticipantWritesTheOther) {
  test::FakeParticipant ours, ros;  // e.g. our domain and ROS_DOMAIN_ID
  const BodyModel model = make_body_model(1.75);
  Ros2BridgeNode node(ours, ros, model);
  EXPECT_EQ(ours.readers<bus::Skeleton>(), 1u);
  EXPECT_EQ(ros.readers<bus::Skeleton>(), 0u);
  ours.deliver(skeleton_message(truth_frame(model, BodyState::reference(), 0), 7, 5));
  node.spin_once();
  EXPECT_EQ(ros.written<TFMessage>().size(), 1u);
  EXPECT_EQ(ros.written<bus::ros2::String>("rt/twistmocap/subject7/robot_description").size(), 1u);
  EXPECT_TRUE(ours.written<TFMessage>().empty());
  EXPECT_TRUE(ours.written<bus::ros2::String>("rt/twistmocap/subject7/robot_description").empty());
}

TEST(Ros2BridgeNode, AFullQueueDropsTheOldestFramesNeverACalibration) {
  test::FakeParticipant bus;
  const BodyModel model = make_body_model(1.75);
  Ros2BridgeNodeParams p;
  p.queue_capacity = 5;
  Ros2BridgeNode node(bus, model, p);
  const auto frame = truth_frame(model, BodyState::reference(), 0);
  bus.deliver(calibration_message(7, make_mounts(model, default_sensor_map(), Placement::Tidy), 1));
  for (int i = 0; i < 10; ++i) bus.deliver(skeleton_message(frame, 7, 100 + i));
  node.spin_once();
  const auto& tf = bus.written<TFMessage>();
  ASSERT_EQ(tf.size(), 4u);  // capacity 5: the calibration and the 4 newest frames
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(tf[i].transforms[0].header.stamp.nanosec, 106u + i);
  EXPECT_EQ(bus.written<TFMessage>("rt/tf_static").size(), 1u);
  EXPECT_EQ(node.counters().skeletons_dropped, 6u);
}

TEST(Ros2BridgeNode, RunStopsAfterItsDuration) {
  test::FakeParticipant bus;
  Ros2BridgeNodeParams p;
  p.duration_s = 0.05;
  Ros2BridgeNode node(bus, make_body_model(1.75), p);
  const auto t0 = std::chrono::steady_clock::now();
  node.run();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(s, 0.05);
  EXPECT_LT(s, 5.0);
}

}  // namespace
}  // namespace twistmocap::nodes
