// harness: what the end-to-end tests need around the page. Finds the real tensepose-server
// binary (TENSEPOSE_SERVER, else build/*/bin/tensepose-server), starts it on free loopback ports
// with a temporary --data dir and --web web_client, launches Debian's chromium or Firefox ESR
// through playwright-core (never a downloaded browser; TENSEPOSE_BROWSER=chromium|firefox,
// default chromium), and writes screenshots and logs to test-artifacts/e2e/ at the repository
// root, Firefox's with a "firefox-" prefix so a run in each browser keeps both.

import { spawn } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, readdirSync, rmSync, createWriteStream } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { createServer } from 'node:net';
import { fileURLToPath } from 'node:url';

export const webDir = fileURLToPath(new URL('..', import.meta.url));
export const repoRoot = resolve(webDir, '..');
export const artifactsDir = join(repoRoot, 'test-artifacts', 'e2e');
export const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';
export const FIREFOX = process.env.FIREFOX ?? '/usr/bin/firefox-esr';
export const BROWSER = process.env.TENSEPOSE_BROWSER || 'chromium';
if (!['chromium', 'firefox'].includes(BROWSER)) {
  throw new Error(`TENSEPOSE_BROWSER=${BROWSER}: expected chromium or firefox`);
}
// Artefact names: chromium's as they always were, Firefox's prefixed.
const prefix = BROWSER === 'chromium' ? '' : `${BROWSER}-`;

export function findServer() {
  if (process.env.TENSEPOSE_SERVER) {
    return existsSync(process.env.TENSEPOSE_SERVER) ? process.env.TENSEPOSE_SERVER : null;
  }
  const build = join(repoRoot, 'build');
  if (!existsSync(build)) return null;
  for (const preset of readdirSync(build).sort()) {
    const candidate = join(build, preset, 'bin', 'tensepose-server');
    if (existsSync(candidate)) return candidate;
  }
  return null;
}

// Why the suite cannot run here, or null when it can.
export function skipReason() {
  if (!findServer()) {
    return 'tensepose-server not found: build it (build/*/bin/tensepose-server) or set TENSEPOSE_SERVER';
  }
  if (BROWSER === 'chromium' && !existsSync(CHROMIUM)) {
    return `no chromium at ${CHROMIUM} (apt-get install chromium, or set CHROMIUM)`;
  }
  if (BROWSER === 'firefox' && !existsSync(FIREFOX)) {
    return `no Firefox at ${FIREFOX} (apt-get install firefox-esr, or set FIREFOX)`;
  }
  return null;
}

export function freePort() {
  return new Promise((resolvePort, reject) => {
    const server = createServer();
    server.once('error', reject);
    server.listen(0, '127.0.0.1', () => {
      const { port } = server.address();
      server.close(() => resolvePort(port));
    });
  });
}

async function waitForHealth(base, child, deadlineMs) {
  const deadline = Date.now() + deadlineMs;
  while (Date.now() < deadline) {
    if (child.exitCode !== null) throw new Error(`tensepose-server exited with ${child.exitCode}`);
    try {
      const response = await fetch(`${base}/api/v1/health`);
      if (response.ok) return;
    } catch {
      // not listening yet
    }
    await new Promise((r) => setTimeout(r, 100));
  }
  throw new Error(`tensepose-server did not answer /api/v1/health within ${deadlineMs} ms`);
}

// Starts the server; resolves to {base, stop()}. dataDir may be given to restart on the same data;
// args: more server flags.
export async function startServer({ dataDir, logName = 'server.log', ports, args = [] } = {}) {
  mkdirSync(artifactsDir, { recursive: true });
  const data = dataDir ?? mkdtempSync(join(tmpdir(), 'tensepose-e2e-'));
  const port = ports?.port ?? await freePort();
  const wsPort = ports?.wsPort ?? await freePort();
  const log = createWriteStream(artifactPath(logName), { flags: 'a' });
  const child = spawn(findServer(), ['--port', String(port), '--ws-port', String(wsPort),
    '--data', data, '--web', webDir, ...args], { stdio: ['ignore', 'pipe', 'pipe'] });
  child.stdout.pipe(log);
  child.stderr.pipe(log);
  const base = `http://127.0.0.1:${port}`;
  try {
    await waitForHealth(base, child, 20000);
  } catch (error) {
    child.kill('SIGKILL');
    throw error;
  }
  return {
    base,
    dataDir: data,
    ports: { port, wsPort },
    async stop({ keepData = false } = {}) {
      if (child.exitCode === null) {
        const exited = new Promise((r) => child.once('exit', r));
        child.kill('SIGTERM');
        const timer = setTimeout(() => child.kill('SIGKILL'), 5000);
        await exited;
        clearTimeout(timer);
      }
      if (!keepData && !dataDir) rmSync(data, { recursive: true, force: true });
    },
  };
}

