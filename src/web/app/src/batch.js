// Many copies of one small shape in a single, non-instanced BufferGeometry whose vertices are
// transformed on the CPU. With software GL (SwiftShader, headless Chromium) every instance of
// an InstancedMesh costs like a draw call of its own (~0.1 ms on a loaded 2-core machine: 350
// instances ≈ 30 ms a frame); one draw of a few thousand CPU-placed vertices costs ~1 ms.
import * as THREE from "three";

/** Template: an open prism along +y from y=0 (ring 0) to y=1 (ring 1), radius 1, smooth normals. */
export function prismTemplate(sides) {
  const pos = [], nrm = [], idx = [];
  for (let ring = 0; ring < 2; ring++)
    for (let k = 0; k <= sides; k++) {
      const a = (k / sides) * Math.PI * 2;
      pos.push(Math.cos(a), ring, Math.sin(a));
      nrm.push(Math.cos(a), 0, Math.sin(a));
    }
  const row = sides + 1;
  for (let k = 0; k < sides; k++) idx.push(k, k + row, k + 1, k + 1, k + row, k + row + 1);
  return { pos: new Float32Array(pos), nrm: new Float32Array(nrm), idx, ringSize: row };
}

/** Template: an icosahedron of radius 1 (12 vertices, smooth normals). */
export function ballTemplate() {
  const g = new THREE.IcosahedronGeometry(1, 0);
  const merged = mergeByPosition(g);
  g.dispose();
  return merged;
}

function mergeByPosition(g) {
  const p = g.attributes.position.array, map = new Map(), pos = [], idx = [];
  for (let i = 0; i < p.length; i += 3) {
    const key = `${p[i].toFixed(4)},${p[i + 1].toFixed(4)},${p[i + 2].toFixed(4)}`;
    let j = map.get(key);
    if (j === undefined) {
      j = pos.length / 3;
      map.set(key, j);
      pos.push(p[i], p[i + 1], p[i + 2]);
    }
    idx.push(j);
  }
  return { pos: new Float32Array(pos), nrm: new Float32Array(pos), idx, ringSize: 0 };
}

export class Batch {
  constructor(template, capacity, material) {
    this.t = template;
    this.nv = template.pos.length / 3;
    this.ni = template.idx.length;
    this.capacity = capacity;
    const n = capacity * this.nv;
    this.pos = new Float32Array(n * 3);
    this.nrm = new Float32Array(n * 3);
    this.col = new Float32Array(n * 3);
    const index = n > 65535 ? new Uint32Array(capacity * this.ni) : new Uint16Array(capacity * this.ni);
    for (let k = 0; k < capacity; k++)
      for (let i = 0; i < this.ni; i++) index[k * this.ni + i] = template.idx[i] + k * this.nv;
    const geom = new THREE.BufferGeometry();
    this.posAttr = new THREE.BufferAttribute(this.pos, 3).setUsage(THREE.DynamicDrawUsage);
    this.nrmAttr = new THREE.BufferAttribute(this.nrm, 3).setUsage(THREE.DynamicDrawUsage);
    this.colAttr = new THREE.BufferAttribute(this.col, 3).setUsage(THREE.DynamicDrawUsage);
    geom.setAttribute("position", this.posAttr);
    geom.setAttribute("normal", this.nrmAttr);
    geom.setAttribute("color", this.colAttr);
    geom.setIndex(new THREE.BufferAttribute(index, 1));
    geom.setDrawRange(0, 0);
    this.geometry = geom;
    this.mesh = new THREE.Mesh(geom, material);
    this.mesh.frustumCulled = false;
    this.used = 0;
  }

  /** Draw the first `count` copies. */
  setCount(count) {
    this.used = Math.min(count, this.capacity);
    this.geometry.setDrawRange(0, this.used * this.ni);
  }

  /**
   * Copy k: vertex v → p + R(q)·diag(sx, sy, sz)·v, normal → R(q)·n (exact for the prism's
   * radial normals with sx = sz and for the ball with sx = sy = sz).
   */
  place(k, p, q, sx, sy, sz) {
    const x = q.x, y = q.y, z = q.z, w = q.w;
    const r00 = 1 - 2 * (y * y + z * z), r01 = 2 * (x * y - z * w), r02 = 2 * (x * z + y * w);
    const r10 = 2 * (x * y + z * w), r11 = 1 - 2 * (x * x + z * z), r12 = 2 * (y * z - x * w);
    const r20 = 2 * (x * z - y * w), r21 = 2 * (y * z + x * w), r22 = 1 - 2 * (x * x + y * y);
    const tp = this.t.pos, tn = this.t.nrm, o = k * this.nv * 3, P = this.pos, N = this.nrm;
    for (let i = 0, n = this.nv * 3; i < n; i += 3) {
      const vx = tp[i] * sx, vy = tp[i + 1] * sy, vz = tp[i + 2] * sz;
      P[o + i] = p.x + r00 * vx + r01 * vy + r02 * vz;
      P[o + i + 1] = p.y + r10 * vx + r11 * vy + r12 * vz;
      P[o + i + 2] = p.z + r20 * vx + r21 * vy + r22 * vz;
      const nx = tn[i], ny = tn[i + 1], nz = tn[i + 2];
      N[o + i] = r00 * nx + r01 * ny + r02 * nz;
      N[o + i + 1] = r10 * nx + r11 * ny + r12 * nz;
      N[o + i + 2] = r20 * nx + r21 * ny + r22 * nz;
    }
    this.dirty = true;
  }

  hide(k) {
    this.pos.fill(0, k * this.nv * 3, (k + 1) * this.nv * 3);
    this.dirty = true;
  }

  color(k, c) {
    const o = k * this.nv * 3;
    for (let i = 0; i < this.nv; i++) {
      this.col[o + i * 3] = c.r;
      this.col[o + i * 3 + 1] = c.g;
      this.col[o + i * 3 + 2] = c.b;
    }
    this.colorsDirty = true;
  }

  /** Centre of ring `ring` (0 = origin, 1 = tip) of prism copy k, as set in the geometry. */
  ringCentre(k, ring, out) {
    const n = this.t.ringSize - 1, o = (k * this.nv + ring * this.t.ringSize) * 3; // last ring vertex repeats the first
    let x = 0, y = 0, z = 0;
    for (let i = 0; i < n; i++) {
      x += this.pos[o + i * 3];
      y += this.pos[o + i * 3 + 1];
      z += this.pos[o + i * 3 + 2];
    }
    out[0] = x / n; out[1] = y / n; out[2] = z / n;
    return out;
  }

  /** Upload what changed (only the used part). */
  commit() {
    const n = this.used * this.nv * 3;
    if (this.dirty) {
      for (const a of [this.posAttr, this.nrmAttr]) {
        a.clearUpdateRanges();
        a.addUpdateRange(0, n);
        a.needsUpdate = true;
      }
      this.dirty = false;
    }
    if (this.colorsDirty) {
      this.colAttr.clearUpdateRanges();
      this.colAttr.addUpdateRange(0, n);
      this.colAttr.needsUpdate = true;
      this.colorsDirty = false;
    }
  }
}
