// The page in real Chromium (headless, SwiftShader WebGL) against probelessd
// replaying a recording: the screenshot's pixels are checked against what the
// published estimate predicts. Needs PROBELESSD (the daemon's path) and
// /usr/bin/chromium (or CHROMIUM); screenshots go to web/test-output/.
//
//   PROBELESSD=build/src/service/probelessd node --test web/test/browser.test.js
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { existsSync, mkdtempSync, mkdirSync, writeFileSync, readFileSync } from 'node:fs';
import { createServer } from 'node:net';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { irradianceFromSh, shBasis } from '../probeless-client.js';

const here = path.dirname(fileURLToPath(import.meta.url));
const webRoot = path.resolve(here, '..');
const repo = path.resolve(webRoot, '..');
const dataDir = process.env.PROBELESS_DATA ?? path.resolve(repo, '../shared/data');
const outDir = path.join(webRoot, 'test-output');
const daemon = process.env.PROBELESSD ?? path.join(repo, 'build/src/service/probelessd');
const browserPath = process.env.CHROMIUM ?? '/usr/bin/chromium';

const Y = ([r, g, b]) => 0.2126 * r + 0.7152 * g + 0.0722 * b;
const srgbDecode = (v) => (v <= 0.04045 ? v / 12.92 : ((v + 0.055) / 1.055) ** 2.4);
const LIN = Array.from({ length: 256 }, (_, i) => srgbDecode(i / 255));

function freePort() {
  return new Promise((resolve) => {
    const s = createServer().listen(0, '127.0.0.1', () => {
      const { port } = s.address();
      s.close(() => resolve(port));
    });
  });
}

async function startDaemon(recording) {
  const port = await freePort();
  const dir = mkdtempSync(path.join(tmpdir(), 'probeless-web-'));
  const config = path.join(dir, 'probeless.toml');
  writeFileSync(config, `[service]\nsocket = "${dir}/p.sock"\n[source]\nloop = true\n` +
    `[http]\nenabled = true\nbind = "127.0.0.1:${port}"\nweb_root = "${webRoot}"\n`);
  const child = spawn(daemon, ['--config', config, '--replay', path.join(dataDir, recording)], { stdio: ['ignore', 'ignore', 'pipe'] });
  let log = '';
  child.stderr.on('data', (d) => (log += d));
  for (let i = 0; i < 600; i++) {
    try {
      if ((await fetch(`http://127.0.0.1:${port}/`)).ok) return { child, port, log: () => log };
    } catch {}
    if (child.exitCode !== null) break;
    await new Promise((r) => setTimeout(r, 100));
  }
  child.kill('SIGTERM');
  throw new Error(`probelessd did not serve http on ${port}: ${log}`);
}

// Pixels of a PNG/JPEG (base64) as the browser decodes them, without colour conversion.
async function decodeInPage(page, base64, type) {
  const raw = await page.evaluate(async ({ base64, type }) => {
    const bytes = Uint8Array.from(atob(base64), (c) => c.charCodeAt(0));
    const bmp = await createImageBitmap(new Blob([bytes], { type }), { colorSpaceConversion: 'none', premultiplyAlpha: 'none' });
    const c = new OffscreenCanvas(bmp.width, bmp.height);
    const ctx = c.getContext('2d', { colorSpace: 'srgb' });
    ctx.drawImage(bmp, 0, 0);
    const d = ctx.getImageData(0, 0, bmp.width, bmp.height).data;
    let s = '';
    for (let i = 0; i < d.length; i += 4) s += String.fromCharCode(d[i], d[i + 1], d[i + 2]);
    return { w: bmp.width, h: bmp.height, rgb: btoa(s) };
  }, { base64, type });
  return { w: raw.w, h: raw.h, rgb: Uint8Array.from(Buffer.from(raw.rgb, 'base64')) };
}

function dilate(mask, w, h, r) {
  const out = new Uint8Array(mask.length);
  for (let y = 0; y < h; y++)
    for (let x = 0; x < w; x++) {
      if (!mask[y * w + x]) continue;
      for (let dy = -r; dy <= r; dy++)
        for (let dx = -r; dx <= r; dx++) {
          const yy = y + dy, xx = x + dx;
          if (yy >= 0 && yy < h && xx >= 0 && xx < w) out[yy * w + xx] = 1;
        }
    }
  return out;
}

const median = (a) => {
  const s = [...a].sort((p, q) => p - q);
  return s[Math.floor(s.length / 2)];
};

