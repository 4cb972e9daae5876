// Decodes a tensepose frame with the browser's Draco decoder (three.js
// examples/jsm/libs/draco/draco_decoder.js, the one the web client loads) and compares it,
// vertex by vertex, with expected positions.
//
//   node browser_decoder_check.cjs FRAME.bin EXPECTED.f64 BOUND DRACO_DECODER_JS
//
// EXPECTED.f64: 3 * V little-endian doubles. Exit 0 when every coordinate is within BOUND;
// prints one JSON line {"vertices", "worst", "bound"} either way.
'use strict';
const fs = require('fs');

const [frameFile, expectedFile, boundText, decoderPath] = process.argv.slice(2);
const bound = Number(boundText);

function fail(message) {
  console.error(message);
  process.exit(1);
}

// The decoder is a classic script (the browser loads it with a <script>/importScripts), and
// web_client/package.json declares ES modules, so evaluate it as a script rather than require it.
function loadDecoderModule(path) {
  const module = { exports: {} };
  new Function('module', 'exports', 'require', '__filename', '__dirname', fs.readFileSync(path, 'utf8'))(
    module, module.exports, require, path, require('path').dirname(path));
  return module.exports;
}

loadDecoderModule(decoderPath)().then((draco) => {
  const bytes = fs.readFileSync(frameFile);
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (view.getUint32(0, true) !== 0x52465054) fail('not a TPFR frame');
  if (view.getUint16(4, true) !== 1 || view.getUint16(6, true) !== 1) fail('unknown version or codec');
  const vertices = view.getUint32(16, true);
  const payloadBytes = view.getUint32(20, true);
  if (bytes.byteLength !== 24 + payloadBytes) fail('length does not match the header');
  const payload = new Int8Array(bytes.buffer, bytes.byteOffset + 24, payloadBytes);

  const decoder = new draco.Decoder();
  const buffer = new draco.DecoderBuffer();
  buffer.Init(payload, payloadBytes);
  if (decoder.GetEncodedGeometryType(buffer) !== draco.POINT_CLOUD) fail('payload is not a point cloud');
  const cloud = new draco.PointCloud();
  const status = decoder.DecodeBufferToPointCloud(buffer, cloud);
  if (!status.ok()) fail('decode failed: ' + status.error_msg());
  if (cloud.num_points() !== vertices) fail('point count ' + cloud.num_points() + ' != ' + vertices);
  const attribute = decoder.GetAttribute(cloud, decoder.GetAttributeId(cloud, draco.POSITION));
  const values = new draco.DracoFloat32Array();
  decoder.GetAttributeFloatForAllPoints(cloud, attribute, values);

  const raw = fs.readFileSync(expectedFile);
  const expected = new Float64Array(raw.buffer.slice(raw.byteOffset, raw.byteOffset + raw.byteLength));
  if (expected.length !== 3 * vertices || values.size() !== 3 * vertices) fail('sizes differ');
  let worst = 0;
  for (let i = 0; i < expected.length; ++i) worst = Math.max(worst, Math.abs(values.GetValue(i) - expected[i]));
  console.log(JSON.stringify({ vertices, worst, bound }));
  draco.destroy(values);
  draco.destroy(cloud);
  draco.destroy(buffer);
  draco.destroy(decoder);
  process.exit(worst <= bound ? 0 : 1);
});
