#!/usr/bin/env node
// A stand-in for `twistmocap dashboard` with no DDS: the server side of
// /work/dashboard-contract.md (docs/dashboard.md) over HTTP + the Foxglove WebSocket protocol
// (foxglove.websocket.v1), fed with synthetic subjects. It lets the page be developed and its
// UI tested (page_mock_test.sh) without the C++ server, the fusion or the IMU nodes.
//
// The protocol is written here from the spec, not with @foxglove/ws-protocol's FoxgloveServer
// (which the page's library shares a codebase with): the mock must hand each connection its own
// serverInfo (operator true/false), per-connection status replies and latest-at-subscribe
// messages, which that class does not do.
//
//   node mock_server.mjs --port 0 --static DIR [--subjects N] [--token T]
//        [--stop-sensor SUBJECT:SENSOR [--stop-at SECONDS]] [--rate HZ] [--fault LIST]
// The stopped sensor goes silent --stop-at seconds after the start, or, without --stop-at, when
// the mock gets SIGUSR1 (as a test stops an IMU process when it is ready to watch).
// prints `dashboard: http://127.0.0.1:PORT/#token=T` and `read-only: http://127.0.0.1:PORT/`.
import { createServer } from "node:http";
import { readFile, stat } from "node:fs/promises";
import { randomBytes } from "node:crypto";
import path from "node:path";
import { WebSocketServer } from "ws";
import { SCHEMAS, cdrWriter, SEGMENT_NAMES, JOINT_NAMES, JOINT_PARENT, rotate } from "./schemas.mjs";

const SUBPROTOCOL = "foxglove.websocket.v1";
const VERSION = "0.0.0-mock";

// ---- options -------------------------------------------------------------------------------
// Faults to show that the browser test can fail (page_mock_test.sh --faults): connections with
// the operator token (the page) get other values than those without (the test's observer).
//   plot: left knee isb_first_deg + 1e-6 deg; avatar: world_p_segment.x + 1e-5 m;
//   token: commands from read-only connections are carried out.
const FAULTS = ["plot", "avatar", "token"];
function parseArgs(argv) {
  const o = { port: 8765, static: null, subjects: 1, token: null, rate: 40, stopSensor: null, stopAt: null,
              bind: "127.0.0.1", faults: new Set() };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    const next = () => {
      if (i + 1 >= argv.length) throw new Error(`${a} needs a value`);
      return argv[++i];
    };
    if (a === "--port") o.port = Number(next());
    else if (a === "--static") o.static = path.resolve(next());
    else if (a === "--subjects") o.subjects = Number(next());
    else if (a === "--token") o.token = next();
    else if (a === "--rate") o.rate = Number(next());
    else if (a === "--bind") o.bind = next();
    else if (a === "--stop-sensor") {
      const [s, id] = next().split(":").map(Number);
      o.stopSensor = { subject: s, sensor: id };
    } else if (a === "--stop-at") o.stopAt = Number(next());
    else if (a === "--fault") {
      for (const f of next().split(",")) {
        if (!FAULTS.includes(f)) throw new Error(`--fault: one of ${FAULTS.join(",")}`);
        o.faults.add(f);
      }
    }
    else if (a === "--help" || a === "-h") {
      console.log("usage: mock_server.mjs [--port P] [--bind ADDR] --static DIR [--subjects N] [--token T] " +
                  "[--rate HZ] [--stop-sensor SUBJECT:SENSOR [--stop-at SECONDS | SIGUSR1]] [--fault " + FAULTS.join(",") + "]");
      process.exit(0);
    } else throw new Error(`unknown option ${a}`);
  }
  if (!Number.isInteger(o.subjects) || o.subjects < 1 || o.subjects > 64) throw new Error("--subjects 1..64");
  if (!Number.isInteger(o.port) || o.port < 0 || o.port > 65535) throw new Error("--port 0..65535");
  if (o.token === null) o.token = randomBytes(16).toString("hex");
  return o;
}
const opt = parseArgs(process.argv.slice(2));

// Wall clock in ns since the epoch, sub-millisecond (the page's performance.timeOrigin + now()
// is on the same clock, so the page's sample → pixels latency is measured against these).
const nowNs = () => BigInt(Math.round((performance.timeOrigin + performance.now()) * 1e3)) * 1000n;
const nsToMs = (ns) => Number(ns) / 1e6;

