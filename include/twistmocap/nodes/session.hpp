#pragma once
// The layout of a recorded session (`twistmocap record`, docs/recording.md) in one place: an MCAP
// file, "ros2" profile, one channel per bus topic with the ros2msg schema of its type and CDR
// payloads (bus/cdr.hpp), so Foxglove, Lichtblick and `ros2 bag` open it.
//
//   channel topic        = the ROS name of the DDS topic: "twistmocap/imu" → "/twistmocap/imu",
//                          "rt/tf" → "/tf", "rt/twistmocap/subject1/joint_states" →
//                          "/twistmocap/subject1/joint_states"
//   channel metadata     = "offered_qos_profiles" (rosbag2's YAML of the writers' QoS, which
//                          `ros2 bag play` offers again) and "twistmocap/dds_topic"
//   message log_time     = the recorder's CLOCK_REALTIME when it received the sample
//   message publish_time = the source's own stamp (ImuSample::publish_stamp_ns, …)
//   message sequence     = the recorder's per-channel counter (0, 1, 2, …: a hole in the file
//                          would show); the publishers' own numbers stay in the payload
//   metadata record      = "twistmocap/session" (SessionMetadata), written first, so a file cut
//                          short by a crash still has it; body model and sensor map also as
//                          attachments "body.yaml" / "sensors.yaml"
//
// Reading back (read_session) decodes our topics by schema name, whatever the topic name.

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "twistmocap/bus/messages.hpp"
#include "twistmocap/bus/qos.hpp"
#include "twistmocap/bus/ros2_messages.hpp"
#include "twistmocap/core/body/sensor_map.hpp"
#include "twistmocap/io/mcap_writer.hpp"

namespace twistmocap::nodes {

inline constexpr std::string_view kSessionMetadataName = "twistmocap/session";
/// Version of the session layout (metadata key "format_version").
inline constexpr int kSessionFormatVersion = 1;

/// The ROS name of a DDS topic: "rt/x" → "/x", any other "y" → "/y".
std::string session_topic(std::string_view dds_topic);

/// rosbag2's "offered_qos_profiles" value for one writer with this QoS: a YAML sequence of one
/// profile in the integer form every rosbag2 since Foxy reads (history 1 = keep last,
/// reliability 1 reliable / 2 best effort, durability 1 transient local / 2 volatile,
/// liveliness 1 automatic; infinite durations as {sec: 9223372036, nsec: 854775807}).
std::string offered_qos_profiles_yaml(const bus::QosSpec& qos);

/// What the session record says about the recording.
struct SessionMetadata {
  std::vector<std::uint32_t> subject_ids;  ///< the subjects recorded (may be empty: "any")
  std::optional<double> height_m;          ///< body height given to the recorder [m]
  std::string body_model_yaml;             ///< body-model YAML text (docs/body-model.md)
  std::string sensor_map_yaml;             ///< sensor-map YAML text
  std::string notes;
  std::vector<std::string> trials;         ///< trial labels
  std::string vendor;                      ///< the recorder's DDS vendor ("fastdds" | "cyclone")
  int domain = 0;
  std::int64_t start_time_ns = 0;          ///< CLOCK_REALTIME when recording started
  std::string twistmocap_version;          ///< filled by the writer when empty
  int format_version = kSessionFormatVersion;
  bool ros2 = false;                       ///< the ROS 2 topics were recorded too

  /// The metadata record's key/value map (values are text; lists comma-separated, trials one
  /// per line).
  std::map<std::string, std::string> to_record() const;
  /// Inverse of to_record(); unknown keys are ignored. Throws io::InputError(source, …) for a
  /// malformed number.
  static SessionMetadata from_record(const std::map<std::string, std::string>& values, const std::string& source);
};

/// The version this build writes ("0.1.0").
std::string_view twistmocap_version();

/// Sensor-map YAML of a map (docs/body-model.md), for the metadata when no file was given.
std::string sensor_map_yaml(const SensorMap& map);
/// The smallest body-model YAML: a model scaled from the height (make_body_model).
std::string body_model_yaml(double height_m, const std::string& subject = {});

/// A session file being written: channels made on first use per (type, DDS topic), messages
/// encoded with bus::cdr. Not thread-safe (the recorder's writer thread owns it).
class SessionWriter {
 public:
  /// Creates the file and writes the metadata record and attachments. Throws io::McapWriteError.
  SessionWriter(const std::string& path, const io::McapWriterOptions& options, SessionMetadata metadata);
  ~SessionWriter();
  SessionWriter(const SessionWriter&) = delete;
  SessionWriter& operator=(const SessionWriter&) = delete;

  /// One message on the channel of `dds_topic` (made on first use with the QoS's profile YAML).
  /// Defined for the bus messages and ros2::TFMessage / JointState / String. Throws McapWriteError.
  template <class T>
  void write(const T& message, std::string_view dds_topic, const bus::QosSpec& qos, std::uint64_t log_time_ns,
             std::uint64_t publish_time_ns);

  /// The file itself: flush(), close(), messages_written(), bytes_written().
  io::McapWriter& file();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One recorded message with its file stamps.
template <class T>
struct Recorded {
  T message{};
  std::uint64_t log_time_ns = 0;
  std::uint64_t publish_time_ns = 0;
  std::uint32_t sequence = 0;  ///< the channel's counter
};

/// Everything read back from a session file, our topics decoded, in file order.
struct SessionContents {
  std::optional<SessionMetadata> metadata;  ///< nullopt: no "twistmocap/session" record
  std::vector<Recorded<bus::ImuSample>> imu;  ///< twistmocap/imu and the elements of twistmocap/imu_hub samples
  std::vector<Recorded<bus::Skeleton>> skeletons;
  std::vector<Recorded<bus::Calibration>> calibrations;
  std::vector<Recorded<bus::Status>> status;
  std::vector<Recorded<bus::Command>> commands;
  std::map<std::string, std::uint64_t> messages_per_topic;  ///< every channel, ROS ones included
  bool truncated = false;            ///< the file ended before its footer (a killed recorder)
  std::string truncation_reason;
};

/// Reads and decodes a session. Throws io::InputError when the file is not MCAP or a message of
/// our schemas does not decode (the reason names the topic and the message's sequence).
SessionContents read_session(const std::string& path);

/// One subject's samples per sensor id, each sensor's in sequence-number order (duplicates,
/// e.g. from two recordings merged, dropped).
std::map<std::uint32_t, std::vector<bus::ImuSample>> imu_by_sensor(const SessionContents& session,
                                                                   std::uint32_t subject_id);

/// The subject ids that appear in the session's samples, skeletons or calibrations, ascending.
std::vector<std::uint32_t> session_subjects(const SessionContents& session);

}  // namespace twistmocap::nodes
