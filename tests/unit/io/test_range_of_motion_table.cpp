// Range-of-motion summary files (io/range_of_motion_table.hpp): the JSON read by nlohmann::json and
// the CSV split here, both against the RangeOfMotion they were written from.

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "twistmocap/io/range_of_motion_table.hpp"
#include "unit/io/rajagopal_motion.hpp"

namespace twistmocap::io {
namespace {

RangeOfMotion example() {
  const BodyModel model = make_body_model(1.75);
  auto frames = test::known_frames(model, 80);
  frames[40].angle_validity[index(JointId::Neck)] = Validity::Invalid;
  return range_of_motion(frames, frames[9].stamp_ns);  // the first 10 frames: calibration
}

TEST(RangeOfMotionTable, JsonHasEveryAngleWithItsNumbers) {
  const RangeOfMotion rom = example();
  const auto j = nlohmann::json::parse(format_range_of_motion_json(rom));
  EXPECT_EQ(j.at("frames").get<std::size_t>(), 80u);
  EXPECT_EQ(j.at("trial_frames").get<std::size_t>(), 70u);
  EXPECT_NE(j.at("asymmetry").get<std::string>().find("max(range_left, range_right)"), std::string::npos);
  const auto& angles = j.at("angles");
  ASSERT_EQ(angles.size(), 42u);
  for (std::size_t i = 0; i < angles.size(); ++i) {
    const auto& a = angles[i];
    const AngleRangeOfMotion& r = rom.angles[i];
    EXPECT_EQ(a.at("joint").get<std::string>(), std::string(name(r.joint)));
    EXPECT_EQ(a.at("angle").get<std::string>(), std::string(r.angle));
    EXPECT_EQ(a.at("frames").get<std::size_t>(), r.frames);
    EXPECT_DOUBLE_EQ(a.at("min_deg").get<double>(), r.min_deg);
    EXPECT_DOUBLE_EQ(a.at("max_deg").get<double>(), r.max_deg);
    EXPECT_DOUBLE_EQ(a.at("range_deg").get<double>(), r.range_deg);
    if (std::isnan(r.asymmetry_pct)) EXPECT_TRUE(a.at("asymmetry_pct").is_null());
    else EXPECT_DOUBLE_EQ(a.at("asymmetry_pct").get<double>(), r.asymmetry_pct);
    if (r.plane == AnglePlane::None) EXPECT_TRUE(a.at("plane").is_null());
    else EXPECT_EQ(a.at("plane").get<std::string>(), std::string(to_string(r.plane)));
  }
  EXPECT_EQ(angles[3 * index(JointId::LeftKnee)].at("side"), "left");
  EXPECT_EQ(angles[3 * index(JointId::Neck)].at("side"), "midline");
  EXPECT_EQ(angles[3 * index(JointId::Neck)].at("frames"), 69);
  // The known motion moves the knees through ranges of tens of degrees.
  EXPECT_GT(angles[3 * index(JointId::RightKnee)].at("range_deg").get<double>(), 60.0);
}

TEST(RangeOfMotionTable, CsvHasOneLinePerAngle) {
  const RangeOfMotion rom = example();
  std::istringstream in(format_range_of_motion_csv(rom));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "joint,side,angle,plane,frames,min_deg,max_deg,range_deg,asymmetry_pct");
  std::size_t i = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    if (line.back() == ',') f.emplace_back();
    ASSERT_EQ(f.size(), 9u) << line;
    ASSERT_LT(i, rom.angles.size());
    const AngleRangeOfMotion& r = rom.angles[i];
    EXPECT_EQ(f[0], std::string(name(r.joint)));
    EXPECT_EQ(f[2], std::string(r.angle));
    EXPECT_EQ(std::stod(f[6]), r.max_deg);
    EXPECT_EQ(std::stod(f[7]), r.range_deg);
    if (std::isnan(r.asymmetry_pct)) EXPECT_EQ(f[8], "nan");
    else EXPECT_EQ(std::stod(f[8]), r.asymmetry_pct);
    ++i;
  }
  EXPECT_EQ(i, 42u);
}

}  // namespace
}  // namespace twistmocap::io
