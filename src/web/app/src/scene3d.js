// The 3D scene: lights, floor grid, axes and the two batches (segments and joint balls) of all
// subjects.
import * as THREE from "three";
import { Batch, prismTemplate, ballTemplate } from "./batch.js";

export const SEG = 15;
export const END_SEGMENTS = [2, 5, 8, 11, 14]; // head, hands, feet: a ball at their tips too
export const BALLS = SEG + END_SEGMENTS.length;
export const MAX_SUBJECTS = 64;
export const BACKGROUND = "#eef1f5";

export function buildScene() {
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(BACKGROUND);
  scene.add(new THREE.HemisphereLight("#ffffff", "#8a8f99", 2.2));
  const sun = new THREE.DirectionalLight("#ffffff", 1.6);
  sun.position.set(3, -2, 6);
  scene.add(sun);
  const grid = new THREE.GridHelper(20, 20, "#9aa3b0", "#c9d0da"); // 1 m squares
  grid.rotation.x = Math.PI / 2; // GridHelper lies in x–z; our floor is x–y
  scene.add(grid);
  const axes = new THREE.AxesHelper(0.3); // x red (forward), y green (left), z blue (up)
  scene.add(axes);
  const material = new THREE.MeshLambertMaterial({ color: "#ffffff", vertexColors: true });
  const bones = new Batch(prismTemplate(6), MAX_SUBJECTS * SEG, material);
  const balls = new Batch(ballTemplate(), MAX_SUBJECTS * BALLS, material);
  scene.add(bones.mesh, balls.mesh);
  return { scene, grid, axes, bones, balls };
}

/**
 * No MSAA and an opaque canvas: with software GL (SwiftShader) both cost more than the whole
 * scene (antialias on for a real GPU with ?aa=1).
 */
export function makeRenderer(canvas, { antialias, pixelRatio }) {
  const renderer = new THREE.WebGLRenderer({ canvas, antialias, alpha: false, stencil: false, powerPreference: "high-performance" });
  renderer.setPixelRatio(pixelRatio);
  return renderer;
}
