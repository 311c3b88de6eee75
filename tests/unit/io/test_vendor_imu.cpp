// Vendor IMU readers on the shared real samples (tests/data/imu, README there): the values of
// known rows, the time base, and the frames checked against an independent measurement — the
// accelerometer at rest points up in a z-up earth frame, so earth_R_sensor · acc ≈ (0, 0, g).
// Malformed copies (cut, garbled) give InputError with file:line, never another failure.

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "twistmocap/io/error.hpp"
#include "twistmocap/io/vendor_imu.hpp"

namespace twistmocap::io {
namespace {

const std::string kData = std::string(TWISTMOCAP_TEST_DATA) + "/imu/";

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Mean of earth_R_sensor · acc over the samples of the first `seconds` (the still start).
Eigen::Vector3d gravity_in_earth(const VendorSensor& s, double seconds, bool transpose = false) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  std::size_t k = 0;
  const auto& q = *s.orientation;
  const auto& r = *s.raw;
  for (std::size_t i = 0; i < r.t_ns.size() && r.t_ns[i] - r.t_ns.front() < seconds * 1e9; ++i) {
    while (k < q.t_ns.size() && q.t_ns[k] < r.t_ns[i]) ++k;
    if (k >= q.t_ns.size() || q.t_ns[k] != r.t_ns[i]) continue;
    const Eigen::Matrix3d R = q.earth_R_sensor[k].toRotationMatrix();
    sum += (transpose ? R.transpose() : R) * r.samples[i].acc_m_s2;
    ++n;
  }
  return sum / std::max(n, 1);
}

TEST(XsensMt, ReadsTheShankExportWithMatAsEarthFromSensorAndPacketCounterTime) {
  const std::string path = kData + "xsens_mt/MT_012005D6_031-000_00B421AF.txt";
  EXPECT_EQ(detect_vendor_file(path), VendorFormat::XsensMt);
  const VendorRecording r = read_vendor_file(path);
  ASSERT_EQ(r.sensors.size(), 1u);
  const VendorSensor& s = r.sensors[0];
  EXPECT_EQ(s.name, "00B421AF");
  EXPECT_DOUBLE_EQ(r.rate_hz, 100.0);
  ASSERT_TRUE(s.orientation && s.raw);
  ASSERT_EQ(s.raw->t_ns.size(), 3369u);  // rows 03583 … 06951
  ASSERT_EQ(s.orientation->t_ns.size(), 3369u);
  // SampleTimeFine is empty in this export: PacketCounter / 100 Hz.
  EXPECT_NE(r.time_source.find("PacketCounter"), std::string::npos);
  EXPECT_EQ(s.raw->t_ns.front(), 35'830'000'000);
  EXPECT_EQ(s.raw->t_ns.back(), 69'510'000'000);
  EXPECT_DOUBLE_EQ(s.raw->samples[0].acc_m_s2.x(), 3.030769);
  EXPECT_DOUBLE_EQ(s.raw->samples[0].gyr_rad_s.z(), 0.022713);
  EXPECT_DOUBLE_EQ(s.raw->samples[0].mag_uT->y(), -0.266113);
  // First row's matrix: Mat[2][1] (listed second) is row 2, column 1.
  const Eigen::Matrix3d R = s.orientation->earth_R_sensor[0].toRotationMatrix();
  EXPECT_NEAR(R(1, 0), 0.730843, 1e-5);
  EXPECT_NEAR(R(0, 1), 0.519480, 1e-5);
  // The still start: the accelerometer points up in the earth frame — with Mat as earth_R_sensor,
  // not with its transpose.
  const Eigen::Vector3d g = gravity_in_earth(s, 5.0);
  EXPECT_NEAR(g.x(), 0.0, 0.2);
  EXPECT_NEAR(g.y(), 0.0, 0.2);
  EXPECT_NEAR(g.z(), 9.81, 0.1);
  EXPECT_GT((gravity_in_earth(s, 5.0, true) - Eigen::Vector3d(0, 0, 9.81)).norm(), 3.0);
}

TEST(XsensMt, ThighAndShankShareTheirPacketCounterTimeAndAnEarthFrameWithXNorth) {
  const VendorRecording a = read_vendor_file(kData + "xsens_mt/MT_012005D6_031-000_00B421AF.txt");
  const VendorRecording b = read_vendor_file(kData + "xsens_mt/MT_012005D6_031-000_00B4227B.txt");
  EXPECT_EQ(a.sensors[0].raw->t_ns, b.sensors[0].raw->t_ns);
  for (const auto* r : {&a, &b}) {
    const auto& s = r->sensors[0];
    const Eigen::Vector3d g = gravity_in_earth(s, 5.0);
    EXPECT_NEAR(g.normalized().z(), 1.0, 1e-3) << s.name;
    // The magnetic field in the earth frame: horizontal part along +x (x = magnetic north, the
    // legacy NWU frame of this firmware; not ENU), pointing down (northern hemisphere).
    const Eigen::Vector3d m = s.orientation->earth_R_sensor[0] * *s.raw->samples[0].mag_uT;
    EXPECT_GT(m.x(), 0.3) << s.name;
    EXPECT_LT(std::abs(m.y()), 0.05) << s.name;
    EXPECT_LT(m.z(), -0.5) << s.name;
  }
}

TEST(XsensMt, OrientationOnlyExportAt40Hz) {
  const VendorRecording r = read_vendor_file(kData + "xsens_mt/MT_012005D6-000_sit_to_stand-000_00B421ED.txt");
  ASSERT_EQ(r.sensors.size(), 1u);
  const auto& s = r.sensors[0];
  EXPECT_EQ(s.name, "00B421ED");
  EXPECT_FALSE(s.raw);
  ASSERT_TRUE(s.orientation);
  EXPECT_EQ(s.orientation->t_ns.size(), 400u);  // the copy is cut at 400 rows (10 s)
  EXPECT_EQ(s.orientation->t_ns[1] - s.orientation->t_ns[0], 25'000'000);
  EXPECT_EQ(s.orientation->t_ns[0], std::llround(35166 / 40.0 * 1e9));
}

TEST(XsensDot, FiveFilesWithMicrosecondSampleTimeFineAndTheLeftFemursLostPackets) {
  const char* files[] = {"LFemur_20210820_202113_831.csv", "LTibia_20210820_202113_811.csv",
                         "Pelvis_20210820_202113_836.csv", "RFemur_20210820_202113_840.csv",
                         "RTibia_20210820_202113_825.csv"};
  const char* tags[] = {"zdt", "zxt", "Yao", "ydt", "yxt"};
  for (std::size_t i = 0; i < 5; ++i) {
    const std::string path = kData + "xsens_dot/" + files[i];
    EXPECT_EQ(detect_vendor_file(path), VendorFormat::XsensDot) << files[i];
    const VendorRecording r = read_vendor_file(path);
    ASSERT_EQ(r.sensors.size(), 1u);
    const auto& s = r.sensors[0];
    EXPECT_EQ(s.name, tags[i]);
    EXPECT_DOUBLE_EQ(r.rate_hz, 60.0);
    EXPECT_FALSE(s.raw);
    ASSERT_TRUE(s.orientation);
    EXPECT_EQ(s.orientation->t_ns[1] - s.orientation->t_ns[0], 16'667'000) << "SampleTimeFine counts µs";
    if (i == 0) {
      EXPECT_EQ(s.orientation->t_ns.size(), 195u);  // PacketCounter 1…352: 157 packets missing
      EXPECT_EQ(s.orientation->t_ns.front(), 3'343'444'552'000);
      EXPECT_NEAR(s.orientation->earth_R_sensor[0].w(), 0.411830, 1e-5);
      EXPECT_NEAR(s.orientation->earth_R_sensor[0].z(), -0.573619, 1e-5);
      ASSERT_FALSE(r.notes.empty());
      bool gap_note = false;
      for (const auto& n : r.notes) gap_note |= n.find("157 packets missing") != std::string::npos;
      EXPECT_TRUE(gap_note);
    } else {
      EXPECT_GE(s.orientation->t_ns.size(), 381u);
    }
  }
}

TEST(XsensDot, EulerColumnsGiveTheSameRotationAsTheQuaternion) {
  // A DOT export with Euler angles (roll, pitch, yaw; R = Rz(yaw)·Ry(pitch)·Rx(roll)).
  const Eigen::Quaterniond q = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX());
  const double k = 180.0 / std::numbers::pi;
  std::ostringstream t;
  t.precision(17);
  t << "sep=,\nDeviceTag:,abc\nOutputRate:,60Hz\n\nPacketCounter,SampleTimeFine,Euler_X,Euler_Y,Euler_Z,FreeAcc_X\n"
    << "1,1000," << 0.2 * k << "," << -0.3 * k << "," << 0.7 * k << ",0.1\n";
  const VendorRecording r = parse_vendor(t.str(), "euler.csv");
  ASSERT_EQ(r.format, VendorFormat::XsensDot);
  EXPECT_LT(r.sensors[0].orientation->earth_R_sensor[0].angularDistance(q), 1e-9);
}

TEST(Apdm, FourSensorsRawAndOrientationEarthFromSensorWithZUpAndXNorth) {
  const std::string path = kData + "apdm/imuData01.csv";
  EXPECT_EQ(detect_vendor_file(path), VendorFormat::Apdm);
  const VendorRecording r = read_vendor_file(path);
  EXPECT_DOUBLE_EQ(r.rate_hz, 128.0);
  ASSERT_EQ(r.sensors.size(), 4u);
  const char* names[] = {"Static", "Upper", "Middle", "Lower"};
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& s = r.sensors[i];
    EXPECT_EQ(s.name, names[i]);
    ASSERT_TRUE(s.orientation && s.raw);
    EXPECT_EQ(s.raw->t_ns.size(), 200u);  // the copy is cut at 200 rows
    EXPECT_EQ(s.raw->t_ns.front(), std::llround(0.007457625 * 1e9));
    // Held still at the start: gravity up in the earth frame (also for the sensors hanging sideways).
    const Eigen::Vector3d g = gravity_in_earth(s, 0.3);
    EXPECT_NEAR(g.normalized().z(), 1.0, 2e-3) << s.name;
    // µT; the horizontal field along +x: x = magnetic north, y = west.
    const Eigen::Vector3d m = s.orientation->earth_R_sensor[0] * *s.raw->samples[0].mag_uT;
    EXPECT_GT(m.x(), 10.0) << s.name;
    EXPECT_LT(std::abs(m.y()), 2.0) << s.name;
  }
  EXPECT_DOUBLE_EQ(r.sensors[0].raw->samples[0].acc_m_s2.z(), 9.804986382);
}

TEST(OpenSense, EightImuColumnsInTheVendorsZUpEarthFrame) {
  const std::string path = kData + "opensense/MT_012005D6_009-quaternions_calibration_trial_Facing_negX.sto";
  EXPECT_EQ(detect_vendor_file(path), VendorFormat::OpenSenseSto);
  const VendorRecording r = read_vendor_file(path);
  EXPECT_DOUBLE_EQ(r.rate_hz, 100.0);
  ASSERT_EQ(r.sensors.size(), 8u);
  EXPECT_EQ(r.sensors[0].name, "torso_imu");
  EXPECT_EQ(r.sensors[7].name, "calcn_l_imu");
  for (const auto& s : r.sensors) {
    ASSERT_TRUE(s.orientation);
    EXPECT_EQ(s.orientation->t_ns.size(), 250u);  // cut at 250 rows
    EXPECT_EQ(s.orientation->t_ns.front(), 678'000'000'000);
  }
  // A standing trial, MTw x axis along the trunk, thighs and shanks: vertical in z (z up), not in y.
  for (std::size_t i = 0; i < 6; ++i) {
    const Eigen::Vector3d x = r.sensors[i].orientation->earth_R_sensor[0] * Eigen::Vector3d::UnitX();
    EXPECT_GT(std::abs(x.z()), 0.94) << r.sensors[i].name;
  }
  // Read as already in OpenSim's y-up ground: every orientation turned by Rx(+90°).
  const VendorRecording y = parse_opensense_sto(slurp(path), path, StoFrame::YUp);
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitX()));
  for (std::size_t i = 0; i < 8; ++i)
    EXPECT_LT(y.sensors[i].orientation->earth_R_sensor[5].angularDistance(turn * r.sensors[i].orientation->earth_R_sensor[5]),
              1e-12);
}

