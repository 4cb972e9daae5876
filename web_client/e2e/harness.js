// harness: what the end-to-end tests need around the page. Finds the real tensepose-server
// binary (TENSEPOSE_SERVER, else build/*/bin/tensepose-server), starts it on free loopback ports
// with a temporary --data dir and --web web_client, launches Debian's chromium through
// playwright-core (never a downloaded browser), and writes screenshots and logs to
// test-artifacts/e2e/ at the repository root.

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
  if (!existsSync(CHROMIUM)) return `no chromium at ${CHROMIUM} (apt-get install chromium)`;
  return null;
}

function freePort() {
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

// Starts the server; resolves to {base, stop()}. dataDir may be given to restart on the same data.
export async function startServer({ dataDir, logName = 'server.log', ports } = {}) {
  mkdirSync(artifactsDir, { recursive: true });
  const data = dataDir ?? mkdtempSync(join(tmpdir(), 'tensepose-e2e-'));
  const port = ports?.port ?? await freePort();
  const wsPort = ports?.wsPort ?? await freePort();
  const log = createWriteStream(join(artifactsDir, logName), { flags: 'a' });
  const child = spawn(findServer(), ['--port', String(port), '--ws-port', String(wsPort),
    '--data', data, '--web', webDir], { stdio: ['ignore', 'pipe', 'pipe'] });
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
  const { chromium } = await import('playwright-core');
  return chromium.launch({
    executablePath: CHROMIUM,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
  });
}

export function screenshotPath(name) {
  mkdirSync(artifactsDir, { recursive: true });
  return join(artifactsDir, `${name}.png`);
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