// ---- the synthetic body --------------------------------------------------------------------
// Segment origins by forward kinematics of a walking-like motion: z up, x forward, y left.
// tip_in_segment = the vector from a segment's origin to its distal end (segment frame).
const TIP = [
  [0, 0, 0.10], [0, 0, 0.45], [0, 0, 0.22],                       // pelvis torso head
  [0, 0, -0.30], [0, 0, -0.26], [0, 0, -0.08],                   // left arm
  [0, 0, -0.30], [0, 0, -0.26], [0, 0, -0.08],                   // right arm
  [0, 0, -0.44], [0, 0, -0.42], [0.16, 0, -0.06],                // left leg
  [0, 0, -0.44], [0, 0, -0.42], [0.16, 0, -0.06],                // right leg
];
// Where a child segment's origin sits in its parent's frame (joint j: parent → segment j+1).
const ATTACH = [
  [0, 0, 0.10], [0, 0, 0.45], [0, 0.19, 0.42], null, null, [0, -0.19, 0.42], null, null,
  [0, 0.09, 0], null, null, [0, -0.09, 0], null, null,
];
const RADIUS = [0.13, 0.15, 0.10, 0.05, 0.04, 0.04, 0.05, 0.04, 0.04, 0.07, 0.05, 0.045, 0.07, 0.05, 0.045];
const LABEL = (n) => n.replace(/_/g, " ").replace(/^./, (c) => c.toUpperCase());
const ANGLE_NAMES = {
  waist: ["flexion", "lateral_bending", "axial_rotation"], neck: ["flexion", "lateral_bending", "axial_rotation"],
  shoulder: ["flexion", "abduction", "internal_rotation"], elbow: ["flexion", "carrying_angle", "pronation"],
  wrist: ["flexion", "ulnar_deviation", "pronation"], hip: ["flexion", "adduction", "internal_rotation"],
  knee: ["flexion", "adduction", "internal_rotation"], ankle: ["dorsiflexion", "inversion", "internal_rotation"],
};
const PLANES = ["sagittal", "frontal", "transverse"];
const INTER = { left_knee: "knee flexion", right_knee: "knee flexion", left_elbow: "elbow flexion",
                right_elbow: "elbow flexion" };

function modelOf(subjectId) {
  return {
    subject_id: subjectId, height_m: 1.75,
    segments: SEGMENT_NAMES.map((name, i) => ({ index: i, name, label: LABEL(name), sensor_id: i + 1,
                                               tip_in_segment: TIP[i], radius_m: RADIUS[i] })),
    joints: JOINT_NAMES.map((name, j) => {
      const kind = name.replace(/^(left|right)_/, "");
      return {
        index: j, name, label: LABEL(name), side: name.startsWith("left") ? "left" : name.startsWith("right") ? "right" : "none",
        parent: JOINT_PARENT[j], child: j + 1,
        angles: ANGLE_NAMES[kind].map((a, c) => ({ component: c, name: a, plane: PLANES[c] })),
        inter_segment: INTER[name] ?? null,
      };
    }),
  };
}

const qAboutY = (deg) => {
  const h = (deg * Math.PI) / 360;
  return { w: Math.cos(h), x: 0, y: Math.sin(h), z: 0 };
};
const qAboutZ = (deg) => {
  const h = (deg * Math.PI) / 360;
  return { w: Math.cos(h), x: 0, y: 0, z: Math.sin(h) };
};
const qMul = (a, b) => ({
  w: a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
  x: a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
  y: a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
  z: a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w,
});
const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];

/// One frame of subject k at time t (s): ISB-like flexion angles (deg) per joint and the poses.
/// Values are irrational-looking on purpose: a page that rounds or plots the wrong frame differs.
function bodyAt(k, t) {
  const w = 2 * Math.PI * (0.85 + 0.03 * k);
  const ph = 0.7 * k;
  const s = (a, f = 1, p = 0) => a * Math.sin(f * w * t + ph + p);
  const first = new Array(14).fill(0);
  const second = new Array(14).fill(0);
  const third = new Array(14).fill(0);
  first[0] = 4 + s(3, 2); first[1] = s(6, 0.5, 0.3);
  first[2] = s(-22); first[3] = 25 + s(12, 1, 0.9); first[4] = s(5, 1, 0.4);
  first[5] = s(22); first[6] = 25 + s(-12, 1, 0.9); first[7] = s(-5, 1, 0.4);
  first[8] = 12 + s(22); first[9] = 32 + s(29, 1, -1.1); first[10] = s(11, 1, 0.6);
  first[11] = 12 + s(-22); first[12] = 32 + s(-29, 1, -1.1); first[13] = s(-11, 1, 0.6);
  for (let j = 0; j < 14; j++) {
    second[j] = 0.1 * first[j] + s(1.7, 3, j);
    third[j] = 0.2 * first[j] - s(2.3, 2, j);
  }
  // Segment orientations: flexion about y (pelvis yaw about z), children relative to parents.
  const yaw = s(6, 1, 0.2);
  const rel = new Array(15);
  rel[0] = qAboutZ(yaw);
  const flexSign = [-1, -1, -1, -1, -1, -1, -1, -1, -1, +1, -1, -1, +1, -1];  // knee flexes backwards
  for (let j = 0; j < 14; j++) rel[j + 1] = qAboutY(flexSign[j] * first[j]);
  const R = new Array(15);
  const P = new Array(15);
  const base = [0, 1.1 * k, 0.98 + s(0.02, 2)];
  R[0] = rel[0];
  P[0] = base;
  for (let j = 0; j < 14; j++) {
    const parent = JOINT_PARENT[j];
    const child = j + 1;
    R[child] = qMul(R[parent], rel[child]);
    const attach = ATTACH[j] ?? TIP[parent];
    P[child] = add(P[parent], rotate(R[parent], attach));
  }
  return { first, second, third, R, P };
}