void expect_error_at(const std::string& text, const std::string& where_prefix, const std::string& what) {
  try {
    parse_vendor(text, "f.txt");
    ADD_FAILURE() << "no error, expected " << what;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().rfind(where_prefix, 0), 0u) << e.where() << ": " << e.what();
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(VendorErrors, MalformedInputNamesFileAndLine) {
  const std::string mt = "// Update Rate: 100.0Hz\nPacketCounter\tSampleTimeFine\tAcc_X\tAcc_Y\tAcc_Z\tGyr_X\tGyr_Y\tGyr_Z\n";
  expect_error_at(mt + "1\t\t0\t0\t9.8\t0\t0\t0\n2\t\t0\tabc\t9.8\t0\t0\t0\n", "f.txt:4", "'abc' is not a number");
  expect_error_at(mt + "1\t\t0\t0\t9.8\t0\t0\t0\n2\t\t0\t0\n", "f.txt:4", "truncated");
  expect_error_at(mt + "1\t5\t0\t0\t9.8\t0\t0\t0\n2\t3\t0\t0\t9.8\t0\t0\t0\n", "f.txt:4", "time goes back");
  expect_error_at("// x\n", "f.txt", "no column header");
  expect_error_at("// Update Rate: 100Hz\nPacketCounter\tFoo\n1\t2\n", "f.txt:2", "no orientation");
  const std::string mat = "// Update Rate: 100Hz\nPacketCounter\tMat[1][1]\tMat[2][1]\tMat[3][1]\tMat[1][2]\tMat[2][2]\t"
                          "Mat[3][2]\tMat[1][3]\tMat[2][3]\tMat[3][3]\n";
  expect_error_at(mat + "1\t2\t0\t0\t0\t1\t0\t0\t0\t1\n", "f.txt:3", "not a rotation matrix");
  expect_error_at("sep=,\nPacketCounter,SampleTimeFine,Quat_W,Quat_X,Quat_Y,Quat_Z\n1,10,0.5,0,0,0\n", "f.txt:3",
                  "not a rotation");
  expect_error_at("DataType=Quaternion\nendheader\ntime\ta_imu\n0\t1,0,0\n", "f.txt:4", "not a quaternion");
  expect_error_at("DataType=Vec3\nendheader\ntime\ta_imu\n", "f.txt:1", "not an orientation table");
  expect_error_at("DataType=Quaternion\nendheader\ntime\ta_imu\tb_imu\n0\t1,0,0,0\n", "f.txt:4", "truncated");
  expect_error_at("Sample Rate:,128,Hz\nTime,A/Acceleration/X,A/Acceleration/Y,A/Acceleration/Z\n", "f.txt", "no samples");
  expect_error_at("hello\nworld\n", "f.txt", "not a vendor IMU export");
  // NaN (newer MT Manager exports: a value the sensor did not deliver) skips that sample only.
  const VendorRecording nan = parse_vendor(
      mt.substr(0, mt.size() - 1) + "\tQuat_q0\tQuat_q1\tQuat_q2\tQuat_q3\n1\t\tNaN\t0\t9.8\t0\t0\t0\t1\t0\t0\t0\n"
                                  "2\t\t0\t0\t9.8\t0\t0\t0\tnan\tnan\tnan\tnan\n3\t\t0\t0\t9.8\t0\t0\t0\t1\t0\t0\t0\n",
      "f.txt");
  EXPECT_EQ(nan.sensors[0].raw->t_ns, (std::vector<std::int64_t>{20'000'000, 30'000'000}));
  EXPECT_EQ(nan.sensors[0].orientation->t_ns, (std::vector<std::int64_t>{10'000'000, 30'000'000}));
  ASSERT_EQ(nan.notes.size(), 1u);
  EXPECT_NE(nan.notes[0].find("2 NaN values"), std::string::npos) << nan.notes[0];
  expect_error_at(mt + "1\t\tinf\t0\t9.8\t0\t0\t0\n", "f.txt:3", "'inf' is not a number");
  // Other delimiters MT Manager can write.
  for (const char d : {';', ',', ' '}) {
    std::string t = mt + "1\t\t0\t0\t9.8\t0\t0\t0\n";
    std::replace(t.begin(), t.end(), '\t', d);
    const VendorRecording r = parse_vendor(t, "f.txt");
    ASSERT_TRUE(r.sensors[0].raw) << d;
    EXPECT_DOUBLE_EQ(r.sensors[0].raw->samples[0].acc_m_s2.z(), 9.8) << d;
  }
  // Unknown columns are ignored; a known one is enough.
  EXPECT_NO_THROW(parse_vendor(mt.substr(0, mt.size() - 1) + "\tWhatever\n1\t\t0\t0\t9.8\t0\t0\t0\tx\n", "f.txt"));
}

// Cut at random places and with random bytes overwritten, every sample file either still reads
// or throws InputError: nothing else escapes, nothing crashes.
TEST(VendorErrors, CutAndGarbledCopiesGiveInputErrorsOnly) {
  const char* files[] = {"xsens_mt/MT_012005D6-000_sit_to_stand-000_00B421ED.txt", "xsens_dot/LFemur_20210820_202113_831.csv",
                         "apdm/imuData01.csv", "opensense/MT_012005D6_009-quaternions_calibration_trial_Facing_negX.sto"};
  std::mt19937 rng(17);
  int errors = 0, read = 0;
  for (const char* f : files) {
    const std::string text = slurp(kData + f);
    ASSERT_GT(text.size(), 1000u) << f;
    for (int k = 0; k < 40; ++k) {
      std::string t = text.substr(0, std::uniform_int_distribution<std::size_t>(0, text.size())(rng));
      if (k % 2 == 1 && !t.empty())
        for (int g = 0; g < 5; ++g)
          t[std::uniform_int_distribution<std::size_t>(0, t.size() - 1)(rng)] = static_cast<char>(rng() & 0xff);
      try {
        parse_vendor(t, f);
        ++read;
      } catch (const InputError& e) {
        ++errors;
        EXPECT_EQ(e.where().rfind(f, 0), 0u);
      }
    }
  }
  EXPECT_GT(errors, 20);  // most cuts end mid-row or inside the header
  EXPECT_GT(read, 0);     // a cut at a line end still reads
}

}  // namespace
}  // namespace twistmocap::io
