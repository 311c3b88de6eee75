// OpenSim .mot and OpenSense .sto exports (io/opensim_mot.hpp, io/opensense_sto.hpp), read by a
// parser written here from OpenSim's description of its storage files (a header of free text and
// key=value lines up to `endheader`, then one tab-separated line of column labels, then one row
// of tab-separated numbers per time), not by the writers' code. Values are checked against a
// motion with known coordinates (rajagopal_motion.hpp).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "twistmocap/io/opensense_sto.hpp"
#include "twistmocap/io/opensim_mot.hpp"
#include "unit/io/rajagopal_motion.hpp"

namespace twistmocap::io {
namespace {

struct StorageFile {
  std::vector<std::string> free_lines;          // header lines without '='
  std::map<std::string, std::string> header;    // key=value lines
  std::vector<std::string> labels;
  std::vector<std::vector<std::string>> cells;  // rows × columns, as text
};

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : s) {
    if (ch == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  out.push_back(cur);
  return out;
}

StorageFile parse_storage(const std::string& text) {
  StorageFile f;
  std::istringstream in(text);
  std::string line;
  bool ended = false;
  while (std::getline(in, line)) {
    EXPECT_EQ(line.find('\r'), std::string::npos);
    if (line == "endheader") {
      ended = true;
      break;
    }
    const auto eq = line.find('=');
    if (eq == std::string::npos) f.free_lines.push_back(line);
    else f.header[line.substr(0, eq)] = line.substr(eq + 1);
  }
  EXPECT_TRUE(ended) << "no endheader line";
  if (!std::getline(in, line)) return f;
  f.labels = split(line, '\t');
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    f.cells.push_back(split(line, '\t'));
    EXPECT_EQ(f.cells.back().size(), f.labels.size()) << "row " << f.cells.size();
  }
  return f;
}

double number(const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  EXPECT_TRUE(end && *end == '\0' && !s.empty()) << "'" << s << "' is not a number";
  return v;
}

double column(const StorageFile& f, std::size_t row, const std::string& label) {
  for (std::size_t c = 0; c < f.labels.size(); ++c)
    if (f.labels[c] == label) return number(f.cells[row][c]);
  ADD_FAILURE() << "no column " << label;
  return NAN;
}

constexpr int kFrames = 120;

TEST(OpenSimMot, HeaderAndColumnsFollowTheStorageFormat) {
  const BodyModel model = make_body_model(1.75);
  const auto frames = test::known_frames(model, kFrames);
  const StorageFile f = parse_storage(format_opensim_mot(frames));
  ASSERT_FALSE(f.free_lines.empty());
  EXPECT_EQ(f.free_lines.front(), "Coordinates");
  EXPECT_EQ(f.header.at("version"), "1");
  EXPECT_EQ(f.header.at("inDegrees"), "yes");
  EXPECT_EQ(f.header.at("nRows"), std::to_string(kFrames));
  EXPECT_EQ(f.header.at("nColumns"), std::to_string(f.labels.size()));
  EXPECT_EQ(f.cells.size(), static_cast<std::size_t>(kFrames));
  ASSERT_FALSE(f.labels.empty());
  EXPECT_EQ(f.labels.front(), "time");
  // Every coordinate of the known motion, and nothing else (no mtp: we have no toes).
  const std::set<std::string> labels(f.labels.begin() + 1, f.labels.end());
  std::set<std::string> expected;
  for (const auto& [name, v] : test::known_coordinates(0, kFrames)) expected.insert(name);
  EXPECT_EQ(labels, expected);
  EXPECT_EQ(labels.size(), 35u);
  for (std::size_t r = 0; r < f.cells.size(); ++r)
    EXPECT_NEAR(column(f, r, "time"), 0.025 * static_cast<double>(r + 1), 1e-12);
}

TEST(OpenSimMot, CoordinatesEqualTheKnownMotion) {
  const BodyModel model = make_body_model(1.75);
  const auto frames = test::known_frames(model, kFrames);
  const StorageFile f = parse_storage(format_opensim_mot(frames));
  ASSERT_EQ(f.cells.size(), static_cast<std::size_t>(kFrames));
  double worst_deg = 0.0, worst_m = 0.0;
  for (int k = 0; k < kFrames; ++k)
    for (const auto& [name, truth] : test::known_coordinates(k, kFrames)) {
      const double v = column(f, static_cast<std::size_t>(k), name);
      const double err = std::abs(v - truth);
      if (name.rfind("pelvis_t", 0) == 0 && name.size() == 9) worst_m = std::max(worst_m, err);
      else worst_deg = std::max(worst_deg, err);
      ASSERT_NEAR(v, truth, 1e-8) << name << " at frame " << k;
    }
  RecordProperty("worst_deg", std::to_string(worst_deg));
  EXPECT_LT(worst_m, 1e-10);
}

TEST(OpenSimMot, SignsOfSinglePoses) {
  // One coordinate at a time, with the expected sign spelled out anatomically in our axes.
  const BodyModel model = make_body_model(1.75);
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(), z = Eigen::Vector3d::UnitZ();
  struct Case {
    JointId joint;
    Eigen::Vector3d axis;  // our axes, right-hand rule
    double deg;
    const char* coordinate;
    double expected;
  };
  const Case cases[] = {
      {JointId::RightKnee, y, 30, "knee_angle_r", 30},        // +y turns the shank's end backwards: flexion
      {JointId::LeftKnee, y, 30, "knee_angle_l", 30},
      {JointId::RightHip, -y, 25, "hip_flexion_r", 25},       // thigh forwards
      {JointId::RightHip, x, 10, "hip_adduction_r", 10},      // +x moves the right foot left: adduction
      {JointId::LeftHip, -x, 10, "hip_adduction_l", 10},      // the left foot right: adduction
      {JointId::RightHip, z, 15, "hip_rotation_r", 15},       // toes turn left (medially): internal
      {JointId::LeftHip, -z, 15, "hip_rotation_l", 15},
      {JointId::Waist, -y, 20, "lumbar_extension", 20},       // thorax tilts backwards: extension
      {JointId::Waist, x, 12, "lumbar_bending", 12},          // top to the right
      {JointId::Waist, z, 9, "lumbar_rotation", 9},           // turned left
      {JointId::RightShoulder, -y, 40, "arm_flex_r", 40},     // arm forwards
      {JointId::RightShoulder, -x, 50, "arm_add_r", -50},     // right arm out sideways: abduction, negative
      {JointId::LeftShoulder, x, 50, "arm_add_l", -50},
      {JointId::RightShoulder, -x, 90, "arm_add_r", -90},     // T-pose: the Z-X-Y singularity,
      {JointId::RightShoulder, -x, 90, "arm_flex_r", 0},      // split by the lock convention
      {JointId::RightShoulder, -x, 90, "arm_rot_r", 0},
      {JointId::LeftElbow, z, 30, "pro_sup_l", -30},          // +z turns the left palm outwards: supination
      {JointId::RightElbow, z, 30, "pro_sup_r", 30},          // and the right palm inwards: pronation
      {JointId::RightWrist, -y, 20, "wrist_flex_r", 20},      // palm (forwards) side: palmar flexion
      {JointId::RightWrist, x, 10, "wrist_dev_r", 10},        // towards the midline (ulna): ulnar
      {JointId::RightAnkle, x, 8, "subtalar_angle_r", 8},     // sole turns medially: inversion
      {JointId::RightElbow, -y, 80, "elbow_flex_r", 80},
      {JointId::RightAnkle, -y, 10, "ankle_angle_r", 10},     // toes up
  };
  for (const Case& c : cases) {
    BodyState st = BodyState::reference();
    st.parent_R_child[index(c.joint)] = Eigen::Quaterniond(Eigen::AngleAxisd(c.deg * M_PI / 180.0, c.axis));
    const std::vector<SkeletonFrame> frames{truth_frame(model, st, 0)};
    const StorageFile f = parse_storage(format_opensim_mot(frames));
    EXPECT_NEAR(column(f, 0, c.coordinate), c.expected, 1e-9) << c.coordinate;
  }
}

TEST(OpenSimMot, UnmeasuredCoordinatesAreLeftOutOrNaN) {
  const BodyModel model = make_body_model(1.75);
  auto frames = test::known_frames(model, 10);
  // A lower-body recording: the arms are never measured.
  for (auto& f : frames)
    for (JointId j : {JointId::LeftShoulder, JointId::LeftElbow, JointId::LeftWrist, JointId::RightShoulder,
                      JointId::RightElbow, JointId::RightWrist})
      f.angle_validity[index(j)] = Validity::InferredFromParent;
  frames[3].angle_validity[index(JointId::RightKnee)] = Validity::Invalid;
  const StorageFile f = parse_storage(format_opensim_mot(frames));
  for (const auto& l : f.labels) {
    EXPECT_EQ(l.find("arm_"), std::string::npos) << l;
    EXPECT_EQ(l.find("elbow"), std::string::npos) << l;
    EXPECT_EQ(l.find("wrist"), std::string::npos) << l;
  }
  EXPECT_EQ(f.labels.size(), 1u + 21u);
  EXPECT_TRUE(std::isnan(column(f, 3, "knee_angle_r")));
  EXPECT_FALSE(std::isnan(column(f, 2, "knee_angle_r")));
  EXPECT_FALSE(std::isnan(column(f, 3, "knee_angle_l")));
}

TEST(OpenSenseSto, HeaderAndColumnsAreOpenSensesInputFormat) {
  const BodyModel model = make_body_model(1.75);
  const auto frames = test::known_frames(model, kFrames);
  const StorageFile f = parse_storage(format_opensense_sto(frames));
  EXPECT_EQ(f.header.at("DataType"), "Quaternion");
  EXPECT_EQ(f.header.at("version"), "3");
  EXPECT_EQ(f.header.at("OpenSimVersion"), "4.1");
  EXPECT_NEAR(number(f.header.at("DataRate")), 40.0, 1e-9);
  EXPECT_TRUE(f.free_lines.empty());
  ASSERT_EQ(f.cells.size(), static_cast<std::size_t>(kFrames));
  const std::vector<std::string> expected = {"time",      "pelvis_imu",  "torso_imu",  "humerus_l_imu", "radius_l_imu",
                                             "hand_l_imu", "humerus_r_imu", "radius_r_imu", "hand_r_imu", "femur_l_imu",
                                             "tibia_l_imu", "calcn_l_imu", "femur_r_imu", "tibia_r_imu", "calcn_r_imu"};
  EXPECT_EQ(f.labels, expected);
}

TEST(OpenSenseSto, OrientationsAreTheModelBodiesInOpenSimGround) {
  const BodyModel model = make_body_model(1.75);
  const auto frames = test::known_frames(model, kFrames);
  const StorageFile f = parse_storage(format_opensense_sto(frames));
  ASSERT_EQ(f.cells.size(), static_cast<std::size_t>(kFrames));
  for (int k = 0; k < kFrames; ++k) {
    const test::ModelPose m = test::model_pose(test::known_coordinates(k, kFrames));
    EXPECT_NEAR(number(f.cells[static_cast<std::size_t>(k)][0]), 0.025 * (k + 1), 1e-12);
    for (std::size_t c = 1; c < f.labels.size(); ++c) {
      const std::vector<std::string> q = split(f.cells[static_cast<std::size_t>(k)][c], ',');
      ASSERT_EQ(q.size(), 4u) << f.labels[c];
      const Eigen::Quaterniond quat(number(q[0]), number(q[1]), number(q[2]), number(q[3]));  // w, x, y, z
      EXPECT_NEAR(quat.norm(), 1.0, 1e-12);
      const std::string body = f.labels[c].substr(0, f.labels[c].size() - 4);
      const Eigen::Matrix3d truth = m.ground_R.at(body);
      EXPECT_LT((quat.toRotationMatrix() - truth).norm(), 1e-10) << body << " frame " << k;
    }
  }
}

// The parser above on a real OpenSense orientation file (the shared Xsens sample, when present:
// ../shared/data beside the project, or $TWISTMOCAP_SHARED_DATA): it reads it, and our file has the
// same header keys, label form and cell form.
TEST(OpenSenseSto, TheTestsParserReadsOpenSensesOwnSampleLikeOurs) {
  const char* env = std::getenv("TWISTMOCAP_SHARED_DATA");
  const std::string path = std::string(env ? env : TWISTMOCAP_SHARED_DATA) +
                           "/imu/opensense/MT_012005D6_009-quaternions_calibration_trial_Facing_negX.sto";
  std::ifstream in(path);
  if (!in) GTEST_SKIP() << "no OpenSense sample at " << path;
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const StorageFile sample = parse_storage(text);
  const BodyModel model = make_body_model(1.75);
  const StorageFile ours = parse_storage(format_opensense_sto(test::known_frames(model, 10)));
  std::set<std::string> sample_keys, our_keys;
  for (const auto& [k, v] : sample.header) sample_keys.insert(k);
  for (const auto& [k, v] : ours.header) our_keys.insert(k);
  EXPECT_EQ(our_keys, sample_keys);
  EXPECT_EQ(ours.header.at("DataType"), sample.header.at("DataType"));
  EXPECT_EQ(ours.header.at("version"), sample.header.at("version"));
  EXPECT_EQ(ours.header.at("OpenSimVersion"), sample.header.at("OpenSimVersion"));
  ASSERT_FALSE(sample.cells.empty());
  EXPECT_EQ(sample.labels.front(), "time");
  for (std::size_t c = 1; c < sample.labels.size(); ++c) {
    EXPECT_EQ(sample.labels[c].substr(sample.labels[c].size() - 4), "_imu");
    const std::vector<std::string> q = split(sample.cells[0][c], ',');
    ASSERT_EQ(q.size(), 4u);
    EXPECT_NEAR(Eigen::Vector4d(number(q[0]), number(q[1]), number(q[2]), number(q[3])).norm(), 1.0, 1e-6);
  }
  // The sample's bodies are among ours (the lower body and the torso of Rajagopal).
  const std::set<std::string> our_labels(ours.labels.begin(), ours.labels.end());
  for (const auto& l : sample.labels) EXPECT_TRUE(our_labels.count(l)) << l;
}

TEST(OpenSenseSto, NPoseIsIdentityAndYIsUp) {
  // Standing in the N-pose facing our +x: every IMU reads identity, OpenSim's default pose.
  const BodyModel model = make_body_model(1.75);
  BodyState st = BodyState::reference();
  const std::vector<SkeletonFrame> frames{truth_frame(model, st, 0)};
  const StorageFile f = parse_storage(format_opensense_sto(frames));
  for (std::size_t c = 1; c < f.labels.size(); ++c) EXPECT_EQ(f.cells[0][c], "1,0,0,0") << f.labels[c];
  // Facing our +y (left of the lab x): a turn of +90° about the vertical, OpenSim's +Y.
  st.world_T_root = SE3(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix(), Eigen::Vector3d::Zero());
  const StorageFile g = parse_storage(format_opensense_sto(std::vector<SkeletonFrame>{truth_frame(model, st, 0)}));
  const std::vector<std::string> q = split(g.cells[0][1], ',');
  EXPECT_NEAR(number(q[0]), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(number(q[2]), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(number(q[1]), 0.0, 1e-12);
  EXPECT_NEAR(number(q[3]), 0.0, 1e-12);
}

}  // namespace
}  // namespace twistmocap::io
