// Test helpers: loads three's Draco decoder (examples/jsm/libs/draco/) under node the way the
// frame worker does in the browser (evaluate the wrapper, hand it the wasm bytes), and builds
// frames around payloads.
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { FRAME_HEADER_BYTES, FRAME_JOINT_BYTES, FRAME_MAGIC } from '../js/net/FrameHeader.js';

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

// A frame (protocol/README.md section 6) around `payload` with the joint states `joints`
// ([{position, rotation, fixed}], or flags in place of fixed) naming skin `skinVersion` (0:
// none); step defaults to the fixtures' grid.
export function frameBytes({ frame, editSeq, vertexCount, payload, joints = [], version = 5,
  codec = 4, step = fixtureInfo().grid.step, skinVersion = 0 }) {
  const jointBytes = FRAME_JOINT_BYTES * joints.length;
  const bytes = new Uint8Array(FRAME_HEADER_BYTES + jointBytes + payload.byteLength);
  const view = new DataView(bytes.buffer);
  for (let i = 0; i < 4; i++) view.setUint8(i, FRAME_MAGIC.charCodeAt(i));
  view.setUint16(4, version, true);
  view.setUint16(6, codec, true);
  view.setUint32(8, frame, true);
  view.setUint32(12, editSeq, true);
  view.setUint32(16, vertexCount, true);
  view.setUint32(20, payload.byteLength, true);
  view.setFloat64(24, step, true);
  view.setUint32(32, joints.length, true);
  view.setUint32(36, jointBytes, true);
  view.setUint32(40, skinVersion, true);
  joints.forEach((joint, j) => {
    const at = FRAME_HEADER_BYTES + j * FRAME_JOINT_BYTES;
    [...joint.position, ...joint.rotation].forEach((v, i) => view.setFloat64(at + 8 * i, v, true));
    view.setUint32(at + 56, joint.flags ?? (joint.fixed ? 1 : 0), true);
  });
  bytes.set(payload, FRAME_HEADER_BYTES + jointBytes);
  return bytes.buffer;
}
