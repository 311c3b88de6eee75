// Joint-angle curves: every skeleton frame of every subject is pushed into that subject's ring
// buffer (all 14 joints × 3 ISB components), the charts (uPlot) show the focused subject's
// selected joints and planes over a scrolling 10 s window, redrawn at most once per animation
// frame. Left is blue, right red (the gait-lab convention); midline joints grey.
import uPlot from "uplot";
import { h } from "./dom.js";
import { JOINTS, baseOf, sideOf, titleCase } from "./store.js";

export const SIDE_COLOR = { left: "#1f6fd1", right: "#d3322f", none: "#4b5563" };
export const WINDOW_S = 10;
const CAP = 2048; // frames per subject (51 s at 40 Hz): covers the window at up to 200 Hz
const NJ = 14, NC = 3;
const PLANES = ["sagittal", "frontal", "transverse"];
const DEFAULT_ANGLE = [["flexion", "sagittal"], ["adduction", "frontal"], ["internal_rotation", "transverse"]];
const BASES = ["hip", "knee", "ankle", "waist", "neck", "shoulder", "elbow", "wrist"];

class Ring {
  constructor() {
    this.t = new Float64Array(CAP); // seconds (frame_stamp_ns / 1e9, relative to the page's epoch)
    this.v = new Float64Array(CAP * NJ * NC); // deg, NaN when not valid
    this.head = 0; // next write
    this.n = 0;
    this.seq = "";
  }
}

