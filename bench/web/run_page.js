#!/usr/bin/env node
// run_page.js URL OUT.json [TIMEOUT_S] — opens URL in a fresh headless
// Chromium on ANGLE over SwiftShader, waits for <pre id="report"> to hold
// JSON, and writes one object:
//   { chromium, report, bytes, requests: [{url, bytes}], js_heap_used,
//     gl: {texture_bytes, buffer_bytes, renderbuffer_bytes}, first_image_ms }
// Chromium is driven over the DevTools protocol on a pipe
// (--remote-debugging-pipe), not with --dump-dom --virtual-time-budget:
// under virtual time performance.now() does not advance while a task runs
// (a 3e8-iteration loop measured 0 ms), so no timing taken inside a page
// would mean anything. No package beyond node itself.
//   bytes         Network.loadingFinished encodedDataLength of every
//                 request of the page (headers and bodies), as sent by the
//                 server on 127.0.0.1;
//   js_heap_used  performance.memory.usedJSHeapSize after the report
//                 (--enable-precise-memory-info; ArrayBuffers' backing
//                 stores, wasm memory among them, are not in it);
//   array_buffer_bytes  those backing stores (Runtime.getHeapUsage's
//                 backingStorageSize): typed arrays (wasm memory is not in
//                 it: 3.6 MB for a page with 32 MB of it);
//   wasm_memory_bytes  the size of an emscripten page's memory (the global
//                 Module), 0 where there is none;
//   gl            bytes of the WebGL textures, buffers and renderbuffers
//                 alive after the report, counted by gl_bytes.js, injected
//                 before any page script;
//   first_image_ms  performance.now() (from navigation start) when the
//                 first readPixels after a draw returned: the first image
//                 both viewers read back.
'use strict';
const { spawn } = require('child_process');
const fs = require('fs');
const os = require('os');
const path = require('path');

const [url, out, timeoutS] = process.argv.slice(2);
if (!url || !out) {
  console.error('usage: run_page.js URL OUT.json [TIMEOUT_S]');
  process.exit(1);
}
const chromium = process.env.CHROMIUM || 'chromium';
const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'bench-web-profile-'));
const child = spawn(chromium, [
  '--headless', '--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
  `--user-data-dir=${profile}`, '--enable-precise-memory-info', '--no-first-run',
  '--remote-debugging-pipe', 'about:blank',
], { stdio: ['ignore', 'ignore', 'pipe', 'pipe', 'pipe'] });
let stderr = '';
child.stdio[2].on('data', (d) => { stderr += d; });
const toChrome = child.stdio[3], fromChrome = child.stdio[4];

let nextId = 1;
const pending = new Map();
const listeners = [];
let inbuf = '';
fromChrome.on('data', (d) => {
  inbuf += d.toString();
  let i;
  while ((i = inbuf.indexOf('\0')) >= 0) {
    const msg = JSON.parse(inbuf.slice(0, i));
    inbuf = inbuf.slice(i + 1);
    if (msg.id && pending.has(msg.id)) {
      const { resolve, reject } = pending.get(msg.id);
      pending.delete(msg.id);
      if (msg.error) reject(new Error(JSON.stringify(msg.error)));
      else resolve(msg.result);
    } else if (msg.method) {
      for (const l of listeners) l(msg);
    }
  }
});
function send(method, params = {}, sessionId) {
  const id = nextId++;
  const msg = { id, method, params };
  if (sessionId) msg.sessionId = sessionId;
  toChrome.write(JSON.stringify(msg) + '\0');
  return new Promise((resolve, reject) => pending.set(id, { resolve, reject }));
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

function cleanup() {
  try { child.kill('SIGTERM'); } catch (e) { /* already gone */ }
  try { fs.rmSync(profile, { recursive: true, force: true }); } catch (e) { /* best effort */ }
}

async function main() {
  const limit = Date.now() + 1000 * (Number(timeoutS) || 300);
  const version = await send('Browser.getVersion');
  const { targetInfos } = await send('Target.getTargets');
  const page = targetInfos.find((t) => t.type === 'page');
  const { sessionId } = await send('Target.attachToTarget', { targetId: page.targetId, flatten: true });
  const requests = new Map();
  listeners.push((m) => {
    if (m.sessionId !== sessionId) return;
    if (m.method === 'Network.responseReceived')
      requests.set(m.params.requestId, { url: m.params.response.url, bytes: 0 });
    if (m.method === 'Network.loadingFinished' && requests.has(m.params.requestId))
      requests.get(m.params.requestId).bytes = m.params.encodedDataLength;
  });
  await send('Network.enable', {}, sessionId);
  await send('Network.setCacheDisabled', { cacheDisabled: true }, sessionId);
  await send('Page.enable', {}, sessionId);
  await send('Runtime.enable', {}, sessionId);
  await send('Page.addScriptToEvaluateOnNewDocument',
    { source: fs.readFileSync(path.join(__dirname, 'gl_bytes.js'), 'utf8') }, sessionId);
  await send('Page.navigate', { url }, sessionId);
  let text = '';
  while (Date.now() < limit) {
    await sleep(250);
    const r = await send('Runtime.evaluate', {
      expression: "(document.getElementById('report')||{}).textContent||''", returnByValue: true,
    }, sessionId);
    text = r.result.value;
    if (text) break;
  }
  if (!text) throw new Error(`no report within ${timeoutS || 300} s`);
  await sleep(500);   // let the last requests' loadingFinished arrive
  const probe = await send('Runtime.evaluate', {
    expression: 'JSON.stringify({heap: performance.memory ? performance.memory.usedJSHeapSize : null,' +
      ' gl: window.__glBytes ? window.__glBytes.live() : null,' +
      ' first: window.__glBytes ? window.__glBytes.firstImage : null,' +
      " wasm: typeof Module !== 'undefined' && Module.HEAPU8 ? Module.HEAPU8.buffer.byteLength : 0})",
    returnByValue: true,
  }, sessionId);
  const p = JSON.parse(probe.result.value);
  const heap = await send('Runtime.getHeapUsage', {}, sessionId).catch(() => ({}));
  const reqs = [...requests.values()];
  const result = {
    chromium: version.product,
    user_agent: version.userAgent,
    report: JSON.parse(text),
    bytes: reqs.reduce((s, r) => s + r.bytes, 0),
    requests: reqs,
    js_heap_used: p.heap,
    array_buffer_bytes: heap.backingStorageSize === undefined ? null : heap.backingStorageSize,
    wasm_memory_bytes: p.wasm,
    gl: p.gl,
    first_image_ms: p.first,
  };
  fs.writeFileSync(out, JSON.stringify(result));
  await send('Browser.close').catch(() => {});
}

main().then(() => { cleanup(); process.exit(0); }, (e) => {
  console.error(`run_page.js: ${url}: ${e.message}`);
  if (stderr) console.error(stderr.split('\n').slice(-5).join('\n'));
  cleanup();
  process.exit(2);
});
