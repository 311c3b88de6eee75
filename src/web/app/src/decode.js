// CDR payloads of the server's ros2msg channels → plain objects, with @foxglove/rosmsg's
// parser and @foxglove/rosmsg2-serialization's reader (one reader per schema, built once).
import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";

const textDecoder = new TextDecoder();

/** A decoder for one advertised channel: (DataView) → object, or null for unknown encodings. */
export function makeDecoder(channel) {
  if (channel.encoding === "cdr") {
    const defs = parse(channel.schema, { ros2: true });
    const reader = new MessageReader(defs);
    return (view) => reader.readMessage(view);
  }
  if (channel.encoding === "json") {
    return (view) =>
      JSON.parse(textDecoder.decode(new Uint8Array(view.buffer, view.byteOffset, view.byteLength)));
  }
  return null;
}

/** Deep copy with BigInt → decimal string and typed arrays → arrays (the test hooks' form). */
export function plain(v) {
  if (typeof v === "bigint") return v.toString();
  if (Array.isArray(v)) return v.map(plain);
  if (ArrayBuffer.isView(v)) return Array.from(v, plain);
  if (v && typeof v === "object") {
    const o = {};
    for (const k of Object.keys(v)) o[k] = plain(v[k]);
    return o;
  }
  return v;
}
