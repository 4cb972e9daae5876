// StatusBar: connection state and the live numbers: frames per second shown, edit-to-frame
// latency measured by the page, the server's solve / encode / edit-to-frame times, decode time
// in the worker, dropped frames, and the model's size.

import { el } from './dom.js';

const LABELS = {
  connecting: 'connecting…', open: 'live', reconnecting: 'reconnecting…', closed: 'offline',
};

export function mountStatusBar(container, state) {
  const dot = el('span', { class: 'dot' });
  const connection = el('span', { class: 'connection', 'data-testid': 'connection' }, dot,
    el('span', { class: 'connection-label' }, 'offline'));
  const fields = {};
  const field = (key, label, title) => {
    fields[key] = el('b', { 'data-testid': `stat-${key}` }, '–');
    return el('span', { class: 'stat', title }, `${label} `, fields[key]);
  };
  const model = el('span', { class: 'stat model' }, '');
  container.append(connection,
    field('fps', 'fps', 'frames shown per second'),
    field('latency', 'latency', 'from sending an edit to showing its frame (measured here)'),
    field('server', 'server', 'server edit-to-frame time'),
    field('solve', 'solve', 'STGM solve time per frame'),
    field('encode', 'encode', 'Draco encode time per frame'),
    field('decode', 'decode', 'Draco decode + normals in the worker'),
    field('dropped', 'dropped', 'stale frames skipped (here + on the server)'),
    model);

  state.signals.connectionChanged.add(({ state: s, detail }) => {
    connection.dataset.state = s;
    connection.title = detail;
    connection.querySelector('.connection-label').textContent = LABELS[s] ?? s;
  });
  const ms = (value) => (Number.isFinite(value) ? `${value.toFixed(1)} ms` : '–');
  state.signals.statsChanged.add((stats) => {
    fields.fps.textContent = Number.isFinite(stats.fps) ? String(stats.fps) : '–';
    fields.latency.textContent = ms(stats.latencyMs);
    fields.server.textContent = ms(stats.serverLatencyMs);
    fields.solve.textContent = ms(stats.solveMs);
    fields.encode.textContent = ms(stats.encodeMs);
    fields.decode.textContent = ms(stats.decodeMs);
    fields.dropped.textContent = String((stats.dropped ?? 0) + (stats.serverDropped ?? 0));
  });
  state.signals.sessionChanged.add((session) => {
    model.textContent = session
      ? `${session.vertices.toLocaleString()} vertices · ${session.faces.toLocaleString()} faces` : '';
  });
}
