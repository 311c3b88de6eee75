// Test fixture for the independent MCAP reader (mcap_summary.mjs, @mcap/core): writes an MCAP
// file of known messages of every type with bus::cdr + io::McapWriter, and what a reader must
// find in it to --expected (one JSON object, compared by check_mcap.mjs):
//   {"profile", "library", "complete", "metadata", "attachments",
//    "channels": {topic: {"schema", "messages", "per_key": {key: {count, first, last, gaps}}}},
//    "samples": {topic: [the first two messages, as the decoder shows them]}}
// Two subjects: IMU samples of 5 sensors each (one sample of subject 2 / sensor 4 left out:
// a gap of 1), skeletons, calibrations, commands, statuses, and rt/tf, joint_states,
// robot_description, imu. --unclosed: flush and end the process without closing the file (as
// a killed recorder leaves it: no summary, no footer).
// exit 0 written; 1 write error; 2 bad options.

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "dds/cdr_test_values.hpp"
#include "twistmocap/bus/cdr.hpp"
#include "twistmocap/io/mcap_writer.hpp"

namespace {

using namespace twistmocap;
using nlohmann::json;

json to_json(const bus::Quaternion& q) { return {{"w", q.w}, {"x", q.x}, {"y", q.y}, {"z", q.z}}; }
json to_json(const bus::Vector3& v) { return {{"x", v.x}, {"y", v.y}, {"z", v.z}}; }
json ros_quaternion(const bus::Quaternion& q) { return {{"x", q.x}, {"y", q.y}, {"z", q.z}, {"w", q.w}}; }
json to_json(const bus::ros2::Header& h) {
  return {{"stamp", {{"sec", h.stamp.sec}, {"nanosec", h.stamp.nanosec}}}, {"frame_id", h.frame_id}};
}

json to_json(const bus::ImuSample& s) {
  return {{"subject_id", s.subject_id}, {"sensor_id", s.sensor_id}, {"sequence_number", s.sequence_number},
          {"sensor_stamp_ns", s.sensor_stamp_ns}, {"publish_stamp_ns", s.publish_stamp_ns},
          {"earth_r_sensor", to_json(s.earth_R_sensor)}, {"filter_flags", s.filter_flags},
          {"has_gyro", s.has_gyro}, {"has_acc", s.has_acc}, {"has_mag", s.has_mag},
          {"gyro_rad_s", to_json(s.gyro_rad_s)}, {"acc_m_s2", to_json(s.acc_m_s2)}, {"mag_ut", to_json(s.mag_uT)}};
}

json to_json(const bus::Skeleton& m) {
  json segments = json::array(), joints = json::array();
  for (const auto& s : m.segments)
    segments.push_back({{"world_p_segment", to_json(s.world_p_segment)},
                        {"world_r_segment", to_json(s.world_R_segment)}, {"valid", s.valid}, {"stale", s.stale}});
  for (const auto& j : m.joints)
    joints.push_back({{"world_p_joint", to_json(j.world_p_joint)}, {"position_valid", j.position_valid},
                      {"isb_first_deg", j.isb_first_deg}, {"isb_second_deg", j.isb_second_deg},
                      {"isb_third_deg", j.isb_third_deg}, {"isb_gimbal_lock", j.isb_gimbal_lock},
                      {"isb_valid", j.isb_valid}, {"inter_segment_deg", j.inter_segment_deg},
                      {"inter_segment_valid", j.inter_segment_valid}, {"twist_angle_deg", j.twist_angle_deg},
                      {"twist_axis", to_json(j.twist_axis)}, {"twist_valid", j.twist_valid}});
  return {{"subject_id", m.subject_id}, {"source_id", m.source_id}, {"frame_sequence", m.frame_sequence},
          {"frame_stamp_ns", m.frame_stamp_ns}, {"oldest_sensor_stamp_ns", m.oldest_sensor_stamp_ns},
          {"newest_sensor_stamp_ns", m.newest_sensor_stamp_ns},
          {"first_sample_publish_stamp_ns", m.first_sample_publish_stamp_ns},
          {"completing_sample_publish_stamp_ns", m.completing_sample_publish_stamp_ns},
          {"fusion_publish_stamp_ns", m.fusion_publish_stamp_ns},
          {"fusion_state", static_cast<int>(m.fusion_state)}, {"calibrated", m.calibrated},
          {"segments", segments}, {"joints", joints}};
}

json to_json(const bus::Calibration& c) {
  json segments = json::array();
  for (const auto& s : c.segments)
    segments.push_back({{"sensor_id", s.sensor_id}, {"status", static_cast<int>(s.status)},
                        {"sensor_r_segment", to_json(s.sensor_R_segment)}, {"world_r_earth", to_json(s.world_R_earth)}});
  return {{"subject_id", c.subject_id}, {"source_id", c.source_id}, {"sequence_number", c.sequence_number},
          {"stamp_ns", c.stamp_ns}, {"pose", static_cast<int>(c.pose)}, {"segments", segments}};
}

json to_json(const bus::Command& c) {
  return {{"subject_id", c.subject_id}, {"source_id", c.source_id}, {"sequence_number", c.sequence_number},
          {"stamp_ns", c.stamp_ns}, {"kind", static_cast<int>(c.kind)}, {"hold_s", c.hold_s}};
}

json to_json(const bus::Status& s) {
  json sensors = json::array();
  for (const auto& h : s.sensors)
    sensors.push_back({{"sensor_id", h.sensor_id}, {"present", h.present}, {"received", h.received},
                       {"accepted", h.accepted}, {"rejected_nan", h.rejected_nan},
                       {"rejected_non_unit", h.rejected_non_unit}, {"rejected_sequence", h.rejected_sequence},
                       {"rejected_future_stamp", h.rejected_future_stamp}, {"deadline_missed", h.deadline_missed},
                       {"stale", h.stale}, {"alive", h.alive}, {"filter_flags", h.filter_flags},
                       {"last_sensor_stamp_ns", h.last_sensor_stamp_ns}});
  return {{"subject_id", s.subject_id}, {"source_id", s.source_id}, {"stamp_ns", s.stamp_ns},
          {"fusion_state", static_cast<int>(s.fusion_state)}, {"frames_published", s.frames_published},
          {"frames_incomplete", s.frames_incomplete}, {"rejected_unknown_sensor", s.rejected_unknown_sensor},
          {"sensors", sensors}};
}

json to_json(const bus::ros2::TFMessage& m) {
  json transforms = json::array();
  for (const auto& t : m.transforms)
    transforms.push_back({{"header", to_json(t.header)}, {"child_frame_id", t.child_frame_id},
                          {"transform", {{"translation", to_json(t.transform.translation)},
                                         {"rotation", ros_quaternion(t.transform.rotation)}}}});
  return {{"transforms", transforms}};
}

json to_json(const bus::ros2::JointState& m) {
  return {{"header", to_json(m.header)}, {"name", m.name}, {"position", m.position},
          {"velocity", m.velocity}, {"effort", m.effort}};
}

json to_json(const bus::ros2::String& m) { return {{"data", m.data}}; }

json to_json(const bus::ros2::Imu& m) {
  return {{"header", to_json(m.header)}, {"orientation", ros_quaternion(m.orientation)},
          {"orientation_covariance", m.orientation_covariance}, {"angular_velocity", to_json(m.angular_velocity)},
          {"angular_velocity_covariance", m.angular_velocity_covariance},
          {"linear_acceleration", to_json(m.linear_acceleration)},
          {"linear_acceleration_covariance", m.linear_acceleration_covariance}};
}

/// What a reader must count for one key: sequence numbers seen.
struct KeyCount {
  std::uint64_t count = 0, first = 0, last = 0;
  void add(std::uint64_t seq) {
    if (count == 0) first = seq;
    last = seq;
    ++count;
  }
};

class Fixture {
 public:
  Fixture(io::McapWriter& w) : w_(w) {}

