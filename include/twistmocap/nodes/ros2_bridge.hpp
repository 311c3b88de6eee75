#pragma once
// The ROS 2 face of our skeletons: turns Skeleton and Calibration messages into what a ROS 2
// user subscribes to (ROS2-NOTES.md, docs/ros2.md) and writes them on a participant:
//
//   rt/tf                      tf2_msgs/TFMessage       one per calibrated frame (Ros2Tf)
//   rt/tf_static               tf2_msgs/TFMessage       every subject's sensor frames (Ros2TfStatic)
//   rt/<ns>/joint_states       sensor_msgs/JointState   one per calibrated frame (Ros2Reliable)
//   rt/<ns>/robot_description  std_msgs/String          the URDF, once per subject (Ros2Latched)
//
// <ns> is the subject's namespace (pattern "/twistmocap/subject{subject}" by default) and the
// frame ids carry its prefix (ros2_messages.hpp). rt/tf and rt/tf_static are shared by all
// subjects; the namespaced writers are made when a subject first appears (its first skeleton
// or calibration), and the URDF is written then.
//
// tf only from calibrated frames: before calibration (Skeleton::calibrated false) the poses are
// the sensors' raw orientations, not the segments', and ROS users are better served by no tf
// (lookups fail, RViz says so) than by a confidently wrong skeleton. Such frames write neither
// tf nor joint_states (counted in skipped_uncalibrated); robot_description is written anyway.
//
// tf_static is keep-last-1, transient local, on a keyless topic: a late subscriber gets only
// the last message, so that message always holds the static transforms of ALL subjects, and it
// is rewritten whole when any subject's calibration changes.
//
// Threading: none of its own; call from one thread (the fusion's loop via its observers, or the
// bridge node's thread). counters() on that thread too.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "twistmocap/bus/participant.hpp"
#include "twistmocap/core/body/body_model.hpp"
#include "twistmocap/nodes/ros2_messages.hpp"

namespace twistmocap::nodes {

struct Ros2BridgeParams {
  /// ROS namespace of a subject; "{subject}" is replaced by the subject id. Without the
  /// placeholder the namespace serves one subject only (the first seen; others are counted in
  /// ignored_subject). Must give a valid fully qualified ROS name (bus::validate_ros2_name).
  std::string namespace_pattern = "/twistmocap/subject{subject}";
  /// Parent frame of each pelvis; empty: "<prefix>world" per subject. Another id (e.g. "map",
  /// "odom") is used as given, for every subject: no leading '/', no whitespace.
  std::string world_frame;
  bool tf = true;
  TfScope tf_scope = TfScope::AllSegments;
  bool tf_static = true;
  bool joint_states = true;
  bool robot_description = true;
  std::string robot_name = "human";  ///< the URDF's <robot name>
  /// DDS topic of tf / tf_static (empty: "rt/tf", "rt/tf_static"); tests use unique names.
  std::string tf_topic, tf_static_topic;
};

/// Per topic: messages written and writes the middleware refused.
struct Ros2TopicCounters {
  std::uint64_t written = 0;
  std::uint64_t write_failures = 0;
};

struct Ros2BridgeCounters {
  std::uint64_t skeletons = 0;             ///< skeletons offered
  std::uint64_t calibrations = 0;          ///< calibrations offered
  std::uint64_t skipped_uncalibrated = 0;  ///< skeletons not calibrated: no tf, no joint_states
  std::uint64_t ignored_subject = 0;       ///< messages of a subject the pattern cannot name, or whose writers failed
  std::uint64_t bad_stamp = 0;             ///< stamps outside builtin_interfaces/Time: message dropped
  std::uint64_t segments_skipped = 0;      ///< tf transforms left out (invalid pose or parent pose)
  std::uint64_t tf_static_unchanged = 0;   ///< calibrations that changed no static transform
  Ros2TopicCounters tf, tf_static, joint_states, robot_description;
  std::uint32_t subjects = 0;              ///< subjects seen (with a namespace, or failed)
  std::uint64_t subject_errors = 0;        ///< subjects whose writers could not be made: ignored
  std::string last_error;                  ///< the last of those, for the log
};

class Ros2Bridge {
 public:
  /// Throws std::invalid_argument for a bad namespace pattern, world frame or robot name;
  /// BusError when the tf writers cannot be made. A subject's writers that cannot be made later
  /// (when it appears) are counted in subject_errors and that subject is ignored.
  Ros2Bridge(bus::Participant& participant, BodyModel model, Ros2BridgeParams params = {});
  ~Ros2Bridge();
  Ros2Bridge(const Ros2Bridge&) = delete;
  Ros2Bridge& operator=(const Ros2Bridge&) = delete;

  /// tf and joint_states of the frame (when calibrated); the subject's writers on first sight.
  void on_skeleton(const bus::Skeleton& skeleton);
  /// The subject's sensor frames; tf_static rewritten whole when they changed.
  void on_calibration(const bus::Calibration& calibration);

  /// The namespace of a subject under the pattern, e.g. "/twistmocap/subject3".
  std::string subject_namespace(std::uint32_t subject_id) const;
  const Ros2BridgeCounters& counters() const { return counters_; }

 private:
  struct Subject;
  Subject* subject(std::uint32_t subject_id);  ///< null: ignore the message
  std::unique_ptr<Subject> make_subject(std::uint32_t subject_id);
  void write_tf_static();

  bus::Participant& participant_;
  BodyModel model_;
  Ros2BridgeParams params_;
  std::unique_ptr<bus::Writer<bus::ros2::TFMessage>> tf_writer_, tf_static_writer_;
  std::map<std::uint32_t, std::unique_ptr<Subject>> subjects_;
  std::map<std::uint32_t, std::vector<bus::ros2::TransformStamped>> static_transforms_;  ///< per subject
  bus::ros2::TFMessage tf_message_;  ///< reused frame after frame
  bus::ros2::JointState joint_state_;
  Ros2BridgeCounters counters_;
};

/// The namespace for a subject: the pattern with every "{subject}" replaced by the id, checked
/// with bus::validate_ros2_name. Throws std::invalid_argument naming the pattern and the fault
/// (e.g. "/twistmocap/{subject}" gives "/twistmocap/1": a token starting with a digit).
std::string ros2_subject_namespace(const std::string& pattern, std::uint32_t subject_id);

}  // namespace twistmocap::nodes
