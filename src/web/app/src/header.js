// Header: connection state, operator / read-only banner, one card per subject (click: focus).
import { h, setText, setAttr } from "./dom.js";
import { store, FUSION_STATE } from "./store.js";

export function createHeader(root, { onFocus }) {
  const conn = h("span.conn", { testid: "connection-state", "data-state": "connecting" }, "Connecting…");
  const role = h("span.role", null);
  const banner = h("div.readonly-banner", { testid: "readonly-banner", hidden: true },
    h("strong", { text: "Read-only. " }),
    "You can watch, but calibration, heading reset, recording and resets need the operator link: open the ",
    h("code", { text: "…/#token=…" }),
    " address that ", h("code", { text: "twistmocap dashboard" }), " printed at start-up.");
  const cards = h("div.subject-cards", { testid: "subject-list" });
  const toast = h("div.toast", { hidden: true });
  root.replaceChildren(
    h("div.header-bar", null,
      h("div.brand", null, h("span.logo", { text: "◆" }), " twistmocap ", h("span.muted", { text: "clinical dashboard" })),
      cards,
      h("div.header-right", null, role, conn)),
    banner, toast);
  const cardEls = new Map();
  let toastTimer = 0;

  return {
    update(now) {
      const c = store.conn;
      if (store.dirty.conn) {
        setAttr(conn, "data-state", c.connected ? "connected" : "disconnected");
        setText(conn, c.connected ? `● Connected${c.metadata.vendor ? " · " + c.metadata.vendor : ""}${c.metadata.domain ? " · domain " + c.metadata.domain : ""}` : "○ Disconnected — reconnecting…");
        conn.title = c.serverName || "";
        setText(role, c.connected ? (c.operator ? "Operator" : "Read-only") : "");
        role.className = "role " + (c.operator ? "operator" : "readonly");
        banner.hidden = !(c.connected && !c.operator);
        document.body.classList.toggle("readonly", !c.operator);
      }
      for (const id of store.order) {
        let el = cardEls.get(id);
        if (!el) {
          el = {
            root: h("button.subject-card", { testid: `subject-card-${id}`, "data-subject": id, onclick: () => onFocus(id) }),
            name: h("span.sc-name", { text: `Subject ${id}` }),
            state: h("span.sc-state"),
            info: h("span.sc-info"),
          };
          el.root.append(h("i.sc-dot"), el.name, el.state, el.info);
          cardEls.set(id, el);
          cards.append(el.root);
          // keep DOM order = sorted order
          for (const sid of store.order) cards.append(cardEls.get(sid)?.root ?? "");
        }
        const sub = store.subjects.get(id);
        const fs = sub.skeleton?.fusion_state ?? sub.status?.fusion_state;
        const live = now - Math.max(sub.skeletonMs, sub.statusMs) < 1500;
        const stateName = live ? FUSION_STATE[fs] ?? "—" : "no data";
        setText(el.state, stateName);
        setAttr(el.root, "data-fusion", live ? String(fs ?? "") : "none");
        const hgt = sub.model?.height_m;
        setText(el.info, hgt ? `${hgt.toFixed(2)} m` : "");
        el.root.classList.toggle("focused", store.focus === id);
      }
    },
    toast(msg, level) {
      toast.textContent = msg;
      toast.className = "toast level-" + level;
      toast.hidden = false;
      clearTimeout(toastTimer);
      toastTimer = setTimeout(() => (toast.hidden = true), 6000);
    },
  };
}
