// What the page knows, per subject: the newest message of each topic and the model. Handlers
// only store and mark dirty; drawing happens once per animation frame (main.js).
export const SEGMENTS = [
  "pelvis", "torso", "head", "left_upper_arm", "left_forearm", "left_hand", "right_upper_arm",
  "right_forearm", "right_hand", "left_thigh", "left_shank", "left_foot", "right_thigh",
  "right_shank", "right_foot",
];
export const JOINTS = [
  "waist", "neck", "left_shoulder", "left_elbow", "left_wrist", "right_shoulder", "right_elbow",
  "right_wrist", "left_hip", "left_knee", "left_ankle", "right_hip", "right_knee", "right_ankle",
];
export const FUSION_STATE = ["Waiting for sensors", "Calibrating", "Tracking", "Degraded", "Uncalibrated"];
export const POSE = ["None", "T-pose", "N-pose", "Auto (still)"];
export const SEG_CAL_STATUS = ["no sensor", "pending", "calibrated", "failed"];
export const FLAG = { initialized: 1, input_rejected: 2, still: 4, bias_converged: 8, acc_rejected: 16, mag_rejected: 32, mag_used: 64 };

function newSubject(id) {
  return {
    id,
    model: null, // the model channel's entry
    skeleton: null, // newest decoded Skeleton
    skeletonMs: 0, // wall clock when it arrived
    skeletonSeq: -1n,
    status: null,
    statusMs: 0,
    calibration: null,
    sensors: null, // the sensors channel's entry
    rom: null,
    gait: null,
  };
}

export const store = {
  subjects: new Map(), // id → subject
  order: [], // subject ids in the order first seen (sorted)
  session: null,
  events: [],
  conn: { connected: false, operator: false, metadata: {}, serverName: "" },
  statusLines: [],
  focus: null, // subject id the per-subject panels show
  dirty: { subjects: true, model: true, skeleton: true, status: true, calibration: true, sensors: true, rom: true, gait: true, session: true, events: true, conn: true },
};

export function subject(id) {
  let s = store.subjects.get(id);
  if (!s) {
    s = newSubject(id);
    store.subjects.set(id, s);
    store.order.push(id);
    store.order.sort((a, b) => a - b);
    if (store.focus == null) store.focus = id;
    store.dirty.subjects = true;
  }
  return s;
}

export function focused() {
  return store.focus == null ? null : store.subjects.get(store.focus) ?? null;
}

/** Side of a joint or segment from its name (the model's `side` when given). */
export function sideOf(name) {
  return name.startsWith("left_") ? "left" : name.startsWith("right_") ? "right" : "none";
}
export function baseOf(name) {
  return name.replace(/^(left|right)_/, "");
}
export function titleCase(s) {
  return s.replace(/_/g, " ").replace(/^./, (c) => c.toUpperCase());
}
