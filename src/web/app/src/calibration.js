// Guided calibration: pick N-/T-pose and the hold time, Calibrate → "get into pose" countdown
// (3-2-1) → the command is sent and the subject holds the pose, then the other one, still for
// hold_s each → the fusion's
// acknowledgement (events channel) and the per-segment result of the next Calibration sample.
import { h, setText, fmt, clock, nsToMs } from "./dom.js";
import { store, focused, SEGMENTS, POSE, SEG_CAL_STATUS, titleCase } from "./store.js";

export function createCalibration(root, { publish }) {
  const procedure = h("select", { testid: "procedure-select" },
    h("option", { value: "npose", text: "N-pose (arms at the sides)" }),
    h("option", { value: "tpose", text: "T-pose (arms horizontal)" }));
  const hold = h("input", { type: "number", min: "0.5", max: "30", step: "0.5", value: "3", testid: "hold-input" });
  const countdown = h("input", { type: "number", min: "0", max: "10", step: "1", value: "3", testid: "countdown-input" });
  const calibrate = h("button.primary.op", { testid: "calibrate-button", onclick: start }, "Calibrate");
  const rezero = h("button.op", { testid: "rezero-button", onclick: () => send("rezero_heading") }, "Re-zero heading");
  const reset = h("button.op.danger", { testid: "reset-calibration-button", onclick: () => send("reset_calibration") }, "Reset calibration");
  const prompt = h("div.cal-prompt", { testid: "calibration-prompt", "data-phase": "idle" });
  const ack = h("div.cal-ack", { testid: "calibration-ack" });
  const summary = h("div.cal-summary", { testid: "calibration-summary" });
  const tbody = h("tbody");
  const forWho = h("span.muted");
  root.replaceChildren(
    h("div.form-grid", null,
      h("label", null, "Procedure", procedure),
      h("label", null, "Hold still (s)", hold),
      h("label", null, "Countdown (s)", countdown)),
    h("div.button-row", null, calibrate, rezero, reset, forWho),
    prompt, ack, summary,
    h("div.table-wrap.short", null,
      h("table.data.compact", { testid: "calibration-table" },
        h("thead", null, h("tr", null, ["Segment", "Sensor", "Status", "Mount rotation"].map((t) => h("th", { text: t })))),
        tbody)));

  let phase = null; // {subject, endCountdown, endHold, action}
  let shown = { subject: null, seq: null };

  function send(action, extra = {}) {
    const sub = focused();
    if (!sub) return false;
    const ok = publish("command", { subject_id: sub.id, action, ...extra });
    if (!ok) setText(ack, "Not sent: read-only connection (open the operator link).");
    return ok;
  }

  function start() {
    const sub = focused();
    if (!sub) return;
    const holdS = Math.max(0.5, Number(hold.value) || 3);
    const cd = Math.max(0, Math.round(Number(countdown.value) || 0));
    const now = performance.now();
    phase = { subject: sub.id, action: procedure.value === "tpose" ? "calibrate_tpose" : "calibrate_npose", holdS, endCountdown: now + cd * 1000, sent: false };
    // The fusion's calibration is two still poses (docs/calibration.md): the chosen one first, then
    // the other; each must be held for hold_s after the subject has settled (≈ 0.5 s).
    phase.endFirst = phase.endCountdown + (holdS + 1) * 1000;
    phase.endHold = phase.endFirst + (holdS + 2) * 1000;
    phase.startSeq = sub.calibration ? String(sub.calibration.sequence_number) : null;
    setText(ack, "");
    tick();
  }

  function tick() {
    if (!phase) return;
    const now = performance.now();
    const tposeFirst = phase.action === "calibrate_tpose";
    const pose = tposeFirst ? "T-pose" : "N-pose";
    const other = tposeFirst ? "N-pose (arms at the sides)" : "T-pose (arms out to the sides)";
    if (now < phase.endCountdown) {
      prompt.dataset.phase = "countdown";
      setText(prompt, `Get into the ${pose}… ${Math.ceil((phase.endCountdown - now) / 1000)}`);
    } else {
      if (!phase.sent) {
        phase.sent = true;
        const ok = publish("command", { subject_id: phase.subject, action: phase.action, hold_s: phase.holdS });
        if (!ok) {
          prompt.dataset.phase = "error";
          setText(prompt, "Not sent: read-only connection.");
          phase = null;
          return;
        }
      }
      if (now < phase.endFirst) {
        prompt.dataset.phase = "hold";
        setText(prompt, `Hold the ${pose} still — ${((phase.endFirst - now) / 1000).toFixed(1)} s`);
      } else if (now < phase.endHold) {
        prompt.dataset.phase = "hold-second";
        setText(prompt, `Now the ${other}, and hold still — ${((phase.endHold - now) / 1000).toFixed(1)} s`);
      } else {
        prompt.dataset.phase = "waiting";
        setText(prompt, "Done holding — waiting for the fusion's result…");
        const sub = store.subjects.get(phase.subject);
        const seq = sub?.calibration ? String(sub.calibration.sequence_number) : null;
        if (seq !== phase.startSeq || now > phase.endHold + 15000) {
          prompt.dataset.phase = seq !== phase.startSeq ? "done" : "timeout";
          setText(prompt, seq !== phase.startSeq ? `Calibration #${seq} received.` : "No new calibration from the fusion (timed out).");
          phase = null;
          return;
        }
      }
    }
  }

  function renderResult(sub) {
    const cal = sub?.calibration;
    shown = { subject: sub?.id ?? null, seq: cal ? String(cal.sequence_number) : null };
    if (!cal) {
      setText(summary, sub ? "No calibration received yet for this subject." : "");
      tbody.replaceChildren();
      return;
    }
    const counts = [0, 0, 0, 0];
    cal.segments.forEach((s) => counts[s.status]++);
    const withSensor = counts[1] + counts[2] + counts[3];
    summary.replaceChildren(
      h("span.badge." + (counts[3] ? "warn" : counts[2] === withSensor && withSensor ? "ok" : "info"),
        { text: `${counts[2]}/${withSensor} calibrated` }),
      " ", counts[3] ? h("span.badge.bad", { text: `${counts[3]} failed` }) : "",
      " ", counts[1] ? h("span.badge.info", { text: `${counts[1]} pending` }) : "",
      h("span.muted", { text: ` · #${cal.sequence_number} · ${POSE[cal.pose] ?? cal.pose} · ${clock(nsToMs(cal.stamp_ns))}` }));
    tbody.replaceChildren(...cal.segments.map((s, i) => {
      const q = s.sensor_r_segment;
      const w = Math.min(1, Math.abs(q.w) / Math.hypot(q.w, q.x, q.y, q.z) || 0);
      const mount = s.status === 2 ? (2 * Math.acos(w) * 180) / Math.PI : NaN;
      return h("tr", { "data-status": SEG_CAL_STATUS[s.status] },
        h("td", { text: titleCase(SEGMENTS[i]) }),
        h("td", { text: s.sensor_id ? String(s.sensor_id) : "—" }),
        h("td", null, h(`span.badge.cal-${s.status}`, { text: SEG_CAL_STATUS[s.status] ?? String(s.status) })),
        h("td", { text: Number.isFinite(mount) ? `${fmt(mount, 1)}°` : "—" }));
    }));
  }

  function renderAck(sub) {
    if (!sub) return;
    const ev = store.events.filter((e) => e.subject_id === sub.id && /command|fusion_ack|calibration/.test(e.kind)).slice(-4);
    ack.replaceChildren(...ev.map((e) =>
      h(`div.ev.ev-${e.kind}`, null, h("span.ev-kind", { text: e.kind.replace("_", " ") }), " ",
        e.action ? h("code", { text: e.action }) : "", " ", e.message ?? "")));
  }

  return {
    update() {
      tick();
      const sub = focused();
      setText(forWho, sub ? `for Subject ${sub.id}` : "no subject");
      const seq = sub?.calibration ? String(sub.calibration.sequence_number) : null;
      if (shown.subject !== (sub?.id ?? null) || shown.seq !== seq || store.dirty.calibration) renderResult(sub);
      if (store.dirty.events || store.dirty.subjects) renderAck(sub);
      const ro = !store.conn.operator;
      for (const b of [calibrate, rezero, reset]) {
        b.disabled = ro || !sub || (b === calibrate && phase != null);
        b.title = ro ? "Read-only: needs the operator link (#token=…)" : "";
      }
    },
    /** Hook: the calibration shown for subject id. */
    shownFor(id) {
      const cal = store.subjects.get(id)?.calibration;
      if (!cal) return null;
      return { sequence_number: String(cal.sequence_number), pose: cal.pose, segments: cal.segments.map((s) => s.status) };
    },
  };
}
