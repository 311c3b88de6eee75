#!/usr/bin/env node
// Checks what ros2_listen.mjs received on our own topic twistmocap/imu from `twistmocap imu
// --rate 40` (any source): the exact DDS type name, the expected vendor, and values a
// correct decode must give — unit quaternions, per-sensor sequence numbers rising, stamps
// frame-aligned (Δ sensor_stamp_ns = Δ sequence_number × 25 ms exactly, the same stamp for
// every sensor of one frame), the subject id, and most sensors seen.
//
// usage: check_imu.mjs <client.jsonl> <vendor: FastRTPSFastDDS|EclipseCycloneDDS> <min samples>
import { readJsonLines, Verdict } from "./jsonl.mjs";

const [file, vendor, minSamplesText] = process.argv.slice(2);
const minSamples = Number(minSamplesText);
if (!file || !vendor || !(minSamples > 0)) {
  process.stderr.write("usage: check_imu.mjs <client.jsonl> <vendor> <min samples>\n");
  process.exit(2);
}
const TYPE = "twistmocap::msg::ImuSample";
const PERIOD_NS = 25_000_000n; // 40 Hz
const v = new Verdict("check_imu");
const records = readJsonLines(file);

const publications = records.filter((r) => r.event === "publication" && r.topic === "twistmocap/imu");
v.check(publications.length > 0, "no publication of twistmocap/imu discovered");
for (const p of publications) {
  v.check(p.type === TYPE, `publication type ${p.type}, expected ${TYPE}`);
  v.check(p.vendor === vendor, `publication from vendor ${p.vendor}, expected ${vendor}`);
  v.check(p.qos.reliability === "BestEffort" && p.qos.durability === "Volatile", `publication QoS ${JSON.stringify(p.qos)}`);
}
v.check(!records.some((r) => r.event === "decode_error"), "decode errors in the client output");

const samples = records.filter((r) => r.event === "sample" && r.topic === "twistmocap/imu");
v.check(samples.length >= minSamples, `${samples.length} samples, expected at least ${minSamples}`);
const last = new Map(); // sensor → {seq, stamp}
const stampOfSeq = new Map(); // sequence number → stamp (every sensor of a frame shares it)
for (const s of samples) {
  const m = s.message;
  v.check(s.type === TYPE, `sample type ${s.type}`);
  v.check(s.vendor === vendor, `sample from vendor ${s.vendor}`);
  v.check(m.subject_id === 1, `subject_id ${m.subject_id}`);
  v.check(m.sensor_id >= 1 && m.sensor_id <= 15, `sensor_id ${m.sensor_id}`);
  const q = m.earth_r_sensor;
  const norm = Math.hypot(q.w, q.x, q.y, q.z);
  v.check(Math.abs(norm - 1) <= 1e-9, `sensor ${m.sensor_id} seq ${m.sequence_number}: |q| = ${norm}`);
  const seq = BigInt(m.sequence_number);
  const stamp = BigInt(m.sensor_stamp_ns);
  const prev = last.get(m.sensor_id);
  if (prev !== undefined) {
    v.check(seq > prev.seq, `sensor ${m.sensor_id}: sequence ${seq} after ${prev.seq}`);
    v.check(stamp - prev.stamp === (seq - prev.seq) * PERIOD_NS,
      `sensor ${m.sensor_id}: stamps ${prev.stamp} → ${stamp} for sequence ${prev.seq} → ${seq}`);
  }
  last.set(m.sensor_id, { seq, stamp });
  const frameStamp = stampOfSeq.get(seq);
  if (frameStamp === undefined) stampOfSeq.set(seq, stamp);
  else v.check(frameStamp === stamp, `sequence ${seq}: stamps ${frameStamp} and ${stamp} in one frame`);
}
v.check(last.size >= 10, `only ${last.size} sensors seen`);
v.finish(`${samples.length} samples from ${last.size} sensors, vendor ${vendor}`);
