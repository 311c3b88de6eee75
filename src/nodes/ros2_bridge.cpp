// The ROS 2 bridge: shared tf writers, per-subject namespaced writers, tf_static as one
// message of every subject's sensor frames.

#include "twistmocap/nodes/ros2_bridge.hpp"

#include <stdexcept>

#include "twistmocap/bus/error.hpp"
#include "twistmocap/bus/ros2_names.hpp"
#include "twistmocap/io/urdf.hpp"

namespace twistmocap::nodes {

namespace {

constexpr std::string_view kPlaceholder = "{subject}";

void check_frame_id(const std::string& frame) {
  if (frame.front() == '/')
    throw std::invalid_argument("ROS 2 world frame \"" + frame + "\": tf2 frame ids have no leading '/'");
  for (std::size_t i = 0; i < frame.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(frame[i]);
    if (c <= ' ' || c >= 0x7f)
      throw std::invalid_argument("ROS 2 world frame \"" + frame + "\": character " + std::to_string(i + 1) +
                                  " is a space, control or non-ASCII character");
  }
}

template <class T>
void write(bus::Writer<T>& w, const T& message, Ros2TopicCounters& c) {
  if (w.write(message)) ++c.written;
  else ++c.write_failures;
}

}  // namespace

std::string ros2_subject_namespace(const std::string& pattern, std::uint32_t subject_id) {
  std::string ns;
  for (std::size_t i = 0; i < pattern.size();) {
    if (pattern.compare(i, kPlaceholder.size(), kPlaceholder) == 0) {
      ns += std::to_string(subject_id);
      i += kPlaceholder.size();
    } else {
      ns += pattern[i++];
    }
  }
  try {
    bus::validate_ros2_name(ns, "ROS 2 namespace");
  } catch (const bus::BusError& e) {
    throw std::invalid_argument("ROS 2 namespace pattern \"" + pattern + "\" gives \"" + ns + "\" for subject " +
                                std::to_string(subject_id) + ": " + e.what() +
                                " (the placeholder is {subject}; e.g. /twistmocap/subject{subject})");
  }
  return ns;
}

struct Ros2Bridge::Subject {
  std::string ros_namespace;
  std::string prefix;       ///< tf frame prefix
  std::string world_frame;  ///< pelvis parent
  std::unique_ptr<bus::Writer<bus::ros2::JointState>> joint_states;
  std::unique_ptr<bus::Writer<bus::ros2::String>> robot_description;
};

Ros2Bridge::Ros2Bridge(bus::Participant& participant, BodyModel model, Ros2BridgeParams params)
    : participant_(participant), model_(std::move(model)), params_(std::move(params)) {
  (void)ros2_subject_namespace(params_.namespace_pattern, 1);  // fail now, not with the first subject
  if (!params_.world_frame.empty()) check_frame_id(params_.world_frame);
  io::UrdfOptions urdf;
  urdf.robot_name = params_.robot_name;
  (void)io::body_model_urdf(model_, urdf);  // a bad robot name fails now too
  if (params_.tf) {
    bus::WriterOptions o;
    o.qos = bus::QosProfile::Ros2Tf;
    o.topic_name = params_.tf_topic;
    tf_writer_ = participant_.make_writer<bus::ros2::TFMessage>(o);
  }
  if (params_.tf_static) {
    bus::WriterOptions o;
    o.qos = bus::QosProfile::Ros2TfStatic;
    o.topic_name = params_.tf_static_topic.empty() ? std::string(bus::topic_name(bus::Topic::Ros2TfStatic))
                                                   : params_.tf_static_topic;
    tf_static_writer_ = participant_.make_writer<bus::ros2::TFMessage>(o);
  }
}

Ros2Bridge::~Ros2Bridge() = default;

std::string Ros2Bridge::subject_namespace(std::uint32_t subject_id) const {
  return ros2_subject_namespace(params_.namespace_pattern, subject_id);
}

Ros2Bridge::Subject* Ros2Bridge::subject(std::uint32_t subject_id) {
  if (const auto it = subjects_.find(subject_id); it != subjects_.end()) return it->second.get();
  const bool one_namespace = params_.namespace_pattern.find(kPlaceholder) == std::string::npos;
  if (one_namespace && !subjects_.empty()) return nullptr;  // its frames and topics are taken
  std::unique_ptr<Subject> s;
  try {
    s = make_subject(subject_id);
  } catch (const std::exception& e) {  // e.g. the middleware refused a writer: the others go on
    ++counters_.subject_errors;
    counters_.last_error = "subject " + std::to_string(subject_id) + ": " + e.what();
  }
  Subject* raw = s.get();
  subjects_.emplace(subject_id, std::move(s));  // a failed subject stays null: not retried every frame
  counters_.subjects = static_cast<std::uint32_t>(subjects_.size());
  return raw;
}

std::unique_ptr<Ros2Bridge::Subject> Ros2Bridge::make_subject(std::uint32_t subject_id) {
  auto s = std::make_unique<Subject>();
  s->ros_namespace = subject_namespace(subject_id);
  s->prefix = bus::ros2_frame_prefix(s->ros_namespace);
  s->world_frame = params_.world_frame.empty() ? s->prefix + "world" : params_.world_frame;
  if (params_.joint_states) {
    bus::WriterOptions o;
    o.qos = bus::QosProfile::Ros2Reliable;
    o.topic_name = bus::ros2_dds_topic(bus::ros2_join(s->ros_namespace, "joint_states"));
    s->joint_states = participant_.make_writer<bus::ros2::JointState>(o);
  }
  if (params_.robot_description) {
    bus::WriterOptions o;
    o.qos = bus::QosProfile::Ros2Latched;
    o.topic_name = bus::ros2_dds_topic(bus::ros2_join(s->ros_namespace, "robot_description"));
    s->robot_description = participant_.make_writer<bus::ros2::String>(o);
    io::UrdfOptions urdf;
    urdf.prefix = s->prefix;
    urdf.robot_name = params_.robot_name;
    write(*s->robot_description, bus::ros2::String{io::body_model_urdf(model_, urdf)}, counters_.robot_description);
  }
  return s;
}

void Ros2Bridge::on_skeleton(const bus::Skeleton& skeleton) {
  ++counters_.skeletons;
  Subject* s = subject(skeleton.subject_id);
  if (s == nullptr) {
    ++counters_.ignored_subject;
    return;
  }
  if (!skeleton.calibrated) {
    ++counters_.skipped_uncalibrated;
    return;
  }
  try {
    if (tf_writer_) {
      counters_.segments_skipped += skeleton_tf(skeleton, s->prefix, s->world_frame, params_.tf_scope, tf_message_);
      if (!tf_message_.transforms.empty()) write(*tf_writer_, tf_message_, counters_.tf);
    }
    if (s->joint_states) {
      (void)skeleton_joint_state(skeleton, joint_state_);
      if (!joint_state_.name.empty()) write(*s->joint_states, joint_state_, counters_.joint_states);
    }
  } catch (const std::out_of_range&) {  // the stamp (checked first by each conversion)
    ++counters_.bad_stamp;
  }
}

void Ros2Bridge::on_calibration(const bus::Calibration& calibration) {
  ++counters_.calibrations;
  Subject* s = subject(calibration.subject_id);
  if (s == nullptr) {
    ++counters_.ignored_subject;
    return;
  }
  std::vector<bus::ros2::TransformStamped> transforms;
  try {
    transforms = calibration_tf_static(calibration, s->prefix);
  } catch (const std::out_of_range&) {
    ++counters_.bad_stamp;
    return;
  }
  auto& current = static_transforms_[calibration.subject_id];
  if (transforms == current) {
    ++counters_.tf_static_unchanged;
    return;
  }
  current = std::move(transforms);
  write_tf_static();
}

void Ros2Bridge::write_tf_static() {
  if (!tf_static_writer_) return;
  bus::ros2::TFMessage all;
  for (const auto& [id, transforms] : static_transforms_)
    all.transforms.insert(all.transforms.end(), transforms.begin(), transforms.end());
  write(*tf_static_writer_, all, counters_.tf_static);
}

}  // namespace twistmocap::nodes
