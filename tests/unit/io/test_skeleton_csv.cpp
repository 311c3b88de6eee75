// The one skeleton-CSV writer (io/skeleton_csv.hpp): the offline columns, the optional stream and
// twist groups of a live recording, and a recording read back by the evaluation's reader.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "twistmocap/core/angles/joint_angles.hpp"
#include "twistmocap/core/kinematics/anthropometry.hpp"
#include "twistmocap/core/pipeline/offline_pipeline.hpp"
#include "twistmocap/core/sim/motion.hpp"
#include "twistmocap/io/csv.hpp"
#include "twistmocap/io/skeleton_csv.hpp"

namespace twistmocap::io {
namespace {

std::size_t count_columns(const std::string& header) {
  return static_cast<std::size_t>(std::count(header.begin(), header.end(), ',')) + 1;
}

SkeletonFrame posed_frame(std::int64_t stamp_ns) {
  IsbAngles a;
  a.right_knee.flexion_deg = 40.0;
  a.left_elbow.flexion_deg = 75.0;
  BodyState st = BodyState::reference();
  st.parent_R_child = isb_pose(a);
  return truth_frame(make_body_model(1.7), st, stamp_ns);
}

TEST(SkeletonCsv, OptionalGroupsAddTheirColumnsOnly) {
  const std::size_t offline = 2 + 15 * 8 + 14 * 3 + 14 * 5 + 6;  // docs/file-formats.md: 238
  EXPECT_EQ(count_columns(skeleton_csv_header()), offline);
  EXPECT_EQ(count_columns(skeleton_csv_header({.stream = true})), offline + 8 + 15);
  EXPECT_EQ(count_columns(skeleton_csv_header({.twist = true})), offline + 14);
  const std::string rec = skeleton_csv_header({.stream = true, .twist = true});
  EXPECT_EQ(rec.rfind("t_ns,calibration_phase,subject_id,source_id,frame_sequence,first_sample_publish_stamp_ns,"
                      "fusion_publish_stamp_ns,receive_ns,latency_ns,fusion_state,pelvis_qw,",
                      0),
            0u);
  EXPECT_NE(rec.find(",pelvis_validity,pelvis_stale,"), std::string::npos);
  EXPECT_NE(rec.find(",right_knee_angle_validity,right_knee_twist_deg,"), std::string::npos);
  EXPECT_EQ(skeleton_csv_header().find("_stale"), std::string::npos);
  EXPECT_EQ(skeleton_csv_header().find("_twist_deg"), std::string::npos);
}

TEST(SkeletonCsv, FrameRowIsTheOfflineLineOfTheFrame) {
  const SkeletonFrame f = posed_frame(25'000'000);
  std::string by_frame, by_row;
  append_skeleton_csv_row(by_frame, f, true);
  append_skeleton_csv_row(by_row, skeleton_csv_row(f, true));
  EXPECT_EQ(by_frame, by_row);
  CsvReader r(skeleton_csv_header() + "\n" + by_frame, "f.csv");
  ASSERT_TRUE(r.next());
  EXPECT_EQ(r.integer(r.require("t_ns")), 25'000'000);
  EXPECT_EQ(r.integer(r.require("calibration_phase")), 1);
  EXPECT_NEAR(r.number(r.require("right_knee_flexion_deg")), 40.0, 1e-9);
  EXPECT_NEAR(r.number(r.require("left_elbow_flexion_deg")), 75.0, 1e-9);
  EXPECT_EQ(r.integer(r.require("right_knee_angle_validity")), 0);
  const Eigen::Vector3d knee = f.joint_position[index(JointId::RightKnee)];
  EXPECT_EQ(r.number(r.require("right_knee_z_m")), knee.z());  // exact: shortest round-trip text
  EXPECT_FALSE(r.next());
}

TEST(SkeletonCsv, RecordingHasStreamFieldsTwistAndReadsBackAsAngles) {
  const SkeletonCsvColumns rec{.stream = true, .twist = true};
  SkeletonCsvRow row = skeleton_csv_row(posed_frame(50'000'000), false);
  row.stream = {7, 2, 41, 1'000'000'000, 1'004'000'000, 1'006'500'000, "tracking"};
  row.segments[index(SegmentId::LeftShank)].stale = true;
  row.joints[index(JointId::LeftElbow)].angle_validity = Validity::Invalid;
  // The twist angle of a single-axis joint rotation is that rotation's angle.
  EXPECT_NEAR(row.joints[index(JointId::RightKnee)].twist_deg, 40.0, 1e-9);
  EXPECT_NEAR(row.joints[index(JointId::Waist)].twist_deg, 0.0, 1e-9);

  std::string text = skeleton_csv_header(rec) + "\n";
  append_skeleton_csv_row(text, row, rec);
  CsvReader r(text, "rec.csv");
  ASSERT_TRUE(r.next());
  EXPECT_EQ(r.integer(r.require("subject_id")), 7);
  EXPECT_EQ(r.integer(r.require("source_id")), 2);
  EXPECT_EQ(r.integer(r.require("frame_sequence")), 41);
  EXPECT_EQ(r.integer(r.require("receive_ns")), 1'006'500'000);
  EXPECT_EQ(r.integer(r.require("latency_ns")), 6'500'000);
  EXPECT_EQ(r.field(r.require("fusion_state")), "tracking");
  EXPECT_EQ(r.integer(r.require("left_shank_stale")), 1);
  EXPECT_EQ(r.integer(r.require("right_shank_stale")), 0);
  EXPECT_NEAR(r.number(r.require("right_knee_twist_deg")), 40.0, 1e-9);
  EXPECT_NEAR(r.number(r.require("right_knee_inter_segment_deg")), 40.0, 1e-9);

  // `evaluate` reads a recording like any skeleton CSV; invalid angles become NaN.
  const AngleTable t = parse_skeleton_angles(text, "rec.csv");
  ASSERT_EQ(t.t_ns.size(), 1u);
  EXPECT_EQ(t.t_ns[0], 50'000'000);
  EXPECT_FALSE(t.calibration_phase[0]);
  const auto& cols = skeleton_angle_columns();
  for (std::size_t c = 0; c < cols.size(); ++c) {
    if (cols[c].name == "right_knee_flexion_deg") {
      EXPECT_NEAR(t.values[c][0], 40.0, 1e-9);
    }
    if (cols[c].name == "left_elbow_flexion_deg") {
      EXPECT_TRUE(std::isnan(t.values[c][0]));
    }
  }
}

}  // namespace
}  // namespace twistmocap::io
