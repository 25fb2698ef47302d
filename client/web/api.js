// The REST calls the monitor makes of the server that served it: JSON in and out, the access
// token of the page's address (?token=...) sent along, errors as exceptions that say what failed.

const token = new URLSearchParams(location.search).get("token") || "";

export class ApiError extends Error {
  constructor(status, code, message) {
    super(message);
    this.status = status;  // 0: the server could not be reached
    this.code = code;
  }
}

export function withToken(query) {
  if (token) query.set("token", token);
  return query;
}

export async function api(path, { method = "GET", body, timeoutMs = 10000 } = {}) {
  const headers = {};
  if (token) headers.Authorization = `Bearer ${token}`;
  if (body !== undefined) headers["Content-Type"] = "application/json";
  let reply;
  try {
    reply = await fetch(path, {
      method, headers, body: body === undefined ? undefined : JSON.stringify(body),
      signal: AbortSignal.timeout(timeoutMs), cache: "no-store",
    });
  } catch (e) {
    throw new ApiError(0, "unreachable", `the server cannot be reached (${e.message})`);
  }
  const text = await reply.text();
  let json = null;
  try { json = text ? JSON.parse(text) : null; } catch { /* not JSON */ }
  if (!reply.ok) {
    const e = json && json.error ? json.error : {};
    throw new ApiError(reply.status, e.code || "http_" + reply.status,
                       e.message || `${method} ${path}: HTTP ${reply.status}`);
  }
  return json;
}

export function sessionPath(id, rest = "") {
  return `/api/v1/sessions/${encodeURIComponent(id)}${rest}`;
}