// ---- the subjects' state -------------------------------------------------------------------
const SUBJECT_IDS = Array.from({ length: opt.subjects }, (_, i) => i + 1);
const t0Ns = nowNs();
const subjects = new Map(SUBJECT_IDS.map((id, k) => [id, {
  id, k, seq: 0n, framesPublished: 0n, calibrationSeq: 1n, pose: 2, calibrated: true,
  state: 2, calibratingUntilNs: null, pendingPose: 0, lastCalibration: null,
  sensors: SEGMENT_NAMES.map((_, i) => ({ sensor_id: i + 1, received: 0, last: null, stopped: false })),
  rom: null,
}]));

let stopNs = opt.stopAt === null ? null : t0Ns + BigInt(Math.round(opt.stopAt * 1e9));
process.on("SIGUSR1", () => {
  stopNs ??= nowNs();
  console.log(`mock: sensor ${opt.stopSensor?.subject}:${opt.stopSensor?.sensor} stops now`);
});
function isStopped(subject, sensorId, tNs) {
  return opt.stopSensor !== null && opt.stopSensor.subject === subject.id && opt.stopSensor.sensor === sensorId &&
    stopNs !== null && tNs >= stopNs;
}
// The fusion's default stale threshold (FrameAssemblerParams::stale_after_ns).
const STALE_AFTER_NS = 50_000_000n;

const writeSkeleton = cdrWriter("twistmocap_msgs/msg/Skeleton");
const writeStatus = cdrWriter("twistmocap_msgs/msg/Status");
const writeCalibration = cdrWriter("twistmocap_msgs/msg/Calibration");
const writeTf = cdrWriter("tf2_msgs/msg/TFMessage");

const IDENTITY = { w: 1, x: 0, y: 0, z: 0 };
function calibrationMessage(subject, tNs) {
  return {
    subject_id: subject.id, source_id: 1, sequence_number: subject.calibrationSeq, stamp_ns: tNs, pose: subject.pose,
    segments: SEGMENT_NAMES.map((_, i) => ({
      sensor_id: i + 1, status: subject.pose === 0 ? 1 : (subject.sensors[i].stopped ? 3 : 2),
      sensor_r_segment: subject.pose === 0 ? IDENTITY : qAboutZ(3 * i + subject.k), world_r_earth: IDENTITY,
    })),
  };
}

// ---- the Foxglove WebSocket server ---------------------------------------------------------
const CHANNELS = [
  { topic: "/twistmocap/skeleton", encoding: "cdr", schemaName: "twistmocap_msgs/msg/Skeleton" },
  { topic: "/twistmocap/status", encoding: "cdr", schemaName: "twistmocap_msgs/msg/Status" },
  { topic: "/twistmocap/calibration", encoding: "cdr", schemaName: "twistmocap_msgs/msg/Calibration" },
  { topic: "/tf", encoding: "cdr", schemaName: "tf2_msgs/msg/TFMessage" },
  { topic: "/twistmocap/dashboard/model", encoding: "json", schemaName: "twistmocap.dashboard.Model" },
  { topic: "/twistmocap/dashboard/sensors", encoding: "json", schemaName: "twistmocap.dashboard.Sensors" },
  { topic: "/twistmocap/dashboard/rom", encoding: "json", schemaName: "twistmocap.dashboard.RangeOfMotion" },
  { topic: "/twistmocap/dashboard/gait", encoding: "json", schemaName: "twistmocap.dashboard.Gait" },
  { topic: "/twistmocap/dashboard/session", encoding: "json", schemaName: "twistmocap.dashboard.Session" },
  { topic: "/twistmocap/dashboard/events", encoding: "json", schemaName: "twistmocap.dashboard.Event" },
].map((c, i) => ({ id: i + 1, ...c, schemaEncoding: c.encoding === "cdr" ? "ros2msg" : "jsonschema",
                   schema: c.encoding === "cdr" ? SCHEMAS[c.schemaName] : "" }));
const CHANNEL = Object.fromEntries(CHANNELS.map((c) => [c.topic, c]));

