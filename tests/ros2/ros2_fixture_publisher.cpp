// Test fixture for the independent ROS 2 client (tests/netns/ros2_client.sh): publishes
// deterministic ROS 2 messages through bus::Participant (either vendor) and writes every
// message it wrote, as the client's decoder will show it, to --expected (JSON lines):
//   {"topic", "ros_type", "dds_type", "qos", "message"}
// Topics: rt/tf (Ros2Tf), rt/tf_static (Ros2TfStatic), rt/<ns>/joint_states (Ros2Reliable, 42
// joints), rt/<ns>/robot_description (Ros2Latched, a ~30 KB URDF-like string: fragmented).
// The latched topics are written once before "ready" is printed on stdout (so a client started
// after it is a late joiner), and again every --latched-period-ms if that is > 0.
// exit 0 after --duration or SIGINT/SIGTERM; 1 when the middleware refuses; 2 on bad options.

#include <signal.h>
#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "twistmocap/bus/error.hpp"
#include "twistmocap/bus/participant.hpp"

namespace {

using namespace twistmocap;
using nlohmann::json;

json to_json(const bus::ros2::Header& h) {
  return {{"stamp", {{"sec", h.stamp.sec}, {"nanosec", h.stamp.nanosec}}}, {"frame_id", h.frame_id}};
}
json to_json(const bus::ros2::TFMessage& m) {
  json transforms = json::array();
  for (const auto& t : m.transforms) {
    const auto& p = t.transform.translation;
    const auto& q = t.transform.rotation;
    transforms.push_back({{"header", to_json(t.header)},
                          {"child_frame_id", t.child_frame_id},
                          {"transform",
                           {{"translation", {{"x", p.x}, {"y", p.y}, {"z", p.z}}},
                            // geometry_msgs/Quaternion field order: x, y, z, w.
                            {"rotation", {{"x", q.x}, {"y", q.y}, {"z", q.z}, {"w", q.w}}}}}});
  }
  return {{"transforms", transforms}};
}
json to_json(const bus::ros2::JointState& m) {
  return {{"header", to_json(m.header)}, {"name", m.name}, {"position", m.position},
          {"velocity", m.velocity}, {"effort", m.effort}};
}
json to_json(const bus::ros2::String& m) { return {{"data", m.data}}; }

bus::ros2::Time stamp_of(int k) {
  // Deterministic stamps far from zero; one per tick, so the checker can tell samples apart.
  return {1'700'000'000 + k / 20, static_cast<std::uint32_t>((k % 20) * 50'000'000 + 123'457)};
}

bus::Quaternion unit_quaternion(double a, double b, double c) {
  // Non-trivial doubles: a rotation from three angles, normalised.
  bus::Quaternion q{std::cos(a) * std::cos(b), std::sin(a) * std::cos(c), std::sin(b) * 0.61803398874989,
                    std::sin(c) * std::cos(a) * 0.31415926535897};
  const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  return {q.w / n, q.x / n, q.y / n, q.z / n};
}

bus::ros2::TFMessage tf_at(const std::string& prefix, int k) {
  static const std::vector<std::string> chain = {"world", "pelvis", "left_thigh", "left_shank", "left_foot"};
  bus::ros2::TFMessage m;
  for (std::size_t i = 1; i < chain.size(); ++i) {
    const double s = 0.013 * k + 0.7 * static_cast<double>(i);
    bus::ros2::TransformStamped t;
    t.header = {stamp_of(k), prefix + chain[i - 1]};
    t.child_frame_id = prefix + chain[i];
    t.transform.translation = {0.1234567890123 * std::sin(s), -0.4321098765432 * static_cast<double>(i),
                               1e-7 * std::cos(s) + 0.0333333333333333};
    t.transform.rotation = unit_quaternion(s, 0.5 * s + 0.1, 0.25 * s - 0.3);
    m.transforms.push_back(t);
  }
  return m;
}

