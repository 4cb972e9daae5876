// End-to-end: the page's stream carries a single-use ticket, never the bearer token (issue 12,
// item 10: proxies log URLs), and a page left open across a server restart on another --ws-port
// follows it by itself (issue 15): while the server is down it says "reconnecting", never an
// error, then reads the session's stream URL again, takes a new ticket and streams frames from
// the new port.

import test from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { BROWSER, freePort, skipReason, startServer } from './harness.js';
import { openPage } from './page.js';

const skip = skipReason();
if (skip) console.log(`# e2e skipped: ${skip}`);

test(`TheStreamUsesTicketsAndFollowsARestartOnANewPort (${BROWSER})`, { skip: skip ?? false, timeout: 120000 }, async (t) => {
  const dataDir = mkdtempSync(join(tmpdir(), 'tensepose-e2e-tickets-'));
  let server = await startServer({ dataDir, logName: 'tickets-server.log' });
  const kit = await openPage(server);
  const { page, app, waitFor } = kit;
  // Every WebSocket the page opens, with the binary frames it received, recorded in the page
  // (playwright's websocket events do not reach it from Firefox over WebDriver BiDi).
  await page.addInitScript(() => {
    const Native = window.WebSocket;
    window.openedStreams = [];
    window.WebSocket = class extends Native {
      constructor(...args) {
        super(...args);
        const entry = { url: String(args[0]), frames: 0 };
        window.openedStreams.push(entry);
        this.addEventListener('message', (event) => {
          if (typeof event.data !== 'string') entry.frames += 1;
        });
      }
    };
  });
  const streams = () => app(() => window.openedStreams);
  const ticketOnly = (url, token) => /[?&]ticket=[^&]+/.test(url) && !/[?&]token=/.test(url)
    && !url.includes(token) && !url.includes(encodeURIComponent(token));

  try {
    let token;
    await t.test('the first stream opens with a ticket, not the token', async () => {
      await page.goto(server.base);
      await page.waitForSelector('[data-sample=bar]', { timeout: 30000 });
      await kit.openSample('bar');
      token = await app(() => window.tensepose.session.api.session.token);
      await waitFor(() => window.tensepose.state.stats.frame >= 1);
      const sockets = await streams();
      assert.ok(sockets.length >= 1, 'the page opened a stream');
      for (const { url } of sockets) assert.ok(ticketOnly(url, token), `stream URL ${url}`);
    });

    await t.test('left open across a restart on another --ws-port: reconnecting, then frames from the new port', async () => {
      await app(() => {
        window.connectionStates = [];
        window.tensepose.state.signals.connectionChanged.add(({ state }) => window.connectionStates.push(state));
      });
      const opened = (await streams()).length;
      const { port, wsPort } = server.ports;
      await server.stop();
      await waitFor(() => window.tensepose.state.connection.state === 'reconnecting');
      let newWsPort = await freePort();
      while (newWsPort === wsPort) newWsPort = await freePort();
      server = await startServer({ dataDir, ports: { port, wsPort: newWsPort },
        logName: 'tickets-server-restarted.log' });
      await waitFor(() => window.tensepose.state.connection.state === 'open');
      await waitFor(() => window.openedStreams.at(-1).frames >= 1); // frames on the new stream
      const sockets = await streams();
      const latest = sockets.at(-1);
      assert.ok(sockets.length > opened, 'the page opened a new stream');
      assert.match(latest.url, new RegExp(`^ws://[^/]+:${newWsPort}/`), 'on the new port');
      assert.ok(ticketOnly(latest.url, token), `with a new ticket, not the token: ${latest.url}`);
      const tickets = sockets.map(({ url }) => new URL(url).searchParams.get('ticket'));
      assert.equal(new Set(tickets).size, tickets.length, 'a ticket per connection');
      const states = await app(() => window.connectionStates);
      assert.ok(states.includes('reconnecting'), `states ${states}`);
      assert.ok(!states.includes('closed'), `never closed meanwhile: ${states}`);
      assert.equal(await page.locator('.toast-error').count(), 0, 'no error shown');
    });

    assert.deepEqual(kit.problems, [], 'no script errors in the page');
  } finally {
    await kit.close();
    await server.stop();
    rmSync(dataDir, { recursive: true, force: true });
  }
});
