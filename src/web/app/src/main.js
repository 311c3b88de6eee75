// The page: store the server's messages as they come, draw once per animation frame.
import { connect } from "./connection.js";
import { store, subject } from "./store.js";
import { h, wallMs, nsToMs } from "./dom.js";
import { createAvatar, VALIDITY, VALIDITY_COLOR } from "./avatar.js";
import { createPlots } from "./plots.js";
import { createHeader } from "./header.js";
import { createHealth } from "./health.js";
import { createCalibration } from "./calibration.js";
import { createSession } from "./session.js";
import { createRom } from "./rom.js";
import { createGait } from "./gait.js";
import { createEvents } from "./events.js";
import { createPerf } from "./perf.js";
import { installHooks } from "./hooks.js";
import { makeSkeletonReader, copySkeleton, differences } from "./fastskel.js";

const $ = (id) => document.getElementById(id);
// ?off=avatar,plots,health,panels: switch parts off to see what a frame costs (diagnostics)
const OFF = new Set((new URLSearchParams(location.search).get("off") ?? "").split(","));
const perf = createPerf();
let needRender = true;
const undrawn = new Set(); // subjects whose newest skeleton is not drawn yet

function onMessage(kind, msg) {
  const d = store.dirty;
  switch (kind) {
    case "skeleton": {
      // msg is the message's bytes (a DataView): read in place, decoded fully only on demand
      const sub = subject(skel.reader ? skel.reader.subjectId(msg) : skel.full(msg).subject_id);
      sub.skeleton = readSkeleton(msg, sub.skeleton);
      sub.skeletonRaw = msg;
      sub.skeletonMs = wallMs();
      plots.push(sub.skeleton);
      undrawn.add(sub);
      health.onSkeleton(sub, sub.skeletonMs);
      d.skeleton = true;
      break;
    }
    case "status": {
      const sub = subject(msg.subject_id);
      sub.status = msg;
      sub.statusMs = wallMs();
      d.status = true;
      break;
    }
    case "calibration":
      subject(msg.subject_id).calibration = msg;
      d.calibration = true;
      break;
    case "model":
      for (const m of msg.subjects ?? []) {
        // the panels index segments and joints by their ids: order them so
        m.segments?.sort((a, b) => (a.index ?? 0) - (b.index ?? 0));
        m.joints?.sort((a, b) => (a.index ?? 0) - (b.index ?? 0));
        subject(m.subject_id).model = m;
      }
      d.model = true;
      needRender = true;
      plots.modelChanged();
      break;
    case "sensors":
      for (const m of msg.subjects ?? []) subject(m.subject_id).sensors = m;
      d.sensors = true;
      break;
    case "rom":
      for (const m of msg.subjects ?? []) subject(m.subject_id).rom = m;
      d.rom = true;
      break;
    case "gait":
      for (const m of msg.subjects ?? []) subject(m.subject_id).gait = m;
      store.gaitNormative = msg.normative ?? null;
      d.gait = true;
      break;
    case "session":
      store.session = msg;
      d.session = true;
      break;
    case "events":
      store.events.push(msg);
      if (store.events.length > 1000) store.events.splice(0, store.events.length - 1000);
      d.events = true;
      if (msg.kind === "command_refused" || msg.kind === "error") header.toast(`${msg.kind.replace("_", " ")}: ${msg.message ?? ""}`, 2);
      break;
  }
}

// The skeleton channel: fast in-place reader (checked once against the generic decoder).
const skel = { reader: null, full: null, checked: false };
function onChannel(kind, defs, full) {
  if (kind !== "skeleton") return;
  skel.full = full;
  skel.checked = false;
  try {
    skel.reader = makeSkeletonReader(defs);
  } catch (e) {
    console.warn(`skeleton: generic decoding (${e.message})`);
    skel.reader = null;
  }
}
function readSkeleton(view, into) {
  if (!skel.reader) return copySkeleton(skel.full(view), into ?? emptySkeleton());
  const sk = skel.reader.readInto(view, into ?? skel.reader.create());
  if (!skel.checked) {
    skel.checked = true;
    const diff = differences(skel.full(view), sk);
    if (diff.length) {
      console.warn(`skeleton: the fast reader disagrees with the schema's decoder (${diff.slice(0, 3).join("; ")}): generic decoding`);
      skel.reader = null;
      return copySkeleton(skel.full(view), sk);
    }
  }
  return sk;
}
function emptySkeleton() {
  return {
    segments: Array.from({ length: 15 }, () => ({ world_p_segment: {}, world_r_segment: {} })),
    joints: Array.from({ length: 14 }, () => ({})),
  };
}

// ---- build the page -------------------------------------------------------------------------
const header = createHeader($("header"), { onFocus: focus, sensorCounts: (id) => health.counts(id) });
const link = connect({
  onMessage,
  onChannel,
  rawChannel: (kind) => kind === "skeleton",
  onState(s) {
    Object.assign(store.conn, s);
    store.dirty.conn = true;
  },
  onStatus(s) {
    store.statusLines.push(s);
    if (store.statusLines.length > 100) store.statusLines.shift();
    if (s.level >= 1) header.toast(s.message, s.level);
  },
});
const publish = (kind, obj) => {
  const ok = link.publish(kind, obj);
  if (!ok) header.toast("Read-only: this needs the operator link (#token=…).", 1);
  return ok;
};

