// End-to-end: a person's whole session in headless Debian chromium (or Firefox ESR, with
// TENSEPOSE_BROWSER=firefox) against the real tensepose-server. Open the UI, load a sample,
// place joints by clicking the canvas, link them, compute weights, drag a joint through the
// gizmo, and check that the vertex buffer on screen is the server's export of the same pose
// within the frame quantization bound; undo and redo with the keyboard; survive a server
// restart; save the session and open it again; a corrupt upload shows an error. Screenshots of every
// step go to test-artifacts/e2e/ (Firefox's prefixed "firefox-").

import test from 'node:test';
import assert from 'node:assert/strict';
import { writeFileSync, readFileSync } from 'node:fs';
import {
  BROWSER, artifactPath, launchBrowser, objVertices, screenshotPath, skipReason, startServer,
} from './harness.js';

const skip = skipReason();
if (skip) console.log(`# e2e skipped: ${skip}`);

const WAIT = { timeout: 30000 };

// One browser, server and page shared by the named subtests below: the body is longer than 80
// lines on purpose; no subtest is.
test(`PosingSessionInTheBrowserMatchesTheServer (${BROWSER})`, { skip: skip ?? false, timeout: 240000 }, async (t) => {
  let server = await startServer();
  const browser = await launchBrowser();
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 }, acceptDownloads: true });
  const problems = [];
  // The refused reconnects while the server restarts, in Firefox's words. Firefox files that
  // diagnostic as a script error, which BiDi reports as a "javascript" log entry and
  // playwright as a page error, though nothing throws in the page: the WebSocket's error and
  // close events fire and window's error event does not (checked by hand in ESR 153).
  const firefoxRefused = /^Firefox can’t establish a connection to the server at ws:/;
  page.on('pageerror', (error) => {
    if (!firefoxRefused.test(error.message)) problems.push(`page error: ${error.message}`);
  });
  page.on('console', (message) => {
    // HTTP errors the test provokes, and the refused reconnects while the server restarts.
    if (message.type() === 'error'
      && !/status of 4\d\d|WebSocket connection to .* failed|ERR_CONNECTION_REFUSED/.test(message.text())) {
      problems.push(`console: ${message.text()}`);
    }
  });
  const shot = (name) => page.screenshot({ path: screenshotPath(name) });
  const app = (fn, arg) => page.evaluate(fn, arg);
  const waitFor = (fn, arg) => page.waitForFunction(fn, arg, WAIT);
  const jointCount = () => app(() => window.tensepose.state.skeleton.joints.length);
  // Screen point of a world point, of a joint as drawn.
  const screenOf = (point) => app((p) => window.tensepose.viewport.project(p), point);
  const jointScreen = (id) => app((joint) => {
    const { viewport, skeletonView } = window.tensepose;
    return viewport.project(skeletonView.displayPosition(joint));
  }, id);
  // A GET of the page's session, straight from the test.
  const serverGet = async (path) => {
    const { id, token } = await app(() => window.tensepose.session.api.session);
    const response = await fetch(`${server.base}/api/v1/sessions/${id}${path}`,
      { headers: { Authorization: `Bearer ${token}` } });
    assert.equal(response.status, 200, `GET ${path}`);
    return path.startsWith('/export') ? response.text() : response.json();
  };
  // The frame on screen reflects the last edit the page sent.
  const caughtUp = () => waitFor(() => {
    const { stats } = window.tensepose.state;
    return stats.lastSentSeq !== undefined && stats.editSeq >= stats.lastSentSeq;
  });

  try {
    await t.test('the UI opens and lists the samples', async () => {
      await page.goto(server.base);
      await page.waitForSelector('[data-sample=bar]', WAIT);
      await shot('01-start');
    });

    await t.test('a sample loads, framed, with a live stream', async () => {
      await page.click('[data-sample=bar]');
      await waitFor(() => window.tensepose.state.connection.state === 'open');
      await waitFor(() => window.tensepose.state.stats.frame >= 1);
      assert.ok(await app(() => window.tensepose.meshView.vertexCount > 0));
      await shot('02-sample-loaded');
    });

    const ids = [];
    await t.test('clicking the model places joints inside it', async () => {
      await page.click('text=Clear skeleton');
      await waitFor(() => window.tensepose.state.skeleton.joints.length === 0);
      const bbox = await app(() => window.tensepose.state.session.bbox);
      const axis = [0, 1, 2].reduce((a, k) => ((bbox.max[k] - bbox.min[k]) > (bbox.max[a] - bbox.min[a]) ? k : a), 0);
      for (const f of [0.15, 0.5, 0.85]) {
        const point = [0, 1, 2].map((k) => (k === axis ? bbox.min[k] + f * (bbox.max[k] - bbox.min[k])
          : (bbox.min[k] + bbox.max[k]) / 2));
        const before = await jointCount();
        await page.keyboard.press('Escape'); // a new chain: linking is tested below
        const { x, y } = await screenOf(point);
        await page.mouse.click(x, y);
        await waitFor((n) => window.tensepose.state.skeleton.joints.length === n, before + 1);
      }
      const joints = await app(() => window.tensepose.state.skeleton.joints);
      ids.push(...joints.map((joint) => joint.id));
      assert.equal(ids.length, 3);
      // The server placed each joint inside the bar: within the bounding box, off the surface.
      for (const joint of joints) {
        for (let k = 0; k < 3; k++) {
          assert.ok(joint.position[k] >= bbox.min[k] && joint.position[k] <= bbox.max[k]);
        }
        assert.ok(joint.seedFaces, 'the bound joint has seed faces');
      }
      await shot('03-joints-placed');
    });

    await t.test('shift+click links joints by segments', async () => {
      for (const [a, b] of [[ids[0], ids[1]], [ids[1], ids[2]]]) {
        const pa = await jointScreen(a);
        await page.mouse.click(pa.x, pa.y);
        await waitFor((id) => window.tensepose.state.selection?.id === id, a);
        const pb = await jointScreen(b);
        await page.keyboard.down('Shift');
        await page.mouse.click(pb.x, pb.y);
        await page.keyboard.up('Shift');
      }
      await waitFor(() => window.tensepose.state.skeleton.segments.length === 2);
      assert.equal(await page.textContent('[data-testid=skeleton-summary]'),
        '3 joints · 2 segments · 1 branches');
      const onServer = await serverGet('/skeleton');
      assert.deepEqual(onServer.segments, [[ids[0], ids[1]], [ids[1], ids[2]]]);
      await shot('04-joints-linked');
    });

    await t.test('weights are computed and shown as regions', async () => {
      await page.click('[data-mode=weights]');
      await page.click('[data-testid=compute-weights]');
      await waitFor(() => window.tensepose.state.weights === 'ready' && window.tensepose.state.regions);
      await page.click('[data-testid=view-regions]');
      const regions = await app(() => [...new Set(window.tensepose.state.regions.regions)].length);
      assert.equal(regions, 3, 'every joint has a region');
      await shot('05-weights-regions');
      const p = await jointScreen(ids[1]);
      await page.click('[data-testid=view-heat]');
      await page.mouse.click(p.x, p.y);
      await waitFor((id) => window.tensepose.state.heat?.joint === id, ids[1]);
      await shot('06-weights-heat');
    });

    let restTip;
    await t.test('dragging a joint through the gizmo poses the mesh', async () => {
      await page.click('[data-mode=pose]');
      // Entering the pose step pins the end joints so the model holds still.
      await waitFor((end) => window.tensepose.state.jointStates.get(end)?.fixed === true, ids[2]);
      restTip = await app((id) => window.tensepose.state.jointStates.get(id).position, ids[2]);
      const tip = await jointScreen(ids[2]);
      await page.mouse.click(tip.x, tip.y);
      await waitFor((id) => window.tensepose.state.selection?.id === id, ids[2]);
      await shot('07-pose-selected');
      // The gizmo's centre handle moves in the view plane: drag it up the screen.
      await page.mouse.move(tip.x, tip.y);
      await page.mouse.down();
      for (let i = 1; i <= 10; i++) await page.mouse.move(tip.x, tip.y - 12 * i);
      await page.mouse.up();
      await caughtUp();
      const moved = await app((id) => window.tensepose.state.jointStates.get(id).position, ids[2]);
      const distance = Math.hypot(...moved.map((x, k) => x - restTip[k]));
      assert.ok(distance > 0.05, `the dragged joint moved (${distance})`);
      await shot('08-posed');
    });

    await t.test('the mesh on screen is the server export of the same pose', async () => {
      const { positions, maxError } = await app(() => {
        const { meshView, state } = window.tensepose;
        return { positions: [...meshView.shownPositions()],
          maxError: state.session.quantization.maxError };
      });
      const exported = objVertices(await serverGet('/export?format=obj'));
      assert.equal(positions.length, exported.length);
      // A frame coordinate is within max_error of the server's (protocol section 7), plus float32
      // rounding of the decoded value and the OBJ's printed digits.
      const bound = maxError * 1.01 + 1e-5;
      let worst = 0;
      for (let i = 0; i < positions.length; i++) {
        worst = Math.max(worst, Math.abs(positions[i] - exported[i]));
      }
      assert.ok(worst <= bound, `worst vertex difference ${worst} > ${bound}`);
      const rest = await app(() => window.tensepose.meshView.restPositions());
      let displaced = 0;
      for (let i = 0; i < rest.length; i++) displaced = Math.max(displaced, Math.abs(rest[i] - positions[i]));
      assert.ok(displaced > 100 * bound, `the mesh really moved (${displaced})`);
    });

    await t.test('Ctrl+Z undoes the drag and Ctrl+Shift+Z redoes it', async () => {
      const posed = await app((id) => window.tensepose.state.jointStates.get(id).position, ids[2]);
      await page.keyboard.press('Control+z');
      await caughtUp();
      await waitFor(([id, p]) => {
        const q = window.tensepose.state.jointStates.get(id).position;
        return Math.hypot(q[0] - p[0], q[1] - p[1], q[2] - p[2]) < 1e-3;
      }, [ids[2], restTip]);
      await shot('09-undone');
      await page.keyboard.press('Control+Shift+z');
      await caughtUp();
      await waitFor(([id, p]) => {
        const q = window.tensepose.state.jointStates.get(id).position;
        return Math.hypot(q[0] - p[0], q[1] - p[1], q[2] - p[2]) < 1e-3;
      }, [ids[2], posed]);
    });

    await t.test('the page reconnects by itself after a server restart', async () => {
      const { dataDir, ports } = server;
      const skeleton = await serverGet('/skeleton');
      await server.stop({ keepData: true });
      await waitFor(() => window.tensepose.state.connection.state !== 'open');
      await shot('10-server-down');
      server = await startServer({ dataDir, ports, logName: 'server-restarted.log' });
      await waitFor(() => window.tensepose.state.connection.state === 'open');
      // The session is intact: same skeleton, and a pose edit still streams frames.
      assert.deepEqual(await serverGet('/skeleton'), skeleton);
      await page.keyboard.press('r');
      await caughtUp();
      await shot('11-reconnected-reset');
    });

    let savedFile;
    await t.test('the session saves to a file and loads back', async () => {
      const [download] = await Promise.all([page.waitForEvent('download'),
        page.click('#save-session')]);
      savedFile = artifactPath('saved-session.json');
      await download.saveAs(savedFile);
      const saved = JSON.parse(readFileSync(savedFile, 'utf8'));
      assert.equal(saved.format, 'tensepose-session');
      const savedId = await app(() => window.tensepose.state.session.id);
      await page.click('#open');
      // Just saved to a file, the session holds no unsaved work: no question before replacing it.
      await page.setInputFiles('[data-testid=file-input]', savedFile);
      await waitFor((id) => window.tensepose.state.session.id !== id, savedId);
      await waitFor(() => window.tensepose.state.connection.state === 'open');
      await waitFor(() => window.tensepose.state.skeleton.joints.length === 3);
      const skeleton = await app(() => window.tensepose.state.skeleton);
      assert.deepEqual(skeleton.joints.map((joint) => joint.id), ids);
      assert.equal(skeleton.segments.length, 2);
      await waitFor(() => window.tensepose.state.weights === 'ready');
      await shot('12-session-reloaded');
    });

    await t.test('a corrupt upload shows an error and keeps the current model', async () => {
      const corrupt = artifactPath('corrupt.ply');
      writeFileSync(corrupt, 'ply\nformat binary_little_endian 1.0\nelement vertex 1000\n' +
        'property float x\nproperty float y\nproperty float z\nelement face 10\n' +
        'property list uchar int vertex_indices\nend_header\n\u0001\u0002\u0003');
      const before = await app(() => window.tensepose.state.session.id);
      await page.click('#open');
      await page.setInputFiles('[data-testid=file-input]', corrupt);
      const toast = await page.waitForSelector('.toast-error', WAIT);
      const text = await toast.textContent();
      assert.match(text, /Could not open the model/);
      await shot('13-corrupt-upload-error');
      assert.equal(await app(() => window.tensepose.state.session.id), before);
    });

    assert.deepEqual(problems, [], 'no script errors in the page');
  } finally {
    await browser.close();
    await server.stop();
  }
});
