// Message definitions the independent client decodes with: ROS 2 types from
// @foxglove/rosmsg-msgs-common (Jazzy or Humble layouts: Header without seq), and twistmocap's
// own ImuSample written by hand from idl/ImuSample.idl + idl/Common.idl (also plain XCDR1 CDR).
import { createRequire } from "node:module";
import { parse } from "@foxglove/rosmsg";

const require = createRequire(import.meta.url);
const common = require("@foxglove/rosmsg-msgs-common");

// idl/ImuSample.idl field by field (keys are ordinary fields in the CDR payload). Note the
// twistmocap Quaternion is w, x, y, z — unlike geometry_msgs/Quaternion.
const IMU_SAMPLE_MSG = `
uint32 subject_id
uint32 sensor_id
uint64 sequence_number
int64 sensor_stamp_ns
int64 publish_stamp_ns
twistmocap/Quaternion earth_r_sensor
uint32 filter_flags
bool has_gyro
bool has_acc
bool has_mag
twistmocap/Vector3 gyro_rad_s
twistmocap/Vector3 acc_m_s2
twistmocap/Vector3 mag_ut
================================================================================
MSG: twistmocap/Quaternion
float64 w
float64 x
float64 y
float64 z
================================================================================
MSG: twistmocap/Vector3
float64 x
float64 y
float64 z
`;

/// Our own (non-ROS) types by DDS type name: definitions and whether the topic is keyed.
const OWN_TYPES = {
  "twistmocap::msg::ImuSample": { msg: IMU_SAMPLE_MSG, keyed: true },
};

/// "pkg/msg/Type" → "pkg::msg::dds_::Type_" (ROS2-NOTES.md "Names").
export function ros2DdsTypeName(rosType) {
  const parts = rosType.split("/");
  if (parts.length !== 3 || parts[1] !== "msg" || parts.some((p) => p === ""))
    throw new Error(`not a ROS 2 message type "pkg/msg/Type": ${rosType}`);
  return `${parts[0]}::msg::dds_::${parts[2]}_`;
}

/// What the client needs to subscribe to and decode one type. `type` is either a ROS type
/// (pkg/msg/Type) or one of our DDS type names (twistmocap::msg::…).
export function resolveType(type, distro) {
  if (type.includes("::")) {
    const own = OWN_TYPES[type];
    if (own === undefined) throw new Error(`no definition for DDS type ${type}`);
    return { ddsTypeName: type, keyed: own.keyed, definitions: parse(own.msg, { ros2: true }) };
  }
  const defs = common[`ros2${distro}`];
  if (defs === undefined) throw new Error(`unknown ROS 2 distro ${distro}`);
  const [pkg, , name] = type.split("/");
  const root = defs[`${pkg}/${name}`];
  if (root === undefined) throw new Error(`no ${distro} definition for ${type}`);
  // The reader takes the root first, then every type it may refer to (by name).
  const rest = Object.values(defs).filter((d) => d !== root);
  return { ddsTypeName: ros2DdsTypeName(type), keyed: false, definitions: [root, ...rest] };
}
