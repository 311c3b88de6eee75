// The fusion's calibration state file: exact round trip, atomic replacement, and every kind of
// malformed file refused with its line (a restarted fusion warns and ignores it, never crashes).
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "twistmocap/io/calibration_state.hpp"
#include "twistmocap/io/error.hpp"

namespace twistmocap::io {
namespace {

namespace fs = std::filesystem;

CalibrationState sample_state() {
  CalibrationState s;
  s.subject_id = 3;
  s.source_id = 7;
  s.sequence_number = 2;
  s.stamp_ns = 1'766'412'345'123'456'789;
  s.start = CalibrationStart::Auto;
  for (std::size_t k : {0u, 4u, 14u}) {
    SensorCalibration c;
    c.sensor = static_cast<SensorId>(k + 1);
    // Values with full 53-bit mantissas: a %.15g writer would not round-trip them.
    c.sensor_R_segment = Eigen::Quaterniond(Eigen::AngleAxisd(0.1 + k / 3.0, Eigen::Vector3d(1, 2, 3).normalized()));
    c.world_R_earth = Eigen::Quaterniond(Eigen::AngleAxisd(-0.7 + k / 7.0, Eigen::Vector3d::UnitZ()));
    s.calibration.segments[k] = c;
  }
  return s;
}

bool same(const CalibrationState& a, const CalibrationState& b) {
  if (a.subject_id != b.subject_id || a.source_id != b.source_id || a.sequence_number != b.sequence_number ||
      a.stamp_ns != b.stamp_ns || a.start != b.start)
    return false;
  for (std::size_t k = 0; k < kSegmentCount; ++k) {
    const auto &x = a.calibration.segments[k], &y = b.calibration.segments[k];
    if (x.has_value() != y.has_value()) return false;
    if (x && (x->sensor != y->sensor || x->sensor_R_segment.coeffs() != y->sensor_R_segment.coeffs() ||
              x->world_R_earth.coeffs() != y->world_R_earth.coeffs()))
      return false;  // bit-exact
  }
  return true;
}

class StateDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("twistmocap_state_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void put(const std::string& name, const std::string& text) {
    fs::create_directories(dir_);
    std::ofstream(dir_ / name) << text;
  }
  fs::path dir_;
};

TEST(CalibrationState, TextRoundTripIsBitExact) {
  const CalibrationState s = sample_state();
  const CalibrationState back = parse_calibration_state(format_calibration_state(s), "x");
  EXPECT_TRUE(same(s, back));
  // Control: the comparison sees a one-ulp change.
  CalibrationState t = s;
  t.calibration.segments[4]->sensor_R_segment.x() = std::nextafter(t.calibration.segments[4]->sensor_R_segment.x(), 1.0);
  EXPECT_FALSE(same(t, back));
  for (auto start : {std::optional<CalibrationStart>{}, std::optional{CalibrationStart::TPose},
                     std::optional{CalibrationStart::NPose}}) {
    t = s;
    t.start = start;
    EXPECT_EQ(parse_calibration_state(format_calibration_state(t), "x").start, start);
  }
}

TEST_F(StateDir, WriteThenReadEveryFileAndReplaceAtomically) {
  EXPECT_TRUE(read_calibration_states(dir_).states.empty());  // no dir yet: first start, no warning
  EXPECT_TRUE(read_calibration_states(dir_).warnings.empty());
  CalibrationState a = sample_state(), b = sample_state();
  b.subject_id = 12;
  write_calibration_state(dir_, a);
  write_calibration_state(dir_, b);
  a.sequence_number = 3;  // a newer calibration replaces the file
  write_calibration_state(dir_, a);
  const auto loaded = read_calibration_states(dir_);
  EXPECT_TRUE(loaded.warnings.empty());
  ASSERT_EQ(loaded.states.size(), 2u);
  EXPECT_TRUE(same(loaded.states[0], a));
  EXPECT_TRUE(same(loaded.states[1], b));
  EXPECT_EQ(calibration_state_path(dir_, 12).filename(), "subject_12.calibration");
  for (const auto& e : fs::directory_iterator(dir_)) EXPECT_EQ(e.path().extension(), ".calibration") << e.path();
}

TEST_F(StateDir, MalformedFilesAreSkippedWithAWarningAndTheGoodOnesKept) {
  write_calibration_state(dir_, sample_state());  // subject 3
  const std::string good = format_calibration_state(sample_state());
  put("subject_4.calibration", "");                                             // empty
  put("subject_5.calibration", good.substr(0, good.find("end\n")));             // truncated (no end)
  put("subject_6.calibration", "\x7f" "ELF\x01\x02 binary junk\n");              // not ours
  put("subject_7.calibration", good);                                           // holds subject 3
  put("other.txt", "ignored: not a state file name");
  const auto loaded = read_calibration_states(dir_);
  ASSERT_EQ(loaded.states.size(), 1u);
  EXPECT_EQ(loaded.states[0].subject_id, 3u);
  ASSERT_EQ(loaded.warnings.size(), 4u);
  EXPECT_NE(loaded.warnings[0].find("subject_4.calibration"), std::string::npos) << loaded.warnings[0];
  EXPECT_NE(loaded.warnings[0].find("empty"), std::string::npos) << loaded.warnings[0];
  EXPECT_NE(loaded.warnings[1].find("truncated"), std::string::npos) << loaded.warnings[1];
  EXPECT_NE(loaded.warnings[2].find("not a twistmocap calibration state"), std::string::npos) << loaded.warnings[2];
  EXPECT_NE(loaded.warnings[3].find("holds subject 3"), std::string::npos) << loaded.warnings[3];
}

TEST(CalibrationState, EachMalformationNamesItsLine) {
  const std::string good = format_calibration_state(sample_state());
  auto replace = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return t.replace(at, from.size(), to);
  };
  struct Case {
    std::string text, expect;
  };
  const Case cases[] = {
      {replace("state 1", "state 2"), "x:1: unsupported version 2"},
      {replace("subject 3", "subject -3"), "x:2: '-3' is not an integer"},
      {replace("subject 3", "subject 99999999999"), "x:2: '99999999999' is not an integer"},
      {replace("source 7", "source 7 8"), "x:3: 'source' takes one value"},
      {replace("start auto", "start sideways"), "x:6: unknown start 'sideways'"},
      {replace("start auto", "colour blue"), "x:6: unknown field 'colour'"},
      {replace("sequence 2\n", ""), "x: missing 'sequence'"},
      {replace("sequence 2\n", "sequence 2\nsequence 3\n"), "x:5: 'sequence' given twice"},
      {replace("segment 4 ", "segment 15 "), "x:8: segment index 15 out of range"},
      {replace("segment 4 ", "segment 0 "), "x:8: segment 0 given twice"},
      {replace("segment 4 5 ", "segment 4 5 nan "), "x:8: a segment line has"},
      {replace("segment 4 5 0.", "segment 4 5 1."), "is not a unit rotation"},
      {replace("segment 4 5 ", "segment 4 5 inf 0 0 0 "), "x:8: a segment line has"},
      {replace("end\n", ""), "x: truncated"},
  };
  for (const auto& c : cases) {
    try {
      parse_calibration_state(c.text, "x");
      ADD_FAILURE() << "accepted: " << c.expect;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(c.expect), std::string::npos) << e.what() << "\n  expected: " << c.expect;
    }
  }
  // A NaN in place of a number is refused as such.
  std::string nan = good;
  const auto at = nan.find("segment 4 5 ") + std::string("segment 4 5 ").size();
  nan.replace(at, nan.find(' ', at) - at, "nan");
  EXPECT_THROW(parse_calibration_state(nan, "x"), InputError);
  // No segment calibrated: nothing to restore.
  std::string none;
  for (std::size_t p = 0, q; p < good.size(); p = q + 1) {
    q = good.find('\n', p);
    if (good.compare(p, 8, "segment ") != 0) none += good.substr(p, q - p + 1);
  }
  EXPECT_THROW(parse_calibration_state(none, "x"), InputError);
}

}  // namespace
}  // namespace twistmocap::io
