// Body-model YAML: values loaded equal the file (checked against make_body_model built
// directly), and every error names the problem and its line.

#include <gtest/gtest.h>

#include <string>

#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/io/body_model_yaml.hpp"
#include "support/input_error.hpp"
#include "twistmocap/io/error.hpp"

using namespace twistmocap;
using twistmocap::io::InputError;

namespace {

std::string error_of(const std::string& text) {
  return test::input_error_of([&] { io::parse_body_model(text, "body.yaml"); });
}

#define EXPECT_ERROR(text, where, what) EXPECT_INPUT_ERROR(error_of(text), where, what)

const std::string kConfig = std::string(TWISTMOCAP_TEST_DATA) + "/../../config/body/";

void expect_same_model(const BodyModel& a, const BodyModel& b) {
  EXPECT_EQ(a.subject, b.subject);
  EXPECT_DOUBLE_EQ(a.height_m, b.height_m);
  for (std::size_t j = 0; j < kJointCount; ++j) {
    EXPECT_EQ(a.joints[j].parent, b.joints[j].parent) << kJointNames[j];
    EXPECT_TRUE(a.joints[j].centre.isApprox(b.joints[j].centre, 1e-12) ||
                (a.joints[j].centre - b.joints[j].centre).norm() < 1e-12)
        << kJointNames[j];
    ASSERT_EQ(a.joints[j].dofs.size(), b.joints[j].dofs.size());
    EXPECT_EQ(a.order[j], b.order[j]);
  }
  for (std::size_t s = 0; s < kSegmentCount; ++s) {
    EXPECT_NEAR(a.segments[s].length_m, b.segments[s].length_m, 1e-12) << kSegmentNames[s];
    EXPECT_LT((a.segments[s].tip - b.segments[s].tip).norm(), 1e-12) << kSegmentNames[s];
  }
}

const char* kFull = R"(# a complete file
version: 1
subject: S07
height_m: 1.80
segment_lengths_m:
  left_upper_arm: 0.33
  right_thigh: 0.45
  head: 0.24
shoulder_width_m: 0.42
hip_width_m: 0.30
tree:
  waist: pelvis
  neck: torso
  left_shoulder: torso
  left_elbow: left_upper_arm
  left_wrist: left_forearm
  right_shoulder: torso
  right_elbow: right_upper_arm
  right_wrist: right_forearm
  left_hip: pelvis
  left_knee: left_thigh
  left_ankle: left_shank
  right_hip: pelvis
  right_knee: right_thigh
  right_ankle: right_shank
)";

}  // namespace

TEST(BodyModelYaml, FullFileEqualsDirectConstruction) {
  const BodyModel m = io::parse_body_model(kFull, "full.yaml");
  SegmentLengths L;
  L.length_m[index(SegmentId::LeftUpperArm)] = 0.33;
  L.length_m[index(SegmentId::RightThigh)] = 0.45;
  L.length_m[index(SegmentId::Head)] = 0.24;
  L.shoulder_width_m = 0.42;
  L.hip_width_m = 0.30;
  expect_same_model(m, make_body_model(1.80, L, "S07"));
  // And the values of the file, read back from the model.
  EXPECT_EQ(m.subject, "S07");
  EXPECT_DOUBLE_EQ(m.height_m, 1.80);
  EXPECT_DOUBLE_EQ(m.segment(SegmentId::LeftUpperArm).length_m, 0.33);
  EXPECT_DOUBLE_EQ(m.segment(SegmentId::RightThigh).length_m, 0.45);
  EXPECT_DOUBLE_EQ(m.segment(SegmentId::Head).length_m, 0.24);
  EXPECT_NEAR((m.joint(JointId::LeftShoulder).centre - m.joint(JointId::RightShoulder).centre).norm(), 0.42, 1e-12);
  EXPECT_NEAR((m.joint(JointId::LeftHip).centre - m.joint(JointId::RightHip).centre).norm(), 0.30, 1e-12);
  for (std::size_t j = 0; j < kJointCount; ++j) EXPECT_EQ(m.joints[j].parent, kJointParent[j]);
  EXPECT_FALSE(validate(m));
}

TEST(BodyModelYaml, HeightOnlyIsTheScaledModel) {
  expect_same_model(io::parse_body_model("height_m: 1.62\n", "h.yaml"), make_body_model(1.62));
}

