// stream_smoothness: is the page still fluid while a dense mesh streams? Opens the UI in the
// e2e harness's headless browser against the real server, uploads a generated bar of N vertices
// through the page (as a user's file), binds a straight skeleton and computes weights through
// the page's own session, then sends pose edits from the page at a fixed rate (a smooth
// rotation of the last joint, like a drag) while it records, in the page:
//   - the interval between animation frames (what "fluid" means: ~16.7 ms at 60 Hz; a long
//     interval is a visible hitch),
//   - main-thread time to apply each streamed frame (MeshView.applyFrame: positions, normals,
//     bounds into the existing geometry) and to issue each render,
//   - frames shown per second, off-thread decode time, edit-to-frame latency as the page sees it.
// Rendering is software (SwiftShader in chromium, llvmpipe in Firefox) on a shared 2-core
// machine, so absolute numbers are pessimistic; compare sizes measured in one run.
//
//   node bench/stream_smoothness.mjs [--vertices 10000,100000] [--rate 30] [--seconds 10]
//                                    [--viewport 1280x800]
//   TENSEPOSE_BROWSER=firefox node bench/stream_smoothness.mjs
// Needs a built server (TENSEPOSE_SERVER or build/*/bin/tensepose-server) and the browser.

import { parseArgs } from 'node:util';
import { launchBrowser, skipReason, startServer, BROWSER } from '../e2e/harness.js';
import { barObj, percentile } from '../../tests/load/lib.mjs';

const { values } = parseArgs({
  options: {
    vertices: { type: 'string', default: '10000,100000' },
    rate: { type: 'string', default: '30' },
    seconds: { type: 'string', default: '10' },
    viewport: { type: 'string', default: '1280x800' },
  },
});
const sizes = values.vertices.split(',').map(Number);
const rate = Number(values.rate);
const seconds = Number(values.seconds);
const [width, height] = values.viewport.split('x').map(Number);
if (sizes.some((n) => !(n >= 100)) || !(rate > 0 && rate <= 120) || !(seconds > 0 && seconds <= 600)
  || !(width >= 100 && height >= 100)) {
  console.error('usage: --vertices N[,N...] (>= 100) --rate 1..120 --seconds 1..600 --viewport WxH');
  process.exit(2);
}
const reason = skipReason();
if (reason) {
  console.error(`stream_smoothness: ${reason}`);
  process.exit(2);
}

// Runs in the page: opens the mesh, binds the skeleton, computes weights, then streams.
async function pageRun({ obj, skeleton, rate: editsPerSecond, seconds: duration }) {
  const { actions, session, state, meshView, viewport } = window.tensepose;
  const setupStart = performance.now();
  await actions.openFile(new File([obj], 'bench-bar.obj'));
  if (!session.api.session) throw new Error('the upload did not open a session');
  await session.commitSkeleton(skeleton);
  if (!await session.computeWeights()) throw new Error('weights failed');
  const setupMs = performance.now() - setupStart;

  const timed = (object, name, out) => {
    const original = object[name].bind(object);
    object[name] = (...args) => {
      const start = performance.now();
      const result = original(...args);
      out.push(performance.now() - start);
      return result;
    };
  };
  const applyMs = [], renderMs = [], rafGaps = [], latencyMs = [], decodeMs = [], longTasks = [];
  // Main-thread tasks over 50 ms (chromium only): page script, as opposed to waits elsewhere.
  if (PerformanceObserver.supportedEntryTypes?.includes('longtask')) {
    new PerformanceObserver((list) => {
      for (const entry of list.getEntries()) longTasks.push(entry.duration);
    }).observe({ type: 'longtask' });
  }
  timed(meshView, 'applyFrame', applyMs);
  timed(viewport.renderer, 'render', renderMs);
  state.signals.statsChanged.add((stats) => {
    if (stats.latencyMs !== undefined) latencyMs.push(stats.latencyMs);
    if (stats.decodeMs !== undefined) decodeMs.push(stats.decodeMs);
    stats.latencyMs = undefined;
    stats.decodeMs = undefined;
  });

  const first = skeleton.joints[0].id, last = skeleton.joints.at(-1).id;
  const start = performance.now();
  let running = true, previous = start, sent = 0;
  const onFrame = (now) => {
    rafGaps.push(now - previous);
    previous = now;
    if (running) requestAnimationFrame(onFrame);
  };
  requestAnimationFrame(onFrame);
  await new Promise((done) => {
    const timer = setInterval(() => {
      const t = (performance.now() - start) / 1000;
      if (t >= duration) {
        clearInterval(timer);
        done();
        return;
      }
      const angle = 0.6 * Math.sin(2 * Math.PI * 0.5 * t);  // +-34 degrees, 2 s period
      session.sendPose([{ id: first, fixed: true },
        { id: last, fixed: true, rotation: [0, 0, Math.sin(angle / 2), Math.cos(angle / 2)] }]);
      ++sent;
    }, 1000 / editsPerSecond);
  });
  await new Promise((r) => setTimeout(r, 500));  // the last frames arrive
  running = false;
  return { setupMs, sent, elapsed: (performance.now() - start) / 1000, applyMs, renderMs,
    rafGaps, latencyMs, decodeMs, longTasks, vertices: meshView.mesh.geometry.attributes.position.count };
}

