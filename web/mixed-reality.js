// Differential rendering of virtual objects into the camera's frame, after
// Debevec (1998) as the X3D mixed-reality paper implements it:
//   L_final = L_camera + L_with - L_without        outside the virtual objects,
//   L_final = L_with                               where they cover the image,
// with L_with / L_without the real scene's mesh (albedo from probelessd)
// rendered under the estimated light with and without the virtual objects.
// Everything is in the camera's linear units; the camera's response decodes
// the frame and encodes the result.
import * as THREE from 'three';

// Decode/encode of the camera response (docs/protocol.md, SCENE "response").
const RESPONSE_GLSL = `
uniform int responseKind;  // 0 linear, 1 srgb, 2 gamma
uniform float responseGamma;
vec3 decodeResponse(vec3 v) {
  if (responseKind == 0) return v;
  if (responseKind == 2) return pow(v, vec3(responseGamma));
  return mix(v / 12.92, pow((v + 0.055) / 1.055, vec3(2.4)), step(vec3(0.04045), v));
}
vec3 encodeResponse(vec3 l) {
  l = clamp(l, 0.0, 1.0);
  if (responseKind == 0) return l;
  if (responseKind == 2) return pow(l, vec3(1.0 / responseGamma));
  return mix(l * 12.92, 1.055 * pow(l, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), l));
}`;

const COMPOSITE_FRAGMENT = `
precision highp float;
varying vec2 vUv;
uniform sampler2D tFrame, tWith, tWithout, tMask;
${RESPONSE_GLSL}
void main() {
  vec3 cam = decodeResponse(texture2D(tFrame, vUv).rgb);
  vec3 with_objects = texture2D(tWith, vUv).rgb;
  vec3 without = texture2D(tWithout, vUv).rgb;
  float covered = texture2D(tMask, vUv).r;
  vec3 L = covered > 0.5 ? with_objects : cam + with_objects - without;
  gl_FragColor = vec4(encodeResponse(L), 1.0);
}`;

const COMPOSITE_VERTEX = `
varying vec2 vUv;
void main() { vUv = uv; gl_Position = vec4(position.xy, 0.0, 1.0); }`;

const RESPONSE_KINDS = { linear: 0, srgb: 1, gamma: 2 };

// A three.js camera with the pinhole intrinsics and pose of the SCENE message
// (frame "yup"): OpenCV's camera (x right, y down, z forward) becomes three's
// (x right, y up, looking down -z).
export function cameraFromScene(scene, near = 0.05, far = 200) {
  const { fx, fy, cx, cy } = scene.camera;
  const { width: W, height: H } = scene.image;
  const cam = new THREE.PerspectiveCamera();
  cam.matrixAutoUpdate = false;
  const R = scene.R_world_from_camera;
  const col = (j, s) => new THREE.Vector3(s * R[0][j], s * R[1][j], s * R[2][j]);
  cam.matrix.makeBasis(col(0, 1), col(1, -1), col(2, -1));
  cam.matrix.setPosition(...scene.camera_position);
  cam.matrixWorldNeedsUpdate = true;
  cam.updateMatrixWorld(true);
  // Pixel centres at integer coordinates: u = fx X / Z + cx  ->  x_ndc = 2 (u + 0.5) / W - 1.
  cam.projectionMatrix.set(
    (2 * fx) / W, 0, 1 - (2 * (cx + 0.5)) / W, 0,
    0, (2 * fy) / H, (2 * (cy + 0.5)) / H - 1, 0,
    0, 0, -(far + near) / (far - near), (-2 * far * near) / (far - near),
    0, 0, -1, 0);
  cam.projectionMatrixInverse.copy(cam.projectionMatrix).invert();
  return cam;
}

// The real scene's mesh from the SCENE message, textured with its albedo.
export function meshFromScene(scene, albedoTexture) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(scene.positions, 3));
  g.setAttribute('normal', new THREE.Float32BufferAttribute(scene.normals, 3));
  // Image v grows downwards; the texture's origin is its bottom row.
  const uv = Float32Array.from(scene.uv, (t, i) => (i % 2 ? 1 - t : t));
  g.setAttribute('uv', new THREE.BufferAttribute(uv, 2));
  g.setIndex(scene.indices);
  albedoTexture.colorSpace = THREE.SRGBColorSpace;
  // The PNG holds albedo / albedo_scale (the albedo may exceed 1, see docs/protocol.md).
  const material = new THREE.MeshLambertMaterial({ map: albedoTexture });
  const k = scene.albedo_scale ?? 1;
  material.color.setRGB(k, k, k, THREE.LinearSRGBColorSpace);
  const mesh = new THREE.Mesh(g, material);
  mesh.castShadow = true;
  mesh.receiveShadow = true;
  return mesh;
}