/** @type {Set<{ws: import("ws").WebSocket, operator: boolean, subs: Map<number, number>, byChannel: Map<number, number>, adverts: Map<number, object>}>} */
const clients = new Set();

function sendJson(client, msg) {
  if (client.ws.readyState === 1) client.ws.send(JSON.stringify(msg));
}
function status(client, level, message) {
  sendJson(client, { op: "status", level, message });
}
function frame(subId, tNs, payload) {
  const buf = Buffer.allocUnsafe(13 + payload.byteLength);
  buf.writeUInt8(1, 0);
  buf.writeUInt32LE(subId, 1);
  buf.writeBigUInt64LE(tNs < 0n ? 0n : tNs, 5);
  buf.set(payload, 13);
  return buf;
}
function sendTo(client, topic, tNs, payload) {
  const subId = client.byChannel.get(CHANNEL[topic].id);
  if (subId === undefined || client.ws.readyState !== 1) return;
  // A client that cannot keep up loses frames rather than growing the queue without bound.
  if (client.ws.bufferedAmount > 8 << 20) return;
  client.ws.send(frame(subId, tNs, payload));
}
const anySubscribed = (topic) => [...clients].some((c) => c.byChannel.has(CHANNEL[topic].id));
function publish(topic, tNs, payloadOrFn, operatorPayloadFn = null) {
  if (!anySubscribed(topic)) return;
  const payload = typeof payloadOrFn === "function" ? payloadOrFn() : payloadOrFn;
  let operatorPayload = null;
  for (const c of clients) {
    if (operatorPayloadFn !== null && c.operator) sendTo(c, topic, tNs, (operatorPayload ??= operatorPayloadFn()));
    else sendTo(c, topic, tNs, payload);
  }
}
const json = (obj) => Buffer.from(JSON.stringify(obj, (_, v) => (typeof v === "bigint" ? v.toString() : v)));

const events = [];
function event(kind, subjectId, action, sequence, message) {
  const e = { stamp_ns: nowNs().toString(), kind, subject_id: subjectId ?? null, action: action ?? "",
              sequence: sequence === undefined || sequence === null ? "" : String(sequence), message };
  events.push(e);
  publish("/twistmocap/dashboard/events", nowNs(), json(e));
}

function latestFor(client, channel) {
  const tNs = nowNs();
  const subId = client.byChannel.get(channel.id);
  const send = (payload) => client.ws.send(frame(subId, tNs, payload));
  if (channel.topic === "/twistmocap/calibration")
    for (const s of subjects.values()) send(writeCalibration(calibrationMessage(s, tNs)));
  else if (channel.topic === "/twistmocap/dashboard/model") send(json(modelJson()));
  else if (channel.topic === "/twistmocap/dashboard/session") send(json(sessionJson()));
}

const COMMANDS = { calibrate_npose: 2, calibrate_tpose: 1, rezero_heading: "rezero", reset_calibration: "reset",
                   request_status: "status" };

function onClientMessage(client, channelId, data) {
  const channel = client.adverts.get(channelId);
  if (!channel) {
    status(client, 2, `unknown client channel ${channelId}`);
    return;
  }
  if (!client.operator && !opt.faults.has("token")) {
    // Read-only: the message is dropped (its advertise was refused already).
    event("command_refused", null, "", null, `read-only connection: message on ${channel.topic} dropped`);
    return;
  }
  let m;
  try {
    m = JSON.parse(Buffer.from(data).toString("utf8"));
    if (typeof m !== "object" || m === null) throw new Error("not an object");
  } catch (e) {
    status(client, 2, `bad JSON on ${channel.topic}: ${e.message}`);
    event("error", null, "", null, `bad JSON on ${channel.topic}`);
    return;
  }
  if (channel.topic === "/twistmocap/command") onCommand(client, m);
  else if (channel.topic === "/twistmocap/dashboard/control") onControl(client, m);
  else status(client, 2, `no such client topic ${channel.topic}`);
}