const stat = (values) => {
  const sorted = [...values].sort((a, b) => a - b);
  return { n: sorted.length, p50: percentile(sorted, 50), p99: percentile(sorted, 99),
    max: sorted.at(-1) ?? NaN };
};
const f1 = (x) => (Number.isFinite(x) ? x.toFixed(1) : '-');

const server = await startServer({ logName: 'bench-server.log' });
const browser = await launchBrowser();
const rows = [];
try {
  for (const n of sizes) {
    const page = await browser.newPage({ viewport: { width, height } });
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    await page.goto(server.base + '/');
    await page.waitForFunction(() => window.tensepose !== undefined);
    const { obj, skeleton } = barObj(n);
    const r = await page.evaluate(pageRun, { obj, skeleton, rate, seconds });
    if (errors.length) throw new Error(`page errors: ${errors.join('; ')}`);
    const gaps = stat(r.rafGaps);
    rows.push({
      vertices: r.vertices, setup_s: r.setupMs / 1000, edits: r.sent,
      frames_per_s: r.applyMs.length / r.elapsed,
      raf_interval_ms: gaps, raf_over_50ms: r.rafGaps.filter((g) => g > 50).length,
      long_tasks: r.longTasks.length, long_task_ms: r.longTasks.reduce((a, b) => a + b, 0),
      apply_ms: stat(r.applyMs), render_call_ms: stat(r.renderMs),
      decode_ms: stat(r.decodeMs), latency_ms: stat(r.latencyMs),
    });
    await page.close();
  }
} finally {
  await browser.close();
  await server.stop();
}

console.log(`browser ${BROWSER}, viewport ${width}x${height}, ${rate} edits/s for ${seconds} s per mesh`);
console.log('| vertices | frames/s | rAF interval p50 / p99 / max | rAF > 50 ms | long tasks | apply p50 / p99 | render call p50 | decode p50 (worker) | edit-to-frame p50 / p99 |');
console.log('|---:|---:|---:|---:|---:|---:|---:|---:|---:|');
for (const r of rows) {
  console.log(`| ${r.vertices} | ${f1(r.frames_per_s)} | ${f1(r.raf_interval_ms.p50)} / ${f1(r.raf_interval_ms.p99)} / ${f1(r.raf_interval_ms.max)} ms | ${r.raf_over_50ms} | ${r.long_tasks} (${f1(r.long_task_ms)} ms) | ${f1(r.apply_ms.p50)} / ${f1(r.apply_ms.p99)} ms | ${f1(r.render_call_ms.p50)} ms | ${f1(r.decode_ms.p50)} ms | ${f1(r.latency_ms.p50)} / ${f1(r.latency_ms.p99)} ms |`);
}
console.log(JSON.stringify({ browser: BROWSER, viewport: { width, height }, rate, seconds, rows }));
