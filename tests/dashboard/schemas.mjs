// The ros2msg schema texts of our CDR channels, as src/bus/cdr.cpp writes them (kSkeleton etc.,
// joined by full_text()), the body model's names (core/body/segment.hpp) and the CDR codecs
// (@foxglove/rosmsg + @foxglove/rosmsg2-serialization). Shared by the mock server, which
// encodes with them, and the test driver's own client, which decodes with them: the page has
// its own decoder, so a page that decodes a field wrongly disagrees with these.
import { parse } from "@foxglove/rosmsg";
import { MessageReader, MessageWriter } from "@foxglove/rosmsg2-serialization";

const DEF = {
  "twistmocap_msgs/msg/Quaternion": "float64 w\nfloat64 x\nfloat64 y\nfloat64 z\n",
  "twistmocap_msgs/msg/Vector3": "float64 x\nfloat64 y\nfloat64 z\n",
  "twistmocap_msgs/msg/SegmentPose":
    "twistmocap_msgs/Vector3 world_p_segment\ntwistmocap_msgs/Quaternion world_r_segment\n" +
    "bool valid\nbool stale\n",
  "twistmocap_msgs/msg/JointAngles":
    "twistmocap_msgs/Vector3 world_p_joint\nbool position_valid\n" +
    "float64 isb_first_deg\nfloat64 isb_second_deg\nfloat64 isb_third_deg\n" +
    "bool isb_gimbal_lock\nbool isb_valid\n" +
    "float64 inter_segment_deg\nbool inter_segment_valid\n" +
    "float64 twist_angle_deg\ntwistmocap_msgs/Vector3 twist_axis\nbool twist_valid\n",
  "twistmocap_msgs/msg/Skeleton":
    "# twistmocap/skeleton: one fused full-body frame (idl/Skeleton.idl)\n" +
    "uint32 subject_id\nuint32 source_id\nuint64 frame_sequence\nint64 frame_stamp_ns\n" +
    "int64 oldest_sensor_stamp_ns\nint64 newest_sensor_stamp_ns\n" +
    "int64 first_sample_publish_stamp_ns\nint64 completing_sample_publish_stamp_ns\nint64 fusion_publish_stamp_ns\n" +
    "uint8 fusion_state\nbool calibrated\n" +
    "twistmocap_msgs/SegmentPose[15] segments\ntwistmocap_msgs/JointAngles[14] joints\n",
  "twistmocap_msgs/msg/SegmentCalibration":
    "uint32 sensor_id\nuint8 status\n" +
    "twistmocap_msgs/Quaternion sensor_r_segment\n" +
    "twistmocap_msgs/Quaternion world_r_earth\n",
  "twistmocap_msgs/msg/Calibration":
    "# twistmocap/calibration (idl/Calibration.idl)\n" +
    "uint32 subject_id\nuint32 source_id\nuint64 sequence_number\nint64 stamp_ns\n" +
    "uint8 pose\ntwistmocap_msgs/SegmentCalibration[15] segments\n",
  "twistmocap_msgs/msg/SensorHealth":
    "uint32 sensor_id\nbool present\nuint64 received\nuint64 accepted\n" +
    "uint64 rejected_nan\nuint64 rejected_non_unit\nuint64 rejected_sequence\n" +
    "uint64 rejected_future_stamp\nuint32 deadline_missed\nbool stale\nbool alive\n" +
    "uint32 filter_flags\nint64 last_sensor_stamp_ns\n",
  "twistmocap_msgs/msg/Status":
    "# twistmocap/status (idl/Status.idl)\n" +
    "uint32 subject_id\nuint32 source_id\nint64 stamp_ns\nuint8 fusion_state\n" +
    "uint64 frames_published\nuint64 frames_incomplete\nuint64 rejected_unknown_sensor\n" +
    "twistmocap_msgs/SensorHealth[15] sensors\n",
  "builtin_interfaces/msg/Time": "int32 sec\nuint32 nanosec\n",
  "std_msgs/msg/Header": "builtin_interfaces/Time stamp\nstring frame_id\n",
  "geometry_msgs/msg/Vector3": "float64 x\nfloat64 y\nfloat64 z\n",
  "geometry_msgs/msg/Quaternion": "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n",
  "geometry_msgs/msg/Transform": "Vector3 translation\nQuaternion rotation\n",
  "geometry_msgs/msg/TransformStamped": "std_msgs/Header header\nstring child_frame_id\nTransform transform\n",
  "tf2_msgs/msg/TFMessage": "geometry_msgs/TransformStamped[] transforms\n",
};