export async function launchBrowser() {
  const { chromium, firefox } = await import('playwright-core');
  if (BROWSER === 'firefox') return launchFirefox(firefox);
  return chromium.launch({
    executablePath: CHROMIUM,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
  });
}

// Stock Firefox (Debian's ESR), driven over WebDriver BiDi: playwright-core sends channels
// named "moz-*" to its BiDi Firefox launcher rather than to its patched (Juggler) Firefox.
async function launchFirefox(firefox) {
  const browser = await firefox.launch({
    channel: 'moz-firefox',
    executablePath: FIREFOX,
    headless: true,
    // Headless Firefox has no WebGL out of the box (getContext returns null). Its graphics
    // blocklist refuses it ("AllowWebgl2:false restricts context creation on this system"),
    // and past the blocklist WebGL asks GLX for a context, which needs an X server
    // ("tryNativeGL", "Exhausted GL driver options"). webgl.force-enabled skips the
    // blocklist; MOZ_WEBGL_FORCE_EGL=1 makes WebGL use EGL, where Mesa makes a context without
    // any display, on llvmpipe (software: libegl1 + libgl1-mesa-dri). Both are needed; with
    // both, Firefox ESR 153 on Debian 12 reports WebGL 1 and 2 on "llvmpipe". Also tried:
    // LIBGL_ALWAYS_SOFTWARE, EGL_PLATFORM=surfaceless, MOZ_X11_EGL, gfx.x11-egl.force-enabled;
    // none is needed, and none helps without MOZ_WEBGL_FORCE_EGL.
    firefoxUserPrefs: { 'webgl.force-enabled': true },
    env: { ...process.env, MOZ_WEBGL_FORCE_EGL: '1' },
  });
  const session = bidiSession(browser);
  tolerateMissingBidiCommand(session, 'emulation.setMediaFeaturesOverride');
  identifyDownloads(session);
  return browser;
}

// playwright-core's in-process BiDi session of a launched Firefox. The two shims below are for
// gaps between playwright-core 1.66 and Firefox ESR 153, not for anything the page does; they
// reach into playwright's server-side objects (toImpl), which are not public API, so if those
// change this fails loudly rather than quietly testing something else.
function bidiSession(browser) {
  const session = browser._connection?.toImpl?.(browser)?._browserSession;
  const transport = session?.connection?._transport;
  if (typeof session?.send !== 'function' || typeof transport?.onmessage !== 'function') {
    throw new Error('cannot reach the WebDriver BiDi session inside playwright-core (upgraded?)');
  }
  return session;
}

// playwright-core sends emulation.setMediaFeaturesOverride (to emulate prefers-color-scheme)
// whenever it creates a browser context, and Firefox ESR 153's BiDi has no such command yet, so
// every newPage() fails with "Protocol error (emulation.setMediaFeaturesOverride): unknown
// command". The page never reads prefers-color-scheme: answer that one command, only when
// Firefox does not know it, as if it had succeeded.
function tolerateMissingBidiCommand(session, method) {
  const send = session.send.bind(session);
  session.send = async (name, params) => {
    try {
      return await send(name, params);
    } catch (error) {
      if (name === method && /unknown command/.test(error.message)) return {};
      throw error;
    }
  };
}

// Firefox ESR 153 does download the file (into the folder playwright set with
// browser.setDownloadBehavior) and sends browsingContext.downloadWillBegin and downloadEnd, but
// with "navigation": null and no "download" id, and playwright-core drops download events that
// carry neither, so page.waitForEvent('download') never resolves. Give such a pair the same id
// (context and URL: the page's downloads are blob: URLs, each unique) before playwright reads
// them; everything else passes through untouched.
function identifyDownloads(session) {
  const transport = session.connection._transport;
  const dispatch = transport.onmessage;
  transport.onmessage = (message) => {
    const { method, params } = message;
    if ((method === 'browsingContext.downloadWillBegin' || method === 'browsingContext.downloadEnd')
      && params && !params.download && !params.navigation) {
      params.download = `${params.context} ${params.url}`;
    }
    dispatch(message);
  };
}

// A file in test-artifacts/e2e/, named for the browser under test.
export function artifactPath(name) {
  mkdirSync(artifactsDir, { recursive: true });
  return join(artifactsDir, `${prefix}${name}`);
}

export function screenshotPath(name) {
  return artifactPath(`${name}.png`);
}

// The "v x y z" lines of an OBJ file, in file order, as one flat array.
export function objVertices(text) {
  const out = [];
  for (const line of text.split('\n')) {
    if (!line.startsWith('v ')) continue;
    const [, x, y, z] = line.trim().split(/\s+/);
    out.push(Number(x), Number(y), Number(z));
  }
  return out;
}
