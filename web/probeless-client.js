// probeless protocol client for browsers (and node with a WebSocket class):
// connect, watch, typed ILLUM objects, reconnect. No dependencies.
//
//   const client = new ProbelessClient('ws://127.0.0.1:8080/', { frame: 'yup', smooth_s: 2 });
//   client.addEventListener('illum', (e) => use(e.detail));   // an Illumination (below)
//   client.connect();

export const PROTO_MAJOR = 1;

// Cosine-lobe factors of the bands, for irradiance from radiance SH.
const A_HAT = [Math.PI, (2 * Math.PI) / 3, Math.PI / 4];
const BAND = [0, 1, 1, 1, 2, 2, 2, 2, 2];

// The 9 real SH basis functions (no Condon-Shortley phase) at unit direction d,
// in the frame d is in (docs/protocol.md).
export function shBasis([x, y, z]) {
  return [
    0.282095,
    0.488603 * y,
    0.488603 * z,
    0.488603 * x,
    1.092548 * x * y,
    1.092548 * y * z,
    0.315392 * (3 * z * z - 1),
    1.092548 * x * z,
    0.546274 * (x * x - y * y),
  ];
}

// Irradiance [R, G, B] on a surface of unit normal n from 27 radiance SH
// coefficients (RGB interleaved): E(n) = sum_l A_l sum_m C_lm Y_lm(n).
export function irradianceFromSh(sh, n) {
  const y = shBasis(n);
  const e = [0, 0, 0];
  for (let i = 0; i < 9; i++) for (let c = 0; c < 3; c++) e[c] += A_HAT[BAND[i]] * sh[3 * i + c] * y[i];
  return e;
}

function vec3(v, what) {
  if (!Array.isArray(v) || v.length !== 3) throw new TypeError(`${what} must be an array of 3 numbers`);
  return v.map((x) => (x === null ? NaN : Number(x)));
}

function sh27(obj, what) {
  const c = obj && obj.coefficients;
  if (!Array.isArray(c) || c.length !== 27) throw new TypeError(`${what}.coefficients must have 27 numbers`);
  return { frame: obj.frame, coefficients: Float32Array.from(c, (x) => (x === null ? NaN : x)) };
}

// An ILLUM message as a typed object; throws TypeError naming a bad field.
export function parseIllum(m) {
  if (!m || m.class !== 'ILLUM') throw new TypeError('not an ILLUM message');
  return {
    frameIndex: m.frame_index,
    time: m.time ? new Date(m.time) : null,
    valid: Boolean(m.valid),
    reason: m.reason ?? '',
    model: m.model,
    frame: m.frame,
    sunPresent: m.sun_present, // true, false or null (unknown)
    sunAboveHorizon: Boolean(m.sun_above_horizon),
    sunDirection: vec3(m.primaryLightDirection, 'primaryLightDirection'),
    sunIrradiance: vec3(m.primaryLightIntensity, 'primaryLightIntensity'),
    sunAzimuthDeg: m.sun_azimuth_deg,
    sunElevationDeg: m.sun_elevation_deg,
    skyIrradiance: vec3(m.sky_irradiance, 'sky_irradiance'),
    groundRadiance: m.ground_radiance ? vec3(m.ground_radiance, 'ground_radiance') : [0, 0, 0],
    shadowIntensity: m.shadow_intensity,
    shAmbient: sh27(m.sh_ambient, 'sh_ambient'),
    shTotal: sh27(m.sh_total, 'sh_total'),
    confidence: m.confidence ?? 0,
    stale: Boolean(m.stale),
    ageS: m.age_s ?? 0,
    smoothS: m.smooth_s ?? 0,
  };
}

// Events: 'open', 'version' (detail: the VERSION object), 'watch', 'illum'
// (detail: parseIllum's object), 'status', 'servererror' (detail: message),
// 'close' (detail: { code, reason, reconnectInMs }).
export class ProbelessClient extends EventTarget {
  constructor(url, { frame = 'yup', every = 1, smooth_s = 0, reconnectMs = 1000, WebSocketImpl } = {}) {
    super();
    this.url = url;
    this.watch = { cmd: 'watch', enable: true, every, frame, smooth_s };
    this.reconnectMs = reconnectMs;
    this.WebSocketImpl = WebSocketImpl ?? globalThis.WebSocket;
    if (!this.WebSocketImpl) throw new TypeError('no WebSocket implementation (pass WebSocketImpl)');
    this.socket = null;
    this.closedByUser = false;
    this.latest = null;
    this.pendingPolls = [];
  }

  connect() {
    this.closedByUser = false;
    const ws = new this.WebSocketImpl(this.url);
    this.socket = ws;
    ws.onopen = () => this.dispatchEvent(new CustomEvent('open'));
    ws.onmessage = (e) => this.onMessage(e.data);
    ws.onclose = (e) => this.onClose(e);
    return this;
  }

  close() {
    this.closedByUser = true;
    if (this.socket) this.socket.close(1000, 'client done');
  }

  send(obj) {
    if (!this.socket || this.socket.readyState !== 1) throw new Error('not connected');
    this.socket.send(JSON.stringify(obj));
  }

  // The current estimate, asked for once (while watching, the next ILLUM).
  poll(frame = this.watch.frame) {
    return new Promise((resolve, reject) => {
      this.pendingPolls.push({ resolve, reject });
      this.send({ cmd: 'poll', frame });
    });
  }

  onMessage(text) {
    let m;
    try {
      m = JSON.parse(text);
    } catch {
      this.dispatchEvent(new CustomEvent('servererror', { detail: 'not JSON from the server' }));
      return;
    }
    switch (m.class) {
      case 'VERSION':
        if (m.proto_major !== PROTO_MAJOR) {
          this.dispatchEvent(new CustomEvent('servererror', { detail: `protocol ${m.proto} is not ${PROTO_MAJOR}.x` }));
          this.close();
          return;
        }
        this.dispatchEvent(new CustomEvent('version', { detail: m }));
        this.send(this.watch);
        break;
      case 'WATCH':
        this.dispatchEvent(new CustomEvent('watch', { detail: m }));
        break;
      case 'ILLUM': {
        const il = parseIllum(m);
        const poll = this.pendingPolls.shift(); // the next ILLUM is the current estimate
        if (poll) poll.resolve(il);
        this.latest = il;
        this.dispatchEvent(new CustomEvent('illum', { detail: il }));
        break;
      }
      case 'STATUS':
        this.dispatchEvent(new CustomEvent('status', { detail: m }));
        break;
      case 'ERROR':
        this.dispatchEvent(new CustomEvent('servererror', { detail: m.message }));
        break;
      default:
        break; // classes added by later minor versions are ignored
    }
  }

  onClose(e) {
    for (const p of this.pendingPolls.splice(0)) p.reject(new Error('connection closed'));
    const reconnectInMs = this.closedByUser ? null : this.reconnectMs;
    this.dispatchEvent(new CustomEvent('close', { detail: { code: e.code, reason: e.reason, reconnectInMs } }));
    if (reconnectInMs !== null) setTimeout(() => !this.closedByUser && this.connect(), reconnectInMs);
  }
}
