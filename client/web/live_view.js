// LiveView: a session's frames from /ws drawn on a canvas as they arrive — decoded off the main
// thread (createImageBitmap), only the newest — and the camera steered with mouse, touch and keys,
// sent to the server at most every kSendMs.

import { withToken } from "./api.js";

const kSendMs = 50;          // camera messages: at most 20 a second
const kRetryMs = [500, 8000];  // reconnect back-off, first and longest

// The 56-byte little-endian header before each JPEG (server/src/frame_header.h).
export function readFrameHeader(buffer) {
  if (buffer.byteLength < 56) return null;
  const v = new DataView(buffer);
  if (v.getUint32(0, true) !== 0x46545844) return null;  // "DXTF"
  return {
    size: v.getUint16(6, true), frame: Number(v.getBigUint64(8, true)),
    version: Number(v.getBigUint64(16, true)), sequence: Number(v.getBigUint64(24, true)),
    width: v.getUint16(32, true), height: v.getUint16(34, true), quality: v.getUint8(37),
    render_us: v.getUint32(40, true), encode_us: v.getUint32(44, true),
    latency_us: Number(v.getBigUint64(48, true)),
  };
}

export const kHomeCamera = { azimuth_rad: 0, elevation_rad: 0, zoom: 1, pan_x: 0, pan_y: 0 };

export class LiveView {
  // onFrame(header): after each frame drawn; onClose(event): the socket closed (it reconnects).
  constructor(canvas, { onFrame, onOpen, onClose }) {
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d");
    this.callbacks = { onFrame, onOpen, onClose };
    this.session = null;
    this.ws = null;
    this.retryMs = kRetryMs[0];
    this.retryTimer = null;
    this.latest = null;
    this.decoding = false;
    this.view = "iso";
    this.mode = "metal";
    this.camera = { ...kHomeCamera };
    this.sendTimer = null;
    this.lastSentAt = 0;
    this.bindInput();
    new ResizeObserver(() => this.changed()).observe(canvas);
  }

  size() {
    const r = this.canvas.getBoundingClientRect(), d = Math.min(window.devicePixelRatio || 1, 2);
    const side = (x) => Math.max(16, Math.min(4096, Math.round(x * d)));
    return { width: side(r.width), height: side(r.height) };
  }

  message() {
    return { view: this.view, mode: this.mode, ...this.camera, ...this.size() };
  }

  open(session) {
    this.session = session;
    this.retryMs = kRetryMs[0];
    this.reconnect(0);
  }

  reconnect(delayMs) {
    clearTimeout(this.retryTimer);
    if (this.ws) {
      this.ws.onclose = null;
      this.ws.close();
      this.ws = null;
    }
    this.retryTimer = setTimeout(() => this.connect(), delayMs);
  }

  connect() {
    const session = this.session;
    const m = this.message();
    const q = withToken(new URLSearchParams({ session, ...m }));
    const ws = new WebSocket(`${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/ws?${q}`);
    ws.binaryType = "arraybuffer";
    ws.onopen = () => {
      this.retryMs = kRetryMs[0];
      this.callbacks.onOpen?.();
    };
    ws.onmessage = (e) => {
      if (typeof e.data === "string") return;  // an error answer to a message: JSON, logged below
      const h = readFrameHeader(e.data);
      if (!h) return;
      this.latest = { h, buffer: e.data };
      this.draw();
    };
    ws.onclose = (e) => {
      if (this.ws !== ws) return;
      this.ws = null;
      this.callbacks.onClose?.(e);
      this.retryTimer = setTimeout(() => this.connect(), this.retryMs);
      this.retryMs = Math.min(this.retryMs * 2, kRetryMs[1]);
    };
    this.ws = ws;
  }

  async draw() {
    if (this.decoding || !this.latest) return;
    this.decoding = true;
    const { h, buffer } = this.latest;
    this.latest = null;
    try {
      const blob = new Blob([new Uint8Array(buffer, h.size)], { type: "image/jpeg" });
      const bitmap = await createImageBitmap(blob);
      if (this.canvas.width !== bitmap.width) this.canvas.width = bitmap.width;
      if (this.canvas.height !== bitmap.height) this.canvas.height = bitmap.height;
      this.ctx.drawImage(bitmap, 0, 0);
      bitmap.close();
      this.callbacks.onFrame?.(h);
    } catch (e) {
      console.warn("dextwin: a frame could not be decoded", e);
    } finally {
      this.decoding = false;
      if (this.latest) this.draw();
    }
  }

