// Checks of `process` on the real vendor recordings (runs: vendor_e2e.cmake; findings:
// docs/real-data.md). No ground truth exists for these subjects, so the checks are what the
// recordings themselves justify: the still start reads ~0 (the one pose is the zero), the
// angles stay in a human range, both knees of a bilateral movement move together, a wrongly
// labelled pair of files shows as an impossible knee, and our filter on Xsens' raw Acc/Gyr/Mag
// agrees with Xsens' own orientation.

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "twistmocap/io/skeleton_csv.hpp"

namespace twistmocap {
namespace {

const std::string kWork = TWISTMOCAP_VENDOR_WORK;

struct Series {
  std::vector<double> t_s, v;
};

Series column(const io::AngleTable& a, const std::string& name) {
  const auto& cols = io::skeleton_angle_columns();
  for (std::size_t c = 0; c < cols.size(); ++c)
    if (cols[c].name == name) {
      Series s;
      for (std::size_t i = 0; i < a.t_ns.size(); ++i) {
        s.t_s.push_back(static_cast<double>(a.t_ns[i]) * 1e-9);
        s.v.push_back(a.values[c][i]);
      }
      return s;
    }
  ADD_FAILURE() << "no column " << name;
  return {};
}

double max_abs_before(const Series& s, double t_end) {
  double m = 0.0;
  for (std::size_t i = 0; i < s.v.size() && s.t_s[i] < t_end; ++i) m = std::max(m, std::abs(s.v[i]));
  return m;
}
double max_of(const Series& s) { return *std::max_element(s.v.begin(), s.v.end()); }
double min_of(const Series& s) { return *std::min_element(s.v.begin(), s.v.end()); }

double correlation(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) mx += x[i] / n, my += y[i] / n;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return sxy / std::sqrt(sxx * syy);
}

double rms_diff(const std::vector<double>& x, const std::vector<double>& y) {
  double s = 0;
  for (std::size_t i = 0; i < x.size(); ++i) s += (x[i] - y[i]) * (x[i] - y[i]);
  return std::sqrt(s / static_cast<double>(x.size()));
}

TEST(XsensDot, FiveLowerBodySensorsOneStandingPoseGiveThreeBilateralSquats) {
  const io::AngleTable a = io::read_skeleton_angles(kWork + "/dot/dot.csv");
  ASSERT_EQ(a.t_ns.size(), 235u);  // 5.85 s at 40 Hz: the common range (LFemur ends first)
  for (const char* side : {"left", "right"}) {
    const std::string s(side);
    const Series knee = column(a, s + "_knee_flexion_deg"), hip = column(a, s + "_hip_flexion_deg");
    const Series varus = column(a, s + "_knee_varus_deg");
    // Still until ~2 s (the sensors turn < 1° in it): the one pose is the zero.
    EXPECT_LT(max_abs_before(knee, 2.0), 1.5) << s;
    EXPECT_LT(max_abs_before(hip, 2.0), 3.0) << s;
    // Squats: knee flexion peaks of 65–78°, hip 100–115° (measured); no hyperextension.
    EXPECT_GT(max_of(knee), 50.0) << s;
    EXPECT_LT(max_of(knee), 110.0) << s;
    EXPECT_GT(min_of(knee), -5.0) << s;
    EXPECT_GT(max_of(hip), 80.0) << s;
    EXPECT_LT(max_of(hip), 135.0) << s;
    // Flexion leaking into varus (heading error of the pelvis axis, ~14°; hinge tilt): bounded.
    EXPECT_LT(max_of(varus) - min_of(varus), 25.0) << s;
  }
  // Both knees bend together (r = 0.997 measured).
  EXPECT_GT(correlation(column(a, "left_knee_flexion_deg").v, column(a, "right_knee_flexion_deg").v), 0.95);
}

TEST(XsensDot, TheFilesAsLabelledGiveAnImpossibleLeftKnee) {
  // LFemur/LTibia mapped as their names say: the left "knee" hyperextends by ~78°.
  const io::AngleTable a = io::read_skeleton_angles(kWork + "/dot/dot_as_labelled.csv");
  EXPECT_LT(min_of(column(a, "left_knee_flexion_deg")), -40.0);
  EXPECT_GT(min_of(column(a, "right_knee_flexion_deg")), -5.0);  // the right leg is unaffected
}

TEST(XsensMt, OurFilterOnXsensRawDataAgreesWithXsensOrientationOnTheKnee) {
  const io::AngleTable q = io::read_skeleton_angles(kWork + "/mt/mt_quaternion.csv");
  const io::AngleTable r = io::read_skeleton_angles(kWork + "/mt/mt_raw.csv");
  ASSERT_EQ(q.t_ns, r.t_ns);
  ASSERT_EQ(q.t_ns.size(), 1348u);
  const Series kq = column(q, "right_knee_inter_segment_deg"), kr = column(r, "right_knee_inter_segment_deg");
  // Still for the first 8 s; two knee bends up to ~65° later (the heading-free inter-segment angle).
  EXPECT_LT(max_abs_before(kq, 8.0), 3.0);
  EXPECT_GT(max_of(kq), 55.0);
  EXPECT_LT(max_of(kq), 80.0);
  // VQF on Acc/Gyr/Mag vs Xsens' fusion: measured RMS 1.4° (inter-segment), 1.9° (ISB flexion).
  EXPECT_LT(rms_diff(kq.v, kr.v), 3.0);
  EXPECT_GT(correlation(kq.v, kr.v), 0.99);
  const Series fq = column(q, "right_knee_flexion_deg"), fr = column(r, "right_knee_flexion_deg");
  EXPECT_LT(rms_diff(fq.v, fr.v), 3.0);
  EXPECT_GT(correlation(fq.v, fr.v), 0.99);
  EXPECT_GT(min_of(fq), -15.0);  // no hyperextension beyond the one pose's offsets
}

TEST(OpenSense, TheStandingCalibrationTrialStaysAtZeroOnEveryLegJoint) {
  // 8 MTw, standing still for the whole (cut, 2.5 s) trial: the one pose is the zero, and
  // nothing moves afterwards (measured ≤ 0.5°).
  const io::AngleTable a = io::read_skeleton_angles(kWork + "/opensense/sto.csv");
  ASSERT_GT(a.t_ns.size(), 90u);
  for (const char* side : {"left", "right"})
    for (const char* j : {"_hip_flexion_deg", "_hip_adduction_deg", "_knee_flexion_deg", "_knee_varus_deg",
                          "_ankle_dorsiflexion_deg"}) {
      const Series s = column(a, std::string(side) + j);
      EXPECT_LT(max_abs_before(s, 1e9), 1.5) << side << j;
    }
}

}  // namespace
}  // namespace twistmocap
