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
      const sub = subject(msg.subject_id);
      sub.skeleton = msg;
      sub.skeletonMs = wallMs();
      plots.push(msg);
      undrawn.add(sub);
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
      for (const m of msg.subjects ?? []) subject(m.subject_id).model = m;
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

// ---- build the page -------------------------------------------------------------------------
const header = createHeader($("header"), { onFocus: focus });
const link = connect({
  onMessage,
  onState(s) {
    Object.assign(store.conn, s);
    store.dirty.conn = true;
  },
  onStatus(s) {
    store.statusLines.push(s);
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
  avatar = createAvatar($("avatar"), { onNeedRender: () => (needRender = true) });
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

installHooks({ avatar, plots, health, calibration, perf, focus });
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
let lastFocus = null, lastSlow = 0, lastPlot = -1e9, lastAvatar = -1e9;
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
  if (avatar && !OFF.has("avatar") && t - lastAvatar >= AVATAR_MIN_MS && (d.skeleton || d.model || d.subjects || needRender)) {
    list.length = 0;
    for (const id of store.order) list.push(store.subjects.get(id));
    avatar.update(list);
    avatar.render(list);
    rendered = true;
    needRender = false;
    lastAvatar = t;
  }
  if (undrawn.size) {
    const end = wallMs();
    for (const sub of undrawn) {
      const ms = end - nsToMs(sub.skeleton.first_sample_publish_stamp_ns);
      if (Number.isFinite(ms)) perf.latency(ms);
    }
    undrawn.clear();
  }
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
  for (const k in d) d[k] = false;
  perf.work(performance.now() - t0, rendered);
}
requestAnimationFrame(frame);
