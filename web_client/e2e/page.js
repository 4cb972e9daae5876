// page: one browser page on the UI of a running server, with the helpers the end-to-end tests
// share: evaluate in the page, wait for a condition, screenshots, screen points of model points
// and joints, requests with the page's own session token, and the page's script errors
// (`problems`, which each test expects empty at its end).

import assert from 'node:assert/strict';
import { launchBrowser, screenshotPath } from './harness.js';

export const WAIT = { timeout: 30000 };

// Console and page errors that are expected: HTTP errors the tests provoke, refused reconnects
// while a server restarts, and Firefox's wording of those as a script error (see the README).
const EXPECTED_CONSOLE = /status of 4\d\d|WebSocket connection to .* failed|ERR_CONNECTION_REFUSED/;
const FIREFOX_REFUSED = /^Firefox can’t establish a connection to the server at ws:/;

export async function openPage(server, { browser: shared } = {}) {
  const browser = shared ?? await launchBrowser();
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 }, acceptDownloads: true });
  const problems = [];
  page.on('pageerror', (error) => {
    if (!FIREFOX_REFUSED.test(error.message)) problems.push(`page error: ${error.message}`);
  });
  page.on('console', (message) => {
    if (message.type() === 'error' && !EXPECTED_CONSOLE.test(message.text())) {
      problems.push(`console: ${message.text()}`);
    }
  });
  const app = (fn, arg) => page.evaluate(fn, arg);
  const waitFor = (fn, arg) => page.waitForFunction(fn, arg, WAIT);
  const kit = {
    browser,
    page,
    problems,
    app,
    waitFor,
    shot: (name) => page.screenshot({ path: screenshotPath(name) }),
    // Client point of a point in model coordinates, of a joint as drawn.
    screenOf: (point) => app((p) => window.tensepose.viewport.project(p), point),
    jointScreen: (id) => app((joint) => {
      const { viewport, skeletonView } = window.tensepose;
      return viewport.project(skeletonView.displayPosition(joint));
    }, id),
    sessionId: () => app(() => window.tensepose.state.session?.id ?? null),
    // A request to the page's session (or `path` under another {id, token}), from the test.
    async serverFetch(path, session = null) {
      const { id, token } = session ?? await app(() => window.tensepose.session.api.session);
      return fetch(`${server.base}/api/v1/sessions/${id}${path}`,
        { headers: { Authorization: `Bearer ${token}` } });
    },
    async serverGet(path) {
      const response = await kit.serverFetch(path);
      assert.equal(response.status, 200, `GET ${path}`);
      return path.startsWith('/export') ? response.text() : response.json();
    },
    // Opens a sample (or a file, by the chooser) and waits for it to stream. discard: accept
    // if the page asks before discarding the current work (whether it asks is resume.e2e's
    // business).
    openSample: (name, options) => kit.open(() => page.click(`[data-sample=${name}]`), options),
    openFile: (path, options) => kit.open(() => page.setInputFiles('[data-testid=file-input]', path),
      options),
    async open(choose, { discard = false } = {}) {
      const before = await kit.sessionId();
      if (await page.isHidden('#start')) await page.click('#open');
      await choose();
      const opened = (id) => window.tensepose.state.session && window.tensepose.state.session.id !== id
        && window.tensepose.state.connection.state === 'open';
      if (discard) {
        await waitFor((id) => document.querySelector('#confirm')?.hidden === false
          || window.tensepose.state.session?.id !== id, before);
        if (await page.isVisible('[data-testid=confirm]')) await page.click('[data-testid=confirm-accept]');
      }
      await waitFor(opened, before);
    },
    // The frame on screen reflects the last edit the page sent.
    caughtUp: () => waitFor(() => {
      const { stats } = window.tensepose.state;
      return stats.lastSentSeq !== undefined && stats.editSeq >= stats.lastSentSeq;
    }),
    // Resolves after the page has drawn a frame (the viewport renders on the next animation
    // frame after a change).
    rendered: () => app(() => new Promise((resolve) => {
      requestAnimationFrame(() => requestAnimationFrame(resolve));
    })),
    // Presses at (x, y), moves by (dx, dy) in `steps` and releases.
    async drag({ x, y }, dx, dy, steps = 10) {
      await page.mouse.move(x, y);
      await page.mouse.down();
      for (let i = 1; i <= steps; i++) await page.mouse.move(x + (dx * i) / steps, y + (dy * i) / steps);
      await page.mouse.up();
    },
    async close() {
      await page.close();
      if (!shared) await browser.close();
    },
  };
  return kit;
}

// Largest coordinate difference between the vertex buffer on screen and the server's OBJ export
// of the same pose, and the bound a frame coordinate keeps to (protocol section 7: max_error,
// plus float32 rounding of the decoded value and the OBJ's printed digits).
export async function screenVersusExport(kit, objVertices) {
  const { positions, maxError } = await kit.app(() => {
    const { meshView, state } = window.tensepose;
    return { positions: [...meshView.shownPositions()], maxError: state.session.quantization.maxError };
  });
  const exported = objVertices(await kit.serverGet('/export?format=obj'));
  assert.equal(positions.length, exported.length);
  let worst = 0;
  for (let i = 0; i < positions.length; i++) worst = Math.max(worst, Math.abs(positions[i] - exported[i]));
  return { worst, bound: maxError * 1.01 + 1e-5, positions };
}