  // Sends the view now or, within kSendMs of the last message, once that much time has passed.
  changed() {
    if (this.sendTimer) return;
    const wait = Math.max(0, this.lastSentAt + kSendMs - performance.now());
    this.sendTimer = setTimeout(() => {
      this.sendTimer = null;
      this.lastSentAt = performance.now();
      this.sendJson(this.message());
    }, wait);
  }

  sendJson(message) {
    if (this.ws && this.ws.readyState === WebSocket.OPEN) {
      this.ws.send(JSON.stringify(message));
      return true;
    }
    return false;
  }

  setMode(mode) { this.mode = mode; this.changed(); }
  setView(view) { this.view = view; this.camera = { ...kHomeCamera }; this.changed(); }
  reset() { this.camera = { ...kHomeCamera }; this.changed(); }

  orbit(dx, dy) {
    this.camera.azimuth_rad -= dx * 0.008;
    this.camera.elevation_rad = Math.max(-1.5, Math.min(1.5, this.camera.elevation_rad + dy * 0.008));
    this.changed();
  }
  pan(dx, dy) {
    // Pixels to half view heights at the target: the part follows the pointer.
    const h = this.canvas.getBoundingClientRect().height || 1;
    const clamp = (v) => Math.max(-20, Math.min(20, v));
    this.camera.pan_x = clamp(this.camera.pan_x - 2 * dx / h);
    this.camera.pan_y = clamp(this.camera.pan_y + 2 * dy / h);
    this.changed();
  }
  zoomBy(factor) {
    this.camera.zoom = Math.max(1, Math.min(1000, this.camera.zoom * factor));
    this.changed();
  }

  bindInput() {
    const c = this.canvas;
    const pointers = new Map();  // id -> {x, y}
    let pinch = 0;
    c.addEventListener("contextmenu", (e) => e.preventDefault());
    c.addEventListener("pointerdown", (e) => {
      c.setPointerCapture(e.pointerId);
      c.focus();
      pointers.set(e.pointerId, { x: e.clientX, y: e.clientY, button: e.button, shift: e.shiftKey });
      if (pointers.size === 2) pinch = this.spread(pointers);
    });
    const up = (e) => { pointers.delete(e.pointerId); pinch = 0; };
    c.addEventListener("pointerup", up);
    c.addEventListener("pointercancel", up);
    c.addEventListener("pointermove", (e) => {
      const p = pointers.get(e.pointerId);
      if (!p) return;
      const dx = e.clientX - p.x, dy = e.clientY - p.y;
      p.x = e.clientX; p.y = e.clientY;
      if (pointers.size === 2) {  // two fingers: pinch zooms, moving together pans
        const s = this.spread(pointers);
        if (pinch > 0 && s > 0) this.zoomBy(s / pinch);
        pinch = s;
        this.pan(dx / 2, dy / 2);
      } else if (p.button === 2 || p.button === 1 || p.shift || e.shiftKey) {
        this.pan(dx, dy);
      } else {
        this.orbit(dx, dy);
      }
    });
    c.addEventListener("wheel", (e) => {
      e.preventDefault();
      this.zoomBy(Math.exp(-e.deltaY * 0.001));
    }, { passive: false });
    c.addEventListener("keydown", (e) => {
      const step = 20;
      const keys = {
        ArrowLeft: () => (e.shiftKey ? this.pan(-step, 0) : this.orbit(-step, 0)),
        ArrowRight: () => (e.shiftKey ? this.pan(step, 0) : this.orbit(step, 0)),
        ArrowUp: () => (e.shiftKey ? this.pan(0, -step) : this.orbit(0, -step)),
        ArrowDown: () => (e.shiftKey ? this.pan(0, step) : this.orbit(0, step)),
        "+": () => this.zoomBy(1.25), "=": () => this.zoomBy(1.25), "-": () => this.zoomBy(0.8),
        "0": () => this.reset(), Home: () => this.reset(),
      };
      if (keys[e.key]) { e.preventDefault(); keys[e.key](); }
    });
  }

  spread(pointers) {
    const [a, b] = [...pointers.values()];
    return Math.hypot(a.x - b.x, a.y - b.y);
  }
}
