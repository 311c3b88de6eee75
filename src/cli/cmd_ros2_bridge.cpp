// twistmocap ros2-bridge: a participant of its own that turns the Skeleton and Calibration
// topics on our bus into ROS 2 topics (tf, tf_static, joint_states, robot_description). Thin
// main around nodes::Ros2BridgeNode.

#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "bus_cli_options.hpp"
#include "commands.hpp"
#include "signals.hpp"
#include "subject_options.hpp"
#include "twistmocap/bus/participant.hpp"
#include "twistmocap/bus/ros2_names.hpp"
#include "twistmocap/nodes/ros2_bridge_node.hpp"

namespace twistmocap::cli {
namespace {

struct Ros2BridgeOptions {
  BusCliOptions bus;
  SubjectOptions subject_model;
  nodes::Ros2BridgeParams bridge;
  std::optional<int> ros2_domain;
  std::optional<bus::Vendor> ros2_vendor;
  bool no_tf = false, no_tf_static = false, no_joint_states = false, no_robot_description = false;
  bool tf_root_only = false;
  double duration_s = 0.0;
  bool quiet = false;
};

void print_topic(const char* name, const nodes::Ros2TopicCounters& c) {
  fmt::print("  {}: {} written{}\n", name, c.written,
             c.write_failures ? fmt::format(", {} refused by the middleware", c.write_failures) : "");
}

int run_ros2_bridge(Ros2BridgeOptions o) {
  StopOnSignal signals(nullptr);
  const BodyModel model = load_body(o.subject_model);
  nodes::Ros2BridgeNodeParams p;
  p.bridge = o.bridge;
  p.bridge.tf = !o.no_tf;
  p.bridge.tf_static = !o.no_tf_static;
  p.bridge.joint_states = !o.no_joint_states;
  p.bridge.robot_description = !o.no_robot_description;
  p.bridge.tf_scope = o.tf_root_only ? nodes::TfScope::RootOnly : nodes::TfScope::AllSegments;
  if (o.duration_s > 0) p.duration_s = o.duration_s;

  const bus::BusOptions ours = to_bus_options(o.bus, "twistmocap_ros2_bridge");
  // The ROS side: --ros2-domain, else ROS_DOMAIN_ID, else our domain; --ros2-dds, else ours.
  // The same domain and vendor: one participant.
  bus::BusOptions ros = ours;
  if (o.ros2_domain) ros.domain_id = *o.ros2_domain;
  else if (const auto env = bus::ros_domain_id_from_environment()) ros.domain_id = *env;
  if (o.ros2_vendor) ros.vendor = o.ros2_vendor;
  ros.name = "twistmocap_ros2";
  auto participant = bus::make_participant(ours);
  std::unique_ptr<bus::Participant> ros_participant;
  if (ros.domain_id != ours.domain_id || (o.ros2_vendor && participant->vendor() != *o.ros2_vendor))
    ros_participant = bus::make_participant(ros);
  const bus::Participant& ros_side = ros_participant ? *ros_participant : *participant;
  nodes::Ros2BridgeNode node(*participant, ros_participant ? *ros_participant : *participant, model, p);
  signals.set([&node] { node.stop(); });
  if (!o.quiet) {
    fmt::print("twistmocap ros2-bridge: our topics on {}; ROS 2 on {} domain {}, namespace {} (subject 1: {})\n",
               describe(ours), bus::name(ros_side.vendor()), ros_side.domain_id(), p.bridge.namespace_pattern,
               nodes::ros2_subject_namespace(p.bridge.namespace_pattern, 1));
    std::fflush(stdout);
  }
  node.run();
  const auto c = node.counters().bridge;
  if (!o.quiet) {
    fmt::print("twistmocap ros2-bridge: {} skeletons ({} not calibrated: no tf), {} calibrations, {} subject(s)\n",
               c.skeletons, c.skipped_uncalibrated, c.calibrations, c.subjects);
    if (p.bridge.tf) print_topic("tf", c.tf);
    if (p.bridge.tf_static) print_topic("tf_static", c.tf_static);
    if (p.bridge.joint_states) print_topic("joint_states", c.joint_states);
    if (p.bridge.robot_description) print_topic("robot_description", c.robot_description);
    if (c.ignored_subject) fmt::print("  {} messages of subjects the namespace cannot name\n", c.ignored_subject);
    if (c.bad_stamp) fmt::print("  {} messages with stamps outside ROS time\n", c.bad_stamp);
    if (c.subject_errors) fmt::print("  {} subject(s) ignored, last: {}\n", c.subject_errors, c.last_error);
  }
  if (o.duration_s > 0 && c.skeletons == 0 && c.calibrations == 0 && !signals.received()) {
    fmt::print(stderr, "twistmocap ros2-bridge: nothing received from {} in {:g} s\n", describe(ours), o.duration_s);
    return 1;
  }
  const auto failures = c.tf.write_failures + c.tf_static.write_failures + c.joint_states.write_failures +
                        c.robot_description.write_failures;
  return failures == 0 && c.subject_errors == 0 ? 0 : 1;
}

}  // namespace

void register_ros2_bridge(CLI::App& app, int& exit_code) {
  auto* sub = app.add_subcommand(
      "ros2-bridge",
      "A participant of its own that turns the Skeleton and Calibration topics on the bus into ROS 2 topics —\n"
      "rt/tf, rt/tf_static (sensor frames from the calibration), rt/<ns>/joint_states (the URDF's ISB joints)\n"
      "and rt/<ns>/robot_description (the URDF) per subject — with no ROS install (docs/ros2.md).\n"
      "Use it when the ROS 2 side lives elsewhere — another machine, another DDS vendor, another domain\n"
      "(ROS_DOMAIN_ID) — or must be started, stopped and restarted without touching the fusion. `fusion --ros2`\n"
      "publishes the same from inside the fusion process instead: no extra hop, no second copy of each frame.\n"
      "tf and joint_states only for calibrated frames (before calibration the poses are not the segments').");
  auto o = std::make_shared<Ros2BridgeOptions>();
  add_body_options(*sub, o->subject_model);  // the URDF and nothing else needs the model
  sub->add_option("--ros2-namespace", o->bridge.namespace_pattern,
                  "ROS namespace per subject; {subject} is replaced by the subject id")
      ->capture_default_str();
  sub->add_option("--ros2-world-frame", o->bridge.world_frame,
                  "Parent frame of every pelvis, e.g. map or odom (default: <namespace>/world per subject)");
  sub->add_option("--ros2-domain", o->ros2_domain,
                  "DDS domain of the ROS 2 side (default: ROS_DOMAIN_ID if set, else --domain)")
      ->check(CLI::Range(0, 232));
  add_vendor_option(*sub, "--ros2-dds", o->ros2_vendor, "DDS vendor of the ROS 2 side (default: --dds)");
  sub->add_option("--robot-name", o->bridge.robot_name, "The URDF's robot name")->capture_default_str();
  sub->add_flag("--no-tf", o->no_tf, "Do not publish rt/tf");
  sub->add_flag("--tf-root-only", o->tf_root_only,
                "On rt/tf only world -> pelvis (let robot_state_publisher draw the rest from joint_states)");
  sub->add_flag("--no-tf-static", o->no_tf_static, "Do not publish rt/tf_static (the sensor frames)");
  sub->add_flag("--no-joint-states", o->no_joint_states, "Do not publish <namespace>/joint_states");
  sub->add_flag("--no-robot-description", o->no_robot_description, "Do not publish <namespace>/robot_description");
  sub->add_option("--duration", o->duration_s, "Stop after this many seconds (default: until SIGINT/SIGTERM)")
      ->check(CLI::PositiveNumber);
  sub->add_flag("--quiet", o->quiet, "No start and end lines");
  add_bus_options(*sub, o->bus);
  sub->callback([o, &exit_code] { exit_code = guarded("ros2-bridge", [&] { return run_ros2_bridge(*o); }); });
}

}  // namespace twistmocap::cli
