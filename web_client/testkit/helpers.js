// Test helpers: loads three's Draco decoder (examples/jsm/libs/draco/) under node the way the
// frame worker does in the browser (evaluate the wrapper, hand it the wasm bytes), and builds
// frames around payloads.
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { FRAME_HEADER_BYTES, FRAME_MAGIC } from '../js/net/FrameHeader.js';

const root = fileURLToPath(new URL('..', import.meta.url));
export const dracoDir = `${root}node_modules/three/examples/jsm/libs/draco/`;

export function fixture(name) {
  return new Uint8Array(readFileSync(fileURLToPath(new URL(`fixtures/${name}`, import.meta.url))));
}

export function fixtureInfo() {
  return JSON.parse(new TextDecoder().decode(fixture('fixtures.json')));
}

export function dracoWrapperSource() {
  return readFileSync(`${dracoDir}draco_wasm_wrapper.js`, 'utf8');
}

export function dracoWasm() {
  return readFileSync(`${dracoDir}draco_decoder.wasm`);
}

// A frame (protocol/README.md section 6) around `payload`; step defaults to the fixtures' grid.
export function frameBytes({ frame, editSeq, vertexCount, payload, version = 2, codec = 2,
  step = fixtureInfo().grid.step }) {
  const bytes = new Uint8Array(FRAME_HEADER_BYTES + payload.byteLength);
  const view = new DataView(bytes.buffer);
  for (let i = 0; i < 4; i++) view.setUint8(i, FRAME_MAGIC.charCodeAt(i));
  view.setUint16(4, version, true);
  view.setUint16(6, codec, true);
  view.setUint32(8, frame, true);
  view.setUint32(12, editSeq, true);
  view.setUint32(16, vertexCount, true);
  view.setUint32(20, payload.byteLength, true);
  view.setFloat64(24, step, true);
  bytes.set(payload, FRAME_HEADER_BYTES);
  return bytes.buffer;
}