bus::ros2::TFMessage tf_static(const std::string& prefix) {
  bus::ros2::TFMessage m;
  for (int id = 1; id <= 6; ++id) {
    bus::ros2::TransformStamped t;
    t.header = {stamp_of(0), prefix + (id <= 3 ? "left_thigh" : "left_shank")};
    t.child_frame_id = prefix + "imu_" + std::to_string(id);
    t.transform.translation = {0.01 * id + 1.0 / 3.0, -0.02 * id, std::sqrt(2.0) / (10 + id)};
    t.transform.rotation = unit_quaternion(0.3 * id, -0.2 * id, 0.1 * id + 0.05);
    m.transforms.push_back(t);
  }
  return m;
}

std::vector<std::string> joint_names() {
  std::vector<std::string> names;
  for (const char* side : {"left", "right"})
    for (const char* joint : {"hip", "knee", "ankle", "shoulder", "elbow", "wrist"})
      for (const char* dof : {"flexion", "abduction", "rotation"})
        names.push_back(std::string(side) + "_" + joint + "_" + dof);
  for (const char* joint : {"lumbar", "thoracic"})
    for (const char* dof : {"flexion", "lateral_bending", "axial_rotation"}) names.push_back(std::string(joint) + "_" + dof);
  return names;  // 42
}

bus::ros2::JointState joints_at(int k) {
  bus::ros2::JointState m;
  m.header = {stamp_of(k), ""};
  m.name = joint_names();
  for (std::size_t i = 0; i < m.name.size(); ++i) {
    const double phase = 0.05 * k + 0.37 * static_cast<double>(i);
    m.position.push_back(1.2345678901234 * std::sin(phase));
    m.velocity.push_back(1.2345678901234 * 0.05 * 20 * std::cos(phase));
  }
  return m;  // effort stays empty (allowed by ROS; checks empty-array decoding)
}

