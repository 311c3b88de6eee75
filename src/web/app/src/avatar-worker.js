// The render worker: draws the 3D view on the page's canvas (transferred as an OffscreenCanvas).
// With software GL, Chromium reads a WebGL frame back synchronously when it commits; here that
// wait blocks this worker, not the page's main thread (messages, curves, tables).
import * as THREE from "three";
import { buildScene, makeRenderer, applyCamera } from "./scene3d.js";

let renderer = null, s = null;
const camera = new THREE.PerspectiveCamera(40, 1, 0.05, 200);
camera.up.set(0, 0, 1);

function copyInto(batch, pos, nrm, col, count) {
  const n = count * batch.nv * 3;
  batch.pos.set(pos.subarray(0, n));
  batch.nrm.set(nrm.subarray(0, n));
  batch.dirty = true;
  if (col) {
    batch.col.set(col.subarray(0, n));
    batch.colorsDirty = true;
  }
  batch.setCount(count);
  batch.commit();
}

self.onmessage = (e) => {
  const m = e.data;
  try {
    if (m.type === "init") {
      renderer = makeRenderer(m.canvas, { antialias: m.antialias, pixelRatio: m.pixelRatio });
      renderer.setSize(m.width, m.height, false);
      s = buildScene();
      self.postMessage({ type: "ready", webgl: renderer.capabilities.isWebGL2 ? "webgl2" : "webgl" });
    } else if (m.type === "resize") {
      renderer.setPixelRatio(m.pixelRatio);
      renderer.setSize(m.width, m.height, false);
    } else if (m.type === "frame") {
      const t0 = performance.now();
      copyInto(s.bones, m.bonesPos, m.bonesNrm, m.colors ? m.bonesCol : null, m.bonesCount);
      copyInto(s.balls, m.ballsPos, m.ballsNrm, m.colors ? m.ballsCol : null, m.ballsCount);
      s.grid.position.y = m.gridY;
      applyCamera(camera, m.camera);
      renderer.render(s.scene, camera);
      const end = performance.timeOrigin + performance.now();
      const { bonesPos, bonesNrm, bonesCol, ballsPos, ballsNrm, ballsCol } = m;
      self.postMessage({ type: "done", id: m.id, endMs: end, workMs: performance.now() - t0, bonesPos, bonesNrm, bonesCol, ballsPos, ballsNrm, ballsCol },
        [bonesPos.buffer, bonesNrm.buffer, bonesCol.buffer, ballsPos.buffer, ballsNrm.buffer, ballsCol.buffer]);
    }
  } catch (err) {
    self.postMessage({ type: "error", message: String(err?.message ?? err) });
  }
};