function onCommand(client, m) {
  const what = COMMANDS[m.action];
  const subject = subjects.get(m.subject_id);
  if (what === undefined || subject === undefined) {
    status(client, 2, `bad command: action ${JSON.stringify(m.action)} subject ${JSON.stringify(m.subject_id)}`);
    event("error", m.subject_id ?? null, String(m.action ?? ""), null, "bad command");
    return;
  }
  const seq = ++commandSeq;
  event("command_sent", subject.id, m.action, seq, `${m.action} sent to subject ${subject.id}`);
  const tNs = nowNs();
  if (typeof what === "number") {
    const hold = Number.isFinite(m.hold_s) && m.hold_s >= 0 ? Math.min(m.hold_s, 30) : 3;
    subject.state = 1;
    subject.pendingPose = what;
    subject.calibratingUntilNs = tNs + BigInt(Math.round(hold * 1e9));
    publishStatus(subject, tNs);
    event("fusion_ack", subject.id, m.action, seq, `subject ${subject.id} calibrating (${hold} s hold)`);
  } else if (what === "rezero" || what === "reset") {
    if (what === "reset") {
      subject.pose = 0;
      subject.calibrated = false;
      subject.state = 4;
    }
    newCalibration(subject, tNs);
    event("fusion_ack", subject.id, m.action, seq, `subject ${subject.id}: new calibration ${subject.calibrationSeq}`);
  } else {
    publishStatus(subject, tNs);
    event("fusion_ack", subject.id, m.action, seq, `subject ${subject.id}: status sent`);
  }
}
let commandSeq = 0;

function newCalibration(subject, tNs) {
  subject.calibrationSeq += 1n;
  const msg = calibrationMessage(subject, tNs);
  subject.lastCalibration = msg;
  publish("/twistmocap/calibration", tNs, () => writeCalibration(msg));
  event("calibration", subject.id, "", subject.calibrationSeq, `subject ${subject.id}: calibration ${subject.calibrationSeq}`);
}

const session = { recording: false, file: "", started_ns: "0", messages_written: 0, subject: null, trials: [],
                  record_dir: "/tmp/twistmocap-mock-sessions", error: "" };
function sessionJson() {
  if (session.recording) session.messages_written = Math.round((Date.now() - session.startedMs) * 0.04 * 31 * opt.subjects);
  const { startedMs: _, ...rest } = session;
  return rest;
}
function onControl(client, m) {
  if (m.action === "start_recording") {
    if (session.recording) {
      status(client, 2, "already recording");
      event("error", null, m.action, null, "already recording");
      return;
    }
    const trial = String(m.trial || `trial_${session.trials.length + 1}`);
    Object.assign(session, {
      recording: true, file: `${session.record_dir}/s${m.subject_id ?? 1}_${trial}.mcap`, started_ns: nowNs().toString(),
      startedMs: Date.now(), messages_written: 0, error: "",
      subject: { subject_id: m.subject_id ?? 1, height_m: m.height_m ?? 1.75, trial, notes: String(m.notes ?? "") },
    });
    event("recording_started", m.subject_id ?? null, m.action, null, `recording ${session.file}`);
  } else if (m.action === "stop_recording") {
    if (!session.recording) {
      status(client, 2, "not recording");
      event("error", null, m.action, null, "not recording");
      return;
    }
    const s = sessionJson();
    session.trials.push({ trial: s.subject.trial, file: s.file, started_ns: s.started_ns,
                          duration_s: (Date.now() - session.startedMs) / 1000, messages: s.messages_written, complete: true });
    session.recording = false;
    event("recording_stopped", s.subject.subject_id, m.action, null, `stopped ${s.file}`);
  } else if (m.action === "reset_rom" || m.action === "reset_gait") {
    for (const s of subjects.values()) if (m.subject_id === undefined || m.subject_id === s.id) if (m.action === "reset_rom") s.rom = null;
  } else {
    status(client, 2, `unknown control action ${JSON.stringify(m.action)}`);
    event("error", null, String(m.action ?? ""), null, "unknown control action");
    return;
  }
  publish("/twistmocap/dashboard/session", nowNs(), json(sessionJson()));
}

