// ApiErrors: the errors the client meets on the wire, as values: a server message that breaks
// the contract (ProtocolError, with the JSON pointer of the bad field), an error the server or the
// network reported (ApiError, from the server's {"error": {code, message, path}} body of
// protocol/README.md section 2), whether asking again can succeed, and the sentence a person
// reads for it. Protocol.js re-exports them, so callers import from one place.

export class ProtocolError extends Error {
  constructor(message, path) {
    super(`${message} (at ${path || '/'})`);
    this.name = 'ProtocolError';
    this.path = path;
  }
}

// An error the server (or the network) reported: {status, code, message, path}, and the
// response's Retry-After in milliseconds (null without one).
export class ApiError extends Error {
  constructor({ status = 0, code, message, path = '', retryAfterMs = null }) {
    super(message);
    this.name = 'ApiError';
    this.status = status;
    this.code = code;
    this.path = path;
    this.retryAfterMs = retryAfterMs;
  }
}

// Whether asking again later can succeed (the cluster contract, contract-16): the network
// failed, the server is busy or its session is moving to another replica (503, with
// Retry-After), or a proxy found no server (502, 504); a limit with Retry-After (429).
export function isRetryable(error) {
  if (!(error instanceof ApiError)) return false;
  if (error.code === 'network') return true;
  if ([502, 503, 504].includes(error.status)) return true;
  return error.status === 429 && error.retryAfterMs !== null;
}

// A Retry-After header's delay in milliseconds (seconds, or an HTTP date), null if absent.
export function retryAfterMs(header, now = Date.now()) {
  if (header === null || header === undefined || header === '') return null;
  if (/^\d+$/.test(header.trim())) return Number(header.trim()) * 1000;
  const at = Date.parse(header);
  return Number.isNaN(at) ? null : Math.max(0, at - now);
}

// Builds the ApiError of a failed HTTP response from its status and body text.
export function errorFromResponse(status, bodyText, retryAfter = null) {
  let body = null;
  try {
    body = JSON.parse(bodyText);
  } catch {
    // Not JSON (a proxy's page, an empty body): fall through to the generic error.
  }
  const error = body && typeof body === 'object' ? body.error : null;
  if (error && typeof error.code === 'string' && typeof error.message === 'string') {
    return new ApiError({ status, code: error.code, message: error.message,
      path: typeof error.path === 'string' ? error.path : '', retryAfterMs: retryAfter });
  }
  return new ApiError({ status, code: status >= 500 ? 'internal' : 'http_error',
    message: `the server answered HTTP ${status}`, retryAfterMs: retryAfter });
}

// What a person should read for an error: the server's sentence, with what to do about it for
// the codes a user can cause, and the field when it points into a document.
const ADVICE = {
  ray_miss: 'Click on the model itself.',
  parse_error: 'Check that the file is a complete, valid mesh.',
  unsupported_format: 'Use OBJ, OFF, PLY, STL, DRC, GLB or a self-contained glTF.',
  payload_too_large: 'The file is larger than the server accepts.',
  limit_exceeded: 'Use a smaller mesh or fewer joints.',
  too_many_sessions: 'The server is full; try again later.',
  not_found: 'The session no longer exists on the server; load a model again.',
  conflict: 'Wait for the running task to finish, or build a skeleton first.',
  network: 'Check that the server is running.',
  timeout: 'The upload was too slow; try again.',
};

export function describeError(error) {
  if (!(error instanceof ApiError)) return String(error?.message ?? error);
  const sentence = error.message.replace(/\.?$/, '.');
  const where = error.path ? ` (field ${error.path})` : '';
  const advice = ADVICE[error.code] ? ` ${ADVICE[error.code]}` : '';
  return `${sentence.charAt(0).toUpperCase()}${sentence.slice(1)}${where}${advice}`;
}
