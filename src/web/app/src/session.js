// Session: subject id, height (→ body model), trial label and notes; start/stop recording
// through the recorder (control channel); elapsed time, messages written, the session's trials.
import { h, setText, fmt, nsToMs, wallMs } from "./dom.js";
import { store, focused } from "./store.js";

export function createSession(root, { publish }) {
  const subjectIn = h("input", { type: "number", min: "1", step: "1", testid: "subject-input" });
  const heightIn = h("input", { type: "number", min: "0.5", max: "2.5", step: "0.01", placeholder: "1.75", testid: "height-input" });
  const trialIn = h("input", { type: "text", placeholder: "walk_1", testid: "trial-input" });
  const notesIn = h("textarea", { rows: "2", placeholder: "Notes (shoes, assistive device, …)", testid: "notes-input" });
  const startB = h("button.primary.op.rec", { testid: "record-start", onclick: start }, "● Start recording");
  const stopB = h("button.op", { testid: "record-stop", onclick: () => publish("control", { action: "stop_recording" }) }, "■ Stop");
  const status = h("div.rec-status", { testid: "record-status", "data-recording": "false" });
  const error = h("div.error-line");
  const tbody = h("tbody");
  root.replaceChildren(
    h("div.form-grid", null,
      h("label", null, "Subject id", subjectIn),
      h("label", null, "Height (m)", heightIn),
      h("label", null, "Trial label", trialIn)),
    h("label.wide", null, "Notes", notesIn),
    h("div.button-row", null, startB, stopB),
    status, error,
    h("div.table-wrap.short", null,
      h("table.data.compact", { testid: "trials-table" },
        h("thead", null, h("tr", null, ["Trial", "Started", "Duration", "Messages", "File", ""].map((t) => h("th", { text: t })))),
        tbody)));
  let touched = false;
  for (const el of [subjectIn, heightIn]) el.addEventListener("input", () => (touched = true));
  let trialsKey = "";

  function start() {
    const sid = Number(subjectIn.value) || focused()?.id || 1;
    const msg = { action: "start_recording", subject_id: sid, trial: trialIn.value.trim() || "trial", notes: notesIn.value };
    const hm = Number(heightIn.value);
    if (hm > 0) msg.height_m = hm;
    publish("control", msg);
  }

  return {
    update(now) {
      const sub = focused();
      if (!touched && sub && document.activeElement !== subjectIn) {
        subjectIn.value = String(sub.id);
        if (sub.model?.height_m) heightIn.value = sub.model.height_m.toFixed(2);
      }
      const s = store.session;
      const rec = !!s?.recording;
      status.dataset.recording = String(rec);
      if (rec) {
        const el = Math.max(0, (wallMs() - nsToMs(s.started_ns)) / 1000);
        const mm = Math.floor(el / 60), ss = Math.floor(el % 60);
        setText(status, `● REC ${String(mm).padStart(2, "0")}:${String(ss).padStart(2, "0")} · ${s.messages_written ?? 0} messages · ${s.subject?.trial ?? ""} → ${s.file ?? ""}`);
      } else setText(status, s ? `Not recording${s.record_dir ? " · folder " + s.record_dir : ""}` : "No recorder information yet.");
      setText(error, s?.error || "");
      const ro = !store.conn.operator;
      startB.disabled = ro || rec;
      stopB.disabled = ro || !rec;
      for (const b of [startB, stopB]) b.title = ro ? "Read-only: needs the operator link (#token=…)" : "";
      if (!store.dirty.session) return;
      const trials = s?.trials ?? [];
      const key = JSON.stringify(trials);
      if (key === trialsKey) return;
      trialsKey = key;
      tbody.replaceChildren(...trials.slice().reverse().map((t) =>
        h("tr", null,
          h("td", { text: t.trial }),
          h("td", { text: t.started_ns ? new Date(nsToMs(t.started_ns)).toLocaleTimeString() : "—" }),
          h("td", { text: `${fmt(t.duration_s, 1)} s` }),
          h("td", { text: String(t.messages ?? "—") }),
          h("td.path", { text: t.file ?? "", title: t.file ?? "" }),
          h("td", null, t.complete ? h("span.badge.ok", { text: "complete" }) : h("span.badge.warn", { text: "incomplete" })))));
    },
  };
}