function onConnection(ws, req) {
  const url = new URL(req.url ?? "/", "http://x");
  const operator = url.searchParams.get("token") === opt.token;
  const client = { ws, operator, subs: new Map(), byChannel: new Map(), adverts: new Map() };
  clients.add(client);
  sendJson(client, {
    op: "serverInfo", name: `twistmocap dashboard ${VERSION}`, capabilities: ["clientPublish"],
    supportedEncodings: ["json"],
    metadata: { operator: String(operator), version: VERSION, vendor: "mock", domain: "0", record_dir: session.record_dir },
    sessionId: String(t0Ns),
  });
  sendJson(client, { op: "advertise", channels: CHANNELS.map(({ id, topic, encoding, schemaName, schema, schemaEncoding }) =>
    ({ id, topic, encoding, schemaName, schema, schemaEncoding })) });
  ws.on("close", () => clients.delete(client));
  ws.on("error", () => clients.delete(client));
  ws.on("message", (data, isBinary) => {
    if (isBinary) {
      const b = Buffer.isBuffer(data) ? data : Buffer.concat(data);
      if (b.length < 5 || b[0] !== 1) {
        status(client, 2, "unsupported binary client message");
        return;
      }
      onClientMessage(client, b.readUInt32LE(1), b.subarray(5));
      return;
    }
    let m;
    try {
      m = JSON.parse(data.toString("utf8"));
    } catch {
      status(client, 2, "bad JSON");
      return;
    }
    if (m.op === "subscribe") {
      for (const { id, channelId } of m.subscriptions ?? []) {
        const channel = CHANNELS.find((c) => c.id === channelId);
        if (!channel || client.subs.has(id) || client.byChannel.has(channelId)) {
          status(client, 1, `subscription ${id} to channel ${channelId} ignored`);
          continue;
        }
        client.subs.set(id, channelId);
        client.byChannel.set(channelId, id);
        latestFor(client, channel);
      }
    } else if (m.op === "unsubscribe") {
      for (const id of m.subscriptionIds ?? []) {
        const channelId = client.subs.get(id);
        client.subs.delete(id);
        if (channelId !== undefined) client.byChannel.delete(channelId);
      }
    } else if (m.op === "advertise") {
      for (const ch of m.channels ?? []) {
        if (!operator) {
          status(client, 2, `read-only: this connection has no operator token; ${ch.topic} refused`);
          if (opt.faults.has("token")) client.adverts.set(ch.id, ch);
          continue;
        }
        if (ch.encoding !== "json" || (ch.topic !== "/twistmocap/command" && ch.topic !== "/twistmocap/dashboard/control")) {
          status(client, 2, `client channel ${ch.topic} (${ch.encoding}) not accepted`);
          continue;
        }
        client.adverts.set(ch.id, ch);
      }
    } else if (m.op === "unadvertise") {
      for (const id of m.channelIds ?? []) client.adverts.delete(id);
    } else {
      status(client, 1, `unsupported operation ${m.op}`);
    }
  });
}

// ---- publishing loops ----------------------------------------------------------------------
function skeletonOf(subject, tNs) {
  const t = nsToMs(tNs - t0Ns) / 1000;
  const b = bodyAt(subject.k, t);
  const segments = SEGMENT_NAMES.map((_, i) => {
    const sensor = subject.sensors[i];
    const stale = sensor.last !== null && tNs - sensor.last > STALE_AFTER_NS;
    // A stale segment is held at its last pose, as the fusion holds it.
    if (stale && subject.held?.[i]) return { ...subject.held[i], stale: true };
    const pose = { world_p_segment: { x: b.P[i][0], y: b.P[i][1], z: b.P[i][2] }, world_r_segment: b.R[i],
                   valid: true, stale: false };
    (subject.held ??= [])[i] = pose;
    return pose;
  });
  const joints = JOINT_NAMES.map((_, j) => ({
    world_p_joint: segments[j + 1].world_p_segment, position_valid: true,
    isb_first_deg: b.first[j], isb_second_deg: b.second[j], isb_third_deg: b.third[j], isb_gimbal_lock: false,
    isb_valid: true, inter_segment_deg: Math.abs(b.first[j]), inter_segment_valid: INTER[JOINT_NAMES[j]] !== undefined,
    twist_angle_deg: b.third[j], twist_axis: { x: 0, y: 0, z: 1 }, twist_valid: true,
  }));
  subject.seq += 1n;
  return {
    subject_id: subject.id, source_id: 1, frame_sequence: subject.seq, frame_stamp_ns: tNs,
    oldest_sensor_stamp_ns: tNs - 1_000_000n, newest_sensor_stamp_ns: tNs,
    first_sample_publish_stamp_ns: tNs, completing_sample_publish_stamp_ns: tNs, fusion_publish_stamp_ns: nowNs(),
    fusion_state: subject.state, calibrated: subject.calibrated, segments, joints,
  };
}

function faulty(sk) {
  const f = structuredClone(sk);
  if (opt.faults.has("plot")) f.joints[9].isb_first_deg += 1e-6;
  if (opt.faults.has("avatar")) for (const s of f.segments) s.world_p_segment.x += 1e-5;
  return f;
}

function tfOf(skeleton) {
  const sec = Number(skeleton.frame_stamp_ns / 1_000_000_000n);
  const nanosec = Number(skeleton.frame_stamp_ns % 1_000_000_000n);
  return {
    transforms: skeleton.segments.map((s, i) => ({
      header: { stamp: { sec, nanosec }, frame_id: "world" },
      child_frame_id: `subject_${skeleton.subject_id}/${SEGMENT_NAMES[i]}`,
      transform: { translation: s.world_p_segment,
                   rotation: { x: s.world_r_segment.x, y: s.world_r_segment.y, z: s.world_r_segment.z, w: s.world_r_segment.w } },
    })),
  };
}

