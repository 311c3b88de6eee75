#!/usr/bin/env node
// The dashboard's browser test: headless Chromium from Debian (/usr/bin/chromium, driven by
// playwright-core, which never downloads a browser) opens the operator link of a running
// `twistmocap dashboard` (or of mock_server.mjs) and compares what the page shows with what the
// server published, as read by this script's own Foxglove WebSocket client (fox_client.mjs,
// decoding the CDR itself). One line per check, then a JSON summary; exit 0 only if every
// selected check passed. README.md beside this file says what each check proves.
//
//   node dashboard_browser_test.mjs 'http://127.0.0.1:PORT/#token=T' [--checks load,plot,...]
//        [--subjects 1,2] [--subject 1] [--stale-sensor SUBJECT:SENSOR] [--perf-seconds 10]
//        [--artifacts DIR] [--timeout 120] ...   (--help lists them all)
import { mkdirSync, rmSync, writeFileSync, appendFileSync, readdirSync, readFileSync } from "node:fs";
import path from "node:path";
import { chromium } from "playwright-core";
import { connectClient } from "./fox_client.mjs";
import { JOINT_LEFT_KNEE, rotate } from "./schemas.mjs";

// In the order they run.
const ALL_CHECKS = ["load", "plot", "avatar", "calibrate", "token", "perf", "screenshot", "stale"];
const CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
  "--disable-component-update", "--disable-sync", "--no-first-run", "--enable-unsafe-swiftshader",
  "--use-angle=swiftshader"];
const KNEE_KEY = "left_knee:0";
const AVATAR_SEGMENTS = [0, 1, 2, 4, 9, 10, 11, 14];

const HELP = `usage: dashboard_browser_test.mjs URL [options]
  URL                     the operator link, http://HOST:PORT/#token=TOKEN
  --checks LIST           of ${ALL_CHECKS.join(",")} (default: all but stale; 'all' = every one)
  --subjects LIST         subject ids the page must show (default 1)
  --subject ID            the subject the plot/avatar/stale/calibrate checks use (default: first of --subjects)
  --frames N              frames compared by plot and avatar (default 8)
  --live-wait S           plot/avatar wait this long for a moving, valid skeleton (default 30)
  --stale-sensor S:ID     the sensor the IMU node stops (needed by 'stale')
  --stale-wait S          how long to wait for it to go stale (default 40)
  --stale-limit-ms MS     the bound on stale_latency_ms (default 100, the issue's)
  --sample-period-ms MS   the stopped sensor's sample period (default: 1000/rate_hz seen, else 25)
  --procedure npose|tpose calibration procedure to select (default npose)
  --hold-s S              value typed into hold-input before calibrating (default: leave the page's)
  --calibrate-timeout S   wait for the new Calibration (default 30)
  --token-wait S          how long a refused command must not produce a Calibration (default 4)
  --perf-seconds S        perf window (default 10)
  --min-fps F             also fail perf if fps p50 < F (default: the figure is only reported)
  --server-pid PID        report this process's CPU and memory over the perf window (the dashboard server)
  --artifacts DIR         screenshots, console log, summary.json, the browser profile (default ./dashboard-artifacts)
  --timeout S             bound on the whole run (default 120)`;

function parseArgs(argv) {
  const o = { url: null, checks: ALL_CHECKS.filter((c) => c !== "stale"), subjects: [1], subject: null, frames: 8, liveWait: 30,
              staleSensor: null, staleWait: 40, staleLimitMs: 100, samplePeriodMs: null, procedure: "npose", holdS: null,
              calibrateTimeout: 30, tokenWait: 4, perfSeconds: 10, serverPid: null, minFps: null, artifacts: "dashboard-artifacts", timeout: 120 };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    const v = () => {
      if (i + 1 >= argv.length) throw new Error(`${a} needs a value`);
      return argv[++i];
    };
    const num = (name) => {
      const x = Number(v());
      if (!Number.isFinite(x) || x < 0) throw new Error(`${name} needs a number >= 0`);
      return x;
    };
    if (a === "--help" || a === "-h") {
      console.log(HELP);
      process.exit(0);
    } else if (a === "--checks") {
      const list = v();
      o.checks = list === "all" ? [...ALL_CHECKS] : list.split(",").map((s) => s.trim()).filter(Boolean);
      const bad = o.checks.filter((c) => !ALL_CHECKS.includes(c));
      if (bad.length) throw new Error(`unknown check(s) ${bad.join(",")}; known: ${ALL_CHECKS.join(",")}`);
    } else if (a === "--subjects") o.subjects = v().split(",").map(Number);
    else if (a === "--subject") o.subject = Number(v());
    else if (a === "--frames") o.frames = Math.max(2, Math.round(num(a)));
    else if (a === "--live-wait") o.liveWait = num(a);
    else if (a === "--stale-sensor") {
      const m = /^(\d+):(\d+)$/.exec(v());
      if (!m) throw new Error("--stale-sensor SUBJECT:SENSOR");
      o.staleSensor = { subject: Number(m[1]), sensor: Number(m[2]) };
    } else if (a === "--stale-wait") o.staleWait = num(a);
    else if (a === "--stale-limit-ms") o.staleLimitMs = num(a);
    else if (a === "--sample-period-ms") o.samplePeriodMs = num(a);
    else if (a === "--procedure") {
      o.procedure = v();
      if (!["npose", "tpose"].includes(o.procedure)) throw new Error("--procedure npose|tpose");
    } else if (a === "--hold-s") o.holdS = num(a);
    else if (a === "--calibrate-timeout") o.calibrateTimeout = num(a);
    else if (a === "--token-wait") o.tokenWait = num(a);
    else if (a === "--perf-seconds") o.perfSeconds = num(a);
    else if (a === "--server-pid") o.serverPid = Math.round(num(a));
    else if (a === "--min-fps") o.minFps = num(a);
    else if (a === "--artifacts") o.artifacts = v();
    else if (a === "--timeout") o.timeout = num(a);
    else if (a.startsWith("--")) throw new Error(`unknown option ${a}`);
    else if (o.url === null) o.url = a;
    else throw new Error(`unexpected argument ${a}`);
  }
  if (o.url === null) throw new Error("no URL given\n" + HELP);
  if (o.subjects.some((s) => !Number.isInteger(s))) throw new Error("--subjects: integers");
  o.subject ??= o.subjects[0];
  o.checks = ALL_CHECKS.filter((c) => o.checks.includes(c));
  return o;
}

