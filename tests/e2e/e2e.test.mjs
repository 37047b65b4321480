// End-to-end test of the browser client in real headless Chromium: starts
// `mimic serve`, builds a face from a photo pair in the Build view (London
// set photos from ../shared, or without them photos the test makes by
// rendering the built-in face), drags a point and waits for the rebuild, sees
// a faceless frontal photo refused on that photo's panel, joins
// one room as a WebGL vertex receiver and as a frame receiver, plays a FAP
// file into it with the `mimic-call` CLI sender, and checks that the canvases
// change between frames and the latency read-out shows a number. Screenshots
// go to tests/e2e/out/ (look at them).
//
// Environment: MIMIC_BIN, MIMIC_CALL_BIN (default: target/debug/…), CHROMIUM
// (default /usr/bin/chromium), MIMIC_SHARED (default ../shared beside the
// checkout), MIMIC_REQUIRE_REFERENCE=1 to fail instead of falling back;
// for development MIMIC_E2E_SERVE_ARGS (extra `mimic serve` flags, split at
// spaces) and MIMIC_E2E_ANIM (another animation file for the sender).

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { createServer } from 'node:net';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { chromium } from 'playwright-core';

const repo = resolve(import.meta.dirname, '../..');
const out = join(import.meta.dirname, 'out');
const bin = process.env.MIMIC_BIN || join(repo, 'target/debug/mimic');
const callBin = process.env.MIMIC_CALL_BIN || join(repo, 'target/debug/mimic-call');
const shared = process.env.MIMIC_SHARED || resolve(repo, '../shared');
const requireReference = process.env.MIMIC_REQUIRE_REFERENCE === '1';
const london = join(shared, 'reference/faces/london_frll');
const fapFile = join(shared, 'reference/fap/xface__joy.fap');

let server, base, browser, scratch;
let builtModel = null; // the id the Build test made, used by the browser call
const logs = [];

function freePort() {
  return new Promise((ok, fail) => {
    const s = createServer();
    s.listen(0, '127.0.0.1', () => { const { port } = s.address(); s.close(() => ok(port)); });
    s.on('error', fail);
  });
}

async function waitFor(check, what, timeoutMs = 60000, everyMs = 200) {
  const end = Date.now() + timeoutMs;
  for (;;) {
    try { const v = await check(); if (v) return v; } catch { /* not yet */ }
    if (Date.now() > end) throw new Error(`timed out waiting for ${what}`);
    await new Promise((r) => setTimeout(r, everyMs));
  }
}

before(async () => {
  mkdirSync(out, { recursive: true });
  assert.ok(existsSync(bin), `${bin} missing: cargo build first (tests/e2e/run.sh does)`);
  scratch = mkdtempSync(join(tmpdir(), 'mimic-e2e-'));
  const port = await freePort();
  base = `http://127.0.0.1:${port}`;
  const extra = (process.env.MIMIC_E2E_SERVE_ARGS || '').split(' ').filter(Boolean);
  server = spawn(bin, ['serve', '--addr', `127.0.0.1:${port}`, '--data', join(scratch, 'data'), ...extra], { stdio: ['ignore', 'pipe', 'pipe'] });
  server.stdout.on('data', (d) => logs.push(String(d)));
  server.stderr.on('data', (d) => logs.push(String(d)));
  await waitFor(async () => (await fetch(`${base}/healthz`)).ok, 'the server to answer /healthz', 120000);
  browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking'],
  });
});

after(async () => {
  if (browser) await browser.close();
  if (server) server.kill('SIGTERM');
  writeFileSync(join(out, 'server.log'), logs.join(''));
});

async function newPage(name) {
  const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
  page.on('console', (m) => logs.push(`[${name} console] ${m.text()}\n`));
  page.on('pageerror', (e) => logs.push(`[${name} error] ${e.message}\n`));
  return page;
}

