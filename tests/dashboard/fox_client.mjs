// The tests' own Foxglove WebSocket client (@foxglove/ws-protocol's FoxgloveClient over `ws`):
// connects to the dashboard like any other viewer, subscribes by topic and decodes the CDR
// payloads with the schema each channel advertises (schemas.mjs' decoder, not the page's).
import WebSocket from "ws";
import wsProtocol from "@foxglove/ws-protocol";

const { FoxgloveClient } = wsProtocol;
import { cdrReader } from "./schemas.mjs";

/// Opens a client; resolves once serverInfo and the channel advertisement have arrived.
/// `onMessage(topic, message, receivedMs)` gets decoded messages of the subscribed topics.
export function connectClient(wsUrl, { topics = [], onMessage = () => {}, timeoutMs = 10000, onStatus = () => {} } = {}) {
  return new Promise((resolve, reject) => {
    const ws = new WebSocket(wsUrl, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
    const client = new FoxgloveClient({ ws });
    const channels = new Map();  // id → channel
    const bySub = new Map();     // subscription id → { topic, decode }
    const statuses = [];
    let serverInfo = null;
    let settled = false;
    const timer = setTimeout(() => {
      if (settled) return;
      settled = true;
      try { client.close(); } catch { /* closing a socket that never opened */ }
      reject(new Error(`no serverInfo + advertise from ${wsUrl} in ${timeoutMs} ms`));
    }, timeoutMs);
    const done = () => {
      if (settled || serverInfo === null || channels.size === 0) return;
      settled = true;
      clearTimeout(timer);
      const byTopic = new Map([...channels.values()].map((c) => [c.topic, c]));
      for (const topic of topics) {
        const c = byTopic.get(topic);
        if (!c) continue;  // the caller checks `missing`
        const decode = c.encoding === "cdr" ? cdrReader(c.schema)
          : c.encoding === "json" ? (b) => JSON.parse(new TextDecoder().decode(b))
          : null;
        if (decode === null) continue;
        bySub.set(client.subscribe(c.id), { topic, decode });
      }
      resolve({
        client, serverInfo, channels: byTopic, statuses,
        missing: topics.filter((t) => !byTopic.has(t)),
        close: () => { try { client.close(); } catch { /* already closed */ } },
      });
    };
    client.on("serverInfo", (info) => { serverInfo = info; done(); });
    client.on("advertise", (list) => { for (const c of list) channels.set(c.id, c); done(); });
    client.on("status", (s) => { statuses.push({ ...s, receivedMs: performance.timeOrigin + performance.now() }); onStatus(s); });
    client.on("error", (e) => {
      if (!settled) { settled = true; clearTimeout(timer); reject(e); }
    });
    client.on("close", () => {
      if (!settled) { settled = true; clearTimeout(timer); reject(new Error(`${wsUrl} closed before serverInfo`)); }
    });
    client.on("message", ({ subscriptionId, data }) => {
      const sub = bySub.get(subscriptionId);
      if (!sub) return;
      const receivedMs = performance.timeOrigin + performance.now();
      let m;
      try {
        m = sub.decode(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
      } catch (e) {
        onMessage(sub.topic, { decode_error: String(e) }, receivedMs);
        return;
      }
      onMessage(sub.topic, m, receivedMs);
    });
  });
}