  template <class T>
  std::uint16_t channel(const std::string& topic) {
    auto s = schemas_.find(std::string(bus::cdr::schema_name<T>()));
    if (s == schemas_.end())
      s = schemas_
              .emplace(std::string(bus::cdr::schema_name<T>()),
                       w_.add_schema({std::string(bus::cdr::schema_name<T>()), "ros2msg", bus::cdr::schema_text<T>()}))
              .first;
    // rosbag2 reads the writer's QoS from here (YAML of rclcpp's QoS: reliable, volatile, keep last 10).
    const std::string qos =
        "- history: 1\n  depth: 10\n  reliability: 1\n  durability: 2\n"
        "  deadline:\n    sec: 2147483647\n    nsec: 4294967295\n"
        "  lifespan:\n    sec: 2147483647\n    nsec: 4294967295\n  liveliness: 1\n"
        "  liveliness_lease_duration:\n    sec: 2147483647\n    nsec: 4294967295\n"
        "  avoid_ros_namespace_conventions: false\n";
    const auto id = w_.add_channel({s->second, topic, "cdr", {{"offered_qos_profiles", qos}}});
    expected_["channels"][topic] = {{"schema", bus::cdr::schema_name<T>()}, {"messages", 0}, {"per_key", json::object()}};
    return id;
  }