export class DifferentialRenderer {
  constructor(renderer, width, height, response) {
    this.renderer = renderer;
    const opts = { type: THREE.HalfFloatType, depthBuffer: true };
    this.rtWith = new THREE.WebGLRenderTarget(width, height, opts);
    this.rtWithout = new THREE.WebGLRenderTarget(width, height, opts);
    this.rtMask = new THREE.WebGLRenderTarget(width, height, { type: THREE.UnsignedByteType });
    this.maskMaterial = new THREE.MeshBasicMaterial({ color: 0xffffff });
    this.depthOnly = new THREE.MeshBasicMaterial({ colorWrite: false });
    this.composite = new THREE.ShaderMaterial({
      vertexShader: COMPOSITE_VERTEX,
      fragmentShader: COMPOSITE_FRAGMENT,
      uniforms: {
        tFrame: { value: null },
        tWith: { value: this.rtWith.texture },
        tWithout: { value: this.rtWithout.texture },
        tMask: { value: this.rtMask.texture },
        responseKind: { value: RESPONSE_KINDS[response.kind] ?? 1 },
        responseGamma: { value: response.gamma ?? 2.2 },
      },
      depthTest: false,
      depthWrite: false,
    });
    this.quadScene = new THREE.Scene();
    this.quadScene.add(new THREE.Mesh(new THREE.PlaneGeometry(2, 2), this.composite));
    this.quadCamera = new THREE.OrthographicCamera(-1, 1, 1, -1, 0, 1);
  }

  // scene holds the lights, realMesh and the virtual objects; frameTexture is
  // the camera image (raw encoded values, NoColorSpace).
  render(scene, camera, realMesh, virtualObjects, frameTexture) {
    const r = this.renderer;
    const realMaterial = realMesh.material;
    r.setClearColor(0x000000, 0);
    r.shadowMap.autoUpdate = false;

    for (const o of virtualObjects) o.visible = true;
    r.shadowMap.needsUpdate = true;
    r.setRenderTarget(this.rtWith);
    r.clear();
    r.render(scene, camera);

    for (const o of virtualObjects) o.visible = false;
    r.shadowMap.needsUpdate = true;
    r.setRenderTarget(this.rtWithout);
    r.clear();
    r.render(scene, camera);

    // Where the virtual objects cover the image (the real mesh still hides them).
    for (const o of virtualObjects) o.visible = true;
    realMesh.material = this.depthOnly;
    scene.overrideMaterial = null;
    const saved = virtualObjects.map((o) => o.material);
    virtualObjects.forEach((o) => (o.material = this.maskMaterial));
    r.setRenderTarget(this.rtMask);
    r.clear();
    r.render(scene, camera);
    virtualObjects.forEach((o, i) => (o.material = saved[i]));
    realMesh.material = realMaterial;

    this.composite.uniforms.tFrame.value = frameTexture;
    r.setRenderTarget(null);
    r.clear();
    r.render(this.quadScene, this.quadCamera);
  }

  // For inspection: the mask and the shadow's depth (L_without - L_with) /
  // L_without in luminance, arrays of width x height, rows from the top.
  readMasks(width, height) {
    const r = this.renderer;
    const mask = new Uint8Array(width * height * 4);
    r.readRenderTargetPixels(this.rtMask, 0, 0, width, height, mask);
    const a = new Uint16Array(width * height * 4), b = new Uint16Array(width * height * 4);
    r.readRenderTargetPixels(this.rtWith, 0, 0, width, height, a);
    r.readRenderTargetPixels(this.rtWithout, 0, 0, width, height, b);
    const half = THREE.DataUtils.fromHalfFloat;
    const covered = new Uint8Array(width * height), shadow = new Float32Array(width * height);
    for (let y = 0; y < height; y++)
      for (let x = 0; x < width; x++) {
        const src = ((height - 1 - y) * width + x) * 4;
        covered[y * width + x] = mask[src] > 127 ? 1 : 0;
        let d = 0, base = 0;
        for (let c = 0; c < 3; c++) {
          const w = [0.2126, 0.7152, 0.0722][c];
          d += w * (half(b[src + c]) - half(a[src + c]));
          base += w * half(b[src + c]);
        }
        shadow[y * width + x] = base > 0 ? d / base : 0;
      }
    return { covered: Array.from(covered), shadow: Array.from(shadow) };
  }
}
