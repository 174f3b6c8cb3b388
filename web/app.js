// The page: the live frame as background, a sphere and a box on the ground lit
// by the estimate (sun as a shadow-casting directional light, ambient SH as a
// LightProbe), merged by differential rendering; an overlay with the light.
// URL parameters: freeze=1 stops after the first complete picture (tests);
// need=sun waits for an estimate with a sun for it, min_confidence=C for one
// at least that confident.
import * as THREE from 'three';
import { ProbelessClient, irradianceFromSh } from './probeless-client.js';
import { DifferentialRenderer, cameraFromScene, meshFromScene } from './mixed-reality.js';

const params = new URLSearchParams(location.search);
const freeze = params.get('freeze') === '1';
const needSun = params.get('need') === 'sun';
const minConfidence = Number(params.get('min_confidence') ?? 0);
const state = { ready: false, illum: null, scene: null, frameIndex: null, error: null, placed: null };
window.probeless = state;

const canvas = document.getElementById('view');
const renderer = new THREE.WebGLRenderer({ canvas, antialias: false, preserveDrawingBuffer: true });
renderer.setPixelRatio(1);
renderer.outputColorSpace = THREE.LinearSRGBColorSpace;  // the composite encodes with the camera's response
renderer.toneMapping = THREE.NoToneMapping;
renderer.shadowMap.enabled = true;
renderer.shadowMap.type = THREE.PCFShadowMap;  // percentage-closer filtering, radius below

const scene3 = new THREE.Scene();
const probe = new THREE.LightProbe();
const sun = new THREE.DirectionalLight(0xffffff, 0);
sun.castShadow = true;
sun.shadow.mapSize.set(2048, 2048);
sun.shadow.radius = 3;
sun.shadow.bias = -0.0005;
sun.shadow.normalBias = 0.02;
Object.assign(sun.shadow.camera, { left: -4, right: 4, top: 4, bottom: -4, near: 0.1, far: 60 });
scene3.add(probe, sun, sun.target);

function lambert(r, g, b) {
  const m = new THREE.MeshLambertMaterial();
  m.color.setRGB(r, g, b, THREE.LinearSRGBColorSpace);
  return m;
}
const sphere = new THREE.Mesh(new THREE.SphereGeometry(0.3, 96, 64), lambert(0.5, 0.5, 0.5));
const box = new THREE.Mesh(new THREE.BoxGeometry(0.5, 0.5, 0.5), lambert(0.55, 0.25, 0.2));
for (const o of [sphere, box]) {
  o.castShadow = true;
  o.receiveShadow = true;
}

let camera = null, realMesh = null, diff = null, frameTexture = null, frameBlob = null;
const loader = new THREE.TextureLoader();

function loadTexture(url) {
  return new Promise((resolve, reject) => loader.load(url, resolve, undefined, () => reject(new Error(url))));
}

// Places the objects on the ground where the camera ray through image point
// (fx, fy) meets the real mesh: the sphere there, the box 1.2 m to its right.
function placeObjects(scene) {
  const ray = new THREE.Raycaster();
  ray.setFromCamera(new THREE.Vector2(2 * 0.42 - 1, 1 - 2 * 0.72), camera);
  const hit = ray.intersectObject(realMesh)[0];
  if (!hit) throw new Error('no ground under the chosen image point');
  const p = hit.point;
  const right = new THREE.Vector3().setFromMatrixColumn(camera.matrixWorld, 0).setY(0).normalize();
  sphere.position.set(p.x, p.y + 0.3, p.z);
  box.position.copy(p).addScaledVector(right, 1.2).setY(p.y + 0.25);
  scene3.add(sphere, box);
  state.placed = { ground: p.toArray(), sphere: { center: sphere.position.toArray(), radius: 0.3 }, box: box.position.toArray() };
}

async function loadScene() {
  for (;;) {
    const res = await fetch('/scene.json?frame=yup');
    if (res.ok) return res.json();
    await new Promise((r) => setTimeout(r, 500));
  }
}

async function loadFrame(index) {
  const res = await fetch(`/frame.jpg?n=${index}`);
  if (!res.ok) return;
  frameBlob = await res.blob();
  const url = URL.createObjectURL(frameBlob);
  const tex = await loadTexture(url);
  URL.revokeObjectURL(url);
  tex.colorSpace = THREE.NoColorSpace;  // raw encoded values: the composite decodes them
  tex.magFilter = tex.minFilter = THREE.NearestFilter;
  tex.generateMipmaps = false;
  if (frameTexture) frameTexture.dispose();
  frameTexture = tex;
}