// Renders `recording` and measures the picture; returns the figures.
async function measure(browser, recording) {
  const d = await startDaemon(recording);
  try {
    const page = await browser.newPage({ viewport: { width: 800, height: 600 } });
    const consoleLines = [];
    page.on('console', (m) => consoleLines.push(m.text()));
    // The first estimate with a sun: the checks below compare the picture with
    // the estimate it was drawn from, whatever its confidence. (A confidence
    // floor would make the test wait for one particular frame of the looped
    // recording, which a late page can miss on every loop.)
    await page.goto(`http://127.0.0.1:${d.port}/?freeze=1&need=sun`);
    await page.waitForFunction(() => window.probeless && (window.probeless.ready || window.probeless.error), null, { timeout: 240000 });
    const err = await page.evaluate(() => window.probeless.error);
    assert.equal(err, null, `page error: ${err}\n${consoleLines.join('\n')}`);
    mkdirSync(outDir, { recursive: true });
    const shotFile = path.join(outDir, `${recording}.png`);
    await page.locator('#view').screenshot({ path: shotFile });
    await page.screenshot({ path: path.join(outDir, `${recording}-page.png`) });
    const shot = await decodeInPage(page, readFileSync(shotFile).toString('base64'), 'image/png');
    const frame = await decodeInPage(page, await page.evaluate(() => window.probeless.frameJpegBase64()), 'image/jpeg');
    const info = await page.evaluate(() => ({ illum: window.probeless.illum, placed: window.probeless.placed, image: window.probeless.scene.image }));
    const { covered, shadow } = await page.evaluate(() => window.probeless.masks());
    const { w, h } = shot;
    assert.equal(w, frame.w);
    assert.equal(h, frame.h);
    const il = info.illum;
    const sh = Object.values(il.shAmbient.coefficients);
    const s = il.sunDirection;
    const E = il.sunIrradiance;
    const lin = (img, i) => [LIN[img.rgb[3 * i]], LIN[img.rgb[3 * i + 1]], LIN[img.rgb[3 * i + 2]]];

    // 1. The virtual objects are there: the pixels they cover differ from the frame.
    let nCovered = 0, nChanged = 0;
    for (let i = 0; i < w * h; i++) {
      if (!covered[i]) continue;
      nCovered++;
      if ([0, 1, 2].some((c) => Math.abs(shot.rgb[3 * i + c] - frame.rgb[3 * i + c]) > 8)) nChanged++;
    }

    // 2. Far from the objects and their shadows the picture is the frame.
    const near = dilate(Uint8Array.from(covered.map((c, i) => c || shadow[i] > 1e-4)), w, h, 6);
    let nFar = 0, farWithin2 = 0, farMax = 0;
    for (let i = 0; i < w * h; i++) {
      if (near[i]) continue;
      nFar++;
      const dmax = Math.max(...[0, 1, 2].map((c) => Math.abs(shot.rgb[3 * i + c] - frame.rgb[3 * i + c])));
      farMax = Math.max(farMax, dmax);
      if (dmax <= 2) farWithin2++;
    }

    // 3. The virtual shadow on the up-facing ground: measured darkening of the
    // frame vs 1 - the sun's share of that surface's irradiance.
    const up = [0, 1, 0];
    const eAmbUp = irradianceFromSh(sh, up);
    const sunUp = Math.max(0, s[1]);
    const predictedShadow = Y(eAmbUp) / (Y(eAmbUp) + sunUp * Y(E));
    // The umbra: pixels whose rendered light the objects cut the most (within 5 % of the deepest share).
    const darkening = [];
    let deepest = 0;
    for (let i = 0; i < w * h; i++) if (!covered[i] && shadow[i] > deepest) deepest = shadow[i];
    for (let i = 0; i < w * h; i++) {
      if (covered[i] || shadow[i] < 0.95 * deepest) continue;
      const fy = Y(lin(frame, i));
      if (fy > 0.02) darkening.push(Y(lin(shot, i)) / fy);
    }
    const measuredShadow = median(darkening);

    // 4. The grey sphere: its sunlit vs shadowed side, against the SH + sun.
    const { center, radius } = info.placed.sphere;
    const camPos = await page.evaluate(() => window.probeless.scene.camera_position);
    const cands = [];
    for (let k = 0; k < 4000; k++) {
      const zz = 1 - (2 * k + 1) / 4000, rr = Math.sqrt(1 - zz * zz), ph = k * Math.PI * (3 - Math.sqrt(5));
      const n = [rr * Math.cos(ph), zz, rr * Math.sin(ph)];
      const p = n.map((v, c) => center[c] + radius * v);
      const toCam = camPos.map((v, c) => v - p[c]);
      const len = Math.hypot(...toCam);
      if ((n[0] * toCam[0] + n[1] * toCam[1] + n[2] * toCam[2]) / len > 0.25) cands.push({ n, p });
    }
    const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    // Median of the 3 x 3 pixels around a point; NaN unless all show the objects.
    const pixelY = async (p) => {
      const [u, v] = await page.evaluate((q) => window.probeless.project(q), p);
      const vals = [];
      for (let dy = -1; dy <= 1; dy++)
        for (let dx = -1; dx <= 1; dx++) {
          const i = (Math.round(v) + dy) * w + Math.round(u) + dx;
          if (!covered[i]) return NaN;
          vals.push(Y(lin(shot, i)));
        }
      return median(vals);
    };
    const seen = [];
    for (const c of cands) if (Number.isFinite(await pixelY(c.p))) seen.push(c);
    cands.length = 0;
    cands.push(...seen);
    const lit = cands.reduce((a, b) => (dot(b.n, s) > dot(a.n, s) ? b : a));
    const dark = cands.reduce((a, b) => (dot(b.n, s) < dot(a.n, s) ? b : a));
    const eLit = irradianceFromSh(sh, lit.n).map((e, c) => e + Math.max(0, dot(lit.n, s)) * E[c]);
    const eDark = irradianceFromSh(sh, dark.n).map((e, c) => e + Math.max(0, dot(dark.n, s)) * E[c]);
    const predictedSides = Y(eLit) / Y(eDark);
    const measuredSides = (await pixelY(lit.p)) / (await pixelY(dark.p));

    // 5. Up-facing irradiance of the virtual object (its top, albedo 0.5) vs the truth.
    const top = [center[0], center[1] + radius, center[2]];
    const eVirtualUp = (Math.PI * (await pixelY(top))) / 0.5;
    const truth = JSON.parse(readFileSync(path.join(dataDir, recording, 'truth.json'), 'utf8'));
    const K = truth.exposure.K * truth.exposure.per_frame_factor[0];
    const el = (truth.sun_elevation_deg * Math.PI) / 180;
    const eTrueUp = K * Y(truth.E_sun_perp_rgb.map((e, c) => (truth.sun_present ? e * Math.sin(el) : 0) + truth.E_sky_horizontal_rgb[c]));
    const eTotalPlusSun = Y(irradianceFromSh(Object.values(il.shTotal.coefficients), up)) + sunUp * Y(E);
    // What a real shadow leaves on open level ground, by the truth.
    const trueSunUp = truth.sun_present ? Math.sin(el) * Y(truth.E_sun_perp_rgb) : 0;
    const trueShadow = Y(truth.E_sky_horizontal_rgb) / (Y(truth.E_sky_horizontal_rgb) + trueSunUp);

    return {
      recording, frameIndex: il.frameIndex, model: il.model, confidence: il.confidence,
      nCovered, nChanged, nFar, farWithin2, farMax,
      umbraPixels: darkening.length, measuredShadow, predictedShadow, trueShadow,
      litNormalDotSun: dot(lit.n, s), darkNormalDotSun: dot(dark.n, s), measuredSides, predictedSides,
      eVirtualUp, eEstimatedUp: Y(eAmbUp) + sunUp * Y(E), eTrueUp, eTotalPlusSun,
      screenshot: shotFile,
    };
  } finally {
    d.child.kill('SIGTERM');
  }
}