TEST(BodyModelYaml, ShippedDefaultLoads) {
  const BodyModel m = io::load_body_model(kConfig + "default.yaml");
  expect_same_model(m, make_body_model(1.75, {}, "default"));
}

TEST(BodyModelYaml, JointCentreOverrideReMeasuresAdjacentSegments) {
  const BodyModel m = io::parse_body_model(
      "height_m: 1.75\n"
      "joint_centres_m:\n"
      "  left_knee: [0.02, 0.10, -0.45]\n"
      "  waist: [0.0, 0.0, 0.16]\n",
      "c.yaml");
  const Eigen::Vector3d knee(0.02, 0.10, -0.45);
  EXPECT_TRUE(m.joint(JointId::LeftKnee).centre.isApprox(knee, 1e-15));
  EXPECT_NEAR(m.segment(SegmentId::LeftThigh).length_m, (knee - m.joint(JointId::LeftHip).centre).norm(), 1e-12);
  EXPECT_TRUE((m.joint(JointId::LeftHip).centre + m.segment(SegmentId::LeftThigh).tip).isApprox(knee, 1e-12));
  EXPECT_TRUE((knee + m.segment(SegmentId::LeftShank).tip).isApprox(m.joint(JointId::LeftAnkle).centre, 1e-12));
  EXPECT_NEAR(m.segment(SegmentId::Pelvis).length_m, 0.16, 1e-12);
  EXPECT_TRUE((m.joint(JointId::Waist).centre + m.segment(SegmentId::Torso).tip).isApprox(m.joint(JointId::Neck).centre, 1e-12));
  // Untouched parts are as scaled.
  const BodyModel ref = make_body_model(1.75);
  EXPECT_DOUBLE_EQ(m.segment(SegmentId::RightThigh).length_m, ref.segment(SegmentId::RightThigh).length_m);
  EXPECT_DOUBLE_EQ(m.segment(SegmentId::LeftFoot).length_m, ref.segment(SegmentId::LeftFoot).length_m);
  EXPECT_FALSE(validate(m));
  EXPECT_ERROR("height_m: 1.75\njoint_centres_m:\n  left_knee: [0.0, 0.1]\n", "body.yaml:3", "three numbers");
  EXPECT_ERROR("height_m: 1.75\njoint_centres_m:\n  left_knee: [0.0, 0.1, x]\n", "body.yaml:3", "must be a number");
  EXPECT_ERROR("height_m: 1.75\njoint_centres_m:\n  left_kne: [0, 0, 0]\n", "body.yaml:3", "unknown joint 'left_kne'");
}

TEST(BodyModelYaml, ReparentedTreeIsAcceptedWhenRootedAtPelvis) {
  const BodyModel m = io::parse_body_model("height_m: 1.75\ntree:\n  neck: pelvis\n", "t.yaml");
  EXPECT_EQ(m.joint(JointId::Neck).parent, SegmentId::Pelvis);
  EXPECT_FALSE(validate(m));
}

TEST(BodyModelYaml, MalformedYaml) {
  EXPECT_ERROR("height_m: 1.75\nsegment_lengths_m:\n  left_thigh: [0.4\n", "body.yaml:", "malformed YAML");
  EXPECT_ERROR("height_m: 1.75\n  subject: x\n", "body.yaml:2", "malformed YAML");
  EXPECT_ERROR("", "body.yaml", "the file is empty");
  EXPECT_ERROR("- 1.75\n", "body.yaml:1", "must be a mapping");
}

TEST(BodyModelYaml, UnknownKeyTypoWithHint) {
  EXPECT_ERROR("subject: a\nheigth_m: 1.75\n", "body.yaml:2", "unknown key 'heigth_m'");
  EXPECT_ERROR("subject: a\nheigth_m: 1.75\n", "body.yaml:2", "did you mean 'height_m'");
  EXPECT_ERROR("height_m: 1.75\nsegment_length_m:\n  head: 0.2\n", "body.yaml:2", "did you mean 'segment_lengths_m'");
  EXPECT_ERROR("height_m: 1.75\nheight_m: 1.8\n", "body.yaml:2", "duplicate key 'height_m'");
}

