// The live 3D view: every segment of every subject is a copy of a unit prism (from its origin
// world_p_segment to its tip world_p_segment + world_R_segment·tip_in_segment) with a ball at
// each joint, all subjects in two draw calls (batch.js). Per frame only vertex positions (and
// colours when a segment changes state) are rewritten: no allocation in the frame path.
import * as THREE from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";
import { buildScene, makeRenderer, SEG, BALLS, END_SEGMENTS, MAX_SUBJECTS } from "./scene3d.js";

export const VALIDITY = ["measured", "inferred", "stale", "invalid"];
export const VALIDITY_COLOR = { measured: "#2fa866", inferred: "#9a86d6", stale: "#f0a431", invalid: "#d9473f" };
// A ball at every segment origin (the joints) and at the tips of the end segments.
const TIP_BALL = new Int8Array(SEG).fill(-1);
END_SEGMENTS.forEach((s, k) => (TIP_BALL[s] = SEG + k));
const SPACING_M = 1.2; // side by side: subjects k apart along −y (to their right)

// Fallback model (a 1.75 m adult, z up, segment frames as the contract's example) until the
// model channel arrives: [tip_in_segment, radius].
const DEFAULT_TIPS = [
  [[0, 0, 0.1], 0.12], [[0, 0, 0.45], 0.13], [[0, 0, 0.22], 0.1],
  [[0, 0, -0.29], 0.05], [[0, 0, -0.26], 0.04], [[0, 0, -0.08], 0.035],
  [[0, 0, -0.29], 0.05], [[0, 0, -0.26], 0.04], [[0, 0, -0.08], 0.035],
  [[0, 0, -0.43], 0.07], [[0, 0, -0.42], 0.05], [[0.16, 0, -0.04], 0.04],
  [[0, 0, -0.43], 0.07], [[0, 0, -0.42], 0.05], [[0.16, 0, -0.04], 0.04],
];