function applyLight(il) {
  probe.sh.fromArray(il.shAmbient.coefficients);  // radiance SH: LightProbe convolves them itself
  probe.intensity = 1;
  const E = il.sunIrradiance;
  const m = Math.max(...E, 0);
  sun.intensity = m;  // color x intensity = E_sun_perp (camera units)
  if (m > 0) sun.color.setRGB(E[0] / m, E[1] / m, E[2] / m, THREE.LinearSRGBColorSpace);
  sun.target.position.copy(sphere.position);
  sun.position.copy(sphere.position).addScaledVector(new THREE.Vector3(...il.sunDirection), 20);
}

function swatch(el, rgb) {
  const m = Math.max(...rgb, 1e-9);
  el.style.background = `rgb(${rgb.map((v) => Math.round((255 * v) / m)).join(',')})`;
}

function showOverlay(il) {
  document.getElementById('status').textContent = il.valid ? 'estimate' : `no estimate: ${il.reason}`;
  document.getElementById('sun').textContent =
    `az ${il.sunAzimuthDeg?.toFixed(1)}°, el ${il.sunElevationDeg?.toFixed(1)}°` + (il.sunPresent === false ? ' (no sun)' : '');
  swatch(document.getElementById('sun-colour'), il.sunIrradiance);
  swatch(document.getElementById('sky-colour'), il.skyIrradiance);
  document.getElementById('model').textContent = il.model;
  document.getElementById('confidence').textContent = il.confidence.toFixed(2);
  const age = document.getElementById('age');
  age.textContent = il.stale ? `stale, evidence ${il.ageS.toFixed(1)} s old` : 'fresh';
  age.className = il.stale ? 'stale' : '';
}

function draw() {
  if (!camera || !frameTexture || !state.illum) return;
  diff.render(scene3, camera, realMesh, [sphere, box], frameTexture);
}

// For tests and inspection.
state.masks = () => diff.readMasks(state.scene.image.width, state.scene.image.height);
state.project = (p) => {
  const v = new THREE.Vector3(...p).project(camera);
  return [((v.x + 1) / 2) * state.scene.image.width - 0.5, ((1 - v.y) / 2) * state.scene.image.height - 0.5];
};
state.frameJpegBase64 = async () => {
  const bytes = new Uint8Array(await frameBlob.arrayBuffer());
  let s = '';
  for (const b of bytes) s += String.fromCharCode(b);
  return btoa(s);
};
state.irradiance = (n) => irradianceFromSh(state.illum.shAmbient.coefficients, n);

// Loads (or reloads) the scene: mesh, albedo and camera. The albedo belongs to
// the light it was estimated under, so it is fetched after that light arrived.
async function setUpScene() {
  const scene = await loadScene();
  const albedo = await loadTexture(scene.albedo);
  if (realMesh) {
    scene3.remove(realMesh);
    realMesh.geometry.dispose();
  }
  state.scene = scene;
  const { width: W, height: H } = scene.image;
  if (!diff) {
    renderer.setSize(W, H, false);
    canvas.style.width = `${W}px`;
    canvas.style.height = `${H}px`;
    diff = new DifferentialRenderer(renderer, W, H, scene.response);
  }
  camera = cameraFromScene(scene);
  realMesh = meshFromScene(scene, albedo);
  scene3.add(realMesh);
  if (!state.placed) placeObjects(scene);
}

const RESCENE_MS = 10000;  // live: fetch the scene (and its albedo) again this often

async function main() {
  const ws = `${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/ws`;
  const client = new ProbelessClient(ws, { frame: 'yup', smooth_s: freeze ? 0 : 2 });
  let busy = false;  // one frame at a time; ILLUMs arriving meanwhile are skipped
  let sceneAt = 0;
  client.addEventListener('illum', async (e) => {
    const il = e.detail;
    if (busy || (freeze && state.ready)) return;
    showOverlay(il);
    if (!il.valid || (needSun && !il.model.startsWith('sun_')) || il.confidence < minConfidence) return;
    busy = true;
    try {
      if (!state.scene || (!freeze && performance.now() - sceneAt > RESCENE_MS)) {
        await setUpScene();
        sceneAt = performance.now();
      }
      applyLight(il);
      await loadFrame(il.frameIndex);
      state.illum = il;
      state.frameIndex = il.frameIndex;
      draw();
      state.ready = true;
      if (freeze) client.close();
    } catch (err) {
      state.error = String(err);
    } finally {
      busy = false;
    }
  });
  client.addEventListener('servererror', (e) => (state.error = e.detail));
  client.connect();
}

main().catch((e) => {
  state.error = String(e);
  document.getElementById('status').textContent = `error: ${e}`;
});
