// Decodes a tensepose frame with the web client's own frame-decoding code (web_client/js/net/
// FrameDecoding.js, the logic of its frame worker) running three.js's Draco decoder
// (examples/jsm/libs/draco/, the files the page loads), after the served rest mesh, and compares
// the positions vertex by vertex with expected ones. The frame's prediction (the linear blend of
// the skin basis, protocol/README.md section 6.1) is computed in JavaScript: a rounding that
// differed from the server's by one step anywhere would show as an error past BOUND.
//
//   node browser_decoder_check.cjs MESH.drc SKIN.bin FRAME.bin EXPECTED.f64 BOUND DRACO_DECODER_JS
//
// MESH.drc: GET /mesh of the session; SKIN.bin: its GET /skin; EXPECTED.f64: 3 * V little-endian doubles; the decoder
// directory is that of DRACO_DECODER_JS. Exit 0 when every coordinate is within BOUND; prints
// one JSON line {"vertices", "worst", "bound", "bytes_per_vertex"} either way (payload bytes: the
// 44-byte header and the 60-byte joint records are not counted).
'use strict';
const fs = require('fs');
const path = require('path');
const { pathToFileURL } = require('url');

const [meshFile, skinFile, frameFile, expectedFile, boundText, decoderJs] = process.argv.slice(2);
const bound = Number(boundText);

function fail(message) {
  console.error(message);
  process.exit(1);
}

function arrayBuffer(file) {
  const b = fs.readFileSync(file);
  return b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength);
}

(async () => {
  const js = path.join(__dirname, '..', '..', 'web_client', 'js', 'net', 'FrameDecoding.js');
  const { FrameDecodingCore, instantiateDraco } = await import(pathToFileURL(js).href);
  const dir = path.dirname(decoderJs);
  const posted = [];
  const core = new FrameDecodingCore((message) => posted.push(message), async () =>
    instantiateDraco(fs.readFileSync(path.join(dir, 'draco_wasm_wrapper.js'), 'utf8'),
      fs.readFileSync(path.join(dir, 'draco_decoder.wasm'))));
  await core.handle({ type: 'init', decoderPath: dir + '/' });
  if (posted.shift()?.type !== 'ready') fail('decoder did not load');
  await core.handle({ type: 'mesh', id: 1, buffer: arrayBuffer(meshFile) });
  const mesh = posted.shift();
  if (mesh?.type !== 'mesh') fail('mesh: ' + mesh?.message);
  await core.handle({ type: 'skin', buffer: arrayBuffer(skinFile) });
  const skin = posted.shift();
  if (skin?.type !== 'skin') fail('skin: ' + skin?.message);
  const frameBytes = arrayBuffer(frameFile);
  await core.handle({ type: 'frame', buffer: frameBytes });
  const frame = posted.shift();
  if (frame?.type !== 'frame') fail('frame: ' + frame?.message);
  const raw = fs.readFileSync(expectedFile);
  const expected = new Float64Array(raw.buffer.slice(raw.byteOffset, raw.byteOffset + raw.byteLength));
  if (expected.length !== frame.positions.length) fail('sizes differ');
  let worst = 0;
  for (let i = 0; i < expected.length; ++i) {
    worst = Math.max(worst, Math.abs(frame.positions[i] - expected[i]));
  }
  const vertices = frame.vertexCount;
  console.log(JSON.stringify({ vertices, worst, bound,
    bytes_per_vertex: (frameBytes.byteLength - 44 - 60 * frame.joints.length) / vertices }));
  process.exit(worst <= bound ? 0 : 1);
})().catch((error) => fail(String(error.stack ?? error)));