let opt;
try {
  opt = parseArgs(process.argv.slice(2));
} catch (e) {
  console.error(`dashboard_browser_test: ${e.message}`);
  process.exit(2);
}

// ---- the URLs -------------------------------------------------------------------------------
const pageUrl = new URL(opt.url);
const token = new URLSearchParams(pageUrl.hash.slice(1)).get("token");
const origin = pageUrl.origin;                 // http://HOST:PORT
const host = pageUrl.host;                     // HOST:PORT
const readOnlyUrl = `${origin}/`;
const wsUrl = `ws://${host}/`;

const artifacts = path.resolve(opt.artifacts);
mkdirSync(artifacts, { recursive: true });
const consoleLog = path.join(artifacts, "console.log");
writeFileSync(consoleLog, "");

// ---- reporting ------------------------------------------------------------------------------
const results = {};   // check → { ok, message, ...figures }
function report(check, ok, message, figures = {}) {
  results[check] = { ok, message, ...figures };
  console.log(`${ok ? "PASS" : "FAIL"} ${check}: ${message}`);
}
const wallMs = () => performance.timeOrigin + performance.now();
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
/// Polls fn() until it returns a value other than undefined/null/false, or throws after ms.
async function until(what, ms, fn, everyMs = 25) {
  const end = Date.now() + ms;
  for (;;) {
    const v = await fn();
    if (v !== undefined && v !== null && v !== false) return v;
    if (Date.now() > end) throw new Error(`timed out after ${ms} ms waiting for ${what}`);
    await sleep(everyMs);
  }
}
const fmt = (x, d = 1) => (x === null || x === undefined || !Number.isFinite(x) ? String(x) : x.toFixed(d));

// ---- the independent observer ---------------------------------------------------------------
// frames[subject]: frame_sequence (string) → what the checks compare with; bounded.
const frames = new Map();
const calibrations = [];            // every Calibration received: { subject, seq (BigInt), pose, receivedMs }
const serverEvents = [];            // Event JSON received on the events channel
const sensorHistory = [];           // the stale sensor's entries: { receivedMs, last_publish_ns (BigInt), rate_hz }
let model = null;
const FRAMES_KEPT = 4000;
function onObserved(topic, m, receivedMs) {
  if (m.decode_error) {
    observerErrors.push(`${topic}: ${m.decode_error}`);
    return;
  }
  if (topic === "/twistmocap/skeleton") {
    let f = frames.get(m.subject_id);
    if (!f) frames.set(m.subject_id, (f = new Map()));
    f.set(String(m.frame_sequence), {
      knee: m.joints[JOINT_LEFT_KNEE].isb_first_deg,
      kneeValid: m.joints[JOINT_LEFT_KNEE].isb_valid,
      segments: m.segments,
      receivedMs,
      firstSamplePublishNs: m.first_sample_publish_stamp_ns,
      fusionPublishNs: m.fusion_publish_stamp_ns,
    });
    if (f.size > FRAMES_KEPT) f.delete(f.keys().next().value);
  } else if (topic === "/twistmocap/calibration") {
    calibrations.push({ subject: m.subject_id, seq: BigInt(m.sequence_number), pose: m.pose, receivedMs,
                        statuses: m.segments.map((g) => g.status) });
  } else if (topic === "/twistmocap/dashboard/events") {
    serverEvents.push({ ...m, receivedMs });
  } else if (topic === "/twistmocap/dashboard/model") {
    model = m;
  } else if (topic === "/twistmocap/dashboard/sensors" && opt.staleSensor) {
    const s = m.subjects?.find((x) => x.subject_id === opt.staleSensor.subject)
      ?.sensors?.find((x) => x.sensor_id === opt.staleSensor.sensor);
    if (s) sensorHistory.push({ receivedMs, last_publish_ns: BigInt(s.last_publish_stamp_ns ?? "0"), rate_hz: s.rate_hz, silent_ms: s.silent_ms });
  }
}
const observerErrors = [];
const latestCalibrationSeq = (subject) =>
  calibrations.filter((c) => c.subject === subject).reduce((a, c) => (c.seq > a ? c.seq : a), -1n);

// ---- run ------------------------------------------------------------------------------------
let context = null;
let observer = null;
const extraClients = [];
const requests = [];                // every request the page made: { url, kind }
const pageErrors = [];

function foreign(urlString) {
  let u;
  try {
    u = new URL(urlString);
  } catch {
    return true;
  }
  if (["data:", "blob:", "about:"].includes(u.protocol)) return false;
  return u.host !== host || !["http:", "ws:"].includes(u.protocol);
}

