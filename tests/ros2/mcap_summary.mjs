#!/usr/bin/env node
// An MCAP file read by code that shares nothing with ours: @mcap/core (the MCAP reference
// library in TypeScript; zstd and lz4 chunks through @foxglove/wasm-zstd / wasm-lz4), every
// message decoded with the schema embedded in the file (@foxglove/rosmsg, ROS 2 mode) by
// @foxglove/rosmsg2-serialization.
//
// usage: mcap_summary.mjs FILE [--samples N]
//
// A complete file (footer and closing magic) is read through its index (McapIndexedReader:
// summary, chunk indexes, message indexes, CRCs checked); a file without footer (a killed
// recorder) with the streaming reader (McapStreamReader, CRCs checked) as far as it goes.
// Either way a second, streaming pass in file order gives the two order checks below.
//
// Prints one JSON object on stdout:
//   {"profile", "library",
//    "complete": true when the footer and the closing magic are there (indexed reading),
//    "reader": "indexed" | "stream",
//    "metadata": {name: {key: value}},
//    "attachments": [attachment names],
//    "channels": {"<topic>": {
//        "schema": schema name, "messages": messages in the file, "decoded": messages that decoded
//        (no error, at most 3 bytes of padding left over),
//        "log_time_ordered": log times never decrease in file order,
//        "sequence_increasing": the MCAP message sequence rises by ≥ 1 in file order,
//        "per_key": {key: {"count", "first", "last", "gaps", "duplicates"}}}},
//    "errors": [first decode errors, "<topic> #<index>: <reason>"]}
// per_key, over the decoded messages: twistmocap_msgs/msg/ImuSample by "<subject_id>/<sensor_id>"
// with sequence_number; Skeleton ("<subject_id>", frame_sequence), Calibration and Command
// ("<subject_id>", sequence_number); Status ("<subject_id>") has no sequence: "count" only.
// gaps = numbers missing between first and last; duplicates = repeats.
// With --samples N each channel also gets "samples": its first N decoded messages (integers as
// numbers, typed arrays as arrays).
// exit 0 read (whatever it found); 2 usage or a file @mcap/core refuses.
import fs from "node:fs/promises";
import v8 from "node:v8";
import { createRequire } from "node:module";

import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { parse } from "@foxglove/rosmsg";

// Node 20 here hung now and then (about 1 run in 100: futex wait, every thread asleep) on its
// way out, after all output was written, when the wasm decompressors had been compiled with
// V8's background tiering; without tiering (set before they load) it did not in 250 runs.
v8.setFlagsFromString("--no-wasm-tier-up");
v8.setFlagsFromString("--no-wasm-dynamic-tiering");
v8.setFlagsFromString("--no-wasm-lazy-compilation");

const require = createRequire(import.meta.url);
const { MessageReader } = require("@foxglove/rosmsg2-serialization");
const zstd = require("@foxglove/wasm-zstd");
const lz4 = require("@foxglove/wasm-lz4");

const args = process.argv.slice(2);
const file = args[0];
const samplesAt = args.indexOf("--samples");
const sampleCount = samplesAt >= 0 ? Number(args[samplesAt + 1]) : 0;
if (!file || file.startsWith("--") || !(sampleCount >= 0)) {
  process.stderr.write("usage: mcap_summary.mjs FILE [--samples N]\n");
  process.exit(2);
}

await zstd.isLoaded;
await lz4.isLoaded;
const decompressHandlers = {
  zstd: (buffer, size) => zstd.decompress(buffer, Number(size)),
  lz4: (buffer, size) => lz4(buffer, Number(size)),
};

const KEYS = {
  "twistmocap_msgs/msg/ImuSample": (m) => [`${m.subject_id}/${m.sensor_id}`, m.sequence_number],
  "twistmocap_msgs/msg/Skeleton": (m) => [`${m.subject_id}`, m.frame_sequence],
  "twistmocap_msgs/msg/Calibration": (m) => [`${m.subject_id}`, m.sequence_number],
  "twistmocap_msgs/msg/Command": (m) => [`${m.subject_id}`, m.sequence_number],
  "twistmocap_msgs/msg/Status": (m) => [`${m.subject_id}`, undefined],
};

/// Plain JSON values: BigInt as a number when exact (else a string), typed arrays as arrays.
function plain(v) {
  if (typeof v === "bigint") return Number.isSafeInteger(Number(v)) ? Number(v) : v.toString();
  if (ArrayBuffer.isView(v)) return Array.from(v, plain);
  if (Array.isArray(v)) return v.map(plain);
  if (v && typeof v === "object") return Object.fromEntries(Object.entries(v).map(([k, x]) => [k, plain(x)]));
  return v;
}

const out = { profile: "", library: "", complete: false, reader: "", metadata: {}, attachments: [], channels: {}, errors: [] };
const schemas = new Map(); // id → schema record
const channels = new Map(); // id → {topic, schema name, reader, stats}
const keyState = new Map(); // topic → key → {count, first, last, seen:Set}

function addChannel(ch) {
  if (channels.has(ch.id)) return;
  const schema = schemas.get(ch.schemaId);
  const info = { topic: ch.topic, schema: schema?.name ?? "", reader: undefined, error: undefined };
  try {
    if (!schema || schema.encoding !== "ros2msg") throw new Error(`schema encoding '${schema?.encoding}' is not ros2msg`);
    if (ch.messageEncoding !== "cdr") throw new Error(`message encoding '${ch.messageEncoding}' is not cdr`);
    info.reader = new MessageReader(parse(new TextDecoder().decode(schema.data), { ros2: true }));
  } catch (e) {
    info.error = `schema ${info.schema}: ${e.message}`;
  }
  channels.set(ch.id, info);
  out.channels[ch.topic] ??= {
    schema: info.schema, messages: 0, decoded: 0, log_time_ordered: true, sequence_increasing: true, per_key: {},
  };
}

