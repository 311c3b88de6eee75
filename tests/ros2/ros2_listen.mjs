#!/usr/bin/env node
// An independent ROS 2 subscriber (no ROS install, no DDS vendor of ours): @foxglove/rtps
// discovers and subscribes, @foxglove/rosmsg2-serialization decodes with the ROS 2 message
// definitions. Writes one JSON line per discovered publication and per decoded sample.
//
// usage: ros2_listen.mjs --domain N --topic NAME:TYPE:QOS[:COUNT] [--topic ...]
//          [--duration S] [--count N] [--out FILE] [--ready-file F] [--address A] [--distro jazzy|humble] [-v]
//          [--library-acknack]  (reply to writers as the unfixed library does: rtps_fixes.mjs 3.)
//   TYPE  pkg/msg/Type (ROS 2; subscribed as pkg::msg::dds_::Type_) or a DDS name of ours
//   QOS   <reliable|best_effort>-<volatile|transient_local>[-<depth>]
//   COUNT samples wanted on that topic (default --count, itself default 1)
// Stops when every topic has its COUNT samples, or after --duration seconds (default 30).
// exit 0: every topic got its samples, all decoded; 1: some topic short; 2: usage or start-up
// error; 3: a sample failed to decode (or left trailing bytes: a layout mismatch).
//
// The library announces itself by multicast only: run it where multicast works (the test's
// own network namespace, tests/netns/ros2_client.sh).
import { createRequire } from "node:module";
import fs from "node:fs";
import { useLibraryAckNack } from "./rtps_fixes.mjs";
import { resolveType } from "./types.mjs";

const require = createRequire(import.meta.url);
const rtps = require("@foxglove/rtps");
const { UdpSocketNode } = require("@foxglove/rtps/nodejs");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");

const EXIT_OK = 0, EXIT_SHORT = 1, EXIT_USAGE = 2, EXIT_DECODE = 3;

function usage(message) {
  process.stderr.write(`ros2_listen: ${message}\n`);
  process.exit(EXIT_USAGE);
}

function parseQos(text) {
  const [rel, dur, depth] = text.split("-");
  const reliability = { reliable: rtps.Reliability.Reliable, best_effort: rtps.Reliability.BestEffort }[rel];
  const durability = { volatile: rtps.Durability.Volatile, transient_local: rtps.Durability.TransientLocal }[dur];
  if (reliability === undefined || durability === undefined) usage(`bad QOS "${text}"`);
  const n = depth === undefined ? 10 : Number(depth);
  if (!Number.isInteger(n) || n < 1) usage(`bad history depth in "${text}"`);
  return {
    reliability: { kind: reliability, maxBlockingTime: { sec: 0, nsec: 100_000_000 } },
    durability,
    history: { kind: rtps.HistoryKind.KeepLast, depth: n },
  };
}

function parseArgs(argv) {
  const o = { domain: undefined, topics: [], duration: 30, count: 1, out: undefined, address: "127.0.0.1", distro: "jazzy", verbose: false };
  for (let i = 0; i < argv.length; ++i) {
    const a = argv[i];
    const value = () => (i + 1 < argv.length ? argv[++i] : usage(`${a} needs a value`));
    if (a === "--domain") o.domain = Number(value());
    else if (a === "--topic") o.topics.push(value());
    else if (a === "--duration") o.duration = Number(value());
    else if (a === "--count") o.count = Number(value());
    else if (a === "--out") o.out = value();
    else if (a === "--ready-file") o.readyFile = value();
    else if (a === "--address") o.address = value();
    else if (a === "--distro") o.distro = value();
    else if (a === "-v" || a === "--verbose") o.verbose = true;
    else if (a === "--library-acknack") useLibraryAckNack();
    else usage(`unknown argument ${a}`);
  }
  if (!Number.isInteger(o.domain) || o.domain < 0 || o.domain > 232) usage("--domain 0..232 required");
  if (o.topics.length === 0) usage("at least one --topic NAME:TYPE:QOS");
  if (!(o.duration > 0)) usage("--duration must be > 0");
  if (!Number.isInteger(o.count) || o.count < 1) usage("--count must be >= 1");
  o.topics = o.topics.map((spec) => {
    // Single colons separate; the "::" of a DDS type name does not.
    const [name, type, qos, count] = spec.split(/(?<!:):(?!:)/);
    if (!name || !type || !qos) usage(`bad --topic "${spec}" (NAME:TYPE:QOS[:COUNT])`);
    let t;
    try {
      t = resolveType(type, o.distro);
    } catch (e) {
      usage(e.message);
    }
    const wanted = count === undefined ? o.count : Number(count);
    if (!Number.isInteger(wanted) || wanted < 1) usage(`bad COUNT in "${spec}"`);
    return { name, type, wanted, qos: parseQos(qos), ...t, reader: new MessageReader(t.definitions), received: 0 };
  });
  return o;
}

// JSON without BigInt trouble (uint64/int64 fields decode as BigInt) and with typed arrays
// (float64[] decodes as Float64Array) as plain arrays.
function plain(v) {
  if (typeof v === "bigint")
    return v >= BigInt(Number.MIN_SAFE_INTEGER) && v <= BigInt(Number.MAX_SAFE_INTEGER) ? Number(v) : v.toString();
  if (ArrayBuffer.isView(v) && !(v instanceof DataView)) return Array.from(v, plain);
  return v;
}
function jsonLine(value) {
  return JSON.stringify(value, (_k, v) => plain(v)) + "\n";
}

