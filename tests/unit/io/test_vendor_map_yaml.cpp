// The vendor map: which file / sensor / column is which segment, OpenSense's <body>_imu names
// built in, errors at file:line, and the matching of real sample names.

#include <gtest/gtest.h>

#include "twistmocap/io/error.hpp"
#include "twistmocap/io/vendor_map_yaml.hpp"

namespace twistmocap::io {
namespace {

VendorSensor sensor(const std::string& name, const std::string& file, std::int64_t t0 = 0) {
  VendorSensor s;
  s.name = name;
  s.file = file;
  s.orientation = QuaternionStream{0, {t0, t0 + 10}, {Eigen::Quaterniond::Identity(), Eigen::Quaterniond::Identity()}};
  return s;
}

VendorRecording recording(std::vector<VendorSensor> s) {
  VendorRecording r;
  r.sensors = std::move(s);
  return r;
}

TEST(VendorMap, OpenSenseBodyNamesAreUnderstoodWithoutAMap) {
  EXPECT_EQ(segment_from_body_name("pelvis_imu"), SegmentId::Pelvis);
  EXPECT_EQ(segment_from_body_name("torso_imu"), SegmentId::Torso);
  EXPECT_EQ(segment_from_body_name("femur_r_imu"), SegmentId::RightThigh);
  EXPECT_EQ(segment_from_body_name("tibia_l_imu"), SegmentId::LeftShank);
  EXPECT_EQ(segment_from_body_name("calcn_r_imu"), SegmentId::RightFoot);
  EXPECT_EQ(segment_from_body_name("humerus_l_imu"), SegmentId::LeftUpperArm);
  EXPECT_EQ(segment_from_body_name("radius_r_imu"), SegmentId::RightForearm);
  EXPECT_EQ(segment_from_body_name("hand_r_imu"), SegmentId::RightHand);
  EXPECT_EQ(segment_from_body_name("left_thigh"), SegmentId::LeftThigh);
  EXPECT_FALSE(segment_from_body_name("femur_x_imu"));

  const auto vs = map_vendor_sensors({recording({sensor("torso_imu", "a.sto"), sensor("femur_r_imu", "a.sto"),
                                                 sensor("mystery", "a.sto")})},
                                     nullptr);
  EXPECT_EQ(vs.map.size(), 2u);
  EXPECT_EQ(vs.map.segment_of(1), SegmentId::Torso);
  EXPECT_EQ(vs.map.segment_of(2), SegmentId::RightThigh);
  ASSERT_EQ(vs.unmapped.size(), 1u);
  EXPECT_EQ(vs.orientation.size(), 2u);
  EXPECT_EQ(vs.orientation[1].sensor, 2u);
}

TEST(VendorMap, KeysMatchFileNamePrefixesDeviceIdsAndLabelsAndStampsStartAtZero) {
  const VendorMap m = parse_vendor_map("version: 1\nsensors:\n  Pelvis: pelvis\n  LFemur: femur_l\n  00B421AF: right_shank\n"
                                       "  Upper: right_upper_arm\n",
                                       "m.yaml");
  ASSERT_EQ(m.entries.size(), 4u);
  EXPECT_EQ(m.entries[1].segment, SegmentId::LeftThigh);
  EXPECT_EQ(m.entries[1].line, 4);
  const auto vs = map_vendor_sensors({recording({sensor("Yao", "/d/Pelvis_20210820_202113_836.csv", 5000)}),
                                      recording({sensor("zdt", "/d/lfemur_20210820.csv", 7000)}),
                                      recording({sensor("00B421AF", "/d/MT_012005D6_031-000_00B421AF.txt", 9000)}),
                                      recording({sensor("Upper", "/d/imuData01.csv", 6000)})},
                                     &m);
  EXPECT_EQ(vs.map.segment_of(1), SegmentId::Pelvis);
  EXPECT_EQ(vs.map.segment_of(2), SegmentId::LeftThigh);  // keys compare case-insensitively
  EXPECT_EQ(vs.map.segment_of(3), SegmentId::RightShank);
  EXPECT_EQ(vs.map.segment_of(4), SegmentId::RightUpperArm);
  EXPECT_EQ(vs.t0_ns, 5000);
  EXPECT_EQ(vs.orientation[0].t_ns.front(), 0);
  EXPECT_EQ(vs.orientation[1].t_ns.front(), 2000);
  EXPECT_EQ(vs.orientation[2].t_ns.front(), 4000);
}

void expect_error(const std::string& yaml, const std::string& where, const std::string& what) {
  try {
    parse_vendor_map(yaml, "m.yaml");
    ADD_FAILURE() << "no error for:\n" << yaml;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), where) << e.what();
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(VendorMap, ErrorsNameTheLine) {
  expect_error("sensors:\n  Pelvis: pelvis\n  LFemur: left_thig\n", "m.yaml:3", "did you mean 'left_thigh'");
  expect_error("sensors:\n  Pelvis: pelvis\n  pelvis: torso\n", "m.yaml:3", "duplicate sensor 'pelvis' (first given on line 2)");
  expect_error("sensors:\n  A: pelvis\n  B: pelvis_imu\n", "m.yaml:3", "segment pelvis already has a sensor (line 2)");
  expect_error("sensor:\n  A: pelvis\n", "m.yaml:1", "unknown key 'sensor'");
  expect_error("version: 2\nsensors:\n  A: pelvis\n", "m.yaml:1", "unsupported version");
  expect_error("sensors:\n", "m.yaml:1", "empty");
  expect_error("sensors: [a, b\n", "m.yaml:2", "malformed YAML");
  expect_error("", "m.yaml", "the file is empty");
}

TEST(VendorMap, AmbiguousOrDoubleAssignmentsAreErrors) {
  const VendorMap m = parse_vendor_map("sensors:\n  MT: pelvis\n", "m.yaml");
  try {
    map_vendor_sensors({recording({sensor("00B421AF", "MT_0_00B421AF.txt")}), recording({sensor("00B4227B", "MT_0_00B4227B.txt")})},
                       &m);
    ADD_FAILURE() << "a key matching two files";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "m.yaml:2");
    EXPECT_NE(std::string(e.what()).find("matches two sensors"), std::string::npos) << e.what();
  }
  EXPECT_THROW(map_vendor_sensors({recording({sensor("pelvis_imu", "a.sto"), sensor("pelvis", "a.sto")})}, nullptr),
               InputError);
}

}  // namespace
}  // namespace twistmocap::io