  template <class T>
  void write(std::uint16_t channel, const std::string& topic, const T& m, std::int64_t publish_ns,
             const std::string& key = "", std::uint64_t seq = 0) {
    const auto bytes = bus::cdr::encode(m);
    time_ns_ += 1'000'000;  // 1 ms apart: log times strictly increasing
    w_.write_message(channel, channel_seq_[channel]++, time_ns_, static_cast<std::uint64_t>(publish_ns), bytes);
    json& c = expected_["channels"][topic];
    c["messages"] = c["messages"].get<int>() + 1;
    if (!key.empty()) counts_[topic][key].add(seq);
    json& samples = expected_["samples"][topic];
    if (samples.size() < 2) samples.push_back(to_json(m));
  }

  json finish() {
    for (const auto& [topic, keys] : counts_)
      for (const auto& [key, k] : keys) {
        const std::uint64_t span = k.last - k.first + 1;
        expected_["channels"][topic]["per_key"][key] = {
            {"count", k.count}, {"first", k.first}, {"last", k.last}, {"gaps", span - k.count}};
      }
    return expected_;
  }

  json& expected() { return expected_; }

 private:
  io::McapWriter& w_;
  std::map<std::string, std::uint16_t> schemas_;
  std::map<std::uint16_t, std::uint32_t> channel_seq_;
  std::map<std::string, std::map<std::string, KeyCount>> counts_;
  std::uint64_t time_ns_ = 1'765'000'000'000'000'000ull;
  json expected_ = json::object();
};

}  // namespace

