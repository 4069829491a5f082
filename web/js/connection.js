// The WebSocket link to `armrehab serve` (docs/protocol.md): the token of the page URL, commands
// with their replies, and automatic reconnection with backoff.

export const PROTOCOL_VERSION = 1;

// Reconnect delays: doubling from the first to the last [ms], with +-20 % jitter.
const BACKOFF_FIRST_MS = 500;
const BACKOFF_MAX_MS = 10000;

// The token of the page's own URL (?token=...), or "" without one.
export function pageToken() {
  return new URLSearchParams(location.search).get("token") || "";
}

// Headers for the token-protected HTTP routes (/api/...). The cookie that the server set when
// the page loaded with ?token= works too; the header makes the request independent of it.
export function authHeaders(token) {
  return token ? { Authorization: `Bearer ${token}` } : {};
}

// Connection status, as shown by the indicator:
//   connecting   - opening the WebSocket
//   connected    - hello received
//   refused      - the server refused the token (detail: "no token" or "wrong token")
//   disconnected - closed or unreachable; a reconnect is scheduled (detail: when)
export class Connection {
  // handlers: { status(status, detail), hello(msg), telemetry(msg), event(msg) }
  constructor(token, handlers) {
    this.token = token;
    this.handlers = handlers;
    this.ws = null;
    this.status = "connecting";
    this.nextId = 1;
    this.pending = new Map(); // id -> { resolve, type }
    this.attempt = 0;
    this.retryTimer = null;
  }

  get connected() {
    return this.status === "connected";
  }

  start() {
    this.open();
  }

  open() {
    this.retryTimer = null;
    this.setStatus("connecting", "");
    const scheme = location.protocol === "https:" ? "wss" : "ws";
    const url = `${scheme}://${location.host}/ws?token=${encodeURIComponent(this.token)}`;
    const ws = new WebSocket(url);
    this.ws = ws;
    let opened = false;
    ws.onopen = () => {
      opened = true;
    };
    ws.onmessage = (e) => this.receive(e.data);
    ws.onclose = () => {
      if (this.ws !== ws) return;
      this.ws = null;
      this.failPending("the connection closed before the reply");
      if (opened) {
        this.scheduleRetry("the connection closed");
      } else {
        this.classifyFailure();
      }
    };
  }

  // The upgrade failed: a browser does not tell why, so ask an HTTP route with the same token.
  async classifyFailure() {
    if (!this.token) {
      this.setStatus("refused", "no token: open the URL that armrehab serve printed");
      return;
    }
    let status = 0;
    try {
      const r = await fetch("/api/studies", {
        method: "HEAD",
        headers: authHeaders(this.token),
        credentials: "omit",
        cache: "no-store",
      });
      status = r.status;
    } catch {
      status = 0; // unreachable
    }
    if (status === 401) {
      this.setStatus("refused", "no token: open the URL that armrehab serve printed");
    } else if (status === 403) {
      this.setStatus("refused", "wrong token: open the URL that armrehab serve printed");
    } else {
      this.scheduleRetry(status === 0 ? "server unreachable" : "the WebSocket was refused");
    }
  }

  scheduleRetry(why) {
    const base = Math.min(BACKOFF_MAX_MS, BACKOFF_FIRST_MS * 2 ** this.attempt);
    const delay = base * (0.8 + 0.4 * Math.random());
    this.attempt += 1;
    this.setStatus("disconnected", `${why}; retrying in ${(delay / 1000).toFixed(1)} s`);
    this.retryTimer = setTimeout(() => this.open(), delay);
  }

  setStatus(status, detail) {
    this.status = status;
    this.handlers.status(status, detail);
  }

  receive(text) {
    let msg;
    try {
      msg = JSON.parse(text);
    } catch {
      return; // the server sends JSON only; ignore anything else
    }
    if (!msg || msg.v !== PROTOCOL_VERSION) return;
    switch (msg.type) {
      case "hello":
        this.attempt = 0;
        this.setStatus("connected", "");
        this.handlers.hello(msg);
        break;
      case "telemetry":
        this.handlers.telemetry(msg);
        break;
      case "event":
        this.handlers.event(msg);
        break;
      case "reply":
        this.settle(msg.id, msg);
        break;
      default:
        break; // a later server may add types: ignore them
    }
  }

  // Sends {"v":1,"id":..,"type":..,...fields}; resolves with the reply, or with a local failure
  // of the same shape ({ok:false, error:{code, reason}}) if it could not be sent, or if the
  // connection closed first. The server answers every command (with `timeout` after 1 s if the
  // executive does not confirm it), so there is no timer here.
  command(type, fields = {}, id = this.nextId++) {
    if (!this.ws || this.ws.readyState !== WebSocket.OPEN || !this.connected) {
      return Promise.resolve(localFailure(type, "not_sent", `not connected (${this.status})`));
    }
    const message = { v: PROTOCOL_VERSION, id, type, ...fields };
    return new Promise((resolve) => {
      this.pending.set(id, { resolve, type });
      this.ws.send(JSON.stringify(message));
    });
  }

  settle(id, reply) {
    const p = this.pending.get(id);
    if (!p) return; // a reply to nothing we wait for (e.g. a parse error, id null)
    this.pending.delete(id);
    p.resolve(reply);
  }

  failPending(reason) {
    for (const p of this.pending.values()) p.resolve(localFailure(p.type, "disconnected", reason));
    this.pending.clear();
  }
}

function localFailure(type, code, reason) {
  return { type: "reply", command: type, ok: false, local: true, error: { code, reason } };
}