/** Front and profile photos: the London pair, or renders of the built-in face. */
async function photoPair() {
  if (existsSync(join(london, '001_03.jpg'))) {
    return [{ name: '001_03.jpg', mimeType: 'image/jpeg', buffer: readFileSync(join(london, '001_03.jpg')) },
      { name: '001_05.jpg', mimeType: 'image/jpeg', buffer: readFileSync(join(london, '001_05.jpg')) }];
  }
  assert.ok(!requireReference, `reference photos not found in ${london}`);
  const render = async (head) => Buffer.from(await (await fetch(`${base}/v1/models/builtin/render?mode=textured&width=640&height=640&head=${head}`)).arrayBuffer());
  // The profile faces image-right: the subject turned to their right.
  return [{ name: 'front.png', mimeType: 'image/png', buffer: await render('0,0,0') },
    { name: 'profile.png', mimeType: 'image/png', buffer: await render('0,-90,0') }];
}

/** Grey levels of a canvas, every 4th pixel each way (works for WebGL with preserveDrawingBuffer). */
const sample = (page, id) => page.evaluate((id) => {
  const c = document.getElementById(id);
  const w = Math.max(1, c.width >> 2), h = Math.max(1, c.height >> 2);
  const t = document.createElement('canvas');
  t.width = w; t.height = h;
  const ctx = t.getContext('2d');
  ctx.drawImage(c, 0, 0, w, h);
  const d = ctx.getImageData(0, 0, w, h).data;
  const g = [];
  for (let i = 0; i < d.length; i += 4) g.push((d[i] + d[i + 1] + d[i + 2]) / 3);
  return g;
}, id);

const meanDiff = (a, b) => a.reduce((s, v, i) => s + Math.abs(v - b[i]), 0) / a.length;

test('build: photos → points → model → drag a point → rebuild', async (t) => {
  const [front, profile] = await photoPair();
  const form = new FormData();
  form.append('front', new Blob([front.buffer], { type: front.mimeType }), front.name);
  form.append('profile', new Blob([profile.buffer], { type: profile.mimeType }), profile.name);
  const probe = await fetch(`${base}/v1/encode`, { method: 'POST', body: form });
  if (probe.status === 501) {
    t.skip('skipped: the photo encoder is not part of this server build (POST /v1/encode answers 501)');
    return;
  }
  assert.equal(probe.status, 200, `POST /v1/encode: ${await probe.text()}`);
  const page = await newPage('build');
  await page.goto(`${base}/#build`);
  await page.setInputFiles('#front-file', front);
  await page.setInputFiles('#profile-file', profile);
  await page.waitForFunction(() => /points found/.test(document.getElementById('build-status').textContent), null, { timeout: 120000 })
    .catch(async (e) => { throw new Error(`${e.message}; status: ${await page.textContent('#build-status')}`); });
  await page.screenshot({ path: join(out, 'build-points.png'), fullPage: true });

  await page.click('#build-button');
  await page.waitForFunction(() => /built/.test(document.getElementById('build-status').textContent), null, { timeout: 180000 })
    .catch(async (e) => { throw new Error(`${e.message}; status: ${await page.textContent('#build-status')}`); });
  const before = await page.evaluate(() => window.mimic.build.lastPositions.slice());
  await page.screenshot({ path: join(out, 'build-model.png'), fullPage: true });

  // Drag the chin (FDP 2.1) — or the first point there is — 25 screen pixels down.
  const { x, y } = await page.evaluate(() => {
    const v = window.mimic.build.views.front;
    const id = v.points['2.1'] ? '2.1' : Object.keys(v.points)[0];
    const [px, py] = v.points[id];
    const r = v.canvas.getBoundingClientRect();
    return { x: r.left + (px * v.scale * r.width) / v.canvas.width, y: r.top + (py * v.scale * r.height) / v.canvas.height };
  });
  await page.mouse.move(x, y);
  await page.mouse.down();
  for (let k = 1; k <= 5; k++) await page.mouse.move(x, y + 5 * k);
  await page.mouse.up();
  await page.waitForSelector('#build-status[data-rebuilds="1"]', { timeout: 180000 })
    .catch(async (e) => { throw new Error(`${e.message}; status: ${await page.textContent('#build-status')}`); });
  const afterPositions = await page.evaluate(() => window.mimic.build.lastPositions.slice());
  assert.equal(afterPositions.length, before.length);
  const moved = afterPositions.reduce((m, v, i) => Math.max(m, Math.abs(v - before[i])), 0);
  assert.ok(moved > 0, 'the rebuilt model has the same vertices as before the correction');
  await page.screenshot({ path: join(out, 'build-rebuilt.png'), fullPage: true });
  builtModel = await page.evaluate(() => window.mimic.build.modelId);
  await page.close();
});