function romUpdate(subject, sk) {
  subject.rom ??= { frames: 0, since_ns: sk.frame_stamp_ns, min: [], max: [] };
  const r = subject.rom;
  r.frames += 1;
  sk.joints.forEach((j, i) => {
    [j.isb_first_deg, j.isb_second_deg, j.isb_third_deg].forEach((v, c) => {
      const k = i * 3 + c;
      r.min[k] = r.min[k] === undefined ? v : Math.min(r.min[k], v);
      r.max[k] = r.max[k] === undefined ? v : Math.max(r.max[k], v);
    });
  });
}

function tick(tNs) {
  for (const subject of subjects.values()) {
    // Sensors: each sample "published" at this tick unless stopped.
    for (const s of subject.sensors) {
      if (isStopped(subject, s.sensor_id, tNs)) {
        s.stopped = true;
        continue;
      }
      s.received += 1;
      s.last = tNs;
    }
    if (subject.calibratingUntilNs !== null && tNs >= subject.calibratingUntilNs) {
      subject.calibratingUntilNs = null;
      subject.pose = subject.pendingPose;
      subject.calibrated = true;
      subject.state = 2;
      newCalibration(subject, tNs);
      publishStatus(subject, tNs);
    }
    const sk = skeletonOf(subject, tNs);
    subject.framesPublished += 1n;
    romUpdate(subject, sk);
    publish("/twistmocap/skeleton", tNs, () => writeSkeleton(sk),
            opt.faults.has("plot") || opt.faults.has("avatar") ? () => writeSkeleton(faulty(sk)) : null);
    publish("/tf", tNs, () => writeTf(tfOf(sk)));
  }
}

function publishStatus(subject, tNs) {
  publish("/twistmocap/status", tNs, () => writeStatus({
    subject_id: subject.id, source_id: 1, stamp_ns: tNs, fusion_state: subject.state,
    frames_published: subject.framesPublished, frames_incomplete: 0n, rejected_unknown_sensor: 0n,
    sensors: subject.sensors.map((s) => {
      const stale = s.last === null || tNs - s.last > STALE_AFTER_NS;
      return {
        sensor_id: s.sensor_id, present: true, received: BigInt(s.received), accepted: BigInt(s.received),
        rejected_nan: 0n, rejected_non_unit: 0n, rejected_sequence: 0n, rejected_future_stamp: 0n,
        deadline_missed: 0, stale, alive: !stale, filter_flags: 77, last_sensor_stamp_ns: s.last ?? 0n,
      };
    }),
  }));
}

function sensorsJson(tNs) {
  return {
    stamp_ns: tNs.toString(),
    subjects: [...subjects.values()].map((subject) => ({
      subject_id: subject.id,
      sensors: subject.sensors.map((s, i) => ({
        sensor_id: s.sensor_id, segment: SEGMENT_NAMES[i], rate_hz: s.stopped ? 0 : opt.rate,
        latency_ms_p50: 0.4, latency_ms_max: 1.2, received: s.received,
        last_publish_stamp_ns: (s.last ?? 0n).toString(),
        silent_ms: s.last === null ? null : nsToMs(tNs - s.last), filter_flags: s.stopped ? 1 : 77,
        battery_pct: Math.max(5, 96 - i - subject.k),
      })),
    })),
  };
}

function romJson() {
  return {
    subjects: [...subjects.values()].map((s) => ({
      subject_id: s.id, trial_frames: s.rom?.frames ?? 0, since_ns: (s.rom?.since_ns ?? 0n).toString(),
      angles: JOINT_NAMES.flatMap((joint, j) => modelOf(s.id).joints[j].angles.map((a) => {
        const k = j * 3 + a.component;
        const min = s.rom?.min[k];
        const max = s.rom?.max[k];
        const other = joint.startsWith("left_") ? joint.replace("left_", "right_") : joint.startsWith("right_") ? joint.replace("right_", "left_") : null;
        let asym = null;
        if (other !== null && min !== undefined) {
          const o = JOINT_NAMES.indexOf(other) * 3 + a.component;
          const r1 = max - min;
          const r2 = s.rom.max[o] - s.rom.min[o];
          asym = r1 + r2 > 0 ? (200 * (r1 - r2)) / (r1 + r2) : null;
        }
        return { joint, component: a.component, angle: a.name, plane: a.plane, frames: s.rom?.frames ?? 0,
                 min_deg: min ?? null, max_deg: max ?? null, range_deg: min === undefined ? null : max - min,
                 asymmetry_pct: asym };
      })),
    })),
  };
}

function gaitJson() {
  const curve = (amp, off, phase) => Array.from({ length: 101 }, (_, i) => off + amp * Math.sin((2 * Math.PI * i) / 100 + phase));
  return {
    subjects: [...subjects.values()].map((s) => ({
      subject_id: s.id,
      sides: ["left", "right"].map((side, n) => ({
        side, cycles: 6, stride_s_mean: 1 / (0.85 + 0.03 * s.k), stride_s_sd: 0.02,
        cadence_steps_per_min: 120 * (0.85 + 0.03 * s.k), last_heel_strike_ns: nowNs().toString(),
        curves: [
          { angle: "knee_flexion", mean_deg: curve(29, 32, -1.1 + n * Math.PI), sd_deg: curve(0, 3, 0) },
          { angle: "hip_flexion", mean_deg: curve(22, 12, n * Math.PI), sd_deg: curve(0, 2.5, 0) },
        ],
      })),
    })),
    normative: null,
  };
}