// Long tasks (> 50 ms on the page's main thread), kept by a PerformanceObserver the test adds
// before the page's own scripts: a passive view that says why a message waited.
function longTaskRecorder() {
  const kept = (window.__testLongTasks = []);
  try {
    new PerformanceObserver((list) => {
      for (const e of list.getEntries()) {
        kept.push([performance.timeOrigin + e.startTime, e.duration]);
        if (kept.length > 5000) kept.shift();
      }
    }).observe({ type: "longtask", buffered: true });
  } catch { /* no longtask support: nothing recorded */ }
}
/// Long tasks [wall ms start, duration ms] overlapping [fromMs, toMs].
async function longTasks(page, fromMs, toMs) {
  const all = await page.evaluate(() => window.__testLongTasks ?? []);
  return all.filter(([t, d]) => t + d >= fromMs && t <= toMs);
}

async function newPage(label) {
  const page = await context.newPage();
  await page.addInitScript(longTaskRecorder);
  page.setDefaultTimeout(15000);
  page.on("request", (r) => requests.push({ url: r.url(), kind: r.resourceType(), page: label }));
  page.on("websocket", (ws) => requests.push({ url: ws.url(), kind: "websocket", page: label }));
  page.on("console", (m) => appendFileSync(consoleLog, `[${label}] ${m.type()}: ${m.text()}\n`));
  page.on("pageerror", (e) => {
    pageErrors.push(`[${label}] ${e.message}`);
    appendFileSync(consoleLog, `[${label}] pageerror: ${e.stack ?? e.message}\n`);
  });
  return page;
}

const hook = (page, expr, ...args) => page.evaluate(expr, ...args);

async function checkLoad(page) {
  const t0 = Date.now();
  const response = await page.goto(opt.url, { waitUntil: "load", timeout: 20000 });
  const csp = (await response?.allHeaders())?.["content-security-policy"] ?? null;
  await page.waitForFunction(() => window.twistmocap?.connected === true, null, { timeout: 15000 });
  const connectedMs = Date.now() - t0;
  const isOperator = await hook(page, () => window.twistmocap.operator);
  for (const s of opt.subjects) await page.getByTestId(`subject-card-${s}`).waitFor({ state: "visible", timeout: 15000 });
  const seen = await until("subjects() to list the expected subjects", 10000, async () => {
    const ids = (await hook(page, () => window.twistmocap.subjects())).map(Number);
    return opt.subjects.every((s) => ids.includes(s)) ? ids : null;
  });
  const bad = requests.filter((r) => foreign(r.url));
  const tokenLeak = requests.filter((r) => r.kind !== "websocket" && token && r.url.includes(token));
  const problems = [];
  if (isOperator !== true) problems.push(`operator is ${isOperator} on the operator link`);
  // The page's own defence against third-party requests (the request log is the test's).
  if (!csp || !/(^|;)\s*default-src 'self'\s*(;|$)/.test(csp)) problems.push(`Content-Security-Policy without default-src 'self': ${csp}`);
  if (bad.length) problems.push(`requests to other hosts: ${bad.map((r) => r.url).join(" ")}`);
  if (tokenLeak.length) problems.push(`token in HTTP requests: ${tokenLeak.map((r) => r.url).join(" ")}`);
  if (pageErrors.length) problems.push(`page errors: ${pageErrors.join(" | ")}`);
  report("load", problems.length === 0,
         problems.length ? problems.join("; ")
           : `connected in ${connectedMs} ms, operator, subjects [${seen.join(",")}], ${requests.length} requests all to ${host}; CSP "${csp}"`,
         { connected_ms: connectedMs, subjects: seen, requests: requests.length, csp });
}

/// The observer's record of a frame, waiting briefly: the page and the observer get the same
/// frame from the server at about the same time, either may be first.
async function observed(subject, seq) {
  return until(`frame ${seq} of subject ${subject} on the observer`, 3000, () => frames.get(subject)?.get(String(seq)), 10);
}

async function checkPlot(page) {
  const s = opt.subject;
  const compared = [];
  let maxDiff = 0;
  let invalid = 0;
  const problems = [];
  // Compare at least --frames frames, and keep going (up to --live-wait) until the published
  // angle has moved: a page that plots a constant, or the wrong frame, is caught only on a
  // changing signal (an uncalibrated fusion publishes a still one).
  const spread = () => {
    const v = compared.map((c) => c.published);
    return v.length ? Math.max(...v) - Math.min(...v) : 0;
  };
  const end = Date.now() + opt.liveWait * 1000;
  let misses = 0;
  while ((compared.length < opt.frames || spread() < 1) && Date.now() < end && problems.length === 0) {
    const p = await hook(page, (id) => window.twistmocap.plotted(id), s);
    if (!p || p.values?.[KNEE_KEY] === undefined) {
      if (++misses > 40) problems.push(`plotted(${s}) has no ${KNEE_KEY}: ${JSON.stringify(p)?.slice(0, 200)}`);
      await sleep(250);
      continue;
    }
    const seq = String(p.frame_sequence);
    if (!compared.some((c) => c.seq === seq)) {
      const f = await observed(s, seq);
      if (!f.kneeValid) {
        invalid++;  // what a page draws for an invalid angle (a gap) is its own business
      } else {
        const diff = Math.abs(Number(p.values[KNEE_KEY]) - f.knee);
        maxDiff = Math.max(maxDiff, Number.isNaN(diff) ? Infinity : diff);
        compared.push({ seq, page: p.values[KNEE_KEY], published: f.knee });
        if (!(diff <= 1e-9)) problems.push(`frame ${seq}: page ${p.values[KNEE_KEY]} published ${f.knee}`);
      }
    }
    await sleep(130);
  }
  if (problems.length === 0 && compared.length < opt.frames)
    problems.push(`only ${compared.length} plotted frames with a valid published angle in ${opt.liveWait} s (${invalid} invalid)`);
  else if (problems.length === 0 && spread() < 1)
    problems.push(`the published ${KNEE_KEY} stayed within ${fmt(spread(), 3)} deg over ${compared.length} frames ` +
                  `(values ${compared[0].published}…): no moving signal to compare (is the fusion calibrated?)`);
  const seqs = compared.map((c) => c.seq);
  const values = compared.map((c) => c.published);
  report("plot", problems.length === 0,
         problems.length ? problems.slice(0, 4).join("; ")
           : `${KNEE_KEY} of subject ${s} equals the published isb_first_deg in ${compared.length} frames ` +
             `(seq ${seqs[0]}..${seqs[seqs.length - 1]}, values ${fmt(Math.min(...values), 2)}..${fmt(Math.max(...values), 2)} deg, max |diff| ${maxDiff})` +
             (invalid ? `, ${invalid} frames with an invalid angle not compared` : ""),
         { frames: compared.length, max_abs_diff_deg: maxDiff, value_spread_deg: spread(), invalid_frames: invalid });
}