// The shared recordings skip this test when absent, as the C++ tests do, except
// where PROBELESS_REQUIRE_SHARED=1 (then their absence fails it).
const sharedMissing =
  !existsSync(path.join(dataDir, 'courtyard-demo', 'recording.json')) && process.env.PROBELESS_REQUIRE_SHARED !== '1';

test('differential rendering in Chromium matches the estimate', {
  timeout: 900000,
  skip: sharedMissing ? `${dataDir} not present` : false,
}, async () => {
  const browser = await chromium.launch({
    executablePath: browserPath,
    args: ['--no-sandbox', '--disable-gpu', '--enable-unsafe-swiftshader', '--use-angle=swiftshader'],
  });
  try {
    const results = [];
    for (const rec of (process.env.PROBELESS_WEB_RECORDINGS ?? 'courtyard-demo,bright-horizon').split(',')) {
      const r = await measure(browser, rec);
      results.push(r);
      console.log(JSON.stringify(r));
      assert.ok(r.nCovered > 2000, `${rec}: the objects cover ${r.nCovered} pixels`);
      assert.ok(r.nChanged > 0.5 * r.nCovered, `${rec}: only ${r.nChanged} of ${r.nCovered} covered pixels changed`);
      assert.ok(r.nFar > 0.5 * 640 * 480 * 0.5, `${rec}: far region of ${r.nFar} pixels`);
      assert.equal(r.farWithin2, r.nFar, `${rec}: far pixels beyond 2 DN (max ${r.farMax})`);
      assert.ok(r.umbraPixels > 200, `${rec}: umbra of ${r.umbraPixels} pixels`);
      assert.ok(Math.abs(r.measuredShadow / r.predictedShadow - 1) < 0.05,
        `${rec}: shadow leaves ${r.measuredShadow.toFixed(3)} of the light, the estimate predicts ${r.predictedShadow.toFixed(3)}`);
      assert.ok(r.darkNormalDotSun < -0.1, `${rec}: no visible point of the sphere faces away from the sun`);
      assert.ok(Math.abs(r.measuredSides / r.predictedSides - 1) < 0.05,
        `${rec}: sunlit/shadowed side ${r.measuredSides.toFixed(3)}, predicted ${r.predictedSides.toFixed(3)}`);
    }
    writeFileSync(path.join(outDir, 'measurements.json'), JSON.stringify(results, null, 2));
    if (results.length > 1) {
      // The recording with the stronger sun (larger shadow share) darkens its virtual shadow more.
      const [a, b] = results;
      assert.equal(Math.sign(a.predictedShadow - b.predictedShadow), Math.sign(a.measuredShadow - b.measuredShadow));
    }
  } finally {
    await browser.close();
  }
});
