// End-to-end, issue 10: in headless Debian chromium (or Firefox ESR) against the real server,
// on the creature sample. A large drag of the head, then Ctrl+Z, gives back exactly the joint
// states from before the drag (the STGM state is restored, not re-solved along another path);
// Ctrl+Shift+Z gives back exactly the dragged states; with every joint unpinned, "Reset to
// rest" (R) puts the whole structure back at rest. Screenshots go to test-artifacts/e2e/.

import test from 'node:test';
import assert from 'node:assert/strict';
import { BROWSER, launchBrowser, screenshotPath, skipReason, startServer } from './harness.js';

const skip = skipReason();
if (skip) console.log(`# e2e skipped: ${skip}`);

// Generous: the creature's weights take seconds on a loaded machine.
const WAIT = { timeout: 90000 };

// One browser, server and page shared by the named subtests below: the body is longer than 80
// lines on purpose; no subtest is.
test(`StgmHistoryUndoRedoAndResetAreExact (${BROWSER})`, { skip: skip ?? false, timeout: 400000 }, async (t) => {
  const server = await startServer({ logName: 'server-stgm-history.log' });
  const browser = await launchBrowser();
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  const problems = [];
  page.on('pageerror', (error) => problems.push(`page error: ${error.message}`));
  const shot = (name) => page.screenshot({ path: screenshotPath(`stgm-${name}`) });
  const app = (fn, arg) => page.evaluate(fn, arg);
  const waitFor = (fn, arg) => page.waitForFunction(fn, arg, WAIT);
  const caughtUp = () => waitFor(() => {
    const { stats } = window.tensepose.state;
    return stats.lastSentSeq !== undefined && stats.editSeq >= stats.lastSentSeq;
  });
  const states = () => app(() => [...window.tensepose.state.jointStates.values()]
    .map(({ id, position, rotation, fixed }) => ({ id, position: [...position], rotation: [...rotation], fixed })));
  // Largest coordinate difference between two lists of joint states.
  const difference = (a, b) => {
    assert.equal(a.length, b.length);
    let worst = 0;
    for (let j = 0; j < a.length; j++) {
      assert.equal(a[j].id, b[j].id);
      for (let k = 0; k < 3; k++) worst = Math.max(worst, Math.abs(a[j].position[k] - b[j].position[k]));
      for (let k = 0; k < 4; k++) worst = Math.max(worst, Math.abs(a[j].rotation[k] - b[j].rotation[k]));
    }
    return worst;
  };

  try {
    await page.goto(server.base, WAIT);
    await page.waitForSelector('[data-sample=creature]', WAIT);
    await page.click('[data-sample=creature]');
    await waitFor(() => window.tensepose.state.connection.state === 'open');
    await waitFor(() => window.tensepose.state.weights === 'ready');
    await page.click('[data-mode=pose]');
    await waitFor(() => window.tensepose.state.jointStates.get('head')?.fixed === true);
    await caughtUp();

    let before;
    let dragged;
    await t.test('a large drag of the head is undone to exactly the state before it', async () => {
      before = await states();
      const head = await app(() => {
        const { viewport, skeletonView } = window.tensepose;
        return viewport.project(skeletonView.displayPosition('head'));
      });
      await page.mouse.click(head.x, head.y);
      await waitFor(() => window.tensepose.state.selection?.id === 'head');
      await page.mouse.move(head.x, head.y);
      await page.mouse.down();
      for (let i = 1; i <= 13; i++) await page.mouse.move(head.x, head.y + 20 * i);
      await page.mouse.up();
      await caughtUp();
      dragged = await states();
      assert.ok(difference(dragged, before) > 0.1, 'the drag moved the head');
      await shot('01-dragged');
      await page.keyboard.press('Control+z');
      await caughtUp();
      await waitFor(() => window.tensepose.history.redoLabel === 'Move joint');
      await caughtUp();
      // The restored state gets its frame without a solve: the same doubles as before.
      assert.ok(difference(await states(), before) < 1e-12, 'undo restores the exact state');
      await shot('02-undone');
    });

    await t.test('redo gives back exactly the dragged state', async () => {
      await page.keyboard.press('Control+Shift+z');
      await waitFor(() => window.tensepose.history.undoLabel === 'Move joint');
      await caughtUp();
      assert.ok(difference(await states(), dragged) < 1e-12, 'redo restores the exact state');
      await shot('03-redone');
    });

    await t.test('with nothing pinned, Reset to rest puts every joint back at rest', async () => {
      await app(() => window.tensepose.actions.unpinAll());
      await waitFor(() => [...window.tensepose.state.jointStates.values()].every((j) => !j.fixed));
      await caughtUp();
      await page.keyboard.press('r');
      await caughtUp();
      await waitFor(() => {
        const { state } = window.tensepose;
        return state.skeleton.joints.every((joint) => {
          const p = state.jointStates.get(joint.id).position;
          return Math.hypot(p[0] - joint.position[0], p[1] - joint.position[1],
            p[2] - joint.position[2]) < 1e-9;
        });
      });
      await shot('04-reset');
    });

    assert.deepEqual(problems, [], 'no script errors in the page');
  } finally {
    await browser.close();
    await server.stop();
  }
});