function expectedColor(seg, modelSeg) {
  if (!seg.valid) return "invalid";
  if (seg.stale) return "stale";
  if (modelSeg && modelSeg.sensor_id === 0) return "inferred";
  return "measured";
}

async function checkAvatar(page) {
  const s = opt.subject;
  const subjectModel = model?.subjects?.find((m) => m.subject_id === s) ?? null;
  const problems = [];
  let maxOrigin = 0;
  let maxTip = 0;
  const seqs = new Set();
  const validSeqs = new Set();  // frames in which at least one valid segment was compared
  let compared = 0;
  let invalid = 0;
  const want = Math.min(opt.frames, 5);
  const end = Date.now() + opt.liveWait * 1000;
  while ((validSeqs.size < want) && Date.now() < end && problems.length === 0) {
    const got = await hook(page, ({ id, idx }) => idx.map((i) => window.twistmocap.avatarSegment(id, i)),
                           { id: s, idx: AVATAR_SEGMENTS });
    for (let k = 0; k < AVATAR_SEGMENTS.length; k++) {
      const i = AVATAR_SEGMENTS[k];
      const a = got[k];
      if (!a || !Array.isArray(a.origin)) {
        problems.push(`avatarSegment(${s}, ${i}) = ${JSON.stringify(a)}`);
        break;
      }
      const f = await observed(s, a.frame_sequence);
      const seg = f.segments[i];
      seqs.add(String(a.frame_sequence));
      if (subjectModel) {
        const color = expectedColor(seg, subjectModel.segments[i]);
        if (a.color !== color) problems.push(`segment ${i} frame ${a.frame_sequence}: color ${a.color} expected ${color}`);
      }
      // Where an invalid segment is drawn (hidden, held) is the page's choice: only its colour is checked.
      if (!seg.valid) {
        invalid++;
        continue;
      }
      const p = [seg.world_p_segment.x, seg.world_p_segment.y, seg.world_p_segment.z];
      const dOrigin = Math.max(...p.map((x, c) => Math.abs(x - a.origin[c])));
      maxOrigin = Math.max(maxOrigin, Number.isNaN(dOrigin) ? Infinity : dOrigin);
      if (!(dOrigin <= 1e-6)) problems.push(`segment ${i} frame ${a.frame_sequence}: origin ${a.origin} published ${p}`);
      if (subjectModel) {
        const tipIn = subjectModel.segments[i].tip_in_segment;
        const r = rotate(seg.world_r_segment, tipIn);
        const tip = p.map((x, c) => x + r[c]);
        const dTip = Math.max(...tip.map((x, c) => Math.abs(x - (a.tip?.[c] ?? NaN))));
        maxTip = Math.max(maxTip, Number.isNaN(dTip) ? Infinity : dTip);
        if (!(dTip <= 1e-6)) problems.push(`segment ${i} frame ${a.frame_sequence}: tip ${a.tip} expected ${tip}`);
      }
      validSeqs.add(String(a.frame_sequence));
      compared++;
    }
    await sleep(150);
  }
  if (problems.length === 0 && validSeqs.size < want)
    problems.push(`only ${validSeqs.size} frames with a valid segment in ${opt.liveWait} s (${invalid} invalid segment poses: is the fusion calibrated?)`);
  report("avatar", problems.length === 0,
         problems.length ? problems.slice(0, 4).join("; ")
           : `${compared} valid segment poses in ${validSeqs.size} frames: origin max |diff| ${maxOrigin.toExponential(1)} m` +
             (subjectModel ? `, tip (origin + R·tip_in_segment) max |diff| ${maxTip.toExponential(1)} m, colours as the validity flags` : ", no model: tips and colours not checked") +
             (invalid ? `; ${invalid} invalid segment poses (colour only)` : ""),
         { segments_compared: compared, frames: validSeqs.size, invalid_segments: invalid, max_origin_diff_m: maxOrigin,
           max_tip_diff_m: subjectModel ? maxTip : null });
}

