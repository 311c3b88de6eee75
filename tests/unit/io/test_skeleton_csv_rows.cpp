// The full-row skeleton CSV reader (io/skeleton_csv.hpp): every written quantity reads back, a
// frame rebuilt from a row has the joint rotations of the original, and bad rows are file:line errors.

#include <gtest/gtest.h>

#include <string>

#include "support/input_error.hpp"
#include "twistmocap/io/error.hpp"
#include "twistmocap/io/skeleton_csv.hpp"
#include "unit/io/rajagopal_motion.hpp"

namespace twistmocap::io {
namespace {

TEST(SkeletonCsvRows, FramesReadBackExactly) {
  const BodyModel model = make_body_model(1.8);
  auto frames = test::known_frames(model, 30);
  frames[5].segments[index(SegmentId::LeftHand)].validity = Validity::InferredFromParent;
  frames[6].angle_validity[index(JointId::RightKnee)] = Validity::Invalid;
  const std::string text = format_skeleton_csv(frames, frames[3].stamp_ns);
  const auto rows = parse_skeleton_rows(text, "s.csv");
  ASSERT_EQ(rows.size(), frames.size());
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const SkeletonFrame f = skeleton_frame_from_row(rows[k]);
    const SkeletonFrame& o = frames[k];
    EXPECT_EQ(rows[k].calibration_phase, k <= 3);
    EXPECT_EQ(f.stamp_ns, o.stamp_ns);
    for (std::size_t s = 0; s < kSegmentCount; ++s) {
      EXPECT_EQ(f.segments[s].validity, o.segments[s].validity);
      EXPECT_LT((f.segments[s].world_T_segment.rotation() - o.segments[s].world_T_segment.rotation()).norm(), 1e-14);
      EXPECT_EQ(f.segments[s].world_T_segment.translation(), o.segments[s].world_T_segment.translation());
    }
    for (std::size_t j = 0; j < kJointCount; ++j) {
      EXPECT_LT(f.parent_R_child[j].angularDistance(o.parent_R_child[j]), 1e-13);
      EXPECT_EQ(f.joint_position[j], o.joint_position[j]);
      EXPECT_EQ(f.angle_validity[j], o.angle_validity[j]);
      const auto a = isb_joint(f.isb, static_cast<JointId>(j)), b = isb_joint(o.isb, static_cast<JointId>(j));
      EXPECT_EQ(a.deg, b.deg);
      EXPECT_EQ(a.gimbal_lock, b.gimbal_lock);
    }
    EXPECT_EQ(f.inter_segment.left_knee_deg, o.inter_segment.left_knee_deg);
    EXPECT_EQ(f.inter_segment.right_shoulder_deg, o.inter_segment.right_shoulder_deg);
  }
}

TEST(SkeletonCsvRows, ReadsALiveRecordingWithItsExtraColumns) {
  const BodyModel model = make_body_model(1.7);
  const auto frames = test::known_frames(model, 3);
  const SkeletonCsvColumns cols{.stream = true, .twist = true};
  std::string text = skeleton_csv_header(cols) + "\n";
  for (const auto& f : frames) {
    SkeletonCsvRow r = skeleton_csv_row(f, false);
    r.stream.fusion_state = "tracking";
    r.segments[2].stale = true;
    append_skeleton_csv_row(text, r, cols);
  }
  const auto rows = parse_skeleton_rows(text, "rec.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_TRUE(rows[1].segments[2].stale);
  EXPECT_FALSE(rows[1].segments[3].stale);
  EXPECT_NEAR(rows[2].joints[index(JointId::RightKnee)].twist_deg,
              frames[2].parent_R_child[index(JointId::RightKnee)].angularDistance(Eigen::Quaterniond::Identity()) * 180 / M_PI,
              1e-9);
}

TEST(SkeletonCsvRows, StampsIncreasePerSubjectInARecordingOfSeveral) {
  const BodyModel model = make_body_model(1.7);
  const auto frames = test::known_frames(model, 2);
  const SkeletonCsvColumns cols{.stream = true};
  std::string text = skeleton_csv_header(cols) + "\n";
  for (const auto& f : frames)
    for (std::uint32_t subject : {4u, 9u}) {  // both subjects at the same stamps
      SkeletonCsvRow r = skeleton_csv_row(f, false);
      r.stream.subject_id = subject;
      r.stream.frame_sequence = 100 + subject;
      append_skeleton_csv_row(text, r, cols);
    }
  const auto rows = parse_skeleton_rows(text, "two.csv");
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[1].stream.subject_id, 9u);
  EXPECT_EQ(rows[2].stream.subject_id, 4u);
  EXPECT_EQ(rows[3].stream.frame_sequence, 109u);
  // The same subject twice at one stamp is an error.
  std::string twice = skeleton_csv_header(cols) + "\n";
  for (int i = 0; i < 2; ++i) append_skeleton_csv_row(twice, skeleton_csv_row(frames[0], false), cols);
  EXPECT_INPUT_ERROR(test::input_error_of([&] { parse_skeleton_rows(twice, "two.csv"); }), "two.csv:3",
                     "is not after the previous frame's of subject 0");
}

TEST(SkeletonCsvRows, BadInputNamesFileAndLine) {
  const BodyModel model = make_body_model(1.7);
  const auto frames = test::known_frames(model, 3);
  const std::string good = format_skeleton_csv(frames, 0);
  // A validity code out of range on the third line.
  std::string bad = good;
  const auto line3 = bad.find('\n', bad.find('\n') + 1) + 1;
  const auto header = good.substr(0, good.find('\n'));
  // Column index of pelvis_validity in the header.
  std::size_t col = 0;
  for (std::size_t p = 0; p < header.find("pelvis_validity"); ++p) col += header[p] == ',';
  std::size_t at = line3;
  for (std::size_t c = 0; c < col; ++c) at = bad.find(',', at) + 1;
  bad.replace(at, 1, "7");
  EXPECT_INPUT_ERROR(test::input_error_of([&] { parse_skeleton_rows(bad, "s.csv"); }), "s.csv:3", "validity 7 is not 0, 1 or 2");
  // Missing a pose column.
  std::string missing = good;
  missing.replace(missing.find("torso_qx"), 8, "torso_QX");
  EXPECT_INPUT_ERROR(test::input_error_of([&] { parse_skeleton_rows(missing, "s.csv"); }), "s.csv:1", "missing column 'torso_qx'");
  // Stamps going backwards.
  std::string back = skeleton_csv_header() + "\n";
  append_skeleton_csv_row(back, frames[1], false);
  append_skeleton_csv_row(back, frames[0], false);
  EXPECT_INPUT_ERROR(test::input_error_of([&] { parse_skeleton_rows(back, "s.csv"); }), "s.csv:3", "is not after the previous frame's");
  EXPECT_THROW(parse_skeleton_rows(skeleton_csv_header() + "\n", "s.csv"), InputError);
}

}  // namespace
}  // namespace twistmocap::io
