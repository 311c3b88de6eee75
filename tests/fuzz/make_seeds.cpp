// Writes the seed files that tests/data has no small example of, with the project's own writers:
// MCAP recordings (one per compression, a few messages each), sensor-stream and skeleton CSVs.
// Built only in the fuzz build, on demand (make_seeds.sh runs it); the files are committed.
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "twistmocap/bus/cdr.hpp"
#include "twistmocap/core/frame/skeleton_frame.hpp"
#include "twistmocap/core/pipeline/sensor_streams.hpp"
#include "twistmocap/io/csv.hpp"
#include "twistmocap/io/mcap_writer.hpp"
#include "twistmocap/io/recording_meta.hpp"
#include "twistmocap/io/sensor_streams_csv.hpp"
#include "twistmocap/io/skeleton_csv.hpp"

namespace {

using namespace twistmocap;

void write_csvs(const std::string& dir) {
  std::vector<RawStream> raw(2);
  std::vector<QuaternionStream> quats(2);
  std::vector<SkeletonFrame> frames(4);
  for (std::size_t s = 0; s < 2; ++s) {
    raw[s].sensor = quats[s].sensor = static_cast<SensorId>(s + 1);
    for (int k = 0; k < 4; ++k) {
      const std::int64_t t = 10'000'000LL * k;
      MargSample m;
      m.gyr_rad_s = {0.01 * k, -0.02, 0.5};
      m.acc_m_s2 = {0.1, 0.0, 9.81};
      if (s == 0) m.mag_uT = Eigen::Vector3d(20.0, 0.0, -40.0);
      raw[s].t_ns.push_back(t);
      raw[s].samples.push_back(m);
      quats[s].t_ns.push_back(t);
      quats[s].earth_R_sensor.push_back(Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * k, Eigen::Vector3d::UnitZ())));
    }
  }
  for (std::size_t k = 0; k < frames.size(); ++k) frames[k].stamp_ns = 25'000'000LL * static_cast<std::int64_t>(k);
  // The reader's first byte picks the parser (fuzz_csv.cpp): 0 raw, 1 quaternion, 2 angles, 3 rows.
  io::write_text_file(dir + "/fuzz_csv/raw.csv", std::string(1, '\0') + io::format_raw_csv(raw));
  io::write_text_file(dir + "/fuzz_csv/quaternions.csv", std::string(1, '\1') + io::format_quaternion_csv(quats));
  const std::string skeleton = io::format_skeleton_csv(frames, 25'000'000);
  io::write_text_file(dir + "/fuzz_csv/skeleton_angles.csv", std::string(1, '\2') + skeleton);
  io::write_text_file(dir + "/fuzz_csv/skeleton_rows.csv", std::string(1, '\3') + skeleton);
}

/// One CDR payload per type, prefixed by fuzz_cdr.cpp's type byte.
template <class T>
void write_cdr(const std::string& dir, char type, const char* name, const T& message) {
  const std::vector<std::byte> bytes = bus::cdr::encode(message);
  io::write_text_file(dir + "/fuzz_cdr/" + name + ".cdr",
                      std::string(1, type) + std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

void write_cdrs(const std::string& dir) {
  bus::ImuSample s;
  s.subject_id = 1;
  s.sensor_id = 3;
  s.sequence_number = 7;
  s.sensor_stamp_ns = s.publish_stamp_ns = 1'000'000'000;
  s.has_gyro = s.has_acc = true;
  write_cdr(dir, 0, "imu", s);
  bus::ImuHubSample h;
  h.subject_id = 1;
  h.samples = {s, s};
  h.samples[1].sensor_id = 4;
  write_cdr(dir, 1, "imu_hub", h);
  bus::Skeleton k;
  k.calibrated = true;
  k.segments[0].valid = true;
  write_cdr(dir, 2, "skeleton", k);
  write_cdr(dir, 3, "calibration", bus::Calibration{});
  bus::Command c;
  c.kind = bus::CommandKind::StartNPoseCalibration;
  c.hold_s = 1.5;
  write_cdr(dir, 4, "command", c);
  bus::Status st;
  st.sensors[0].alive = true;
  write_cdr(dir, 5, "status", st);
  bus::ros2::TFMessage tf;
  tf.transforms.resize(2);
  tf.transforms[0].header.frame_id = "world";
  tf.transforms[0].child_frame_id = "pelvis";
  write_cdr(dir, 6, "tf", tf);
  bus::ros2::JointState js;
  js.name = {"hip_flexion_r", "knee_angle_r"};
  js.position = {0.1, 0.2};
  write_cdr(dir, 7, "joint_state", js);
  write_cdr(dir, 8, "string", bus::ros2::String{"tracking"});
  write_cdr(dir, 9, "ros2_imu", bus::ros2::Imu{});
}

void write_meta(const std::string& dir) {
  io::RecordingMeta m;
  m.motion = "walk";
  m.placement = "tidy";
  m.noise = "mems";
  m.quaternion_source = "tian";
  m.duration_s = 4.0;
  m.clip_start_s = 1.0;
  io::write_text_file(dir + "/fuzz_yaml/recording_meta.yaml", std::string(1, '\5') + io::format_recording_meta(m));
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : ".";
  write_csvs(dir);
  write_cdrs(dir);
  write_meta(dir);
  const std::pair<io::McapCompression, const char*> kinds[] = {
      {io::McapCompression::None, "none"}, {io::McapCompression::Zstd, "zstd"}, {io::McapCompression::Lz4, "lz4"}};
  for (const auto& [compression, name] : kinds) {
    io::McapWriterOptions options;
    options.compression = compression;
    options.chunk_size = 1024;  // several chunks
    // First byte: read only (fuzz_mcap.cpp); the recover seed is the same file with 0x01.
    io::McapWriter w(dir + "/fuzz_mcap/" + name + ".mcap.body", options);
    const auto imu_schema = w.add_schema({std::string(bus::cdr::schema_name<bus::ImuSample>()), "ros2msg",
                                          bus::cdr::schema_text<bus::ImuSample>()});
    const auto cmd_schema = w.add_schema({std::string(bus::cdr::schema_name<bus::Command>()), "ros2msg",
                                          bus::cdr::schema_text<bus::Command>()});
    const auto imu = w.add_channel({imu_schema, "twistmocap/imu", "cdr", {{"offered_qos_profiles", ""}}});
    const auto cmd = w.add_channel({cmd_schema, "twistmocap/command", "cdr", {}});
    for (std::uint32_t k = 0; k < 24; ++k) {
      bus::ImuSample s;
      s.subject_id = 1;
      s.sensor_id = 1 + k % 3;
      s.sequence_number = k / 3;
      s.sensor_stamp_ns = s.publish_stamp_ns = 1'000'000'000 + 25'000'000 * (k / 3);
      const auto t = static_cast<std::uint64_t>(s.publish_stamp_ns);
      w.write_message(imu, k, t, t, bus::cdr::encode(s));
    }
    bus::Command c;
    c.kind = bus::CommandKind::StartTPoseCalibration;
    w.write_message(cmd, 0, 2'000'000'000, 2'000'000'000, bus::cdr::encode(c));
    w.write_metadata("session", {{"subject", "1"}});
    w.write_attachment("body.yaml", "application/yaml", 0, {});
    w.close();
  }
  return 0;
}