async function checkStale(page) {
  if (!opt.staleSensor) {
    report("stale", false, "no --stale-sensor SUBJECT:SENSOR given");
    return;
  }
  const { subject, sensor } = opt.staleSensor;
  const startMs = wallMs();
  const staleAt = await until(`sensorStaleAt(${subject}, ${sensor})`, opt.staleWait * 1000,
                              () => hook(page, ({ s, id }) => window.twistmocap.sensorStaleAt(s, id), { s: subject, id: sensor }), 50)
    .catch((e) => e);
  if (staleAt instanceof Error) {
    const last = sensorHistory[sensorHistory.length - 1];
    report("stale", false, `${staleAt.message} (observer: last_publish_stamp_ns ${last?.last_publish_ns}, silent_ms ${last?.silent_ms})`);
    return;
  }
  // The sensors channel runs at 5 Hz: wait for a few more updates so that the largest
  // last_publish_stamp_ns seen is the sensor's very last sample.
  const staleSeenMs = wallMs();
  await sleep(700);
  const before = sensorHistory.filter((h) => h.receivedMs <= staleSeenMs + 700);
  const lastPubNs = before.reduce((a, h) => (h.last_publish_ns > a ? h.last_publish_ns : a), 0n);
  const distinct = new Set(before.map((h) => h.last_publish_ns)).size;
  const aliveRate = [...before].reverse().find((h) => h.rate_hz > 0)?.rate_hz;
  const periodMs = opt.samplePeriodMs ?? (aliveRate ? 1000 / aliveRate : 25);
  const lastPubMs = Number(lastPubNs) / 1e6;
  const fromLast = staleAt - lastPubMs;
  const fromStop = staleAt - (lastPubMs + periodMs);
  // Where the time went: the first frame whose segment of this sensor is flagged stale (the
  // fusion's publish stamp and when the observer got it), before the page showed it.
  const segIndex = model?.subjects?.find((m) => m.subject_id === subject)?.segments?.find((g) => g.sensor_id === sensor)?.index;
  let firstStale = null;
  if (segIndex !== undefined) {
    for (const [seq, f] of frames.get(subject) ?? []) {
      if (f.fusionPublishNs > lastPubNs && f.segments[segIndex]?.stale) {
        if (firstStale === null || BigInt(seq) < BigInt(firstStale.seq)) firstStale = { seq, ...f };
      }
    }
  }
  const fusionFlagMs = firstStale ? Number(firstStale.fusionPublishNs) / 1e6 - lastPubMs : null;
  const observerFlagMs = firstStale ? firstStale.receivedMs - lastPubMs : null;

  const busy = firstStale ? await longTasks(page, firstStale.receivedMs, staleAt) : [];
  const busyMs = busy.reduce((a, [, d]) => a + d, 0);
  const state = await hook(page, ({ s, id }) => window.twistmocap.sensorState(s, id), { s: subject, id: sensor });
  const rowState = await page.getByTestId(`sensor-${subject}-${sensor}`).getAttribute("data-state", { timeout: 2000 }).catch(() => null);
  const problems = [];
  if (lastPubNs === 0n) problems.push("the observer never saw the sensor's last_publish_stamp_ns");
  else if (distinct < 2) problems.push("the observer never saw the sensor publishing (stopped before the test watched: --at too early?)");
  if (staleAt < startMs - 1000 && distinct < 2) problems.push("the page showed the sensor stale before the check started");
  if (fromLast < 0) problems.push(`the page showed it stale ${fmt(-fromLast)} ms before its last sample`);
  if (!(fromStop <= opt.staleLimitMs)) problems.push(`stale ${fmt(fromStop)} ms after the node stopped (> ${opt.staleLimitMs} ms)`);
  if (state !== "stale") problems.push(`sensorState = ${state}`);
  if (rowState !== "stale") problems.push(`sensor-${subject}-${sensor} data-state = ${rowState}`);
  report("stale", problems.length === 0,
         `${problems.length ? problems.join("; ") + "; " : ""}sensor ${subject}:${sensor} stale ${fmt(fromStop)} ms after the node stopped ` +
         `(last sample + ${fmt(periodMs)} ms), ${fmt(fromLast)} ms after its last sample` +
         (firstStale ? `; after the last sample: the skeleton flagged it stale at +${fmt(fusionFlagMs)} ms (fusion publish stamp, frame ${firstStale.seq}), ` +
                       `the observer got that frame at +${fmt(observerFlagMs)} ms, the page showed it at +${fmt(fromLast)} ms` +
                       (busy.length ? ` (in between, ${busy.length} long task(s) of ${fmt(busyMs)} ms on the page's main thread)` : "")
                     : "; no skeleton frame flagged its segment stale"),
         { stale_latency_ms: fromStop, stale_latency_from_last_sample_ms: fromLast, sample_period_ms: periodMs,
           last_publish_stamp_ns: lastPubNs.toString(), stale_at_ms: staleAt, limit_ms: opt.staleLimitMs,
           skeleton_stale_flag_after_last_sample_ms: fusionFlagMs, observer_stale_frame_after_last_sample_ms: observerFlagMs,
           long_tasks_before_shown: busy.length, long_task_ms_before_shown: busyMs });
}

async function inSubjectCard(page, testid) {
  // A control inside the subject's card if the page has one per subject, else the page's only one.
  const scoped = page.getByTestId(`subject-card-${opt.subject}`).getByTestId(testid);
  return (await scoped.count()) > 0 ? scoped.first() : page.getByTestId(testid).first();
}