function decodeMessage(msg) {
  const info = channels.get(msg.channelId);
  if (!info) return out.errors.push(`message on unknown channel ${msg.channelId}`);
  const c = out.channels[info.topic];
  const index = c.messages++;
  let m;
  try {
    if (!info.reader) throw new Error(info.error);
    m = info.reader.readMessage(msg.data);
    const trailing = msg.data.length - info.reader.lastReadByteLength();
    if (trailing > 3) throw new Error(`${trailing} bytes left after the message (a layout mismatch)`);
  } catch (e) {
    if (out.errors.length < 20) out.errors.push(`${info.topic} #${index}: ${e.message}`);
    return;
  }
  ++c.decoded;
  if (sampleCount > 0) {
    c.samples ??= [];
    if (c.samples.length < sampleCount) c.samples.push(plain(m));
  }
  const keyOf = KEYS[info.schema];
  if (!keyOf) return;
  const [key, seqRaw] = keyOf(m);
  if (!keyState.has(info.topic)) keyState.set(info.topic, new Map());
  const perTopic = keyState.get(info.topic);
  if (!perTopic.has(key)) perTopic.set(key, { count: 0, seen: new Set(), first: undefined, last: undefined });
  const k = perTopic.get(key);
  ++k.count;
  if (seqRaw === undefined) return;
  const seq = BigInt(seqRaw);
  k.seen.add(seq);
  if (k.first === undefined || seq < k.first) k.first = seq;
  if (k.last === undefined || seq > k.last) k.last = seq;
}

async function readIndexed(handle, size) {
  const readable = {
    size: async () => BigInt(size),
    read: async (offset, length) => {
      const buf = new Uint8Array(Number(length));
      const { bytesRead } = await handle.read(buf, 0, buf.length, Number(offset));
      if (bytesRead !== buf.length) throw new Error(`short read at ${offset}`);
      return buf;
    },
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  out.profile = reader.header.profile;
  out.library = reader.header.library;
  for (const [id, s] of reader.schemasById) schemas.set(id, s);
  for (const ch of reader.channelsById.values()) addChannel(ch);
  for await (const md of reader.readMetadata()) out.metadata[md.name] = Object.fromEntries(md.metadata);
  for await (const a of reader.readAttachments({ validateCrcs: true })) out.attachments.push(a.name);
  for await (const msg of reader.readMessages({ validateCrcs: true })) decodeMessage(msg);
}

/// Every record in file order; `onMessage` only for messages (metadata etc. when `full`).
async function readStream(handle, full) {
  const reader = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  const lastLog = new Map(); // channel → last log time
  const lastSeq = new Map(); // channel → last MCAP sequence
  const buf = new Uint8Array(4 << 20);
  for (let offset = 0; ; ) {
    const { bytesRead } = await handle.read(buf, 0, buf.length, offset);
    if (bytesRead === 0) break;
    offset += bytesRead;
    reader.append(buf.subarray(0, bytesRead));
    for (let r; (r = reader.nextRecord()); ) {
      if (r.type === "Header" && full) [out.profile, out.library] = [r.profile, r.library];
      if (r.type === "Schema") schemas.set(r.id, r);
      if (r.type === "Channel" && full) addChannel(r);
      if (r.type === "Metadata" && full) out.metadata[r.name] = Object.fromEntries(r.metadata);
      if (r.type === "Attachment" && full) out.attachments.push(r.name);
      if (r.type !== "Message") continue;
      if (full) decodeMessage(r);
      const info = channels.get(r.channelId);
      if (!info) continue;
      const c = out.channels[info.topic];
      if (lastLog.has(r.channelId) && r.logTime < lastLog.get(r.channelId)) c.log_time_ordered = false;
      if (lastSeq.has(r.channelId) && r.sequence <= lastSeq.get(r.channelId)) c.sequence_increasing = false;
      lastLog.set(r.channelId, r.logTime);
      lastSeq.set(r.channelId, r.sequence);
    }
  }
}

const handle = await fs.open(file, "r");
try {
  const { size } = await handle.stat();
  try {
    await readIndexed(handle, size);
    out.complete = true;
    out.reader = "indexed";
  } catch (e) {
    // No footer (or no index): start again, streaming.
    if (!/magic|footer|summary|index|Footer|Magic|short read/i.test(e.message)) throw e;
    for (const c of Object.keys(out.channels)) delete out.channels[c];
    Object.assign(out, { metadata: {}, attachments: [], errors: [], reader: "stream", complete: false });
    channels.clear();
    keyState.clear();
  }
  await readStream(handle, !out.complete);
} catch (e) {
  process.stderr.write(`mcap_summary: ${file}: ${e.message}\n`);
  process.exit(2);
} finally {
  await handle.close();
}

for (const [topic, keys] of keyState) {
  for (const [key, k] of keys) {
    const entry = { count: k.count };
    if (k.first !== undefined) {
      const span = Number(k.last - k.first) + 1;
      Object.assign(entry, { first: plain(k.first), last: plain(k.last), gaps: span - k.seen.size, duplicates: k.count - k.seen.size });
    }
    out.channels[topic].per_key[key] = entry;
  }
}
process.stdout.write(JSON.stringify(out) + "\n");
