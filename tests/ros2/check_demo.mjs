#!/usr/bin/env node
// Checks what ros2_listen.mjs received from the ROS 2 bridge of a running demo against the URDF
// `twistmocap urdf --prefix <prefix>` writes for the same body: tf frames are the URDF's
// segment links (its links without the "_link" of the revolute chains' intermediate links)
// under <prefix>world, rotations unit quaternions; joint_states names the URDF's movable
// joints with as many finite positions; robot_description holds a URDF with the same links
// and joints; tf_static puts each <prefix>imu_<id> under a segment.
//
// usage: check_demo.mjs <client.jsonl> <urdf file> <prefix, e.g. twistmocap/subject1/> <ns topic
//          prefix, e.g. rt/twistmocap/subject1/> <min tf and joint_states samples>
import fs from "node:fs";
import { readJsonLines, Verdict } from "./jsonl.mjs";

const [clientFile, urdfFile, prefix, topicPrefix, minText] = process.argv.slice(2);
const minSamples = Number(minText);
if (!clientFile || !urdfFile || prefix === undefined || !topicPrefix || !(minSamples > 0)) {
  process.stderr.write("usage: check_demo.mjs <client.jsonl> <urdf> <frame prefix> <topic prefix> <min samples>\n");
  process.exit(2);
}

/// Link names and movable (non-fixed) joint names of a URDF text.
function urdfNames(xml) {
  const links = [...xml.matchAll(/<link\s+name="([^"]+)"/g)].map((m) => m[1]);
  const joints = [...xml.matchAll(/<joint\s+name="([^"]+)"\s+type="([^"]+)"/g)]
    .filter((m) => m[2] !== "fixed")
    .map((m) => m[1]);
  return { links, joints };
}
const sameSet = (a, b) => a.length === b.length && new Set(a).size === a.length && a.every((x) => b.includes(x));

const v = new Verdict("check_demo");
const client = readJsonLines(clientFile);
const urdf = urdfNames(fs.readFileSync(urdfFile, "utf8"));
const segments = urdf.links.filter((l) => !l.endsWith("_link"));
const world = `${prefix}world`;
v.check(segments.length > 0 && urdf.joints.length > 0, `no links or joints in ${urdfFile}`);
v.check(!client.some((r) => r.event === "decode_error"), "decode errors in the client output");

const types = {
  "rt/tf": "tf2_msgs::msg::dds_::TFMessage_",
  [`${topicPrefix}joint_states`]: "sensor_msgs::msg::dds_::JointState_",
  [`${topicPrefix}robot_description`]: "std_msgs::msg::dds_::String_",
};
for (const [topic, type] of Object.entries(types)) {
  const pubs = client.filter((r) => r.event === "publication" && r.topic === topic);
  v.check(pubs.length > 0, `${topic}: no publication`);
  for (const p of pubs) v.check(p.type === type, `${topic}: type ${p.type}, expected ${type}`);
}
const samples = (topic) => client.filter((r) => r.event === "sample" && r.topic === topic).map((r) => r.message);

const tf = samples("rt/tf");
v.check(tf.length >= minSamples, `rt/tf: ${tf.length} samples, expected at least ${minSamples}`);
const children = new Set();
for (const m of tf)
  for (const t of m.transforms) {
    children.add(t.child_frame_id);
    v.check(t.header.frame_id === world || segments.includes(t.header.frame_id), `tf parent ${t.header.frame_id}`);
    v.check(segments.includes(t.child_frame_id), `tf child ${t.child_frame_id} is no URDF segment link`);
    const q = t.transform.rotation;
    v.check(Math.abs(Math.hypot(q.x, q.y, q.z, q.w) - 1) <= 1e-9, `tf ${t.child_frame_id}: non-unit rotation`);
  }
v.check(segments.every((s) => children.has(s)), `tf lacks segments: ${segments.filter((s) => !children.has(s)).join(", ")}`);

const joints = samples(`${topicPrefix}joint_states`);
v.check(joints.length >= minSamples, `joint_states: ${joints.length} samples, expected at least ${minSamples}`);
for (const m of joints.slice(0, 50)) {
  v.check(sameSet(m.name, urdf.joints), `joint_states names differ from the URDF's movable joints (${m.name.length} vs ${urdf.joints.length})`);
  v.check(m.position.length === m.name.length && m.position.every(Number.isFinite), "joint_states positions");
}

// tf_static (after the calibration): each sensor's frame under its segment.
const statics = samples("rt/tf_static");
v.check(statics.length >= 1, "rt/tf_static: no sample");
const imuFrame = new RegExp(`^${prefix.replace(/[/.]/g, "\\$&")}imu_[0-9]+$`);
for (const m of statics)
  for (const t of m.transforms) {
    v.check(segments.includes(t.header.frame_id), `tf_static parent ${t.header.frame_id} is no segment`);
    v.check(imuFrame.test(t.child_frame_id), `tf_static child ${t.child_frame_id} is no ${prefix}imu_<id>`);
  }

const description = samples(`${topicPrefix}robot_description`);
v.check(description.length >= 1, "robot_description: no sample");
for (const m of description) {
  const got = urdfNames(m.data);
  v.check(sameSet(got.links, urdf.links), "robot_description links differ from twistmocap urdf's");
  v.check(sameSet(got.joints, urdf.joints), "robot_description joints differ from twistmocap urdf's");
}
v.finish(`tf=${tf.length} (${children.size} frames) tf_static=${statics.length} (${statics[0]?.transforms.length ?? 0} sensors) joint_states=${joints.length} (${urdf.joints.length} joints) robot_description=${description.length}`);