const modelJson = () => ({ subjects: [...subjects.values()].map((s) => modelOf(s.id)) });

// ---- HTTP -------------------------------------------------------------------------------------
const TYPES = { ".html": "text/html; charset=utf-8", ".js": "text/javascript; charset=utf-8", ".css": "text/css; charset=utf-8",
                ".map": "application/json", ".json": "application/json", ".svg": "image/svg+xml", ".png": "image/png",
                ".woff2": "font/woff2", ".ico": "image/x-icon", ".txt": "text/plain; charset=utf-8" };
const http = createServer(async (req, res) => {
  const url = new URL(req.url ?? "/", "http://x");
  const host = req.headers.host ?? `127.0.0.1:${http.address().port}`;
  const headers = {
    "Content-Security-Policy": `default-src 'self'; connect-src 'self' ws://${host}; img-src 'self' data: blob:; style-src 'self' 'unsafe-inline'`,
    "Cache-Control": "no-store", "X-Content-Type-Options": "nosniff",
  };
  if (req.method !== "GET" && req.method !== "HEAD") {
    res.writeHead(405, headers).end();
    return;
  }
  if (url.pathname === "/healthz") {
    res.writeHead(200, { ...headers, "Content-Type": "text/plain" }).end("ok");
    return;
  }
  const name = url.pathname === "/" ? "index.html" : url.pathname.slice(1);
  // Flat names only: the bundle has no folders, and nothing outside DIR is served.
  if (opt.static === null || !/^[A-Za-z0-9._-]+$/.test(name) || name.startsWith(".")) {
    res.writeHead(404, headers).end("not found");
    return;
  }
  const file = path.join(opt.static, name);
  try {
    if (!(await stat(file)).isFile()) throw new Error("not a file");
    const body = await readFile(file);
    res.writeHead(200, { ...headers, "Content-Type": TYPES[path.extname(name)] ?? "application/octet-stream" }).end(body);
  } catch {
    res.writeHead(404, headers).end("not found");
  }
});
const wss = new WebSocketServer({
  server: http,
  handleProtocols: (protocols) => (protocols.has(SUBPROTOCOL) ? SUBPROTOCOL : false),
});
wss.on("connection", onConnection);

http.listen(opt.port, opt.bind, () => {
  const { port } = http.address();
  console.log(`dashboard: http://${opt.bind}:${port}/#token=${opt.token}`);
  console.log(`read-only: http://${opt.bind}:${port}/`);
  console.log(`mock: ${opt.subjects} subject(s) at ${opt.rate} Hz` +
              (opt.stopSensor ? `, sensor ${opt.stopSensor.subject}:${opt.stopSensor.sensor} stops ${opt.stopAt === null ? "on SIGUSR1" : `at ${opt.stopAt} s`}` : "") +
              (opt.faults.size ? `, FAULTS ${[...opt.faults].join(",")}` : ""));
  // Frames on an absolute schedule (setInterval drifts): frame k at t0 + k / rate.
  const periodNs = BigInt(Math.round(1e9 / opt.rate));
  let k = 0n;
  const step = () => {
    const target = t0Ns + k * periodNs;
    const now = nowNs();
    if (now >= target) {
      tick(now);
      k += 1n;
      // After a stall, skip the frames that are already late instead of sending a burst.
      while (t0Ns + k * periodNs < now) k += 1n;
    }
    setTimeout(step, Math.max(0, nsToMs(t0Ns + k * periodNs - nowNs())));
  };
  step();
  setInterval(() => {
    const t = nowNs();
    for (const s of subjects.values()) publishStatus(s, t);
  }, 250);
  setInterval(() => publish("/twistmocap/dashboard/sensors", nowNs(), () => json(sensorsJson(nowNs()))), 200);
  setInterval(() => publish("/twistmocap/dashboard/rom", nowNs(), () => json(romJson())), 500);
  setInterval(() => publish("/twistmocap/dashboard/gait", nowNs(), () => json(gaitJson())), 1000);
  setInterval(() => publish("/twistmocap/dashboard/session", nowNs(), () => json(sessionJson())), 1000);
});

for (const sig of ["SIGINT", "SIGTERM"]) process.on(sig, () => {
  for (const c of clients) c.ws.terminate();
  http.close();
  process.exit(0);
});