test('build: a photo without a face is refused on that photo', async () => {
  const page = await newPage('refusal');
  await page.goto(`${base}/#build`);
  // A flat grey PNG made in the page: a valid image in which nothing stands out.
  const grey = Buffer.from(await page.evaluate(() => {
    const c = document.createElement('canvas');
    c.width = 256; c.height = 256;
    const ctx = c.getContext('2d');
    ctx.fillStyle = 'rgb(128,128,128)';
    ctx.fillRect(0, 0, 256, 256);
    return c.toDataURL('image/png').split(',')[1];
  }), 'base64');
  const [, profile] = await photoPair();
  await page.setInputFiles('#front-file', { name: 'grey.png', mimeType: 'image/png', buffer: grey });
  await page.setInputFiles('#profile-file', profile);
  await page.waitForSelector('#front-refusal:not([hidden])', { timeout: 60000 })
    .catch(async (e) => { throw new Error(`${e.message}; status: ${await page.textContent('#build-status')}`); });
  assert.match(await page.textContent('#front-refusal'), /no face found in the front photo/);
  assert.equal(await page.isHidden('#profile-refusal'), true, 'the refusal is shown on the frontal photo only');
  assert.match(await page.textContent('#build-status'), /point detection failed: no face found in the front photo/);
  await page.screenshot({ path: join(out, 'build-refused.png'), fullPage: true });
  await page.close();
});

function runSender(anim, repeat) {
  return new Promise((ok, fail) => {
    const p = spawn(callBin, ['send', '--server', base, '--room', 'e2e', '--model', 'builtin', '--anim', anim, '--fps', '25', '--repeat', String(repeat)]);
    let text = '';
    p.stdout.on('data', (d) => { text += d; });
    p.stderr.on('data', (d) => { text += d; });
    p.on('exit', (code) => (code === 0 ? ok(text) : fail(new Error(`mimic-call send exited with ${code}: ${text}`))));
  });
}

/** The FAP file to play: the reference one, or a jaw/mouth swing the test writes. */
function animFile() {
  let anim = process.env.MIMIC_E2E_ANIM || fapFile;
  if (!existsSync(anim)) {
    assert.ok(!requireReference, `reference FAP file ${fapFile} not found`);
    // A jaw (FAP 3) and mouth-corner (FAP 12, 13) swing, 2 s at 25 fps.
    const mask = Array.from({ length: 68 }, (_, i) => ([3, 12, 13].includes(i + 1) ? 1 : 0)).join(' ');
    const lines = [`2.1 e2e 25 50`, mask];
    for (let f = 0; f < 50; f++) { const s = Math.round(600 * Math.sin((f / 50) * Math.PI * 2) ** 2); lines.push(`${f} ${s} ${s >> 1} ${s >> 1}`); }
    anim = join(scratch, 'swing.fap');
    writeFileSync(anim, `${lines.join('\n')}\n`);
  }
  return anim;
}

