// A SerialPort-like fake for the end-to-end tests: headless Chromium has `navigator.serial`
// but `requestPort()` never settles there (no chooser) and pseudo-terminals are not
// listed, so `installFakeSerial` (passed to `context.addInitScript`) replaces
// `requestPort` / `getPorts` with fakes the test script drives through
// `window.__fakeSerial`:
//
//   const id = __fakeSerial.add({usbVendorId, usbProductId})  // a port, not granted yet
//   __fakeSerial.answer(id)                      // the next requestPort() resolves to it
//   __fakeSerial.deny('NotFoundError', message)  // …or rejects (NotFoundError, SecurityError, …)
//   __fakeSerial.grant(id)                       // listed by getPorts() from now on
//   __fakeSerial.push(id, base64Chunks)          // queued, enqueued while the port is open
//   __fakeSerial.play(id, {intervalMs, paceMs})  // → promise: every queued chunk enqueued
//   __fakeSerial.disconnect(id)                  // the readable errors (NetworkError), 'disconnect' fires
//   __fakeSerial.reconnect(id)                   // 'connect' fires: the device is back
//   __fakeSerial.info(id)                        // {opens, baudRate, open, written: [[bytes]…], queued}
//
// The app's code is unmodified: it reads `port.readable` with a reader, writes
// `port.writable`, calls `open({baudRate})`, `close()`, `getInfo()`, listens for
// `connect` / `disconnect` on `navigator.serial`.

/** Runs in the page (serialised by Playwright): must not close over anything. */
export function installFakeSerial() {
  const serial = navigator.serial;
  if (!serial) return;
  const ports = [];
  const answers = [];
  const granted = new Set();

  class FakePort extends EventTarget {
    constructor(id, info) {
      super();
      this.id = id;
      this.info = info ?? {};
      this.readable = null;
      this.writable = null;
      this.controller = null;
      this.queue = [];
      this.written = [];
      this.opens = 0;
      this.baudRate = null;
    }

    getInfo() {
      return { ...this.info };
    }

    async open({ baudRate } = {}) {
      if (this.readable) throw new DOMException('The port is already open.', 'InvalidStateError');
      if (!(baudRate > 0)) throw new TypeError('baudRate must be > 0');
      if (this.gone) throw new DOMException('The device has been lost.', 'NetworkError');
      this.baudRate = baudRate;
      this.opens++;
      this.readable = new ReadableStream({
        start: (controller) => {
          this.controller = controller;
        },
        cancel: () => {
          this.controller = null;
        },
      });
      this.writable = new WritableStream({ write: (chunk) => void this.written.push(Array.from(chunk)) });
    }

    async close() {
      this.controller = null;
      this.readable = null;
      this.writable = null;
    }

    async forget() {
      granted.delete(this);
    }

    /** Enqueues the next queued chunk; false when none is left or the port is not open. */
    step() {
      if (!this.controller || !this.queue.length) return false;
      this.controller.enqueue(this.queue.shift());
      return true;
    }
  }

  const byId = (id) => {
    const p = ports[id];
    if (!p) throw new Error(`fake serial: no port ${id}`);
    return p;
  };
  const fire = (type, port) => {
    const e = new Event(type);
    e.port = port;
    serial.dispatchEvent(e);
  };

  Object.defineProperty(serial, 'requestPort', {
    configurable: true,
    value: async () => {
      const a = answers.shift();
      if (!a) return new Promise(() => {}); // as headless Chromium: never settles
      if (a.error) throw new DOMException(a.message ?? `${a.error}`, a.error);
      granted.add(a.port);
      return a.port;
    },
  });
  Object.defineProperty(serial, 'getPorts', { configurable: true, value: async () => [...granted] });

  window.__fakeSerial = {
    add(info) {
      const id = ports.length;
      ports.push(new FakePort(id, info));
      return id;
    },
    answer(id) {
      answers.push({ port: byId(id) });
    },
    deny(error, message) {
      answers.push({ error, message });
    },
    grant(id) {
      granted.add(byId(id));
    },
    push(id, chunks) {
      const p = byId(id);
      for (const c of chunks) p.queue.push(Uint8Array.from(atob(c), (ch) => ch.charCodeAt(0)));
      return p.queue.length;
    },
    /** Enqueues the queued chunks, `perTick` every `intervalMs`, while the port is open;
     * with `paceMs`, chunk k is due `k · paceMs` after the start instead (a real-time
     * feed that catches up when the page's timers run late). */
    play(id, { intervalMs = 5, perTick = 1, paceMs = 0 } = {}) {
      const p = byId(id);
      const t0 = performance.now();
      let sent = 0;
      return new Promise((resolve) => {
        const tick = () => {
          if (!p.queue.length) return resolve(true);
          if (!p.controller) return resolve(false);
          const n = paceMs ? Math.floor((performance.now() - t0) / paceMs) + 1 - sent : perTick;
          for (let k = 0; k < n; k++) {
            if (!p.step()) break;
            sent++;
          }
          setTimeout(tick, intervalMs);
        };
        tick();
      });
    },
    disconnect(id, message = 'The device has been lost.') {
      const p = byId(id);
      p.controller?.error(new DOMException(message, 'NetworkError'));
      p.controller = null;
      p.readable = null;
      p.writable = null;
      p.gone = true;
      fire('disconnect', p);
    },
    reconnect(id) {
      const p = byId(id);
      p.gone = false;
      fire('connect', p);
    },
    info(id) {
      const p = byId(id);
      return { opens: p.opens, baudRate: p.baudRate, open: Boolean(p.readable), written: p.written, queued: p.queue.length };
    },
  };
}
