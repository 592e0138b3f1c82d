// The Sensors view's serial side: a connection reads a SerialPort (or anything shaped
// like one: the replay port below, a test's fake) chunk by chunk and hands each chunk,
// stamped with performance.now() at arrival, to a callback; it notices the stream
// ending or failing (a disconnect), and can open the same port again. Nothing here
// decodes: the bytes go to the live worker.

/** Default baud rates: Xsens MTi devices run at 921 600 bd, DIY boards at 115 200. */
export const DEFAULT_BAUD = { xbus: 921600, line: 115200, auto: 115200 };

let nextConnectionId = 1;

/** A readable text for a port: its USB ids where it has them. */
export function portLabel(port, fallback) {
  const info = port.getInfo?.() ?? {};
  if (info.replay) return String(info.replay);
  if (info.label) return String(info.label);
  if (info.usbVendorId !== undefined) return `USB ${hex4(info.usbVendorId)}:${hex4(info.usbProductId ?? 0)}`;
  if (info.bluetoothServiceClassId) return `Bluetooth ${info.bluetoothServiceClassId}`;
  return fallback ?? 'serial port';
}
const hex4 = (n) => Number(n).toString(16).padStart(4, '0');

/** Same device? The same object, or the same USB ids (a port object after re-plugging). */
export function samePort(a, b) {
  if (a === b) return true;
  const x = a.getInfo?.() ?? {};
  const y = b.getInfo?.() ?? {};
  if (x.replay || y.replay) return false;
  return x.usbVendorId !== undefined && x.usbVendorId === y.usbVendorId && x.usbProductId === y.usbProductId;
}

export class Connection {
  /**
   * @param {any} port a SerialPort or the same shape
   * @param {{protocol: string, baudRate: number, label?: string, replay?: boolean}} options
   * @param {{onBytes: Function, onOpen: Function, onEnd: Function}} handlers onEnd(conn, error|null)
   */
  constructor(port, { protocol, baudRate, label, replay = false }, handlers) {
    this.id = nextConnectionId++;
    this.port = port;
    this.protocol = protocol;
    this.baudRate = baudRate;
    this.replay = replay;
    this.label = label ?? portLabel(port, `port ${this.id}`);
    this.handlers = handlers;
    this.state = 'closed';
    this.reader = null;
    this.bytes = 0;
    this.sessions = 0;
    this.userClosed = false;
  }

  /** Opens the port and reads until it ends; resolves when it is open. */
  async open() {
    this.userClosed = false;
    this.state = 'opening';
    try {
      await this.port.open({ baudRate: this.baudRate, bufferSize: 1 << 16 });
    } catch (err) {
      // Already open (e.g. opened by this page before a reload of the view): go on.
      if (err?.name !== 'InvalidStateError') {
        this.state = 'closed';
        throw err;
      }
    }
    if (!this.port.readable) {
      this.state = 'closed';
      throw new Error(`${this.label}: the port opened without a readable stream`);
    }
    this.state = 'open';
    this.sessions++;
    this.handlers.onOpen?.(this);
    this.#loop();
  }

  async #loop() {
    let error = null;
    try {
      while (this.port.readable && !this.userClosed) {
        const reader = this.port.readable.getReader();
        this.reader = reader;
        try {
          for (;;) {
            const { value, done } = await reader.read();
            if (done) break;
            if (!value?.byteLength) continue;
            const arrivalMs = performance.now();
            this.bytes += value.byteLength;
            // An own buffer, so it can be transferred to the worker.
            const own = value.byteOffset === 0 && value.byteLength === value.buffer.byteLength ? value : value.slice();
            this.handlers.onBytes(this, own, arrivalMs);
          }
        } finally {
          reader.releaseLock();
          this.reader = null;
        }
        // A readable that ended (done) stays null on a real port after a fatal error;
        // a non-fatal one (framing, parity) comes back: read on.
        if (this.replay) break;
        if (!this.port.readable) break;
        break;
      }
    } catch (err) {
      error = err;
    }
    const wasUser = this.userClosed;
    this.state = wasUser ? 'closed' : 'lost';
    if (!wasUser && !error) error = null;
    try {
      if (!wasUser) await this.port.close();
    } catch {
      // the port is gone already
    }
    this.handlers.onEnd?.(this, wasUser ? null : error ?? new Error('the stream ended'), wasUser);
  }

  /** Writes bytes to the port (an Xbus configuration, say). */
  async write(bytes) {
    if (!this.port.writable) throw new Error(`${this.label}: the port is not writable (not open)`);
    const writer = this.port.writable.getWriter();
    try {
      await writer.write(bytes);
    } finally {
      writer.releaseLock();
    }
  }

  /** Closes on the user's request. */
  async close() {
    this.userClosed = true;
    try {
      await this.reader?.cancel();
    } catch {
      // already closed
    }
    try {
      await this.port.close();
    } catch {
      // already closed
    }
    if (this.state !== 'lost') this.state = 'closed';
  }
}

/**
 * A port-shaped object that plays bytes at the pace of the recording they encode:
 * `durationS` of data at `speed` (1, 2, 4, 10, or Infinity for as fast as possible).
 * Chunks of about 10 ms of data each, cut anywhere (inside frames too), as a USB serial
 * adapter delivers them.
 */
export class ReplayPort {
  constructor(bytes, { durationS, speed = 1, label = 'replay' }) {
    this.bytes = bytes;
    this.durationS = durationS > 0 ? durationS : 1;
    this.speed = speed;
    this.label = label;
    this.readable = null;
    this.writable = null;
    this.written = [];
    this.offset = 0;
    this.listeners = new Map();
    // Held after the first chunk (which names the sensors) until release(), so that a
    // replay starts once the analysis knows all its sensors.
    this.held = new Promise((resolve) => (this.release = resolve));
  }

  getInfo() {
    return { replay: this.label };
  }

  async open() {
    if (this.readable) {
      const e = new Error('the replay is already open');
      e.name = 'InvalidStateError';
      throw e;
    }
    const bytesPerMs = this.bytes.length / (this.durationS * 1000);
    const fast = !Number.isFinite(this.speed);
    let t0 = performance.now();
    let start = this.offset;
    let first = this.offset === 0;
    let end;
    this.readable = new ReadableStream({
      pull: async (controller) => {
        if (first) {
          first = false;
          end = Math.min(this.bytes.length, 1024);
          controller.enqueue(this.bytes.slice(0, end));
          this.offset = end;
          await this.held;
          t0 = performance.now();
          start = this.offset;
          return;
        }
        if (this.offset >= this.bytes.length) {
          controller.close();
          return;
        }
        if (fast) {
          await new Promise((r) => setTimeout(r, 0));
          end = Math.min(this.bytes.length, this.offset + 8192);
        } else {
          await new Promise((r) => setTimeout(r, 10));
          const due = start + Math.floor((performance.now() - t0) * bytesPerMs * this.speed);
          end = Math.min(this.bytes.length, Math.max(due, this.offset + 1));
        }
        controller.enqueue(this.bytes.slice(this.offset, end));
        this.offset = end;
      },
      cancel: () => {},
    });
    this.writable = new WritableStream({ write: (chunk) => void this.written.push(chunk) });
  }

  async close() {
    try {
      await this.readable?.cancel();
    } catch {
      // locked by a reader that is being cancelled
    }
    this.readable = null;
    this.writable = null;
  }

  /** Fraction of the bytes played. */
  get progress() {
    return this.bytes.length ? this.offset / this.bytes.length : 1;
  }

  addEventListener() {}
  removeEventListener() {}
  async forget() {}
}
