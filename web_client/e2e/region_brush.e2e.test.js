// End-to-end: the region brush (issue 15, "fixing the automatic weights by hand"). In the
// Weights step a stroke over the bar's far end paints it into the first joint's region: the
// server's regions and the colours on screen change there, the weights change only within the
// smoothing radius of the painted vertices, undo and redo go through the History, and the paint
// survives saving and opening the session file, and a server restart with a reload.

import test from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { BROWSER, artifactPath, skipReason, startServer } from './harness.js';
import { WAIT, openPage } from './page.js';

const skip = skipReason();
if (skip) console.log(`# e2e skipped: ${skip}`);

// Vertices whose weight row differs between two GET /weights dumps.
function changedRows(a, b) {
  const changed = [];
  for (let v = 0; v + 1 < a.offsets.length; v++) {
    const [a0, a1, b0, b1] = [a.offsets[v], a.offsets[v + 1], b.offsets[v], b.offsets[v + 1]];
    let same = a1 - a0 === b1 - b0;
    for (let k = 0; same && k < a1 - a0; k++) {
      same = a.joint[a0 + k] === b.joint[b0 + k] && a.weight[a0 + k] === b.weight[b0 + k];
    }
    if (!same) changed.push(v);
  }
  return changed;
}

// One browser, server and page shared by the named subtests below: the body is longer than 80
// lines on purpose; no subtest is.
test(`RegionBrushPaintsWhereItIsDraggedAndKeepsThePaint (${BROWSER})`, { skip: skip ?? false, timeout: 180000 }, async (t) => {
  const dataDir = mkdtempSync(join(tmpdir(), 'tensepose-e2e-brush-'));
  let server = await startServer({ dataDir, logName: 'brush-server.log' });
  const kit = await openPage(server);
  const { page, app, waitFor } = kit;
  const painted = () => app(() => window.tensepose.state.skeleton.regions
    .flatMap((region) => region.vertices));
  const settled = () => waitFor(() => !window.tensepose.history.busy
    && window.tensepose.state.regions !== null && window.tensepose.state.progress === null);

  try {
    let automatic;
    let first;
    let last;
    let gammaBound;
    await t.test('the bar in the Weights step, the brush on, painting into the first joint', async () => {
      await page.goto(server.base);
      await page.waitForSelector('[data-sample=bar]', WAIT);
      await kit.openSample('bar');
      await page.click('[data-mode=weights]');
      await waitFor(() => window.tensepose.state.regions !== null);
      ({ first, last, gammaBound } = await app(() => {
        const { joints, segments, gamma } = window.tensepose.state.skeleton;
        const byX = [...joints].sort((a, b) => a.position[0] - b.position[0]);
        const at = (id) => joints.find((j) => j.id === id).position;
        const longest = Math.max(...segments.map(([a, b]) => Math.hypot(
          ...at(a).map((x, k) => x - at(b)[k]))));
        // No smoothing radius is larger than gamma times a segment length (weights.h), and
        // the edge-graph distance it is measured in is never shorter than the straight line.
        return { first: byX[0].id, last: byX.at(-1).id, gammaBound: gamma * longest };
      }));
      automatic = await kit.serverGet('/weights');
      await page.check('[data-testid=brush-on]');
      await page.selectOption('[data-testid=brush-joint]', first);
      await page.$eval('[data-testid=brush-radius]', (input) => {
        input.value = '14';
        input.dispatchEvent(new Event('input', { bubbles: true }));
      });
      assert.equal(await app(() => window.tensepose.state.brush.radiusPx), 14);
      assert.equal(await app(() => window.tensepose.state.colorView), 'regions');
    });

    let afterPaint;
    let paintedVertices;
    await t.test('a stroke over the far end paints it, and the weights change only near it', async () => {
      // The front-most vertex of the last joint's region, near the bar's middle height.
      const target = await app((lastIndex) => {
        const { meshView, state } = window.tensepose;
        const p = meshView.shownPositions();
        let best = -1;
        for (let v = 0; v < state.regions.regions.length; v++) {
          if (state.regions.regions[v] !== lastIndex) continue;
          if (best < 0 || p[3 * v + 2] > p[3 * best + 2]) best = v;
        }
        return [p[3 * best], p[3 * best + 1], p[3 * best + 2]];
      }, automatic.joints.indexOf(last));
      const at = await kit.screenOf(target);
      await page.mouse.move(at.x, at.y);
      assert.ok(await page.isVisible('[data-testid=brush-cursor]'), 'the brush circle follows the pointer');
      await kit.shot('brush-01-cursor');
      await kit.drag(at, 12, 0, 6);
      await waitFor(() => window.tensepose.state.skeleton.regions.length > 0);
      await settled();
      paintedVertices = await painted();
      assert.ok(paintedVertices.length > 0, 'the stroke painted vertices');
      afterPaint = await kit.serverGet('/weights');
      const firstIndex = afterPaint.joints.indexOf(first);
      for (const v of paintedVertices) assert.equal(afterPaint.region[v], firstIndex, `vertex ${v}`);
      const positions = await app(() => [...window.tensepose.meshView.shownPositions()]);
      const distance = (u, v) => Math.hypot(positions[3 * u] - positions[3 * v],
        positions[3 * u + 1] - positions[3 * v + 1], positions[3 * u + 2] - positions[3 * v + 2]);
      const changed = changedRows(automatic, afterPaint);
      assert.ok(changed.length >= paintedVertices.length);
      for (const v of changed) {
        const nearest = Math.min(...paintedVertices.map((u) => distance(u, v)));
        assert.ok(nearest < gammaBound, `vertex ${v} changed ${nearest} from the paint (> ${gammaBound})`);
      }
      assert.ok(changed.length < automatic.region.length / 4, 'most of the bar kept its weights');
      // On screen: the painted vertices have the first joint's region colour.
      const colours = await app(({ painted: vs, firstIndex: k }) => {
        const { meshView, state } = window.tensepose;
        const c = meshView.mesh.geometry.attributes.color;
        const ref = state.regions.regions.findIndex((r, v) => r === k && !vs.includes(v));
        return { painted: vs.map((v) => [c.getX(v), c.getY(v), c.getZ(v)]),
          reference: [c.getX(ref), c.getY(ref), c.getZ(ref)] };
      }, { painted: paintedVertices, firstIndex });
      for (const colour of colours.painted) assert.deepEqual(colour, colours.reference);
      await kit.shot('brush-02-painted');
    });

    await t.test('undo puts the automatic regions back, redo the paint (History)', async () => {
      await page.keyboard.press('Control+z');
      await waitFor(() => window.tensepose.state.skeleton.regions.length === 0);
      await settled();
      assert.deepEqual((await kit.serverGet('/weights')).region, automatic.region);
      await page.keyboard.press('Control+y');
      await waitFor(() => window.tensepose.state.skeleton.regions.length > 0);
      await settled();
      assert.deepEqual((await kit.serverGet('/weights')).region, afterPaint.region);
    });

    // The painted vertices are in the first joint's region of `weights` (a GET /weights).
    const paintHolds = (weights) => {
      const firstIndex = weights.joints.indexOf(first);
      for (const v of paintedVertices) assert.equal(weights.region[v], firstIndex, `vertex ${v}`);
    };
    let loaded;
    await t.test('the paint survives saving and opening the session file', async () => {
      const [download] = await Promise.all([page.waitForEvent('download'), page.click('#save-session')]);
      const file = artifactPath('brush-saved-session.json');
      await download.saveAs(file);
      const saved = JSON.parse(readFileSync(file, 'utf8'));
      assert.deepEqual(saved.skeleton.regions.flatMap((r) => r.vertices).sort((a, b) => a - b),
        [...paintedVertices].sort((a, b) => a - b));
      await kit.open(() => page.setInputFiles('[data-testid=file-input]', file));
      await waitFor(() => window.tensepose.state.regions !== null);
      assert.deepEqual(await painted(), paintedVertices);
      // Not compared with afterPaint as a whole: a session opened from a file has its mesh
      // from the file's Draco bytes, and its automatic regions differ from the sample's near
      // region borders, painted or not.
      loaded = await kit.serverGet('/weights');
      paintHolds(loaded);
    });

    await t.test('the paint survives a server restart and a reload', async () => {
      const id = await kit.sessionId();
      await server.stop();
      server = await startServer({ dataDir, ports: server.ports, logName: 'brush-server-restarted.log' });
      page.on('dialog', (dialog) => dialog.accept().catch(() => {}));
      await page.reload({ waitUntil: 'domcontentloaded' });
      await waitFor(() => window.tensepose?.state.connection.state === 'open');
      assert.equal(await kit.sessionId(), id, 'the same session, restored by the server');
      assert.deepEqual(await painted(), paintedVertices);
      const restored = await kit.serverGet('/weights');
      paintHolds(restored);
      assert.deepEqual(restored.region, loaded.region, 'the regions of the session before the restart');
    });

    assert.deepEqual(kit.problems, [], 'no script errors in the page');
  } finally {
    await kit.close();
    await server.stop();
    rmSync(dataDir, { recursive: true, force: true });
  }
});