export function createAvatar(container, { onNeedRender, onFrameDrawn }) {
  let lastCount = -1, labelsDirty = true, labelsAt = 0;
  const params = new URLSearchParams(location.search);
  const antialias = params.get("aa") === "1";
  const pixelRatio = Number(params.get("pr")) || Math.min(window.devicePixelRatio || 1, 1.5);
  const canvas = document.createElement("canvas");
  canvas.dataset.testid = "avatar-canvas";
  container.append(canvas);

  // The scene: its vertex arrays are what the test hooks read. (Drawing it in a worker on an
  // OffscreenCanvas was tried: with SwiftShader each frame cost the GPU process more and the page
  // was slower, so it is drawn here.)
  const { scene, grid, axes, bones, balls } = buildScene();
  const renderer = makeRenderer(canvas, { antialias, pixelRatio });

  const camera = new THREE.PerspectiveCamera(40, 1, 0.05, 200);
  camera.up.set(0, 0, 1); // our world is z up, x forward, y left
  camera.position.set(4.2, -2.6, 1.9);
  let userMoved = false; // once the user orbits, the camera is no longer re-fitted to the row
  const controls = new OrbitControls(camera, canvas);
  controls.target.set(0, 0, 0.9);
  controls.enableDamping = false;
  controls.addEventListener("start", () => (userMoved = true)); // the user's drag or wheel
  controls.addEventListener("change", () => {
    labelsDirty = true;
    onNeedRender();
  });
  controls.update();

  const colors = Object.fromEntries(VALIDITY.map((v) => [v, new THREE.Color(VALIDITY_COLOR[v])]));

  // Name tags: drawn on a 2D canvas over the 3D one (moving DOM elements every frame would make
  // Chromium re-layerize the whole page each frame).
  const labels = document.createElement("canvas");
  labels.className = "avatar-labels";
  container.append(labels);
  const lctx = labels.getContext("2d");

  // Per subject slot: what is currently set on the instances (for the test hooks).
  const slots = new Map(); // subject id → slot
  let mode = "side"; // "side" (each subject over its own slot) | "world" (world positions)

  // scratch objects, reused every frame
  const p = new THREE.Vector3(), tip = new THREE.Vector3(), dir = new THREE.Vector3();
  const q = new THREE.Quaternion(), qs = new THREE.Quaternion();
  const Y = new THREE.Vector3(0, 1, 0), off = new THREE.Vector3();
  const proj = new THREE.Vector3();

  function slotFor(id, index) {
    let slot = slots.get(id);
    if (!slot) {
      slot = {
        index,
        origin: new Float64Array(SEG * 3),
        tip: new Float64Array(SEG * 3),
        state: new Array(SEG).fill("invalid"),
        everValid: new Array(SEG).fill(false),
        seq: "",
      };
      slots.set(id, slot);
    }
    slot.index = index;
    return slot;
  }

  /** Write subject `sub`'s newest skeleton into its instances (index = its place in the row). */
  function setSubject(sub, index) {
    const sk = sub.skeleton;
    const slot = slotFor(sub.id, index);
    const segs = sub.model?.segments;
    const base = index * SEG;
    // pass 1: the poses (our world frame) into the slot
    let minZ = Infinity;
    for (let i = 0; i < SEG; i++) {
      const seg = sk?.segments[i];
      const model = segs?.[i];
      let state;
      if (!seg || !seg.valid) state = "invalid";
      else if (seg.stale) state = "stale";
      else if (model && model.sensor_id === 0) state = "inferred";
      else state = "measured";
      const j = i * 3;
      if (seg && seg.valid) {
        const t = model?.tip_in_segment ?? DEFAULT_TIPS[i][0];
        const wp = seg.world_p_segment, wq = seg.world_r_segment;
        p.set(wp.x, wp.y, wp.z);
        q.set(wq.x, wq.y, wq.z, wq.w);
        if (q.lengthSq() < 1e-12) q.identity();
        else q.normalize();
        tip.set(t[0], t[1], t[2]).applyQuaternion(q).add(p);
        slot.origin[j] = p.x; slot.origin[j + 1] = p.y; slot.origin[j + 2] = p.z;
        slot.tip[j] = tip.x; slot.tip[j + 1] = tip.y; slot.tip[j + 2] = tip.z;
        slot.everValid[i] = true;
      }
      if (slot.everValid[i]) minZ = Math.min(minZ, slot.origin[j + 2], slot.tip[j + 2]);
      if (slot.state[i] !== state || slot.colorIndex !== index) {
        slot.state[i] = state;
        bones.color(base + i, colors[state]);
        balls.color(index * BALLS + i, colors[state]);
        if (TIP_BALL[i] >= 0) balls.color(index * BALLS + TIP_BALL[i], colors[state]);
      }
    }
    // where it is drawn: side by side, the pelvis above the subject's slot and the lowest point
    // on the floor (walking turns into a treadmill; the fusion's world origin may be anywhere)
    if (mode === "world") off.set(0, 0, 0);
    else if (slot.everValid[0] && Number.isFinite(minZ)) off.set(-slot.origin[0], -index * SPACING_M - slot.origin[1], -minZ);
    else off.set(0, -index * SPACING_M, 0);
    // pass 2: the shapes
    for (let i = 0; i < SEG; i++) {
      const r = (segs?.[i]?.radius_m ?? DEFAULT_TIPS[i][1]) * 0.7;
      if (slot.everValid[i]) writeSegment(index, slot, i, r); // invalid now: held at its last pose, coloured invalid
      else {
        bones.hide(base + i);
        balls.hide(index * BALLS + i);
        if (TIP_BALL[i] >= 0) balls.hide(index * BALLS + TIP_BALL[i]);
      }
    }
    slot.colorIndex = index;
    slot.seq = sk ? String(sk.frame_sequence) : "";
    slot.offX = off.x; slot.offY = off.y; slot.offZ = off.z;
  }

  function writeSegment(index, slot, i, r) {
    const j = i * 3, inst = index * SEG + i;
    p.set(slot.origin[j] + off.x, slot.origin[j + 1] + off.y, slot.origin[j + 2] + off.z);
    tip.set(slot.tip[j] + off.x, slot.tip[j + 1] + off.y, slot.tip[j + 2] + off.z);
    dir.subVectors(tip, p);
    const len = dir.length();
    if (len > 1e-6) qs.setFromUnitVectors(Y, dir.multiplyScalar(1 / len));
    else qs.identity();
    bones.place(inst, p, qs, r, Math.max(len, 1e-6), r);
    const rb = r * 1.3;
    balls.place(index * BALLS + i, p, qs, rb, rb, rb);
    if (TIP_BALL[i] >= 0) balls.place(index * BALLS + TIP_BALL[i], tip, qs, rb, rb, rb);
  }

  /** Look at the row of subjects from the front (+x), a little from their left and above. */
  function fitCamera(n) {
    if (userMoved) return;
    const mid = mode === "world" ? 0 : (-(n - 1) * SPACING_M) / 2;
    const span = Math.max(2.0, n * SPACING_M + 1.4); // metres to fit across
    const tanHalf = Math.tan((camera.fov * Math.PI) / 360);
    const d = Math.max(span / (2 * tanHalf * camera.aspect), 2.9 / (2 * tanHalf)) + 0.5; // ≥ 2.9 m tall in view
    controls.target.set(0, mid, 0.9);
    grid.position.set(0, Math.round(mid), 0);
    camera.position.set(d * 0.93, mid + d * 0.22, 0.9 + d * 0.25);
    controls.update();
  }

  const api = {
    scene, camera,
    /** Update all subjects' instances; `subjects` is the ordered list of subject objects. */
    update(subjects) {
      const n = Math.min(subjects.length, MAX_SUBJECTS);
      if (n !== lastCount) {
        lastCount = n;
        bones.setCount(n * SEG);
        balls.setCount(n * BALLS);
        fitCamera(n);
        labelsDirty = true;
      }
      for (let k = 0; k < n; k++) setSubject(subjects[k], k);
      bones.commit();
      balls.commit();
    },
    /** Draw the current state (true: drawn). */
    render(subjects) {
      renderer.render(scene, camera);
      onFrameDrawn?.(performance.timeOrigin + performance.now());
      if (labelsDirty || (mode === "world" && performance.now() - labelsAt > 250)) drawLabels(subjects);
      return true;
    },
    renderer, // diagnostics
    webgl: renderer.capabilities.isWebGL2 ? "webgl2" : "webgl",
  };
  function drawLabels(subjects) {
      labelsDirty = false;
      labelsAt = performance.now();
      camera.updateMatrixWorld();
      // name tags above the subjects (not following the head: redrawn only when the view changes)
      const w = labels.width, hgt = labels.height;
      lctx.clearRect(0, 0, w, hgt);
      lctx.font = "600 12px system-ui, sans-serif";
      lctx.textAlign = "center";
      for (let k = 0; k < subjects.length && k < MAX_SUBJECTS; k++) {
        const slot = slots.get(subjects[k].id);
        if (!slot) continue;
        const top = (subjects[k].model?.height_m ?? 1.75) + 0.22;
        if (mode === "world" && slot.everValid[0]) proj.set(slot.origin[0], slot.origin[1], top);
        else proj.set(0, -slot.index * SPACING_M, top);
        proj.project(camera);
        if (proj.z >= 1) continue;
        const x = (proj.x * 0.5 + 0.5) * w, y = (-proj.y * 0.5 + 0.5) * hgt;
        const text = slot.name ?? (slot.name = `S${subjects[k].id}`);
        lctx.fillStyle = "rgba(255,255,255,0.85)";
        lctx.fillRect(x - 14, y - 13, 28, 16);
        lctx.fillStyle = "#17324d";
        lctx.fillText(text, x, y);
      }
  }
  return Object.assign(api, {
    resize() {
      const w = container.clientWidth, hgt = container.clientHeight;
      if (w === 0 || hgt === 0) return;
      renderer.setSize(w, hgt, false);
      labelsDirty = true;
      labels.width = w;
      labels.height = hgt;
      camera.aspect = w / hgt;
      camera.updateProjectionMatrix();
      if (lastCount > 0) fitCamera(lastCount);
    },
    setMode(m) {
      mode = m;
      userMoved = false;
      fitCamera(Math.max(lastCount, 1));
    },
    resetView() {
      userMoved = false;
      fitCamera(Math.max(lastCount, 1));
      onNeedRender();
    },
    /** The test hook's view: what is set on the three.js instances, in our world frame. */
    segment(id, i) {
      const slot = slots.get(id);
      if (!slot || i < 0 || i >= SEG) return null;
      // read back from the vertex buffer: the centres of the prism's two end rings
      const inst = slot.index * SEG + i;
      const o = bones.ringCentre(inst, 0, [0, 0, 0]), t = bones.ringCentre(inst, 1, [0, 0, 0]);
      const ox = slot.offX ?? 0, oy = slot.offY ?? 0, oz = slot.offZ ?? 0;
      return {
        origin: [o[0] - ox, o[1] - oy, o[2] - oz],
        tip: [t[0] - ox, t[1] - oy, t[2] - oz],
        color: slot.state[i],
        frame_sequence: slot.seq,
      };
    },
  });
}
