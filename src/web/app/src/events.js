// Event log: commands sent / refused, the fusion's acknowledgements, calibrations, recordings.
import { h, nsToMs } from "./dom.js";
import { store } from "./store.js";

export function createEvents(root) {
  const list = h("ol.events", { testid: "events-list" });
  root.replaceChildren(list);
  let shown = 0;
  return {
    update() {
      if (store.events.length < shown) { list.replaceChildren(); shown = 0; }
      for (; shown < store.events.length; shown++) {
        const e = store.events[shown];
        const t = nsToMs(e.stamp_ns);
        list.prepend(h(`li.ev.ev-${e.kind}`, null,
          h("span.ev-time", { text: Number.isFinite(t) ? new Date(t).toLocaleTimeString() : "" }),
          h("span.ev-kind", { text: e.kind.replace(/_/g, " ") }),
          e.subject_id ? h("span.muted", { text: `S${e.subject_id}` }) : "",
          e.action ? h("code", { text: e.action }) : "",
          e.sequence ? h("span.muted", { text: `#${e.sequence}` }) : "",
          h("span", { text: e.message ?? "" })));
      }
      while (list.childElementCount > 200) list.lastChild.remove();
    },
  };
}
