// Three fixes to @foxglove/rtps 1.6.0, applied at load time (the package is not changed on disk).
// 1. Its DATA and DATA_FRAG views ignore the InlineQoS flag and take the inline QoS parameter
//    list for the payload. Cyclone sends inline QoS (a key hash) with every sample and SPDP
//    announcement when GenerateKeyhash is on — our Cyclone backend turns it on for Fast DDS
//    interop — so without this the library discovers no Cyclone participant at all.
//    RTPS 2.x §9.4.5.3/§9.4.5.4: with the Q flag, a parameter list ending in PID_SENTINEL
//    follows the fixed header, then the serialized payload.
// 2. It drops an endpoint announced without PID_RELIABILITY. Cyclone leaves out QoS equal to
//    the default, and a writer's default is RELIABLE (a reader's BEST_EFFORT; RTPS 2.x
//    §9.6.2.2 / DDS §2.2.3): every reliable Cyclone writer was ignored.
// 3. It sends the ACKNACK (and NACK_FRAG) for every writer to the writer participant's
//    metatraffic locators. Those are for the builtin (discovery) endpoints; a user writer's
//    replies belong on the participant's default unicast locators (RTPS 2.x §8.5.3.1). Fast DDS
//    hands what arrives on the metatraffic port to builtin endpoints only, so its reliable
//    writers never heard the client: no repair, and no transient-local history for a late
//    joiner (what ROS2-NOTES.md saw as "Fast DDS 2.9 sends no late-joiner sample").
import { createRequire } from "node:module";
import path from "node:path";

const require = createRequire(import.meta.url);
// The views are not exported by the package: load them from its dist folder (version pinned).
const dist = path.dirname(require.resolve("@foxglove/rtps"));
const { DataMsgView } = require(path.join(dist, "messaging/submessages/Data.js"));
const { DataFragView } = require(path.join(dist, "messaging/submessages/DataFrag.js"));
const { ParametersView } = require(path.join(dist, "messaging/ParametersView.js"));
const { Participant } = require(path.join(dist, "Participant.js"));

const INLINE_QOS_FLAG = 0x02;
const PID_SENTINEL = 0x0001;

/// Bytes of the inline QoS list starting at `start` (0 without the Q flag).
function inlineQosLength(view, start, end, flags, littleEndian) {
  if ((flags & INLINE_QOS_FLAG) === 0) return 0;
  let at = start;
  while (at + 4 <= end) {
    const pid = view.getUint16(at, littleEndian);
    const length = view.getUint16(at + 2, littleEndian);
    at += 4 + length;
    if (pid === PID_SENTINEL) return at - start;
  }
  throw new Error("inline QoS without PID_SENTINEL");
}

// DATA: header 4 + extra flags 2 + octetsToInlineQos 2 + reader 4 + writer 4 + seq 8 = 24.
Object.defineProperty(DataMsgView.prototype, "serializedData", {
  get() {
    const end = this.offset + 4 + this.octetsToNextHeader;
    const skip = inlineQosLength(this.view, this.offset + 24, end, this.flags, this.littleEndian);
    const start = this.offset + 24 + skip;
    return new Uint8Array(this.view.buffer, this.view.byteOffset + start, end - start);
  },
});

// DATA_FRAG: the 24 bytes of DATA + fragmentStartingNum 4 + fragmentsInSubmessage 2 +
// fragmentSize 2 + sampleSize 4 = 36, then inline QoS, then the fragments.
Object.defineProperty(DataFragView.prototype, "fragments", {
  get() {
    const end = this.offset + 4 + this.octetsToNextHeader;
    const base = this.offset + 36 + inlineQosLength(this.view, this.offset + 36, end, this.flags, this.littleEndian);
    const start = this.fragmentStartingNum; // 1-based
    const size = this.fragmentSize;
    const total = this.sampleSize;
    const fragments = [];
    for (let i = 0; i < this.fragmentsInSubmessage; i++) {
      const first = (start - 1 + i) * size; // byte of the sample where this fragment starts
      const length = Math.min(size, total - first);
      if (length <= 0) break;
      fragments.push(new Uint8Array(this.data.buffer, this.data.byteOffset + base + i * size, length));
    }
    return fragments;
  },
});

const announcedReliability = ParametersView.prototype.reliability;
ParametersView.prototype.reliability = function reliability() {
  const announced = announcedReliability.call(this);
  const guid = this.endpointGuid();
  if (announced !== undefined || guid === undefined) return announced;
  // Entity kind: the last byte of the GUID (hex); 0x02/0x03 are user writers (RTPS 9.3.1.2).
  const kind = parseInt(guid.slice(-2), 16);
  const writer = kind === 0x02 || kind === 0x03;
  return { kind: writer ? 2 /* Reliable */ : 1 /* BestEffort */, maxBlockingTime: { sec: 0, nsec: 100_000_000 } };
};

/// A user (application-defined) entity: kind byte 0x00..0x3f; builtin ones have 0xc0 set.
const isUserEntity = (entityId) => (entityId & 0xc0) === 0;

const sendAckNackTo = Participant.prototype.sendAckNackTo;
let libraryAckNack = false;
Participant.prototype.sendAckNackTo = function (reader, guidPrefix, writerEntityId, first, last, final, locators) {
  const remote = this._participants.get(guidPrefix);
  const fix = !libraryAckNack && isUserEntity(writerEntityId) && remote !== undefined;
  const replyTo = fix ? remote.attributes.defaultUnicastLocatorList : locators;
  return sendAckNackTo.call(this, reader, guidPrefix, writerEntityId, first, last, final, replyTo);
};

/// Fix 3 off: replies go where the library sends them (to show what it does by itself).
export function useLibraryAckNack() {
  libraryAckNack = true;
}