async function checkCalibrate(page) {
  const s = opt.subject;
  const action = `calibrate_${opt.procedure}`;
  const wantPose = opt.procedure === "npose" ? 2 : 1;
  const prevSeq = latestCalibrationSeq(s);
  const pageBefore = await hook(page, (id) => window.twistmocap.calibration(id), s);
  const eventsBefore = await hook(page, () => window.twistmocap.events().length);
  const serverEventsBefore = serverEvents.length;
  await (await inSubjectCard(page, "procedure-select")).selectOption(opt.procedure);
  if (opt.holdS !== null) await (await inSubjectCard(page, "hold-input")).fill(String(opt.holdS));
  const button = await inSubjectCard(page, "calibrate-button");
  await button.click();
  const clickMs = wallMs();
  const problems = [];
  const fresh = await until(`a Calibration of subject ${s} after ${prevSeq}`, opt.calibrateTimeout * 1000,
                            () => calibrations.find((c) => c.subject === s && c.seq > prevSeq), 20).catch((e) => e);
  if (fresh instanceof Error) {
    const evs = serverEvents.slice(serverEventsBefore).map((e) => `${e.kind}:${e.message}`);
    report("calibrate", false, `${fresh.message}; server events since the click: ${JSON.stringify(evs)}`,
           { previous_sequence: prevSeq.toString() });
    return;
  }
  const shown = await until(`calibration(${s}) to show ${fresh.seq}`, 5000, async () => {
    const c = await hook(page, (id) => window.twistmocap.calibration(id), s);
    return c && String(c.sequence_number) === String(fresh.seq) ? c : null;
  }).catch((e) => e);
  if (shown instanceof Error) problems.push(`${shown.message} (shows ${JSON.stringify(await hook(page, (id) => window.twistmocap.calibration(id), s))})`);
  else {
    // What the page shows of it: the pose and each segment's status, as published.
    const pageStatuses = (shown.segments ?? []).map((x) => Number(typeof x === "object" && x !== null ? x.status : x));
    if (Number(shown.pose) !== fresh.pose) problems.push(`calibration(${s}).pose ${shown.pose}, published ${fresh.pose}`);
    if (JSON.stringify(pageStatuses) !== JSON.stringify(fresh.statuses))
      problems.push(`calibration(${s}).segments ${JSON.stringify(pageStatuses)}, published ${JSON.stringify(fresh.statuses)}`);
  }
  if (fresh.pose !== wantPose) problems.push(`Calibration.pose ${fresh.pose}, expected ${wantPose} for ${opt.procedure}`);
  const pageEvents = await until("command_sent and fusion_ack in the page's events()", 5000, async () => {
    const evs = (await hook(page, () => window.twistmocap.events())).slice(eventsBefore);
    const sent = evs.find((e) => e.kind === "command_sent" && Number(e.subject_id) === s && e.action === action);
    const ack = evs.find((e) => e.kind === "fusion_ack" && Number(e.subject_id) === s);
    return sent && ack ? evs : null;
  }).catch((e) => e);
  if (pageEvents instanceof Error) {
    const evs = (await hook(page, () => window.twistmocap.events())).slice(eventsBefore);
    problems.push(`${pageEvents.message}: ${JSON.stringify(evs.map((e) => `${e.kind}:${e.action}`))}`);
  }
  const kinds = serverEvents.slice(serverEventsBefore).map((e) => e.kind);
  if (!kinds.includes("command_sent") || !kinds.includes("fusion_ack"))
    problems.push(`the events channel carried ${JSON.stringify(kinds)} (no command_sent + fusion_ack)`);
  const latencyS = (fresh.receivedMs - clickMs) / 1000;
  report("calibrate", problems.length === 0,
         `${problems.length ? problems.join("; ") + "; " : ""}click → Calibration ${prevSeq < 0n ? "(none)" : prevSeq} → ${fresh.seq} (pose ${fresh.pose}) ` +
         `in ${fmt(latencyS, 2)} s, page shows it with the published pose and segment statuses [${fresh.statuses.join("")}]` +
         (pageBefore ? ` (was ${pageBefore.sequence_number})` : "") +
         `, events ${[...new Set(kinds)].join(",")}`,
         { previous_sequence: prevSeq.toString(), new_sequence: fresh.seq.toString(), click_to_calibration_s: latencyS });
}

