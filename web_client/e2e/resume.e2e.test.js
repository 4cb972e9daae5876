// End-to-end: no work is lost (issue 15, items 1 and 4). A reload in the middle of posing
// resumes the same session with its pose, in the Pose step, and says so; opening another model
// over unsaved work asks first, and Cancel keeps the session on the server; a saved session
// file opens in the step it was saved in with its pose on screen (also a file saved without the
// page's part); a `?session=` address whose key this tab does not hold says so. Leaving the page
// asks ("leave the page?") while there are changes not saved to a file, and not after saving.
// After a server restart on another --ws-port, a reload streams from the new port.

import test from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { BROWSER, artifactPath, freePort, objVertices, skipReason, startServer } from './harness.js';
import { WAIT, openPage, screenVersusExport } from './page.js';

const skip = skipReason();
if (skip) console.log(`# e2e skipped: ${skip}`);

// One browser, server and page shared by the named subtests below: the body is longer than 80
// lines on purpose; no subtest is.
test(`NoWorkIsLostAcrossReloadsAndOpens (${BROWSER})`, { skip: skip ?? false, timeout: 180000 }, async (t) => {
  // A data directory of the test's own: the server is restarted on it.
  const dataDir = mkdtempSync(join(tmpdir(), 'tensepose-e2e-resume-'));
  let server = await startServer({ dataDir, logName: 'resume-server.log' });
  const kit = await openPage(server);
  const { page, app, waitFor } = kit;
  const tipPosition = (id) => app((joint) => window.tensepose.state.jointStates.get(joint)?.position, id);
  const near = (a, b, tolerance) => Math.hypot(...a.map((x, k) => x - b[k])) <= tolerance;
  // Reloads the page, accepting a leave-page prompt; resolves to whether there was one.
  const reload = async () => {
    let asked = false;
    const onDialog = (dialog) => {
      asked = asked || dialog.type() === 'beforeunload';
      dialog.accept().catch(() => {});
    };
    page.on('dialog', onDialog);
    try {
      await page.reload();
      await waitFor(() => window.tensepose?.state.connection.state === 'open');
    } finally {
      page.off('dialog', onDialog);
    }
    return asked;
  };

  try {
    let tip;
    let posed;
    let sessionId;
    await t.test('a posed sample (setup)', async () => {
      await page.goto(server.base);
      await page.waitForSelector('[data-sample=bar]', WAIT);
      await kit.openSample('bar');
      sessionId = await kit.sessionId();
      await page.click('[data-mode=pose]');
      tip = await app(() => {
        const { joints } = window.tensepose.state.skeleton;
        return joints.reduce((a, b) => (b.position[0] > a.position[0] ? b : a)).id;
      });
      await waitFor((id) => window.tensepose.state.jointStates.get(id)?.fixed === true, tip);
      const rest = await tipPosition(tip);
      const at = await kit.jointScreen(tip);
      await page.mouse.click(at.x, at.y);
      await waitFor((id) => window.tensepose.state.selection?.id === id, tip);
      await kit.drag(at, 0, -100);
      await kit.caughtUp();
      posed = await tipPosition(tip);
      assert.ok(!near(posed, rest, 0.05), 'the drag posed the tip');
    });

    await t.test('a reload asks first (unsaved), then resumes the same session, posed, in the Pose step, and says so', async () => {
      assert.equal(await reload(), true, 'the leave-page prompt: closing the tab would lose the key');
      assert.equal(await kit.sessionId(), sessionId, 'the same session');
      assert.equal(await app(() => window.tensepose.state.mode), 'pose');
      await waitFor(() => window.tensepose.state.stats.frame >= 1);
      // Joint states come from the server in float; the pose did not move.
      assert.ok(near(await tipPosition(tip), posed, 1e-6), 'the pose is the one before the reload');
      const { worst, bound } = await screenVersusExport(kit, objVertices);
      assert.ok(worst <= bound, `the posed mesh is on screen (worst ${worst} > ${bound})`);
      assert.match(await page.textContent('#toasts'), /Resumed the session of this tab/);
      assert.match(page.url(), new RegExp(`[?&]session=${sessionId}`));
      assert.ok(await page.isHidden('#start'), 'no start panel over the resumed session');
      await kit.shot('resume-01-reloaded');
    });

    await t.test('opening another model over unsaved work asks; Cancel keeps everything', async () => {
      await page.click('#open');
      await page.click('[data-sample=bar]');
      await page.waitForSelector('[data-testid=confirm]', WAIT);
      assert.match(await page.textContent('[data-testid=confirm]'), /not saved to a file/);
      await kit.shot('resume-02-confirm');
      await page.click('[data-testid=confirm-cancel]');
      assert.ok(await page.isHidden('[data-testid=confirm]'));
      assert.equal(await kit.sessionId(), sessionId);
      assert.equal((await kit.serverFetch('')).status, 200, 'the session is still on the server');
      assert.ok(near(await tipPosition(tip), posed, 1e-6));
    });

    let savedFile;
    await t.test('after "Save session" nothing is unsaved: another model opens without asking', async () => {
      const [download] = await Promise.all([page.waitForEvent('download'), page.click('#save-session')]);
      savedFile = artifactPath('resume-saved-session.json');
      await download.saveAs(savedFile);
      const saved = JSON.parse(readFileSync(savedFile, 'utf8'));
      assert.deepEqual(saved.page, { step: 'pose', up: 'y' });
      assert.equal(await reload(), false, 'saved: leaving does not ask');
      assert.equal(await kit.sessionId(), sessionId, 'and the reload resumed it');
      const old = await app(() => window.tensepose.session.api.session);
      await kit.openSample('bar');
      assert.ok(await page.isHidden('[data-testid=confirm]'));
      assert.notEqual(await kit.sessionId(), sessionId);
      assert.equal((await kit.serverFetch('', old)).status, 404, 'the replaced session is deleted');
      assert.equal(await app(() => window.tensepose.state.mode), 'skeleton', 'a sample opens in step 1');
    });

    const opensPosed = async (file) => {
      const before = await kit.sessionId();
      await page.click('#open');
      await page.setInputFiles('[data-testid=file-input]', file);
      await waitFor((id) => window.tensepose.state.session?.id !== id
        && window.tensepose.state.connection.state === 'open', before);
      assert.equal(await app(() => window.tensepose.state.mode), 'pose', 'opens in the Pose step');
      await waitFor(() => window.tensepose.state.stats.frame >= 1);
      assert.ok(near(await tipPosition(tip), posed, 1e-4), 'with the saved pose');
      const { worst, bound, positions } = await screenVersusExport(kit, objVertices);
      assert.ok(worst <= bound, `the posed mesh is on screen (worst ${worst} > ${bound})`);
      const rest = await app(() => window.tensepose.meshView.restPositions());
      assert.ok(positions.some((x, i) => Math.abs(x - rest[i]) > 100 * bound), 'not the rest mesh');
    };

    await t.test('a saved session opens where it was: Pose step, pose on screen', async () => {
      await opensPosed(savedFile);
      await kit.shot('resume-03-loaded-posed');
    });

    await t.test('a session file without the page part opens posed too (it has a pose)', async () => {
      const { page: _pagePart, ...bare } = JSON.parse(readFileSync(savedFile, 'utf8'));
      const bareFile = artifactPath('resume-saved-session-bare.json');
      writeFileSync(bareFile, JSON.stringify(bare));
      await opensPosed(bareFile);
    });

    await t.test('a ?session= address without its key in this tab says so', async () => {
      const other = await openPage(server, { browser: kit.browser });
      try {
        await other.page.goto(`${server.base}/?session=${sessionId}`);
        await other.page.waitForSelector('.toast-error', WAIT);
        assert.match(await other.page.textContent('.toast-error'), /key is kept only in the tab/);
        assert.ok(await other.page.isVisible('#start'), 'the start panel is offered');
        assert.doesNotMatch(other.page.url(), /session=/);
        assert.deepEqual(other.problems, []);
      } finally {
        await other.close();
      }
    });

    await t.test('after a restart on another --ws-port, a reload streams from the new port', async () => {
      const id = await kit.sessionId();
      const { port, wsPort } = server.ports;
      await server.stop();
      let newWsPort = await freePort();
      while (newWsPort === wsPort) newWsPort = await freePort();
      server = await startServer({ dataDir, ports: { port, wsPort: newWsPort },
        logName: 'resume-server-restarted.log' });
      await reload();
      assert.equal(await kit.sessionId(), id, 'the same session, restored by the server');
      const stream = await app(() => window.tensepose.session.api.session.stream);
      assert.match(stream, new RegExp(`^ws://[^/]+:${newWsPort}/`), 'the stream URL of the new run');
    });

    assert.deepEqual(kit.problems, [], 'no script errors in the page');
  } finally {
    await kit.close();
    await server.stop();
    rmSync(dataDir, { recursive: true, force: true });
  }
});
