// fastskel.js against the generic decoder: random Skeletons written by rosmsg2-serialization's writer
// (schema text as src/bus/cdr.cpp kSkeleton), read back by the fast reader and by MessageReader.
// node src/web/app/test/fastskel.test.mjs (exit 1 on any difference)
import { parse } from "@foxglove/rosmsg";
import { MessageReader, MessageWriter } from "@foxglove/rosmsg2-serialization";
import { makeSkeletonReader, differences } from "../src/fastskel.js";
const V = "float64 x\nfloat64 y\nfloat64 z\n", Q = "float64 w\nfloat64 x\nfloat64 y\nfloat64 z\n", sep = "=".repeat(80);
const text = "uint32 subject_id\nuint32 source_id\nuint64 frame_sequence\nint64 frame_stamp_ns\nint64 oldest_sensor_stamp_ns\nint64 newest_sensor_stamp_ns\nint64 first_sample_publish_stamp_ns\nint64 completing_sample_publish_stamp_ns\nint64 fusion_publish_stamp_ns\nuint8 fusion_state\nbool calibrated\ntwistmocap_msgs/SegmentPose[15] segments\ntwistmocap_msgs/JointAngles[14] joints\n" +
  `${sep}\nMSG: twistmocap_msgs/SegmentPose\ntwistmocap_msgs/Vector3 world_p_segment\ntwistmocap_msgs/Quaternion world_r_segment\nbool valid\nbool stale\n` +
  `${sep}\nMSG: twistmocap_msgs/JointAngles\ntwistmocap_msgs/Vector3 world_p_joint\nbool position_valid\nfloat64 isb_first_deg\nfloat64 isb_second_deg\nfloat64 isb_third_deg\nbool isb_gimbal_lock\nbool isb_valid\nfloat64 inter_segment_deg\nbool inter_segment_valid\nfloat64 twist_angle_deg\ntwistmocap_msgs/Vector3 twist_axis\nbool twist_valid\n` +
  `${sep}\nMSG: twistmocap_msgs/Quaternion\n${Q}${sep}\nMSG: twistmocap_msgs/Vector3\n${V}`;
const defs = parse(text, { ros2: true });
const w = new MessageWriter(defs), r = new MessageReader(defs), fast = makeSkeletonReader(defs);
const rnd = () => Math.random() * 200 - 100, b = () => Math.random() < 0.5;
const vec = () => ({ x: rnd(), y: rnd(), z: rnd() });
let bad = 0;
for (let n = 0; n < 500; n++) {
  const m = { subject_id: n, source_id: 7, frame_sequence: BigInt(n) * 1234567n, frame_stamp_ns: 1797913846549748000n + BigInt(n), oldest_sensor_stamp_ns: 1n, newest_sensor_stamp_ns: 2n,
    first_sample_publish_stamp_ns: -5n, completing_sample_publish_stamp_ns: 6n, fusion_publish_stamp_ns: 9n, fusion_state: n % 5, calibrated: b(),
    segments: Array.from({ length: 15 }, () => ({ world_p_segment: vec(), world_r_segment: { w: rnd(), ...vec() }, valid: b(), stale: b() })),
    joints: Array.from({ length: 14 }, () => ({ world_p_joint: vec(), position_valid: b(), isb_first_deg: rnd(), isb_second_deg: rnd(), isb_third_deg: rnd(), isb_gimbal_lock: b(), isb_valid: b(), inter_segment_deg: rnd(), inter_segment_valid: b(), twist_angle_deg: rnd(), twist_axis: vec(), twist_valid: b() })) };
  const bytes = w.writeMessage(m);
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const d = differences(r.readMessage(view), fast.readInto(view, fast.create()));
  if (d.length) { bad++; if (bad < 3) console.log(d.slice(0, 3)); }
  if (fast.subjectId(view) !== n) bad++;
}
console.log(`fastskel: ${bad} of 500 random skeletons differ; layout ${fast.size} bytes`);
process.exit(bad ? 1 : 0);