async function checkToken(page) {
  const problems = [];
  const statuses = [];
  const ro = await connectClient(wsUrl, { topics: [], onStatus: (st) => statuses.push(st) });
  extraClients.push(ro);
  const wrong = await connectClient(`${wsUrl}?token=not-${token ?? "the-token"}`, { topics: [] });
  extraClients.push(wrong);
  if (ro.serverInfo.metadata?.operator !== "false") problems.push(`no-token connection: operator = ${ro.serverInfo.metadata?.operator}`);
  if (wrong.serverInfo.metadata?.operator !== "false") problems.push(`wrong-token connection: operator = ${wrong.serverInfo.metadata?.operator}`);
  wrong.close();
  const prevSeqs = new Map(opt.subjects.map((s) => [s, latestCalibrationSeq(s)]));
  const eventsBefore = serverEvents.length;
  const channel = ro.client.advertise({ topic: "/twistmocap/command", encoding: "json", schemaName: "twistmocap.dashboard.Command" });
  const refusal = await until("a status level 2 'read-only:' for the advertise", 3000,
                              () => statuses.find((st) => st.level === 2 && String(st.message).startsWith("read-only:"))).catch((e) => e);
  if (refusal instanceof Error) problems.push(`${refusal.message} (statuses: ${JSON.stringify(statuses)})`);
  const command = { subject_id: opt.subject, action: `calibrate_${opt.procedure}`, hold_s: 0.5 };
  ro.client.sendMessage(channel, new TextEncoder().encode(JSON.stringify(command)));
  await sleep(opt.tokenWait * 1000);
  for (const [s, prev] of prevSeqs) {
    const after = latestCalibrationSeq(s);
    if (after > prev) problems.push(`subject ${s} got a new Calibration ${prev} → ${after} after the refused command`);
  }
  const sent = serverEvents.slice(eventsBefore).filter((e) => e.kind === "command_sent");
  if (sent.length) problems.push(`the server reported command_sent: ${JSON.stringify(sent)}`);
  ro.close();

  // The read-only page: the banner, and the controls disabled.
  const roPage = await newPage("read-only");
  let disabled = [];
  try {
    await roPage.goto(readOnlyUrl, { waitUntil: "load", timeout: 20000 });
    await roPage.waitForFunction(() => window.twistmocap?.connected === true, null, { timeout: 15000 });
    const op = await hook(roPage, () => window.twistmocap.operator);
    if (op !== false) problems.push(`read-only page: operator = ${op}`);
    await roPage.getByTestId("readonly-banner").waitFor({ state: "visible", timeout: 5000 })
      .catch(() => problems.push("read-only page: no visible readonly-banner"));
    for (const id of ["calibrate-button", "rezero-button", "reset-calibration-button", "record-start"]) {
      const l = roPage.getByTestId(id);
      if ((await l.count()) === 0) continue;
      if (await l.first().isDisabled()) disabled.push(id);
      else problems.push(`read-only page: ${id} enabled`);
    }
    if (!disabled.includes("calibrate-button")) problems.push("read-only page: no disabled calibrate-button");
    await roPage.screenshot({ path: path.join(artifacts, "readonly.png"), fullPage: true }).catch(() => {});
  } finally {
    await roPage.close().catch(() => {});
  }
  report("token", problems.length === 0,
         problems.length ? problems.slice(0, 5).join("; ")
           : `without a token: operator "false", advertise refused ("${refusal.message}"), no Calibration and no command_sent in ${opt.tokenWait} s; ` +
             `wrong token read-only too; read-only page has the banner and ${disabled.join(", ")} disabled`);
}

/// utime + stime (s) and RSS (MiB) of a process, from /proc (null if it is gone).
function processUsage(pid) {
  try {
    const stat = readFileSync(`/proc/${pid}/stat`, "utf8");
    const f = stat.slice(stat.lastIndexOf(")") + 2).split(" ");
    const ticks = 100;  // USER_HZ on Linux
    const status = readFileSync(`/proc/${pid}/status`, "utf8");
    const rss = Number(/VmRSS:\s+(\d+)/.exec(status)?.[1] ?? NaN) / 1024;
    return { cpu_s: (Number(f[11]) + Number(f[12])) / ticks, rss_mib: rss };
  } catch {
    return null;
  }
}

async function checkPerf(page) {
  const s = opt.subject;
  await hook(page, () => window.twistmocap.resetPerf());
  const before = await hook(page, (id) => window.twistmocap.plotted(id), s);
  const lastSeqBefore = [...(frames.get(s)?.keys() ?? [])].pop();
  const usage0 = opt.serverPid ? processUsage(opt.serverPid) : null;
  const t0 = wallMs();
  await sleep(opt.perfSeconds * 1000);
  const p = await hook(page, () => window.twistmocap.perf());
  const after = await hook(page, (id) => window.twistmocap.plotted(id), s);
  const seconds = (wallMs() - t0) / 1000;
  const usage1 = opt.serverPid ? processUsage(opt.serverPid) : null;
  const server = usage0 && usage1 ? { cpu_pct: (100 * (usage1.cpu_s - usage0.cpu_s)) / seconds, rss_mib: usage1.rss_mib } : null;
  const lastSeqAfter = [...(frames.get(s)?.keys() ?? [])].pop();
  const busy = await longTasks(page, t0, wallMs());
  const busyMax = busy.reduce((a, [, d]) => Math.max(a, d), 0);
  const publishedHz = lastSeqBefore && lastSeqAfter ? (Number(lastSeqAfter) - Number(lastSeqBefore)) / seconds : null;
  const lat = p?.latency_ms ?? {};
  const problems = [];
  if (!p || !(p.frames > 0)) problems.push(`no frames rendered in ${opt.perfSeconds} s: ${JSON.stringify(p)}`);
  if (!(lat.n > 0)) problems.push("no skeleton reached the pixels (latency n = 0)");
  if (opt.minFps !== null && !(p?.fps_p50 >= opt.minFps)) problems.push(`fps p50 ${fmt(p?.fps_p50)} < --min-fps ${opt.minFps}`);
  if (before && after && String(before.frame_sequence) === String(after.frame_sequence))
    problems.push(`the plot stayed at frame ${after.frame_sequence}`);
  // Frames the server published for this subject in the window (observer): the page's
  // update rate is compared with it only in the report.
  report("perf", problems.length === 0,
         `${problems.length ? problems.join("; ") + "; " : ""}${opt.perfSeconds} s: ${p?.frames} frames, fps p50 ${fmt(p?.fps_p50)} ` +
         `min(1 s) ${fmt(p?.fps_min_1s)}, render p50 ${fmt(p?.render_ms_p50, 2)} ms, sample → pixels p50 ${fmt(lat.p50)} ms ` +
         `p99 ${fmt(lat.p99)} ms (n ${lat.n}); subject ${s} published at ${fmt(publishedHz)} Hz; ` +
         `${busy.length} long tasks (max ${fmt(busyMax)} ms)` +
         (lat.p50 > 1000 ? `; the page is ${fmt(lat.p50 / 1000)} s behind the stream (frames queue up before it)` : "") +
         (server ? `; server CPU ${fmt(server.cpu_pct)} % RSS ${fmt(server.rss_mib)} MiB` : ""),
         { frames: p?.frames, fps_p50: p?.fps_p50, fps_min_1s: p?.fps_min_1s, render_ms_p50: p?.render_ms_p50,
           latency_ms_p50: lat.p50, latency_ms_p99: lat.p99, latency_n: lat.n, published_hz: publishedHz,
           server_cpu_pct: server?.cpu_pct ?? null, server_rss_mib: server?.rss_mib ?? null,
           long_tasks: busy.length, long_task_max_ms: busyMax });
}

