// The live 3D view: every segment of every subject is a copy of a unit prism (from its origin
// world_p_segment to its tip world_p_segment + world_R_segment·tip_in_segment) with a ball at
// each joint, all subjects in two draw calls (batch.js). Per frame only vertex positions (and
// colours when a segment changes state) are rewritten: no allocation in the frame path.
import * as THREE from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";
import { Batch, prismTemplate, ballTemplate } from "./batch.js";

export const VALIDITY = ["measured", "inferred", "stale", "invalid"];
export const VALIDITY_COLOR = { measured: "#2fa866", inferred: "#9a86d6", stale: "#f0a431", invalid: "#d9473f" };
const SEG = 15;
// A ball at every segment origin (the joints) and at the tips of the end segments.
const END_SEGMENTS = [2, 5, 8, 11, 14]; // head, hands, feet
const TIP_BALL = new Int8Array(SEG).fill(-1);
END_SEGMENTS.forEach((s, k) => (TIP_BALL[s] = SEG + k));
const BALLS = SEG + END_SEGMENTS.length;
const MAX_SUBJECTS = 64;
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

export function createAvatar(container, { onNeedRender }) {
  // No MSAA and an opaque canvas: with software GL (SwiftShader) both cost more than the whole
  // scene; ?aa=1 turns antialiasing on for a real GPU.
  const renderer = new THREE.WebGLRenderer({ antialias: /[?&]aa=1/.test(location.search), alpha: false, stencil: false, powerPreference: "high-performance" });
  const pr = Number(new URLSearchParams(location.search).get("pr")) || Math.min(window.devicePixelRatio || 1, 1.5);
  renderer.setPixelRatio(pr);
  container.append(renderer.domElement);
  renderer.domElement.dataset.testid = "avatar-canvas";

  const scene = new THREE.Scene();
  scene.background = new THREE.Color("#eef1f5");
  const camera = new THREE.PerspectiveCamera(40, 1, 0.05, 200);
  camera.up.set(0, 0, 1); // our world is z up, x forward, y left
  camera.position.set(4.2, -2.6, 1.9);
  let userMoved = false; // once the user orbits, the camera is no longer re-fitted to the row
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.set(0, 0, 0.9);
  controls.enableDamping = false;
  controls.addEventListener("start", () => (userMoved = true)); // the user's drag or wheel
  controls.addEventListener("change", () => onNeedRender());
  controls.update();

  scene.add(new THREE.HemisphereLight("#ffffff", "#8a8f99", 2.2));
  const sun = new THREE.DirectionalLight("#ffffff", 1.6);
  sun.position.set(3, -2, 6);
  scene.add(sun);

  const grid = new THREE.GridHelper(20, 40, "#9aa3b0", "#c9d0da");
  grid.rotation.x = Math.PI / 2; // GridHelper lies in x–z; our floor is x–y
  scene.add(grid);
  const axes = new THREE.AxesHelper(0.3); // x red (forward), y green (left), z blue (up)
  scene.add(axes);

  const material = new THREE.MeshLambertMaterial({ color: "#ffffff", vertexColors: true });
  const bones = new Batch(prismTemplate(8), MAX_SUBJECTS * SEG, material);
  const balls = new Batch(ballTemplate(), MAX_SUBJECTS * BALLS, material);
  scene.add(bones.mesh, balls.mesh);
  const dbgOff = new Set((new URLSearchParams(location.search).get("off3d") ?? "").split(","));
  grid.visible = axes.visible = !dbgOff.has("grid");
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
    if (mode === "world") off.set(0, 0, 0);
    else if (sk && sk.segments[0].valid) {
      // side by side: the pelvis above its slot on the floor (walking turns into a treadmill)
      const pp = sk.segments[0].world_p_segment;
      off.set(-pp.x, -index * SPACING_M - pp.y, 0);
    } else if (slot.offX !== undefined && slot.index === index) off.set(slot.offX, slot.offY, 0);
    else off.set(0, -index * SPACING_M, 0);
    for (let i = 0; i < SEG; i++) {
      const seg = sk?.segments[i];
      const model = segs?.[i];
      let state;
      if (!seg || !seg.valid) state = "invalid";
      else if (seg.stale) state = "stale";
      else if (model && model.sensor_id === 0) state = "inferred";
      else state = "measured";
      if (seg && seg.valid) {
        const t = model?.tip_in_segment ?? DEFAULT_TIPS[i][0];
        const r = model?.radius_m ?? DEFAULT_TIPS[i][1];
        const wp = seg.world_p_segment, wq = seg.world_r_segment;
        p.set(wp.x, wp.y, wp.z);
        q.set(wq.x, wq.y, wq.z, wq.w);
        if (q.lengthSq() < 1e-12) q.identity();
        else q.normalize();
        tip.set(t[0], t[1], t[2]).applyQuaternion(q).add(p);
        const j = i * 3;
        slot.origin[j] = p.x; slot.origin[j + 1] = p.y; slot.origin[j + 2] = p.z;
        slot.tip[j] = tip.x; slot.tip[j + 1] = tip.y; slot.tip[j + 2] = tip.z;
        slot.everValid[i] = true;
        writeSegment(index, slot, i, r * 0.7);
      } else if (!slot.everValid[i]) {
        bones.hide(base + i);
        balls.hide(index * BALLS + i);
        if (TIP_BALL[i] >= 0) balls.hide(index * BALLS + TIP_BALL[i]);
      } else {
        // invalid now: hold the last pose drawn (re-offset in case the row changed), coloured invalid
        const r = model?.radius_m ?? DEFAULT_TIPS[i][1];
        writeSegment(index, slot, i, r * 0.7);
      }
      if (slot.state[i] !== state || slot.colorIndex !== index) {
        slot.state[i] = state;
        bones.color(base + i, colors[state]);
        balls.color(index * BALLS + i, colors[state]);
        if (TIP_BALL[i] >= 0) balls.color(index * BALLS + TIP_BALL[i], colors[state]);
      }
    }
    slot.colorIndex = index;
    slot.seq = sk ? String(sk.frame_sequence) : "";
    slot.offX = off.x; slot.offY = off.y;
  }

  function writeSegment(index, slot, i, r) {
    const j = i * 3, inst = index * SEG + i;
    p.set(slot.origin[j] + off.x, slot.origin[j + 1] + off.y, slot.origin[j + 2]);
    tip.set(slot.tip[j] + off.x, slot.tip[j + 1] + off.y, slot.tip[j + 2]);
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
    const d = Math.max(span / (2 * tanHalf * camera.aspect), 2.1 / (2 * tanHalf)) + 0.5;
    controls.target.set(0, mid, 0.85);
    grid.position.set(0, Math.round(mid), 0);
    camera.position.set(d * 0.93, mid + d * 0.22, 0.85 + d * 0.3);
    controls.update();
  }

  let lastCount = -1;
  return {
    renderer, scene, camera,
    /** Update all subjects' instances; `subjects` is the ordered list of subject objects. */
    update(subjects) {
      const n = Math.min(subjects.length, MAX_SUBJECTS);
      if (n !== lastCount) {
        lastCount = n;
        bones.setCount(n * SEG);
        balls.setCount(n * BALLS);
        fitCamera(n);
      }
      for (let k = 0; k < n; k++) setSubject(subjects[k], k);
      bones.commit();
      balls.commit();
    },
    render(subjects) {
      renderer.render(scene, camera);
      // name tags above the heads
      const w = labels.width, hgt = labels.height;
      lctx.clearRect(0, 0, w, hgt);
      lctx.font = "600 12px system-ui, sans-serif";
      lctx.textAlign = "center";
      for (let k = 0; k < subjects.length && k < MAX_SUBJECTS; k++) {
        const slot = slots.get(subjects[k].id);
        if (!slot) continue;
        if (slot.everValid[2]) proj.set(slot.tip[6] + slot.offX, slot.tip[7] + slot.offY, slot.tip[8] + 0.12);
        else proj.set(slot.offX, slot.offY, 2.0);
        proj.project(camera);
        if (proj.z >= 1) continue;
        const x = (proj.x * 0.5 + 0.5) * w, y = (-proj.y * 0.5 + 0.5) * hgt;
        const text = slot.name ?? (slot.name = `S${subjects[k].id}`);
        lctx.fillStyle = "rgba(255,255,255,0.85)";
        lctx.fillRect(x - 14, y - 13, 28, 16);
        lctx.fillStyle = "#17324d";
        lctx.fillText(text, x, y);
      }
    },
    resize() {
      const w = container.clientWidth, hgt = container.clientHeight;
      if (w === 0 || hgt === 0) return;
      renderer.setSize(w, hgt, true);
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
      const ox = slot.offX ?? 0, oy = slot.offY ?? 0;
      return {
        origin: [o[0] - ox, o[1] - oy, o[2]],
        tip: [t[0] - ox, t[1] - oy, t[2]],
        color: slot.state[i],
        frame_sequence: slot.seq,
      };
    },
    webgl: renderer.capabilities.isWebGL2 ? "webgl2" : "webgl",
  };
}