export function createPlots(container, pickerEl, { getModel, onChange }) {
  const rings = new Map(); // subject id → Ring
  let epochNs = null; // first frame stamp seen: keeps the seconds small enough for doubles
  const sel = { bases: new Set(["hip", "knee", "ankle"]), planes: new Set(["sagittal"]) };
  let charts = []; // {base, plane, comp, joints:[index], u, data, el}
  let focus = null;
  let dirty = true;

  function push(sk) {
    const id = sk.subject_id;
    let r = rings.get(id);
    if (!r) rings.set(id, (r = new Ring()));
    const ns = BigInt(sk.frame_stamp_ns);
    if (epochNs == null) epochNs = ns;
    const i = r.head;
    r.t[i] = Number(ns - epochNs) / 1e9;
    const base = i * NJ * NC;
    const js = sk.joints;
    for (let j = 0; j < NJ; j++) {
      const jt = js[j];
      const ok = jt.isb_valid;
      r.v[base + j * 3] = ok ? jt.isb_first_deg : NaN;
      r.v[base + j * 3 + 1] = ok ? jt.isb_second_deg : NaN;
      r.v[base + j * 3 + 2] = ok ? jt.isb_third_deg : NaN;
    }
    r.head = (i + 1) % CAP;
    if (r.n < CAP) r.n++;
    r.seq = String(sk.frame_sequence);
    if (id === focus) dirty = true;
  }

  function angleInfo(model, j, plane) {
    const joint = model?.joints?.find((x) => x.index === j);
    const a = joint?.angles?.find((x) => x.plane === plane);
    const d = DEFAULT_ANGLE.findIndex((x) => x[1] === plane);
    return { comp: a?.component ?? d, name: a?.name ?? DEFAULT_ANGLE[d][0], label: joint?.label };
  }

  function buildPicker() {
    pickerEl.replaceChildren(
      h("div.picker-row", null,
        h("span.picker-title", { text: "Joints" }),
        BASES.map((b) => {
          const paired = b !== "waist" && b !== "neck";
          return h("label.chip", null,
            h("input", { type: "checkbox", value: b, checked: sel.bases.has(b), testid: `pick-${b}`,
              onchange: (e) => { e.target.checked ? sel.bases.add(b) : sel.bases.delete(b); rebuild(); } }),
            paired ? [h("i.dot.left"), h("i.dot.right")] : h("i.dot.none"),
            titleCase(b));
        })),
      h("div.picker-row", null,
        h("span.picker-title", { text: "Planes" }),
        PLANES.map((p) =>
          h("label.chip", null,
            h("input", { type: "checkbox", value: p, checked: sel.planes.has(p), testid: `pick-plane-${p}`,
              onchange: (e) => { e.target.checked ? sel.planes.add(p) : sel.planes.delete(p); rebuild(); } }),
            titleCase(p))),
        h("span.legend-inline", null, h("i.dot.left"), "left ", h("i.dot.right"), "right ", h("i.dot.none"), "midline")));
  }

  function rebuild() {
    for (const c of charts) c.u.destroy();
    charts = [];
    container.replaceChildren();
    const model = getModel(focus);
    for (const base of BASES) {
      if (!sel.bases.has(base)) continue;
      const jointIdx = JOINTS.map((n, i) => [n, i]).filter(([n]) => baseOf(n) === base);
      const row = h("div.plot-row", { testid: `plot-${base}`, "data-joints": jointIdx.map(([n]) => n).join(" ") });
      container.append(row);
      for (const plane of PLANES) {
        if (!sel.planes.has(plane)) continue;
        const info = angleInfo(model, jointIdx[0][1], plane);
        const el = h("div.plot", { testid: `plot-${base}-${plane}` });
        row.append(el);
        const series = [{ label: "t (s)", value: (u, v) => (v == null ? "—" : v.toFixed(2)) }];
        for (const [n] of jointIdx) {
          const side = sideOf(n);
          series.push({
            label: side === "none" ? titleCase(n) : titleCase(side),
            stroke: SIDE_COLOR[side], width: 1.6, spanGaps: false, points: { show: false },
            value: (u, v) => (v == null ? "—" : `${v.toFixed(1)}°`),
          });
        }
        const title = `${titleCase(base)} ${info.name.replace(/_/g, " ")} (${plane})`;
        const width = Math.max(200, Math.floor(container.clientWidth / Math.max(1, sel.planes.size)) - 12);
        const u = new uPlot({
          width, height: 150, title,
          series,
          scales: {
            x: { time: false, range: () => [-WINDOW_S, 0] },
            y: { range: (u, min, max) => (min == null || !Number.isFinite(min) ? [-10, 60] : [Math.floor((min - 2) / 10) * 10, Math.ceil((max + 2) / 10) * 10]) },
          },
          axes: [{ size: 28, values: (u, vs) => vs.map((v) => `${v} s`) }, { size: 40, values: (u, vs) => vs.map((v) => `${v}°`) }],
          legend: { live: true },
          cursor: { drag: { x: false, y: false } },
        }, emptyData(series.length), el);
        charts.push({ base, plane, comp: info.comp, joints: jointIdx.map(([, i]) => i), u, data: emptyData(series.length) });
      }
    }
    dirty = true;
    onChange?.();
  }

  function emptyData(n) {
    return Array.from({ length: n }, () => []);
  }

  /** At most once per animation frame: copy the focused ring's last 10 s into the charts. */
  function redraw() {
    if (!dirty) return false;
    dirty = false;
    const r = rings.get(focus);
    for (const c of charts) {
      const d = c.data;
      let n = 0;
      if (r && r.n > 0) {
        const newest = (r.head - 1 + CAP) % CAP;
        const t1 = r.t[newest];
        // walk back to the first frame inside the window
        let k = 0;
        while (k < r.n && t1 - r.t[(newest - k + CAP) % CAP] <= WINDOW_S) k++;
        n = k;
        for (const a of d) a.length = n;
        for (let m = 0; m < n; m++) {
          const i = (newest - (n - 1 - m) + CAP) % CAP;
          d[0][m] = r.t[i] - t1;
          const b = i * NJ * NC;
          for (let s = 0; s < c.joints.length; s++) {
            const v = r.v[b + c.joints[s] * 3 + c.comp];
            d[s + 1][m] = Number.isNaN(v) ? null : v;
          }
        }
      } else for (const a of d) a.length = 0;
      c.u.setData(d);
    }
    return true;
  }

  function resize() {
    for (const c of charts) {
      const w = Math.max(200, Math.floor(container.clientWidth / Math.max(1, sel.planes.size)) - 12);
      if (c.u.width !== w) c.u.setSize({ width: w, height: 150 });
    }
  }

  buildPicker();
  return {
    push,
    redraw,
    resize,
    setFocus(id) {
      if (focus === id) return;
      focus = id;
      rebuild();
    },
    modelChanged() {
      rebuild();
    },
    select(bases, planes) {
      if (bases) sel.bases = new Set(bases);
      if (planes) sel.planes = new Set(planes);
      buildPicker();
      rebuild();
    },
    /** Hook: the newest point pushed for subject `id`, per selected joint:component. */
    plotted(id) {
      const r = rings.get(id);
      if (!r || r.n === 0) return null;
      const model = getModel(id);
      const newest = (r.head - 1 + CAP) % CAP;
      const values = {};
      for (let j = 0; j < NJ; j++) {
        if (!sel.bases.has(baseOf(JOINTS[j]))) continue;
        for (const plane of sel.planes) {
          const comp = angleInfo(model, j, plane).comp;
          const v = r.v[newest * NJ * NC + j * 3 + comp];
          values[`${JOINTS[j]}:${comp}`] = Number.isNaN(v) ? null : v;
        }
      }
      return { frame_sequence: r.seq, values };
    },
  };
}
