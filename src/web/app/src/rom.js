// Range of motion of the current trial (rom channel): per joint and plane min / max / range,
// left and right side by side, asymmetry highlighted above 10 %.
import { h, fmt } from "./dom.js";
import { store, focused, baseOf, sideOf, titleCase } from "./store.js";

export const ASYMMETRY_LIMIT_PCT = 10;

export function createRom(root, { publish }) {
  const tbody = h("tbody");
  const info = h("span.muted");
  const reset = h("button.op", { testid: "rom-reset", onclick: () => { const s = focused(); publish("control", s ? { action: "reset_rom", subject_id: s.id } : { action: "reset_rom" }); } }, "Reset");
  root.replaceChildren(
    h("div.panel-tools", null, reset, info),
    h("div.table-wrap.tall", null,
      h("table.data.rom", { testid: "rom-table" },
        h("thead", null,
          h("tr", null, h("th", { rowspan: "2", text: "Joint" }), h("th", { rowspan: "2", text: "Angle" }),
            h("th.left", { colspan: "3", text: "Left (°)" }), h("th.right", { colspan: "3", text: "Right (°)" }), h("th", { rowspan: "2", text: "Asym. %" })),
          h("tr", null, ["min", "max", "range", "min", "max", "range"].map((t) => h("th.sub", { text: t })))),
        tbody)));
  let key = "";

  return {
    update() {
      const ro = !store.conn.operator;
      reset.disabled = ro;
      reset.title = ro ? "Read-only: needs the operator link (#token=…)" : "";
      const sub = focused();
      const rom = sub?.rom;
      const k = JSON.stringify([sub?.id, rom]);
      if (k === key) return;
      key = k;
      if (!rom) {
        info.textContent = "No range-of-motion data yet.";
        tbody.replaceChildren();
        return;
      }
      info.textContent = `Subject ${sub.id} · ${rom.trial_frames} frames${rom.since_ns ? " since " + new Date(Number(BigInt(rom.since_ns) / 1000000n)).toLocaleTimeString() : ""} · asymmetry above ${ASYMMETRY_LIMIT_PCT} % highlighted`;
      // pair left/right by joint base and component
      const rows = new Map();
      for (const a of rom.angles) {
        const rk = `${baseOf(a.joint)}:${a.component}`;
        let r = rows.get(rk);
        if (!r) rows.set(rk, (r = { base: baseOf(a.joint), angle: a.angle, plane: a.plane, component: a.component }));
        r[sideOf(a.joint)] = a;
      }
      const cells = (a) => a ? [fmt(a.min_deg), fmt(a.max_deg), fmt(a.range_deg)].map((t) => h("td.num", { text: t })) : [0, 1, 2].map(() => h("td.num", { text: "—" }));
      const order = ["hip", "knee", "ankle", "waist", "neck", "shoulder", "elbow", "wrist"];
      const rank = (b) => (order.indexOf(b) + 1 || 99);
      const sorted = [...rows.values()].sort((a, b) => rank(a.base) - rank(b.base) || a.component - b.component);
      tbody.replaceChildren(...sorted.map((r) => {
        let asym = r.left?.asymmetry_pct ?? r.right?.asymmetry_pct ?? null;
        if (asym == null && r.left && r.right && r.left.range_deg != null && r.right.range_deg != null) {
          const mx = Math.max(Math.abs(r.left.range_deg), Math.abs(r.right.range_deg));
          asym = mx > 0 ? (100 * Math.abs(r.left.range_deg - r.right.range_deg)) / mx : null;
        }
        const high = asym != null && asym > ASYMMETRY_LIMIT_PCT;
        const mid = r.none;
        return h("tr", { "data-joint": r.base, "data-component": r.component, class: high ? "asym-high" : null },
          h("td", { text: titleCase(r.base) }),
          h("td", { text: `${r.angle.replace(/_/g, " ")} (${r.plane})` }),
          mid ? [...cells(mid), h("td.muted", { colspan: "3", text: "midline" })] : [...cells(r.left), ...cells(r.right)],
          h("td.num.asym", { text: mid ? "" : fmt(asym, 1) }));
      }));
    },
  };
}
