// The Skeleton arrives 40 times a second per subject (400/s with ten subjects): decoding each
// one into ~200 fresh objects with the generic reader kept the page's main thread busy enough to
// fall seconds behind on a loaded machine. Skeleton has a fixed layout (no strings, no
// sequences), so its fields sit at offsets that follow from the ros2msg schema and the CDR
// alignment rules (XCDR1: each primitive aligned to its size, counted from the byte after the
// 4-byte encapsulation header). This reader computes them once and reads each frame in place into
// one preallocated object per subject. The first message is checked against the generic reader;
// on any difference the page falls back to it.
const SIZE = { bool: 1, int8: 1, uint8: 1, byte: 1, char: 1, int16: 2, uint16: 2, int32: 4, uint32: 4, float32: 4, int64: 8, uint64: 8, float64: 8 };

/** path ("segments[3].world_p_segment.x") → byte offset in the message, for fixed-size types. */
export function fixedLayout(defs) {
  const byName = new Map(defs.map((d) => [d.name, d]));
  const fields = new Map();
  let pos = 0;
  function walk(def, prefix) {
    for (const f of def.definitions) {
      if (f.isConstant) continue;
      if (f.isArray && f.arrayLength == null) throw new Error(`${prefix}${f.name}: a sequence has no fixed offset`);
      const n = f.isArray ? f.arrayLength : 1;
      for (let i = 0; i < n; i++) {
        const path = prefix + f.name + (f.isArray ? `[${i}]` : "");
        if (f.isComplex) {
          const sub = byName.get(f.type);
          if (!sub) throw new Error(`no definition of ${f.type}`);
          walk(sub, path + ".");
        } else {
          const size = SIZE[f.type];
          if (!size) throw new Error(`${path}: ${f.type} has no fixed size`);
          pos += (size - (pos % size)) % size;
          fields.set(path, { offset: 4 + pos, type: f.type });
          pos += size;
        }
      }
    }
  }
  walk(defs[0], "");
  return { fields, size: 4 + pos };
}

const SEG = 15, JOINT = 14;

export function makeSkeletonReader(defs) {
  const { fields, size } = fixedLayout(defs);
  const at = (p) => {
    const f = fields.get(p);
    if (!f) throw new Error(`Skeleton schema has no ${p}`);
    return f.offset;
  };
  const top = {
    subject_id: at("subject_id"), source_id: at("source_id"), frame_sequence: at("frame_sequence"),
    frame_stamp_ns: at("frame_stamp_ns"), first_sample_publish_stamp_ns: at("first_sample_publish_stamp_ns"),
    fusion_publish_stamp_ns: at("fusion_publish_stamp_ns"), fusion_state: at("fusion_state"), calibrated: at("calibrated"),
  };
  const seg = new Int32Array(SEG * 9); // p.x p.y p.z q.w q.x q.y q.z valid stale
  for (let i = 0; i < SEG; i++) {
    const b = `segments[${i}].`;
    ["world_p_segment.x", "world_p_segment.y", "world_p_segment.z", "world_r_segment.w", "world_r_segment.x",
      "world_r_segment.y", "world_r_segment.z", "valid", "stale"].forEach((p, k) => (seg[i * 9 + k] = at(b + p)));
  }
  const jt = new Int32Array(JOINT * 4); // first second third isb_valid
  for (let j = 0; j < JOINT; j++) {
    const b = `joints[${j}].`;
    ["isb_first_deg", "isb_second_deg", "isb_third_deg", "isb_valid"].forEach((p, k) => (jt[j * 4 + k] = at(b + p)));
  }

  return {
    size,
    subjectId(view) {
      return view.getUint32(top.subject_id, view.getUint8(1) === 1);
    },
    /** A skeleton object of the generic reader's shape (only the fields the page uses). */
    create() {
      return {
        subject_id: 0, source_id: 0, frame_sequence: 0n, frame_stamp_ns: 0n, first_sample_publish_stamp_ns: 0n,
        fusion_publish_stamp_ns: 0n, fusion_state: 0, calibrated: false,
        segments: Array.from({ length: SEG }, () => ({ world_p_segment: { x: 0, y: 0, z: 0 }, world_r_segment: { w: 1, x: 0, y: 0, z: 0 }, valid: false, stale: false })),
        joints: Array.from({ length: JOINT }, () => ({ isb_first_deg: 0, isb_second_deg: 0, isb_third_deg: 0, isb_valid: false })),
      };
    },
    /** Overwrite `sk` with the message in `view` (no allocation but the three BigInt stamps). */
    readInto(view, sk) {
      if (view.byteLength < size) throw new Error(`Skeleton of ${view.byteLength} bytes, the schema needs ${size}`);
      const le = view.getUint8(1) === 1;
      sk.subject_id = view.getUint32(top.subject_id, le);
      sk.source_id = view.getUint32(top.source_id, le);
      sk.frame_sequence = view.getBigUint64(top.frame_sequence, le);
      sk.frame_stamp_ns = view.getBigInt64(top.frame_stamp_ns, le);
      sk.first_sample_publish_stamp_ns = view.getBigInt64(top.first_sample_publish_stamp_ns, le);
      sk.fusion_publish_stamp_ns = view.getBigInt64(top.fusion_publish_stamp_ns, le);
      sk.fusion_state = view.getUint8(top.fusion_state);
      sk.calibrated = view.getUint8(top.calibrated) !== 0;
      for (let i = 0; i < SEG; i++) {
        const s = sk.segments[i], o = i * 9, p = s.world_p_segment, q = s.world_r_segment;
        p.x = view.getFloat64(seg[o], le); p.y = view.getFloat64(seg[o + 1], le); p.z = view.getFloat64(seg[o + 2], le);
        q.w = view.getFloat64(seg[o + 3], le); q.x = view.getFloat64(seg[o + 4], le);
        q.y = view.getFloat64(seg[o + 5], le); q.z = view.getFloat64(seg[o + 6], le);
        s.valid = view.getUint8(seg[o + 7]) !== 0;
        s.stale = view.getUint8(seg[o + 8]) !== 0;
      }
      for (let j = 0; j < JOINT; j++) {
        const a = sk.joints[j], o = j * 4;
        a.isb_first_deg = view.getFloat64(jt[o], le);
        a.isb_second_deg = view.getFloat64(jt[o + 1], le);
        a.isb_third_deg = view.getFloat64(jt[o + 2], le);
        a.isb_valid = view.getUint8(jt[o + 3]) !== 0;
      }
      return sk;
    },
  };
}

