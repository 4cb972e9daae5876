// The client's protocol module: documents it sends have exactly the wire shape of
// protocol/README.md, and server messages are checked with the path of a bad field.
import test from 'node:test';
import assert from 'node:assert/strict';
import {
  ApiError, ProtocolError, describeError, errorFromResponse, formatFromFileName, helloMessage,
  parseJointWeights, parsePick, parseRegions, parseServerMessage, parseSessionCreated,
  parseSkeleton, parseStreamTicket, poseDocument, poseMessage, sessionDocumentMesh, skeletonDocument,
  isRetryable, retryAfterMs, ticketStreamUrl,
} from '../js/net/Protocol.js';

test('UploadFormatComesFromTheFileExtension', () => {
  assert.equal(formatFromFileName('Horse.PLY'), 'ply');
  assert.equal(formatFromFileName('a.b.glb'), 'glb');
  assert.equal(formatFromFileName('Scene.GLTF'), 'gltf');
  assert.equal(formatFromFileName('notes.txt'), null);
  assert.equal(formatFromFileName('noext'), null);
});

test('ServerErrorBodyBecomesAnApiError', () => {
  const error = errorFromResponse(400, JSON.stringify({ error: { code: 'invalid_field',
    message: 'expected a finite number', path: '/joints/3/position/1' } }));
  assert.ok(error instanceof ApiError);
  assert.equal(error.status, 400);
  assert.equal(error.code, 'invalid_field');
  assert.equal(error.path, '/joints/3/position/1');
  assert.equal(describeError(error), 'Expected a finite number. (field /joints/3/position/1)');
});

test('NonJsonErrorBodyStillGivesAReadableError', () => {
  const error = errorFromResponse(502, '<html>Bad gateway</html>');
  assert.equal(error.code, 'internal');
  assert.match(describeError(error), /HTTP 502/);
});

test('UserCausedErrorsComeWithAdvice', () => {
  const error = new ApiError({ status: 422, code: 'ray_miss', message: 'the ray misses the mesh' });
  assert.equal(describeError(error), 'The ray misses the mesh. Click on the model itself.');
});

test('SessionCreatedIsCheckedFieldByField', () => {
  const body = { id: 'a'.repeat(32), token: 't', vertices: 10, faces: 16,
    bbox: { min: [0, 0, 0], max: [1, 1, 1] }, stream: 'ws://h:1/s?token=t', skeleton: true,
    weights: false };
  const session = parseSessionCreated(body);
  assert.equal(session.vertices, 10);
  assert.equal(session.hasSkeleton, true);
  assert.throws(() => parseSessionCreated({ ...body, bbox: { min: [0, 0], max: [1, 1, 1] } }),
    (error) => error instanceof ProtocolError && error.path === '/bbox/min');
});

test('TheTicketStreamUrlReplacesTheTokenWithTheTicket', () => {
  assert.equal(ticketStreamUrl('ws://h:9/x?token=secret', 'a+b'), 'ws://h:9/x?ticket=a%2Bb');
  assert.equal(ticketStreamUrl('ws://h:9/x', 't'), 'ws://h:9/x?ticket=t');
  assert.deepEqual(parseStreamTicket({ ticket: 'T', expires_in_s: 30, stream: 'ws://h/x?ticket=T' }),
    { ticket: 'T' });
  assert.throws(() => parseStreamTicket({ ticket: 3 }),
    (error) => error instanceof ProtocolError && error.path === '/ticket');
});

