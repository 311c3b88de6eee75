// Gait view: per side knee and hip flexion, mean ± SD over the normalised gait cycle (0–100 %,
// heel strike to heel strike), cycles, stride time, cadence. No normative band: we know of no
// source of normative curves whose licence allows shipping them.
import uPlot from "uplot";
import { h, fmt } from "./dom.js";
import { store, focused } from "./store.js";
import { SIDE_COLOR } from "./plots.js";

const BAND = { left: "rgba(31,111,209,0.16)", right: "rgba(211,50,47,0.16)" };
const PCT = Array.from({ length: 101 }, (_, i) => i);

export function createGait(root, { publish }) {
  const stats = h("tbody");
  const chartsEl = h("div.gait-charts");
  const normative = h("div.note", { testid: "gait-normative" });
  const reset = h("button.op", { testid: "gait-reset", onclick: () => { const s = focused(); publish("control", s ? { action: "reset_gait", subject_id: s.id } : { action: "reset_gait" }); } }, "Reset");
  root.replaceChildren(h("div", { testid: "gait-view" },
    h("div.panel-tools", null, reset),
    h("table.data.compact", { testid: "gait-stats" },
      h("thead", null, h("tr", null, ["Side", "Cycles", "Stride time (s)", "Cadence (steps/min)", "Last heel strike"].map((t) => h("th", { text: t })))),
      stats),
    h("div.legend", null, h("span.legend-item", null, h("i.dot.left"), "left mean ± SD"),
      h("span.legend-item", null, h("i.dot.right"), "right mean ± SD"),
      h("span.muted", { text: "0 % and 100 %: heel strike of the same foot" })),
    chartsEl, normative));
  const charts = {};
  for (const [angle, title] of [["hip_flexion", "Hip flexion"], ["knee_flexion", "Knee flexion"]]) {
    const el = h("div.plot", { testid: `gait-${angle}` });
    chartsEl.append(el);
    const ser = (label, side, kind) => ({
      label, stroke: kind === "mean" ? SIDE_COLOR[side] : "transparent", width: kind === "mean" ? 1.8 : 0,
      points: { show: false }, value: (u, v) => (v == null ? "—" : `${v.toFixed(1)}°`), show: true,
      ...(kind === "mean" ? {} : { legend: false }),
    });
    const series = [{ label: "% cycle", value: (u, v) => (v == null ? "—" : `${v} %`) },
      ser("Left mean", "left", "mean"), ser("L +SD", "left", "sd"), ser("L −SD", "left", "sd"),
      ser("Right mean", "right", "mean"), ser("R +SD", "right", "sd"), ser("R −SD", "right", "sd")];
    const u = new uPlot({
      width: 320, height: 170, title: `${title} (°) · mean ± SD`,
      series,
      bands: [{ series: [2, 3], fill: BAND.left }, { series: [5, 6], fill: BAND.right }],
      scales: { x: { time: false, range: [0, 100] } },
      axes: [{ size: 28, values: (u, vs) => vs.map((v) => `${v}%`) }, { size: 40 }],
      legend: { show: false },
      cursor: { drag: { x: false, y: false } },
    }, [PCT, [], [], [], [], [], []], el);
    charts[angle] = { u, el };
  }
  let key = "";

  function curve(side, angle) {
    const c = side?.curves?.find((x) => x.angle === angle);
    if (!c || !c.mean_deg?.length) return [[], [], []];
    const m = c.mean_deg, sd = c.sd_deg ?? [];
    return [m, m.map((v, i) => (v == null || sd[i] == null ? null : v + sd[i])), m.map((v, i) => (v == null || sd[i] == null ? null : v - sd[i]))];
  }

  return {
    update() {
      const ro = !store.conn.operator;
      reset.disabled = ro;
      const sub = focused();
      const g = sub?.gait;
      const k = JSON.stringify([sub?.id, g, store.gaitNormative]);
      if (k === key) return;
      key = k;
      const sides = Object.fromEntries((g?.sides ?? []).map((s) => [s.side, s]));
      stats.replaceChildren(...["left", "right"].map((side) => {
        const s = sides[side];
        return h("tr", { "data-side": side },
          h("td", null, h(`i.dot.${side}`), side === "left" ? " Left" : " Right"),
          h("td.num", { text: s ? String(s.cycles) : "—" }),
          h("td.num", { text: s ? `${fmt(s.stride_s_mean, 2)} ± ${fmt(s.stride_s_sd, 2)}` : "—" }),
          h("td.num", { text: s ? fmt(s.cadence_steps_per_min, 0) : "—" }),
          h("td", { text: s?.last_heel_strike_ns ? new Date(Number(BigInt(s.last_heel_strike_ns) / 1000000n)).toLocaleTimeString() : "—" }));
      }));
      for (const angle of Object.keys(charts)) {
        const [lm, lp, ln] = curve(sides.left, angle);
        const [rm, rp, rn] = curve(sides.right, angle);
        const len = (a) => (a.length ? a : PCT.map(() => null));
        charts[angle].u.setData([PCT, len(lm), len(lp), len(ln), len(rm), len(rp), len(rn)]);
      }
      normative.textContent = store.gaitNormative
        ? `Normative band: ${store.gaitNormative.source ?? "given by the server"}`
        : "No normative band: no licence-clear source of normative gait curves is available.";
    },
    resize(width) {
      const w = Math.max(240, width - 8);
      for (const c of Object.values(charts)) if (c.u.width !== w) c.u.setSize({ width: w, height: 170 });
    },
  };
}