async function checkScreenshot(page) {
  const full = path.join(artifacts, "dashboard.png");
  const avatarFile = path.join(artifacts, "avatar.png");
  await page.screenshot({ path: full, fullPage: true });
  let avatar = null;
  for (const sel of [`[data-testid="avatar-${opt.subject}"]`, '[data-testid="avatar"]', '[data-testid^="avatar"]',
                     `[data-testid="subject-card-${opt.subject}"] canvas`, "canvas"]) {
    const l = page.locator(sel).first();
    if ((await l.count()) > 0 && (await l.isVisible())) {
      avatar = sel;
      await l.screenshot({ path: avatarFile });
      break;
    }
  }
  report("screenshot", avatar !== null,
         avatar ? `${full}, ${avatarFile} (${avatar})` : `${full}; no visible avatar canvas for ${avatarFile}`,
         { files: avatar ? [full, avatarFile] : [full] });
}

async function closeAll() {
  for (const c of extraClients) c.close();
  observer?.close();
  if (context) {
    const closed = context.close().then(() => true, () => false);
    const inTime = await Promise.race([closed, sleep(10000).then(() => false)]);
    if (!inTime) killOwnChildren();
  }
}
/// The browser, if close() hung: this process's own children, by pid.
function killOwnChildren() {
  for (const pid of readdirSync("/proc").filter((d) => /^\d+$/.test(d))) {
    try {
      const stat = readFileSync(`/proc/${pid}/stat`, "utf8");
      const ppid = Number(stat.slice(stat.lastIndexOf(")") + 2).split(" ")[1]);
      if (ppid === process.pid) process.kill(Number(pid), "SIGKILL");
    } catch { /* gone already */ }
  }
}

let finished = false;
async function finish(code) {
  if (finished) return;
  finished = true;
  const late = requests.filter((r) => foreign(r.url));
  if (late.length && results.load?.ok) report("network", false, `requests to other hosts: ${late.map((r) => r.url).join(" ")}`);
  await closeAll().catch(() => {});
  const passed = Object.entries(results).filter(([, r]) => r.ok).map(([k]) => k);
  const failed = Object.entries(results).filter(([, r]) => !r.ok).map(([k]) => k);
  const summary = { url: `${origin}/`, checks: opt.checks, passed, failed, results,
                    requests: requests.length, page_errors: pageErrors, observer_errors: observerErrors, artifacts };
  writeFileSync(path.join(artifacts, "summary.json"), JSON.stringify(summary, null, 2));
  console.log(`summary: ${JSON.stringify(summary)}`);
  console.log(`${passed.length} passed, ${failed.length} failed`);
  process.exit(code === 0 && failed.length === 0 && passed.length === opt.checks.length ? 0 : 1);
}

const watchdog = setTimeout(() => {
  report("timeout", false, `the run took longer than ${opt.timeout} s`);
  finish(1);
}, opt.timeout * 1000);
watchdog.unref?.();
for (const sig of ["SIGINT", "SIGTERM"]) process.on(sig, () => { report("signal", false, sig); finish(1); });

async function main() {
  observer = await connectClient(wsUrl, {
    topics: ["/twistmocap/skeleton", "/twistmocap/calibration", "/twistmocap/dashboard/events",
             "/twistmocap/dashboard/model", "/twistmocap/dashboard/sensors"],
    onMessage: onObserved,
  });
  if (observer.missing.length) console.log(`note: the server does not advertise ${observer.missing.join(", ")}`);
  const profile = path.join(artifacts, "chromium-profile");
  rmSync(profile, { recursive: true, force: true });
  context = await chromium.launchPersistentContext(profile, {
    executablePath: "/usr/bin/chromium", headless: true, args: CHROMIUM_ARGS, timeout: 30000,
    viewport: { width: 1600, height: 1000 },
  });
  for (const p of context.pages()) await p.close();
  const page = await newPage("operator");
  const run = async (name, fn) => {
    if (!opt.checks.includes(name)) return;
    try {
      await fn(page);
    } catch (e) {
      report(name, false, `${e.message.split("\n")[0]}`);
      await page.screenshot({ path: path.join(artifacts, `failed-${name}.png`), fullPage: true }).catch(() => {});
    }
  };
  // load always runs: every other check needs the page; it is reported only when selected.
  try {
    await checkLoad(page);
  } catch (e) {
    report("load", false, e.message.split("\n")[0]);
    await page.screenshot({ path: path.join(artifacts, "failed-load.png"), fullPage: true }).catch(() => {});
    return;
  }
  if (!opt.checks.includes("load") && results.load.ok) delete results.load;
  // Live, the test waits for a calibrated subject before it starts (the fusion's auto-calibration),
  // so plot and avatar see a moving skeleton before the page's own calibration.
  await run("plot", checkPlot);
  await run("avatar", checkAvatar);
  await run("calibrate", checkCalibrate);
  await run("token", checkToken);
  await run("perf", checkPerf);
  await run("screenshot", checkScreenshot);
  // Last: on live data the stopped sensor would spoil a calibration that follows.
  await run("stale", checkStale);
}

main().then(() => finish(0), (e) => {
  report("driver", false, e.stack ?? String(e));
  finish(1);
});