test('BusyMovingAndProxyErrorsAreRetryableAuthAndBadRequestsAreNot', () => {
  const busy = errorFromResponse(503,
    '{"error":{"code":"server_busy","message":"busy","path":""}}', retryAfterMs('1'));
  assert.equal(busy.retryAfterMs, 1000);
  assert.ok(isRetryable(busy));
  assert.ok(isRetryable(errorFromResponse(503,
    '{"error":{"code":"session_moving","message":"moving","path":""}}', 1000)));
  assert.ok(isRetryable(errorFromResponse(502, '<html>bad gateway</html>')));
  assert.ok(isRetryable(errorFromResponse(504, '')));
  assert.ok(isRetryable(new ApiError({ code: 'network', message: 'down' })));
  assert.ok(isRetryable(errorFromResponse(429,
    '{"error":{"code":"rate_limited","message":"slow down","path":""}}', 1000)));
  assert.ok(!isRetryable(errorFromResponse(404,
    '{"error":{"code":"not_found","message":"gone","path":""}}')));
  assert.ok(!isRetryable(errorFromResponse(401, '')));
  assert.ok(!isRetryable(new Error('not an API error')));
  assert.equal(retryAfterMs(null), null);
  assert.equal(retryAfterMs('Thu, 01 Jan 1970 00:00:05 GMT', 2000), 3000);
});

const bound = {
  joints: [
    { id: 'hip', position: [0, 1, 0], alpha: 1, beta: 2, seed_faces: [3, 9] },
    { id: 'knee', position: [0, 0.5, 0], alpha: 0.5, beta: 1, seed_faces: [4, -1] },
  ],
  segments: [['hip', 'knee']],
  stiffness: 1.2,
  gamma: 0,
};

test('SkeletonRoundTripsThroughTheWireDocument', () => {
  const skeleton = parseSkeleton(bound);
  assert.deepEqual(skeleton.joints[1].seedFaces, [4, -1]);
  assert.deepEqual(skeletonDocument(skeleton), bound);
});

test('SkeletonWithoutSeedFacesSendsNone', () => {
  const doc = skeletonDocument({ joints: [{ id: 'a', position: [1, 2, 3], alpha: 1, beta: 1,
    seedFaces: null }], segments: [], stiffness: 1, gamma: 1.5 });
  assert.equal('seed_faces' in doc.joints[0], false);
});

test('SkeletonSegmentNamingAnUnknownJointIsRefusedWithItsPath', () => {
  assert.throws(() => parseSkeleton({ ...bound, segments: [['hip', 'toe']] }),
    (error) => error.path === '/segments/0/1');
});

test('PickAnswerIsChecked', () => {
  assert.deepEqual(parsePick({ position: [1, 0, 0], seed_faces: [120, 977], hits: 2 }),
    { position: [1, 0, 0], seedFaces: [120, 977] });
  assert.throws(() => parsePick({ position: [1, 0, 'x'], seed_faces: [1, 2] }),
    (error) => error.path === '/position/2');
});

test('PoseDocumentIsAPartialUpdateUnlessReplace', () => {
  const doc = poseDocument([
    { id: 'knee', fixed: true, position: [0.1, 0.5, 0], rotation: [0, 0, 0.38, 0.92] },
    { id: 'foot', fixed: false, position: [9, 9, 9] },
  ]);
  assert.deepEqual(doc, { joints: [
    { id: 'knee', fixed: true, position: [0.1, 0.5, 0], rotation: [0, 0, 0.38, 0.92] },
    { id: 'foot', fixed: false },
  ] });
  assert.equal(poseDocument([], true).replace, true);
});

test('HelloAndPoseMessagesHaveTheWireShape', () => {
  assert.deepEqual(JSON.parse(helloMessage()), { type: 'hello', protocol: 5 });
  assert.deepEqual(JSON.parse(poseMessage(7, { joints: [] })),
    { type: 'pose', seq: 7, pose: { joints: [] } });
});

const quantization = { bits: 14, origin: [-6, -6, -6], range: 18, step: 0.0011, max_error: 0.00055 };

test('WelcomeIsParsedWithItsQuantizationGrid', () => {
  const welcome = parseServerMessage(JSON.stringify({ type: 'welcome', protocol: 5, session: 'abc',
    vertices: 1442, faces: 2880, codec: 1, frame: 13, edit_seq: 40, skeleton: true, weights: true,
    quantization }));
  assert.equal(welcome.editSeq, 40);
  assert.equal(welcome.quantization.maxError, 0.00055);
});