bus::ros2::String robot_description() {
  std::string xml = "<?xml version=\"1.0\"?>\n<robot name=\"twistmocap_fixture\">\n";
  int i = 0;
  while (xml.size() < 30'000) {
    xml += "  <link name=\"link_" + std::to_string(i) + "\"><inertial><mass value=\"" +
           std::to_string(0.5 + 0.001 * i) + "\"/></inertial></link>\n";
    xml += "  <joint name=\"joint_" + std::to_string(i) + "\" type=\"revolute\"><parent link=\"link_" +
           std::to_string(i) + "\"/><child link=\"link_" + std::to_string(i + 1) +
           "\"/><axis xyz=\"0 0 1\"/></joint>\n";
    ++i;
  }
  xml += "</robot>\n";
  // CDR: length, characters, NUL. Make the payload need padding to a multiple of 4 (the
  // decoder must tell padding from a layout mismatch).
  while ((xml.size() + 1) % 4 != 1) xml += ' ';
  return {xml};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Publishes deterministic ROS 2 messages and writes what it wrote (test fixture)"};
  std::string vendor = "fastdds", discovery = "localhost", interface_address, expected_path, ns = "test";
  int domain = 0, latched_period_ms = 0;
  double duration_s = 30;
  app.add_option("--dds", vendor);
  app.add_option("--domain", domain);
  app.add_option("--discovery", discovery);
  app.add_option("--interface", interface_address);
  app.add_option("--expected", expected_path)->required();
  app.add_option("--namespace", ns, "ROS namespace of joint_states and robot_description");
  app.add_option("--duration", duration_s);
  app.add_option("--latched-period-ms", latched_period_ms, "Rewrite the latched topics this often (0: once)");
  CLI11_PARSE(app, argc, argv);

  // Signals are taken synchronously by the publishing loop's wait (sigtimedwait); blocked
  // before the middleware starts its threads, which inherit the mask.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  try {
    bus::BusOptions o;
    o.vendor = bus::parse_vendor(vendor);
    o.domain_id = domain;
    o.discovery = bus::parse_discovery(discovery);
    o.interface_address = interface_address;
    o.name = "twistmocap_ros2_fixture";
    auto participant = bus::make_participant(o);

    const std::string prefix = ns + "/";
    bus::WriterOptions tf_static_options;
    tf_static_options.qos = bus::QosProfile::Ros2TfStatic;
    tf_static_options.topic_name = std::string(bus::topic_name(bus::Topic::Ros2TfStatic));
    bus::WriterOptions joints_options;
    joints_options.topic_name = "rt/" + ns + "/joint_states";
    bus::WriterOptions description_options;
    description_options.topic_name = "rt/" + ns + "/robot_description";
    auto tf = participant->make_writer<bus::ros2::TFMessage>();
    auto tf_static_writer = participant->make_writer<bus::ros2::TFMessage>(tf_static_options);
    auto joints = participant->make_writer<bus::ros2::JointState>(joints_options);
    auto description = participant->make_writer<bus::ros2::String>(description_options);

    std::ofstream expected(expected_path);
    if (!expected) throw std::runtime_error("cannot write " + expected_path);
    auto record = [&](const std::string& topic, const char* ros_type, bus::Topic t, bus::QosProfile q, const json& m) {
      expected << json{{"topic", topic}, {"ros_type", ros_type}, {"dds_type", bus::type_name(t)},
                       {"qos", bus::name(q)}, {"type_hash", bus::ros2_type_hash(t)}, {"message", m}}
                      .dump()
               << '\n'
               << std::flush;
    };
    const auto static_tf = tf_static(prefix);
    const auto urdf = robot_description();
    auto write_latched = [&] {
      if (!tf_static_writer->write(static_tf) || !description->write(urdf)) throw bus::BusError("latched write refused");
    };
    // Recorded once: a republish is the same message.
    record("rt/tf_static", "tf2_msgs/msg/TFMessage", bus::Topic::Ros2TfStatic, bus::QosProfile::Ros2TfStatic,
           to_json(static_tf));
    record(description_options.topic_name, "std_msgs/msg/String", bus::Topic::Ros2RobotDescription,
           bus::QosProfile::Ros2Latched, to_json(urdf));
    write_latched();
    std::cout << "ready" << std::endl;

    using clock = std::chrono::steady_clock;
    const auto start = clock::now();
    const auto end = start + std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(duration_s));
    const auto tick = std::chrono::milliseconds(50);
    auto next = start, next_latched = start + std::chrono::milliseconds(latched_period_ms);
    for (int k = 0; clock::now() < end; ++k) {
      const auto m = tf_at(prefix, k);
      const auto j = joints_at(k);
      record("rt/tf", "tf2_msgs/msg/TFMessage", bus::Topic::Ros2Tf, bus::QosProfile::Ros2Tf, to_json(m));
      record(joints_options.topic_name, "sensor_msgs/msg/JointState", bus::Topic::Ros2JointStates,
             bus::QosProfile::Ros2Reliable, to_json(j));
      tf->write(m);
      joints->write(j);
      if (latched_period_ms > 0 && clock::now() >= next_latched) {
        write_latched();
        next_latched += std::chrono::milliseconds(latched_period_ms);
      }
      // Publish rate: wait for the next tick, or a stop signal.
      next += tick;
      const auto wait = std::chrono::duration_cast<std::chrono::nanoseconds>(next - clock::now());
      if (wait.count() > 0) {
        const timespec ts{static_cast<time_t>(wait.count() / 1'000'000'000), static_cast<long>(wait.count() % 1'000'000'000)};
        if (sigtimedwait(&stop_signals, nullptr, &ts) > 0) break;
      }
    }
    return 0;
  } catch (const bus::BusError& e) {
    std::cerr << "ros2_fixture_publisher: " << e.what() << '\n';
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "ros2_fixture_publisher: " << e.what() << '\n';
    return 2;
  }
}
