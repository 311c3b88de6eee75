#!/usr/bin/env node
// Compares what ros2_listen.mjs decoded with what ros2_fixture_publisher wrote: every received
// sample must be one of the written messages (strings and array lengths exact, numbers within
// 1e-9), each publication announced with the exact ROS DDS type name, the expected vendor and
// the ROS QoS, and its USER_DATA — when the writer sends it — "typehash=<Jazzy hash>;".
//
// usage: check_fixture.mjs <client.jsonl> <expected.jsonl> <vendor> <min samples per volatile topic>
//          --latched <present|absent>   latched topics (tf_static, robot_description) must
//                                        arrive / must not arrive (a known vendor limit)
// exit 0 pass, 1 fail, 2 usage. Prints per topic what was seen (counts, USER_DATA visibility).
import { readJsonLines, Verdict } from "./jsonl.mjs";

const args = process.argv.slice(2);
const [clientFile, expectedFile, vendor, minText, flag, latched] = args;
const minSamples = Number(minText);
if (!clientFile || !expectedFile || !vendor || !(minSamples > 0) || flag !== "--latched" || !["present", "absent"].includes(latched)) {
  process.stderr.write("usage: check_fixture.mjs <client.jsonl> <expected.jsonl> <vendor> <min> --latched present|absent\n");
  process.exit(2);
}

// From the Jazzy .msg files with rosidl's own code (ROS2-NOTES.md, type_hashes_jazzy.json):
// written here independently of the C++ table the writers announce from.
const JAZZY_HASH = {
  "tf2_msgs/msg/TFMessage": "RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087",
  "sensor_msgs/msg/JointState": "RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e",
  "std_msgs/msg/String": "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18",
};
// The ROS QoS of each profile (ROS2-NOTES.md "QoS ROS 2 uses").
const PROFILE_QOS = {
  ros2_tf: ["Reliable", "Volatile"],
  ros2_tf_static: ["Reliable", "TransientLocal"],
  ros2_reliable: ["Reliable", "Volatile"],
  ros2_latched: ["Reliable", "TransientLocal"],
};

/// Differences between a decoded value and the written one ("" when equal).
function diff(got, want, path = "") {
  if (typeof want === "number") {
    if (typeof got !== "number") return `${path}: ${JSON.stringify(got)} is not a number`;
    return Math.abs(got - want) <= 1e-9 ? "" : `${path}: ${got} vs ${want}`;
  }
  if (typeof want === "string")
    return got === want ? "" : `${path}: ${JSON.stringify(String(got).slice(-40))} vs ${JSON.stringify(want.slice(-40))} (ends)`;
  if (Array.isArray(want)) {
    if (!Array.isArray(got)) return `${path}: not an array`;
    if (got.length !== want.length) return `${path}: length ${got.length} vs ${want.length}`;
    for (let i = 0; i < want.length; ++i) {
      const d = diff(got[i], want[i], `${path}[${i}]`);
      if (d) return d;
    }
    return "";
  }
  if (want !== null && typeof want === "object") {
    if (got === null || typeof got !== "object") return `${path}: not an object`;
    const keys = new Set([...Object.keys(want), ...Object.keys(got)]);
    for (const k of keys) {
      if (!(k in want)) return `${path}.${k}: unexpected field`;
      if (!(k in got)) return `${path}.${k}: missing`;
      const d = diff(got[k], want[k], `${path}.${k}`);
      if (d) return d;
    }
    return "";
  }
  return got === want ? "" : `${path}: ${got} vs ${want}`;
}

/// A message's stamp as text (its header's, or its first transform's), to name the candidate.
function stampOf(m) {
  const t = m.header?.stamp ?? m.transforms?.[0]?.header?.stamp;
  return t === undefined ? "" : `${t.sec}.${t.nanosec}`;
}

const v = new Verdict("check_fixture");
const client = readJsonLines(clientFile);
const expected = readJsonLines(expectedFile);
v.check(!client.some((r) => r.event === "decode_error"), "decode errors in the client output");

const topics = new Map(); // topic → {ros_type, dds_type, qos, messages[]}
for (const e of expected) {
  if (!topics.has(e.topic)) topics.set(e.topic, { ...e, messages: [] });
  topics.get(e.topic).messages.push(e.message);
}
const report = [];
for (const [topic, t] of topics) {
  const isLatched = PROFILE_QOS[t.qos][1] === "TransientLocal";
  const pubs = client.filter((r) => r.event === "publication" && r.topic === topic);
  v.check(pubs.length > 0, `${topic}: no publication discovered`);
  let userData = "not sent";
  for (const p of pubs) {
    v.check(p.type === t.dds_type, `${topic}: announced type ${p.type}, expected ${t.dds_type}`);
    v.check(p.vendor === vendor, `${topic}: vendor ${p.vendor}, expected ${vendor}`);
    const [rel, dur] = PROFILE_QOS[t.qos];
    v.check(p.qos.reliability === rel && p.qos.durability === dur, `${topic}: QoS ${JSON.stringify(p.qos)}, expected ${rel} ${dur}`);
    if (p.user_data) {
      userData = p.user_data;
      v.check(p.user_data.includes(`typehash=${JAZZY_HASH[t.ros_type]};`), `${topic}: USER_DATA "${p.user_data}" lacks the Jazzy type hash`);
    }
  }
  const samples = client.filter((r) => r.event === "sample" && r.topic === topic);
  let matched = 0;
  for (const s of samples) {
    v.check(s.type === t.dds_type, `${topic}: sample type ${s.type}`);
    // The written message this one is; else the difference to the one with its stamp.
    if (t.messages.some((m) => diff(s.message, m) === "")) {
      ++matched;
      continue;
    }
    const sameStamp = t.messages.find((m) => stampOf(m) === stampOf(s.message)) ?? t.messages[0];
    v.check(false, `${topic}: writer seq ${s.writer_seq} matches no written message (${diff(s.message, sameStamp)})`);
  }
  if (isLatched && latched === "absent")
    v.check(samples.length === 0, `${topic}: ${samples.length} late-joiner samples arrived although expected absent — the limit is gone: update the test and docs`);
  else v.check(samples.length >= (isLatched ? 1 : minSamples), `${topic}: ${samples.length} samples, expected at least ${isLatched ? 1 : minSamples}`);
  report.push(`${topic}=${matched}/${samples.length} user_data=${userData === "not sent" ? "none" : "typehash"}`);
}
v.finish(`${vendor}: ${report.join(" ")}`);