int main(int argc, char** argv) {
  std::string out, expected_path, compression = "zstd";
  bool unclosed = false;
  CLI::App app{"Writes an MCAP file of known messages of every type (test fixture)"};
  app.add_option("out", out)->required();
  app.add_option("--expected", expected_path)->required();
  app.add_option("--compression", compression)->check(CLI::IsMember({"zstd", "lz4", "none"}));
  app.add_flag("--unclosed", unclosed, "flush, then exit without closing (no summary, no footer)");
  CLI11_PARSE(app, argc, argv);

  try {
    io::McapWriterOptions opt;
    opt.compression = compression == "zstd" ? io::McapCompression::Zstd
                      : compression == "lz4" ? io::McapCompression::Lz4
                                             : io::McapCompression::None;
    opt.chunk_size = 16 * 1024;  // several chunks
    opt.library = "twistmocap mcap_fixture_writer";
    io::McapWriter w(out, opt);
    Fixture f(w);
    const std::map<std::string, std::string> session{
        {"subject_id", "1"}, {"height_m", "1.78"}, {"body_model", "default"}, {"notes", "fixture: Grüße, 30 s"}};
    w.write_metadata("twistmocap/session", session);
    const std::string sensor_map = "subject: 1\nsensors:\n  - {id: 1, segment: pelvis}\n";
    w.write_attachment("sensor_map.yaml", "application/yaml", 1, std::as_bytes(std::span(sensor_map)));

    const auto imu = f.channel<bus::ImuSample>("twistmocap/imu");
    const auto skeleton = f.channel<bus::Skeleton>("twistmocap/skeleton");
    const auto calibration = f.channel<bus::Calibration>("twistmocap/calibration");
    const auto command = f.channel<bus::Command>("twistmocap/command");
    const auto status = f.channel<bus::Status>("twistmocap/status");
    const auto tf = f.channel<bus::ros2::TFMessage>("rt/tf");
    const auto joints = f.channel<bus::ros2::JointState>("rt/test/joint_states");
    const auto description = f.channel<bus::ros2::String>("rt/test/robot_description");
    const auto ros_imu = f.channel<bus::ros2::Imu>("rt/test/imu");

    f.write(description, "rt/test/robot_description", bus::test::make_string(1), 1);
    for (std::uint32_t subject = 1; subject <= 2; ++subject) {
      auto c = bus::test::make_calibration(static_cast<int>(subject), 1);
      c.subject_id = subject;
      f.write(calibration, "twistmocap/calibration", c, c.stamp_ns, std::to_string(subject), c.sequence_number);
      auto cmd = bus::test::make_command(static_cast<int>(subject), 5);
      cmd.subject_id = subject;
      f.write(command, "twistmocap/command", cmd, cmd.stamp_ns, std::to_string(subject), cmd.sequence_number);
    }
    for (int tick = 0; tick < 60; ++tick) {
      for (std::uint32_t subject = 1; subject <= 2; ++subject)
        for (std::uint32_t sensor = 1; sensor <= 5; ++sensor) {
          const std::uint64_t seq = 1000 + static_cast<std::uint64_t>(tick);
          if (subject == 2 && sensor == 4 && tick == 30) continue;  // a lost sample: gaps 1
          auto s = bus::test::make_imu_sample(tick, sensor, seq);
          s.subject_id = subject;
          f.write(imu, "twistmocap/imu", s, s.publish_stamp_ns, std::to_string(subject) + "/" + std::to_string(sensor), seq);
        }
      if (tick % 2 == 0)
        for (std::uint32_t subject = 1; subject <= 2; ++subject) {
          auto sk = bus::test::make_skeleton(tick, static_cast<std::uint64_t>(tick / 2));
          sk.subject_id = subject;
          f.write(skeleton, "twistmocap/skeleton", sk, sk.fusion_publish_stamp_ns, std::to_string(subject),
                  sk.frame_sequence);
        }
      if (tick % 15 == 0) {
        auto st = bus::test::make_status(tick, tick);
        st.subject_id = 1;
        f.write(status, "twistmocap/status", st, st.stamp_ns, "1");
      }
      if (tick % 6 == 0) {
        f.write(tf, "rt/tf", bus::test::make_tf(tick % 3), tick);
        f.write(joints, "rt/test/joint_states", bus::test::make_joint_state(tick % 3), tick);
      }
      if (tick % 3 == 0) f.write(ros_imu, "rt/test/imu", bus::test::make_imu(tick), tick);
    }

    json expected = f.finish();
    // Status has no sequence number: counted, no first/last/gaps.
    expected["channels"]["twistmocap/status"]["per_key"]["1"] = {{"count", 4}};
    expected["profile"] = "ros2";
    expected["library"] = opt.library;
    expected["complete"] = !unclosed;
    expected["metadata"] = {{"twistmocap/session", session}};
    expected["attachments"] = {"sensor_map.yaml"};
    std::ofstream(expected_path) << expected.dump(1) << "\n";
    if (unclosed) {
      w.flush();
      std::_Exit(0);  // as a killed recorder: no destructor closes the file
    }
    w.close();
  } catch (const std::exception& e) {
    std::cerr << "mcap_fixture_writer: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