test('call: WebGL and frame receivers follow a FAP file sent by mimic-call', async () => {
  const anim = animFile();
  const gl = await newPage('webgl');
  await gl.goto(`${base}/#call?room=e2e&as=receiver&mode=vertices`);
  const frames = await newPage('frames');
  await frames.goto(`${base}/#call?room=e2e&as=receiver&mode=frames`);
  for (const p of [gl, frames]) await p.waitForFunction(() => /joined room e2e/.test(document.getElementById('rx-status').textContent), null, { timeout: 30000 });

  const sending = runSender(anim, 3);
  const shown = (p) => p.evaluate(() => Number(document.querySelector('[data-stat="shown"]').textContent));
  for (const [name, p] of [['webgl', gl], ['frames', frames]]) {
    await waitFor(async () => (await shown(p)) >= 5, `frames on the ${name} receiver`, 60000).catch(async (e) => {
      const panics = logs.join('').split('\n').filter((l) => /panicked/.test(l)).slice(0, 3).join('; ');
      throw new Error(`${e.message} (status: ${await p.textContent('#rx-status')}; shown ${await shown(p)}${panics ? `; server: ${panics}` : ''})`);
    });
  }

  const pages = { webgl: [gl, 'rx-gl'], frames: [frames, 'rx-frame'] };
  const diffs = {};
  for (const [name, [page, canvas]] of Object.entries(pages)) {
    const samples = [];
    for (let k = 0; k < 6; k++) { samples.push(await sample(page, canvas)); await new Promise((r) => setTimeout(r, 300)); }
    diffs[name] = Math.max(...samples.slice(1).map((s, i) => meanDiff(s, samples[i])));
    const latency = await page.textContent('[data-stat="latency"]');
    assert.match(latency, /^-?\d+(\.\d+)? ms$/, `${name} latency read-out`);
    await page.screenshot({ path: join(out, `call-${name}.png`) });
    const lit = samples[samples.length - 1].filter((v) => v > 40).length / samples[0].length;
    assert.ok(lit > 0.02, `${name}: the face covers ${(lit * 100).toFixed(1)} % of the canvas`);
  }
  writeFileSync(join(out, 'pixel-diffs.json'), JSON.stringify(diffs, null, 1));
  for (const [name, d] of Object.entries(diffs)) assert.ok(d > 0.05, `${name}: the canvas did not change between frames (mean grey difference ${d})`);
  const report = await sending;
  writeFileSync(join(out, 'sender.txt'), report);
  assert.match(report, /sent \d+ frames/);
  await gl.close();
  await frames.close();
});

test('call: the browser sender panel drives a WebGL receiver on the same page', async () => {
  const page = await newPage('browser-call');
  await page.goto(`${base}/#call`);
  await page.fill('#room', 'e2e-browser');
  // The face built above, when the Build test ran; else the built-in one.
  if (builtModel) await page.fill('#call-model', builtModel);
  await page.click('#start-sending');
  await page.waitForSelector('[data-control="jaw"]', { timeout: 30000 });
  await page.click('#join');
  await page.waitForFunction(() => Number(document.querySelector('[data-stat="shown"]').textContent) >= 3, null, { timeout: 60000 });
  const set = (control, value) => page.evaluate(([c, v]) => {
    const s = document.querySelector(`[data-control="${c}"]`);
    s.value = v;
    s.dispatchEvent(new Event('input'));
  }, [control, value]);
  const still = await sample(page, 'rx-gl');
  // An expression button sets the muscle sliders from the model's expression.
  await page.click('[data-expression="happiness"]');
  await page.waitForTimeout(1000);
  const smiling = await sample(page, 'rx-gl');
  assert.ok(meanDiff(still, smiling) > 0.2, `the receiver did not show the expression (mean grey difference ${meanDiff(still, smiling)})`);
  assert.notEqual(await page.inputValue('[data-control="muscle-0"]'), '0');
  await set('head-yaw', 15);
  await page.waitForTimeout(800);
  await page.screenshot({ path: join(out, 'call-smile.png') });
  await set('jaw', 2);
  await set('head-yaw', -20);
  await set('muscle-0', 1.5);
  await set('muscle-1', 1.5);
  await page.waitForTimeout(1500);
  const moved = await sample(page, 'rx-gl');
  const d = meanDiff(still, moved);
  assert.ok(d > 0.5, `the receiver did not follow the sliders (mean grey difference ${d})`);
  assert.match(await page.textContent('[data-stat="latency"]'), /^-?\d+(\.\d+)? ms$/);
  assert.match(await page.textContent('#sender-stats'), /kbit\/s out/);
  await page.screenshot({ path: join(out, 'call-browser.png') });
  // The file picker plays a FAP file through the same frame clock.
  await page.setInputFiles('#anim-file', animFile());
  await page.waitForFunction(() => /frame \d+ \//.test(document.querySelector('#anim-file').parentElement.textContent), null, { timeout: 10000 });
  const a = await sample(page, 'rx-gl');
  await page.waitForTimeout(1200);
  const b = await sample(page, 'rx-gl');
  assert.ok(meanDiff(a, b) > 0.05, `the receiver did not follow the played file (mean grey difference ${meanDiff(a, b)})`);
  await page.click('#stop-sending');
  await page.close();
});