// A writer may pad the payload to a multiple of 4 (RTPS submessages are 4-aligned): Cyclone
// says so in the encapsulation options (XTypes 1.3 §7.6.3.1.2: their two low bits count the
// padding bytes), Fast DDS 2.9 sends zeros and options 0. More than that is a layout mismatch.
function isPadding(payload, trailing) {
  if (trailing > 3 || payload.length % 4 !== 0) return false;
  const zeros = payload.subarray(payload.length - trailing).every((b) => b === 0);
  return (payload[3] & 0x3) === trailing || ((payload[3] & 0x3) === 0 && zeros);
}

const enumName = (e, v) => (e[v] !== undefined ? e[v] : v);
function qosOf(endpoint) {
  return {
    reliability: enumName(rtps.Reliability, endpoint.reliability.kind),
    durability: enumName(rtps.Durability, endpoint.durability),
    history: { kind: enumName(rtps.HistoryKind, endpoint.history.kind), depth: endpoint.history.depth },
  };
}

// The library creates every reader as NO_KEY; neither vendor matches a NO_KEY reader with a
// keyed writer (topic kind; tested). ROS types have no key; for our own keyed types the reader is made
// WITH_KEY by switching the kind the library reads while it creates the entity id.
function subscribeWithKind(participant, opts, keyed) {
  if (!keyed) return participant.subscribe(opts);
  const kinds = rtps.EntityKind;
  const saved = kinds.AppdefReaderNoKey;
  kinds.AppdefReaderNoKey = kinds.AppdefReaderWithKey;
  try {
    return participant.subscribe(opts);
  } finally {
    kinds.AppdefReaderNoKey = saved;
  }
}

async function main() {
  const o = parseArgs(process.argv.slice(2));
  const out = o.out ? fs.createWriteStream(o.out) : process.stdout;
  const write = (record) => out.write(jsonLine(record));
  const log = o.verbose
    ? { debug: () => {}, info: (m) => process.stderr.write(`[info] ${m}\n`), warn: (m) => process.stderr.write(`[warn] ${m}\n`), error: (m) => process.stderr.write(`[error] ${m}\n`) }
    : undefined;

  const participant = new rtps.Participant({
    name: "twistmocap-ros2-listen",
    addresses: [o.address],
    domainId: o.domain,
    udpSocketCreate: UdpSocketNode.Create,
    log,
  });
  participant.on("error", (err) => log?.warn(`participant: ${err}`));

  const byTopic = new Map(o.topics.map((t) => [t.name, t]));
  let decodeFailures = 0;
  let finish;
  const done = new Promise((resolve) => (finish = resolve));
  const allReceived = () => o.topics.every((t) => t.received >= t.wanted);

  const seenPublications = new Set();
  participant.on("discoveredPublication", (ep) => {
    const key = `${ep.guidPrefix}:${ep.entityId}`;
    if (seenPublications.has(key)) return;
    seenPublications.add(key);
    write({ event: "publication", topic: ep.topicName, type: ep.typeName, vendor: enumName(rtps.VendorId, ep.vendorId), qos: qosOf(ep), user_data: ep.userData ?? null });
  });
  participant.on("userData", ({ publication, writerSeqNumber, serializedData, timestamp }) => {
    const t = byTopic.get(publication.topicName);
    if (t === undefined) return;
    let message;
    try {
      message = t.reader.readMessage(serializedData);
      const trailing = serializedData.length - t.reader.lastReadByteLength();
      if (trailing > 0 && !isPadding(serializedData, trailing)) throw new Error(`${trailing} trailing bytes`);
    } catch (e) {
      ++decodeFailures;
      write({ event: "decode_error", topic: t.name, type: publication.typeName, error: String(e.message ?? e), size: serializedData.length });
      return;
    }
    ++t.received;
    write({
      event: "sample",
      topic: t.name,
      type: publication.typeName,
      writer: `${publication.guidPrefix}:${publication.entityId.toString(16)}`,
      writer_seq: writerSeqNumber,
      vendor: enumName(rtps.VendorId, publication.vendorId),
      qos: qosOf(publication),
      user_data: publication.userData ?? null,
      received_at: timestamp ?? null,
      message,
    });
    if (allReceived()) finish("complete");
  });

  try {
    await participant.start();
  } catch (e) {
    process.stderr.write(`ros2_listen: cannot start the RTPS participant: ${e.message ?? e}\n`);
    process.exit(EXIT_USAGE);
  }
  for (const t of o.topics)
    subscribeWithKind(participant, { topicName: t.name, typeName: t.ddsTypeName, ...t.qos }, t.keyed);
  // SPDP announcements repeat on a timer; send the first now instead of waiting for it.
  await participant.sendAlive(true).catch(() => {});
  // "ready" once subscribed and announced (a harness may start the publishers then).
  if (o.readyFile) fs.writeFileSync(o.readyFile, "ready\n");

  const timer = setTimeout(() => finish("timeout"), o.duration * 1000);
  process.on("SIGTERM", () => finish("terminated"));
  process.on("SIGINT", () => finish("interrupted"));
  const how = await done;
  clearTimeout(timer);
  await participant.shutdown().catch(() => {});
  const summary = o.topics.map((t) => `${t.name}=${t.received}/${t.wanted}`).join(" ");
  await new Promise((resolve) => (o.out ? out.end(resolve) : resolve()));
  if (decodeFailures > 0) {
    process.stderr.write(`ros2_listen: ${decodeFailures} sample(s) failed to decode (${summary})\n`);
    process.exit(EXIT_DECODE);
  }
  if (!allReceived()) {
    process.stderr.write(`ros2_listen: ${how}: short of samples (${summary})\n`);
    process.exit(EXIT_SHORT);
  }
  process.stderr.write(`ros2_listen: ok (${summary})\n`);
  process.exit(EXIT_OK);
}

main().catch((e) => {
  process.stderr.write(`ros2_listen: ${e.stack ?? e}\n`);
  process.exit(EXIT_USAGE);
});
