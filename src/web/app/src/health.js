// Sensor health: one row per subject and sensor. The state (alive / stale / missing) follows
// the newest skeleton's segment flags (40 Hz, checked every animation frame) and falls back on
// the Status topic; rate and latency come from the dashboard's sensors channel, counts and
// filter flags from Status.
import { h, setText, setAttr, fmt, wallMs } from "./dom.js";
import { store, SEGMENTS, FLAG, titleCase } from "./store.js";

const BADGES = [
  ["mag_rejected", "Mag. disturbance", "warn"],
  ["still", "Rest", "info"],
  ["bias_converged", "Bias learned", "ok"],
  ["acc_rejected", "Acc. rejected", "warn"],
  ["input_rejected", "Input rejected", "warn"],
  ["mag_used", "Mag. used", "muted"],
];

export function createHealth(root) {
  const tbody = h("tbody");
  const filter = h("select.small", { testid: "health-filter", onchange: () => { store.dirty.sensors = true; } },
    h("option", { value: "all", text: "All subjects" }), h("option", { value: "focus", text: "Selected subject" }));
  root.replaceChildren(
    h("div.panel-tools", null, filter,
      h("span.legend-inline", null, h("i.state-dot.alive"), "alive ", h("i.state-dot.stale"), "stale ", h("i.state-dot.missing"), "missing")),
    h("div.table-wrap", null,
      h("table.data", { testid: "health-table" },
        h("thead", null, h("tr", null, ["Subj.", "Sensor", "Segment", "State", "Rate Hz", "Latency ms (p50/max)", "Received", "Rejected", "Deadline missed", "Filter", "Battery"].map((t) => h("th", { text: t })))),
        tbody)));
  const rows = new Map(); // "sub-sensor" → row
  const staleAt = new Map();
  const states = new Map();
  let lastNumbers = -1e9, pendingNumbers = true;

  function rowFor(sid, sensorId, segIndex) {
    const key = `${sid}-${sensorId}`;
    let r = rows.get(key);
    if (r) return r;
    r = { sid, sensorId, segIndex, el: h("tr", { testid: `sensor-${sid}-${sensorId}`, "data-state": "missing" }), cells: [] };
    for (let i = 0; i < 11; i++) r.cells.push(r.el.appendChild(h("td")));
    r.cells[0].textContent = `S${sid}`;
    r.cells[1].textContent = String(sensorId);
    r.cells[3].append(h("i.state-dot"), h("span"));
    rows.set(key, r);
    // insert in (subject, sensor) order
    const after = [...rows.values()].filter((o) => o !== r && (o.sid < sid || (o.sid === sid && o.sensorId < sensorId)));
    const prev = after.sort((a, b) => a.sid - b.sid || a.sensorId - b.sensorId).pop();
    if (prev) prev.el.after(r.el);
    else tbody.prepend(r.el);
    return r;
  }

  /** The sensors this subject has, with their segment index (model, then Status, then sensors channel). */
  function discover(sub) {
    const found = new Map();
    sub.model?.segments?.forEach((s) => s.sensor_id && found.set(s.sensor_id, s.index ?? SEGMENTS.indexOf(s.name)));
    sub.status?.sensors?.forEach((s, i) => s.sensor_id && s.present && !found.has(s.sensor_id) && found.set(s.sensor_id, i));
    sub.sensors?.sensors?.forEach((s) => s.sensor_id && !found.has(s.sensor_id) && found.set(s.sensor_id, SEGMENTS.indexOf(s.segment)));
    for (const [sensorId, segIndex] of found) {
      const r = rowFor(sub.id, sensorId, segIndex);
      if (r.segIndex !== segIndex) r.segIndex = segIndex;
    }
  }

  function stateOf(sub, r, now) {
    const i = r.segIndex;
    const sk = sub.skeleton;
    if (sk && i >= 0 && now - sub.skeletonMs < 1000) {
      const seg = sk.segments[i];
      if (seg.valid && !seg.stale) return "alive";
      if (seg.valid && seg.stale) return "stale";
    }
    const hs = sub.status?.sensors?.find((s) => s.sensor_id === r.sensorId);
    if (!hs || !hs.present || hs.received === 0n) return "missing";
    if (now - sub.statusMs > 3000) return "stale";
    if (!hs.alive) return "missing";
    if (hs.stale) return "stale";
    return "alive";
  }

  return {
    /** Every animation frame: the states (cheap); the numbers only when new health data came. */
    update(now) {
      if (store.dirty.model || store.dirty.status || store.dirty.sensors || store.dirty.subjects) {
        for (const sub of store.subjects.values()) discover(sub);
      }
      const onlyFocus = filter.value === "focus";
      // the numbers at most twice a second: a 150-row table relaid out at 25 Hz costs frames
      const numbers = (store.dirty.status || store.dirty.sensors || store.dirty.model || pendingNumbers) && now - lastNumbers >= 500;
      if (store.dirty.status || store.dirty.sensors || store.dirty.model || store.dirty.subjects) pendingNumbers = true;
      if (numbers) { lastNumbers = now; pendingNumbers = false; }
      for (const r of rows.values()) {
        const sub = store.subjects.get(r.sid);
        const st = stateOf(sub, r, now);
        const key = `${r.sid}-${r.sensorId}`;
        if (states.get(key) !== st) {
          states.set(key, st);
          r.el.dataset.state = st;
          r.cells[3].lastChild.textContent = st;
          if (st === "stale") staleAt.set(key, wallMs());
          else if (st === "alive") staleAt.delete(key);
        }
        if (!numbers) continue;
        const hide = onlyFocus && r.sid !== store.focus;
        if (r.el.hidden !== hide) r.el.hidden = hide;
        const seg = SEGMENTS[r.segIndex];
        setText(r.cells[2], seg ? titleCase(seg) : "—");
        const js = sub.sensors?.sensors?.find((s) => s.sensor_id === r.sensorId);
        const hs = sub.status?.sensors?.find((s) => s.sensor_id === r.sensorId);
        setText(r.cells[4], fmt(js?.rate_hz, 1));
        setText(r.cells[5], js ? `${fmt(js.latency_ms_p50, 1)} / ${fmt(js.latency_ms_max, 1)}` : "—");
        setText(r.cells[6], hs ? String(hs.received) : js ? String(js.received) : "—");
        const rej = hs ? hs.rejected_nan + hs.rejected_non_unit + hs.rejected_sequence + hs.rejected_future_stamp : null;
        setText(r.cells[7], rej == null ? "—" : String(rej));
        const bad = rej != null && rej > 0n;
        if (r.cells[7].classList.contains("bad") !== bad) r.cells[7].classList.toggle("bad", bad);
        if (hs) setAttr(r.cells[7], "title", `NaN ${hs.rejected_nan} · non-unit ${hs.rejected_non_unit} · sequence ${hs.rejected_sequence} · future stamp ${hs.rejected_future_stamp}`);
        setText(r.cells[8], hs ? String(hs.deadline_missed) : "—");
        const flags = js?.filter_flags ?? hs?.filter_flags;
        const fkey = flags == null ? "" : String(flags);
        if (r.flags !== fkey) {
          r.flags = fkey;
          r.cells[9].replaceChildren(...(flags == null ? ["—"] :
            BADGES.filter(([f]) => flags & FLAG[f]).map(([f, label, cls]) => h(`span.badge.${cls}`, { "data-flag": f, text: label }))));
          if (flags != null && !(flags & FLAG.initialized)) r.cells[9].prepend(h("span.badge.warn", { text: "Not initialised" }));
        }
        setText(r.cells[10], js?.battery_pct == null ? "—" : `${Math.round(js.battery_pct)} %`);
      }
    },
    state(sid, sensorId) {
      const st = states.get(`${sid}-${sensorId}`);
      return st ?? (store.subjects.has(sid) ? "missing" : null);
    },
    staleAt(sid, sensorId) {
      return staleAt.get(`${sid}-${sensorId}`) ?? null;
    },
  };
}