test('WelcomeOfAnotherProtocolVersionIsRefused', () => {
  assert.throws(() => parseServerMessage(JSON.stringify({ type: 'welcome', protocol: 1 })),
    (error) => error.path === '/protocol');
});

test('ErrorProgressStatsAndSkeletonMessagesAreParsed', () => {
  const error = parseServerMessage('{"type":"error","seq":17,"error":{"code":"unknown_id",' +
    '"message":"no joint \'kne\'","path":"/pose/joints/0/id"}}');
  assert.deepEqual(error, { type: 'error', seq: 17, error: { code: 'unknown_id',
    message: "no joint 'kne'", path: '/pose/joints/0/id' } });
  assert.equal(parseServerMessage('{"type":"progress","task":"weights","fraction":1.2}').fraction, 1);
  const stats = parseServerMessage(JSON.stringify({ type: 'stats', frames: 120, sent: 118,
    dropped: 2, edits: 400, coalesced: 280, solve_ms: 0.41, blend_ms: 0.12, encode_ms: 0.9,
    edit_to_frame_ms: 2.3 }));
  assert.equal(stats.editToFrameMs, 2.3);
  assert.equal(stats.solveMs, 0.41);
  const skeleton = parseServerMessage(JSON.stringify({ type: 'skeleton', skeleton: bound }));
  assert.equal(skeleton.skeleton.joints.length, 2);
});

test('UnknownMessageTypeIsToleratedAndNonJsonRefused', () => {
  assert.deepEqual(parseServerMessage('{"type":"future"}'), { type: 'unknown', name: 'future' });
  assert.throws(() => parseServerMessage('not json'), ProtocolError);
});

test('RegionsAndJointWeightsAreCheckedAgainstTheVertexCount', () => {
  const regions = parseRegions({ joints: ['a', 'b'], region: [0, 1, -1], offsets: [0, 1, 2, 2],
    joint: [0, 1], weight: [1, 1] }, 3);
  assert.deepEqual([...regions.regions], [0, 1, -1]);
  assert.throws(() => parseRegions({ joints: ['a'], region: [0, 1] }, 2),
    (error) => error.path === '/region/1');
  assert.throws(() => parseRegions({ joints: ['a'], region: [0] }, 2), /expected 2 regions/);
  const weights = parseJointWeights({ joint: 'a', weights: [0, 0.5, 1] }, 3);
  assert.equal(weights.weights[1], 0.5);
});

test('SessionFileIsCheckedAndItsMeshBytesExtracted', () => {
  const doc = { format: 'tensepose-session', version: 1,
    mesh: { encoding: 'draco', data: btoa('DRACO\u0002\u0002') }, skeleton: null, pose: { joints: [] },
    weights: false };
  assert.deepEqual([...sessionDocumentMesh(doc)], [68, 82, 65, 67, 79, 2, 2]);
  assert.throws(() => sessionDocumentMesh({ ...doc, format: 'x' }), (e) => e.path === '/format');
  assert.throws(() => sessionDocumentMesh({ ...doc, version: 2 }), (e) => e.path === '/version');
  assert.throws(() => sessionDocumentMesh({ ...doc, mesh: { encoding: 'draco', data: '%%%' } }),
    (e) => e.path === '/mesh/data');
});

test('JointNotPlacedYetIsSentAsARay', () => {
  const doc = skeletonDocument({ joints: [{ id: 'a', ray: { origin: [0, 0, 5], direction: [0, 0, -1] },
    alpha: 1, beta: 1 }], segments: [], stiffness: 1, gamma: 1.5 });
  assert.deepEqual(doc.joints[0], { id: 'a', ray: { origin: [0, 0, 5], direction: [0, 0, -1] },
    alpha: 1, beta: 1 });
});
