// The Foxglove WebSocket protocol v1 link to `twistmocap dashboard`: connect (with the operator
// token from location.hash, never from the query string of the page), subscribe to the topics
// the panels use, advertise the two client channels when this link is the operator's, and
// reconnect with a back-off when the server goes away.
import { FoxgloveClient } from "@foxglove/ws-protocol";
import { makeDecoder } from "./decode.js";

export const TOPICS = {
  skeleton: "/twistmocap/skeleton",
  status: "/twistmocap/status",
  calibration: "/twistmocap/calibration",
  model: "/twistmocap/dashboard/model",
  sensors: "/twistmocap/dashboard/sensors",
  rom: "/twistmocap/dashboard/rom",
  gait: "/twistmocap/dashboard/gait",
  session: "/twistmocap/dashboard/session",
  events: "/twistmocap/dashboard/events",
};
const WANTED = new Map(Object.entries(TOPICS).map(([k, t]) => [t, k]));

const CLIENT_CHANNELS = {
  command: { topic: "/twistmocap/command", encoding: "json", schemaName: "twistmocap.dashboard.Command" },
  control: { topic: "/twistmocap/dashboard/control", encoding: "json", schemaName: "twistmocap.dashboard.Control" },
};

export function tokenFromHash(hash = location.hash) {
  const m = /(?:^#|&)token=([^&]*)/.exec(hash);
  return m ? decodeURIComponent(m[1]) : "";
}

/**
 * connect({onMessage(kind, msg, receivedMs), onState(state), onStatus(status)}) → link with
 * publish(kind, object) → bool. state: {connected, operator, serverName, metadata, error}.
 */
export function connect(handlers) {
  const token = tokenFromHash();
  const proto = location.protocol === "https:" ? "wss:" : "ws:";
  const host = location.host || "127.0.0.1:8765";
  const url = `${proto}//${host}/` + (token ? `?token=${encodeURIComponent(token)}` : "");
  const encoder = new TextEncoder();
  let client = null;
  let clientChannels = {};
  let retryMs = 500;
  const state = { connected: false, operator: false, serverName: "", metadata: {}, error: "", url: url.replace(/token=[^&]*/, "token=…") };
  const emit = () => handlers.onState({ ...state });

  function open() {
    const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
    ws.binaryType = "arraybuffer";
    const c = new FoxgloveClient({ ws });
    client = c;
    clientChannels = {};
    const subs = new Map(); // subscription id → {kind, decode}
    c.on("open", () => {
      retryMs = 500;
      state.connected = true;
      state.error = "";
      emit();
    });
    c.on("serverInfo", (info) => {
      state.serverName = info.name;
      state.metadata = info.metadata ?? {};
      state.operator = state.metadata.operator === "true";
      if (state.operator && info.capabilities?.includes("clientPublish")) {
        for (const [k, ch] of Object.entries(CLIENT_CHANNELS)) clientChannels[k] = c.advertise(ch);
      }
      emit();
    });
    c.on("advertise", (channels) => {
      for (const ch of channels) {
        const kind = WANTED.get(ch.topic);
        if (!kind) continue;
        let decode;
        try {
          decode = makeDecoder(ch);
        } catch (e) {
          handlers.onStatus({ level: 2, message: `cannot decode ${ch.topic}: ${e.message}` });
          continue;
        }
        if (!decode) continue;
        subs.set(c.subscribe(ch.id), { kind, decode, topic: ch.topic });
      }
    });
    c.on("message", ({ subscriptionId, data }) => {
      const sub = subs.get(subscriptionId);
      if (!sub) return;
      let msg;
      try {
        msg = sub.decode(data);
      } catch (e) {
        handlers.onStatus({ level: 2, message: `bad ${sub.topic} message: ${e.message}` });
        return;
      }
      handlers.onMessage(sub.kind, msg);
    });
    c.on("status", (s) => handlers.onStatus(s));
    c.on("error", (e) => {
      state.error = e?.message ?? "connection error";
    });
    c.on("close", () => {
      if (client !== c) return;
      state.connected = false;
      state.operator = false;
      emit();
      setTimeout(open, retryMs);
      retryMs = Math.min(retryMs * 2, 5000);
    });
  }
  open();

  return {
    state,
    /** Send one JSON message on a client channel ("command" | "control"); false when read-only. */
    publish(kind, obj) {
      const id = clientChannels[kind];
      if (!state.connected || !state.operator || id == null) return false;
      client.sendMessage(id, encoder.encode(JSON.stringify(obj)));
      return true;
    },
  };
}