/** Copy the fields the page uses from a generic decode into `sk` (the fallback path). */
export function copySkeleton(full, sk) {
  for (const k of ["subject_id", "source_id", "frame_sequence", "frame_stamp_ns", "first_sample_publish_stamp_ns", "fusion_publish_stamp_ns", "fusion_state", "calibrated"]) sk[k] = full[k];
  for (let i = 0; i < SEG; i++) {
    const a = full.segments[i], s = sk.segments[i];
    Object.assign(s.world_p_segment, a.world_p_segment);
    Object.assign(s.world_r_segment, a.world_r_segment);
    s.valid = a.valid;
    s.stale = a.stale;
  }
  for (let j = 0; j < JOINT; j++) {
    const a = full.joints[j], s = sk.joints[j];
    s.isb_first_deg = a.isb_first_deg; s.isb_second_deg = a.isb_second_deg; s.isb_third_deg = a.isb_third_deg; s.isb_valid = a.isb_valid;
  }
  return sk;
}

/** The differences between the fast and the generic reading of one message (empty: agree). */
export function differences(full, sk) {
  const out = [];
  const cmp = (path, a, b) => {
    if (!(a === b || (Number.isNaN(a) && Number.isNaN(b)))) out.push(`${path}: ${a} vs ${b}`);
  };
  for (const k of ["subject_id", "source_id", "frame_sequence", "frame_stamp_ns", "first_sample_publish_stamp_ns", "fusion_publish_stamp_ns", "fusion_state", "calibrated"]) cmp(k, full[k], sk[k]);
  for (let i = 0; i < SEG; i++) {
    const a = full.segments[i], s = sk.segments[i];
    for (const c of ["x", "y", "z"]) cmp(`segments[${i}].world_p_segment.${c}`, a.world_p_segment[c], s.world_p_segment[c]);
    for (const c of ["w", "x", "y", "z"]) cmp(`segments[${i}].world_r_segment.${c}`, a.world_r_segment[c], s.world_r_segment[c]);
    cmp(`segments[${i}].valid`, a.valid, s.valid);
    cmp(`segments[${i}].stale`, a.stale, s.stale);
  }
  for (let j = 0; j < JOINT; j++)
    for (const c of ["isb_first_deg", "isb_second_deg", "isb_third_deg", "isb_valid"]) cmp(`joints[${j}].${c}`, full.joints[j][c], sk.joints[j][c]);
  return out;
}