TEST(BodyModelYaml, UnknownSegmentAndJointNames) {
  EXPECT_ERROR("height_m: 1.75\nsegment_lengths_m:\n  left_tigh: 0.4\n", "body.yaml:3", "unknown segment 'left_tigh'");
  EXPECT_ERROR("height_m: 1.75\nsegment_lengths_m:\n  left_tigh: 0.4\n", "body.yaml:3", "did you mean 'left_thigh'");
  EXPECT_ERROR("height_m: 1.75\ntree:\n  left_nee: left_thigh\n", "body.yaml:3", "unknown joint 'left_nee'");
  EXPECT_ERROR("height_m: 1.75\nsegment_lengths_m:\n  head: 0.2\n  head: 0.3\n", "body.yaml:4", "duplicate key 'head'");
}

TEST(BodyModelYaml, UnknownParent) {
  EXPECT_ERROR("height_m: 1.75\ntree:\n  neck: torso\n  left_knee: left_femur\n", "body.yaml:4",
               "unknown segment 'left_femur'");
  EXPECT_ERROR("height_m: 1.75\ntree:\n  left_knee:\n", "body.yaml:3", "needs a parent segment");
}

TEST(BodyModelYaml, CycleInTree) {
  // left_shoulder hangs from the left hand, which the wrist moves, … back to left_shoulder.
  const std::string t = "height_m: 1.75\ntree:\n  neck: torso\n  left_shoulder: left_hand\n";
  EXPECT_ERROR(t, "body.yaml:4", "cycle");
  EXPECT_ERROR(t, "body.yaml:4", "left_shoulder → left_hand → left_wrist");
  EXPECT_ERROR("height_m: 1.75\ntree:\n  left_elbow: left_forearm\n", "body.yaml:3", "own segment left_forearm");
  // Two entries forming a cycle between thigh and shank chains.
  EXPECT_ERROR("height_m: 1.75\ntree:\n  left_hip: left_shank\n  left_knee: left_thigh\n", "body.yaml:3", "cycle");
}

TEST(BodyModelYaml, NonPositiveLengths) {
  EXPECT_ERROR("height_m: 1.75\nsegment_lengths_m:\n  left_thigh: -0.4\n", "body.yaml:3", "must be > 0, got -0.4");
  EXPECT_ERROR("height_m: 1.75\nsegment_lengths_m:\n  left_thigh: 0\n", "body.yaml:3", "the length of left_thigh must be > 0");
  EXPECT_ERROR("height_m: 1.75\nhip_width_m: 0.0\n", "body.yaml:2", "hip_width_m must be > 0");
  EXPECT_ERROR("height_m: -1.75\n", "body.yaml:1", "height_m must be > 0");
  EXPECT_ERROR("height_m: 1.75\nsegment_lengths_m:\n  torso: 1.9\n", "body.yaml:3", "shorter than height_m");
}

TEST(BodyModelYaml, NonNumericValues) {
  EXPECT_ERROR("height_m: tall\n", "body.yaml:1", "height_m must be a number, got 'tall'");
  EXPECT_ERROR("height_m: 1.75m\n", "body.yaml:1", "must be a number, got '1.75m'");
  EXPECT_ERROR("height_m: .nan\n", "body.yaml:1", "must be a number");
  EXPECT_ERROR("height_m: 1.75\nshoulder_width_m: [0.4]\n", "body.yaml:2", "single value");
  EXPECT_ERROR("height_m:\nsubject: x\n", "body.yaml:1", "height_m must be a single value, got nothing");
  EXPECT_ERROR("height_m: 1.75\nsegment_lengths_m:\n  head: abc\n", "body.yaml:3", "the length of head must be a number");
  EXPECT_ERROR("height_m: 1.75\nsegment_lengths_m: 0.3\n", "body.yaml:2", "segment_lengths_m must be a mapping");
}

TEST(BodyModelYaml, MissingOrImplausibleHeight) {
  EXPECT_ERROR("subject: S01\nhip_width_m: 0.3\n", "body.yaml:1", "missing required key 'height_m'");
  EXPECT_ERROR("height_m: 175\n", "body.yaml:1", "must be in metres");
  EXPECT_ERROR("version: 3\nheight_m: 1.7\n", "body.yaml:1", "unsupported version 3");
}

TEST(BodyModelYaml, MissingFile) {
  try {
    io::load_body_model("/nonexistent/twistmocap/body.yaml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "/nonexistent/twistmocap/body.yaml");
  }
}
