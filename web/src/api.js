// The engramd API as the console uses it (docs/api.md): bearer token from
// sessionStorage, JSON in and out, and every failure turned into an
// ApiError carrying the server's own code and message.

const TOKEN_KEY = 'engram.token';

export class ApiError extends Error {
  constructor(status, code, message) {
    super(message);
    this.status = status;
    this.code = code;
  }
  // What the console shows: the server's words.
  toString() {
    return `${this.code}: ${this.message}`;
  }
}

export function token() {
  return sessionStorage.getItem(TOKEN_KEY) || '';
}

export function setToken(secret) {
  if (secret) sessionStorage.setItem(TOKEN_KEY, secret);
  else sessionStorage.removeItem(TOKEN_KEY);
}

// One request. Resolves to the parsed JSON body, or null for 204; rejects
// with ApiError (the server's error body when there is one).
export async function call(method, path, body) {
  const headers = { Authorization: `Bearer ${token()}` };
  const init = { method, headers };
  if (body !== undefined) {
    headers['Content-Type'] = 'application/json';
    init.body = JSON.stringify(body);
  }
  let res;
  try {
    res = await fetch(path, init);
  } catch (e) {
    throw new ApiError(0, 'UNAVAILABLE', `engramd did not answer (${e.message})`);
  }
  if (res.status === 204) return null;
  const text = await res.text();
  let json = null;
  try {
    json = text ? JSON.parse(text) : null;
  } catch {
    json = null;
  }
  if (!res.ok) {
    const err = json && json.error;
    throw new ApiError(res.status, err ? err.code : `HTTP_${res.status}`,
                       err ? err.message : text || res.statusText);
  }
  return json;
}

export const get = (path) => call('GET', path);
export const post = (path, body) => call('POST', path, body ?? {});
export const del = (path) => call('DELETE', path);

export const seg = (s) => encodeURIComponent(s);

// base64 -> Float32Array of little-endian float32 (xyz32, xyzrgb32).
export function decodeFloats(b64) {
  // The built-in decoder where the browser has one (Chromium 140+, Firefox
  // 133+, Safari 18.2+), else atob.
  if (typeof Uint8Array.fromBase64 === 'function') {
    const u8 = Uint8Array.fromBase64(b64);
    return new Float32Array(u8.buffer, u8.byteOffset, u8.length >> 2);
  }
  const bin = atob(b64);
  const n = bin.length;
  const bytes = new Uint8Array(n);
  for (let i = 0; i < n; ++i) bytes[i] = bin.charCodeAt(i);
  return new Float32Array(bytes.buffer, 0, n >> 2);
}