/// cdr.cpp's full_text(): the top definition, then each dependency after rosbag2's delimiter.
function fullText(top, deps) {
  let s = DEF[top];
  for (const d of deps) {
    const [pkg, , type] = d.split("/");
    s += "=".repeat(80) + `\nMSG: ${pkg}/${type}\n` + DEF[d];
  }
  return s;
}

const Q = "twistmocap_msgs/msg/Quaternion";
const V = "twistmocap_msgs/msg/Vector3";
export const SCHEMAS = {
  "twistmocap_msgs/msg/Skeleton": fullText("twistmocap_msgs/msg/Skeleton",
    ["twistmocap_msgs/msg/SegmentPose", "twistmocap_msgs/msg/JointAngles", Q, V]),
  "twistmocap_msgs/msg/Calibration": fullText("twistmocap_msgs/msg/Calibration",
    ["twistmocap_msgs/msg/SegmentCalibration", Q]),
  "twistmocap_msgs/msg/Status": fullText("twistmocap_msgs/msg/Status", ["twistmocap_msgs/msg/SensorHealth"]),
  "tf2_msgs/msg/TFMessage": fullText("tf2_msgs/msg/TFMessage",
    ["geometry_msgs/msg/TransformStamped", "std_msgs/msg/Header", "builtin_interfaces/msg/Time",
     "geometry_msgs/msg/Transform", "geometry_msgs/msg/Vector3", "geometry_msgs/msg/Quaternion"]),
};

/// A CDR reader for a channel's schema text (the schema the server advertised, so that a
/// server whose schema differs from cdr.cpp's is decoded as it says, and then disagrees).
export function cdrReader(schemaText) {
  const reader = new MessageReader(parse(schemaText, { ros2: true }));
  return (bytes) => reader.readMessage(bytes);
}
export function cdrWriter(schemaName) {
  const writer = new MessageWriter(parse(SCHEMAS[schemaName], { ros2: true }));
  return (message) => writer.writeMessage(message);
}

// core/body/segment.hpp
export const SEGMENT_NAMES = [
  "pelvis", "torso", "head", "left_upper_arm", "left_forearm", "left_hand", "right_upper_arm",
  "right_forearm", "right_hand", "left_thigh", "left_shank", "left_foot", "right_thigh",
  "right_shank", "right_foot"];
export const JOINT_NAMES = [
  "waist", "neck", "left_shoulder", "left_elbow", "left_wrist", "right_shoulder", "right_elbow",
  "right_wrist", "left_hip", "left_knee", "left_ankle", "right_hip", "right_knee", "right_ankle"];
/// kJointParent: joint j moves segment j+1 relative to this parent.
export const JOINT_PARENT = [0, 1, 1, 3, 4, 1, 6, 7, 0, 9, 10, 0, 12, 13];
export const JOINT_LEFT_KNEE = 9;

/// world_R_segment · v for a twistmocap Quaternion {w,x,y,z}.
export function rotate(q, v) {
  const { w, x, y, z } = q;
  // v + 2w(u×v) + 2u×(u×v), u = (x,y,z)
  const c1 = [y * v[2] - z * v[1], z * v[0] - x * v[2], x * v[1] - y * v[0]];
  const c2 = [y * c1[2] - z * c1[1], z * c1[0] - x * c1[2], x * c1[1] - y * c1[0]];
  return [v[0] + 2 * (w * c1[0] + c2[0]), v[1] + 2 * (w * c1[1] + c2[1]), v[2] + 2 * (w * c1[2] + c2[2])];
}
