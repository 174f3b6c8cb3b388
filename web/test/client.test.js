// The protocol module under node, against a scripted WebSocket.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { ProbelessClient, parseIllum, irradianceFromSh, shBasis } from '../probeless-client.js';

class FakeSocket {
  static instances = [];
  constructor(url) {
    this.url = url;
    this.sent = [];
    this.readyState = 0;
    FakeSocket.instances.push(this);
  }
  open() {
    this.readyState = 1;
    this.onopen?.();
  }
  receive(obj) {
    this.onmessage?.({ data: typeof obj === 'string' ? obj : JSON.stringify(obj) });
  }
  send(text) {
    this.sent.push(JSON.parse(text));
  }
  close(code = 1006, reason = '') {
    this.readyState = 3;
    this.onclose?.({ code, reason });
  }
}

// A y-up environment: uniform sky radiance L above, sun E along s.
function illum({ L = 0.1, E = 0.8, s = [0, 0.6, 0.8] } = {}) {
  const ambient = new Array(27).fill(0);
  const total = new Array(27).fill(0);
  // Uniform upper hemisphere (y up): C00 = 2 pi L Y00, C(1,-1) (~y) = pi L Y1.
  for (let c = 0; c < 3; c++) {
    ambient[c] = 2 * Math.PI * L * 0.282095;
    ambient[3 + c] = Math.PI * L * 0.488603;
  }
  const y = shBasis(s);
  for (let i = 0; i < 27; i++) total[i] = ambient[i] + E * y[Math.floor(i / 3)];
  const sh = (coefficients, light) => ({ order: 2, frame: 'yup', light, coefficients });
  return {
    class: 'ILLUM', frame_index: 7, time: '2024-04-18T08:00:01.250Z', valid: true, model: 'sun_uniform_sky',
    frame: 'yup', sun_present: true, sun_above_horizon: true, primaryLightDirection: s,
    primaryLightIntensity: [E, E, E], sky_irradiance: [Math.PI * L, Math.PI * L, Math.PI * L],
    shadow_intensity: 0.5, sh_total: sh(total, 'sun+sky+ground'), sh_ambient: sh(ambient, 'sky+ground'),
    sphericalHarmonicsCoefficients: ambient, confidence: 0.9, stale: false, age_s: 0, future_field: 1,
  };
}

test('irradiance from the SH: a uniform sky lights an up-facing surface with pi L', () => {
  const m = illum({ L: 0.1 });
  const up = irradianceFromSh(m.sh_ambient.coefficients, [0, 1, 0]);
  for (const e of up) assert.ok(Math.abs(e - Math.PI * 0.1) < 1e-5, `got ${e}`);
  const down = irradianceFromSh(m.sh_ambient.coefficients, [0, -1, 0]);
  for (const e of down) assert.ok(Math.abs(e) < 1e-5);
});

test('parseIllum types the fields and names a bad one', () => {
  const il = parseIllum(illum());
  assert.equal(il.frameIndex, 7);
  assert.equal(il.time.toISOString(), '2024-04-18T08:00:01.250Z');
  assert.equal(il.shAmbient.coefficients.length, 27);
  assert.ok(il.shAmbient.coefficients instanceof Float32Array);
  assert.deepEqual(il.sunDirection, [0, 0.6, 0.8]);
  const bad = illum();
  bad.sh_ambient.coefficients = [1, 2];
  assert.throws(() => parseIllum(bad), /sh_ambient/);
  assert.throws(() => parseIllum({ class: 'STATUS' }), /ILLUM/);
});

test('connects, watches with the options, delivers typed ILLUMs and errors', () => {
  FakeSocket.instances = [];
  const c = new ProbelessClient('ws://x/', { frame: 'yup', smooth_s: 2, WebSocketImpl: FakeSocket });
  const got = [];
  const errors = [];
  c.addEventListener('illum', (e) => got.push(e.detail));
  c.addEventListener('servererror', (e) => errors.push(e.detail));
  c.connect();
  const ws = FakeSocket.instances[0];
  ws.open();
  ws.receive({ class: 'VERSION', proto: '1.1', proto_major: 1, proto_minor: 1 });
  assert.deepEqual(ws.sent[0], { cmd: 'watch', enable: true, every: 1, frame: 'yup', smooth_s: 2 });
  ws.receive(illum());
  ws.receive({ class: 'ERROR', message: 'unknown key' });
  ws.receive({ class: 'SOMETHING_NEW' });
  assert.equal(got.length, 1);
  assert.equal(got[0].model, 'sun_uniform_sky');
  assert.deepEqual(errors, ['unknown key']);
  assert.equal(c.latest.frameIndex, 7);
  c.close();
});

test('refuses a server of another major version', () => {
  FakeSocket.instances = [];
  const c = new ProbelessClient('ws://x/', { WebSocketImpl: FakeSocket, reconnectMs: 10 });
  const errors = [];
  c.addEventListener('servererror', (e) => errors.push(e.detail));
  c.connect();
  FakeSocket.instances[0].open();
  FakeSocket.instances[0].receive({ class: 'VERSION', proto: '2.0', proto_major: 2, proto_minor: 0 });
  assert.match(errors[0], /protocol 2.0/);
  assert.equal(FakeSocket.instances[0].sent.length, 0);
});

test('reconnects after the server goes away, not after close()', async () => {
  FakeSocket.instances = [];
  const c = new ProbelessClient('ws://x/', { WebSocketImpl: FakeSocket, reconnectMs: 5 });
  const closes = [];
  c.addEventListener('close', (e) => closes.push(e.detail));
  c.connect();
  FakeSocket.instances[0].open();
  const poll = c.poll();
  FakeSocket.instances[0].close(1001, 'going away');
  await assert.rejects(poll, /closed/);
  await new Promise((r) => setTimeout(r, 30));
  assert.equal(FakeSocket.instances.length, 2);  // a new connection
  assert.equal(closes[0].reconnectInMs, 5);
  c.close();
  await new Promise((r) => setTimeout(r, 30));
  assert.equal(FakeSocket.instances.length, 2);  // none after close()
});