let avatar = null;
try {
  avatar = createAvatar($("avatar"), { onNeedRender: () => (needRender = true), onFrameDrawn: (ms) => onFrameDrawn(ms) });
} catch (e) {
  $("avatar").append(h("div.error-line", { text: `3D view unavailable (WebGL): ${e.message}` }));
}
$("avatar-legend").replaceChildren(...VALIDITY.map((v) =>
  h("span.legend-item", null, h("i.swatch", { style: `background:${VALIDITY_COLOR[v]}` }), v)));
$("view-mode").addEventListener("change", (e) => { avatar?.setMode(e.target.value); needRender = true; });
$("view-reset").addEventListener("click", () => avatar?.resetView());

const plots = createPlots($("plots"), $("picker"), { getModel: (id) => store.subjects.get(id)?.model ?? null });
const health = createHealth($("health"));
const calibration = createCalibration($("calibration"), { publish });
const session = createSession($("session"), { publish });
const rom = createRom($("rom"), { publish });
const gait = createGait($("gait"), { publish });
const events = createEvents($("events"));

function focus(id) {
  if (!store.subjects.has(id)) return;
  store.focus = id;
  store.dirty.subjects = true;
}

installHooks({ avatar, plots, health, calibration, perf, focus, fullSkeleton: (sub) => (sub?.skeletonRaw && skel.full ? skel.full(sub.skeletonRaw) : null) });
if (OFF.has("debug")) window.__twistmocapAvatar = avatar;

const ro = new ResizeObserver(() => {
  avatar?.resize();
  // draw now: a resized canvas is blank until drawn again (and a screenshot may come first)
  if (avatar) avatar.render(store.order.map((id) => store.subjects.get(id)));
  plots.resize();
  gait.resize($("gait").clientWidth);
  needRender = true;
});
for (const id of ["avatar", "plots", "gait"]) ro.observe($(id));

// ---- the animation frame ------------------------------------------------------------------------
const inFlight = { ms: new Float64Array(256), n: 0 };
function onFrameDrawn(endMs) {
  perf.avatarFrame();
  for (let i = 0; i < inFlight.n; i++) if (Number.isFinite(inFlight.ms[i])) perf.latency(endMs - inFlight.ms[i]);
  inFlight.n = 0;
}
let lastFocus = null, lastSlow = 0, lastPlot = -1e9, lastAvatar = -1e9, lastFrameT = 0, lastRendered = false;
const AVATAR_MIN_MS = Number(new URLSearchParams(location.search).get("avatar_ms") ?? 0);
const list = [];

function frame(t) {
  requestAnimationFrame(frame);
  perf.tick(t);
  const t0 = performance.now();
  const d = store.dirty;
  const now = wallMs();
  if (store.focus !== lastFocus) {
    lastFocus = store.focus;
    plots.setFocus(store.focus);
    d.subjects = d.rom = d.gait = d.calibration = d.events = true;
  }
  let rendered = false;
  // Behind (the last frame took > 25 ms) with the 3D drawn last frame: skip it this frame
  // (software GL reads the WebGL frame back synchronously at commit, so a frame without it is
  // cheap): the page stays responsive, the 3D runs at half the page's rate.
  const behind = lastRendered && t - lastFrameT > 25;
  lastFrameT = t;
  if (avatar && !OFF.has("avatar") && !behind && t - lastAvatar >= AVATAR_MIN_MS &&
      (d.skeleton || d.model || d.subjects || needRender)) {
    list.length = 0;
    for (const id of store.order) list.push(store.subjects.get(id));
    avatar.update(list);
    // the skeletons this frame draws for the first time: their latency when the frame is drawn
    inFlight.n = 0;
    for (const sub of undrawn) if (inFlight.n < inFlight.ms.length) inFlight.ms[inFlight.n++] = nsToMs(sub.skeleton.first_sample_publish_stamp_ns);
    undrawn.clear();
    if (avatar.render(list)) {
      rendered = true;
      needRender = false;
      lastAvatar = t;
    }
  }
  if (!avatar && undrawn.size) undrawn.clear();
  // the curves at most every 33 ms (≥ 25 Hz asked; more only costs the compositor)
  if (!OFF.has("plots") && t - lastPlot >= 30 && plots.redraw()) lastPlot = t;
  if (!OFF.has("health")) health.update(now);
  if (d.calibration || d.events || d.subjects || d.conn || now - lastSlow > 100) calibration.update();
  if (d.rom || d.subjects || d.conn) rom.update();
  if (d.gait || d.subjects || d.conn) gait.update();
  if (d.events) events.update();
  if (d.conn || d.subjects || d.session || now - lastSlow > 250) {
    header.update(now);
    session.update(now);
    lastSlow = now;
  }
  lastRendered = rendered;
  if (!rendered) {
    // keep what the 3D view has not drawn yet for the next frame
    const keep = d.skeleton || d.model || d.subjects;
    for (const k in d) d[k] = false;
    if (keep && avatar && !OFF.has("avatar")) needRender = true;
  } else for (const k in d) d[k] = false;
  perf.work(performance.now() - t0, rendered);
}
requestAnimationFrame(frame);
